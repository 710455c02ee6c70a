//! The distributed fixed-time leader observer (paper Theorem 3, Eq. 34–52).
//!
//! Follower i estimates the leader's position p0 and velocity v0 from its neighbours'
//! estimates with the sign-plus-power law, layer by layer (velocity, then position):
//!
//! ```text
//! ξ_v,i = Σ_j a_ij (v̂_i − v̂_j) + b_i (v̂_i − v0),   dv̂_i/dt = −α_2 sign(ξ_v,i) − β_2 [ξ_v,i]^γ
//! ξ_p,i = Σ_j a_ij (p̂_i − p̂_j) + b_i (p̂_i − p0),   dp̂_i/dt = v̂_i − α_1 sign(ξ_p,i) − β_1 [ξ_p,i]^γ
//! ```
//!
//! with [x]^γ = sign(x)|x|^γ, γ > 1, H = L + B. The paper's Eq. 36–52 are garbled in the
//! source; shoal follows the standard fixed-time observer literature (Zuo 2015, "Nonsingular
//! fixed-time consensus tracking for second-order multi-agent networks", Automatica 54;
//! Zuo, Tian & Ding's distributed fixed-time observers) and reads the paper's gains as:
//! P = diag(p), p = H⁻ᵀ1; Q = (PH + HᵀP)/2; p̄ = max p_i; α_1 = p̄/λ_min(Q) (Eq. 48, the
//! next layer's error being at most 1 inside S); α_2 = b̄ ū0 p̄/λ_min(Q) (Eq. 49, ū0 a bound
//! on the leader's acceleration); and the settling bound of Eq. 50–52 with
//! c_k = λ_min(Q) β_k / (p̄^{1/(1+γ)} (α_k + β_k/(1+γ))^{1/(1+γ)}) (the form of Eq. 39).
//! T0 bounds the time to reach S = {Σ_i |z_i| ≤ 1}; the sign term then finishes in finite time.
//!
//! Sign terms chatter when integrated explicitly; each step here is implicit in the agent's
//! own estimate (Acary & Brogliato 2010, "Implicit Euler numerical scheme and chattering-free
//! implementation of sliding mode systems", Systems & Control Letters 59), with the
//! neighbours' values held, so the error reaches zero instead of oscillating at α·h.

use nalgebra::DMatrix;
use serde::Serialize;

use crate::topology::spectrum;

/// Gains and the settling-time bound of Theorem 3 for a pinned graph H = L + B.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixedTimeGains {
    pub p: Vec<f64>,
    pub p_bar: f64,
    pub lambda_min_q: f64,
    /// (position layer, velocity layer).
    pub alpha: [f64; 2],
    pub beta: [f64; 2],
    pub gamma: f64,
    /// t_1 (position), t_2 (velocity) and T0 = t_1 + t_2 (Eq. 50–51).
    pub t_k: [f64; 2],
    pub t0_s: f64,
}

/// Eq. 34, 48–52. `b_max` is the largest pinning gain, `u0_bar` the bound on the leader's
/// acceleration. Returns `None` when H is singular (some follower cannot be reached).
pub fn fixed_time_gains(
    h: &DMatrix<f64>,
    b_max: f64,
    u0_bar: f64,
    beta: [f64; 2],
    gamma: f64,
) -> Option<FixedTimeGains> {
    let n = h.nrows();
    let p = h
        .transpose()
        .lu()
        .solve(&nalgebra::DVector::from_element(n, 1.0))?;
    let pm = DMatrix::from_diagonal(&p);
    let q = (&pm * h + h.transpose() * &pm) * 0.5;
    let lambda_min_q = *spectrum(&q).first()?;
    if lambda_min_q <= 0.0 || p.iter().any(|x| *x <= 0.0) {
        return None;
    }
    let p_bar = p.iter().copied().fold(0.0, f64::max);
    let alpha = [p_bar / lambda_min_q, b_max * u0_bar * p_bar / lambda_min_q];
    let nf = n as f64;
    let mut t_k = [0.0; 2];
    for k in 0..2 {
        let c = lambda_min_q * beta[k]
            / (p_bar.powf(1.0 / (1.0 + gamma))
                * (alpha[k] + beta[k] / (1.0 + gamma)).powf(1.0 / (1.0 + gamma)));
        // Eq. 51; an α_k of 0 (no acceleration bound) leaves only the power term's part.
        let first = if alpha[k] > 0.0 {
            (1.0 + gamma) / (alpha[k] * nf.powf(1.0 - gamma) * c)
        } else {
            0.0
        };
        t_k[k] = first + (1.0 + gamma) / (beta[k] * nf.powf(1.0 - 2.0 * gamma) * c * (gamma - 1.0));
    }
    Some(FixedTimeGains {
        p: p.iter().copied().collect(),
        p_bar,
        lambda_min_q,
        alpha,
        beta,
        gamma,
        t_k,
        t0_s: t_k[0] + t_k[1],
    })
}

/// [x]^γ = sign(x)|x|^γ.
pub fn sig(x: f64, gamma: f64) -> f64 {
    x.signum() * x.abs().powf(gamma)
}

/// The gains of one layer's sign-plus-power term α sign(ξ) + β [ξ]^γ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignPower {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
}

/// One implicit step of x' = drift − α sign(ξ) − β [ξ]^γ with ξ = c·x − r (c > 0 the agent's
/// weighted degree d_i + b_i, r the neighbours' weighted values): returns x after `h`.
pub fn implicit_step(x: f64, drift: f64, c: f64, r: f64, g: SignPower, h: f64) -> f64 {
    let SignPower { alpha, beta, gamma } = g;
    let x_pred = x + h * drift;
    let xi_pred = c * x_pred - r;
    let k = h * c;
    if xi_pred.abs() <= k * alpha {
        return r / c; // ξ = 0: the sign term absorbs the whole step
    }
    // Solve m + kβ m^γ = |ξ_pred| − kα for m = |ξ| > 0 (monotone: bisection).
    let target = xi_pred.abs() - k * alpha;
    let (mut lo, mut hi) = (0.0, target);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if mid + k * beta * mid.powf(gamma) > target {
            hi = mid
        } else {
            lo = mid
        }
    }
    (xi_pred.signum() * 0.5 * (lo + hi) + r) / c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_of_a_fully_pinned_complete_graph() {
        // H = L + I for K3: eigenvalues 1, 4, 4; p = H⁻ᵀ1 = 1 (row sums of H are 1), so
        // P = I, Q = H, λ_min(Q) = 1, p̄ = 1, α_1 = 1.
        let h = DMatrix::from_row_slice(3, 3, &[3.0, -1.0, -1.0, -1.0, 3.0, -1.0, -1.0, -1.0, 3.0]);
        let g = fixed_time_gains(&h, 1.0, 0.5, [1.0, 1.0], 2.0).unwrap();
        assert!(g.p.iter().all(|p| (p - 1.0).abs() < 1e-12));
        assert!((g.lambda_min_q - 1.0).abs() < 1e-12);
        assert!((g.alpha[0] - 1.0).abs() < 1e-12 && (g.alpha[1] - 0.5).abs() < 1e-12);
        // c_1 = 1·1/(1·(1 + 1/3)^{1/3}); t_1 = 3/(1·3^{−1}·c_1) + 3/(1·3^{−3}·c_1·1).
        let c1 = 1.0 / (4.0f64 / 3.0).powf(1.0 / 3.0);
        let t1 = 3.0 / (3f64.powf(-1.0) * c1) + 3.0 / (3f64.powf(-3.0) * c1);
        assert!((g.t_k[0] - t1).abs() < 1e-9, "{} vs {t1}", g.t_k[0]);
        assert!(g.t0_s > g.t_k[0]);
    }

    #[test]
    fn singular_h_has_no_gains() {
        // No follower pinned: H = L is singular.
        let l = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
        assert!(fixed_time_gains(&l, 1.0, 0.1, [1.0, 1.0], 1.5).is_none());
    }

    #[test]
    fn implicit_step_lands_exactly_and_never_overshoots() {
        // One agent pinned to a leader at 2.0 (c = 1, r = 2): from 10 it approaches without
        // crossing, then sits exactly on 2.
        let mut x = 10.0;
        let mut last = f64::INFINITY;
        for _ in 0..200 {
            x = implicit_step(
                x,
                0.0,
                1.0,
                2.0,
                SignPower {
                    alpha: 1.0,
                    beta: 1.0,
                    gamma: 1.5,
                },
                0.05,
            );
            assert!(x >= 2.0 && (x - 2.0) <= last);
            last = x - 2.0;
        }
        assert_eq!(x, 2.0);
        assert_eq!(sig(-4.0, 0.5), -2.0);
    }
}
