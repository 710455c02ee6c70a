//! The paper's remaining pieces inside a run: the fixed-time leader observer (Theorem 3)
//! and finite-time average consensus (Lemma 5), both fed by what beacons carry.

use crate::control::V2;
use crate::control::observer::{FixedTimeGains, SignPower, implicit_step};
use crate::scenario::{ObserverSpec, Scenario};
use crate::topology;

/// What a beacon carries for these two features.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Extras {
    /// The sender's observer estimate of the leader: (position, velocity).
    pub observed: Option<(V2, V2)>,
    /// The sender's finite-time consensus value and the step it is at.
    pub consensus: Option<(usize, V2)>,
}

/// Theorem 3's observer state of every follower (index 0, the leader, unused).
pub struct Observer {
    pub gains: FixedTimeGains,
    pub estimate: Vec<(V2, V2)>,
    tolerance: f64,
    last_above: f64,
    pub error: f64,
}

impl Observer {
    /// The observer of a loaded scenario (which found its gains).
    pub fn new(sc: &Scenario, spec: &ObserverSpec) -> Observer {
        // Followers start knowing nothing of the leader: their own position, at rest.
        let estimate = sc
            .agents
            .iter()
            .map(|a| (V2::from(a.start), V2::zeros()))
            .collect();
        Observer {
            gains: spec.gains.clone(),
            estimate,
            tolerance: spec.tolerance_m,
            last_above: 0.0,
            error: f64::INFINITY,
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

/// Lemma 5 over the designed follower graph: D rounds with step sizes 1/λ.
pub struct FiniteTime {
    pub steps: Vec<f64>,
    /// Per agent: (step reached, value); the leader (0) takes no part.
    pub value: Vec<(usize, V2)>,
    pub initial_mean: V2,
    pub round: usize,
    /// Neighbour values used from an older step than the round needs (lost packets).
    pub stale: u64,
}

impl FiniteTime {
    pub fn new(sc: &Scenario) -> FiniteTime {
        let steps = topology::finite_time_steps(&sc.design.follower_laplacian(), 1e-9);
        FiniteTime {
            steps,
            value: vec![(0, V2::zeros()); sc.agents.len()],
            initial_mean: V2::zeros(),
            round: 0,
            stale: 0,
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
