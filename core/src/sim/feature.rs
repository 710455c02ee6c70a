//! The run's optional features behind one interface (ARCHITECTURE.md §2): Theorem 3's
//! observer and Lemma 5's finite-time consensus (`paper.rs`) and DPC planning
//! (`planning.rs`). Each keeps its own state and handles its own events; the world calls
//! these hooks at fixed points of a run and never looks inside. A new feature is a type
//! that implements [`Feature`], one line in `features.rs`, and its events in `Event`.

use crate::control::RefPoint;
use crate::engine::{Scheduler, SimTime};
use crate::metrics::{Sink, Summary};
use crate::scenario::Scenario;

use super::payload::Payload;
use super::perception::{Heard, Perception};
use super::{Agent, Event};

/// What a feature's handler may touch: the agents (read only), the schedule and the sink.
pub(super) struct Cx<'w> {
    pub sc: &'w Scenario,
    pub now: SimTime,
    pub agents: &'w [Agent],
    pub sched: &'w mut Scheduler<Event>,
    pub sink: &'w mut dyn Sink,
    /// Agents whose controller the world runs again once the handler returns (in order).
    pub recontrol: Vec<usize>,
}

/// The hooks, each a no-op unless a feature needs it.
pub(super) trait Feature {
    /// Schedules the feature's first events (runs with vehicles only).
    fn start(&self, _sc: &Scenario, _sched: &mut Scheduler<Event>) {}

    /// Handles `event` if it is one of the feature's own; returns whether it was.
    fn handle(&mut self, _event: Event, _cx: &mut Cx<'_>) -> bool {
        false
    }

    /// After every physics step, with every vehicle and estimate moved.
    fn after_step(&mut self, _cx: &mut Cx<'_>) {}

    /// Just before agent k's controller update.
    fn before_control(&mut self, _k: usize, _now: SimTime) {}

    /// Whether the feature decides which neighbours agent k uses (through
    /// [`Feature::listens`] and [`Feature::narrow`]), so that the estimator must go through
    /// the views rather than its in-place sum.
    fn shapes_views(&self) -> bool {
        false
    }

    /// Whether agent k uses its neighbours at all now (Eq. 16 and 27).
    fn listens(&self, _k: usize) -> bool {
        true
    }

    /// Narrows the neighbours agent k uses, after its switching policy has decided.
    fn narrow(&self, _k: usize, _now: SimTime, _heard: &[Heard], _p: &mut Perception) {}

    /// A reference agent k tracks instead of the formation law of Eq. 27.
    fn reference(&self, _sc: &Scenario, _k: usize, _now: SimTime) -> Option<RefPoint> {
        None
    }

    /// Adds the feature's part to what agent k's beacon carries.
    fn carry(&self, _k: usize, _c: &mut Payload) {}

    /// Writes the feature's summary fields (a run without it reports [`absent`]'s).
    fn fill(&self, _s: &mut Summary) {}
}

/// The summary fields of features a run does not have: not a number.
pub(super) fn absent(s: &mut Summary) {
    s.ftc_error_m = f64::NAN;
    s.observer_error_final_m = f64::NAN;
    s.observer_settle_s = f64::NAN;
    s.observer_t0_s = f64::NAN;
    s.pi_broken_s = f64::NAN;
}
