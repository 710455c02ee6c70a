//! Percentile-bootstrap intervals of a difference of medians (as SciPy's `bootstrap` draws
//! them: 9,999 resamples, the percentile method, at the level asked for: a table asks
//! for 1 − α/m over its m tests, Bonferroni's), from a fixed seed of their own,
//! so that a table is the same each time it is written. The resamples are not NumPy's, so an
//! interval may differ from SciPy's in its last digits; the p values do not.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{median, quantile_sorted};

/// Resamples per interval, and the seed every interval starts from.
const RESAMPLES: usize = 9999;
const SEED: u64 = 28;

/// An interval at the level it was asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BootstrapInterval {
    pub low: f64,
    pub high: f64,
}

/// median(x) − median(y) and its percentile-bootstrap interval at `level` (0.95: 95 %).
/// `paired`: x[i] and y[i] come from one seed and are resampled together (pairs with a NaN
/// left out); else each sample is resampled on its own (NaNs left out). NaN without values.
pub fn difference_interval(x: &[f64], y: &[f64], paired: bool, level: f64) -> (f64, BootstrapInterval) {
    let (x, y): (Vec<f64>, Vec<f64>) = if paired {
        x.iter()
            .zip(y)
            .filter(|(a, b)| !(a.is_nan() || b.is_nan()))
            .map(|(a, b)| (*a, *b))
            .unzip()
    } else {
        let keep = |v: &[f64]| v.iter().copied().filter(|a| !a.is_nan()).collect::<Vec<_>>();
        (keep(x), keep(y))
    };
    let nan = BootstrapInterval {
        low: f64::NAN,
        high: f64::NAN,
    };
    if x.is_empty() || y.is_empty() {
        return (f64::NAN, nan);
    }
    let d = median(&x) - median(&y);
    let constant = |v: &[f64]| v.iter().all(|a| *a == v[0]);
    if (x.len() < 2 && y.len() < 2) || (constant(&x) && constant(&y)) {
        return (d, BootstrapInterval { low: d, high: d });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let (mut bx, mut by) = (vec![0.0; x.len()], vec![0.0; y.len()]);
    let mut stats: Vec<f64> = (0..RESAMPLES)
        .map(|_| {
            if paired {
                for (i, slot) in bx.iter_mut().enumerate() {
                    let j = rng.random_range(0..x.len());
                    *slot = x[j];
                    by[i] = y[j];
                }
            } else {
                bx.iter_mut().for_each(|s| *s = x[rng.random_range(0..x.len())]);
                by.iter_mut().for_each(|s| *s = y[rng.random_range(0..y.len())]);
            }
            median(&bx) - median(&by)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    (
        d,
        BootstrapInterval {
            low: quantile_sorted(&stats, (1.0 - level) / 2.0),
            high: quantile_sorted(&stats, (1.0 + level) / 2.0),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A shift of 1 between paired samples with the same noise: every resample's difference
    /// is 1 (the interval collapses on it); unpaired, the interval holds 1.
    #[test]
    fn a_constant_shift_is_found_with_its_interval() {
        let x: Vec<f64> = (0..30).map(|i| (i * 7 % 11) as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| v - 1.0).collect();
        let (d, ci) = difference_interval(&x, &y, true, 0.95);
        assert_eq!((d, ci.low, ci.high), (1.0, 1.0, 1.0));
        let (d, ci) = difference_interval(&x, &y, false, 0.95);
        assert_eq!(d, 1.0);
        assert!(ci.low < 1.0 && ci.high > 1.0, "{ci:?}");
        // A Bonferroni level over 10 tests (99.5 %) widens it.
        let (_, wide) = difference_interval(&x, &y, false, 1.0 - 0.05 / 10.0);
        assert!(
            wide.low <= ci.low && wide.high >= ci.high && wide != ci,
            "{wide:?}"
        );
    }
}
