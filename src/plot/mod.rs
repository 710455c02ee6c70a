//! `shoal plot`: figures from a run's or a sweep's output folder, written beside the data as
//! SVG and PNG (ARCHITECTURE.md §8). Reads only the CSV files the run and sweep sinks wrote.

pub(crate) mod chart;
mod files;
pub(crate) mod heatmap;
mod sweep;
mod text;
pub mod ticks;
pub mod tl;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use chart::{COLUMN_IN, Chart, Figure, Heatmap, Kind, PAGE_IN, Series, save, save_gif};
pub use heatmap::save_heatmap;
pub use sweep::median_quartiles;
use sweep::sweep_figures;

/// A CSV file of a run or sweep folder as columns of text: its complete rows, each with the
/// line it starts on. A row cut short (a last line without its newline) or of another width
/// than the header is skipped with a line on stderr naming it.
pub struct Table {
    pub path: PathBuf,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    pub lines: Vec<u64>,
}

impl Table {
    pub fn read(path: &Path) -> Result<Table, PlotError> {
        let t = crate::output::CsvTable::read(path).map_err(|e| PlotError::Unreadable {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        for &(line, fields, ended) in &t.torn {
            let end = if ended { "" } else { ", no line end" };
            eprintln!(
                "warning: {}:{line}: skipped a torn row ({fields} of {} fields{end})",
                path.display(),
                t.header.len()
            );
        }
        Ok(Table {
            path: path.to_path_buf(),
            header: t.header,
            rows: t.rows,
            lines: t.lines,
        })
    }

    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Column `name`'s index, which the figures need.
    pub fn need(&self, name: &str) -> Result<usize, PlotError> {
        self.col(name).ok_or_else(|| PlotError::NoColumn {
            table: self.path.clone(),
            column: name.to_string(),
        })
    }

    /// Column `name` as numbers: an empty cell is NaN (no value, as the sinks write it), and
    /// any other text that is not a number is refused with its line and column.
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, PlotError> {
        let i = self.need(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(k, r)| match r[i].as_str() {
                "" => Ok(f64::NAN),
                v => v.parse().map_err(|_| self.bad_cell(k, i, "a number")),
            })
            .collect()
    }

    /// Column `name` as indices below `bound` (the run's agents): whole numbers, refused with
    /// their line and column otherwise, so that no index is taken as another or allocated for.
    pub fn indices(&self, name: &str, bound: usize) -> Result<Vec<usize>, PlotError> {
        let i = self.need(name)?;
        let allowed = format!("an index 0 ≤ i < {bound} (the run's agents)");
        self.rows
            .iter()
            .enumerate()
            .map(|(k, r)| {
                r[i].parse::<usize>()
                    .ok()
                    .filter(|a| *a < bound)
                    .ok_or_else(|| self.bad_cell(k, i, &allowed))
            })
            .collect()
    }

    fn bad_cell(&self, row: usize, col: usize, expected: &str) -> PlotError {
        PlotError::BadCell {
            table: self.path.clone(),
            line: self.lines[row],
            column: col + 1,
            name: self.header[col].clone(),
            value: self.rows[row][col].clone(),
            expected: expected.to_string(),
        }
    }
}

/// How many agents the run in `dir` has (summary.csv's `agents`), or, without a summary, the
/// rows of `table` (a run writes a row per agent and sample): the bound of its agent indices.
pub fn agents_of_run(dir: &Path, table: &Table) -> usize {
    Table::read(&dir.join("summary.csv"))
        .ok()
        .and_then(|s| s.numbers("agents").ok()?.first().copied())
        .filter(|n| n.is_finite() && *n >= 1.0 && *n <= table.rows.len().max(1) as f64)
        .map_or(table.rows.len(), |n| n as usize)
}

/// Options of `shoal plot`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Figure width in inches: a journal's column (3.5, the default) or page (7).
    pub width_in: f64,
    /// Snapshot times for a run (default: 0, 25, 50, 75, 100 s and the end).
    pub times: Vec<f64>,
    /// Sweep: the swept key on the x axis (default: the first), one line per value of
    /// `group` (default: the second), these metrics (default: a standard set present).
    pub x: Option<String>,
    pub group: Option<String>,
    pub metrics: Vec<String>,
    /// Sweep: vertical lines at these x values, with labels (a bound, a threshold).
    pub marks_x: Vec<(f64, String)>,
    /// Run: also `animation.gif`, the map replayed (see [`animate`]).
    pub animate: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            width_in: COLUMN_IN,
            times: Vec::new(),
            x: None,
            group: None,
            metrics: Vec::new(),
            marks_x: Vec::new(),
            animate: false,
        }
    }
}

/// What a metric or key is measured in: its name's suffix (the key reference's rule), or,
/// for the outputs without one, what they count or compare.
fn unit_of(name: &str) -> &'static str {
    const COUNTS: [&str; 12] = [
        "agents",
        "events",
        "packets_sent",
        "packets_delivered",
        "lost_range",
        "lost_channel",
        "lost_collision",
        "lost_half_duplex",
        "topology_switches",
        "collisions",
        "ftc_stale",
        "safety_violations",
    ];
    match (crate::scenario::keys::unit(name), name) {
        ("", "pdr" | "connected_fraction") => "fraction",
        ("", "channel.p") => "probability",
        ("", "mean_lambda2" | "formation.scale") => "dimensionless",
        // Eq. 14 weighs tracking error (m) and thrust (N) by Q and F: no one unit.
        ("", "control_cost") => "weighted, Eq. 14",
        ("", "control_effort") => "N²·s",
        ("", n) if COUNTS.contains(&n) => "count",
        (u, _) => u,
    }
}

/// A metric or key as an axis label with its unit: `settle_time_s` → "settle_time_s (s)",
/// `pdr` → "pdr (fraction)"; a key with no known unit as it is.
fn with_unit(name: &str) -> String {
    match unit_of(name) {
        "" => name.to_string(),
        u => format!("{name} ({u})"),
    }
}

/// A metric's name in a title: words, its unit in brackets (`formation error final (m)`).
fn readable(metric: &str) -> String {
    let words = match crate::scenario::keys::unit(metric) {
        "" => metric,
        _ => &metric[..metric.rfind('_').unwrap_or(metric.len())],
    }
    .replace('_', " ");
    match unit_of(metric) {
        "" => words,
        u => format!("{words} ({u})"),
    }
}

/// A swept value as a label: a file by its name without folder or extension
/// (`../channel-models/ocean-summer.toml` → `ocean-summer`), anything else as it is.
fn short(value: &str) -> String {
    match Path::new(value).file_stem() {
        Some(stem) if value.ends_with(".toml") || value.contains('/') => stem.to_string_lossy().into_owned(),
        _ => value.to_string(),
    }
}

/// Legend entries (no data, in grey) that say what a dot and a cross mark.
fn marker_key(dot: &str, cross: &str) -> [Series; 2] {
    [
        Series::new(dot, Vec::new(), Kind::Points, chart::GREY),
        Series::new(cross, Vec::new(), Kind::Crosses, chart::GREY),
    ]
}

/// A figure of one chart, `aspect` as high as it is wide.
fn single(chart: Chart, aspect: f64, width_in: f64) -> Figure {
    Figure {
        charts: vec![chart],
        cols: 1,
        aspect,
        width_in,
    }
}

/// A line chart's height over its width (the golden ratio's inverse, as in many journals).
const LINE_ASPECT: f64 = 0.62;

/// Why figures (or a replay page) could not be made: the data (exit code 2, `is_input`) or
/// drawing and writing them (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file of the folder cannot be read.
    #[error("{}: {reason}", path.display())]
    Unreadable { path: PathBuf, reason: String },
    /// A table without a column the figures need.
    #[error("{}: no column `{column}`", table.display())]
    NoColumn { table: PathBuf, column: String },
    /// A folder holding neither a run nor a sweep.
    #[error("{}: neither a run (timeseries.csv) nor a sweep (runs.csv)", dir.display())]
    NotAResult { dir: PathBuf },
    /// A cell that is not what its column holds.
    #[error("{}:{line}: column {column} (`{name}`) = `{value}`: expected {expected}", table.display())]
    BadCell {
        table: PathBuf,
        line: u64,
        column: usize,
        name: String,
        value: String,
        expected: String,
    },
    /// A sweep's run id that is not a plain folder name.
    #[error("{}: run id `{id}` is not a plain folder name: nothing is read outside the sweep", table.display())]
    RunId { table: PathBuf, id: String },
    /// A table with nothing to draw (`what` says what is missing).
    #[error("{}: {what}", table.display())]
    Empty { table: PathBuf, what: &'static str },
    /// Drawing or writing the file at `path` failed.
    #[error("{}: {source}", path.display())]
    Output {
        path: PathBuf,
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl PlotError {
    /// Whether the data is at fault (exit code 2), not the drawing or the disk.
    pub fn is_input(&self) -> bool {
        !matches!(self, PlotError::Output { .. })
    }

    /// Drawing or writing `path` failed with `e`.
    pub fn output(path: &Path, e: impl Into<Box<dyn std::error::Error + Send + Sync>>) -> PlotError {
        PlotError::Output {
            path: path.to_path_buf(),
            source: e.into(),
        }
    }
}

/// Plots whatever `dir` holds: a run (timeseries.csv) or a sweep (runs.csv).
pub fn plot_dir(dir: &Path, opts: &Options) -> Result<Vec<PathBuf>, PlotError> {
    if dir.join("runs.csv").exists() {
        sweep_figures(dir, opts)
    } else if dir.join("timeseries.csv").exists() {
        run_figures(dir, opts)
    } else {
        Err(PlotError::NotAResult {
            dir: dir.to_path_buf(),
        })
    }
}

/// Per-agent (t, x, y, err_x, err_y, ref_x, ref_y) rows of a run's time series.
fn by_agent(ts: &Table, agents: usize) -> Result<BTreeMap<usize, Vec<[f64; 7]>>, PlotError> {
    let cols = ["t_s", "x_m", "y_m", "err_x_m", "err_y_m", "ref_x_m", "ref_y_m"].map(|c| ts.numbers(c));
    let cols: Vec<Vec<f64>> = cols.into_iter().collect::<Result<_, _>>()?;
    let agent = ts.indices("agent", agents)?;
    let mut out: BTreeMap<usize, Vec<[f64; 7]>> = BTreeMap::new();
    for (i, a) in agent.iter().enumerate() {
        out.entry(*a)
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

/// Frames in an animation at most; a longer run shows every k-th sample.
pub const MAX_FRAMES: usize = 150;
/// A frame's time on screen, in hundredths of a second (10 frames a second).
pub const FRAME_CS: u16 = 10;
/// Samples of trail behind each vehicle in an animation's frame.
const TRAIL: usize = 30;

/// `animation.gif` of a run: the map at up to [`MAX_FRAMES`] sample times, 10 frames a second,
/// 7 in wide at 96 dpi (672 px, a slide's width), one extent throughout; each vehicle with its
/// trail and its slot, the time in the title and a scale bar.
pub fn animate(dir: &Path, agents: &BTreeMap<usize, Vec<[f64; 7]>>) -> Result<PathBuf, PlotError> {
    let rows = agents.values().next().map_or(0, Vec::len);
    let step = rows.div_ceil(MAX_FRAMES).max(1);
    let all = || agents.values().flatten();
    let (x0, x1) = all()
        .flat_map(|r| [r[1], r[5]])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    let (y0, y1) = all()
        .flat_map(|r| [r[2], r[6]])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    let m = 0.05 * (x1 - x0).max(y1 - y0).max(1.0);
    // A scale bar of 1, 2 or 5 × 10^k m, about a fifth of the width, at the bottom left.
    let raw = (x1 - x0 + 2.0 * m) / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    let bar = [5.0, 2.0, 1.0]
        .map(|k| k * p)
        .into_iter()
        .find(|v| *v <= raw)
        .unwrap_or(p);
    let named = agents.len() <= 10;
    let frames: Vec<Figure> = (0..rows)
        .step_by(step)
        .chain(std::iter::once(rows - 1).filter(|last| last % step != 0))
        .map(|i| {
            let t = agents.values().next().expect("an agent")[i][0];
            let mut c = Chart {
                title: format!("t = {t:.1} s"),
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                equal: true,
                extent: vec![(x0 - m, y0 - m), (x1 + m, y1 + m)],
                ..Default::default()
            };
            for (&k, rows) in agents {
                let Some(r) = rows.get(i) else { continue };
                let trail = rows[i.saturating_sub(TRAIL)..=i]
                    .iter()
                    .map(|r| (r[1], r[2]))
                    .collect();
                c.series.push(Series::new("", trail, Kind::Line, k));
                c.series.push(Series::new(
                    if named { name(k) } else { String::new() },
                    vec![(r[1], r[2])],
                    Kind::Points,
                    k,
                ));
                c.series
                    .push(Series::new("", vec![(r[5], r[6])], Kind::Crosses, k));
            }
            let (bx, by) = (x0, y0 - 0.5 * m);
            c.series.push(Series::new(
                format!("scale: {bar} m"),
                vec![(bx, by), (bx + bar, by)],
                Kind::Line,
                chart::GREY,
            ));
            c.series.extend(marker_key("position", "slot"));
            single(c, 1.0, PAGE_IN)
        })
        .collect();
    chart::save_gif(&frames, &dir.join("animation.gif"), FRAME_CS)
}

fn run_figures(dir: &Path, opts: &Options) -> Result<Vec<PathBuf>, PlotError> {
    let ts = Table::read(&dir.join("timeseries.csv"))?;
    let bound = agents_of_run(dir, &ts);
    let agents = by_agent(&ts, bound)?;
    let mut out = Vec::new();
    if opts.animate {
        out.push(animate(dir, &agents)?);
    }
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
    traj.series.extend(marker_key("start", "end"));
    out.extend(save(&single(traj, 1.0, opts.width_in), dir, "trajectories")?);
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
        c.series.extend(marker_key("position", "desired position"));
        snaps.push(c);
    }
    // Two panels a row in a column, three on a page: each at least 1.7 in wide.
    let cols = ((opts.width_in / 1.7) as usize)
        .clamp(1, 3)
        .min(times.len().max(1));
    out.extend(save(
        &Figure {
            charts: snaps,
            cols,
            aspect: 1.0,
            width_in: opts.width_in,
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
        out.extend(save(&single(c, LINE_ASPECT, opts.width_in), dir, stem)?);
    }
    // Depth against time, where vehicles move in depth (issue 49).
    if ts.col("depth_m").is_some() {
        let (t, z, k) = (
            ts.numbers("t_s")?,
            ts.numbers("depth_m")?,
            ts.indices("agent", bound)?,
        );
        let mut c = Chart {
            title: "Depth".into(),
            x_label: "t (s)".into(),
            y_label: "depth (m)".into(),
            ..Default::default()
        };
        for &a in agents.keys() {
            let pts = (0..t.len())
                .filter(|&i| k[i] == a)
                .map(|i| (t[i], z[i]))
                .collect();
            c.series.push(Series::new(name(a), pts, Kind::Line, a));
        }
        out.extend(save(&single(c, LINE_ASPECT, opts.width_in), dir, "depth")?);
    }
    // The effective graph: edges and λ2 against time.
    if dir.join("topology.csv").exists() {
        let tp = Table::read(&dir.join("topology.csv"))?;
        let t = tp.numbers("t_s")?;
        let mut charts = Vec::new();
        for (col, what, unit) in [
            ("edges", "edges in use", "count"),
            ("lambda2", "λ2", "dimensionless"),
        ] {
            let v = tp.numbers(col)?;
            charts.push(Chart {
                title: format!("Effective graph: {what}"),
                x_label: "t (s)".into(),
                y_label: format!("{what} ({unit})"),
                series: vec![Series::new("", t.iter().copied().zip(v).collect(), Kind::Line, 0)],
                ..Default::default()
            });
        }
        out.extend(save(
            &Figure {
                charts,
                cols: 1,
                aspect: 0.45,
                width_in: opts.width_in,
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
                y_label: "packets (count)".into(),
                series: vec![Series::new("", pts, Kind::Bars(w * 0.9), 0)],
                ..Default::default()
            };
            out.extend(save(&single(c, LINE_ASPECT, opts.width_in), dir, "latency")?);
        }
    }
    Ok(out)
}
