//! Which features a run has: one line per feature, in the order their hooks run. The only
//! file that names them all (feature.rs holds the interface, each feature its own file).

use crate::scenario::Scenario;

use super::feature::Feature;
use super::paper::{FiniteTime, Observer};
use super::planning::Planning;

/// The features a scenario asks for, in the order their hooks run.
pub(super) fn features(sc: &Scenario) -> Vec<Box<dyn Feature>> {
    let mut fs: Vec<Box<dyn Feature>> = Vec::new();
    if let Some(ps) = &sc.planner {
        fs.push(Box::new(Planning::new(sc, ps)));
    }
    if let Some(o) = &sc.observer {
        fs.push(Box::new(Observer::new(sc, o)));
    }
    if sc.finite_time.is_some() {
        fs.push(Box::new(FiniteTime::new(sc)));
    }
    fs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::V2;
    use crate::engine::{Scheduler, SimTime};
    use crate::metrics::NullSink;
    use crate::metrics::Summary;
    use crate::scenario::bundled;
    use crate::sim::Event;
    use crate::sim::World;
    use crate::sim::feature::{Cx, absent};
    use crate::sim::payload::Payload;

    /// Runs `f` on a context over a fresh world's agents at `now_s`.
    fn with_cx<R>(sc: &Scenario, now_s: f64, f: impl FnOnce(&mut Cx<'_>) -> R) -> (R, Vec<usize>, usize) {
        let w = World::new(sc);
        let mut sched = Scheduler::with_capacity(4);
        let mut cx = Cx {
            sc,
            now: SimTime::from_secs_f64(now_s),
            agents: &w.agents,
            sched: &mut sched,
            sink: &mut NullSink,
            recontrol: Vec::new(),
        };
        let r = f(&mut cx);
        let recontrol = cx.recontrol;
        (r, recontrol, sched.pending())
    }

    #[test]
    fn a_run_has_the_features_its_scenario_asks_for() {
        let count = |name, set: &[&str]| features(&bundled(name, set)).len();
        assert_eq!(count("paper-formation.toml", &[]), 0);
        assert_eq!(count("paper-dpc.toml", &[]), 1);
        let both = ["observer.enabled=true", "consensus.finite_time=true"];
        assert_eq!(count("paper-formation.toml", &both), 2);
        // Without them the summary says not a number, not zero.
        let mut s = Summary::default();
        absent(&mut s);
        assert!(s.ftc_error_m.is_nan() && s.observer_t0_s.is_nan() && s.pi_broken_s.is_nan());
        assert_eq!(s.ftc_stale, 0);
    }

    #[test]
    fn the_observer_steers_only_when_asked_and_carries_its_estimate() {
        for (use_for_control, steers) in [("false", false), ("true", true)] {
            let sc = bundled(
                "paper-formation.toml",
                &[
                    "observer.enabled=true",
                    &format!("observer.use_for_control={use_for_control}"),
                ],
            );
            let fs = features(&sc);
            let now = SimTime::ZERO;
            assert_eq!(fs[0].reference(&sc, 2, now).is_some(), steers);
            assert!(
                fs[0].reference(&sc, 0, now).is_none(),
                "the leader keeps its own reference"
            );
            let mut c = Payload::default();
            fs[0].carry(2, &mut c);
            // Followers start knowing nothing of the leader: their own position, at rest.
            assert_eq!(
                c.extras.observed,
                Some((V2::from(sc.agents[2].start), V2::zeros()))
            );
            assert!(!fs[0].shapes_views() && fs[0].listens(2));
        }
    }

    #[test]
    fn finite_time_consensus_owns_its_rounds() {
        let sc = bundled("paper-formation.toml", &["consensus.finite_time=true"]);
        let mut fs = features(&sc);
        let (mine, _, _) = with_cx(&sc, 0.0, |cx| fs[0].handle(Event::PlanRound, cx));
        assert!(!mine, "not its event");
        let mut c = Payload::default();
        fs[0].carry(1, &mut c);
        assert_eq!(c.extras.consensus, None, "nothing to share before round 0");
        // Round 0 takes the estimates and schedules round 1.
        let (mine, recontrol, queued) = with_cx(&sc, 5.0, |cx| fs[0].handle(Event::ConsensusRound, cx));
        assert!(mine && recontrol.is_empty());
        assert_eq!(queued, 1);
        fs[0].carry(1, &mut c);
        assert_eq!(c.extras.consensus.map(|(step, _)| step), Some(0));
    }

    #[test]
    fn planning_steers_its_agents_and_reruns_their_controllers() {
        let sc = bundled("paper-dpc.toml", &[]);
        let mut fs = features(&sc);
        let pl = &mut fs[0];
        assert!(pl.shapes_views());
        let n = sc.agents.len();
        // Round 0: every agent plans, every controller runs again, every first turn is queued.
        let (mine, recontrol, queued) = with_cx(&sc, 0.0, |cx| pl.handle(Event::PlanRound, cx));
        assert!(mine);
        assert_eq!(recontrol, (0..n).collect::<Vec<_>>());
        assert_eq!(queued, n);
        // On its way, a follower tracks its plan and uses no neighbour.
        assert!(pl.reference(&sc, 3, SimTime::ZERO).is_some() && !pl.listens(3));
        let mut c = Payload::default();
        pl.carry(3, &mut c);
        assert!(c.plan.is_some());
        let mut s = Summary::default();
        absent(&mut s);
        pl.fill(&mut s);
        assert_eq!(
            s.pi_broken_s.is_nan(),
            sc.planner.as_ref().unwrap().pi_m.is_none()
        );
    }
}
