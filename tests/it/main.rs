//! Integration tests, one binary: the paper's scenarios end to end, the channel's
//! invariants, and the command line's contract.

mod architecture;
mod bad_input;
mod channel;
mod cli;
mod defects;
mod depth;
mod formation;
mod golden;
mod hostile_input;
mod keys;
mod ns3_uan;
mod ocean;
mod paper_extras;
mod planner;
mod planning_blocks;
mod plot;
mod readme;
mod reproduction;
mod sweep;
mod table;
mod topology;
mod view;

use std::path::{Path, PathBuf};

use shoal::metrics::MemorySink;
use shoal::scenario::{self, Scenario};
use shoal::sim;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn scenario(name: &str, overrides: &[&str]) -> Scenario {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    scenario::load(&repo().join("scenarios").join(name), &set).expect("bundled scenario is valid")
}

/// Every `.toml` file in the repository's `folder`, in name order.
pub fn toml_files(folder: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo().join(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Every scenario and sweep in `scenarios/` (the folder also holds their data, such as
/// `traffic/` schedules).
pub fn scenario_files() -> Vec<PathBuf> {
    toml_files("scenarios")
}

/// Whether a bundled file in `scenarios/` is a sweep (it names its base scenario).
pub fn is_sweep(text: &str) -> bool {
    text.lines().any(|l| l.trim_start().starts_with("scenario ="))
}

/// A scenario from text, as if it were a file in `scenarios/` (so includes resolve).
pub fn scenario_text(text: &str) -> Scenario {
    scenario::load_text(&repo().join("scenarios/inline.toml"), text, &[]).expect("valid test scenario")
}

pub fn run(sc: &Scenario) -> (shoal::metrics::Summary, MemorySink) {
    let mut sink = MemorySink::default();
    let out = sim::run(sc, &mut sink);
    (out.summary, sink)
}

/// A fresh folder under the system's temporary one, removed when dropped (tempfile).
pub struct TempDir(tempfile::TempDir);

impl std::ops::Deref for TempDir {
    type Target = Path;

    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        self
    }
}

impl AsRef<std::ffi::OsStr> for TempDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.path().as_os_str()
    }
}

pub fn tempdir(tag: &str) -> TempDir {
    TempDir(
        tempfile::Builder::new()
            .prefix(&format!("shoal-it-{tag}-"))
            .tempdir()
            .expect("a temporary folder"),
    )
}

/// The `shoal` binary run from the repository root with `args`, its output collected.
pub fn shoal(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("shoal runs")
}

pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}
