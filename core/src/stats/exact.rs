//! Exact tests of counts of runs with an event: McNemar's for runs paired by seed (a binomial
//! test on the pairs where only one setting had the event, SciPy's `binomtest(k, n, 0.5)`),
//! Fisher's for independent runs (SciPy's `fisher_exact`, two-sided: the tables at most as
//! probable as the one observed). Probabilities come from whole binomial coefficients, so
//! tables equally probable compare equal.

/// C(n, k) exactly (n ≤ 130 fits; larger n is refused by the callers' sizes).
fn choose(n: u64, k: u64) -> u128 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    (1..=k).fold(1u128, |c, i| c * (n - k + i) as u128 / i as u128)
}

/// Two-sided exact McNemar p value: `only_a` pairs had the event only in the first setting,
/// `only_b` only in the second (1 when none differ).
pub fn mcnemar_exact(only_a: u64, only_b: u64) -> f64 {
    let n = only_a + only_b;
    if n == 0 {
        return 1.0;
    }
    let k = only_a.min(only_b);
    if 2 * k == n {
        return 1.0;
    }
    if n > 120 {
        // P(X ≤ k) for X ~ B(n, ½) through logarithms.
        let ln = |j: u64| {
            libm::lgamma((n + 1) as f64) - libm::lgamma((j + 1) as f64) - libm::lgamma((n - j + 1) as f64)
        };
        let tail: f64 = (0..=k)
            .map(|j| (ln(j) - n as f64 * std::f64::consts::LN_2).exp())
            .sum();
        return (2.0 * tail).min(1.0);
    }
    let tail: u128 = (0..=k).map(|j| choose(n, j)).sum();
    (2.0 * tail as f64 / 2f64.powi(n as i32)).min(1.0)
}

/// Two-sided Fisher exact p value of the table [[a, b], [c, d]] (rows: settings; columns:
/// runs with and without the event); 1 where a row or column is empty.
pub fn fisher_exact(a: u64, b: u64, c: u64, d: u64) -> f64 {
    let (n1, n2, n) = (a + b, c + d, a + c);
    if n1 == 0 || n2 == 0 || n == 0 || b + d == 0 {
        return 1.0;
    }
    let (lo, hi) = (n.saturating_sub(n2), n.min(n1));
    if n1 + n2 > 120 {
        let ln = |m: u64, k: u64| {
            libm::lgamma((m + 1) as f64) - libm::lgamma((k + 1) as f64) - libm::lgamma((m - k + 1) as f64)
        };
        let pmf = |x: u64| (ln(n1, x) + ln(n2, n - x) - ln(n1 + n2, n)).exp();
        let at = pmf(a) * (1.0 + 1e-14);
        return (lo..=hi).map(pmf).filter(|&p| p <= at).sum::<f64>().min(1.0);
    }
    // Weights C(n1, x) C(n2, n − x) of each table, over C(n1 + n2, n).
    let weight = |x: u64| choose(n1, x) * choose(n2, n - x);
    let observed = weight(a);
    let total = choose(n1 + n2, n);
    let tail: u128 = (lo..=hi).map(weight).filter(|&w| w <= observed).sum();
    (tail as f64 / total as f64).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// scipy.stats.fisher_exact([[6, 2], [1, 4]]).pvalue = 0.10256410256410256 and
    /// binomtest(3, 15).pvalue = 0.03515625 = 2 · P(X ≤ 3) = 2 · 576/32768.
    #[test]
    fn exact_tests_match_hand_worked_values() {
        // [[6, 2], [1, 4]]: margins 8, 5 and 7; tables x = 2..7 weigh C(8, x) C(5, 7 − x):
        // 28, 280, 700, 560, 140 (x = 6: observed), 8 (x = 7); at most 140: 28 + 140 + 8 = 176
        // of C(13, 7) = 1716.
        assert!((fisher_exact(6, 2, 1, 4) - 176.0 / 1716.0).abs() < 1e-15);
        assert!((fisher_exact(6, 2, 1, 4) - 0.10256410256410256).abs() < 1e-15);
        assert!((mcnemar_exact(3, 12) - 2.0 * 576.0 / 32768.0).abs() < 1e-15);
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        assert_eq!(mcnemar_exact(4, 4), 1.0);
        assert_eq!(fisher_exact(0, 5, 0, 7), 1.0);
    }
}
