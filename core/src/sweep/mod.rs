//! Sweeps (ARCHITECTURE.md §8–10): many independent runs of one base scenario, in parallel,
//! written so that a kill at any instant loses nothing and duplicates nothing.
//!
//! Owns sweep files, run planning, `runs.csv` and merging of shards. Each run is an ordinary
//! single-threaded simulation on a worker thread; the workers are given ([`Workers`]): the
//! application's tokio runner with signals and a progress bar, or plain [`Threads`].

mod merge;
pub mod spec;

pub use merge::{Merged, merge};

use std::collections::BTreeMap;
use std::fs::OpenOptions;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

pub use spec::{RunSpec, SweepSpec, expand, load};

use crate::metrics::{NullSink, RunError, RunStatus, Summary};
use crate::output::{self, csv_line, csv_records, write_atomic};
use crate::scenario;
use crate::sim;

/// Run ownership across array jobs: every run whose index modulo `count` is `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Why a shard was refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("--shard {0}: expected I/N, for example 0/4")]
    NotAFraction(String),
    #[error("--shard {0}: I and N must be whole numbers")]
    NotWhole(String),
    #[error("--shard {0}: needs 0 ≤ I < N")]
    OutOfRange(String),
    #[error(
        "SLURM_ARRAY_TASK_ID={id} with SLURM_ARRAY_TASK_COUNT={count}: the shard needs whole numbers 0 ≤ ID < COUNT (an array submitted as --array=0-N-1; or give --shard I/N)"
    )]
    Slurm { id: String, count: String },
}

impl Shard {
    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(s: &str) -> Result<Shard, ShardError> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| ShardError::NotAFraction(s.into()))?;
        let (index, count): (usize, usize) = match (i.trim().parse(), n.trim().parse()) {
            (Ok(i), Ok(n)) => (i, n),
            _ => return Err(ShardError::NotWhole(s.into())),
        };
        if count == 0 || index >= count {
            return Err(ShardError::OutOfRange(s.into()));
        }
        Ok(Shard { index, count })
    }

    /// From `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT`, when both are set.
    pub fn from_slurm() -> Option<Result<Shard, ShardError>> {
        let id = std::env::var("SLURM_ARRAY_TASK_ID").ok()?;
        let count = std::env::var("SLURM_ARRAY_TASK_COUNT").ok()?;
        Some(Shard::parse(&format!("{id}/{count}")).map_err(|_| ShardError::Slurm { id, count }))
    }

    pub fn owns(&self, run: &RunSpec) -> bool {
        run.index % self.count == self.index
    }
}

#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    pub jobs: usize,
    pub shard: Option<Shard>,
    pub resume: bool,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub planned: usize,
    pub skipped: usize,
    pub ran: usize,
    pub failed: usize,
    pub interrupted: bool,
    pub wall_s: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{0}")]
    Config(#[from] scenario::ConfigError),
    #[error("{path}: {message}")]
    Output { path: String, message: String },
    #[error("{0}")]
    Io(#[from] io::Error),
}

fn out_err(path: &Path, message: impl Into<String>) -> SweepError {
    SweepError::Output {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// Summary columns that runs.csv repeats after its own (the run's own ids come first).
fn metric_columns() -> Vec<&'static str> {
    crate::sim::summary_column_names()
        .into_iter()
        .filter(|c| !["scenario", "seed", "status", "error"].contains(c))
        .collect()
}

/// The header of `runs.csv`.
pub fn header(spec: &SweepSpec) -> Vec<String> {
    let mut h: Vec<String> = ["run_id", "point_id", "rep", "seed"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(spec.axes.iter().flat_map(|a| a.keys.iter().cloned()));
    h.push("status".into());
    h.push("error".into());
    h.extend(metric_columns().iter().map(|s| s.to_string()));
    h
}

/// One finished run: status, error and, unless the scenario was invalid, its summary.
#[derive(Debug, Clone)]
pub struct Finished {
    pub status: RunStatus,
    pub error: String,
    pub summary: Option<Summary>,
}

impl Finished {
    /// A run that ended without a summary.
    fn failed(e: RunError) -> Finished {
        Finished {
            status: e.status(),
            error: e.to_string(),
            summary: None,
        }
    }
}

/// A `runs.csv` line (with its newline).
pub fn row(run: &RunSpec, f: &Finished) -> String {
    let mut v = vec![
        run.run_id.clone(),
        run.point_id.clone(),
        run.rep.to_string(),
        run.seed.to_string(),
    ];
    v.extend(run.params.iter().map(|(_, val)| spec::display_value(val)));
    v.push(f.status.as_str().to_string());
    // One line per row: multi-line messages (scenario errors quote their line) are folded.
    v.push(f.error.replace('\n', " | "));
    let metrics = metric_columns();
    match &f.summary {
        Some(s) => {
            let cols: BTreeMap<&str, String> = s.columns().into_iter().collect();
            v.extend(metrics.iter().map(|c| cols.get(c).cloned().unwrap_or_default()));
        }
        None => v.extend(metrics.iter().map(|_| String::new())),
    }
    csv_line(&v)
}

/// Runs one sweep run to completion on the calling thread.
pub fn execute(spec: &SweepSpec, run: &RunSpec, out: &Path, watch: &sim::Watch) -> Finished {
    let sc = match scenario::load(&spec.scenario, &run.overrides(&spec.set)) {
        Ok(sc) => sc,
        Err(e) => {
            return Finished::failed(RunError::Invalid(e));
        }
    };
    let summary = if spec.keep.is_empty() {
        Ok(sim::World::new(&sc)
            .run_until_stopped(&mut NullSink, Some(watch))
            .summary)
    } else {
        let dir = out.join("runs").join(&run.run_id);
        crate::output::run_to_dir(&spec.scenario, &sc, &dir, Some(watch)).and_then(|s| {
            for f in spec::KEEPABLE {
                if !spec.keep.iter().any(|k| k == f) {
                    std::fs::remove_file(dir.join(f))?;
                }
            }
            Ok(s)
        })
    };
    match summary {
        Ok(s) => Finished {
            status: s.status,
            error: s.error.clone(),
            summary: Some(s),
        },
        Err(e) => Finished::failed(RunError::Files(e.to_string())),
    }
}

/// [`execute`] under the sweep's time limit, a panic kept as the run's failure (the sweep
/// goes on).
pub fn execute_limited(spec: &SweepSpec, run: &RunSpec, out: &Path) -> Finished {
    let watch = sim::Watch {
        deadline: (spec.time_limit_s > 0.0)
            .then(|| Instant::now() + Duration::from_secs_f64(spec.time_limit_s)),
        ..sim::Watch::default()
    };
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| execute(spec, run, out, &watch)))
        .unwrap_or_else(|payload| Finished::failed(RunError::Panicked(panic_message(&*payload))))
}

/// The message a panic carried (its `&str` or `String`), or "" for another payload.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// One run of a sweep, as the workers call it.
pub type Work = Arc<dyn Fn(&RunSpec) -> Finished + Send + Sync>;

/// How a sweep's runs are spread over threads: the application's runner (tokio, with
/// signals and a progress bar) or plain [`Threads`].
pub trait Workers {
    /// Calls `work` on every run of `todo`, at most `jobs` at once, and `done` on the calling
    /// thread with each result as it comes. Once stopped it starts no more runs and lets those
    /// in flight finish; returns whether it was stopped. An error from `done` ends it.
    fn run_all(
        &self,
        todo: Vec<RunSpec>,
        jobs: usize,
        work: Work,
        done: &mut dyn FnMut(RunSpec, Finished) -> io::Result<()>,
    ) -> io::Result<bool>;
}

/// Plain threads, stopped by setting `stop` (the Python package sets it on Ctrl-C).
#[derive(Debug, Default)]
pub struct Threads {
    pub stop: Arc<AtomicBool>,
}

impl Workers for Threads {
    fn run_all(
        &self,
        todo: Vec<RunSpec>,
        jobs: usize,
        work: Work,
        done: &mut dyn FnMut(RunSpec, Finished) -> io::Result<()>,
    ) -> io::Result<bool> {
        let (next, quit) = (AtomicUsize::new(0), AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        std::thread::scope(|s| {
            for _ in 0..jobs.min(todo.len()) {
                let (tx, next, quit, todo, work) = (tx.clone(), &next, &quit, &todo, &work);
                s.spawn(move || {
                    while !(self.stop.load(Ordering::SeqCst) || quit.load(Ordering::SeqCst)) {
                        let i = next.fetch_add(1, Ordering::SeqCst);
                        let Some(run) = todo.get(i) else { break };
                        if tx.send((i, work(run))).is_err() {
                            break;
                        }
                    }
                });
            }
            drop(tx);
            for (i, f) in rx {
                if let Err(e) = done(todo[i].clone(), f) {
                    quit.store(true, Ordering::SeqCst);
                    return Err(e);
                }
            }
            Ok(self.stop.load(Ordering::SeqCst))
        })
    }
}

/// Why a `runs.csv` row is dropped (and its run run again).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RowProblem {
    #[error("{found} fields, expected {expected}")]
    Width { found: usize, expected: usize },
    #[error("run id `{0}` is not in this sweep")]
    UnknownRun(String),
    #[error("`{column}` is `{found}`, the sweep plans `{planned}`")]
    Differs {
        column: String,
        found: String,
        planned: String,
    },
    #[error("status `{0}` is none of {names}", names = <RunStatus as strum::VariantNames>::VARIANTS.join(", "))]
    UnknownStatus(String),
    #[error("`{column}` = `{value}` is not a number")]
    NotANumber { column: String, value: String },
}

/// Reads the complete rows of a `runs.csv`: a last line without its newline (cut by a kill)
/// and rows of the wrong width are dropped, as is every row `check` refuses (each reported
/// on stderr with its line and why); of the rows left, the first of a run id wins.
pub fn read_rows(
    path: &Path,
    want_header: &[String],
    check: impl Fn(&[String]) -> Result<(), RowProblem>,
) -> Result<BTreeMap<String, String>, SweepError> {
    let text = crate::output::read_output(path).map_err(|e| out_err(path, format!("cannot read: {e}")))?;
    let records = csv_records(&text);
    let header = records.first().map_or(&[][..], |r| &r.fields[..]);
    if header != want_header {
        let at = (0..header.len().max(want_header.len()))
            .find(|&i| header.get(i) != want_header.get(i))
            .unwrap_or(0);
        return Err(out_err(
            path,
            format!(
                "runs.csv's header differs from this sweep's at column {}: `{}`, expected `{}` (written by a different sweep, or damaged)",
                at + 1,
                header.get(at).map_or("", |s| s),
                want_header.get(at).map_or("", |s| s)
            ),
        ));
    }
    let mut rows = BTreeMap::new();
    for r in records.iter().skip(1) {
        if !r.raw.ends_with('\n') {
            eprintln!(
                "{}:{}: torn last row dropped (no line end)",
                path.display(),
                r.line
            );
            break;
        }
        let fields = &r.fields;
        let verdict = if fields.len() != want_header.len() {
            Err(RowProblem::Width {
                found: fields.len(),
                expected: want_header.len(),
            })
        } else {
            check(fields)
        };
        match verdict {
            Ok(()) => {
                rows.entry(fields[0].clone()).or_insert_with(|| r.raw.to_string());
            }
            Err(why) => eprintln!("{}:{}: row dropped: {why}", path.display(), r.line),
        }
    }
    Ok(rows)
}

/// Whether a `runs.csv` row is the one `plan` would write for its run id: the same point,
/// replication, seed and swept values, a known status, and every metric a number (or
/// empty where the run has no summary).
fn verify_row(
    header: &[String],
    plan: &BTreeMap<&str, &RunSpec>,
    fields: &[String],
) -> Result<(), RowProblem> {
    let run = plan
        .get(fields[0].as_str())
        .ok_or_else(|| RowProblem::UnknownRun(fields[0].clone()))?;
    let mut want = vec![run.point_id.clone(), run.rep.to_string(), run.seed.to_string()];
    want.extend(run.params.iter().map(|(_, v)| spec::display_value(v)));
    for (i, w) in want.iter().enumerate() {
        if fields[i + 1] != *w {
            return Err(RowProblem::Differs {
                column: header[i + 1].clone(),
                found: fields[i + 1].clone(),
                planned: w.clone(),
            });
        }
    }
    let status = 1 + want.len();
    if fields[status].parse::<RunStatus>().is_err() {
        return Err(RowProblem::UnknownStatus(fields[status].clone()));
    }
    for (name, v) in header.iter().zip(fields).skip(status + 2) {
        if !(v.is_empty() || v.parse::<f64>().is_ok()) {
            return Err(RowProblem::NotANumber {
                column: name.clone(),
                value: v.clone(),
            });
        }
    }
    Ok(())
}

/// Writes `runs.csv` with its rows in run-id order (the canonical form).
fn write_sorted(path: &Path, header: &[String], rows: &BTreeMap<String, String>) -> io::Result<()> {
    let mut text = csv_line(header);
    for line in rows.values() {
        text.push_str(line);
    }
    write_atomic(path.to_path_buf(), &text)
}

/// Runs `spec` (the shard's part of it) into `opts.out` on `workers`.
pub fn run(spec: &SweepSpec, opts: &Options, workers: &dyn Workers) -> Result<Report, SweepError> {
    let wall = Instant::now();
    let started = output::now_unix();
    std::fs::create_dir_all(&opts.out).map_err(|e| out_err(&opts.out, format!("cannot create: {e}")))?;
    let runs_path = opts.out.join("runs.csv");
    let header = header(spec);
    let plan: Vec<RunSpec> = expand(spec)
        .into_iter()
        .filter(|r| opts.shard.is_none_or(|s| s.owns(r)))
        .collect();
    let done = if runs_path.exists() {
        if !opts.resume {
            return Err(out_err(
                &runs_path,
                "exists: pass --resume to continue it, or choose another --out",
            ));
        }
        let by_id: BTreeMap<&str, &RunSpec> = plan.iter().map(|r| (r.run_id.as_str(), r)).collect();
        let rows = read_rows(&runs_path, &header, |f| verify_row(&header, &by_id, f))?;
        write_sorted(&runs_path, &header, &rows)?; // drop torn and foreign rows before appending
        rows
    } else {
        write_sorted(&runs_path, &header, &BTreeMap::new())?;
        BTreeMap::new()
    };
    let todo: Vec<RunSpec> = plan
        .iter()
        .filter(|r| !done.contains_key(&r.run_id))
        .cloned()
        .collect();
    let skipped = plan.len() - todo.len();
    let mut file = OpenOptions::new().append(true).open(&runs_path)?;
    let (mut ran, mut failed) = (0, 0);
    let work: Work = {
        let (spec, out) = (spec.clone(), opts.out.clone());
        Arc::new(move |run: &RunSpec| execute_limited(&spec, run, &out))
    };
    let interrupted = workers.run_all(todo, opts.jobs.max(1), work, &mut |run, f| {
        // The one writer: each finished row in a single write, then synced, so a kill
        // leaves at most a torn last line, which resume drops.
        file.write_all(row(&run, &f).as_bytes())?;
        file.sync_data()?;
        ran += 1;
        failed += !f.status.is_ok() as usize;
        Ok(())
    })?;
    if !interrupted {
        let rows = read_rows(&runs_path, &header, |_| Ok(()))?;
        write_sorted(&runs_path, &header, &rows)?;
    }
    let report = Report {
        planned: plan.len(),
        skipped,
        ran,
        failed,
        interrupted,
        wall_s: wall.elapsed().as_secs_f64(),
    };
    write_manifest(spec, opts, &report, started)?;
    Ok(report)
}

fn write_manifest(spec: &SweepSpec, opts: &Options, r: &Report, started: u64) -> Result<(), SweepError> {
    let axes: Vec<serde_json::Value> = spec
        .axes
        .iter()
        .map(|a| serde_json::json!({"keys": a.keys, "values": a.values}))
        .collect();
    let m = serde_json::json!({
        "sweep": spec.name,
        "sweep_file": spec.path.display().to_string(),
        "scenario_file": spec.scenario.display().to_string(),
        "fingerprint": spec.fingerprint,
        "master_seed": spec.master_seed,
        "paired": spec.paired,
        "replications": spec.replications,
        "axes": axes,
        "seed_derivation": "seed = (first 8 bytes, little-endian, of SHA-256(\"{master_seed}\\n{sorted key=value lines, empty if paired}\\nrep={rep}\")) >> 1; point_id = first 6 bytes of SHA-256(sorted key=value lines); run_id = {point_id}-{rep:04}",
        "shard": opts.shard.map(|s| serde_json::json!({"index": s.index, "count": s.count})),
        "jobs": opts.jobs,
        "runs_planned": r.planned,
        "runs_done": r.skipped + r.ran,
        "runs_failed_this_session": r.failed,
        "runs_per_s": r.ran as f64 / r.wall_s.max(1e-9),
        "complete": !r.interrupted,
    });
    let text = output::manifest(m, started, r.wall_s);
    write_atomic(opts.out.join("manifest.json"), &text)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        let s = Shard::parse("1/3").unwrap();
        assert_eq!(s, Shard { index: 1, count: 3 });
        assert_eq!(Shard::parse("3/3"), Err(ShardError::OutOfRange("3/3".into())));
        assert_eq!(Shard::parse("x"), Err(ShardError::NotAFraction("x".into())));
        assert_eq!(Shard::parse("1/y"), Err(ShardError::NotWhole("1/y".into())));
    }

    #[test]
    fn rows_that_are_not_the_plans_are_refused_by_kind() {
        let spec = load(&crate::repo().join("scenarios/loss-sweep.toml")).unwrap();
        let runs = expand(&spec);
        let plan: BTreeMap<&str, &RunSpec> = runs.iter().map(|r| (r.run_id.as_str(), r)).collect();
        let h = header(&spec);
        let done = Finished::failed(RunError::Panicked("a bug".into()));
        let good = csv_records(&row(&runs[0], &done))[0].fields.clone();
        assert_eq!(verify_row(&h, &plan, &good), Ok(()));
        let with = |i: usize, v: &str| {
            let mut f = good.clone();
            f[i] = v.into();
            verify_row(&h, &plan, &f)
        };
        assert_eq!(with(0, "nope"), Err(RowProblem::UnknownRun("nope".into())));
        assert!(matches!(with(3, "1"), Err(RowProblem::Differs { ref column, .. }) if column == "seed"));
        let status = h.iter().position(|c| c == "status").unwrap();
        assert_eq!(
            with(status, "fine"),
            Err(RowProblem::UnknownStatus("fine".into()))
        );
        assert!(matches!(
            with(status + 2, "x"),
            Err(RowProblem::NotANumber { .. })
        ));
        assert_eq!(good[status + 1], "the run panicked: a bug");
    }
}
