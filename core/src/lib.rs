//! # shoal-core
//!
//! The simulation core of shoal (ARCHITECTURE.md §1): a scenario file is read and validated
//! by [`scenario`] into a [`scenario::Scenario`]; [`sim::World`] turns it into agents and
//! events on the [`engine::Scheduler`]; handlers emit records into a [`metrics::Sink`]. The
//! simulation does no I/O; above it, what the command line and Python share writes files:
//! [`output`] (CSV, manifests, a run into a folder), [`plan`], [`tl`] and [`sweep`] (run on
//! the [`sweep::Workers`] they are given). None of the application's crates (command line,
//! tokio, figures) is a dependency: the application (`shoal`) builds on this crate.
//!
//! ```
//! use shoal_core::{metrics::NullSink, scenario, sim};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper-formation.toml");
//! let sc = scenario::load(&path, &["duration_s=20".to_string()]).unwrap();
//! let summary = sim::run(&sc, &mut NullSink).summary;
//! assert!(summary.status.is_ok());
//! ```

pub mod acoustic;
pub mod check;
pub mod control;
pub mod engine;
pub mod error;
pub mod metrics;
pub mod output;
pub mod plan;
pub mod planner;
pub mod scenario;
pub mod seed;
pub mod sim;
pub mod stats;
pub mod sweep;
pub mod table;
pub mod tl;
pub mod topology;
pub mod vehicle;

/// The repository's top folder (the bundled scenarios, maps and modems are there), for
/// tests.
#[cfg(test)]
pub(crate) fn repo() -> &'static std::path::Path {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}
