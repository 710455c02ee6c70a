//! The command line's grammar: every command, option and argument (clap), with the help
//! text `shoal --help` prints and docs/keys.md and README's command table are written from.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::tl;

#[derive(Parser)]
#[command(
    name = "shoal",
    version,
    about = "Discrete-event simulator for AUV swarms over acoustic links"
)]
pub(super) struct Cli {
    #[command(subcommand)]
    pub(super) command: Command,
}

#[derive(Subcommand)]
pub(super) enum Command {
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
        /// Communication constraint π in cells (finite, at least 1), for the pairs `--pi-graph` names.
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
        /// Output directory [default: results/<scenario name>/plan/<planner>/, or
        /// results/<map stem>-<agents>/plan/<planner>/ for --map].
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
    /// rays) or a Bellhop `.env` (`--bellhop`): tl.csv, arrivals.csv, the TL field and TL against range.
    Tl {
        /// A channel file with an [ocean] table (channel-models/ocean-*.toml).
        #[arg(required_unless_present = "bellhop")]
        channel: Option<PathBuf>,
        /// Trace an Acoustics Toolbox environment file instead (ENV.env, with its .bty, .ssp):
        /// its ocean, source, receivers, ranges, frequency and run type (C, I, S or A).
        #[arg(long, value_name = "ENV", conflicts_with_all = ["channel", "source_depth", "receiver_depths", "ranges", "frequency_hz", "mode"])]
        bellhop: Option<PathBuf>,
        /// Source depth, m (inside the water).
        #[arg(long, required_unless_present = "bellhop")]
        source_depth: Option<f64>,
        /// Receiver depths, m, comma-separated.
        #[arg(long, value_delimiter = ',', required_unless_present = "bellhop")]
        receiver_depths: Vec<f64>,
        /// Horizontal ranges, m: START:STOP:N (N values, linear, both ends) or a list.
        #[arg(long, value_parser = tl::parse_ranges, required_unless_present = "bellhop")]
        ranges: Option<std::vec::Vec<f64>>,
        /// Under a grid bathymetry: the source's point X,Y in the plane, m; the section traced
        /// runs from it along --bearing (a section `bathymetry`, and `[[ocean.profiles]]`, lie
        /// along x, as in a run).
        #[arg(long, value_name = "X,Y", value_parser = parse_point, requires = "bearing", conflicts_with = "bellhop")]
        from: Option<[f64; 2]>,
        /// With --from: the bearing traced, degrees from the x axis (counter-clockwise).
        #[arg(long, requires = "from")]
        bearing: Option<f64>,
        /// Frequency, Hz [default: the channel file's frequency_khz].
        #[arg(long)]
        frequency_hz: Option<f64>,
        /// Output folder [default: results/tl/<channel file name>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Refuse a request estimated to take more ray steps than this (the Munk ocean to 60 km: 1.2e7).
        #[arg(long, default_value_t = tl::DEFAULT_MAX_RAY_STEPS, value_parser = positive)]
        max_ray_steps: f64,
        /// How a point's arrivals sum into TL: coherent (their phases), incoherent (their
        /// powers) or semicoherent (powers with the source's Lloyd-mirror pattern), as
        /// Bellhop's run types C, I and S.
        #[arg(long, value_parser = parse_mode)]
        mode: Option<tl::Mode>,
        /// Write Bellhop's files for this request into DIR instead of tracing it: NAME.env
        /// (TL in --mode's run type), NAME-arrivals.env and, under a bathymetry, their .bty
        /// (in water that changes with range, their .ssp).
        #[arg(long, value_name = "DIR")]
        write_env: Option<PathBuf>,
        /// Refuse a request estimated to need more memory than this, GB.
        #[arg(long, default_value_t = tl::DEFAULT_MAX_MEMORY_GB, value_parser = positive)]
        max_memory_gb: f64,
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
        #[arg(long, value_name = "column|page|INCHES", default_value = "column", value_parser = parse_width)]
        width: f64,
    },
    /// A sweep's comparison table: for each value of a swept key against a baseline, every
    /// metric's median [IQR], the difference of medians with its Bonferroni-adjusted bootstrap
    /// interval, the paired (Wilcoxon, McNemar) or unpaired (Mann–Whitney, Fisher) test, Holm
    /// over the table, equivalence within each metric's smallest effect (TOST), and times
    /// that never came censored at the run's end (docs/sweeps.md).
    Table {
        /// A sweep's output directory (runs.csv).
        dir: PathBuf,
        /// The swept key whose values are compared (the others group the rows); repeat it,
        /// each with its --against, for several comparisons tested as one table.
        #[arg(long, required = true)]
        by: Vec<String>,
        /// The value of --by the others are compared against [default: the first in
        /// runs.csv]; one per --by when --by is repeated.
        #[arg(long)]
        against: Vec<String>,
        /// Metrics, comma-separated; NAME>X compares the runs where NAME exceeds X (a number
        /// or another metric; A|B>X: where any of them does) [default: every metric that
        /// varies].
        #[arg(long, value_delimiter = ',')]
        metrics: Vec<String>,
        /// Output format: markdown, csv or latex.
        #[arg(long, default_value = "markdown", value_parser = parse_format)]
        format: crate::table::Format,
        /// Write the table to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write one self-contained HTML page that replays a run in a browser (positions,
    /// estimates, slots, links, packets, plans, the sea floor, with a timeline), or lists a
    /// sweep's runs.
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
        /// Exit 0 even when planned runs are missing (the manifest still names them).
        #[arg(long)]
        partial: bool,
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

/// A command-line value that its option does not take.
#[derive(Debug, thiserror::Error)]
#[error("`{value}` is not allowed (allowed: {allowed})")]
pub(super) struct ValueError {
    value: String,
    allowed: &'static str,
}

fn refuse(value: &str, allowed: &'static str) -> ValueError {
    ValueError {
        value: value.to_string(),
        allowed,
    }
}

/// `--pi CELLS`: a finite number of cells at least 1 (NaN or ∞ would mean no constraint).
pub(super) fn parse_pi(s: &str) -> Result<f64, ValueError> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 1.0 => Ok(x),
        _ => Err(refuse(s, "a number of cells, 1 ≤ x < ∞")),
    }
}

/// `shoal tl --from`: `X,Y`, two finite numbers.
pub(super) fn parse_point(s: &str) -> Result<[f64; 2], ValueError> {
    match s.split(',').map(|v| v.trim().parse::<f64>()).collect::<Vec<_>>()[..] {
        [Ok(x), Ok(y)] if x.is_finite() && y.is_finite() => Ok([x, y]),
        _ => Err(refuse(s, "X,Y: two finite numbers, m")),
    }
}

/// `shoal tl --mode`: one of the modes' names.
pub(super) fn parse_mode(s: &str) -> Result<tl::Mode, ValueError> {
    s.parse()
        .map_err(|_| refuse(s, "coherent, incoherent or semicoherent"))
}

/// A budget: a finite number above 0.
pub(super) fn positive(s: &str) -> Result<f64, ValueError> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        _ => Err(refuse(s, "a number, 0 < x < ∞")),
    }
}

/// `--mark-x VALUE[=LABEL]`.
pub(super) fn parse_mark(s: &str) -> Result<(f64, String), ValueError> {
    let (v, label) = s.split_once('=').unwrap_or((s, ""));
    let x: f64 = v
        .trim()
        .parse()
        .ok()
        .filter(|x: &f64| x.is_finite())
        .ok_or_else(|| refuse(v, "a finite number, then =LABEL if you like"))?;
    Ok((
        x,
        if label.is_empty() {
            v.trim().to_string()
        } else {
            label.to_string()
        },
    ))
}

/// `--width`: `column` (3.5 in), `page` (7 in) or a width in inches, 2 to 20.
pub(super) fn parse_width(s: &str) -> Result<f64, ValueError> {
    use crate::plot::{COLUMN_IN, PAGE_IN};
    match s {
        "column" => Ok(COLUMN_IN),
        "page" => Ok(PAGE_IN),
        _ => s
            .parse::<f64>()
            .ok()
            .filter(|w| (2.0..=20.0).contains(w))
            .ok_or_else(|| refuse(s, "column, page or a width in inches, 2 to 20")),
    }
}

/// `--format` of `shoal table`.
fn parse_format(s: &str) -> Result<crate::table::Format, String> {
    s.parse()
        .map_err(|_| format!("`{s}`: one of {}", crate::table::Format::NAMES.join(", ")))
}
