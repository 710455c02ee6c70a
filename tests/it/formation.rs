//! The paper's experiments on the ideal channel (issue 2's acceptance criteria).

use crate::{run, scenario};
use shoal::metrics::RunStatus;

#[test]
fn paper_formation_reaches_its_slots_without_collision() {
    let sc = scenario("paper-formation.toml", &[]);
    let (s, _) = run(&sc);
    assert_eq!(s.status, RunStatus::Ok, "{}", s.error);
    assert!(
        s.formation_error_final_m < 0.1,
        "formation error {}",
        s.formation_error_final_m
    );
    assert_eq!(s.collisions, 0);
    assert!(
        s.min_separation_m > sc.controller.avoidance.safe_m,
        "min separation {} below r = {}",
        s.min_separation_m,
        sc.controller.avoidance.safe_m
    );
    assert!(
        s.leader_goal_error_m < 0.5,
        "leader goal error {}",
        s.leader_goal_error_m
    );
    assert!(s.settle_time_s.is_finite() && s.settle_time_s < sc.duration.as_secs_f64());
    assert_eq!(s.pdr(), 1.0, "the ideal channel loses nothing");
}

#[test]
fn paper_sinusoid_tracking_error_decays() {
    let sc = scenario("paper-sinusoid.toml", &[]);
    let (s, sink) = run(&sc);
    assert_eq!(s.status, RunStatus::Ok, "{}", s.error);
    let mean_err = |from: f64, to: f64| {
        let e: Vec<f64> = sink
            .agents
            .iter()
            .filter(|a| a.agent != 0 && a.t_s >= from && a.t_s < to)
            .map(|a| (a.x_m - a.ref_x_m).hypot(a.y_m - a.ref_y_m))
            .collect();
        e.iter().sum::<f64>() / e.len() as f64
    };
    let start = mean_err(0.0, 1.0);
    let late = mean_err(100.0, 200.0);
    assert!(start > 100.0, "followers start far from the path: {start}");
    assert!(late < 1.0, "mean tracking error after 100 s: {late}");
    assert!(mean_err(20.0, 200.0) < start / 10.0);
    assert_eq!(s.pdr(), 1.0, "the ideal channel loses nothing");
}

#[test]
fn estimates_converge_to_a_common_offset() {
    // Eq. 17–18: with a connected graph the estimation errors reach consensus. The leader
    // anchors (it corrects nothing), so the common offset is the leader's own fix error.
    let sc = scenario(
        "paper-formation.toml",
        &["estimator.initial_error_m=2.0", "duration_s=200", "seed=7"],
    );
    let (s, sink) = run(&sc);
    assert_eq!(s.status, RunStatus::Ok);
    let offsets_at = |t: f64| -> Vec<(f64, f64)> {
        sink.agents
            .iter()
            .filter(|a| a.t_s == t)
            .map(|a| (a.xhat_m - a.x_m, a.yhat_m - a.y_m))
            .collect()
    };
    let spread = |v: &[(f64, f64)]| {
        let mut worst = 0.0_f64;
        for a in v {
            for b in v {
                worst = worst.max((a.0 - b.0).hypot(a.1 - b.1));
            }
        }
        worst
    };
    let first = offsets_at(0.0);
    let last = offsets_at(200.0);
    assert_eq!(last.len(), 6);
    assert!(spread(&first) > 1.0, "initial fixes differ: {}", spread(&first));
    assert!(
        spread(&last) < 0.05,
        "errors reach a common offset: {}",
        spread(&last)
    );
    let leader = last[0];
    assert!(
        leader.0.hypot(leader.1) > 0.1,
        "the common offset is the leader's fix error"
    );
}

#[test]
fn naive_held_data_is_worse_than_time_aligned() {
    // ARCHITECTURE.md §4: feeding held data into the continuous correction biases the estimates
    // while vehicles move; time alignment is the default for that reason.
    let aligned = run(&scenario("paper-formation.toml", &[])).0;
    let naive = run(&scenario("paper-formation.toml", &["estimator.time_align=false"])).0;
    assert!(naive.min_separation_m < aligned.min_separation_m);
}

#[test]
fn the_scaling_scenarios_keep_neighbourhoods_bounded() {
    // Every follower hears its lattice neighbours within 15 m and no more, whatever N.
    for n in [10usize, 100] {
        let sc = scenario(&format!("scale-{n}.toml"), &["duration_s=60"]);
        assert_eq!(sc.agents.len(), n);
        let (s, _) = run(&sc);
        assert_eq!(s.status, RunStatus::Ok);
        let heard_per_agent_per_beacon = s.packets_delivered as f64 / (n as f64 * 60.0);
        assert!(heard_per_agent_per_beacon < 9.0, "{heard_per_agent_per_beacon}");
        assert_eq!(s.collisions, 0);
    }
}

/// `placement.jitter_m`: the starts as written at 0; within ±jitter of them otherwise, the
/// same for the same seed and different for another (what a seed study varies).
#[test]
fn placement_jitter_moves_the_starts_by_the_seed() {
    let starts = |set: &[&str]| -> Vec<[f64; 2]> {
        crate::scenario("paper-formation.toml", set)
            .agents
            .iter()
            .map(|a| a.start)
            .collect()
    };
    let written = starts(&[]);
    assert_eq!(written, starts(&["placement.jitter_m=0", "seed=7"]));
    let a = starts(&["placement.jitter_m=2", "seed=7"]);
    assert_eq!(a, starts(&["placement.jitter_m=2", "seed=7"]));
    assert_ne!(a, starts(&["placement.jitter_m=2", "seed=8"]));
    assert_eq!(a[0], written[0], "the leader keeps its start");
    for (p, q) in a.iter().zip(&written).skip(1) {
        assert!(
            p != q && (p[0] - q[0]).abs() < 2.0 && (p[1] - q[1]).abs() < 2.0,
            "{p:?} from {q:?}"
        );
    }
}

/// Every bundled scenario's header says what its seed varies (a `# Seed:` line before its
/// first key), so a seed study's reader knows what its spread covers.
#[test]
fn every_bundled_scenario_says_what_its_seed_varies() {
    for path in crate::scenario_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        if path.extension().is_none_or(|x| x != "toml") || crate::is_sweep(&text) {
            continue;
        }
        let header: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
        assert!(
            header.iter().any(|l| l.starts_with("# Seed: ")),
            "{}: no `# Seed:` line in its header",
            path.display()
        );
    }
}
