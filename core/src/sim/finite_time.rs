//! Finite-time average consensus (Lemma 5, Eq. 19–23) inside a run: from `start_s`, one
//! round every `round_s`, each follower steps towards its designed neighbours' latest
//! values as beacons carry them; after D rounds (the distinct nonzero eigenvalues of the
//! follower Laplacian) the values are the average on a lossless channel. A feature of the
//! run (`feature.rs`), in this one file and its line in `features.rs`.

use crate::control::V2;
use crate::engine::Scheduler;
use crate::metrics::{FeatureColumn, Summary, Value};
use crate::scenario::Scenario;
use crate::topology;

use super::Event;
use super::feature::{Cx, Feature, FeatureId, Registration};
use super::payload::Payload;

/// Its summary columns (after `control_effort`): the largest distance from the true average
/// after D rounds (NaN until then, and without the feature), and the neighbour values that
/// came from an older round than the one they were used in.
pub(super) const REGISTRATION: Registration = Registration {
    columns: &[
        FeatureColumn {
            name: "ftc_error_m",
            after: "control_effort",
            absent: Value::Real(f64::NAN),
        },
        FeatureColumn {
            name: "ftc_stale",
            after: "control_effort",
            absent: Value::Count(0),
        },
    ],
    build: |sc, id| {
        sc.finite_time
            .is_some()
            .then(|| Box::new(FiniteTime::new(sc, id)) as Box<dyn Feature>)
    },
};

/// Its one event: a round.
const ROUND: u32 = 0;

/// Lemma 5 over the designed follower graph: D rounds with step sizes 1/λ.
pub struct FiniteTime {
    pub steps: Vec<f64>,
    /// Per agent: (step reached, value); the leader (0) takes no part.
    pub value: Vec<(usize, V2)>,
    pub initial_mean: V2,
    pub round: usize,
    /// Neighbour values used from an older step than the round needs (lost packets).
    pub stale: u64,
    id: FeatureId,
}

impl FiniteTime {
    pub fn new(sc: &Scenario, id: FeatureId) -> FiniteTime {
        let steps = topology::finite_time_steps(&sc.design.follower_laplacian(), 1e-9);
        FiniteTime {
            steps,
            value: vec![(0, V2::zeros()); sc.agents.len()],
            initial_mean: V2::zeros(),
            round: 0,
            stale: 0,
            id,
        }
    }

    pub fn done(&self) -> bool {
        self.round > self.steps.len()
    }

    /// The largest follower distance from the average of the initial values.
    pub fn error(&self) -> f64 {
        (1..self.value.len())
            .map(|k| (self.value[k].1 - self.initial_mean).norm())
            .fold(0.0, f64::max)
    }
}

impl Feature for FiniteTime {
    fn start(&self, sc: &Scenario, sched: &mut Scheduler<Event>) {
        if let Some(f) = &sc.finite_time {
            sched.schedule(f.start, self.id.event(ROUND));
        }
    }

    /// One round: round 0 takes the followers' estimates as values; round i applies
    /// x ← x − α_i Σ_l (x − x_l) with the neighbours' latest received values.
    fn handle(&mut self, _round: u32, cx: &mut Cx<'_>) {
        let sc = cx.sc;
        let n = cx.agents.len();
        if self.round == 0 {
            for k in 1..n {
                self.value[k] = (0, cx.agents[k].est);
            }
            self.initial_mean = (1..n).map(|k| self.value[k].1).sum::<V2>() / (n - 1) as f64;
        } else {
            let alpha = self.steps[self.round - 1];
            let mut next = self.value.clone();
            for (k, slot) in next.iter_mut().enumerate().skip(1) {
                let (_, x) = self.value[k];
                let mut sum = V2::zeros();
                for h in &cx.agents[k].heard {
                    if h.from == 0 || !sc.design.designed(k, h.from) {
                        continue;
                    }
                    if let Some((step, xl)) = h.consensus() {
                        self.stale += (step + 1 != self.round) as u64;
                        sum += x - xl;
                    }
                }
                *slot = (self.round, x - sum * alpha);
            }
            self.value = next;
        }
        self.round += 1;
        if !self.done()
            && let Some(f) = &sc.finite_time
        {
            cx.sched.schedule_in(f.round, self.id.event(ROUND));
        }
    }

    fn carry(&self, k: usize, c: &mut Payload) {
        c.consensus = (k > 0 && self.round > 0).then(|| self.value[k]);
    }

    fn fill(&self, s: &mut Summary) {
        if self.done() {
            s.set_feature("ftc_error_m", Value::Real(self.error()));
        }
        s.set_feature("ftc_stale", Value::Count(self.stale));
    }
}
