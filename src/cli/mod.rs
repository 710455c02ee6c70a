//! The `shoal` command line (DESIGN §8). Maps errors to exit codes: 0 ok, 1 a run that
//! failed (diverged) or could not write its output, 2 bad input.
//!
//! Owns argument parsing, printing and the choice of sinks; the simulation itself lives in
//! [`crate::sim`].

mod check;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::output::{self, CsvSink};
use crate::scenario::{self, Scenario};
use crate::sim;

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
    /// manifest.json.
    Run {
        scenario: PathBuf,
        /// Output directory [default: results/<scenario name>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Seed of the run (overrides the scenario's `seed`).
        #[arg(long)]
        seed: Option<u64>,
        /// Override any scenario key, e.g. --set channel.range_m=40 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Validate a scenario and print its agents, graph spectrum and gain checks.
    Check {
        scenario: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match cli.command {
        Command::Run {
            scenario,
            out,
            seed,
            set,
        } => run(&scenario, out, seed, set),
        Command::Check { scenario, set } => match scenario::load(&scenario, &set) {
            Ok(sc) => {
                print!("{}", check::report(&sc));
                ExitCode::SUCCESS
            }
            Err(e) => bad_input(e),
        },
    }
}

fn bad_input(e: scenario::ConfigError) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}

fn load_with_seed(
    path: &Path,
    seed: Option<u64>,
    mut set: Vec<String>,
) -> Result<Scenario, scenario::ConfigError> {
    if let Some(seed) = seed {
        set.push(format!("seed={seed}"));
    }
    scenario::load(path, &set)
}

fn run(path: &Path, out: Option<PathBuf>, seed: Option<u64>, set: Vec<String>) -> ExitCode {
    let sc = match load_with_seed(path, seed, set) {
        Ok(sc) => sc,
        Err(e) => return bad_input(e),
    };
    let dir = out.unwrap_or_else(|| PathBuf::from("results").join(&sc.name));
    match run_into(path, &sc, &dir) {
        Ok(summary) => {
            for (k, v) in summary.columns() {
                if !v.is_empty() {
                    println!("{k:>26}  {v}");
                }
            }
            println!("wrote {}", dir.display());
            if summary.status == "ok" {
                ExitCode::SUCCESS
            } else {
                eprintln!("error: run failed: {}", summary.error);
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("error: writing {}: {e}", dir.display());
            ExitCode::from(1)
        }
    }
}

/// Runs `sc` and writes every output file of a run into `dir`.
pub fn run_into(path: &Path, sc: &Scenario, dir: &Path) -> std::io::Result<crate::metrics::Summary> {
    std::fs::create_dir_all(dir)?;
    let started = output::now_unix();
    let wall = std::time::Instant::now();
    let mut sink = CsvSink::create(dir)?;
    let outcome = sim::run(sc, &mut sink);
    sink.finish()?;
    let s = outcome.summary;
    output::write_atomic(dir.join("summary.csv"), &output::summary_csv(&s))?;
    let manifest = serde_json::json!({
        "tool": "shoal",
        "version": env!("CARGO_PKG_VERSION"),
        "git_commit": output::git_commit(),
        "git_dirty": output::git_dirty(),
        "scenario_file": path.display().to_string(),
        "scenario": sc.name,
        "config_sha256": sc.config_hash(),
        "seed": sc.seed,
        "seed_derivation": "the scenario's `seed` (or --seed); each purpose and entity draws from ChaCha8 seeded by SplitMix64(seed ^ FNV-1a(purpose) ^ entity)",
        "command_line": std::env::args().collect::<Vec<_>>(),
        "shard": null,
        "started_at": output::iso8601(started),
        "finished_at": output::iso8601(output::now_unix()),
        "wall_s": wall.elapsed().as_secs_f64(),
        "events": s.events,
        "sim_s_per_wall_s": sc.duration_s / wall.elapsed().as_secs_f64().max(1e-9),
        "status": s.status,
        "error": s.error,
        "outputs": ["summary.csv", "timeseries.csv", "topology.csv", "links.csv", "manifest.json"],
    });
    let text = serde_json::to_string_pretty(&manifest).expect("json values serialize") + "\n";
    output::write_atomic(dir.join("manifest.json"), &text)?;
    Ok(s)
}
