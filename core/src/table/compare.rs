//! One metric of one row against the baseline's: its summary, its tests (the difference, and
//! equivalence within the metric's smallest effect), and Holm's correction over the table.

use super::{Cell, Comparison, Metric, Row};
use crate::metrics::smallest_effect;
use crate::stats;

/// One metric of a row: its summary, and with `compare` the comparison with the baseline
/// (its interval comes once the table knows its number of tests). `never` of x's and of
/// y's runs are censored at the end (they hold the largest values); equivalence is not
/// claimed where either median rests on one (two lower bounds say nothing of each other).
pub(super) fn cell(m: &Metric, x: &[f64], y: &[f64], compare: bool, paired: bool, never: [usize; 2]) -> Cell {
    // Whether the q-th quantile of v rests on one of its k censored (largest) values.
    let on_censored = |v: &[f64], k: usize, q: f64| {
        let n = v.iter().filter(|a| !a.is_nan()).count();
        k > 0 && ((n.max(1) - 1) as f64 * q).ceil() as usize >= n.saturating_sub(k)
    };
    match m.is_event() {
        false => {
            let (median, q1, q3) = stats::summary(x);
            let against = compare.then(|| {
                // Paired, over the pairs with both values.
                let (xs, ys): (Vec<f64>, Vec<f64>) = match paired {
                    true => x
                        .iter()
                        .zip(y)
                        .filter(|(a, b)| !(a.is_nan() || b.is_nan()))
                        .unzip(),
                    false => (x.to_vec(), y.to_vec()),
                };
                let difference = stats::median(&xs) - stats::median(&ys);
                let p = match paired {
                    true => stats::wilcoxon(x, y),
                    false => stats::mann_whitney(x, y),
                };
                let delta = smallest_effect(m.name()).against(stats::median(&ys));
                let bounded = on_censored(x, never[0], 0.5) || on_censored(y, never[1], 0.5);
                Comparison {
                    difference,
                    interval: None,
                    p,
                    holm: f64::NAN,
                    delta,
                    equivalence: match bounded {
                        true => f64::NAN,
                        false => stats::equivalence(x, y, paired, delta),
                    },
                    equivalence_holm: f64::NAN,
                }
            });
            let bound = |q| on_censored(x, never[0], q);
            Cell::Values {
                median,
                q1,
                q3,
                censored: never[0],
                bounds: [bound(0.5), bound(0.25), bound(0.75)],
                against,
            }
        }
        true => {
            // x, y: 1 for a run with the event, 0 without, NaN unknown; over the runs with
            // a value (paired: the pairs with both).
            let event = |v: &f64| *v > 0.5;
            let known = |v: &[f64]| v.iter().filter(|a| !a.is_nan()).count();
            let with = x.iter().filter(|v| event(v)).count();
            let against = compare.then(|| {
                let base = y.iter().filter(|v| event(v)).count();
                let p = if paired {
                    let both = || x.iter().zip(y).filter(|(a, b)| !(a.is_nan() || b.is_nan()));
                    let only_x = both().filter(|(a, b)| event(a) && !event(b)).count();
                    let only_y = both().filter(|(a, b)| !event(a) && event(b)).count();
                    stats::mcnemar_exact(only_x as u64, only_y as u64)
                } else {
                    let (a, c) = (with as u64, base as u64);
                    stats::fisher_exact(a, known(x) as u64 - a, c, known(y) as u64 - c)
                };
                Comparison {
                    difference: with as f64 / known(x).max(1) as f64 - base as f64 / known(y).max(1) as f64,
                    interval: None,
                    p,
                    holm: f64::NAN,
                    delta: f64::NAN,
                    equivalence: f64::NAN,
                    equivalence_holm: f64::NAN,
                }
            });
            Cell::Events {
                with,
                of: known(x),
                against,
            }
        }
    }
}

/// Holm's correction over every p value of the table's rows, and apart over their
/// equivalence tests; the number of p values (the family of the differences).
pub(super) fn holm_over<'a>(rows: impl Iterator<Item = &'a mut Row>) -> usize {
    let mut tests: Vec<&mut Comparison> = rows
        .flat_map(|r| r.cells.iter_mut())
        .filter_map(Cell::against_mut)
        .collect();
    let ps: Vec<f64> = tests.iter().map(|a| a.p).collect();
    let es: Vec<f64> = tests.iter().map(|a| a.equivalence).collect();
    for (a, (h, e)) in tests
        .iter_mut()
        .zip(stats::holm(&ps).into_iter().zip(stats::holm(&es)))
    {
        (a.holm, a.equivalence_holm) = (h, e);
    }
    ps.iter().filter(|p| !p.is_nan()).count()
}
