//! The fixed-time leader observer of the paper (Theorem 3) inside a run, fed by what beacons
//! carry: a feature of the run (`feature.rs`).

use crate::control::observer::{FixedTimeGains, SignPower, implicit_step};
use crate::control::{RefPoint, V2};
use crate::engine::SimTime;
use crate::metrics::{FeatureColumn, Summary, Value};
use crate::scenario::{ObserverSpec, Scenario};
use crate::topology::SwitchingPolicy;

use super::feature::{Cx, Feature, Registration};
use super::payload::Payload;

/// Its summary columns (after `control_effort`, NaN without the feature): the followers'
/// largest error on the leader's position at the end, when it fell below the tolerance for
/// good, and Theorem 3's bound T0.
pub(super) const REGISTRATION: Registration = Registration {
    columns: &[
        FeatureColumn {
            name: "observer_error_final_m",
            after: "control_effort",
            absent: Value::Real(f64::NAN),
        },
        FeatureColumn {
            name: "observer_settle_s",
            after: "control_effort",
            absent: Value::Real(f64::NAN),
        },
        FeatureColumn {
            name: "observer_t0_s",
            after: "control_effort",
            absent: Value::Real(f64::NAN),
        },
    ],
    build: |sc, _| {
        sc.observer
            .as_ref()
            .map(|o| Box::new(Observer::new(sc, o)) as Box<dyn Feature>)
    },
};

/// Theorem 3's observer state of every follower (index 0, the leader, unused).
pub struct Observer {
    pub gains: FixedTimeGains,
    pub estimate: Vec<(V2, V2)>,
    tolerance: f64,
    last_above: f64,
    pub error: f64,
    /// Followers track the observed leader plus their offset instead of Eq. 27.
    use_for_control: bool,
}

impl Observer {
    /// The observer of a loaded scenario (which found its gains).
    pub fn new(sc: &Scenario, spec: &ObserverSpec) -> Observer {
        // Followers start knowing nothing of the leader (their own position, at rest), or
        // `initial_error_m` from the leader's true start, follower k in direction 2πk/N.
        let leader = V2::from(sc.agents[0].start);
        let n = sc.agents.len().max(2) - 1;
        let estimate = sc
            .agents
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let at = match spec.initial_error_m {
                    None => V2::from(a.start),
                    Some(e) => {
                        let angle = std::f64::consts::TAU * k as f64 / n as f64;
                        leader + e * V2::new(angle.cos(), angle.sin())
                    }
                };
                (at, V2::zeros())
            })
            .collect();
        Observer {
            gains: spec.gains.clone(),
            estimate,
            tolerance: spec.tolerance_m,
            last_above: 0.0,
            error: f64::INFINITY,
            use_for_control: spec.use_for_control,
        }
    }

    /// One step of `h` seconds for follower k, given the (time-aligned) observer estimates
    /// of its designed neighbours and, if it is pinned and heard the leader, the leader's
    /// own state.
    pub fn step(&mut self, k: usize, neighbours: &[(V2, V2)], leader: Option<(V2, V2)>, h: f64) {
        let (mut p, mut v) = self.estimate[k];
        let c = (neighbours.len() + leader.is_some() as usize) as f64;
        if c == 0.0 {
            self.estimate[k] = (p + v * h, v);
            return;
        }
        let all = || neighbours.iter().copied().chain(leader);
        let r_v: V2 = all().map(|x| x.1).sum();
        let r_p: V2 = all().map(|x| x.0).sum();
        let g = &self.gains;
        let layer = |i: usize| SignPower {
            alpha: g.alpha[i],
            beta: g.beta[i],
            gamma: g.gamma,
        };
        for axis in 0..2 {
            v[axis] = implicit_step(v[axis], 0.0, c, r_v[axis], layer(1), h);
            p[axis] = implicit_step(p[axis], v[axis], c, r_p[axis], layer(0), h);
        }
        self.estimate[k] = (p, v);
    }

    /// Records the largest follower error against the leader's true position at `t`.
    pub fn record(&mut self, t: f64, leader_true: V2) {
        self.error = (1..self.estimate.len())
            .map(|k| (self.estimate[k].0 - leader_true).norm())
            .fold(0.0, f64::max);
        if self.error >= self.tolerance {
            self.last_above = t;
        }
    }

    /// When the error fell below the tolerance for good (NaN if it is still above).
    pub fn settle_s(&self) -> f64 {
        if self.error >= self.tolerance {
            f64::NAN
        } else {
            self.last_above
        }
    }
}

impl Feature for Observer {
    /// Every follower steps on its designed neighbours' latest estimates, time-aligned.
    fn after_step(&mut self, cx: &mut Cx<'_>) {
        let sc = cx.sc;
        let timeout = sc.policy.timeout();
        let mut nbrs = Vec::new();
        for k in 1..cx.agents.len() {
            nbrs.clear();
            let mut leader = None;
            for h in &cx.agents[k].heard {
                let age = cx.now.saturating_sub(h.sent);
                if age > timeout || !sc.design.designed(k, h.from) {
                    continue;
                }
                let a = age.as_secs_f64();
                if h.from == 0 {
                    leader = Some((h.est + h.vel * a, h.vel));
                } else if let Some((p, v)) = h.observed() {
                    nbrs.push((p + v * a, v));
                }
            }
            self.step(k, &nbrs, leader, sc.physics_dt.as_secs_f64());
        }
        self.record(cx.now.as_secs_f64(), cx.agents[0].state.position());
    }

    /// Theorem 3's observed leader plus the offset, instead of Eq. 27.
    fn reference(&self, sc: &Scenario, k: usize, _now: SimTime) -> Option<RefPoint> {
        (k > 0 && self.use_for_control).then(|| {
            let (p0, v0) = self.estimate[k];
            RefPoint {
                pos: p0 + sc.offset(k),
                vel: v0,
                acc: V2::zeros(),
            }
        })
    }

    fn carry(&self, k: usize, c: &mut Payload) {
        c.observed = (k > 0).then(|| self.estimate[k]);
    }

    fn fill(&self, s: &mut Summary) {
        s.set_feature("observer_error_final_m", Value::Real(self.error));
        s.set_feature("observer_settle_s", Value::Real(self.settle_s()));
        s.set_feature("observer_t0_s", Value::Real(self.gains.t0_s));
    }
}
