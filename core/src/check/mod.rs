//! `shoal check`: what a scenario sets up, and whether its gains satisfy the paper's bounds.

use std::fmt::Write;

use crate::scenario::Scenario;
use crate::topology::{self, Candidate, SwitchingPolicy, spectrum};

/// `observer.leader_accel_bound_mps2`'s default: the ū0 checked when the observer is off.
const DEFAULT_U0: f64 = 0.1;

fn list(v: &[f64]) -> String {
    // Round-off leaves ±1e−16 where the spectrum has its zero; print it as 0.
    v.iter()
        .map(|x| format!("{:.4}", if x.abs() < 5e-5 { 0.0 } else { *x }))
        .collect::<Vec<_>>()
        .join(", ")
}

pub fn report(sc: &Scenario) -> String {
    let mut o = String::new();
    let w = &mut o;
    let _ = writeln!(
        w,
        "scenario {} (seed {}, {} s, {} agents)",
        sc.name,
        sc.seed,
        sc.duration.as_secs_f64(),
        sc.agents.len()
    );
    let _ = writeln!(w, "agents:");
    const LISTED: usize = 20;
    if sc.agents.len() > LISTED {
        let _ = writeln!(w, "  (the first {LISTED} of {})", sc.agents.len());
    }
    for (k, a) in sc.agents.iter().enumerate().take(LISTED) {
        let role = if k == 0 {
            if sc.leader.is_virtual {
                "virtual leader"
            } else {
                "leader"
            }
        } else {
            "follower"
        };
        let _ = writeln!(
            w,
            "  {k:>3} {:<8} {role:<14} start ({:.2}, {:.2})  offset ({:.2}, {:.2})",
            a.name, a.start[0], a.start[1], a.offset[0], a.offset[1]
        );
    }
    let d = &sc.design;
    let edges: Vec<String> = if d.all_to_all {
        vec!["all pairs".into()]
    } else {
        d.edges.iter().map(|(k, l)| format!("{k}-{l}")).collect()
    };
    let _ = writeln!(
        w,
        "topology {}: follower edges {}; pinned to the leader: {:?}",
        sc.topology_name,
        edges.join(" "),
        d.pinned
    );
    if d.followers() > sc.lambda2_max_agents {
        let _ = writeln!(
            w,
            "spectral checks skipped: {} followers > output.lambda2_max_agents = {} (dense eigensolves grow as N^3; raise it to compute them)",
            d.followers(),
            sc.lambda2_max_agents
        );
    } else {
        spectral(w, sc);
    }
    let _ = writeln!(
        w,
        "channel {}: reach {:.1} m, airtime {:.3} s",
        sc.channel_name,
        sc.channel.reach_m(),
        sc.channel.airtime(sc.beacon.bits).as_secs_f64()
    );
    o
}

/// The designed graph's spectrum and every bound that depends on it.
fn spectral(w: &mut String, sc: &Scenario) {
    let d = &sc.design;
    let l_spec = spectrum(&d.follower_laplacian());
    let h_spec = spectrum(&d.pinned_laplacian());
    let lambda2 = l_spec.get(1).copied().unwrap_or(0.0).max(0.0);
    let _ = writeln!(w, "follower Laplacian L spectrum: {}", list(&l_spec));
    let _ = writeln!(
        w,
        "lambda2 = {lambda2:.4}{}",
        if lambda2 > 1e-9 {
            ""
        } else {
            "  (follower graph disconnected)"
        }
    );
    let _ = writeln!(w, "H = L + B spectrum: {}", list(&h_spec));
    // Theorem 1 is stated for ẍ = −L x − γ L ẋ. The law as built (Eq. 27) scales the
    // consensus term, γ's included, by kp and pins the leader: the same system with kp·H in
    // place of L, on the designed graph and on the one the policy builds at the start.
    let kp = sc.controller.gains.kp;
    let kp_h = d.pinned_laplacian() * kp;
    theorem_1(
        w,
        sc,
        "L (the paper's statement, designed graph)",
        &d.follower_laplacian(),
        1,
    );
    theorem_1(
        w,
        sc,
        &format!("kp H (the law as built, designed graph, kp = {kp})"),
        &kp_h,
        0,
    );
    let (built, links, one_way) = built_at_start(sc);
    theorem_1(
        w,
        sc,
        &format!(
            "kp H (the graph {} builds at the start: {links} links, {one_way} of them one way)",
            sc.policy.name()
        ),
        &(built * kp),
        0,
    );
    // Worst-case data delay: one beacon period of holding, airtime, and propagation at range.
    let reach = sc.channel.reach_m().min(max_start_distance(sc));
    let tau = sc.beacon.period.as_secs_f64()
        + sc.channel.airtime(sc.beacon.bits).as_secs_f64()
        + sc.channel.propagation(reach, 0.0, 0.0).as_secs_f64();
    let i0 = sc.estimator.gain;
    for (name, spec) in [("L", &l_spec), ("H", &h_spec)] {
        let lmax = spec.last().copied().unwrap_or(0.0);
        let limit = std::f64::consts::FRAC_PI_2 / lmax;
        let _ = writeln!(
            w,
            "estimator delay bound ({name}): i0*tau = {i0}*{tau:.3} = {:.4} < pi/(2 lambda_max) = {limit:.4} ({})",
            i0 * tau,
            pass(i0 * tau < limit)
        );
    }
    // Lemma 5: finite-time average consensus step sizes for the follower graph.
    let l = d.follower_laplacian();
    let steps = topology::finite_time_steps(&l, 1e-9);
    let _ = writeln!(
        w,
        "finite-time consensus (Lemma 5): D = {} steps, alpha_i = 1/lambda: {}; max |prod(I - alpha_i L) - 11'/N| = {:.3e}",
        steps.len(),
        list(&steps),
        topology::finite_time_residual(&l, &steps)
    );
    // Theorem 3: the fixed-time observer's gains and settling bound.
    let (beta, gamma, u0) = sc
        .observer
        .as_ref()
        .map(|o| (o.beta, o.gamma, o.leader_accel_bound_mps2))
        .unwrap_or(([1.0, 1.0], 1.5, DEFAULT_U0));
    match crate::control::observer::fixed_time_gains(&d.pinned_laplacian(), 1.0, u0, beta, gamma) {
        Some(g) => {
            let _ = writeln!(
                w,
                "fixed-time observer (Theorem 3, gamma {gamma}, beta {beta:?}, u0 {u0}): P = diag({}), p_bar = {:.4}, lambda_min(Q) = {:.4}, alpha = [{:.4}, {:.4}], t_1 = {:.1} s, t_2 = {:.1} s, T0 = {:.1} s",
                list(&g.p),
                g.p_bar,
                g.lambda_min_q,
                g.alpha[0],
                g.alpha[1],
                g.t_k[0],
                g.t_k[1],
                g.t0_s
            );
            // Theorem 3 assumes |u0| <= u0_bar: what the reference asks of the leader.
            let steps = (sc.duration.as_secs_f64() / sc.physics_dt.as_secs_f64()).ceil() as usize;
            let a_ref = (0..=steps)
                .map(|i| {
                    sc.leader
                        .reference
                        .at(i as f64 * sc.physics_dt.as_secs_f64())
                        .acc
                        .norm()
                })
                .fold(0.0, f64::max);
            let _ = writeln!(
                w,
                "observer premise (Theorem 3, |u0| <= u0 = {u0} m/s^2): the leader's reference accelerates at most {a_ref:.4} m/s^2 ({}); the leader's tracking and avoidance add to it, so check `leader_accel_max_mps2` in a run's summary.csv",
                pass(a_ref <= u0)
            );
        }
        None => {
            let _ = writeln!(
                w,
                "fixed-time observer: H = L + B is singular (no follower pinned to the leader?)"
            );
        }
    }
    if let Some((radius, why)) = sc.policy.initial_radius(sc.channel.reach_m()) {
        // The graph the initial geometry gives: agents closer than the radius hear and use
        // each other (the leader's edges count once, undirected).
        let n = sc.agents.len();
        let mut edges = Vec::new();
        for a in 0..n {
            for b in a + 1..n {
                if start_distance(sc, a, b) <= radius {
                    edges.push((a, b));
                }
            }
        }
        let spec = spectrum(&topology::laplacian(n, &edges));
        let _ = writeln!(
            w,
            "initial geometry graph ({why} {radius:.1} m, all {n} agents): {} edges, {} component(s), spectrum: {}",
            edges.len(),
            topology::components(n, &edges),
            list(&spec)
        );
    }
}

/// Theorem 3's premise against what a run's leader did (`leader_accel_max_mps2` of its
/// summary): the fixed-time bound T0 holds only if the leader's acceleration stayed within ū0.
pub fn premise_in_run(sc: &Scenario, leader_accel_max_mps2: f64) -> String {
    let u0 = sc
        .observer
        .as_ref()
        .map_or(DEFAULT_U0, |o| o.leader_accel_bound_mps2);
    let held = leader_accel_max_mps2 <= u0;
    format!(
        "observer premise in the run (Theorem 3, |u0| <= u0 = {u0} m/s^2): the leader accelerated at most {leader_accel_max_mps2:.4} m/s^2 ({}{})",
        pass(held),
        if held {
            ""
        } else {
            ": the observer's fixed-time bound T0 does not apply to this run"
        }
    )
}

fn pass(ok: bool) -> &'static str {
    if ok { "pass" } else { "FAIL" }
}

/// Theorem 1's condition on M's spectrum (topology::gamma_bounds; `zeros` eigenvalues at 0
/// allowed), stated for what the spectrum is: real (any γ > 0) or complex (γ above a bound).
fn theorem_1(w: &mut String, sc: &Scenario, what: &str, m: &nalgebra::DMatrix<f64>, zeros: usize) {
    let gamma = sc.controller.gains.gamma;
    let Some(eigs) = topology::complex_spectrum(m) else {
        let _ = writeln!(
            w,
            "Theorem 1 on {what}: the eigenvalue solver did not converge (not checked)"
        );
        return;
    };
    let b = topology::gamma_bounds(&eigs, zeros);
    let condition = match b.exact {
        None if zeros == 1 => {
            "no spanning tree (another zero eigenvalue or Re <= 0): no gamma converges (FAIL)".to_string()
        }
        None => {
            "a follower without a path to the leader (an eigenvalue with Re <= 0): no gamma converges (FAIL)"
                .to_string()
        }
        Some(_) if b.real => format!(
            "spectrum real, so any gamma > 0 converges: gamma = {gamma} ({})",
            pass(gamma > 0.0)
        ),
        Some(x) => format!(
            "spectrum complex, so gamma > {x:.4} is needed: gamma = {gamma} ({})",
            pass(gamma > x)
        ),
    };
    // The paper's bound presumes a graph that converges at all.
    let paper = match b.exact {
        Some(_) => format!(
            "; the paper's sufficient bound max sqrt(2/Re lambda) = {:.4} ({})",
            b.paper,
            if gamma > b.paper {
                "met"
            } else {
                "not met, not needed"
            }
        ),
        None => String::new(),
    };
    let _ = writeln!(
        w,
        "Theorem 1 on {what}: eigenvalues {}; {condition}{paper}",
        complex_list(&eigs)
    );
}

fn complex_list(v: &[nalgebra::Complex<f64>]) -> String {
    let round = |x: f64| if x.abs() < 5e-5 { 0.0 } else { x };
    v.iter()
        .map(|z| match round(z.im) {
            0.0 => format!("{:.4}", round(z.re)),
            im => format!(
                "{:.4}{}{:.4}i",
                round(z.re),
                if im < 0.0 { "-" } else { "+" },
                im.abs()
            ),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The graph the scenario's policy builds from the starting positions, as H = L + B: each
/// follower decides over every agent within the channel's reach, all data fresh. Also its
/// links (a_kl = 1, the leader's included) and how many of them run one way only.
fn built_at_start(sc: &Scenario) -> (nalgebra::DMatrix<f64>, usize, usize) {
    let n = sc.agents.len();
    let reach = sc.channel.reach_m();
    let mut uses = vec![vec![false; n]; n];
    for (k, row) in uses.iter_mut().enumerate().skip(1) {
        let mut candidates: Vec<Candidate> = (0..n)
            .filter(|&l| l != k && start_distance(sc, k, l) <= reach)
            .map(|l| Candidate {
                from: l,
                age: crate::engine::SimTime::ZERO,
                distance_m: start_distance(sc, k, l),
                designed: sc.design.designed(k, l),
                was_used: false,
                used: false,
            })
            .collect();
        sc.policy.select(&mut candidates);
        for c in candidates.iter().filter(|c| c.used) {
            row[c.from] = true;
        }
    }
    let links = uses.iter().flatten().filter(|u| **u).count();
    // A follower's link to the leader runs one way by design (the leader listens to no one).
    let one_way = (1..n)
        .flat_map(|k| (1..n).map(move |l| (k, l)))
        .filter(|&(k, l)| uses[k][l] && !uses[l][k])
        .count();
    (topology::pinned_laplacian(n, |k, l| uses[k][l]), links, one_way)
}

/// Distance between two agents' starting positions, depth included.
fn start_distance(sc: &Scenario, a: usize, b: usize) -> f64 {
    let (p, q) = (&sc.agents[a], &sc.agents[b]);
    ((p.start[0] - q.start[0]).powi(2) + (p.start[1] - q.start[1]).powi(2) + (p.depth_m - q.depth_m).powi(2))
        .sqrt()
}

fn max_start_distance(sc: &Scenario) -> f64 {
    let mut best = 0.0_f64;
    for a in &sc.agents {
        for b in &sc.agents {
            best = best.max(((a.start[0] - b.start[0]).powi(2) + (a.start[1] - b.start[1]).powi(2)).sqrt());
        }
    }
    best
}
