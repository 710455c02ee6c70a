//! The one way to run a scenario into a folder: every output file of a run and its
//! manifest. The command line, the sweep runner and the Python package all go through here.

use std::path::Path;

use super::{CsvSink, manifest, now_unix, summary_csv, write_atomic};
use crate::metrics::Summary;
use crate::scenario::Scenario;
use crate::sim;

/// Runs `sc` (read from `path`) and writes every output file of a run into `dir`, watched
/// by `watch` if given (see `sim::World::run_until_stopped`).
pub fn run_to_dir(
    path: &Path,
    sc: &Scenario,
    dir: &Path,
    watch: Option<&sim::Watch>,
) -> std::io::Result<Summary> {
    std::fs::create_dir_all(dir)?;
    let started = now_unix();
    let wall = std::time::Instant::now();
    let mut sink = CsvSink::create(dir)?;
    let outcome = sim::World::new(sc).run_until_stopped(&mut sink, watch);
    if watch.is_some_and(|w| w.interrupted.load(std::sync::atomic::Ordering::Relaxed)) {
        // Dropped uncommitted: the files written so far are removed, nothing is renamed in.
        return Err(std::io::Error::new(
            std::io::ErrorKind::Interrupted,
            "interrupted",
        ));
    }
    sink.finish()?;
    let s = outcome.summary;
    write_atomic(dir.join("summary.csv"), summary_csv(&s))?;
    let mut outputs = vec![
        "summary.csv",
        "timeseries.csv",
        "topology.csv",
        "links.csv",
        "latency.csv",
    ];
    for (wanted, file) in [
        (sc.planner.is_some(), "plan.csv"),
        (sc.transmissions_output, "transmissions.csv"),
        (sc.receptions_output, "receptions.csv"),
    ] {
        if wanted {
            outputs.push(file);
        }
    }
    outputs.push("manifest.json");
    let wall_s = wall.elapsed().as_secs_f64();
    let specific = serde_json::json!({
        "scenario_file": path.display().to_string(),
        "scenario": sc.name,
        "config_sha256": sc.config_hash(),
        "seed": sc.seed,
        "seed_derivation": "the scenario's `seed` (or --seed); each purpose and entity draws from ChaCha8 seeded by SplitMix64(seed ^ FNV-1a(purpose) ^ entity)",
        "shard": null,
        "events": s.events,
        "sim_s_per_wall_s": sc.duration.as_secs_f64() / wall_s.max(1e-9),
        "status": s.status.as_str(),
        "error": s.error,
        "outputs": outputs,
    });
    write_atomic(dir.join("manifest.json"), manifest(specific, started, wall_s))?;
    Ok(s)
}
