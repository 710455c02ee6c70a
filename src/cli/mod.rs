//! The `shoal` command line (ARCHITECTURE.md §8). Every command maps its outcome to an exit
//! code through [`Exit`]: 0 ok, 1 a run failed (diverged, timed out, panicked) or an output
//! could not be written, 2 bad input, 130 interrupted.
//!
//! Owns argument parsing, printing and the choice of sinks; the simulation itself lives in
//! [`crate::sim`].

mod args;
mod planning;
mod run;
mod signals;

use args::{Cli, Command};
use planning::{plan_cmd, scen_cmd};
use run::{leader_accel_of_run, run_one_of_sweep, run_scenario, sweep_cmd, sweep_error};

use crate::{check, tl};

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;

use crate::metrics::RunStatus;
use crate::plot::PlotError;
use crate::scenario;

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
            | Command::Table { .. }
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
            bellhop,
            source_depth,
            receiver_depths,
            ranges,
            frequency_hz,
            out,
            max_ray_steps,
            max_memory_gb,
            write_env,
            mode,
            from,
            bearing,
        } => {
            if let Some(f) = frequency_hz.filter(|f| !(f.is_finite() && *f >= 10.0 && *f <= 1e6)) {
                eprintln!("error: --frequency-hz {f}: allowed 10 ≤ f ≤ 1000000");
                return Exit::BadInput.into();
            }
            // The request: the options', or the environment file's.
            let (channel, req) = match bellhop {
                Some(env) => match tl::env::read(&env) {
                    Ok((_, e)) => {
                        let req = tl::Request {
                            source_depth_m: e.source_depth_m,
                            receiver_depths_m: e.receiver_depths_m,
                            ranges_m: e.ranges_m,
                            frequency_hz: Some(e.frequency_hz),
                            mode: e.mode,
                            max_ray_steps,
                            max_memory_gb,
                            plane: None,
                        };
                        (env, req)
                    }
                    Err(e) => {
                        eprintln!("error: {e}");
                        return Exit::BadInput.into();
                    }
                },
                None => {
                    let req = tl::Request {
                        source_depth_m: source_depth.expect("clap requires it without --bellhop"),
                        receiver_depths_m: receiver_depths,
                        ranges_m: ranges.expect("clap requires it without --bellhop"),
                        frequency_hz,
                        mode: mode.unwrap_or(tl::Mode::Incoherent),
                        max_ray_steps,
                        max_memory_gb,
                        plane: from.zip(bearing),
                    };
                    (channel.expect("clap requires it without --bellhop"), req)
                }
            };
            let stem = channel
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let out = out.unwrap_or_else(|| PathBuf::from("results").join("tl").join(stem));
            if let Some(code) = refuse_non_folder(&out) {
                return code;
            }
            let written = if let Some(dir) = write_env {
                tl::write_env(&channel, &req, &dir)
            } else {
                tl::compute(&channel, &req).and_then(|t| {
                    let mut files = t.write(&out)?;
                    let figures = crate::plot::tl::figures(&channel, &req, &t, &out);
                    files.extend(figures.map_err(|e| tl::TlError::Output {
                        path: out.display().to_string(),
                        message: e.to_string(),
                    })?);
                    Ok(files)
                })
            };
            wrote(written, tl::TlError::is_input)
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
        Command::View { dir, out } => wrote(crate::view::view_dir(&dir, out.as_deref()), PlotError::is_input),
        Command::Table {
            dir,
            by,
            against,
            metrics,
            format,
            out,
        } => {
            let options = crate::table::Options {
                by,
                against,
                metrics,
                format,
            };
            let written = crate::table::table(&dir, &options, out.as_deref()).map(|(text, path)| {
                if path.is_none() {
                    print!("{text}");
                }
                path.into_iter().collect()
            });
            wrote(written, crate::table::TableError::is_input)
        }
        Command::Merge { out, .. } if out.exists() && !out.is_dir() => {
            refuse_non_folder(&out).expect("a non-folder")
        }
        Command::Merge { dirs, out, partial } => match crate::sweep::merge(&dirs, &out) {
            Ok(m) => {
                println!(
                    "merged {} of {} planned runs into {}",
                    m.runs,
                    m.planned,
                    out.display()
                );
                for id in &m.missing {
                    eprintln!("missing: run {id} (in no directory given, or its row was dropped)");
                }
                if m.missing.is_empty() || partial {
                    Exit::Ok.into()
                } else {
                    eprintln!(
                        "error: {} of {} planned runs missing: the merge is incomplete (its manifest lists them; --partial accepts it)",
                        m.missing.len(),
                        m.planned
                    );
                    Exit::RunFailed.into()
                }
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
    wrote(crate::plot::plot_dir(dir, options), PlotError::is_input)
}

/// Names each file written, or says why none could be: bad data (2) or writing (1).
fn wrote<E: std::fmt::Display>(result: Result<Vec<PathBuf>, E>, is_input: impl Fn(&E) -> bool) -> ExitCode {
    match result {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            Exit::Ok.into()
        }
        Err(e) => {
            eprintln!("error: {e}");
            if is_input(&e) {
                Exit::BadInput
            } else {
                Exit::RunFailed
            }
            .into()
        }
    }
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
