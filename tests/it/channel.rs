//! Channel invariants on stationary nodes, where distances are known exactly.

use proptest::prelude::*;

use crate::{run, scenario_text};

/// Nodes that hold position: double integrators with all gains 0, a leader whose line
/// reference ends where it starts.
fn stationary(positions: &[(f64, f64)], range_m: f64) -> String {
    let mut s = format!(
        r#"
name = "stationary"
duration_s = 20.0
[vehicle]
model = "double-integrator"
[leader]
start = [{}, {}]
destination = [{}, {}]
kp = 0.0
kd = 0.0
[topology]
generator = "complete"
policy = "range"
[channel]
model = "range-disk"
range_m = {range_m}
[controller]
kp = 0.0
gamma = 0.0
k_avoid = 0.0
[beacon]
period_s = 1.0
jitter_s = 0.2
"#,
        positions[0].0, positions[0].1, positions[0].0, positions[0].1
    );
    for p in &positions[1..] {
        s += &format!("[[followers]]\nstart = [{}, {}]\noffset = [0, 0]\n", p.0, p.1);
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn nothing_is_heard_beyond_range_or_before_propagation_and_airtime(
        positions in proptest::collection::vec((-300.0..300.0f64, -300.0..300.0f64), 2..7),
        range_m in 50.0..400.0f64,
    ) {
        let sc = scenario_text(&stationary(&positions, range_m));
        let (s, sink) = run(&sc);
        prop_assert_eq!(s.status, "ok");
        let airtime = sc.channel.airtime(sc.beacon.bits).as_secs_f64();
        let mut in_range_pairs = 0;
        for k in 0..positions.len() {
            for l in 0..positions.len() {
                let d = (positions[k].0 - positions[l].0).hypot(positions[k].1 - positions[l].1);
                if k != l && d <= range_m { in_range_pairs += 1; }
            }
        }
        for d in &sink.deliveries {
            let (a, b) = (positions[d.from], positions[d.to]);
            let dist = (a.0 - b.0).hypot(a.1 - b.1);
            prop_assert!(dist <= range_m, "heard at {dist} m > {range_m} m");
            let earliest = dist / sc.channel.sound_speed_mps + airtime;
            prop_assert!(d.arrived_s - d.sent_s >= earliest - 1e-9);
        }
        // Every in-range pair hears beacons (about one per second for 20 s).
        prop_assert!(sink.deliveries.len() >= in_range_pairs * 15);
    }
}
