//! A sweep folder's figures: each metric's median and quartiles over the seeds against the
//! first axis, one line per value of the others, and a heatmap where two axes vary.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{
    Chart, Heatmap, Kind, LINE_ASPECT, Options, PlotError, Series, Table, readable, save, save_heatmap,
    short, single, with_unit,
};

/// Median and quartiles (Tukey's hinges: medians of the lower and upper halves) of the
/// finite values: an interval inside the data, so never below zero for a metric that
/// cannot be, and honest for skewed metrics.
pub fn median_quartiles(v: &[f64]) -> (f64, f64, f64) {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let median = |x: &[f64]| {
        let n = x.len();
        if n % 2 == 1 {
            x[n / 2]
        } else {
            0.5 * (x[n / 2 - 1] + x[n / 2])
        }
    };
    let n = v.len();
    let (lower, upper) = (&v[..n.div_ceil(2)], &v[n / 2..]);
    (median(&v), median(lower), median(upper))
}

/// Whether values span at least `decades` powers of ten and are all positive: then an axis
/// is drawn on a log scale.
fn spans_decades(v: impl Iterator<Item = f64>, decades: f64) -> bool {
    let (mut lo, mut hi, mut any) = (f64::INFINITY, 0.0f64, false);
    for x in v.filter(|x| x.is_finite()) {
        if x <= 0.0 {
            return false;
        }
        (lo, hi, any) = (lo.min(x), hi.max(x), true);
    }
    any && hi / lo >= 10f64.powf(decades)
}

const SWEEP_METRICS: [&str; 7] = [
    "formation_error_final_m",
    "settle_time_s",
    "pdr",
    "min_separation_m",
    "collisions",
    "control_cost",
    "connected_fraction",
];

pub(super) fn sweep_figures(dir: &Path, opts: &Options) -> Result<Vec<PathBuf>, PlotError> {
    let t = Table::read(&dir.join("runs.csv"))?;
    let (seed, status) = (t.need("seed")?, t.need("status")?);
    let swept: Vec<String> = t.header[seed + 1..status].to_vec();
    let x_key = opts
        .x
        .clone()
        .or_else(|| swept.first().cloned())
        .ok_or_else(|| PlotError::Empty {
            table: t.path.clone(),
            what: "the sweep has no swept key",
        })?;
    let group_key = opts
        .group
        .clone()
        .or_else(|| swept.iter().find(|k| **k != x_key).cloned());
    let xi = t.need(&x_key)?;
    let gi = group_key.as_ref().and_then(|g| t.col(g));
    let metrics: Vec<String> = if opts.metrics.is_empty() {
        SWEEP_METRICS
            .iter()
            .filter(|m| t.col(m).is_some())
            .map(|m| m.to_string())
            .collect()
    } else {
        opts.metrics.clone()
    };
    // A key whose values are names (policies, modems) is drawn as categories, every one
    // labelled, in the order the heatmap takes them.
    let mut names: Vec<String> = t.rows.iter().map(|r| r[xi].clone()).collect();
    names.sort_by(numeric_order);
    names.dedup();
    let categories = if names.iter().all(|x| x.parse::<f64>().is_ok()) {
        Vec::new()
    } else {
        names
    };
    let x_of = |x: &str| match categories.iter().position(|c| c == x) {
        Some(i) => Some(i as f64),
        None => x.parse::<f64>().ok(),
    };
    let mut out = Vec::new();
    for metric in &metrics {
        let mi = t.need(metric)?;
        // group → x → values (ok runs only; NaN values, such as never-settled, left out).
        let mut data: BTreeMap<String, BTreeMap<String, Vec<f64>>> = BTreeMap::new();
        for r in t
            .rows
            .iter()
            .filter(|r| r.get(status).map(String::as_str) == Some("ok"))
        {
            let g = gi.map(|i| r[i].clone()).unwrap_or_default();
            let v = r[mi].parse().unwrap_or(f64::NAN);
            data.entry(g)
                .or_default()
                .entry(r[xi].clone())
                .or_default()
                .push(v);
        }
        let mut c = Chart {
            title: format!("{} (median and quartiles over replications)", readable(metric)),
            x_label: with_unit(&x_key),
            y_label: with_unit(metric),
            marks_x: opts.marks_x.clone(),
            legend_title: group_key.as_deref().map(with_unit).unwrap_or_default(),
            x_categories: categories.iter().map(|c| short(c)).collect(),
            ..Default::default()
        };
        for (i, (g, by_x)) in data.iter().enumerate() {
            let mut pts: Vec<(f64, f64, f64, f64)> = by_x
                .iter()
                .filter_map(|(x, v)| {
                    let (m, lo, hi) = median_quartiles(v);
                    x_of(x).filter(|_| m.is_finite()).map(|x| (x, m, lo, hi))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = if group_key.is_some() {
                short(g)
            } else {
                String::new()
            };
            // Names have no order between them to draw a line along.
            let kind = if categories.is_empty() {
                Kind::Line
            } else {
                Kind::Points
            };
            let mut s = Series::new(label, pts.iter().map(|p| (p.0, p.1)).collect(), kind, i);
            s.err = Some(pts.iter().map(|p| (p.2, p.3)).collect());
            c.series.push(s);
        }
        if c.series.iter().all(|s| s.points.is_empty()) {
            // Never an empty figure: said, and the other metrics drawn.
            eprintln!("note: no sweep_{metric}: no run with status ok has a value of `{metric}`");
            continue;
        }
        // Log axes where the data span decades (x: one and a half, y: three).
        c.log_x = categories.is_empty()
            && spans_decades(c.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)), 1.5);
        c.log_y = spans_decades(c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)), 3.0);
        out.extend(save(
            &single(c, LINE_ASPECT, opts.width_in),
            dir,
            &format!("sweep_{metric}"),
        )?);
        if let Some(g) = group_key.as_ref().filter(|_| swept.len() >= 2) {
            out.extend(heatmap(&data, &x_key, g, metric, opts.width_in, dir)?);
        }
    }
    if out.is_empty() {
        return Err(PlotError::Empty {
            table: t.path.clone(),
            what: "no run with status ok has a value of any metric asked for: nothing to draw",
        });
    }
    Ok(out)
}

/// Swept values in order: numbers by value, names (and a name beside a number) as text.
fn numeric_order(a: &String, b: &String) -> std::cmp::Ordering {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => x.total_cmp(&y),
        _ => a.cmp(b),
    }
}

/// A sweep over two keys as a grid: x against the group key, each cell the median of the
/// metric over its replications.
fn heatmap(
    data: &BTreeMap<String, BTreeMap<String, Vec<f64>>>,
    x_key: &str,
    y_key: &str,
    metric: &str,
    width_in: f64,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut xs: Vec<String> = data.values().flat_map(|m| m.keys().cloned()).collect();
    xs.sort_by(numeric_order);
    xs.dedup();
    let mut ys: Vec<String> = data.keys().cloned().collect();
    ys.sort_by(numeric_order);
    let values: Vec<Vec<f64>> = ys
        .iter()
        .map(|y| {
            xs.iter()
                .map(|x| data[y].get(x).map_or(f64::NAN, |v| median_quartiles(v).0))
                .collect()
        })
        .collect();
    let log = spans_decades(values.iter().flatten().copied(), 3.0);
    let h = Heatmap {
        title: format!("{} (median over replications)", readable(metric)),
        x_label: with_unit(x_key),
        y_label: with_unit(y_key),
        x: xs.iter().map(|v| short(v)).collect(),
        y: ys.iter().map(|v| short(v)).collect(),
        values,
        log,
        value_label: with_unit(metric),
        width_in,
    };
    save_heatmap(&h, dir, &format!("heatmap_{metric}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_quartiles_stay_inside_the_data() {
        // 1..=7: median 4, hinges 2.5 and 5.5 (Tukey); NaN left out.
        assert_eq!(
            median_quartiles(&[7.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, f64::NAN]),
            (4.0, 2.5, 5.5)
        );
        // A skewed non-negative sample: the interval stays above zero.
        let (m, lo, hi) = median_quartiles(&[0.0, 0.0, 0.001, 0.002, 30.0]);
        assert_eq!((m, lo, hi), (0.001, 0.0, 0.002));
        assert_eq!(median_quartiles(&[5.0]), (5.0, 5.0, 5.0));
        assert!(spans_decades([1.0, 1000.0].into_iter(), 3.0));
        assert!(!spans_decades([0.0, 1000.0].into_iter(), 3.0));
    }
}
