//! Regression tests for the defects of the input-validation review (issue 14), one per
//! defect: each input used to panic, hang or be silently changed, and must now be refused at
//! load with a message naming the key (and its line when a file writes it).

use shoal::metrics::RunStatus;
use shoal::scenario::{self, ConfigError, ErrorKind, Location};

use crate::repo;

fn refused(scenario_file: &str, overrides: &[&str]) -> ConfigError {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match scenario::load(&repo().join("scenarios").join(scenario_file), &set) {
        Ok(_) => panic!("{scenario_file} with {overrides:?} was accepted"),
        Err(e) => e,
    }
}

/// The key and the allowed range of an out-of-range error: tests match the kind, not text.
fn out_of_range(e: &ConfigError) -> (&str, &str) {
    match e.kind() {
        ErrorKind::OutOfRange { key, allowed, .. } => (key, allowed),
        _ => panic!("not an out-of-range error: {e}"),
    }
}

/// The keys and reason of a conflict between values.
fn conflict(e: &ConfigError) -> (&str, &str, &str) {
    match e.kind() {
        ErrorKind::Conflict { key, with, reason } => (key, with, reason),
        _ => panic!("not a conflict: {e}"),
    }
}

/// The key and description of a value given twice.
fn duplicate(e: &ConfigError) -> (&str, &str) {
    match e.kind() {
        ErrorKind::Duplicate { key, what } => (key, what),
        _ => panic!("not a duplicate: {e}"),
    }
}

fn refused_text(text: &str) -> ConfigError {
    scenario::load_text(&repo().join("scenarios/inline.toml"), text, &[]).expect_err("refused")
}

#[test]
fn zero_followers_is_an_error_not_a_panic_in_the_pinned_laplacian() {
    let e = refused("scale-10.toml", &["swarm.followers=0"]);
    let (key, allowed) = out_of_range(&e);
    assert!(key == "swarm.followers" && allowed.starts_with("1 ≤ x"), "{e}");
}

#[test]
fn defaults_are_validated_like_written_values() {
    // A default list naming an agent that does not exist is refused, as a written one is.
    let file = scenario::SourceFile::parse(std::path::Path::new("d.toml"), String::new()).unwrap();
    let mut cfg = scenario::Config::new(file, &[]).unwrap();
    let e = cfg
        .indices("topology.pinned", Some(vec![1]), 0)
        .expect_err("no follower 1");
    assert!(
        matches!(e.kind(), ErrorKind::OutOfRange { key, value, .. } if key == "topology.pinned" && value == "[1] (the default)"),
        "{e}"
    );
}

#[test]
fn periods_that_round_to_zero_nanoseconds_are_errors_not_hangs() {
    for key in [
        "physics.dt_s",
        "beacon.period_s",
        "leader.control_period_s",
        "controller.period_s",
        "output.sample_period_s",
    ] {
        let e = refused(
            "paper-formation.toml",
            &[&format!("{key}=1e-12"), "beacon.jitter_s=0"],
        );
        assert_eq!(out_of_range(&e).0, key);
        let allowed = out_of_range(&e).1;
        assert!(
            allowed.contains("0.000001 ≤ x") || allowed.contains("whole nanoseconds"),
            "{key}: {e}"
        );
    }
    let e = refused("paper-dpc.toml", &["planner.round_period_s=1e-12"]);
    assert_eq!(out_of_range(&e).0, "planner.round_period_s");
    let e = refused(
        "paper-formation.toml",
        &["consensus.finite_time=true", "consensus.round_s=1e-12"],
    );
    assert_eq!(out_of_range(&e).0, "consensus.round_s");
}

#[test]
fn zero_counts_are_errors_not_silently_one() {
    let e = refused("paper-formation.toml", &["beacon.bits=0"]);
    assert_eq!(out_of_range(&e), ("beacon.bits", "1 ≤ x ≤ 1048576"));
    let e = refused(
        "paper-formation.toml",
        &[
            "channel.file=../channel-models/snr-tdma.toml",
            "channel.tdma_slots=0",
        ],
    );
    assert_eq!(out_of_range(&e).0, "channel.tdma_slots");
    assert!(out_of_range(&e).1.starts_with("1 ≤ x"), "{e}");
    let sweep = "name = \"s\"\nscenario = \"paper-formation.toml\"\nreplications = 0\nmaster_seed = 1\n\
                 [[axes]]\nkey = \"channel.p\"\nvalues = [0.1]\n";
    let dir = crate::tempdir("zero-replications");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        repo().join("scenarios/paper-formation.toml"),
        dir.join("paper-formation.toml"),
    )
    .unwrap();
    std::fs::write(dir.join("sweep.toml"), sweep).unwrap();
    let e = shoal::sweep::spec::load(&dir.join("sweep.toml")).expect_err("replications = 0 refused");
    assert_eq!(out_of_range(&e).0, "replications");
}

#[test]
fn a_singular_h_with_the_observer_is_an_error_not_a_silent_drop() {
    let e = refused(
        "paper-formation.toml",
        &["observer.enabled=true", "topology.pinned=[]"],
    );
    let (key, with, reason) = conflict(&e);
    assert!(
        key == "observer.enabled" && with == "topology" && reason.contains("H = L + B"),
        "{e}"
    );
}

#[test]
fn cross_field_errors_name_the_line_of_each_key() {
    let text = std::fs::read_to_string(repo().join("scenarios/paper-formation.toml")).unwrap();
    let jitter = text.replace("jitter_s = 0.05", "jitter_s = 5.0");
    let e = refused_text(&jitter);
    match *e.location() {
        Location::At { line, .. } => {
            let period_line = jitter.lines().position(|l| l.starts_with("period_s")).unwrap() + 1;
            let (key, with, reason) = conflict(&e);
            assert_eq!((key, with), ("beacon.jitter_s", "beacon.period_s"));
            assert!(reason.contains(&format!("line {period_line}")), "{e}");
            assert_eq!(jitter.lines().nth(line - 1).unwrap(), "jitter_s = 5.0");
        }
        _ => panic!("no position: {e}"),
    }
    let e = refused("paper-formation.toml", &["controller.safe_distance_m=2"]);
    let radius_line = text
        .lines()
        .position(|l| l.starts_with("detection_radius_m"))
        .unwrap()
        + 1;
    assert!(
        matches!(*e.location(), Location::At { line, .. } if line == radius_line),
        "{e}"
    );
    let (key, with, reason) = conflict(&e);
    assert_eq!(
        (key, with),
        ("controller.detection_radius_m", "controller.safe_distance_m")
    );
    assert!(reason.contains("(set at --set"), "{e}");
}

#[test]
fn a_planning_grid_too_large_to_allocate_is_an_error_not_a_panic() {
    let e = refused("paper-dpc.toml", &["planner.cell_m=1e-300"]);
    let (key, allowed) = out_of_range(&e);
    assert!(key == "planner.cell_m" && allowed.ends_with("cells"), "{e}");
}

#[test]
fn a_reach_below_any_spacing_builds_its_grid() {
    // A 1e-300 m range made the culling grid's cell count overflow.
    let sc = crate::scenario("scale-100.toml", &["channel.range_m=1e-300", "duration_s=2"]);
    let (s, _) = crate::run(&sc);
    assert_eq!(s.status, RunStatus::Ok);
    assert_eq!(s.packets_delivered, 0);
}

#[test]
fn two_agents_at_the_same_start_are_an_error_naming_both() {
    let e = refused("paper-formation.toml", &["followers.1.start=[45.0,27.0]"]);
    let (key, what) = duplicate(&e);
    assert!(
        key == "followers.1.start" && what.contains("AUV1") && what.contains("AUV2"),
        "{e}"
    );
}

/// Every key written in a bundled scenario, as `--set` paths (`followers.0.start`, ...).
fn keys_of(text: &str) -> Vec<String> {
    fn walk(prefix: &str, table: &dyn toml_edit::TableLike, out: &mut Vec<String>) {
        for (k, item) in table.iter() {
            let key = if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            };
            match item {
                toml_edit::Item::Table(t) => walk(&key, t, out),
                toml_edit::Item::ArrayOfTables(a) => {
                    for (i, t) in a.iter().enumerate() {
                        walk(&format!("{key}.{i}"), t, out);
                    }
                }
                toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => walk(&key, t, out),
                _ => out.push(key),
            }
        }
    }
    let doc: toml_edit::DocumentMut = text.parse().expect("bundled scenarios parse");
    let mut out = Vec::new();
    walk("", doc.as_table(), &mut out);
    out
}

/// Every key of every bundled scenario, set to extreme, tiny, zero, negative, NaN and
/// wrong-type values: loading is an error or a scenario, never a panic, and a scenario that
/// loads runs its first 4,096 events without a panic (and so without a hang at one instant).
#[test]
fn every_key_of_every_bundled_scenario_survives_extreme_values() {
    const VALUES: [&str; 9] = [
        "0",
        "-1",
        "1e-300",
        "1e300",
        "nan",
        "inf",
        "\"x\"",
        "true",
        "[1.0, 2.0]",
    ];
    let stop = shoal::sim::Watch::stopped();
    let mut loaded = 0;
    let mut tried = 0;
    for path in crate::scenario_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        // Sweep files are not scenarios; the two largest swarms have the keys of scale-10.
        if crate::is_sweep(&text) || name == "scale-1000.toml" || name == "scale-10000.toml" {
            continue;
        }
        for key in keys_of(&text) {
            if key.ends_with(".file") || key == "name" {
                continue; // includes and names are strings by design, covered elsewhere
            }
            for v in VALUES {
                tried += 1;
                let set = vec![format!("{key}={v}")];
                // Planning scenarios are loaded only: DPC's own cost on hard instances (a
                // minute for some goals) is issue 13's, not bad input.
                let runs = !text.contains("[planner]");
                let outcome = std::panic::catch_unwind(|| {
                    let Ok(sc) = scenario::load(&path, &set) else {
                        return false;
                    };
                    // Bounded work: a stop flag that is already set ends the run at 4,096 events.
                    if runs {
                        let _ = shoal::sim::World::new(&sc)
                            .run_until_stopped(&mut shoal::metrics::NullSink, Some(&stop));
                    }
                    runs
                });
                match outcome {
                    Ok(ran) => loaded += ran as usize,
                    Err(_) => panic!("{} with --set {key}={v} panicked", path.display()),
                }
            }
        }
    }
    assert!(
        tried > 1000 && loaded > 0,
        "{tried} tried, {loaded} loaded and ran"
    );
}

#[test]
fn two_agents_with_the_same_slot_are_an_error_not_a_planner_fighting_forever() {
    // The second follower given the first's slot: DPC spent minutes on the conflict.
    let text = std::fs::read_to_string(repo().join("scenarios/paper-dpc.toml")).unwrap();
    let slots: Vec<&str> = text.lines().filter(|l| l.starts_with("slot")).collect();
    let e = refused_text(&text.replacen(slots[1], slots[0], 1));
    let (_, what) = duplicate(&e);
    assert!(
        what.contains("have the same slot") && what.contains("AUV1") && what.contains("AUV2"),
        "{e}"
    );
}

/// A sink whose disk filled up after its first few rows.
#[derive(Default)]
struct FailingSink {
    rows: usize,
}

impl shoal::metrics::Sink for FailingSink {
    fn agent_sample(&mut self, _: &shoal::metrics::AgentSample) {
        self.rows += 1;
    }
    fn topology_sample(&mut self, _: &shoal::metrics::TopologySample) {}
    fn failed(&self) -> bool {
        self.rows >= 12
    }
}

#[test]
fn a_sink_that_cannot_write_stops_the_run_instead_of_losing_its_output() {
    let sc = crate::scenario("paper-formation.toml", &[]);
    let (full, _) = crate::run(&sc);
    let out = shoal::sim::World::new(&sc).run(&mut FailingSink::default());
    assert_eq!(out.summary.status, RunStatus::OutputFailed);
    assert!(
        out.summary.error.contains("could not be written"),
        "{}",
        out.summary.error
    );
    // It fails at the first look, once 4,096 events have run (a few more if deliveries
    // completed outside the event queue carried the count past it).
    assert!(
        out.summary.events < 4096 + 64 && out.summary.events < full.events,
        "stopped early: {} of {}",
        out.summary.events,
        full.events
    );
}

/// Seeded byte-level mutations (bytes changed, cut, doubled, TOML tokens inserted): the
/// same sequence on every run, so a failure reproduces.
fn mutator() -> impl FnMut(&str) -> String {
    const TOKENS: [&str; 14] = [
        "=", "[", "]", "[[", "]]", "\"", "\n", "1e309", "-", ".", "nan", "{", ",", "\t",
    ];
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = move |n: usize| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % n.max(1) as u64) as usize
    };
    move |text: &str| -> String {
        let mut b = text.as_bytes().to_vec();
        for _ in 0..1 + next(3) {
            let i = next(b.len());
            match next(4) {
                0 if i < b.len() => b[i] = next(256) as u8,
                0 | 1 => {
                    let j = (i + next(40)).min(b.len());
                    b.drain(i..j);
                }
                2 => {
                    let j = (i + next(40)).min(b.len());
                    let copy = b[i..j].to_vec();
                    b.splice(i..i, copy);
                }
                _ => {
                    let t = TOKENS[next(TOKENS.len())].as_bytes();
                    b.splice(i..i, t.iter().copied());
                }
            }
        }
        String::from_utf8_lossy(&b).into_owned()
    }
}

/// The first 4,096 events of a scenario (a stopped watch ends the run at its first look):
/// the whole run path, built and stepped, in a bounded time.
fn run_briefly(sc: &scenario::Scenario) -> RunStatus {
    let watch = shoal::sim::Watch::stopped();
    let out = shoal::sim::World::new(sc).run_until_stopped(&mut shoal::metrics::NullSink, Some(&watch));
    out.summary.status
}

/// The readers that take files from users, on stable Rust: mutations of every bundled
/// scenario and sweep file and of a small MovingAI map and scenario list (`fuzz/seeds/`).
/// Each mutant is read or refused with an error, never a panic. `fuzz/` runs the same
/// readers under libFuzzer (docs/outputs.md, "Fuzzing").
#[test]
fn mutated_input_files_are_read_or_refused_never_a_panic() {
    let mut mutate = mutator();
    let (mut read, mut refused) = (0, 0);
    let mut tally = |ok: bool| if ok { read += 1 } else { refused += 1 };
    for path in crate::scenario_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        for _ in 0..150 {
            let m = mutate(&text);
            let ok = std::panic::catch_unwind(|| {
                if crate::is_sweep(&text) {
                    shoal::sweep::spec::load_text(&path, &m).is_ok()
                } else {
                    scenario::load_text(&path, &m, &[]).is_ok()
                }
            })
            .unwrap_or_else(|_| panic!("{} mutated to\n{m}\npanicked", path.display()));
            tally(ok);
        }
    }
    let seeds = repo().join("fuzz/seeds");
    let map_text = std::fs::read_to_string(seeds.join("tiny.map")).unwrap();
    let scen_text = std::fs::read_to_string(seeds.join("tiny.scen")).unwrap();
    for _ in 0..2000 {
        let (m, s) = (mutate(&map_text), mutate(&scen_text));
        let ok = std::panic::catch_unwind(|| {
            let p = std::path::Path::new("m");
            shoal::planner::GridMap::parse_map(p, &m)
                .and_then(|map| shoal::planner::parse_scen(p, &s, 3, &map))
                .is_ok()
        })
        .unwrap_or_else(|_| panic!("map\n{m}\nscen\n{s}\npanicked"));
        tally(ok);
    }
    // The mutants exercise both sides: some still read, most are refused.
    assert!(read > 100 && refused > 1000, "{read} read, {refused} refused");
}

/// The whole `run` path under mutation (the `run` fuzz target's stable twin, a fixed number
/// of mutants from a fixed seed): scenario text in, or a sweep file and its first run, and
/// every mutant that loads runs its first 4,096 events without a panic; the budget checked
/// at load bounds what building it may cost.
#[test]
fn mutated_scenarios_and_sweeps_run_briefly_or_are_refused_never_a_panic() {
    let mut mutate = mutator();
    let mut ran = 0;
    for path in crate::scenario_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        for _ in 0..20 {
            let m = mutate(&text);
            let status = std::panic::catch_unwind(|| {
                let sc = if crate::is_sweep(&text) {
                    let spec = shoal::sweep::spec::load_text(&path, &m).ok()?;
                    let first = spec.runs().next()?;
                    scenario::load(&spec.scenario, &first.overrides(&spec.set)).ok()?
                } else {
                    scenario::load_text(&path, &m, &[]).ok()?
                };
                Some(run_briefly(&sc))
            })
            .unwrap_or_else(|_| panic!("{} mutated to\n{m}\npanicked", path.display()));
            ran += status.is_some() as usize;
        }
    }
    assert!(ran > 50, "only {ran} mutants loaded");
}

#[test]
fn obstacles_that_are_empty_or_hold_an_agent_are_errors_naming_them() {
    let e = refused(
        "dpc-obstacles.toml",
        &["planner.obstacles=[[30.0, 20.0, 30.0, 40.0]]"],
    );
    let (key, allowed) = out_of_range(&e);
    assert!(
        key == "planner.obstacles[0]" && allowed.contains("x0 < x1"),
        "{e}"
    );
    let e = refused("dpc-obstacles.toml", &["planner.obstacles=[[30.0, 20.0, 34.0]]"]);
    assert!(
        matches!(e.kind(), ErrorKind::Shape { key, expected } if key == "planner.obstacles" && expected.contains("[[x0, y0, x1, y1], ...]")),
        "{e}"
    );
    // A box over the leader's start (12, 30).
    let e = refused(
        "dpc-obstacles.toml",
        &["planner.obstacles=[[10.0, 28.0, 14.0, 32.0]]"],
    );
    let (key, with, reason) = conflict(&e);
    assert!(
        key == "planner.obstacles" && with == "Leader" && reason.contains("Leader starts inside an obstacle"),
        "{e}"
    );
}

#[test]
fn a_margin_as_large_as_pi_is_out_of_range() {
    let e = refused("dpc-obstacles.toml", &["planner.pi_margin_m=18.0"]);
    assert_eq!(out_of_range(&e).0, "planner.pi_margin_m");
    // A margin that leaves less than the start's spacing makes the constraint unkeepable.
    let e = refused("dpc-obstacles.toml", &["planner.pi_margin_m=5.0"]);
    let (key, _, reason) = conflict(&e);
    assert!(
        key == "planner.pi_m"
            && reason.contains("less `planner.pi_margin_m` = 5")
            && reason.contains("AUV3 and AUV4"),
        "{e}"
    );
}
