//! The sweep runner (ARCHITECTURE.md §8–10): the core's sweeps ([`crate::sweep`]) on a tokio
//! runtime, at most `--jobs` runs at once on blocking workers, stopped by SIGINT or SIGTERM
//! (the runs in flight finish, no more start), with a progress bar on a terminal.

use std::io;

use crate::sweep::{Finished, RunSpec, Work, Workers};

/// Sweep workers on tokio.
#[derive(Debug, Clone, Copy)]
pub struct Tokio {
    /// Show a progress bar (on a terminal only).
    pub progress: bool,
}

impl Workers for Tokio {
    fn run_all(
        &self,
        todo: Vec<RunSpec>,
        jobs: usize,
        work: Work,
        done: &mut dyn FnMut(RunSpec, Finished) -> io::Result<()>,
    ) -> io::Result<bool> {
        let rt = tokio::runtime::Builder::new_current_thread()
            .max_blocking_threads(jobs.max(1))
            .enable_all()
            .build()?;
        let bar = progress_bar(todo.len(), self.progress);
        let stopped = rt.block_on(async {
            let mut signals = StopSignals::register().ok();
            let mut todo = todo.into_iter();
            let mut tasks = tokio::task::JoinSet::new();
            let mut stopping = false;
            loop {
                while !stopping && tasks.len() < jobs {
                    let Some(run) = todo.next() else { break };
                    let work = work.clone();
                    tasks.spawn_blocking(move || {
                        let f = work(&run);
                        (run, f)
                    });
                }
                tokio::select! {
                    next = tasks.join_next() => match next {
                        None => break,
                        Some(Ok((run, f))) => {
                            done(run, f)?;
                            bar.inc(1);
                        }
                        // `work` keeps a panic as the run's failure; nothing else ends a task.
                        Some(Err(e)) => return Err(io::Error::other(e)),
                    },
                    _ = first_signal(&mut signals), if !stopping => stopping = true,
                }
            }
            Ok(stopping)
        });
        bar.finish_and_clear();
        stopped
    }
}

async fn first_signal(signals: &mut Option<StopSignals>) {
    match signals {
        Some(s) => s.recv().await,
        None => std::future::pending().await,
    }
}

/// SIGINT and SIGTERM (Ctrl-C elsewhere), registered when made, so that one that comes
/// before anyone waits is not lost; make it inside a tokio runtime.
pub struct StopSignals {
    #[cfg(unix)]
    int: tokio::signal::unix::Signal,
    #[cfg(unix)]
    term: tokio::signal::unix::Signal,
}

impl StopSignals {
    pub fn register() -> io::Result<StopSignals> {
        #[cfg(unix)]
        {
            use tokio::signal::unix::{SignalKind, signal};
            Ok(StopSignals {
                int: signal(SignalKind::interrupt())?,
                term: signal(SignalKind::terminate())?,
            })
        }
        #[cfg(not(unix))]
        Ok(StopSignals {})
    }

    /// Waits for the first of them.
    pub async fn recv(&mut self) {
        #[cfg(unix)]
        tokio::select! {
            _ = self.int.recv() => {}
            _ = self.term.recv() => {}
        }
        #[cfg(not(unix))]
        let _ = tokio::signal::ctrl_c().await;
    }
}

fn progress_bar(total: usize, show: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !show || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
    {
        bar.set_style(style);
    }
    bar
}
