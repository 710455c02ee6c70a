//! Wilcoxon's signed-rank test of paired samples, as SciPy 1.17's
//! `scipy.stats.wilcoxon(x, y, alternative=...)` computes it (zero differences dropped, no continuity
//! correction, method "auto"): the exact null distribution of R⁺ when there are at most 50
//! pairs and neither ties nor zeros; with ties or zeros, every sign flip enumerated at 13 pairs
//! or fewer (SciPy's permutation test, exhaustive there), else the normal approximation with
//! the tie correction.

use super::ranks::average_ranks;
use super::{Alternative, normal_sf};

/// The two-sided p value of the signed-rank test of `x` against `y` (pairs with a NaN left
/// out); 1 when every difference is zero, NaN without pairs.
pub fn wilcoxon(x: &[f64], y: &[f64]) -> f64 {
    signed_rank(&differences(x, y), Alternative::TwoSided)
}

/// x − y over the pairs without a NaN.
pub fn differences(x: &[f64], y: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(y)
        .filter(|(a, b)| !(a.is_nan() || b.is_nan()))
        .map(|(a, b)| a - b)
        .collect()
}

/// The p value of the signed-rank test that the differences `d` (NaN left out) are centred
/// on zero, against `alternative` (`Less`: centred below); 1 when every difference is zero,
/// NaN without differences.
pub fn signed_rank(d: &[f64], alternative: Alternative) -> f64 {
    let d: Vec<f64> = d.iter().copied().filter(|v| !v.is_nan()).collect();
    if d.is_empty() {
        return f64::NAN;
    }
    let nonzero: Vec<f64> = d.iter().copied().filter(|&v| v != 0.0).collect();
    if nonzero.is_empty() {
        return 1.0;
    }
    let (ranks, ties) = average_ranks(&nonzero.iter().map(|v| v.abs()).collect::<Vec<_>>());
    let r_plus: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(v, _)| **v > 0.0)
        .map(|(_, r)| r)
        .sum();
    let zeros = d.len() - nonzero.len();
    let n = nonzero.len() as f64;
    if d.len() <= 50 && ties == 0.0 && zeros == 0 {
        return exact(nonzero.len(), r_plus, alternative);
    }
    if d.len() <= 13 {
        return every_sign(&nonzero, &ranks, r_plus, alternative);
    }
    let mean = n * (n + 1.0) / 4.0;
    let se = ((n * (n + 1.0) * (2.0 * n + 1.0) - ties / 2.0) / 24.0).sqrt();
    let z = (r_plus - mean) / se;
    match alternative {
        Alternative::TwoSided => (2.0 * normal_sf(z.abs())).min(1.0),
        Alternative::Less => normal_sf(-z),
        Alternative::Greater => normal_sf(z),
    }
}

/// P(R⁺ = r) for r = 0 ..= n(n + 1)/2 under the null (each rank's sign a fair coin).
fn null_distribution(n: usize) -> Vec<f64> {
    let mut c = vec![1.0];
    for k in 1..=n {
        let mut next = vec![0.0; k * (k + 1) / 2 + 1];
        for (r, &p) in c.iter().enumerate() {
            next[r] += 0.5 * p;
            next[r + k] += 0.5 * p;
        }
        c = next;
    }
    c
}

/// P(R⁺ ≤ r) (`Less`), P(R⁺ ≥ r) (`Greater`) or 2 min of the two, at most 1, by the exact
/// distribution (r a whole number here).
fn exact(n: usize, r_plus: f64, alternative: Alternative) -> f64 {
    let pmf = null_distribution(n);
    let mean = n as f64 * (n as f64 + 1.0) / 4.0;
    let (lo, hi) = (r_plus.ceil() as usize, r_plus.floor() as usize);
    // As SciPy sums: the nearer tail directly, the farther as one less the other.
    let cdf = |k: usize| match k as f64 <= mean {
        true => pmf[..=k].iter().sum::<f64>(),
        false => 1.0 - pmf[k + 1..].iter().sum::<f64>(),
    };
    let sf = |k: usize| match k as f64 <= mean {
        true => pmf[k..].iter().sum::<f64>(),
        false => 1.0 - pmf[..k].iter().sum::<f64>(),
    };
    match alternative {
        Alternative::TwoSided => (2.0 * sf(hi).min(cdf(lo))).clamp(0.0, 1.0),
        Alternative::Less => cdf(lo).clamp(0.0, 1.0),
        Alternative::Greater => sf(hi).clamp(0.0, 1.0),
    }
}

/// The p value over all 2ⁿ sign assignments of the differences (SciPy's exhaustive
/// permutation test): the share of R⁺ values at or below (`Less`) or at or above (`Greater`)
/// the observed one, or twice the smaller, at most 1 (with SciPy's relative tolerance of
/// 100 ε on the comparison).
fn every_sign(nonzero: &[f64], ranks: &[f64], observed: f64, alternative: Alternative) -> f64 {
    // Zero differences flip to zero: they only multiply both counts by 2 each, which cancels.
    let n = nonzero.len();
    let gamma = (observed * 100.0 * f64::EPSILON).abs();
    let (mut below, mut above) = (0u64, 0u64);
    for mask in 0u64..1 << n {
        let r: f64 = (0..n)
            .filter(|&i| (nonzero[i] > 0.0) != (mask >> i & 1 == 1))
            .map(|i| ranks[i])
            .sum();
        below += (r <= observed + gamma) as u64;
        above += (r >= observed - gamma) as u64;
    }
    let total = (1u64 << n) as f64;
    match alternative {
        Alternative::TwoSided => (2.0 * (below.min(above) as f64) / total).min(1.0),
        Alternative::Less => below as f64 / total,
        Alternative::Greater => above as f64 / total,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-worked: d = (1, 2, 3, −4, 5), no ties: R⁺ = 11 of 15, and P(R⁺ ≥ 11) = P(R⁺ ≤ 4)
    /// = 7/32 under n = 5 (the rank sets {}, {1}, {2}, {3}, {4}, {1, 2}, {1, 3}), so p = 2 · 7/32.
    #[test]
    fn the_exact_signed_rank_test_matches_counting() {
        let x = [1.0, 2.0, 3.0, -4.0, 5.0];
        let p = wilcoxon(&x, &[0.0; 5]);
        assert!((p - 14.0 / 32.0).abs() < 1e-15, "{p}");
        assert_eq!(wilcoxon(&[1.0, 2.0], &[1.0, 2.0]), 1.0);
        // One-sided: P(R⁺ ≥ 11) = 7/32, P(R⁺ ≤ 11) = 1 − P(R⁺ ≥ 12) = 1 − 5/32 (the sets
        // {}, {1}, {2}, {3}, {1, 2} have R⁻ ≤ 3).
        let p = signed_rank(&x, Alternative::Greater);
        assert!((p - 7.0 / 32.0).abs() < 1e-15, "{p}");
        let p = signed_rank(&x, Alternative::Less);
        assert!((p - 27.0 / 32.0).abs() < 1e-15, "{p}");
    }
}
