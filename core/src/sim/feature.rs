//! The run's optional features behind one interface (ARCHITECTURE.md §2): DPC planning
//! (`planning.rs`), Lemma 5's finite-time consensus (`finite_time.rs`) and Theorem 3's
//! observer (`paper.rs`). Each keeps its own state, schedules and handles its own events
//! (one `Event::Feature` variant, dispatched by the feature's place in the run) and declares
//! its summary columns; the world calls these hooks at fixed points of a run and never looks
//! inside. A new feature is one file with a type that implements [`Feature`] and its
//! [`Registration`], and one line in `features.rs` (and, if its beacons carry something, its
//! field in `payload.rs`).

use crate::control::RefPoint;
use crate::engine::{Scheduler, SimTime};
use crate::metrics::{FeatureColumn, Sink, Summary};
use crate::scenario::Scenario;

use super::payload::Payload;
use super::perception::{Heard, Perception};
use super::{Agent, Event};

/// A feature's place among the run's features: its events carry it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct FeatureId(pub u8);

impl FeatureId {
    /// The feature's own event `what` (its meaning is the feature's).
    pub fn event(self, what: u32) -> Event {
        Event::Feature {
            feature: self.0,
            what,
        }
    }
}

/// How a feature joins the run: its summary columns, and the feature itself when the
/// scenario asks for it (made knowing its place).
pub(super) struct Registration {
    pub columns: &'static [FeatureColumn],
    pub build: fn(&Scenario, FeatureId) -> Option<Box<dyn Feature>>,
}

/// What a feature's handler may touch: the agents (read only), the schedule and the sink.
pub(super) struct Cx<'w> {
    pub sc: &'w Scenario,
    pub now: SimTime,
    pub agents: &'w [Agent],
    /// Every agent's depth now, m.
    pub depths: &'w [f64],
    pub sched: &'w mut Scheduler<Event>,
    pub sink: &'w mut dyn Sink,
    /// Agents whose controller the world runs again once the handler returns (in order).
    pub recontrol: Vec<usize>,
}

/// The hooks, each a no-op unless a feature needs it.
pub(super) trait Feature {
    /// Schedules the feature's first events (runs with vehicles only).
    fn start(&self, _sc: &Scenario, _sched: &mut Scheduler<Event>) {}

    /// Handles the feature's own event `what` (scheduled as [`FeatureId::event`]).
    fn handle(&mut self, _what: u32, _cx: &mut Cx<'_>) {}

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

    /// The depth agent k is to be at, at `at`, instead of the consensus depth (runs in depth).
    fn depth_reference(&self, _k: usize, _at: SimTime) -> Option<f64> {
        None
    }

    /// Adds the feature's part to what agent k's beacon carries.
    fn carry(&self, _k: usize, _c: &mut Payload) {}

    /// Writes the feature's summary columns (those it leaves, and a run without it, keep
    /// their absent values).
    fn fill(&self, _s: &mut Summary) {}
}
