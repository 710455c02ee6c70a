//! `shoal table` (issue 52): a sweep's runs.csv as a paper's comparison table. For each
//! setting of the other swept keys, each value of `--by` against the baseline (`--against`):
//! median [IQR] of every metric, the difference of medians with its bootstrap 95 % interval,
//! the test the design calls for (Wilcoxon signed-rank when the runs are paired by seed,
//! Mann–Whitney otherwise; for a metric given as `NAME>X`, the runs where it exceeds X, by the
//! exact McNemar or Fisher test), Holm over the table, and the verdicts. The statistics are
//! [`crate::stats`]; this module reads the file and writes the text (the command line and
//! Python share it).

mod format;

use std::io;
use std::path::{Path, PathBuf};

use crate::stats;

pub use format::Format;

/// Why a table cannot be made: the data (exit 2) or the disk (exit 1).
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("{}: {source}", path.display())]
    Unreadable { path: PathBuf, source: io::Error },
    #[error("{}: no column `{column}`", path.display())]
    NoColumn { path: PathBuf, column: String },
    #[error("{}:{line}: column {column} (`{name}`) = `{value}`: expected a number", path.display())]
    BadCell {
        path: PathBuf,
        line: u64,
        column: usize,
        name: String,
        value: String,
    },
    /// A request the sweep cannot answer (`--by`, `--against`, `--metrics`), saying why.
    #[error("{}: {what}", path.display())]
    Refused { path: PathBuf, what: String },
    #[error("{}: {source}", path.display())]
    Output { path: PathBuf, source: io::Error },
}

impl TableError {
    /// Whether the data or the request is at fault (exit 2), not the disk.
    pub fn is_input(&self) -> bool {
        !matches!(self, TableError::Output { .. })
    }
}

/// A sweep's runs.csv, read.
struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    lines: Vec<u64>,
    torn: usize,
}

impl Table {
    fn read(path: &Path) -> Result<Table, TableError> {
        let t = crate::output::CsvTable::read(path).map_err(|source| TableError::Unreadable {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Table {
            path: path.to_path_buf(),
            header: t.header,
            rows: t.rows,
            lines: t.lines,
            torn: t.torn.len(),
        })
    }

    fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    fn need(&self, name: &str) -> Result<usize, TableError> {
        self.col(name).ok_or_else(|| no_column(self, name))
    }
}

/// What `shoal table` is asked for.
pub struct Options {
    pub by: String,
    pub against: Option<String>,
    pub metrics: Vec<String>,
    pub format: Format,
}

/// A metric of the table: a column's values, or whether they exceed a threshold (an event).
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    pub name: String,
    pub event_above: Option<f64>,
}

impl Metric {
    /// `NAME` or `NAME>X`.
    fn parse(s: &str) -> Option<Metric> {
        match s.split_once('>') {
            Some((name, x)) => Some(Metric {
                name: name.trim().to_string(),
                event_above: Some(x.trim().parse().ok().filter(|v: &f64| v.is_finite())?),
            }),
            None => Some(Metric {
                name: s.trim().to_string(),
                event_above: None,
            }),
        }
    }

    pub fn label(&self) -> String {
        match self.event_above {
            Some(x) => format!("runs with {} > {}", self.name, format::number(x)),
            None => self.name.clone(),
        }
    }
}

/// One row of the table: a setting of the other swept keys and a value of `--by`.
pub struct Row {
    pub group: Vec<(String, String)>,
    pub value: String,
    pub runs: usize,
    /// Per metric: (median, q1, q3), or for an event (runs with it, runs).
    pub cells: Vec<Cell>,
}

/// One metric of one row.
pub enum Cell {
    Values {
        median: f64,
        q1: f64,
        q3: f64,
        /// Against the baseline (none on the baseline's own row).
        against: Option<Comparison>,
    },
    Events {
        with: usize,
        of: usize,
        against: Option<Comparison>,
    },
}

/// A row's metric against the baseline's.
pub struct Comparison {
    /// Difference of medians (for events: of the fractions of runs), its 95 % interval
    /// (values only), p, and p after Holm over the table.
    pub difference: f64,
    pub interval: Option<(f64, f64)>,
    pub p: f64,
    pub holm: f64,
}

/// The whole table.
pub struct Comparisons {
    pub by: String,
    pub baseline: String,
    pub paired: bool,
    pub group_keys: Vec<String>,
    pub metrics: Vec<Metric>,
    pub rows: Vec<Row>,
    /// Runs left out because they did not end `ok`, and torn rows of runs.csv left out.
    pub failed: usize,
    pub torn: usize,
}

fn no_column(t: &Table, column: &str) -> TableError {
    TableError::NoColumn {
        path: t.path.clone(),
        column: column.to_string(),
    }
}

/// A request the file cannot answer (exit 2), said at its flag.
fn refused(t: &Table, what: String) -> TableError {
    TableError::Refused {
        path: t.path.clone(),
        what,
    }
}

/// Reads `dir/runs.csv` and builds the table `o` asks for.
pub fn comparisons(dir: &Path, o: &Options) -> Result<Comparisons, TableError> {
    let t = Table::read(&dir.join("runs.csv"))?;
    let (seed, status) = (t.need("seed")?, t.need("status")?);
    let error = t.need("error")?;
    // runs.csv: run_id, point_id, rep, seed, the swept keys, status, error, the metrics.
    let swept: Vec<String> = t.header[seed + 1..status].to_vec();
    if !swept.contains(&o.by) {
        return Err(refused(
            &t,
            format!(
                "--by {}: not a swept key (the sweep's are {})",
                o.by,
                swept.join(", ")
            ),
        ));
    }
    let by = t.need(&o.by)?;
    let group_keys: Vec<String> = swept.iter().filter(|k| **k != o.by).cloned().collect();
    let group_cols: Vec<usize> = group_keys.iter().map(|k| t.col(k).expect("swept")).collect();
    let ok: Vec<usize> = (0..t.rows.len()).filter(|&i| t.rows[i][status] == "ok").collect();
    let failed = t.rows.len() - ok.len();
    let metrics = choose_metrics(&t, error, &ok, &o.metrics)?;
    // The values of --by and the groups, in the order of the file.
    let mut values: Vec<String> = Vec::new();
    let mut groups: Vec<Vec<String>> = Vec::new();
    for &i in &ok {
        let r = &t.rows[i];
        if !values.contains(&r[by]) {
            values.push(r[by].clone());
        }
        let g: Vec<String> = group_cols.iter().map(|&c| r[c].clone()).collect();
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    // Numbers in their order, names in the file's; the groups by their keys, first key first.
    sort_values(&mut values);
    let orders: Vec<Vec<String>> = (0..group_cols.len())
        .map(|k| {
            let mut vs: Vec<String> = Vec::new();
            for g in &groups {
                if !vs.contains(&g[k]) {
                    vs.push(g[k].clone());
                }
            }
            sort_values(&mut vs);
            vs
        })
        .collect();
    groups.sort_by_key(|g| {
        g.iter()
            .zip(&orders)
            .map(|(v, o)| o.iter().position(|x| x == v).unwrap_or(0))
            .collect::<Vec<_>>()
    });
    let baseline = match &o.against {
        Some(a) => values
            .iter()
            .find(|v| same_value(v, a))
            .cloned()
            .ok_or_else(|| refused(&t, format!("--against {a}: {} takes {}", o.by, values.join(", "))))?,
        None => values
            .first()
            .cloned()
            .ok_or_else(|| refused(&t, "no run ended ok".into()))?,
    };
    let rep = t.need("rep")?;
    let rep_of = |i: usize| t.rows[i][rep].parse::<u64>().unwrap_or(u64::MAX);
    // The runs of a group and value (every status, or those that ended ok), by replication.
    let runs_of = |g: &[String], v: &str, only_ok: bool| -> Vec<usize> {
        let mut rs: Vec<usize> = (0..t.rows.len())
            .filter(|&i| !only_ok || t.rows[i][status] == "ok")
            .filter(|&i| t.rows[i][by] == v && group_cols.iter().zip(g).all(|(&c, x)| t.rows[i][c] == *x))
            .collect();
        rs.sort_by_key(|&i| rep_of(i));
        rs
    };
    // Paired by seed: within each group, replication k of every value ran on one seed.
    let paired = groups.iter().all(|g| {
        let base = runs_of(g, &baseline, false);
        values.iter().all(|v| {
            let rs = runs_of(g, v, false);
            rs.len() == base.len()
                && rs
                    .iter()
                    .zip(&base)
                    .all(|(&a, &b)| t.rows[a][seed] == t.rows[b][seed] && rep_of(a) == rep_of(b))
        })
    });
    let mut rows = Vec::new();
    for g in &groups {
        let base = runs_of(g, &baseline, true);
        // Paired, a run that did not end ok leaves its pair out (NaN on its side).
        let reps: Vec<u64> = runs_of(g, &baseline, false).into_iter().map(rep_of).collect();
        for v in &values {
            let rs = runs_of(g, v, true);
            if rs.is_empty() {
                continue;
            }
            let mut cells = Vec::new();
            for m in &metrics {
                let col = t.need(&m.name)?;
                let read = |rs: &[usize]| -> Result<Vec<f64>, TableError> {
                    match paired {
                        false => rs.iter().map(|&i| number(&t, i, col)).collect(),
                        true => reps
                            .iter()
                            .map(|&k| {
                                rs.iter()
                                    .find(|&&i| rep_of(i) == k)
                                    .map_or(Ok(f64::NAN), |&i| number(&t, i, col))
                            })
                            .collect(),
                    }
                };
                let (x, y) = (read(&rs)?, read(&base)?);
                let compare = *v != baseline;
                cells.push(cell(m, &x, &y, compare, paired));
            }
            rows.push(Row {
                group: group_keys.iter().cloned().zip(g.iter().cloned()).collect(),
                value: v.clone(),
                runs: rs.len(),
                cells,
            });
        }
    }
    holm_over(&mut rows);
    Ok(Comparisons {
        by: o.by.clone(),
        baseline,
        paired,
        group_keys,
        metrics,
        rows,
        failed,
        torn: t.torn,
    })
}

/// Sorts values that are all numbers by their value (others keep their order).
fn sort_values(values: &mut [String]) {
    let number = |v: &String| v.parse::<f64>().ok();
    if values.iter().all(|v| number(v).is_some()) {
        values.sort_by(|a, b| number(a).unwrap_or(0.0).total_cmp(&number(b).unwrap_or(0.0)));
    }
}

/// A swept value as the user writes it: the same text, or the same number.
fn same_value(v: &str, a: &str) -> bool {
    v == a || matches!((v.parse::<f64>(), a.parse::<f64>()), (Ok(x), Ok(y)) if x == y)
}

/// Cell (row, col) of `t` as a number (empty: NaN), refused with its line otherwise.
fn number(t: &Table, row: usize, col: usize) -> Result<f64, TableError> {
    match t.rows[row][col].as_str() {
        "" => Ok(f64::NAN),
        s => s.parse().map_err(|_| TableError::BadCell {
            path: t.path.clone(),
            line: t.lines[row],
            column: col + 1,
            name: t.header[col].clone(),
            value: s.to_string(),
        }),
    }
}

/// The metrics asked for (each a column after `error`), or every numeric metric that varies
/// over the runs that ended ok.
fn choose_metrics(
    t: &Table,
    error: usize,
    ok: &[usize],
    asked: &[String],
) -> Result<Vec<Metric>, TableError> {
    let metric_cols = &t.header[error + 1..];
    if !asked.is_empty() {
        return asked
            .iter()
            .map(|s| {
                let m = Metric::parse(s)
                    .ok_or_else(|| refused(t, format!("--metrics {s}: NAME or NAME>X with X a number")))?;
                if !metric_cols.contains(&m.name) {
                    return Err(refused(
                        t,
                        format!("--metrics {}: no such metric in runs.csv", m.name),
                    ));
                }
                Ok(m)
            })
            .collect();
    }
    let mut out = Vec::new();
    for (j, name) in metric_cols.iter().enumerate() {
        let col = error + 1 + j;
        let xs: Option<Vec<f64>> = ok
            .iter()
            .map(|&i| match t.rows[i][col].as_str() {
                "" => Some(f64::NAN),
                s => s.parse().ok(),
            })
            .collect();
        let Some(xs) = xs else { continue };
        let finite: Vec<f64> = xs.into_iter().filter(|x| !x.is_nan()).collect();
        if finite.iter().any(|x| *x != finite[0]) {
            out.push(Metric {
                name: name.clone(),
                event_above: None,
            });
        }
    }
    if out.is_empty() {
        return Err(no_column(t, "a metric that varies"));
    }
    Ok(out)
}

/// One metric of a row: its summary, and with `compare` the comparison with the baseline.
fn cell(m: &Metric, x: &[f64], y: &[f64], compare: bool, paired: bool) -> Cell {
    match m.event_above {
        None => {
            let (median, q1, q3) = stats::summary(x);
            let against = compare.then(|| {
                let (difference, ci) = stats::difference_interval(x, y, paired);
                let p = match paired {
                    true => stats::wilcoxon(x, y),
                    false => stats::mann_whitney(x, y),
                };
                Comparison {
                    difference,
                    interval: Some((ci.low, ci.high)),
                    p,
                    holm: f64::NAN,
                }
            });
            Cell::Values {
                median,
                q1,
                q3,
                against,
            }
        }
        Some(limit) => {
            // Over the runs with a value (paired: the pairs with both).
            let event = |v: &f64| *v > limit;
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

/// Holm's correction over every p value of the table.
fn holm_over(rows: &mut [Row]) {
    let ps: Vec<f64> = rows
        .iter()
        .flat_map(|r| &r.cells)
        .filter_map(Cell::against)
        .map(|a| a.p)
        .collect();
    let mut adjusted = stats::holm(&ps).into_iter();
    for a in rows
        .iter_mut()
        .flat_map(|r| r.cells.iter_mut())
        .filter_map(Cell::against_mut)
    {
        a.holm = adjusted.next().expect("one adjusted p per p");
    }
}

impl Cell {
    pub fn against(&self) -> Option<&Comparison> {
        match self {
            Cell::Values { against, .. } | Cell::Events { against, .. } => against.as_ref(),
        }
    }

    fn against_mut(&mut self) -> Option<&mut Comparison> {
        match self {
            Cell::Values { against, .. } | Cell::Events { against, .. } => against.as_mut(),
        }
    }
}

/// Writes the table `o` asks for from `dir`'s runs.csv to `out` (or returns its text).
pub fn table(dir: &Path, o: &Options, out: Option<&Path>) -> Result<(String, Option<PathBuf>), TableError> {
    let c = comparisons(dir, o)?;
    let text = format::write(&c, o.format);
    if let Some(path) = out {
        crate::output::write_atomic(path.to_path_buf(), text.clone()).map_err(|source| {
            TableError::Output {
                path: path.to_path_buf(),
                source,
            }
        })?;
        return Ok((text, Some(path.to_path_buf())));
    }
    Ok((text, None))
}
