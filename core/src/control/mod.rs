//! Estimator and formation controller (ARCHITECTURE.md §4, paper Eq. 16 and 24–27), and the leader's
//! reference trajectory.
//!
//! Pure functions of what one agent knows: its own estimate and velocity, and the
//! (time-aligned) data of the neighbours it uses. No scheduling, no channel, no I/O.

use nalgebra::Vector2;
use serde::Serialize;

pub mod observer;

pub type V2 = Vector2<f64>;

/// What agent k knows of neighbour l at the current instant, already time-aligned
/// (or deliberately not, in the naive mode) by the caller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourView {
    /// l's position estimate η̂_l.
    pub est: V2,
    /// l's inertial velocity v_l.
    pub vel: V2,
    /// l's formation offset δ_l.
    pub offset: V2,
    /// The relative position η_lk = η_l − η_k that k measured.
    pub rel: V2,
    /// Whether the policy lets k use l (a_kl = 1); unused neighbours still count for avoidance.
    pub used: bool,
}

/// Eq. 16: the correction i0 Σ_l a_kl [(η̂_l − η̂_k) − η_lk] added to dη̂_k/dt = v_k.
pub fn estimator_correction(i0: f64, own_est: V2, neighbours: &[NeighbourView]) -> V2 {
    neighbours
        .iter()
        .filter(|n| n.used)
        .map(|n| (n.est - own_est) - n.rel)
        .sum::<V2>()
        * i0
}

/// Collision-avoidance potential of Eq. 25–26 with detection radius R and safe distance r.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Avoidance {
    pub detect_m: f64,
    pub safe_m: f64,
}

impl Avoidance {
    /// Distances closer than this fraction of the way from r to R are clamped, so the
    /// gradient stays finite (a clamped pair is a safety violation).
    const CLAMP_FRACTION: f64 = 0.02;

    /// Eq. 25: V = (min{0, (‖Δ‖² − R²)/(‖Δ‖² − r²)})², zero beyond R.
    pub fn potential(&self, delta: V2) -> f64 {
        let s = self.clamped_sq(delta.norm_squared());
        let (r2, big_r2) = (self.safe_m.powi(2), self.detect_m.powi(2));
        if s >= big_r2 {
            return 0.0;
        }
        ((s - big_r2) / (s - r2)).powi(2)
    }

    /// Eq. 26: ∂V/∂η̂_k = 4(R² − r²)(‖Δ‖² − R²)/(‖Δ‖² − r²)³ · Δ for r < ‖Δ‖ < R, else 0.
    /// Returns the gradient and whether the pair was inside the clamp (a safety violation).
    pub fn gradient(&self, delta: V2) -> (V2, bool) {
        let d2 = delta.norm_squared();
        let (r2, big_r2) = (self.safe_m.powi(2), self.detect_m.powi(2));
        if d2 >= big_r2 {
            return (V2::zeros(), false);
        }
        let s = self.clamped_sq(d2);
        let clamped = s > d2;
        let d = d2.sqrt();
        if d == 0.0 {
            // Coincident estimates: no direction to push along; reported as a violation.
            return (V2::zeros(), true);
        }
        // Keep the direction of Δ but evaluate the magnitude at the clamped distance.
        let dir = delta / d;
        let g = 4.0 * (big_r2 - r2) * (s - big_r2) / (s - r2).powi(3) * s.sqrt();
        (dir * g, clamped)
    }

    fn clamped_sq(&self, d2: f64) -> f64 {
        let floor = self.safe_m + Self::CLAMP_FRACTION * (self.detect_m - self.safe_m);
        d2.max(floor * floor)
    }
}

/// Gains of the follower law, Eq. 27.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FormationGains {
    /// Scales the consensus term (the paper uses 1).
    pub kp: f64,
    /// Velocity-consensus weight γ (Theorem 1: γ > γ̄).
    pub gamma: f64,
    /// Scales the avoidance term (the paper uses 1).
    pub k_avoid: f64,
}

/// Output of one controller update: the commanded inertial acceleration and whether any
/// neighbour was inside the avoidance clamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub accel: V2,
    pub safety_violation: bool,
}

/// Which relative position the avoidance term uses.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
#[serde(rename_all = "kebab-case")]
pub enum AvoidanceInput {
    /// Δ = η̂_k − η̂_l, as the paper writes it.
    Estimate,
    /// Δ = −η_lk, the measured relative position.
    Measured,
}

/// Eq. 27: a_k = −kp Σ_l a_kl [((η̂_k − η̂_l) − (δ_k − δ_l)) + γ(v_k − v_l)] − k_avoid Σ_l ∂V_kl/∂η̂_k.
pub fn follower_accel(
    gains: &FormationGains,
    avoid: &Avoidance,
    input: AvoidanceInput,
    own_est: V2,
    own_vel: V2,
    own_offset: V2,
    neighbours: &[NeighbourView],
) -> Command {
    let mut f = Follower::new(gains, avoid, input, own_est, own_vel, own_offset);
    neighbours.iter().for_each(|n| f.hear(n));
    f.command()
}

/// Eq. 27's two sums for one follower, a neighbour at a time (each in the neighbours'
/// order), for callers that make the views as they go.
#[derive(Debug, Clone, Copy)]
pub struct Follower<'a> {
    gains: &'a FormationGains,
    avoid: &'a Avoidance,
    input: AvoidanceInput,
    est: V2,
    vel: V2,
    offset: V2,
    consensus: V2,
    repulse: V2,
    violation: bool,
}

impl<'a> Follower<'a> {
    pub fn new(
        gains: &'a FormationGains,
        avoid: &'a Avoidance,
        input: AvoidanceInput,
        est: V2,
        vel: V2,
        offset: V2,
    ) -> Follower<'a> {
        Follower {
            gains,
            avoid,
            input,
            est,
            vel,
            offset,
            consensus: V2::zeros(),
            repulse: V2::zeros(),
            violation: false,
        }
    }

    #[inline]
    pub fn hear(&mut self, n: &NeighbourView) {
        if n.used {
            self.consensus +=
                ((self.est - n.est) - (self.offset - n.offset)) + self.gains.gamma * (self.vel - n.vel);
        }
        let (g, v) = self.avoid.gradient(avoidance_delta(self.input, self.est, n));
        self.repulse += g;
        self.violation |= v;
    }

    pub fn command(&self) -> Command {
        Command {
            accel: -self.gains.kp * self.consensus - self.gains.k_avoid * self.repulse,
            safety_violation: self.violation,
        }
    }
}

/// Δ of Eq. 25 for neighbour `n`: from the estimates or from the measurement.
fn avoidance_delta(input: AvoidanceInput, own_est: V2, n: &NeighbourView) -> V2 {
    match input {
        AvoidanceInput::Estimate => own_est - n.est,
        AvoidanceInput::Measured => -n.rel,
    }
}

/// Σ_l ∂V_kl/∂η̂_k over every neighbour k knows of, used or not.
pub fn avoidance_sum(
    avoid: &Avoidance,
    input: AvoidanceInput,
    own_est: V2,
    neighbours: &[NeighbourView],
) -> (V2, bool) {
    let mut sum = V2::zeros();
    let mut violation = false;
    for n in neighbours {
        let (g, v) = avoid.gradient(avoidance_delta(input, own_est, n));
        sum += g;
        violation |= v;
    }
    (sum, violation)
}

/// The leader's reference trajectory η_0d(t).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Reference {
    /// A polyline from `points[0]` through the rest at constant speed, holding at the end.
    /// A straight line to a destination is the two-point case.
    Path { points: Vec<[f64; 2]>, speed_mps: f64 },
    /// p(t) = start + v·t + A·sin(2πt/T)·n̂, n̂ the left normal of v.
    Sinusoid {
        start: [f64; 2],
        velocity: [f64; 2],
        amplitude_m: f64,
        period_s: f64,
    },
}

/// Position, velocity and acceleration of the reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefPoint {
    pub pos: V2,
    pub vel: V2,
    pub acc: V2,
}

impl Reference {
    pub fn at(&self, t: f64) -> RefPoint {
        match self {
            Reference::Path { points, speed_mps } => {
                let mut left = speed_mps * t;
                for w in points.windows(2) {
                    let (a, b) = (V2::from(w[0]), V2::from(w[1]));
                    let seg = (b - a).norm();
                    if left < seg {
                        let dir = (b - a) / seg;
                        return RefPoint {
                            pos: a + dir * left,
                            vel: dir * *speed_mps,
                            acc: V2::zeros(),
                        };
                    }
                    left -= seg;
                }
                RefPoint {
                    pos: V2::from(*points.last().expect("validated: at least one point")),
                    vel: V2::zeros(),
                    acc: V2::zeros(),
                }
            }
            Reference::Sinusoid {
                start,
                velocity,
                amplitude_m,
                period_s,
            } => {
                let v = V2::from(*velocity);
                let n = normal(v);
                let w = std::f64::consts::TAU / period_s;
                let phase = w * t;
                RefPoint {
                    pos: V2::from(*start) + v * t + n * (amplitude_m * phase.sin()),
                    vel: v + n * (amplitude_m * w * phase.cos()),
                    acc: -n * (amplitude_m * w * w * phase.sin()),
                }
            }
        }
    }

    pub fn start(&self) -> V2 {
        self.at(0.0).pos
    }
}

fn normal(v: V2) -> V2 {
    let n = v.norm();
    if n == 0.0 {
        V2::new(0.0, 1.0)
    } else {
        V2::new(-v.y, v.x) / n
    }
}

/// PD gains of the leader's tracking law a = a_ref + kp (p_ref − η̂) + kd (v_ref − v).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LeaderGains {
    pub kp: f64,
    pub kd: f64,
}

pub fn leader_accel(gains: &LeaderGains, r: &RefPoint, own_est: V2, own_vel: V2) -> V2 {
    r.acc + gains.kp * (r.pos - own_est) + gains.kd * (r.vel - own_vel)
}

/// Tracking a reference with the PD law, minus the avoidance gradient of every known
/// neighbour (the leader's law; also planned and observer-driven followers').
#[allow(clippy::too_many_arguments)]
pub fn track(
    pd: &LeaderGains,
    gains: &FormationGains,
    avoid: &Avoidance,
    input: AvoidanceInput,
    r: &RefPoint,
    own_est: V2,
    own_vel: V2,
    neighbours: &[NeighbourView],
) -> Command {
    let (repulse, violation) = avoidance_sum(avoid, input, own_est, neighbours);
    Command {
        accel: leader_accel(pd, r, own_est, own_vel) - gains.k_avoid * repulse,
        safety_violation: violation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AV: Avoidance = Avoidance {
        detect_m: 1.2,
        safe_m: 0.5,
    };

    #[test]
    fn avoidance_gradient_matches_finite_differences() {
        // Eq. 26 against a central difference of Eq. 25, for points between r and R.
        for &(x, y) in &[(0.7, 0.2), (0.0, 1.1), (-0.6, -0.5), (0.9, -0.3)] {
            let d = V2::new(x, y);
            let (g, clamped) = AV.gradient(d);
            assert!(!clamped);
            let h = 1e-6;
            let fd = V2::new(
                (AV.potential(d + V2::new(h, 0.0)) - AV.potential(d - V2::new(h, 0.0))) / (2.0 * h),
                (AV.potential(d + V2::new(0.0, h)) - AV.potential(d - V2::new(0.0, h))) / (2.0 * h),
            );
            assert!((g - fd).norm() < 1e-5 * (1.0 + fd.norm()), "{g:?} vs {fd:?}");
        }
    }

    #[test]
    fn avoidance_is_zero_beyond_detection_and_finite_at_contact() {
        assert_eq!(AV.gradient(V2::new(1.3, 0.0)), (V2::zeros(), false));
        assert_eq!(AV.potential(V2::new(0.0, 1.2)), 0.0);
        let (g, clamped) = AV.gradient(V2::new(0.3, 0.0));
        assert!(clamped && g.iter().all(|v| v.is_finite()));
        // −∇V pushes k away from l: Δ points from l to k, the gradient against it.
        assert!(g.x < 0.0);
        assert_eq!(AV.gradient(V2::zeros()), (V2::zeros(), true));
    }

    #[test]
    fn estimator_correction_vanishes_for_consistent_data() {
        let n = NeighbourView {
            est: V2::new(3.0, 4.0),
            vel: V2::zeros(),
            offset: V2::zeros(),
            rel: V2::new(2.0, 2.0),
            used: true,
        };
        assert_eq!(estimator_correction(0.5, V2::new(1.0, 2.0), &[n]), V2::zeros());
        // k believes itself 1 m too far east: the correction pulls its estimate back west.
        let c = estimator_correction(0.5, V2::new(2.0, 2.0), &[n]);
        assert_eq!(c, V2::new(-0.5, 0.0));
    }

    #[test]
    fn follower_law_is_zero_in_formation() {
        let gains = FormationGains {
            kp: 1.0,
            gamma: 2.0,
            k_avoid: 1.0,
        };
        let n = NeighbourView {
            est: V2::new(10.0, 0.0),
            vel: V2::new(0.3, 0.0),
            offset: V2::new(0.0, 0.0),
            rel: V2::new(-2.0, 0.0),
            used: true,
        };
        let c = follower_accel(
            &gains,
            &AV,
            AvoidanceInput::Estimate,
            V2::new(12.0, 0.0),
            V2::new(0.3, 0.0),
            V2::new(2.0, 0.0),
            &[n],
        );
        assert_eq!(c.accel, V2::zeros());
        assert!(!c.safety_violation);
    }

    #[test]
    fn path_reference_moves_at_speed_and_holds_at_the_end() {
        let r = Reference::Path {
            points: vec![[0.0, 0.0], [3.0, 4.0], [3.0, 10.0]],
            speed_mps: 0.5,
        };
        let p = r.at(4.0);
        assert!((p.pos - V2::new(1.2, 1.6)).norm() < 1e-12);
        assert!((p.vel.norm() - 0.5).abs() < 1e-12);
        assert!((r.at(14.0).pos - V2::new(3.0, 6.0)).norm() < 1e-12);
        assert_eq!(r.at(100.0).pos, V2::new(3.0, 10.0));
        assert_eq!(r.at(100.0).vel, V2::zeros());
    }

    #[test]
    fn sinusoid_velocity_is_the_derivative_of_position() {
        let r = Reference::Sinusoid {
            start: [0.0, 0.0],
            velocity: [2.0, 0.0],
            amplitude_m: 20.0,
            period_s: 60.0,
        };
        let h = 1e-5;
        for t in [0.0, 7.0, 33.0] {
            let fd = (r.at(t + h).pos - r.at(t - h).pos) / (2.0 * h);
            assert!((fd - r.at(t).vel).norm() < 1e-6);
            let fa = (r.at(t + h).vel - r.at(t - h).vel) / (2.0 * h);
            assert!((fa - r.at(t).acc).norm() < 1e-6);
        }
    }
}
