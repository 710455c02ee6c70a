//! `shoal plot`: figures from a run's or a sweep's output folder, written beside the data as
//! SVG and PNG (ARCHITECTURE.md §8). Reads only the CSV files the run and sweep sinks wrote.

mod chart;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use chart::{Chart, Figure, Kind, Series, save};

/// A CSV file as columns of text.
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut lines = text.lines();
        let header = crate::output::split_csv(lines.next().unwrap_or(""));
        let rows = lines.map(crate::output::split_csv).collect();
        Ok(Table { header, rows })
    }

    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Column `name` as numbers (NaN where not a number).
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, String> {
        let i = self.col(name).ok_or_else(|| format!("no column `{name}`"))?;
        Ok(self
            .rows
            .iter()
            .map(|r| r.get(i).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN))
            .collect())
    }
}

/// Options of `shoal plot`.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Snapshot times for a run (default: 0, 25, 50, 75, 100 s and the end).
    pub times: Vec<f64>,
    /// Sweep: the swept key on the x axis (default: the first), one line per value of
    /// `group` (default: the second), these metrics (default: a standard set present).
    pub x: Option<String>,
    pub group: Option<String>,
    pub metrics: Vec<String>,
}

/// A figure of one chart.
fn single(chart: Chart, size: (u32, u32)) -> Figure {
    Figure {
        charts: vec![chart],
        cols: 1,
        size,
    }
}

/// Plots whatever `dir` holds: a run (timeseries.csv) or a sweep (runs.csv).
/// Why figures could not be drawn: the data (exit code 2) or writing them (exit code 1).
#[derive(Debug, Clone, PartialEq)]
pub enum PlotError {
    Input(String),
    Output(String),
}

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlotError::Input(m) | PlotError::Output(m) => f.write_str(m),
        }
    }
}

/// Errors in reading and checking the data.
impl From<String> for PlotError {
    fn from(m: String) -> PlotError {
        PlotError::Input(m)
    }
}

impl From<&str> for PlotError {
    fn from(m: &str) -> PlotError {
        PlotError::Input(m.to_string())
    }
}

pub fn plot_dir(dir: &Path, opts: &Options) -> Result<Vec<PathBuf>, PlotError> {
    if dir.join("runs.csv").exists() {
        sweep_figures(dir, opts)
    } else if dir.join("timeseries.csv").exists() {
        run_figures(dir, opts)
    } else {
        Err(PlotError::Input(format!(
            "{}: neither a run (timeseries.csv) nor a sweep (runs.csv)",
            dir.display()
        )))
    }
}

/// Per-agent (t, x, y, err_x, err_y, ref_x, ref_y) rows of a run's time series.
fn by_agent(ts: &Table) -> Result<BTreeMap<usize, Vec<[f64; 7]>>, String> {
    let cols = ["t_s", "x_m", "y_m", "err_x_m", "err_y_m", "ref_x_m", "ref_y_m"].map(|c| ts.numbers(c));
    let cols: Vec<Vec<f64>> = cols.into_iter().collect::<Result<_, _>>()?;
    let agent = ts.numbers("agent")?;
    let mut out: BTreeMap<usize, Vec<[f64; 7]>> = BTreeMap::new();
    for (i, a) in agent.iter().enumerate() {
        out.entry(*a as usize)
            .or_default()
            .push(std::array::from_fn(|c| cols[c][i]));
    }
    Ok(out)
}

fn name(k: usize) -> String {
    if k == 0 {
        "leader".into()
    } else {
        format!("AUV{k}")
    }
}

fn run_figures(dir: &Path, opts: &Options) -> Result<Vec<PathBuf>, PlotError> {
    let ts = Table::read(&dir.join("timeseries.csv"))?;
    let agents = by_agent(&ts)?;
    let mut out = Vec::new();
    // Trajectories with start (●) and end (✕) marked: the paper's Figs. 6 and 9.
    let mut traj = Chart {
        title: "Trajectories".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        equal: true,
        ..Default::default()
    };
    for (&k, rows) in &agents {
        traj.series.push(Series::new(
            name(k),
            rows.iter().map(|r| (r[1], r[2])).collect(),
            Kind::Line,
            k,
        ));
        traj.series
            .push(Series::new("", vec![(rows[0][1], rows[0][2])], Kind::Points, k));
        let l = rows.last().expect("non-empty");
        traj.series
            .push(Series::new("", vec![(l[1], l[2])], Kind::Crosses, k));
    }
    out.extend(save(&single(traj, (900, 800)), dir, "trajectories")?);
    // Formation snapshots (Figs. 3–5): positions (●) and desired positions (✕).
    let end = agents
        .values()
        .next()
        .and_then(|r| r.last())
        .map(|r| r[0])
        .unwrap_or(0.0);
    let mut times = if opts.times.is_empty() {
        vec![0.0, 25.0, 50.0, 75.0, 100.0, end]
    } else {
        opts.times.clone()
    };
    times.retain(|t| *t <= end + 1e-9);
    times.dedup();
    let mut snaps = Vec::new();
    for &t in &times {
        let mut c = Chart {
            title: format!("t = {t:.0} s"),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            equal: true,
            ..Default::default()
        };
        for (&k, rows) in &agents {
            let r = rows
                .iter()
                .min_by(|a, b| (a[0] - t).abs().total_cmp(&(b[0] - t).abs()))
                .expect("non-empty");
            c.series
                .push(Series::new(name(k), vec![(r[1], r[2])], Kind::Points, k));
            c.series
                .push(Series::new("", vec![(r[5], r[6])], Kind::Crosses, k));
        }
        snaps.push(c);
    }
    let cols = times.len().clamp(1, 3);
    let rows = times.len().div_ceil(cols) as u32;
    out.extend(save(
        &Figure {
            charts: snaps,
            cols,
            size: (450 * cols as u32, 400 * rows.max(1)),
        },
        dir,
        "snapshots",
    )?);
    // Tracking error in x and in y (Figs. 7–8, 10–11).
    for (axis, col, stem) in [("x", 3, "tracking_error_x"), ("y", 4, "tracking_error_y")] {
        let mut c = Chart {
            title: format!("Tracking error in {axis}"),
            x_label: "t (s)".into(),
            y_label: format!("{axis} − {axis}_desired (m)"),
            ..Default::default()
        };
        for (&k, rows) in &agents {
            c.series.push(Series::new(
                name(k),
                rows.iter().map(|r| (r[0], r[col])).collect(),
                Kind::Line,
                k,
            ));
        }
        out.extend(save(&single(c, (900, 500)), dir, stem)?);
    }
    // The effective graph: edges and λ2 against time.
    if dir.join("topology.csv").exists() {
        let tp = Table::read(&dir.join("topology.csv"))?;
        let t = tp.numbers("t_s")?;
        let mut charts = Vec::new();
        for (col, label) in [("edges", "edges in use"), ("lambda2", "λ2")] {
            let v = tp.numbers(col)?;
            charts.push(Chart {
                title: format!("Effective graph: {label}"),
                x_label: "t (s)".into(),
                y_label: label.into(),
                series: vec![Series::new("", t.iter().copied().zip(v).collect(), Kind::Line, 0)],
                ..Default::default()
            });
        }
        out.extend(save(
            &Figure {
                charts,
                cols: 1,
                size: (900, 700),
            },
            dir,
            "topology",
        )?);
    }
    // Delivery latency histogram.
    if dir.join("latency.csv").exists() {
        let lt = Table::read(&dir.join("latency.csv"))?;
        let (v, n) = (lt.numbers("latency_s")?, lt.numbers("count")?);
        if !v.is_empty() {
            let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
            let bins = 40usize;
            let w = ((hi - lo) / bins as f64).max(1e-6);
            let mut counts = vec![0.0; bins + 1];
            for (x, c) in v.iter().zip(&n) {
                counts[(((x - lo) / w) as usize).min(bins)] += c;
            }
            let pts = counts
                .iter()
                .enumerate()
                .map(|(i, c)| (lo + (i as f64 + 0.5) * w, *c))
                .collect();
            let c = Chart {
                title: "Delivery latency".into(),
                x_label: "latency (s)".into(),
                y_label: "packets".into(),
                series: vec![Series::new("", pts, Kind::Bars(w * 0.9), 0)],
                ..Default::default()
            };
            out.extend(save(&single(c, (800, 500)), dir, "latency")?);
        }
    }
    Ok(out)
}

/// Two-sided 95 % Student t quantile for `df` degrees of freedom.
pub fn t95(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
        2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
        2.045, 2.042,
    ];
    if df == 0 {
        f64::NAN
    } else {
        T.get(df - 1).copied().unwrap_or(1.96)
    }
}

/// Mean and 95 % confidence half-width of the finite values.
pub fn mean_ci(v: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return (m, 0.0);
    }
    let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
    (m, t95(n - 1) * sd / (n as f64).sqrt())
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

fn sweep_figures(dir: &Path, opts: &Options) -> Result<Vec<PathBuf>, PlotError> {
    let t = Table::read(&dir.join("runs.csv"))?;
    let (seed, status) = (
        t.col("seed").ok_or("runs.csv has no seed column")?,
        t.col("status").ok_or("runs.csv has no status column")?,
    );
    let swept: Vec<String> = t.header[seed + 1..status].to_vec();
    let x_key = opts
        .x
        .clone()
        .or_else(|| swept.first().cloned())
        .ok_or("the sweep has no swept key")?;
    let group_key = opts
        .group
        .clone()
        .or_else(|| swept.iter().find(|k| **k != x_key).cloned());
    let xi = t.col(&x_key).ok_or_else(|| format!("no column `{x_key}`"))?;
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
    let mut out = Vec::new();
    for metric in &metrics {
        let mi = t.col(metric).ok_or_else(|| format!("no column `{metric}`"))?;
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
            title: format!("{metric} (mean, 95 % CI)"),
            x_label: x_key.clone(),
            y_label: metric.clone(),
            ..Default::default()
        };
        for (i, (g, by_x)) in data.iter().enumerate() {
            let mut pts: Vec<(f64, f64, f64)> = by_x
                .iter()
                .filter_map(|(x, v)| {
                    let (m, h) = mean_ci(v);
                    x.parse::<f64>().ok().filter(|_| m.is_finite()).map(|x| (x, m, h))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = match &group_key {
                Some(k) => format!("{k} = {g}"),
                None => String::new(),
            };
            let mut s = Series::new(label, pts.iter().map(|p| (p.0, p.1)).collect(), Kind::Line, i);
            s.err = Some(pts.iter().map(|p| p.2).collect());
            c.series.push(s);
        }
        out.extend(save(
            &Figure {
                charts: vec![c],
                cols: 1,
                size: (900, 600),
            },
            dir,
            &format!("sweep_{metric}"),
        )?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confidence_interval_of_a_small_sample() {
        // 1, 2, 3: mean 2, sd 1, t(2) = 4.303 → half-width 4.303/√3 = 2.484.
        let (m, h) = mean_ci(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(m, 2.0);
        assert!((h - 2.4843).abs() < 1e-3, "{h}");
        assert_eq!(mean_ci(&[5.0]), (5.0, 0.0));
    }
}
