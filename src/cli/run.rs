//! `shoal run` and `shoal sweep`: a scenario into a folder with a progress line, and a
//! sweep's runs in parallel (or one shard of them), resumed and merged.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use super::{Exit, bad_input, plot_cmd, refuse_non_folder, signals};
use crate::check;
use crate::scenario;

/// `leader_accel_max_mps2` from a run folder's summary.csv.
pub(super) fn leader_accel_of_run(dir: &Path) -> Result<f64, crate::plot::PlotError> {
    let t = crate::plot::Table::read(&dir.join("summary.csv"))?;
    let v = t.numbers("leader_accel_max_mps2")?;
    v.first()
        .copied()
        .filter(|a| a.is_finite())
        .ok_or(crate::plot::PlotError::Empty {
            table: t.path,
            what: "no leader_accel_max_mps2 value (not a run's summary?)",
        })
}

/// Runs one scenario with overrides into `dir` (default `results/<name>/`) and prints its
/// summary.
pub(super) fn run_scenario(
    path: &Path,
    set: Vec<String>,
    dir: Option<PathBuf>,
    progress: bool,
    plot: bool,
) -> ExitCode {
    let sc = match scenario::load(path, &set) {
        Ok(sc) => sc,
        Err(e) => return bad_input(e),
    };
    let dir = dir.unwrap_or_else(|| PathBuf::from("results").join(&sc.name));
    if let Some(code) = refuse_non_folder(&dir) {
        return code;
    }
    let watch = std::sync::Arc::new(crate::sim::Watch::default());
    let stop = watch.clone();
    signals::install(move || {
        stop.interrupted.store(true, Ordering::SeqCst);
        stop.stop.store(true, Ordering::SeqCst);
    });
    let (waiting, finished) = (std::thread::current(), AtomicBool::new(false));
    let done = std::thread::scope(|s| {
        let run = s.spawn(|| {
            // Set when the run ends, by returning or by a panic: the progress line stops
            // either way (a panic must not leave the command waiting).
            let _finish = Finish(&finished, &waiting);
            crate::output::run_to_dir(path, &sc, &dir, Some(&*watch))
        });
        show_progress(&watch, sc.duration.as_secs_f64(), progress, || {
            finished.load(Ordering::Acquire)
        });
        run.join()
    });
    let done = match done {
        Ok(done) => done,
        Err(panic) => {
            let why = crate::sweep::panic_message(&*panic);
            eprintln!("error: run panicked: {why} (a bug: please report it with the scenario)");
            return Exit::RunFailed.into();
        }
    };
    match done {
        Ok(summary) => {
            for (k, v) in summary.columns() {
                if !v.is_empty() {
                    println!("{k:>26}  {v}");
                }
            }
            if sc.observer.is_some() && summary.status.is_ok() {
                println!("{}", check::premise_in_run(&sc, summary.leader_accel_max_mps2));
            }
            println!("wrote {}", dir.display());
            if !summary.status.is_ok() {
                eprintln!("error: run {}: {}", summary.status.as_str(), summary.error);
            } else if plot {
                return plot_cmd(&dir, &crate::plot::Options::default());
            }
            Exit::from(summary.status).into()
        }
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Exit::Interrupted.into(),
        Err(e) => {
            eprintln!("error: writing {}: {e}", dir.display());
            Exit::RunFailed.into()
        }
    }
}

/// Marks a run finished and wakes the waiting thread when dropped (on return or on a panic).
struct Finish<'a>(&'a AtomicBool, &'a std::thread::Thread);

impl Drop for Finish<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
        self.1.unpark(); // the command ends when the run does, not at the next look
    }
}

pub(super) fn run_one_of_sweep(
    path: &Path,
    id: &str,
    set: Vec<String>,
    out: Option<PathBuf>,
    progress: bool,
    plot: bool,
) -> ExitCode {
    let spec = match crate::sweep::load(path) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    let Some(run) = spec.runs().find(|r| r.run_id == id) else {
        eprintln!(
            "error: {}: no run {id} (list them with `shoal sweep {} --list`)",
            path.display(),
            path.display()
        );
        return Exit::BadInput.into();
    };
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&spec.name).join("runs").join(id));
    let mut overrides = run.overrides(&spec.set);
    overrides.extend(set);
    run_scenario(&spec.scenario, overrides, Some(dir), progress, plot)
}

/// Until `finished()`, shows on a terminal (once two seconds have passed, unless `show` is
/// false) how far the watched run has got: simulated time against `duration_s`, events per
/// second and the time left.
pub(super) fn show_progress(
    watch: &crate::sim::Watch,
    duration_s: f64,
    show: bool,
    finished: impl Fn() -> bool,
) {
    use std::io::IsTerminal;
    use std::time::{Duration, Instant};
    let started = Instant::now();
    let mut bar: Option<indicatif::ProgressBar> = None;
    while !finished() {
        std::thread::park_timeout(Duration::from_millis(100));
        if finished()
            || !show
            || !std::io::stderr().is_terminal()
            || started.elapsed() < Duration::from_secs(2)
        {
            continue;
        }
        let bar = bar.get_or_insert_with(|| {
            let b = indicatif::ProgressBar::new((duration_s * 1e3) as u64).with_elapsed(started.elapsed());
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{bar:40} {msg}, {elapsed} elapsed, ETA {eta}")
            {
                b.set_style(style);
            }
            b
        });
        let sim_s = watch.sim_time_ns.load(Ordering::Relaxed) as f64 / 1e9;
        let events = watch.events.load(Ordering::Relaxed) as f64;
        bar.set_position((sim_s * 1e3) as u64);
        bar.set_message(format!(
            "{sim_s:.0} of {duration_s} s simulated, {:.2} M events/s",
            events / started.elapsed().as_secs_f64() / 1e6
        ));
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
}

pub(super) fn sweep_cmd(
    path: &Path,
    out: Option<PathBuf>,
    jobs: Option<usize>,
    shard: Option<String>,
    resume: bool,
    list: bool,
    quiet: bool,
) -> ExitCode {
    use crate::sweep::{self, Shard};
    let spec = match sweep::load(path) {
        Ok(s) => s,
        Err(e) => return bad_input(e),
    };
    let shard = match shard
        .map(|s| Shard::parse(&s))
        .or_else(Shard::from_slurm)
        .transpose()
    {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::BadInput.into();
        }
    };
    if list {
        use std::io::Write;
        let mut stdout = std::io::stdout().lock();
        for r in spec.runs().filter(|r| shard.is_none_or(|s| s.owns(r))) {
            let params: Vec<String> = r.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
            if writeln!(
                stdout,
                "{:>5}  {}  seed={}  {}",
                r.index,
                r.run_id,
                r.seed,
                params.join(" ")
            )
            .is_err()
            {
                break; // the reader went away (`| head`)
            }
        }
        return Exit::Ok.into();
    }
    let default_out = PathBuf::from("results").join(&spec.name);
    let out = out.unwrap_or_else(|| match shard {
        Some(s) => default_out.join(format!("shard-{}-of-{}", s.index, s.count)),
        None => default_out,
    });
    if let Some(code) = refuse_non_folder(&out) {
        return code;
    }
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1));
    let opts = sweep::Options {
        out: out.clone(),
        jobs,
        shard,
        resume,
    };
    match sweep::run(&spec, &opts, &crate::runner::Tokio { progress: !quiet }) {
        Ok(r) => {
            println!(
                "{}: {} runs planned, {} already done, {} run ({} not ok) in {:.2} s; wrote {}",
                spec.name,
                r.planned,
                r.skipped,
                r.ran,
                r.failed,
                r.wall_s,
                out.join("runs.csv").display()
            );
            if r.interrupted {
                eprintln!("interrupted: finish with --resume");
                Exit::Interrupted.into()
            } else if r.failed > 0 {
                eprintln!("{} runs not ok: their status and error are in runs.csv", r.failed);
                Exit::RunFailed.into()
            } else {
                Exit::Ok.into()
            }
        }
        Err(e) => sweep_error(e),
    }
}

/// A sweep or merge that could not go on: its files or folders are refused (2), or writing
/// failed (1).
pub(super) fn sweep_error(e: crate::sweep::SweepError) -> ExitCode {
    use crate::sweep::SweepError;
    match e {
        SweepError::Config(e) => bad_input(e),
        SweepError::Output { .. } => {
            eprintln!("error: {e}");
            Exit::BadInput.into()
        }
        SweepError::Io(_) => {
            eprintln!("error: {e}");
            Exit::RunFailed.into()
        }
    }
}
