//! The statistics of a comparison table (issue 52, `shoal table`): medians and quartiles,
//! the rank tests SciPy 1.17 runs for them (Wilcoxon's signed-rank test for runs paired by
//! seed, the Mann–Whitney U test otherwise; the exact McNemar and Fisher tests for counts of
//! runs with an event), percentile-bootstrap intervals of a difference of medians (at a level
//! the table adjusts for its number of tests), the two one-sided tests of equivalence within
//! a smallest effect, and Holm's correction. Each p value follows SciPy's own choice of method (exact or asymptotic) on the
//! same data, so that a table agrees with one made with SciPy; a script checks them
//! against SciPy to 1e-6 where it is installed (tests/it/table.rs).

mod bootstrap;
mod equivalence;
mod exact;
mod ranks;
mod signed_rank;
mod u_test;

pub use bootstrap::{BootstrapInterval, difference_interval};
pub use equivalence::equivalence;
pub use exact::{fisher_exact, mcnemar_exact};
pub use signed_rank::{signed_rank, wilcoxon};
pub use u_test::{mann_whitney, u_test};

/// Two-sided tests at this level, after Holm's correction.
pub const ALPHA: f64 = 0.05;

/// The alternative hypothesis of a rank test, as SciPy's `alternative` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Alternative {
    TwoSided,
    /// The first sample (or the differences) tends lower.
    Less,
    /// The first sample (or the differences) tends higher.
    Greater,
}

/// The `q`-th quantile (0–1) of sorted `x`, linear between order statistics (NumPy's default
/// `percentile`); NaN if empty.
pub fn quantile_sorted(x: &[f64], q: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let h = (x.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    x[lo] + (x[hi] - x[lo]) * (h - lo as f64)
}

/// (median, lower quartile, upper quartile) of the finite values of `x` (NaN if none).
pub fn summary(x: &[f64]) -> (f64, f64, f64) {
    let s = sorted_finite(x);
    (
        quantile_sorted(&s, 0.5),
        quantile_sorted(&s, 0.25),
        quantile_sorted(&s, 0.75),
    )
}

/// The median of the finite values of `x` (NaN if none).
pub fn median(x: &[f64]) -> f64 {
    quantile_sorted(&sorted_finite(x), 0.5)
}

fn sorted_finite(x: &[f64]) -> Vec<f64> {
    let mut s: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
    s.sort_by(f64::total_cmp);
    s
}

/// Holm's step-down adjustment of a family of p values, in the order given (NaN kept).
pub fn holm(ps: &[f64]) -> Vec<f64> {
    let mut order: Vec<(f64, usize)> = ps
        .iter()
        .enumerate()
        .filter(|(_, p)| !p.is_nan())
        .map(|(i, &p)| (p, i))
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut out = ps.to_vec();
    let (m, mut running) = (order.len(), 0.0f64);
    for (rank, &(p, i)) in order.iter().enumerate() {
        running = running.max((((m - rank) as f64) * p).min(1.0));
        out[i] = running;
    }
    out
}

/// The standard normal's upper tail P(Z > z).
fn normal_sf(z: f64) -> f64 {
    0.5 * libm::erfc(z / std::f64::consts::SQRT_2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// NumPy: np.percentile([1, 2, 4, 7], [25, 50, 75]) = [1.75, 3.0, 4.75]; Holm of
    /// (0.01, 0.04, 0.03) is (0.03, 0.06, 0.06) (Holm 1979: 3·0.01, then max(2·0.03, 0.03),
    /// then max(0.04, 0.06)).
    #[test]
    fn quartiles_and_holm_match_hand_worked_values() {
        assert_eq!(summary(&[7.0, 1.0, f64::NAN, 4.0, 2.0]), (3.0, 1.75, 4.75));
        let h = holm(&[0.01, 0.04, 0.03, f64::NAN]);
        assert!((h[0] - 0.03).abs() < 1e-15 && (h[1] - 0.06).abs() < 1e-15 && (h[2] - 0.06).abs() < 1e-15);
        assert!(h[3].is_nan());
        // Φ̄(1.959963984540054) = 0.025.
        assert!((normal_sf(1.959963984540054) - 0.025).abs() < 1e-15);
    }
}
