//! The paper's remaining pieces: control cost (Eq. 14), finite-time consensus (Lemma 5) and
//! the fixed-time leader observer (Theorem 3).

use crate::{run, scenario, scenario_text};

#[test]
fn control_cost_of_an_uncontrolled_follower_with_a_constant_error() {
    // A leader holding its start, a follower 5 m from its slot with every gain 0: the force
    // stays 0 and e = (3, 4) for the whole run, so J = ½·|e|²·T = ½·25·40 = 500.
    let sc = scenario_text(
        r#"
name = "cost"
duration_s = 40.0
[vehicle]
model = "double-integrator"
[leader]
start = [0.0, 0.0]
destination = [0.0, 0.0]
kp = 0.0
kd = 0.0
[[followers]]
start = [10.0, 0.0]
offset = [13.0, 4.0]
[controller]
kp = 0.0
gamma = 0.0
k_avoid = 0.0
"#,
    );
    let (s, _) = run(&sc);
    assert!((s.control_cost - 500.0).abs() < 1e-6, "{}", s.control_cost);
    assert_eq!(s.control_effort, 0.0);
    // Q scales the error part.
    let mut sc2 = sc.clone();
    sc2.metrics.cost_q = [2.0, 2.0];
    assert!((run(&sc2).0.control_cost - 1000.0).abs() < 1e-6);
}

#[test]
fn a_lossy_channel_raises_the_control_cost() {
    let ideal = run(&scenario("paper-formation.toml", &[])).0;
    let lossy = run(&scenario(
        "paper-formation.toml",
        &["channel.file=../channel-models/bernoulli.toml"],
    ))
    .0;
    assert!(ideal.control_cost > 0.0 && ideal.control_effort > 0.0);
    assert!(lossy.control_cost > ideal.control_cost);
}

#[test]
fn finite_time_consensus_is_exact_on_the_ideal_channel_and_breaks_with_loss() {
    let on = "consensus.finite_time=true";
    let ideal = run(&scenario("paper-formation.toml", &[on, "duration_s=30"])).0;
    assert!(
        ideal.feature("ftc_error_m").unwrap() < 1e-9,
        "D = 4 rounds give the exact average: {}",
        ideal.feature("ftc_error_m").unwrap()
    );
    assert_eq!(ideal.feature("ftc_stale").unwrap(), 0.0);
    let lossy = run(&scenario(
        "paper-formation.toml",
        &[
            on,
            "duration_s=30",
            "channel.file=../channel-models/bernoulli.toml",
        ],
    ))
    .0;
    assert!(
        lossy.feature("ftc_stale").unwrap() > 0.0 && lossy.feature("ftc_error_m").unwrap() > 1e-3,
        "{} {}",
        lossy.feature("ftc_stale").unwrap(),
        lossy.feature("ftc_error_m").unwrap()
    );
}

#[test]
fn the_fixed_time_observer_settles_before_its_bound_on_the_ideal_channel() {
    let sc = scenario("paper-formation.toml", &["observer.enabled=true"]);
    let (s, _) = run(&sc);
    assert!(s.feature("observer_t0_s").unwrap().is_finite());
    assert!(
        s.feature("observer_error_final_m").unwrap() < 1e-3,
        "{}",
        s.feature("observer_error_final_m").unwrap()
    );
    assert!(
        s.feature("observer_settle_s").unwrap() < s.feature("observer_t0_s").unwrap(),
        "settled at {} s, T0 = {} s",
        s.feature("observer_settle_s").unwrap(),
        s.feature("observer_t0_s").unwrap()
    );
    // Used for control instead of Eq. 27, it still brings the formation home.
    let c = run(&scenario(
        "paper-formation.toml",
        &["observer.enabled=true", "observer.use_for_control=true"],
    ))
    .0;
    assert!(c.formation_error_final_m < 0.1 && c.collisions == 0);
}

/// Theorem 3's premise: `shoal check` states what the reference asks of the leader, and the
/// run measures what the leader did; on the paper formation the two disagree.
#[test]
fn the_observer_premise_is_checked_against_the_reference_and_measured_in_the_run() {
    let sc = crate::scenario("paper-formation.toml", &["observer.enabled=true"]);
    let report = shoal::check::report(&sc);
    let line = report
        .lines()
        .find(|l| l.starts_with("observer premise"))
        .expect("check states the premise");
    // A straight line at constant speed asks for no acceleration.
    assert!(line.contains("at most 0.0000 m/s^2 (pass)"), "{line}");
    let (s, _) = crate::run(&sc);
    let u0 = sc.observer.as_ref().unwrap().leader_accel_bound_mps2;
    assert!(
        s.leader_accel_max_mps2 > u0,
        "the leader's avoidance breaks ū0: {}",
        s.leader_accel_max_mps2
    );
    // ... and the run's own check says so: T0 does not hold for this run.
    let line = shoal::check::premise_in_run(&sc, s.leader_accel_max_mps2);
    assert!(
        line.contains("(FAIL: the observer's fixed-time bound T0 does not apply"),
        "{line}"
    );
    assert!(shoal::check::premise_in_run(&sc, 0.05).ends_with("0.0500 m/s^2 (pass)"));
    // The sinusoid's reference asks A·ω² = 20·(2π/120)² ≈ 0.055 m/s², below an ū0 of 0.1.
    let sin = crate::scenario("paper-sinusoid.toml", &["observer.enabled=true"]);
    let line = shoal::check::report(&sin)
        .lines()
        .find(|l| l.starts_with("observer premise"))
        .map(str::to_string)
        .expect("check states the premise");
    assert!(line.contains("at most 0.0548 m/s^2 (pass)"), "{line}");
}

/// `observer.start = "offset"`: every follower's first leader estimate is
/// `observer.initial_error_m` from the leader's true start; two seconds later a kilometre's
/// error is still hundreds of metres, a metre's less than one.
#[test]
fn the_observer_can_start_a_given_distance_from_the_leader() {
    let error = |e: &str| {
        let set = [
            "observer.enabled=true",
            "observer.start=\"offset\"",
            &format!("observer.initial_error_m={e}"),
            "duration_s=2",
        ];
        crate::run(&crate::scenario("paper-formation.toml", &set))
            .0
            .feature("observer_error_final_m")
            .unwrap()
    };
    let (near, far) = (error("1"), error("1000"));
    assert!(near < 1.0 && far > 300.0 && far < 1000.0, "{near} {far}");
}
