//! `shoal table` (issue 52): a sweep's runs.csv as a paper's comparison table. For each
//! setting of the other swept keys, each value of `--by` against the baseline (`--against`):
//! median [IQR] of every metric, the difference of medians with its bootstrap interval
//! (Bonferroni-adjusted over the table's tests, so that an interval and a Holm verdict do not
//! disagree by construction), the test the design calls for (Wilcoxon signed-rank when the
//! runs are paired by seed, Mann–Whitney otherwise; for a metric given as `NAME>X`, the runs
//! where it exceeds X, by the exact McNemar or Fisher test), Holm over the table, the test of
//! equivalence within the metric's smallest effect (TOST, [`crate::metrics::smallest_effect`]),
//! and the verdicts: a difference is a finding only when it holds and is at least that
//! effect. A time that never came (a formation that never settled) counts as censored at the
//! run's end and ranks last ([`crate::metrics::censored_at_end`]). The statistics are
//! [`crate::stats`]; this module reads the file and writes the text (the command line and
//! Python share it).

mod compare;
mod format;
mod model;

use std::io;
use std::path::{Path, PathBuf};

use crate::metrics::censored_at_end;
use crate::stats;

pub use format::Format;
pub use model::{Cell, Comparison, Comparisons, Limit, Metric, Part, Row, Verdict};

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

/// What `shoal table` is asked for: one comparison per `by` (with several, one `against`
/// each, in order).
pub struct Options {
    pub by: Vec<String>,
    pub against: Vec<String>,
    pub metrics: Vec<String>,
    pub format: Format,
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

/// Reads `dir/runs.csv` and builds the table `o` asks for: one comparison per `--by`, tested
/// as one family.
pub fn comparisons(dir: &Path, o: &Options) -> Result<Comparisons, TableError> {
    let t = Table::read(&dir.join("runs.csv"))?;
    let (seed, status) = (t.need("seed")?, t.need("status")?);
    let error = t.need("error")?;
    // runs.csv: run_id, point_id, rep, seed, the swept keys, status, error, the metrics.
    let swept: Vec<String> = t.header[seed + 1..status].to_vec();
    let asked = match (o.by.len(), o.against.len()) {
        (0, _) => return Err(refused(&t, "--by: give the swept key to compare".into())),
        (1, 0) => vec![(o.by[0].clone(), None)],
        (b, a) if a == b => {
            o.by.iter()
                .cloned()
                .zip(o.against.iter().cloned().map(Some))
                .collect()
        }
        (b, a) => {
            return Err(refused(
                &t,
                format!(
                    "--by given {b} times and --against {a}: give one --against per --by (--by K1 --against V1 --by K2 --against V2)"
                ),
            ));
        }
    };
    let ok: Vec<usize> = (0..t.rows.len()).filter(|&i| t.rows[i][status] == "ok").collect();
    let failed = t.rows.len() - ok.len();
    let metrics = choose_metrics(&t, error, &ok, &o.metrics)?;
    let censoring = metrics
        .iter()
        .flat_map(|m| &m.columns)
        .any(|c| censored_at_end(c))
        || metrics
            .iter()
            .any(|m| matches!(&m.event, Some(Limit::Column(c)) if censored_at_end(c)));
    let duration = match censoring {
        true => Some(t.need("duration_s")?),
        false => None,
    };
    let sweep = Sweep {
        t: &t,
        swept: &swept,
        ok: &ok,
        metrics: &metrics,
        duration,
    };
    let mut parts = Vec::new();
    // Per comparison of values: its part, and its samples (for the interval).
    let mut samples: Vec<(usize, Sample)> = Vec::new();
    for (by_key, against) in &asked {
        let part = part(&sweep, by_key, against.as_deref(), |x| {
            samples.push((parts.len(), x))
        })?;
        parts.push(part);
    }
    let tests = compare::holm_over(parts.iter_mut().flat_map(|p| p.rows.iter_mut()));
    // Bonferroni over the table's tests: an interval that excludes 0 at 1 − α/m is a test
    // that holds at α/m, which Holm's first step holds to.
    let level = 1.0 - stats::ALPHA / tests.max(1) as f64;
    for (p, x) in samples {
        let paired = parts[p].paired;
        if let Some(a) = parts[p].rows[x.row].cells[x.cell].against_mut() {
            let (_, ci) = stats::difference_interval(&x.x, &x.y, paired, level);
            a.interval = Some((ci.low, ci.high));
        }
    }
    Ok(Comparisons {
        swept,
        metrics,
        parts,
        level,
        failed,
        torn: t.torn,
    })
}

/// What every comparison of a table reads: the file, its swept keys, the runs that ended ok,
/// the metrics, and the column of each run's duration (where a time can be censored).
struct Sweep<'a> {
    t: &'a Table,
    swept: &'a [String],
    ok: &'a [usize],
    metrics: &'a [Metric],
    duration: Option<usize>,
}

/// A comparison of values' two samples (the row's and the baseline's), for the interval the
/// whole table's level decides.
struct Sample {
    row: usize,
    cell: usize,
    x: Vec<f64>,
    y: Vec<f64>,
}

/// The comparison of every value of `by_key` with `against` (default: its first value), per
/// setting of the other swept keys; each comparison of values hands its samples to `sample`.
fn part(
    s: &Sweep,
    by_key: &str,
    against: Option<&str>,
    mut sample: impl FnMut(Sample),
) -> Result<Part, TableError> {
    let (t, swept, ok, metrics, duration) = (s.t, s.swept, s.ok, s.metrics, s.duration);
    if !swept.iter().any(|k| k == by_key) {
        return Err(refused(
            t,
            format!(
                "--by {by_key}: not a swept key (the sweep's are {})",
                swept.join(", ")
            ),
        ));
    }
    let (seed, status, by) = (t.need("seed")?, t.need("status")?, t.need(by_key)?);
    let group_keys: Vec<String> = swept.iter().filter(|k| *k != by_key).cloned().collect();
    let group_cols: Vec<usize> = group_keys.iter().map(|k| t.col(k).expect("swept")).collect();
    // The values of --by and the groups, in the order of the file.
    let mut values: Vec<String> = Vec::new();
    let mut groups: Vec<Vec<String>> = Vec::new();
    for &i in ok {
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
    let baseline = match against {
        Some(a) => values
            .iter()
            .find(|v| same_value(v, a))
            .cloned()
            .ok_or_else(|| refused(t, format!("--against {a}: {by_key} takes {}", values.join(", "))))?,
        None => values
            .first()
            .cloned()
            .ok_or_else(|| refused(t, "no run ended ok".into()))?,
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
        // The group's longest run ended ok: where a time that never came is censored.
        let mut end_s = f64::NAN;
        if let Some(c) = duration {
            for v in &values {
                for i in runs_of(g, v, true) {
                    end_s = end_s.max(number(t, i, c)?);
                }
            }
        }
        // Paired, a run that did not end ok leaves its pair out (NaN on its side).
        let reps: Vec<u64> = runs_of(g, &baseline, false).into_iter().map(rep_of).collect();
        for v in &values {
            let rs = runs_of(g, v, true);
            if rs.is_empty() {
                continue;
            }
            let mut cells = Vec::new();
            for m in metrics {
                let value = |i: usize| run_value(t, i, m, end_s);
                let read = |rs: &[usize]| -> Result<Vec<f64>, TableError> {
                    match paired {
                        false => rs.iter().map(|&i| value(i)).collect(),
                        true => reps
                            .iter()
                            .map(|&k| {
                                rs.iter()
                                    .find(|&&i| rep_of(i) == k)
                                    .map_or(Ok(f64::NAN), |&i| value(i))
                            })
                            .collect(),
                    }
                };
                let (x, y) = (read(&rs)?, read(&base)?);
                // Runs whose time never came (of a metric of values that can be censored).
                let never = |rs: &[usize]| -> Result<usize, TableError> {
                    if m.is_event() || !censored_at_end(m.name()) {
                        return Ok(0);
                    }
                    let col = t.need(m.name())?;
                    Ok(rs
                        .iter()
                        .filter(|&&i| matches!(number(t, i, col), Ok(v) if v.is_nan()))
                        .count())
                };
                let compare = *v != baseline;
                let c = compare::cell(m, &x, &y, compare, paired, [never(&rs)?, never(&base)?]);
                if compare && !m.is_event() {
                    sample(Sample {
                        row: rows.len(),
                        cell: cells.len(),
                        x,
                        y,
                    });
                }
                cells.push(c);
            }
            rows.push(Row {
                group: group_keys.iter().cloned().zip(g.iter().cloned()).collect(),
                value: v.clone(),
                runs: rs.len(),
                cells,
            });
        }
    }
    Ok(Part {
        by: by_key.to_string(),
        baseline,
        paired,
        group_keys,
        rows,
    })
}

/// Run `i`'s value of `m`: its column, a time that never came at `end_s`; for an event, 1 if
/// any of its columns exceeds the limit, 0 if none of those with a value does, NaN if none
/// has one.
fn run_value(t: &Table, i: usize, m: &Metric, end_s: f64) -> Result<f64, TableError> {
    let value = |c: &str| -> Result<f64, TableError> {
        let x = number(t, i, t.need(c)?)?;
        Ok(if censored_at_end(c) && x.is_nan() {
            end_s
        } else {
            x
        })
    };
    let Some(limit) = &m.event else {
        return value(m.name());
    };
    let limit = match limit {
        Limit::Value(x) => *x,
        Limit::Column(c) => value(c)?,
    };
    let mut known = false;
    for c in &m.columns {
        let x = value(c)?;
        if x > limit {
            return Ok(1.0);
        }
        known |= !(x.is_nan() || limit.is_nan());
    }
    Ok(if known { 0.0 } else { f64::NAN })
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
                let m = Metric::parse(s).ok_or_else(|| {
                    refused(
                        t,
                        format!(
                            "--metrics {s}: NAME, or NAME>X with X a number or a metric (A|B>X: any of them)"
                        ),
                    )
                })?;
                let limit = match &m.event {
                    Some(Limit::Column(c)) => Some(c),
                    _ => None,
                };
                if let Some(c) = m.columns.iter().chain(limit).find(|c| !metric_cols.contains(c)) {
                    return Err(refused(t, format!("--metrics {s}: no metric {c} in runs.csv")));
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
                columns: vec![name.clone()],
                event: None,
            });
        }
    }
    if out.is_empty() {
        return Err(no_column(t, "a metric that varies"));
    }
    Ok(out)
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
