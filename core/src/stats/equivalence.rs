//! Equivalence within a smallest effect worth reporting (issue 53): Schuirmann's two one-sided
//! tests (TOST; Schuirmann 1987, *J. Pharmacokinet. Biopharm.* 15:657) with the rank test the
//! design calls for. The shift x − y is shown to lie within (−δ, δ) when both "the shift is
//! below δ" and "the shift is above −δ" are significant; the p value is the larger of the two.

use super::Alternative;
use super::signed_rank::{differences, signed_rank};
use super::u_test::u_test;

/// The TOST p value that x − y lies within ±`delta`: paired (pairs with a NaN left out), the
/// signed-rank tests of the differences less δ (`Less`) and plus δ (`Greater`), as SciPy's
/// `wilcoxon(d - δ, alternative="less")` and `wilcoxon(d + δ, alternative="greater")`;
/// unpaired, the U tests of x − δ (`Less`) and x + δ (`Greater`) against y. NaN when δ is not
/// positive (nothing can be shown equivalent) or there are no values.
pub fn equivalence(x: &[f64], y: &[f64], paired: bool, delta: f64) -> f64 {
    if !(delta > 0.0) {
        return f64::NAN;
    }
    let shifted = |v: &[f64], by: f64| v.iter().map(|a| a + by).collect::<Vec<f64>>();
    let (below, above) = match paired {
        true => {
            let d = differences(x, y);
            (
                signed_rank(&shifted(&d, -delta), Alternative::Less),
                signed_rank(&shifted(&d, delta), Alternative::Greater),
            )
        }
        false => (
            u_test(&shifted(x, -delta), y, Alternative::Less),
            u_test(&shifted(x, delta), y, Alternative::Greater),
        ),
    };
    below.max(above)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-worked: differences (0.1, −0.2, 0.3, −0.4, 0.5) against δ = 1 are all inside it:
    /// d − 1 is all negative (R⁺ = 0: P(R⁺ ≤ 0) = 1/32) and d + 1 all positive (P(R⁺ ≥ 15) =
    /// 1/32), so p = 1/32. Against δ = 0.35, d − δ = (−0.25, −0.55, −0.05, −0.75, 0.15) has
    /// R⁺ = 2 (P(R⁺ ≤ 2) = 3/32: {}, {1}, {2}) and d + δ one negative of rank 1 (P(R⁺ ≥ 14)
    /// = 2/32): p = 3/32.
    #[test]
    fn differences_well_inside_delta_are_equivalent() {
        let x = [0.1, -0.2, 0.3, -0.4, 0.5];
        let y = [0.0; 5];
        assert!((equivalence(&x, &y, true, 1.0) - 1.0 / 32.0).abs() < 1e-15);
        assert!((equivalence(&x, &y, true, 0.35) - 3.0 / 32.0).abs() < 1e-15);
        assert!(equivalence(&x, &y, true, 0.0).is_nan());
        // Unpaired, x ± 10 lies wholly below or above y: each U test is at its extreme,
        // 1/C(10, 5) = 1/252.
        let (a, b) = ([1.0, 2.0, 3.0, 4.0, 5.0], [1.5, 2.5, 3.5, 4.5, 5.5]);
        let p = equivalence(&a, &b, false, 10.0);
        assert!((p - 1.0 / 252.0).abs() < 1e-15, "{p}");
    }
}
