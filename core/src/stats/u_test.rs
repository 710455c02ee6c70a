//! The Mann–Whitney U test of two independent samples, as SciPy 1.17's
//! `scipy.stats.mannwhitneyu(x, y, alternative=...)` computes it (method "auto"): the exact distribution of U
//! when one sample has at most 8 values and nothing is tied, else the normal approximation
//! with the tie correction and a continuity correction of ½.

use super::ranks::average_ranks;
use super::{Alternative, normal_sf};

/// The two-sided p value of the U test of `x` against `y` (NaNs left out); NaN if either is
/// empty.
pub fn mann_whitney(x: &[f64], y: &[f64]) -> f64 {
    u_test(x, y, Alternative::TwoSided)
}

/// The p value of the U test of `x` against `y` (NaNs left out) for `alternative`
/// (`Greater`: x tends to exceed y); NaN if either sample is empty.
pub fn u_test(x: &[f64], y: &[f64], alternative: Alternative) -> f64 {
    let x: Vec<f64> = x.iter().copied().filter(|v| !v.is_nan()).collect();
    let y: Vec<f64> = y.iter().copied().filter(|v| !v.is_nan()).collect();
    let (n1, n2) = (x.len(), y.len());
    if n1 == 0 || n2 == 0 {
        return f64::NAN;
    }
    let all: Vec<f64> = x.iter().chain(&y).copied().collect();
    let (ranks, ties) = average_ranks(&all);
    let r1: f64 = ranks[..n1].iter().sum();
    let u1 = r1 - (n1 * (n1 + 1)) as f64 / 2.0;
    let u2 = (n1 * n2) as f64 - u1;
    // SciPy: the upper tail of U₁ (greater), of U₂ (less), or twice that of the larger.
    let (u, f) = match alternative {
        Alternative::Greater => (u1, 1.0),
        Alternative::Less => (u2, 1.0),
        Alternative::TwoSided => (u1.max(u2), 2.0),
    };
    let p = if (n1 > 8 && n2 > 8) || ties > 0.0 {
        let (a, b) = (n1 as f64, n2 as f64);
        let n = a + b;
        let s = (a * b / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)))).sqrt();
        f * normal_sf((u - a * b / 2.0 - 0.5) / s)
    } else {
        f * exact_sf(n1, n2, u as usize)
    };
    p.clamp(0.0, 1.0)
}

/// P(U ≥ u) for samples of n1 and n2 without ties, from the counts of the arrangements with
/// each U (the number of (i, j) with x_i > y_j): c(n1, n2, u) = c(n1 − 1, n2, u − n2) +
/// c(n1, n2 − 1, u) (Mann and Whitney 1947), summed from the nearer end as SciPy does.
fn exact_sf(n1: usize, n2: usize, u: usize) -> f64 {
    let top = n1 * n2;
    // arrangements[i][j][k]: orders of i x's and j y's with U = k. The largest value is an
    // x, above all j y's (U − j from the rest), or a y (U from the rest).
    let mut arrangements = vec![vec![Vec::new(); n2 + 1]; n1 + 1];
    for i in 0..=n1 {
        for j in 0..=n2 {
            if i == 0 || j == 0 {
                arrangements[i][j] = vec![1.0];
                continue;
            }
            let mut c = vec![0.0; i * j + 1];
            for (k, v) in arrangements[i - 1][j].iter().enumerate() {
                c[k + j] += v;
            }
            for (k, v) in arrangements[i][j - 1].iter().enumerate() {
                c[k] += v;
            }
            arrangements[i][j] = c;
        }
    }
    let c = &arrangements[n1][n2];
    let total: f64 = c.iter().sum();
    let pmf = |k: usize| c[k] / total;
    let kc = top - u;
    if u < kc {
        1.0 - (0..=u).map(pmf).sum::<f64>() + pmf(u)
    } else {
        (0..=kc).map(pmf).sum::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x = (1, 2), y = (3, 4, 5): U₁ = 0, U = 6 = n1·n2, and only 1 of the C(5, 2) = 10
    /// arrangements is as extreme on each side: p = 2/10.
    #[test]
    fn the_exact_u_test_matches_counting() {
        let p = mann_whitney(&[1.0, 2.0], &[3.0, 4.0, 5.0]);
        assert!((p - 0.2).abs() < 1e-15, "{p}");
        // One-sided: U₁ = 0 is the least of the 10 (less: 1/10), and every arrangement has
        // U₁ ≥ 0 (greater: 1).
        assert!((u_test(&[1.0, 2.0], &[3.0, 4.0, 5.0], Alternative::Less) - 0.1).abs() < 1e-15);
        assert!((u_test(&[1.0, 2.0], &[3.0, 4.0, 5.0], Alternative::Greater) - 1.0).abs() < 1e-15);
        let sf = exact_sf(2, 3, 3);
        // U over 2 × 3: counts 1, 1, 2, 2, 2, 1, 1 for U = 0..6: P(U ≥ 3) = 6/10.
        assert!((sf - 0.6).abs() < 1e-15, "{sf}");
    }
}
