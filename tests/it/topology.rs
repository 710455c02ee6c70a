//! Switching policies inside runs: the effective graph follows what agents hear.

use crate::{run, scenario, scenario_text};
use shoal::metrics::RunStatus;

#[test]
fn a_neighbour_silent_past_the_timeout_leaves_the_graph() {
    // A leader drives away from a follower that holds still; beyond the 60 m range its
    // beacons stop arriving, and one timeout after the last one the edge is gone.
    let sc = scenario_text(
        r#"
name = "leaving"
duration_s = 120.0
[vehicle]
model = "double-integrator"
[leader]
start = [0.0, 0.0]
destination = [200.0, 0.0]
speed_mps = 1.0
kp = 1.0
kd = 2.0
[[followers]]
start = [-5.0, 0.0]
offset = [-5.0, 0.0]
[topology]
policy = "range"
timeout_s = 3.0
[channel]
loss = "none"
mac = "none"
range_m = 60.0
[controller]
kp = 0.0
gamma = 0.0
k_avoid = 0.0
[output]
sample_period_s = 0.5
"#,
    );
    let (s, sink) = run(&sc);
    assert_eq!(s.status, RunStatus::Ok);
    let last = sink
        .deliveries
        .iter()
        .filter(|d| d.from == 0)
        .map(|d| d.sent_s)
        .fold(0.0, f64::max);
    assert!(
        last > 40.0 && last < 80.0,
        "the leader leaves range near 65 s: {last}"
    );
    for g in &sink.topology {
        if g.t_s > 1.5 && g.t_s < last {
            assert_eq!(g.edges, 1, "connected while heard, at {}", g.t_s);
        }
        if g.t_s > last + 3.0 {
            assert_eq!(
                (g.edges, g.components, g.lambda2),
                (0, 2, 0.0),
                "gone at {}",
                g.t_s
            );
        }
    }
    assert!(s.connected_fraction > 0.3 && s.connected_fraction < 0.7);
}

#[test]
fn every_policy_runs_the_lossy_scenario() {
    for p in ["fixed", "range", "hysteresis", "knn"] {
        let sc = scenario(
            "policy-lossy.toml",
            &[&format!("topology.policy={p}"), "duration_s=60"],
        );
        let (s, sink) = run(&sc);
        assert_eq!(s.status, RunStatus::Ok, "{p}");
        assert!(s.topology_switches > 0, "{p}: 30 % loss makes edges come and go");
        assert_eq!(
            s.topology_switches,
            sink.topology.iter().map(|g| g.switches as u64).sum::<u64>()
        );
    }
}

#[test]
fn hysteresis_thresholds_are_validated() {
    let err = shoal::scenario::load(
        &crate::repo().join("scenarios/policy-lossy.toml"),
        &["topology.policy=hysteresis".into(), "topology.pi_on_m=55".into()],
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("pi_on_m` < `topology.pi_off_m`"),
        "{err}"
    );
}
