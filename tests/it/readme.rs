//! Blocks of README.md and docs/ written from this code's output, so that none can go stale: each sits
//! between `<!-- begin:NAME ... -->` and `<!-- end:NAME -->` and is compared with what the
//! code prints now. After an intended change, `SHOAL_BLESS=1 cargo test --release readme` rewrites
//! them (say why in the commit). Blocks from slow runs are written by the scripts named in
//! their markers instead.

use crate::{repo, scenario};

/// Replaces the body of block `name` in `text` with `body`, keeping both markers.
pub fn with_block(text: &str, name: &str, body: &str) -> String {
    let begin = format!("<!-- begin:{name}");
    let end = format!("<!-- end:{name} -->");
    let a = text
        .find(&begin)
        .unwrap_or_else(|| panic!("no {begin} in the document"));
    let a = a + text[a..].find("-->").expect("marker closes") + 3;
    let b = text
        .find(&end)
        .unwrap_or_else(|| panic!("no {end} in the document"));
    format!("{}\n{body}{}", &text[..a], &text[b..])
}

/// README's command list: every command of `shoal --help` with its description, so that
/// README names every command and no other.
fn commands_block() -> String {
    let rows: Vec<String> = shoal::cli::commands()
        .into_iter()
        .map(|(name, about)| format!("| `shoal {name}` | {about} |"))
        .collect();
    format!("| command | what it does |\n|---|---|\n{}\n", rows.join("\n"))
}

/// `shoal check` on the paper's formation: the spectra and the γ bounds.
fn check_block() -> String {
    let report = shoal::check::report(&scenario("paper-formation.toml", &[]));
    let lines: Vec<&str> = report
        .lines()
        .filter(|l| {
            ["follower Laplacian", "lambda2 =", "H = L + B", "Theorem 1"]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .collect();
    format!("```\n{}\n```\n", lines.join("\n"))
}

/// Two significant digits, as a reader compares them.
pub fn sig2(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (x.fract() == 0.0 && x.abs() >= 1.0) {
        return format!("{x}");
    }
    let digits = (1 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// The paper formation's headline numbers, from a run: the slot error against the true
/// leader (what `formation_error_*` measure) and the tracking error against the reference.
fn paper_formation_block() -> String {
    let sc = scenario("paper-formation.toml", &[]);
    let (s, sink) = crate::run(&sc);
    let at = |t: f64| sink.agents.iter().filter(move |a| (a.t_s - t).abs() < 1e-9);
    let times = [25.0, 50.0, 100.0, 150.0, 200.0];
    let slot: Vec<String> = times
        .iter()
        .map(|&t| {
            let leader = at(t).find(|a| a.agent == 0).expect("the leader is sampled");
            let worst = at(t)
                .filter(|a| a.agent > 0)
                .map(|a| {
                    let o = sc.offset(a.agent);
                    ((a.x_m - leader.x_m - o.x).powi(2) + (a.y_m - leader.y_m - o.y).powi(2)).sqrt()
                })
                .fold(0.0, f64::max);
            sig2(worst)
        })
        .collect();
    let tracking: Vec<String> = times
        .iter()
        .map(|&t| {
            let worst = at(t)
                .filter(|a| a.agent > 0)
                .map(|a| (a.x_m - a.ref_x_m).hypot(a.y_m - a.ref_y_m))
                .fold(0.0, f64::max);
            sig2(worst)
        })
        .collect();
    let t = times.map(|t| t.to_string()).join(" / ");
    format!(
        "| metric | value |\n|---|---|\n\
         | formation (slot) error at the end ({} s) | {} m |\n\
         | settle time (slot error < {} m) | {} s |\n\
         | largest slot error, against the true leader, at {t} s | {} m |\n\
         | largest tracking error, against the reference η_0d + δ_k, at {t} s | {} m |\n\
         | closest approach | {} m (r = {} m), {} collisions |\n\
         | estimation error at the end | {} m |\n\
         | leader's distance from its destination | {} m |\n",
        sc.duration.as_secs_f64(),
        sig2(s.formation_error_final_m),
        sc.metrics.settle_threshold_m,
        s.settle_time_s,
        slot.join(" / "),
        tracking.join(" / "),
        sig2(s.min_separation_m),
        sc.controller.avoidance.safe_m,
        s.collisions,
        sig2(s.estimation_error_final_m),
        sig2(s.leader_goal_error_m),
    )
}

/// Median and quartiles of sorted values, interpolated between order statistics as NumPy's
/// default percentile and `shoal::stats::summary` take them.
fn median_iqr(v: &[f64]) -> (f64, f64, f64) {
    let q = |p: f64| {
        let h = p * (v.len() - 1) as f64;
        let (i, f) = (h.floor() as usize, h.fract());
        v[i] + f * (v[(i + 1).min(v.len() - 1)] - v[i])
    };
    (q(0.5), q(0.25), q(0.75))
}

/// The distribution-free 95 % interval of the median of n sorted values: [x_(k), x_(n+1−k)]
/// (1-based) for the largest k with P(Bin(n, ½) < k) ≤ 2.5 % (Conover, *Practical
/// Nonparametric Statistics*, 3rd ed., 1999, §3.2), and its coverage 1 − 2 P(Bin(n, ½) < k).
fn median_ci(v: &[f64]) -> ((f64, f64), f64) {
    let n = v.len();
    // P(Bin(n, ½) = i), summed while the lower tail stays within 2.5 %.
    let (mut k, mut below, mut pmf) = (0usize, 0.0f64, 0.5f64.powi(n as i32));
    while k < n / 2 && below + pmf <= 0.025 {
        below += pmf;
        pmf *= (n - k) as f64 / (k + 1) as f64;
        k += 1;
    }
    let k = k.max(1);
    ((v[k - 1], v[n - k]), 1.0 - 2.0 * below)
}

#[test]
fn median_interval_of_thirty_is_the_tenth_to_the_twenty_first() {
    // n = 30: P(Bin(30, ½) ≤ 9) = 0.0214 and ≤ 10 = 0.0494, so k = 10, coverage 95.7 %.
    let v: Vec<f64> = (1..=30).map(f64::from).collect();
    let ((lo, hi), coverage) = median_ci(&v);
    assert_eq!((lo, hi), (10.0, 21.0));
    assert!((coverage - 0.9572).abs() < 1e-4, "{coverage}");
}

/// The paper formation over the 30 seeds of `scenarios/paper-seeds.toml` (the runs
/// `shoal sweep` makes of it, same seeds), beside seed 1.
fn paper_seeds_block() -> String {
    let spec = shoal::sweep::load(&repo().join("scenarios/paper-seeds.toml")).expect("bundled sweep");
    let runs: Vec<shoal::metrics::Summary> = shoal::sweep::expand(&spec)
        .iter()
        .map(|r| {
            let sc = shoal::scenario::load(&spec.scenario, &r.overrides(&spec.set)).expect("valid");
            shoal::sim::run(&sc, &mut shoal::metrics::NullSink).summary
        })
        .collect();
    let (one, _) = crate::run(&scenario("paper-formation.toml", &[]));
    type Metric = (&'static str, &'static str, fn(&shoal::metrics::Summary) -> f64);
    let metrics: [Metric; 5] = [
        ("formation (slot) error at the end", "m", |s| {
            s.formation_error_final_m
        }),
        ("settle time (slot error < 0.1 m)", "s", |s| s.settle_time_s),
        ("closest approach", "m", |s| s.min_separation_m),
        ("collisions", "", |s| s.collisions as f64),
        ("estimation error at the end", "m", |s| s.estimation_error_final_m),
    ];
    let mut text = format!(
        "| metric | the paper's case (seed 1) | median [IQR] over {} seeds | 95 % interval of the median | min – max |\n|---|---|---|---|---|\n",
        runs.len()
    );
    for (name, unit, f) in metrics {
        let mut v: Vec<f64> = runs.iter().map(f).filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let never = runs.len() - v.len();
        let (m, lo, hi) = median_iqr(&v);
        let ((ci_lo, ci_hi), _) = median_ci(&v);
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        text += &format!(
            "| {name}{} | {}{u} | {} [{} – {}]{u} | {} – {}{u} | {} – {}{u} |\n",
            if never > 0 {
                format!(" ({never} runs never settle)")
            } else {
                String::new()
            },
            sig2(f(&one)),
            sig2(m),
            sig2(lo),
            sig2(hi),
            sig2(ci_lo),
            sig2(ci_hi),
            sig2(v[0]),
            sig2(v[v.len() - 1]),
        );
    }
    let with_contact = runs.iter().filter(|s| s.collisions > 0).count();
    let coverage = median_ci(&(1..=runs.len()).map(|i| i as f64).collect::<Vec<_>>()).1;
    text + &format!(
        "\nIn {with_contact} of the {} seeds two vehicles come into contact. The interval of the median is\n\
         distribution-free (order statistics, coverage {:.1} % at {} runs; fewer where runs never settle).\n",
        runs.len(),
        100.0 * coverage,
        runs.len()
    )
}

/// MovingAI random-32-32-10, random-1, no communication constraint: each planner's plan.
fn planner_block() -> String {
    use shoal::planner::{self, PiGraph, PlannerKind};
    let dir = repo().join("mapf");
    let (map, scen) = (
        dir.join("random-32-32-10.map"),
        dir.join("random-32-32-10-random-1.scen"),
    );
    let mut text = String::from(
        "| k | planner | sum of costs | makespan | iterations | collisions | solved |\n|---|---|---|---|---|---|---|\n",
    );
    for k in [20, 50, 100] {
        let job = shoal::plan::mapf_job(&map, &scen, k, 4, None, PiGraph::Chain).expect("bundled");
        for kind in [
            PlannerKind::Independent,
            PlannerKind::Prioritized,
            PlannerKind::Dpc,
        ] {
            let p = planner::plan(&job.map, &job.problem, kind);
            let v = planner::violations(&job.map, &job.problem, &p.paths);
            let collisions: u32 = v.values().map(|x| x.collisions).sum();
            text += &format!(
                "| {k} | {} | {} | {} | {} | {collisions} | {} |\n",
                kind.name(),
                planner::sum_of_costs(&job.map, &job.problem.moves, &p.paths),
                planner::makespan(&p.paths),
                p.iterations,
                if p.solved && v.is_empty() { "yes" } else { "no" },
            );
        }
    }
    text
}

/// The sinusoid experiment: how far the followers start and how well they track.
/// The sinusoid experiment's figures: the farthest start from the leader, the mean tracking
/// error over 20–200 s and over 60–200 s, the settle threshold and time.
pub struct Sinusoid {
    pub farthest_m: f64,
    pub mean_20_m: f64,
    pub mean_60_m: f64,
    pub threshold_m: f64,
    pub settle_s: f64,
}

pub fn sinusoid() -> Sinusoid {
    let sc = scenario("paper-sinusoid.toml", &[]);
    let (s, sink) = crate::run(&sc);
    let leader = sc.agents[0].start;
    let mean_error = |from: f64| {
        let e: Vec<f64> = sink
            .agents
            .iter()
            .filter(|a| a.agent > 0 && a.t_s >= from && a.t_s <= 200.0)
            .map(|a| (a.x_m - a.ref_x_m).hypot(a.y_m - a.ref_y_m))
            .collect();
        e.iter().sum::<f64>() / e.len() as f64
    };
    Sinusoid {
        farthest_m: sc.agents[1..]
            .iter()
            .map(|a| (a.start[0] - leader[0]).hypot(a.start[1] - leader[1]))
            .fold(0.0, f64::max),
        mean_20_m: mean_error(20.0),
        mean_60_m: mean_error(60.0),
        threshold_m: sc.metrics.settle_threshold_m,
        settle_s: s.settle_time_s,
    }
}

/// The sinusoid experiment: how far the followers start and how well they track.
fn sinusoid_block() -> String {
    let x = sinusoid();
    format!(
        "`cargo run --release -- run scenarios/paper-sinusoid.toml` (double integrators, a virtual\n\
         leader on y = 20 sin(2πt/120) advancing 1 m/s, followers starting at the paper's positions\n\
         up to {:.0} m away): mean tracking error over 20–200 s is {:.2} m (the approach is\n\
         still under way at 20–30 s), over 60–200 s {:.2} m; the formation error stays below {} m\n\
         from {} s on.\n",
        x.farthest_m, x.mean_20_m, x.mean_60_m, x.threshold_m, x.settle_s
    )
}

/// The paper's DPC experiment in the run: every agent at its Table 1 destination.
fn paper_dpc_block() -> String {
    let sc = scenario("paper-dpc.toml", &[]);
    let (s, _) = crate::run(&sc);
    format!(
        "On the ideal channel `cargo run --release -- run scenarios/paper-dpc.toml` brings every\n\
         agent to its Table 1 destination (the largest slot error at {} s is {} m, settled below\n\
         {} m by {} s) with {} collisions and a closest approach of {} m.\n",
        sc.duration.as_secs_f64(),
        sig2(s.formation_error_final_m),
        sc.metrics.settle_threshold_m,
        s.settle_time_s,
        s.collisions,
        sig2(s.min_separation_m),
    )
}

/// A scenario's plan made before launch by its planner, the plan's violations, and its run.
pub fn plan_and_run(
    sc: &shoal::scenario::Scenario,
) -> (
    shoal::planner::Job,
    shoal::planner::Plan,
    std::collections::HashMap<(usize, usize), shoal::planner::PairViolation>,
    shoal::metrics::Summary,
) {
    let job = shoal::plan::scenario_job(sc).expect("a planner section");
    let kind = sc.planner.as_ref().expect("a planner").kind;
    let p = shoal::planner::plan(&job.map, &job.problem, kind);
    let v = shoal::planner::violations(&job.map, &job.problem, &p.paths)
        .into_iter()
        .collect();
    let (s, _) = crate::run(sc);
    (job, p, v, s)
}

/// scenarios/dpc-obstacles.toml: each planner's plan made before launch, and the run.
pub fn dpc_obstacles_block() -> String {
    use shoal::planner;
    let base = scenario("dpc-obstacles.toml", &[]);
    let pi = base.planner.as_ref().and_then(|p| p.pi_m).unwrap_or(f64::NAN);
    let mut text = format!(
        "| planner | plan: sum of costs | makespan (steps) | π violations (pair-steps) | collisions | run: π broken | collisions | closest approach | slot error at {} s | leader from its goal |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        base.duration.as_secs_f64()
    );
    let rows = [
        ("independent", "independent", "formation"),
        ("prioritized", "prioritized", "formation"),
        ("dpc", "dpc", "formation"),
        ("dpc, `on_arrival = \"hold\"`", "dpc", "hold"),
    ];
    for (label, kind, arrival) in rows {
        let set = [
            format!("planner.kind=\"{kind}\""),
            format!("planner.on_arrival=\"{arrival}\""),
        ];
        let (job, p, v, s) = plan_and_run(&scenario(
            "dpc-obstacles.toml",
            &[set[0].as_str(), set[1].as_str()],
        ));
        text += &format!(
            "| {label} | {} m | {} | {} | {} | {} s | {} | {} m | {} m | {} m |\n",
            sig2(planner::sum_of_costs(&job.map, &job.problem.moves, &p.paths) * job.map.cell_m),
            planner::makespan(&p.paths),
            v.values().map(|x| x.comm).sum::<u32>(),
            v.values().map(|x| x.collisions + x.too_close).sum::<u32>(),
            sig2(s.feature("pi_broken_s").unwrap()),
            s.collisions,
            sig2(s.min_separation_m),
            sig2(s.formation_error_final_m),
            sig2(s.leader_goal_error_m),
        );
    }
    text + &format!(
        "\nπ = {pi} m on the designed graph's pairs (plans keep {} m); `cargo run --release -- plan\n\
         scenarios/dpc-obstacles.toml --planner P` makes the plan, `run scenarios/dpc-obstacles.toml\n\
         --set planner.kind='\"P\"'` the run (π broken: time the true positions broke π).\n",
        pi - base.planner.as_ref().map_or(0.0, |p| p.pi_margin_m)
    )
}

/// Eq. 27's output as the acceleration shoal applies, and as the paper's force.
fn force_form_block() -> String {
    let m11 = shoal::vehicle::Hull::BLUEROV2.m11;
    let scaled = [
        format!("controller.kp={}", 0.3 * m11),
        format!("controller.k_avoid={}", m11),
        format!("leader.kp={}", 0.2 * m11),
        format!("leader.kd={}", 0.8 * m11),
    ];
    let rows: [(&str, Vec<String>); 3] = [
        (
            "acceleration (shoal's default: computed force, clipped at 50 N)",
            vec![],
        ),
        ("force, the same gains", vec!["controller.input=\"force\"".into()]),
        (
            "force, every gain × m11 = 17 kg",
            std::iter::once("controller.input=\"force\"".to_string())
                .chain(scaled)
                .collect(),
        ),
    ];
    let mut text = String::from(
        "| Eq. 27's output applied as | slot error at 300 s | settle time (< 0.1 m) | closest approach | control effort ∫Σ‖T‖² dt |\n|---|---|---|---|---|\n",
    );
    for (label, set) in rows {
        let set: Vec<&str> = set.iter().map(|s| s.as_str()).collect();
        let (s, _) = crate::run(&scenario("paper-formation.toml", &set));
        text += &format!(
            "| {label} | {} m | {} | {} m | {} N²·s |\n",
            sig2(s.formation_error_final_m),
            if s.settle_time_s.is_nan() {
                "never".to_string()
            } else {
                format!("{} s", s.settle_time_s)
            },
            sig2(s.min_separation_m),
            sig2(s.control_effort)
        );
    }
    text
}

/// Theorem 3's premise on the paper formation with the observer on: the bound ū0 the gains
/// assume against the leader's true peak acceleration, and the observer with a ū0 that holds.
fn observer_premise_block() -> String {
    let (s, _) = crate::run(&scenario("paper-formation.toml", &["observer.enabled=true"]));
    let assumed = scenario("paper-formation.toml", &["observer.enabled=true"])
        .observer
        .expect("observer on")
        .leader_accel_bound_mps2;
    let peak = s.leader_accel_max_mps2;
    // A bound that holds: the peak rounded up to a tenth.
    let holds = (peak * 10.0).ceil() / 10.0;
    let set = format!("observer.leader_accel_bound_mps2={holds}");
    let (h, _) = crate::run(&scenario(
        "paper-formation.toml",
        &["observer.enabled=true", &set],
    ));
    format!(
        "With the observer on, the gains assume ū0 = {assumed} m/s², but the leader's true acceleration\n\
         peaks at {} m/s² (`leader_accel_max_mps2`), so Theorem 3's premise does not hold in this\n\
         run and T0 = {} s is not a bound for it. With ū0 = {holds} m/s² (`--set\n\
         observer.leader_accel_bound_mps2={holds}`) the premise holds, T0 = {} s, and the observer\n\
         settles below 10⁻³ m at {} s ({} m at the end).\n",
        sig2(peak),
        s.feature("observer_t0_s").unwrap().round(),
        h.feature("observer_t0_s").unwrap().round(),
        h.feature("observer_settle_s").unwrap(),
        sig2(h.feature("observer_error_final_m").unwrap()),
    )
}

/// The slowest mode of the paper formation and what pinning more followers buys.
fn pinning_block() -> String {
    let sc = scenario("paper-formation.toml", &[]);
    let h = shoal::topology::spectrum(&sc.design.pinned_laplacian());
    let settle = |pinned: &str| {
        crate::run(&scenario("paper-formation.toml", &[pinned]))
            .0
            .settle_time_s
    };
    format!(
        "The slowest mode is set by λ_min(H) = {:.3} of H = L + B with one pinned follower: pinning\n\
         AUV1 and AUV3 (`--set 'topology.pinned=[1,3]'`) settles at {} s, pinning all at {} s.\n",
        h[0],
        settle("topology.pinned=[1,3]"),
        settle("topology.pinned=[1,2,3,4,5]"),
    )
}

/// Deliveries per agent per second in the scaling series' golden summaries.
fn scale_deliveries_block() -> String {
    let text = std::fs::read_to_string(repo().join("tests/golden/summaries.csv")).expect("golden summaries");
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).expect("a summary column");
    let (sc, agents, duration, delivered) = (
        col("scenario"),
        col("agents"),
        col("duration_s"),
        col("packets_delivered"),
    );
    let rows: Vec<String> = lines
        .map(|l| l.split(',').collect::<Vec<&str>>())
        .filter(|r| r[sc].starts_with("scale-"))
        .map(|r| {
            let n = |i: usize| r[i].parse::<f64>().expect("a number");
            format!(
                "{} {:.1} (over {} s)",
                r[sc],
                n(delivered) / n(agents) / n(duration),
                r[duration]
            )
        })
        .collect();
    format!("{};\n", rows.join(", "))
}

#[test]
fn readme_blocks_match_the_code() {
    let dpc = dpc_obstacles_block();
    let docs: [(&str, Vec<(&str, String)>); 5] = [
        ("README.md", vec![("commands", commands_block())]),
        ("docs/outputs.md", vec![("check", check_block())]),
        (
            "docs/paper.md",
            vec![
                ("paper-formation", paper_formation_block()),
                ("paper-seeds", paper_seeds_block()),
                ("sinusoid", sinusoid_block()),
                ("pinning", pinning_block()),
            ],
        ),
        (
            "docs/planning.md",
            vec![
                ("planner-random", planner_block()),
                ("paper-dpc", paper_dpc_block()),
                ("dpc-obstacles", dpc.clone()),
                ("dpc-channel-depth", crate::planning_blocks::dpc_channel_block()),
            ],
        ),
        (
            "docs/performance.md",
            vec![("scale-deliveries", scale_deliveries_block())],
        ),
    ];
    for (doc, blocks) in docs {
        let path = repo().join(doc);
        let text = std::fs::read_to_string(&path).expect(doc);
        let now = blocks
            .iter()
            .fold(text.clone(), |t, (name, body)| with_block(&t, name, body));
        bless_or_compare(&path, &text, &now);
    }
    let path = repo().join("results/paper/REPRODUCTION.md");
    let text = std::fs::read_to_string(&path).expect("REPRODUCTION.md");
    let now = with_block(&text, "dpc-obstacles", &dpc);
    let now = with_block(&now, "force-form", &force_form_block());
    let now = with_block(&now, "observer-premise", &observer_premise_block());
    bless_or_compare(&path, &text, &now);
}

/// Writes `now` over `path` when blessing; otherwise fails if it differs from `text`.
pub fn bless_or_compare(path: &std::path::Path, text: &str, now: &str) {
    if std::env::var_os("SHOAL_BLESS").is_some() {
        std::fs::write(path, now).expect("write the document");
        return;
    }
    // The first differing line, not the whole document.
    if let Some((n, (a, b))) = now
        .lines()
        .zip(text.lines())
        .enumerate()
        .find(|(_, (a, b))| a != b)
    {
        panic!(
            "{} is stale at line {}: `SHOAL_BLESS=1 cargo test --release` rewrites it\n  now: {a}\n  was: {b}",
            path.display(),
            n + 1
        );
    }
    assert_eq!(
        now.lines().count(),
        text.lines().count(),
        "{} is stale (lines added or removed at its end): `SHOAL_BLESS=1 cargo test --release` rewrites it",
        path.display()
    );
    assert_eq!(now, text, "{} is stale (line endings)", path.display());
}
