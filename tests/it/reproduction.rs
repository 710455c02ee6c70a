//! results/paper/REPRODUCTION.md's numbers on shoal's side, written from runs of the bundled
//! scenarios: each table or sentence sits between `<!-- begin:NAME` and `<!-- end:NAME -->`,
//! and this test fails when one no longer matches the code (`SHOAL_BLESS=1 cargo test
//! reproduction` rewrites them; say why in the commit). The DPC, force-form and observer
//! premise blocks are written by `tests/it/readme.rs`, beside README's.

use shoal::metrics::{AgentSample, Summary};
use shoal::topology::{self, spectrum};

use crate::golden::grouped;
use crate::readme::{bless_or_compare, sig2, with_block};
use crate::{repo, run, scenario};

/// One decimal, as the paper's tables give positions.
fn d1(x: f64) -> String {
    format!("{:.1}", if x.abs() < 0.05 { 0.0 } else { x })
}

fn at(samples: &[AgentSample], t: f64, k: usize) -> AgentSample {
    *samples
        .iter()
        .find(|a| a.agent == k && (a.t_s - t).abs() < 1e-9)
        .expect("sampled")
}

/// The formation experiment's table: the paper's column as printed, shoal's from a run.
fn formation_block() -> String {
    let sc = scenario("paper-formation.toml", &[]);
    let (s, sink) = run(&sc);
    let a = &sink.agents;
    let l = spectrum(&sc.design.follower_laplacian());
    let spec: Vec<String> = l.iter().map(|x| format!("{:.4}", x.abs())).collect();
    let pos = |k: usize| {
        [25.0, 50.0, 75.0, 100.0]
            .map(|t| {
                let p = at(a, t, k);
                format!("({}, {})", d1(p.x_m), d1(p.y_m))
            })
            .join(" / ")
    };
    // The largest per-axis tracking error of any follower from 40 s on.
    let after = |t0: f64| {
        a.iter()
            .filter(|x| x.agent > 0 && x.t_s >= t0)
            .map(|x| (x.x_m - x.ref_x_m).abs().max((x.y_m - x.ref_y_m).abs()))
            .fold(0.0, f64::max)
    };
    let at0: Vec<String> = (0..sc.agents.len())
        .map(|k| {
            let p = at(a, 0.0, k);
            format!(
                "{} {} / {}",
                sc.agents[k].name,
                d1(p.x_m - p.ref_x_m),
                d1(p.y_m - p.ref_y_m)
            )
        })
        .collect();
    let worst = |t: f64| {
        a.iter()
            .filter(|x| x.agent > 0 && (x.t_s - t).abs() < 1e-9)
            .map(|x| (x.x_m - x.ref_x_m).hypot(x.y_m - x.ref_y_m))
            .fold(0.0, f64::max)
    };
    format!(
        "| what | the paper | shoal (`paper-formation.toml`, BlueROV2, ideal channel, 1 Hz beacons) |\n\
         |---|---|---|\n\
         | Laplacian spectrum of the follower graph | {{0, 1.382, 2.382, 3.618, 4.618}} | {} (`shoal check`; exactly (5∓√5)/2, (7∓√5)/2 for the house graph) |\n\
         | formation reached | \"at 100 s\" (Fig. 5) | largest tracking error {} m at 100 s; the slot error settles below {} m at {} s (docs/paper.md's paper-formation table has 25–200 s); `formation/snapshots.png` |\n\
         | positions at 25 / 50 / 75 / 100 s (Table 2) | leader (30, 23) / (25, 36) / (28, 29) / (26, 32); AUV1 (37, 25) / (22, 33) / (29, 32) / (27, 34) | leader {}; AUV1 {} |\n\
         | tracking errors settle | \"after about 40 s\" (Table 3, Figs. 7–8) | every follower's error is below {} m per axis from 40 s on and below {} m from 100 s on (`formation/tracking_error_x.png`, `_y.png`) |\n\
         | tracking error at 0 s (Table 3), x / y | Leader 21 / 7, AUV1 20 / 28, AUV2 −19 / 27.7, AUV3 −19 / 27.7, AUV4 −20 / 15, AUV5 6 / −12 | {} |\n\
         | collisions | none | {}; closest approach {} m (safe distance r = {} m) |\n",
        spec.join(", "),
        sig2(worst(100.0)),
        sc.metrics.settle_threshold_m,
        s.settle_time_s,
        pos(0),
        pos(1),
        sig2(after(40.0)),
        sig2(after(100.0)),
        at0.join(", "),
        if s.collisions == 0 {
            "none".to_string()
        } else {
            s.collisions.to_string()
        },
        sig2(s.min_separation_m),
        sc.controller.avoidance.safe_m,
    )
}

/// The sinusoid experiment's row.
fn sinusoid_block() -> String {
    let x = crate::readme::sinusoid();
    format!(
        "| what | the paper | shoal (`paper-sinusoid.toml`, double integrators, a ≤ 5 m/s², virtual leader on y = 20 sin(2πt/120) at 1 m/s) |\n\
         |---|---|---|\n\
         | initial follower positions | (−70, −200), (−25, 250), (−20, 270), (−50, 124), (−100, 300) | the same |\n\
         | followers track the leader | \"after 20 s\" | mean tracking error {:.2} m over 20–200 s, {:.2} m over 60–200 s; the formation error stays below {} m from {} s on |\n\n\
         From up to {:.0} m away, arriving within 20 s needs over {:.0} m/s: no AUV does that, so the\n\
         experiment is reproduced with point masses; the paper gives neither the path nor the\n\
         formation, and shoal's are written in the scenario.\n",
        x.mean_20_m,
        x.mean_60_m,
        x.threshold_m,
        x.settle_s,
        x.farthest_m,
        (x.farthest_m / 20.0).floor(),
    )
}

/// `x` rounded to a whole number, with thousands separated.
fn grouped_f(x: f64) -> String {
    grouped(x.round() as u64)
}

/// The remaining pieces' table: control cost, finite-time consensus, the observer.
fn pieces_block() -> String {
    let lossy = "channel.file=\"../channel-models/bernoulli.toml\"";
    let summary = |set: &[&str]| -> Summary { run(&scenario("paper-formation.toml", set)).0 };
    let (ideal, loss) = (summary(&[]), summary(&[lossy]));
    let (ft, ft_loss) = (
        summary(&["consensus.finite_time=true"]),
        summary(&["consensus.finite_time=true", lossy]),
    );
    let (obs, obs_ctl) = (
        summary(&["observer.enabled=true"]),
        summary(&["observer.enabled=true", "observer.use_for_control=true"]),
    );
    let sc = scenario("paper-formation.toml", &["observer.enabled=true"]);
    let l = sc.design.follower_laplacian();
    let steps = topology::finite_time_steps(&l, 1e-9);
    let residual = topology::finite_time_residual(&l, &steps);
    let o = sc.observer.as_ref().expect("observer on");
    let g = &o.gains;
    let alphas: Vec<String> = steps.iter().map(|a| format!("{a:.4}")).collect();
    let p: Vec<String> = g.p.iter().map(|x| format!("{x:.2}")).collect();
    format!(
        "| piece | what the paper claims | what shoal measures | command |\n|---|---|---|---|\n\
         | Control cost, Eq. 14: J = ½ Σ_k ∫ (e_kᵀQe_k + T_kᵀFT_k) dt, e_k = η_kd − η̂_k | J is the index the formation law is designed against; no value is reported | Q = F = I, BlueROV2 forces in N: J = {} and ∫Σ‖T‖² dt = {} N²·s on the ideal channel; under 30 % Bernoulli loss J = {} and effort {} ({:.1}× and {:.1}×: the energy price of the lossy channel) | `cargo run --release -- run scenarios/paper-formation.toml [--set channel.file=../channel-models/bernoulli.toml]` → `control_cost`, `control_effort` |\n\
         | Finite-time average consensus, Lemma 5 (Eq. 19–23): with α_i = 1/λ_(i+1) over the D distinct nonzero eigenvalues, ∏(I − α_i L) = (1/N)11ᵀ | exact average in D steps | house graph: D = {}, α = {}, max \\|∏(I − α_i L) − 11ᵀ/N\\| = {:.1e} (a unit test also checks a 6-node path to 10⁻⁹). Run over the network, one step per round of beacons: on the ideal channel the followers end {} m from the exact average of their positions; under 30 % loss {} neighbour values come from an older round and the followers end {} m from the average — the factorisation has no slack for a lost packet | `shoal check scenarios/paper-formation.toml`; `cargo run --release -- run scenarios/paper-formation.toml --set consensus.finite_time=true [--set channel.file=../channel-models/bernoulli.toml]` → `ftc_error_m`, `ftc_stale` |\n\
         | Fixed-time leader observer, Theorem 3 (Eq. 34–52): gains α_k of Eq. 48–49 make S = {{Σ\\|z\\| ≤ 1}} attractive in a time bounded by T0 = Σ t_k, independent of the initial error | settling within T0 | house graph with AUV1 pinned, γ = {}, β = ({}, {}), ū0 = {} m/s²: P = diag({}), p̄ = {:.3}, λ_min(Q) = {:.3}, α = ({:.2}, {:.2}), T0 = {:.0} s (t_1 = {:.0} s, t_2 = {:.0} s). Fed by 1 Hz beacons on the ideal channel, the followers' error on the leader's position falls below 10⁻³ m for good at {} s ({} m at {} s) — inside T0, though T0 here assumes a ū0 the leader breaks (see below). Used by the followers in place of Eq. 27 (track the observed leader plus the offset), the formation settles at {} s instead of {} s | `shoal check scenarios/paper-formation.toml`; `cargo run --release -- run scenarios/paper-formation.toml --set observer.enabled=true [--set observer.use_for_control=true]` → `observer_error_final_m`, `observer_settle_s`, `observer_t0_s` |\n",
        grouped_f(ideal.control_cost),
        grouped_f(ideal.control_effort),
        grouped_f(loss.control_cost),
        grouped_f(loss.control_effort),
        loss.control_cost / ideal.control_cost,
        loss.control_effort / ideal.control_effort,
        steps.len(),
        alphas.join(", "),
        residual,
        if ft.ftc_error_m < 1e-6 {
            format!("{:.0e}", ft.ftc_error_m)
        } else {
            sig2(ft.ftc_error_m)
        },
        ft_loss.ftc_stale,
        sig2(ft_loss.ftc_error_m),
        g.gamma,
        g.beta[0],
        g.beta[1],
        o.leader_accel_bound_mps2,
        p.join(", "),
        g.p_bar,
        g.lambda_min_q,
        g.alpha[0],
        g.alpha[1],
        g.t0_s,
        g.t_k[0],
        g.t_k[1],
        obs.observer_settle_s,
        sig2(obs.observer_error_final_m),
        sc.duration_s,
        obs_ctl.settle_time_s,
        ideal.settle_time_s,
    )
}

/// The choices where the paper is silent that come with a number from a run.
fn choices_block() -> String {
    let sc = scenario("paper-formation.toml", &[]);
    let h = spectrum(&sc.design.pinned_laplacian());
    let l = spectrum(&sc.design.follower_laplacian());
    let report = shoal::app::check::report(&sc);
    let delay = report
        .lines()
        .find(|l| l.starts_with("estimator delay bound (L)"))
        .expect("check states the delay bound")
        .to_string();
    let two = run(&scenario("paper-formation.toml", &["topology.pinned=[1,3]"])).0;
    format!(
        "- Gains: consensus kp {} and γ {} (the paper's bound asks γ > {:.3}), estimator i0 {} (`shoal check`:\n\
         \x20 `{delay}`), leader PD {} / {}, reference speed {} m/s; R = {} m (below the closest slot\n\
         \x20 spacing), r = {} m.\n\
         - Which follower hears the leader: AUV1 (degree 3 in the house graph). λ_min(H) = {:.3}\n\
         \x20 then sets the slowest mode; pinning AUV1 and AUV3 settles at {} s.\n",
        sc.controller.gains.kp,
        sc.controller.gains.gamma,
        l.iter()
            .filter(|x| **x > 1e-9)
            .map(|x| (2.0 / x).sqrt())
            .fold(0.0, f64::max),
        sc.estimator.gain,
        sc.leader.gains.kp,
        sc.leader.gains.kd,
        match &sc.leader.reference {
            shoal::control::Reference::Path { speed_mps, .. } => *speed_mps,
            _ => f64::NAN,
        },
        sc.controller.avoidance.detect_m,
        sc.controller.avoidance.safe_m,
        h[0],
        two.settle_time_s,
    )
}

#[test]
fn reproduction_blocks_match_the_code() {
    let path = repo().join("results/paper/REPRODUCTION.md");
    let text = std::fs::read_to_string(&path).expect("REPRODUCTION.md");
    let now = with_block(&text, "repro-formation", &formation_block());
    let now = with_block(&now, "repro-sinusoid", &sinusoid_block());
    let now = with_block(&now, "repro-pieces", &pieces_block());
    let now = with_block(&now, "repro-choices", &choices_block());
    bless_or_compare(&path, &text, &now);
}
