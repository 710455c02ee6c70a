//! The `shoal` command line (ARCHITECTURE.md §8). Every command maps its outcome to an exit
//! code through [`Exit`]: 0 ok, 1 a run failed (diverged, timed out, panicked) or an output
//! could not be written, 2 bad input, 130 interrupted.
//!
//! Owns argument parsing, printing and the choice of sinks; the simulation itself lives in
//! [`crate::sim`].

mod signals;

use crate::app::{check, plan, tl};

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

use crate::metrics::RunStatus;
use crate::scenario;

#[derive(Parser)]
#[command(
    name = "shoal",
    version,
    about = "Discrete-event simulator for AUV swarms over acoustic links"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scenario and write summary.csv, timeseries.csv, topology.csv, links.csv,
    /// latency.csv, agents.csv and manifest.json (and, when the scenario asks, transmissions.csv,
    /// receptions.csv, plan.csv).
    Run {
        /// The scenario file (omit with --sweep).
        #[arg(required_unless_present = "sweep")]
        scenario: Option<PathBuf>,
        /// Reproduce one run of a sweep alone (with --only RUN_ID).
        #[arg(long, requires = "only", conflicts_with = "scenario")]
        sweep: Option<PathBuf>,
        /// The run id, as in the sweep's runs.csv or `shoal sweep --list`.
        #[arg(long, requires = "sweep")]
        only: Option<String>,
        /// Output directory [default: results/<scenario name>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Seed of the run (overrides the scenario's `seed`, or a sweep run's).
        #[arg(long)]
        seed: Option<u64>,
        /// Override any scenario key, e.g. --set channel.range_m=40 (repeatable; with --sweep,
        /// after the sweep's own overrides).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// No progress bar (one is shown on a terminal once a run takes over two seconds).
        #[arg(long)]
        quiet: bool,
        /// Also draw the run's figures beside its files, as `shoal plot DIR` does.
        #[arg(long)]
        plot: bool,
    },
    /// Run a sweep: every run's summary as a row of runs.csv, plus manifest.json.
    Sweep {
        /// The sweep file (a base `scenario`, `replications`, `[[axes]]`; scenarios/*-sweep.toml).
        sweep: PathBuf,
        /// Output directory [default: results/<sweep name>/, or .../shard-I-of-N/ for a shard].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Runs at once, at least 1 [default: the number of cores].
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        jobs: Option<u32>,
        /// Take only runs whose index modulo N is I [default: from SLURM_ARRAY_TASK_ID and
        /// SLURM_ARRAY_TASK_COUNT].
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Skip runs already in DIR/runs.csv.
        #[arg(long)]
        resume: bool,
        /// Print the runs with their ids and parameters, and run nothing.
        #[arg(long)]
        list: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Plan paths with DPC or a baseline: on a MovingAI map and scenario, or for a
    /// scenario's agents. Writes plan.csv and plan_summary.csv.
    Plan {
        /// A scenario with a [planner] section (instead of --map, --scen, --agents).
        #[arg(required_unless_present = "map", conflicts_with_all = ["map", "scen", "agents"])]
        scenario: Option<PathBuf>,
        /// A MovingAI .map file.
        #[arg(long, requires_all = ["scen", "agents"])]
        map: Option<PathBuf>,
        /// A MovingAI .scen file; its first K rows are the agents.
        #[arg(long)]
        scen: Option<PathBuf>,
        /// How many of the .scen file's agents (at least 1).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        agents: Option<u32>,
        /// dpc, independent or prioritized [default: dpc, or the scenario's planner.kind].
        #[arg(long)]
        planner: Option<String>,
        /// 4 (MAPF mode: unit moves and waits) or 8 (Euclidean costs) [default: 4; with a
        /// scenario, planner.connectivity].
        #[arg(long, value_parser = ["4", "8"])]
        connectivity: Option<String>,
        /// Communication constraint π in cells (finite, > 0), for the pairs `--pi-graph` names.
        #[arg(long, value_parser = parse_pi)]
        pi: Option<f64>,
        /// Which pairs must stay within π: chain (agents k and k + 1) or connected (the whole
        /// team's range graph stays connected) [default: chain].
        #[arg(long, requires = "pi", value_parser = ["chain", "connected"])]
        pi_graph: Option<String>,
        /// Threads for DPC's best responses; the plan is the same for any count (more
        /// threads are not faster on every instance: docs/planning.md) [default: 1].
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
        threads: Option<u32>,
        /// Output directory [default: results/<map or scenario name>/plan/<planner>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override a key of the scenario, e.g. --set planner.pi_m=30 (repeatable; with a
        /// scenario only).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Write a MovingAI .scen file whose consecutive agents are within --pi cells of each
    /// other at their starts and goals (seeded), for benchmarks where π binds and can be kept.
    Scen {
        /// The MovingAI .map file.
        #[arg(long)]
        map: PathBuf,
        /// How many agents to place (at least 1).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        agents: u32,
        /// π in cells between consecutive agents' starts, and goals (at least 1).
        #[arg(long, value_parser = parse_pi)]
        pi: f64,
        /// Seed of the placement.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The .scen file to write [default: print it].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Transmission loss and arrivals through a channel file's ocean (`[ocean]`, traced with
    /// rays): tl.csv, arrivals.csv, the TL field and TL against range.
    Tl {
        /// A channel file with an [ocean] table (channel-models/ocean-*.toml).
        channel: PathBuf,
        /// Source depth, m (inside the water).
        #[arg(long)]
        source_depth: f64,
        /// Receiver depths, m, comma-separated.
        #[arg(long, value_delimiter = ',', required = true)]
        receiver_depths: Vec<f64>,
        /// Horizontal ranges, m: START:STOP:N (N values, linear, both ends) or a list.
        #[arg(long, value_parser = tl::parse_ranges)]
        ranges: std::vec::Vec<f64>,
        /// Frequency, Hz [default: the channel file's frequency_khz].
        #[arg(long)]
        frequency_hz: Option<f64>,
        /// Output folder [default: results/tl/<channel file name>/].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Draw figures (SVG and PNG; PDF too in a build with `--features pdf`) of a run's or a sweep's output, beside the data.
    Plot {
        /// A run's output directory (summary.csv, timeseries.csv, ...) or a sweep's (runs.csv).
        dir: PathBuf,
        /// Snapshot times for a run, comma-separated [default: 0,25,50,75,100 and the end].
        #[arg(long, value_delimiter = ',')]
        times: Vec<f64>,
        /// Sweep: the swept key on the x axis [default: the first].
        #[arg(long)]
        x: Option<String>,
        /// Sweep: one line per value of this key [default: the second swept key].
        #[arg(long)]
        group: Option<String>,
        /// Sweep: metrics to plot (repeatable) [default: formation error, settle time, pdr, ...].
        #[arg(long = "metric")]
        metrics: Vec<String>,
        /// Sweep: a vertical line at this x, as VALUE or VALUE=LABEL (repeatable).
        #[arg(long = "mark-x", value_parser = parse_mark)]
        marks_x: Vec<(f64, String)>,
        /// Run: also write animation.gif, the map replayed (up to 150 frames, 10 a second, 672 px wide).
        #[arg(long)]
        animate: bool,
        /// Figure width: column (3.5 in), page (7 in) or INCHES (2 to 20); text is 8-9 pt at that width.
        #[arg(long, value_name = "column|page|INCHES", default_value = "column", value_parser = crate::plot::parse_width)]
        width: f64,
    },
    /// Write one self-contained HTML page that replays a run in a browser (positions,
    /// estimates, slots, links, packets, plans, with a timeline), or lists a sweep's runs.
    View {
        /// A run's output directory (timeseries.csv, ...) or a sweep's (runs.csv).
        dir: PathBuf,
        /// The page to write [default: DIR/view.html].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Join the runs.csv of shard directories of one sweep.
    Merge {
        /// The shard directories (each with its runs.csv and manifest.json).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Directory for the merged runs.csv.
        #[arg(long)]
        out: PathBuf,
    },
    /// Validate a scenario and print its agents, graph spectrum and gain checks.
    Check {
        /// The scenario file.
        scenario: PathBuf,
        /// Override any scenario key, e.g. --set channel.range_m=40 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// A run's output folder (its summary.csv): also check Theorem 3's premise against
        /// the leader's acceleration in that run.
        #[arg(long)]
        run: Option<PathBuf>,
    },
    /// Print the reference of scenario and sweep keys (docs/keys.md): each key's type, unit,
    /// default, allowed values, the files that accept it and what it does.
    Keys {
        /// Only the keys that start with this, e.g. `channel.` or `planner.pi`; `sweep` gives a
        /// sweep file's keys.
        prefix: Option<String>,
    },
}

/// The one map from outcome to exit code, which every command follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Everything asked for was done (0).
    Ok,
    /// A run failed, or an output could not be written (1).
    RunFailed,
    /// A file, value or argument was refused (2).
    BadInput,
    /// Stopped by a signal; a sweep resumes with `--resume` (130, as a shell reports SIGINT).
    Interrupted,
}

impl Exit {
    pub const fn code(self) -> u8 {
        match self {
            Exit::Ok => 0,
            Exit::RunFailed => 1,
            Exit::BadInput => 2,
            Exit::Interrupted => 130,
        }
    }
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> ExitCode {
        ExitCode::from(e.code())
    }
}

impl From<RunStatus> for Exit {
    fn from(s: RunStatus) -> Exit {
        match s {
            RunStatus::Ok => Exit::Ok,
            RunStatus::Invalid => Exit::BadInput,
            RunStatus::Diverged | RunStatus::TimedOut | RunStatus::OutputFailed | RunStatus::Panicked => {
                Exit::RunFailed
            }
        }
    }
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { Exit::BadInput } else { Exit::Ok }.into();
        }
    };
    if matches!(
        cli.command,
        Command::Plan { .. }
            | Command::Plot { .. }
            | Command::View { .. }
            | Command::Check { .. }
            | Command::Scen { .. }
            | Command::Tl { .. }
    ) {
        signals::install(|| {});
    }
    signals::exit_code(dispatch(cli.command))
}

fn dispatch(command: Command) -> ExitCode {
    match command {
        Command::Run {
            scenario: Some(scenario),
            out,
            seed,
            mut set,
            quiet,
            plot,
            ..
        } => {
            if let Some(seed) = seed {
                set.push(format!("seed={seed}"));
            }
            run_scenario(&scenario, set, out, !quiet, plot)
        }
        Command::Run {
            sweep: Some(sweep),
            only: Some(id),
            out,
            seed,
            mut set,
            quiet,
            plot,
            ..
        } => {
            // Given after the sweep's own overrides, so they win (an output switch, or a
            // change on purpose).
            if let Some(seed) = seed {
                set.push(format!("seed={seed}"));
            }
            run_one_of_sweep(&sweep, &id, set, out, !quiet, plot)
        }
        Command::Run { .. } => unreachable!("clap requires a scenario, or --sweep with --only"),
        Command::Sweep {
            sweep,
            out,
            jobs,
            shard,
            resume,
            list,
            quiet,
        } => sweep_cmd(&sweep, out, jobs.map(|j| j as usize), shard, resume, list, quiet),
        Command::Plan {
            scenario,
            map,
            scen,
            agents,
            planner,
            connectivity,
            pi,
            pi_graph,
            threads,
            out,
            set,
        } => plan_cmd(
            scenario,
            map,
            scen,
            agents.map(|k| k as usize),
            planner,
            connectivity,
            (pi, pi_graph),
            threads.map(|t| t as usize),
            out,
            set,
        ),
        Command::Scen {
            map,
            agents,
            pi,
            seed,
            out,
        } => scen_cmd(&map, agents as usize, pi, seed, out.as_deref()),
        Command::Tl {
            channel,
            source_depth,
            receiver_depths,
            ranges,
            frequency_hz,
            out,
        } => {
            if let Some(f) = frequency_hz.filter(|f| !(f.is_finite() && *f >= 10.0 && *f <= 1e6)) {
                eprintln!("error: --frequency-hz {f}: allowed 10 ≤ f ≤ 1000000");
                return Exit::BadInput.into();
            }
            let stem = channel
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let out = out.unwrap_or_else(|| PathBuf::from("results").join("tl").join(stem));
            if let Some(code) = refuse_non_folder(&out) {
                return code;
            }
            let req = tl::Request {
                source_depth_m: source_depth,
                receiver_depths_m: receiver_depths,
                ranges_m: ranges,
                frequency_hz,
            };
            match tl::run(&channel, &req, &out) {
                Ok(files) => {
                    for f in files {
                        println!("wrote {}", f.display());
                    }
                    Exit::Ok.into()
                }
                Err(tl::TlError::Input(e)) => {
                    eprintln!("error: {e}");
                    Exit::BadInput.into()
                }
                Err(tl::TlError::Output(e)) => {
                    eprintln!("error: {e}");
                    Exit::RunFailed.into()
                }
            }
        }
        Command::Plot {
            dir,
            times,
            x,
            group,
            metrics,
            marks_x,
            animate,
            width,
        } => plot_cmd(
            &dir,
            &crate::plot::Options {
                width_in: width,
                times,
                x,
                group,
                metrics,
                marks_x,
                animate,
            },
        ),
        Command::View { dir, out } => wrote(crate::view::view_dir(&dir, out.as_deref())),
        Command::Merge { out, .. } if out.exists() && !out.is_dir() => {
            refuse_non_folder(&out).expect("a non-folder")
        }
        Command::Merge { dirs, out } => match crate::sweep::merge(&dirs, &out) {
            Ok(n) => {
                println!("merged {n} runs into {}", out.display());
                Exit::Ok.into()
            }
            Err(e) => sweep_error(e),
        },
        Command::Check { scenario, set, run } => match scenario::load(&scenario, &set) {
            Ok(sc) => {
                // The run's summary first: a missing one is bad input, before any output.
                let premise = match run.map(|dir| leader_accel_of_run(&dir)).transpose() {
                    Ok(a) => a.map(|a| check::premise_in_run(&sc, a)),
                    Err(e) => {
                        eprintln!("error: {e}");
                        return Exit::BadInput.into();
                    }
                };
                print!("{}", check::report(&sc));
                if let Some(line) = premise {
                    println!("{line}");
                }
                Exit::Ok.into()
            }
            Err(e) => bad_input(e),
        },
        Command::Keys { prefix } => keys_cmd(prefix.as_deref()),
    }
}

/// Every command with the first line of its help, for README's command list.
pub fn commands() -> Vec<(String, String)> {
    use clap::CommandFactory;
    Cli::command()
        .get_subcommands()
        .map(|s| {
            let about = s.get_about().map(|a| a.to_string()).unwrap_or_default();
            (s.get_name().to_string(), about)
        })
        .collect()
}

/// The reference docs/keys.md (kept current by `tests/it/keys.rs`), whole or the lines of
/// the keys that start with `prefix`.
fn keys_cmd(prefix: Option<&str>) -> ExitCode {
    const REFERENCE: &str = include_str!("../../docs/keys.md");
    let body = &REFERENCE[REFERENCE.find("\n## ").map_or(0, |i| i + 1)..];
    let Some(prefix) = prefix else {
        print!("{body}");
        return Exit::Ok.into();
    };
    let mut sweep = false;
    let mut keys = Vec::new();
    for line in body.lines() {
        if let Some(heading) = line.strip_prefix("## ") {
            sweep = heading == "Sweep files";
        } else if let Some(rest) = line.strip_prefix("- `") {
            let key = &rest[..rest.find('`').unwrap_or(0)];
            let wanted = if prefix == "sweep" {
                sweep
            } else {
                key.starts_with(prefix)
            };
            if wanted {
                println!("{line}");
            }
            keys.push(key);
        }
    }
    if keys.iter().any(|k| k.starts_with(prefix)) || prefix == "sweep" {
        return Exit::Ok.into();
    }
    // The nearest table name or key, by edit distance.
    let tables = keys
        .iter()
        .filter_map(|k| k.split_once(['.', '[']).map(|(t, _)| t));
    let nearest = keys
        .iter()
        .copied()
        .chain(tables)
        .min_by_key(|k| strsim::damerau_levenshtein(prefix, k))
        .map_or(String::new(), |k| format!(" (did you mean `{k}`?)"));
    eprintln!("shoal keys: no key starts with `{prefix}`{nearest}; `shoal keys` lists them all");
    Exit::BadInput.into()
}

fn scen_cmd(map_path: &Path, agents: usize, pi: f64, seed: u64, out: Option<&Path>) -> ExitCode {
    let map =
        match scenario::read_text(map_path).and_then(|t| crate::planner::GridMap::parse_map(map_path, &t)) {
            Ok(m) => m,
            Err(e) => return bad_input(e),
        };
    let tasks = match crate::planner::instances::generate(&map, agents, pi, seed) {
        Ok(t) => t,
        Err(m) => {
            eprintln!("error: {}: {m}", map_path.display());
            return Exit::BadInput.into();
        }
    };
    let name = map_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let scen = crate::planner::instances::scen_text(&name, &map, &tasks);
    match out {
        None => {
            print!("{scen}");
            Exit::Ok.into()
        }
        Some(path) => match crate::output::write_atomic(path.to_path_buf(), &scen) {
            Ok(()) => Exit::Ok.into(),
            Err(e) => {
                eprintln!("error: writing {}: {e}", path.display());
                Exit::RunFailed.into()
            }
        },
    }
}

/// An output folder that exists as something else (a file) is bad input, said plainly.
fn refuse_non_folder(dir: &Path) -> Option<ExitCode> {
    (dir.exists() && !dir.is_dir()).then(|| {
        eprintln!(
            "error: --out {}: exists and is not a folder (give a folder, new or existing)",
            dir.display()
        );
        Exit::BadInput.into()
    })
}

fn bad_input(e: scenario::ConfigError) -> ExitCode {
    eprintln!("error: {e}");
    Exit::BadInput.into()
}

/// Draws the figures of a run's or a sweep's directory and names each file.
fn plot_cmd(dir: &Path, options: &crate::plot::Options) -> ExitCode {
    wrote(crate::plot::plot_dir(dir, options))
}

/// Names each file written, or says why none could be: bad data (2) or writing (1).
fn wrote(result: Result<Vec<PathBuf>, crate::plot::PlotError>) -> ExitCode {
    match result {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            Exit::Ok.into()
        }
        Err(e) => {
            eprintln!("error: {e}");
            match e {
                crate::plot::PlotError::Input(_) => Exit::BadInput,
                crate::plot::PlotError::Output(_) => Exit::RunFailed,
            }
            .into()
        }
    }
}

/// Runs one scenario with overrides into `dir` (default `results/<name>/`) and prints its
/// summary.
/// `leader_accel_max_mps2` from a run folder's summary.csv.
fn leader_accel_of_run(dir: &Path) -> Result<f64, String> {
    let path = dir.join("summary.csv");
    let t = crate::plot::Table::read(&path)?;
    let v = t
        .numbers("leader_accel_max_mps2")
        .map_err(|e| format!("{}: {e}", path.display()))?;
    v.first().copied().filter(|a| a.is_finite()).ok_or_else(|| {
        format!(
            "{}: no leader_accel_max_mps2 value (not a run's summary?)",
            path.display()
        )
    })
}

fn run_scenario(path: &Path, set: Vec<String>, dir: Option<PathBuf>, progress: bool, plot: bool) -> ExitCode {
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
            let done = crate::app::run_to_dir(path, &sc, &dir, Some(&*watch));
            finished.store(true, Ordering::Release);
            waiting.unpark(); // the command ends when the run does, not at the next look
            done
        });
        show_progress(&watch, sc.duration_s, progress, || {
            finished.load(Ordering::Acquire)
        });
        run.join().expect("the run thread does not panic")
    });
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

fn run_one_of_sweep(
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
fn show_progress(watch: &crate::sim::Watch, duration_s: f64, show: bool, finished: impl Fn() -> bool) {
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

fn sweep_cmd(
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
        progress: !quiet,
    };
    match sweep::run(&spec, &opts) {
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
fn sweep_error(e: crate::sweep::SweepError) -> ExitCode {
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

#[allow(clippy::too_many_arguments)]
fn plan_cmd(
    scenario: Option<PathBuf>,
    map: Option<PathBuf>,
    scen: Option<PathBuf>,
    agents: Option<usize>,
    planner: Option<String>,
    connectivity: Option<String>,
    (pi, pi_graph): (Option<f64>, Option<String>),
    threads: Option<usize>,
    out: Option<PathBuf>,
    set: Vec<String>,
) -> ExitCode {
    use crate::planner::{PiGraph, PlannerKind};
    let usage = |m: String| {
        eprintln!("error: {m}");
        Exit::BadInput.into()
    };
    // A scenario's planner settings come from its keys; the MovingAI options do not apply.
    if scenario.is_some() {
        let given = [
            (connectivity.is_some(), "--connectivity", "planner.connectivity=4"),
            (pi.is_some(), "--pi", "planner.pi_m=METRES"),
            (pi_graph.is_some(), "--pi-graph", "planner.pi_graph='\"chain\"'"),
        ];
        if let Some((_, option, key)) = given.iter().find(|g| g.0) {
            return usage(format!(
                "{option} applies to --map plans; with a scenario, set its key instead: --set {key}"
            ));
        }
    }
    let connectivity: u8 = connectivity
        .as_deref()
        .map_or(4, |c| if c == "8" { 8 } else { 4 });
    let parse_kind = |s: &str| {
        PlannerKind::parse(s).ok_or(format!(
            "--planner {s}: allowed {}",
            PlannerKind::NAMES.join(", ")
        ))
    };
    let (job, kind, name) = match (scenario, map, scen, agents) {
        (Some(path), ..) => {
            let sc = match scenario::load(&path, &set) {
                Ok(sc) => sc,
                Err(e) => return bad_input(e),
            };
            let job = match plan::scenario_job(&sc) {
                Ok(j) => j,
                Err(e) => return bad_input(e),
            };
            let kind = match planner.as_deref().map(parse_kind).transpose() {
                Ok(k) => k
                    .or(sc.planner.as_ref().map(|p| p.kind))
                    .unwrap_or(PlannerKind::Dpc),
                Err(m) => return usage(m),
            };
            (job, kind, sc.name.clone())
        }
        (None, Some(map), Some(scen), Some(k)) => {
            let graph = pi_graph
                .as_deref()
                .and_then(PiGraph::parse)
                .unwrap_or(PiGraph::Chain);
            let job = match plan::mapf_job(&map, &scen, k, connectivity, pi, graph) {
                Ok(j) => j,
                Err(e) => return bad_input(e),
            };
            let kind = match parse_kind(planner.as_deref().unwrap_or("dpc")) {
                Ok(k) => k,
                Err(m) => return usage(m),
            };
            let stem = map
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            (job, kind, format!("{stem}-{k}"))
        }
        _ => return usage("give a SCENARIO, or --map, --scen and --agents".into()),
    };
    let mut job = job;
    job.problem.threads = threads.unwrap_or(1);
    let out = out.unwrap_or_else(|| plan::default_out(&name).join(kind.name()));
    if let Some(code) = refuse_non_folder(&out) {
        return code;
    }
    match plan::run(&job, kind, &out) {
        Ok(failures) if failures.is_empty() => Exit::Ok.into(),
        Ok(failures) => {
            for f in failures {
                eprintln!("error: not solved: {f}");
            }
            Exit::RunFailed.into()
        }
        Err(e) => {
            eprintln!("error: writing {}: {e}", out.display());
            Exit::RunFailed.into()
        }
    }
}

/// `--pi CELLS`: a finite number of cells at least 1 (NaN or ∞ would mean no constraint).
fn parse_pi(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 1.0 => Ok(x),
        _ => Err(format!(
            "`{s}` is not allowed (allowed: a number of cells, 1 ≤ x < ∞)"
        )),
    }
}

/// `--mark-x VALUE[=LABEL]`.
fn parse_mark(s: &str) -> Result<(f64, String), String> {
    let (v, label) = s.split_once('=').unwrap_or((s, ""));
    let x: f64 = v
        .trim()
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite())
        .ok_or_else(|| format!("`{v}` is not a finite number"))?;
    Ok((
        x,
        if label.is_empty() {
            v.trim().to_string()
        } else {
            label.to_string()
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_statuses_map_to_their_exit_codes() {
        let code = |s: RunStatus| Exit::from(s).code();
        assert_eq!(code(RunStatus::Ok), 0);
        for failed in [
            RunStatus::Diverged,
            RunStatus::TimedOut,
            RunStatus::OutputFailed,
            RunStatus::Panicked,
        ] {
            assert_eq!(code(failed), 1, "{}", failed.as_str());
        }
        assert_eq!(code(RunStatus::Invalid), 2);
        assert_eq!(Exit::Interrupted.code(), 130);
    }

    /// Every argument and option of every command says what it is in `--help`.
    #[test]
    fn every_argument_has_help() {
        use clap::CommandFactory;
        let cli = Cli::command();
        let mut missing = Vec::new();
        for sub in cli.get_subcommands() {
            assert!(
                sub.get_about().is_some(),
                "`shoal {}` has no description",
                sub.get_name()
            );
            for arg in sub.get_arguments() {
                if arg.get_help().is_none() && !matches!(arg.get_id().as_str(), "help" | "version") {
                    missing.push(format!("shoal {} {}", sub.get_name(), arg.get_id()));
                }
            }
        }
        assert!(missing.is_empty(), "arguments without help: {missing:?}");
    }
}
