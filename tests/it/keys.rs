//! docs/keys.md, the reference of every key, from the reads the code makes while loading
//! every bundled scenario, channel model, topology and sweep (and the switches that open
//! the keys behind them). `SHOAL_BLESS=1 cargo test --release keys` rewrites it.

use shoal::scenario::keys::{self, FileKind};
use shoal::scenario::{self, KeyRead, SourceFile};

use crate::{is_sweep, read, repo};

/// Overrides that turn on what no bundled file turns on, so that the keys behind them are
/// read too; lines starting with a `drop` prefix are taken out of the file first.
struct Switch {
    file: &'static str,
    drop: &'static [&'static str],
    set: &'static [&'static str],
}

const SWITCHES: [Switch; 5] = [
    Switch {
        file: "paper-formation.toml",
        drop: &[],
        set: &[
            "observer.enabled=true",
            "observer.start=\"offset\"",
            "consensus.finite_time=true",
        ],
    },
    Switch {
        file: "paper-formation.toml",
        drop: &["destination ="],
        set: &[
            "leader.reference=\"waypoints\"",
            "leader.waypoints=[[0, 0], [10, 0]]",
        ],
    },
    Switch {
        file: "ocean-formation.toml",
        drop: &[],
        set: &[
            "channel.fading=\"rician\"",
            "channel.rician_k=3",
            "channel.battery_j=1000",
            "traffic.pattern=\"poisson\"",
            "traffic.rate_hz=0.5",
            "channel.mac=\"cw\"",
        ],
    },
    Switch {
        file: "paper-formation.toml",
        drop: &["file = \"../channel-models/"],
        set: &[
            "channel.sound_speed=\"mackenzie\"",
            "channel.temperature_c=10",
            "channel.salinity_psu=35",
        ],
    },
    Switch {
        file: "ocean-formation.toml",
        drop: &["file = \"../channel-models/"],
        set: &[
            "channel.propagation=\"rays\"",
            "channel.loss=\"snr\"",
            "channel.source_level_db=170",
            "channel.frequency_khz=25",
            "channel.bandwidth_khz=5",
            "channel.ocean.depth_m=200",
            "channel.ocean.sound_speed=\"munk\"",
            "channel.ocean.bottom=\"vacuum\"",
        ],
    },
];

/// A sweep whose axis steps several keys together (no bundled sweep does).
const SWEEP_SWITCH: &str = "name = \"keys\"\nscenario = \"paper-formation.toml\"\n[[axes]]\n\
    keys = [\"topology.policy\", \"controller.period_s\"]\nvalues = [[\"fixed\", 0.0], [\"knn\", 0.1]]\n";

fn all_reads() -> Vec<(FileKind, KeyRead)> {
    let scenarios = repo().join("scenarios");
    let load_text = |name: &str, text: String, set: &[String]| {
        let main = SourceFile::parse(&scenarios.join(name), text).expect("bundled TOML");
        scenario::key_reads(main, set)
            .unwrap_or_else(|e| panic!("{name} with {set:?}: {e}"))
            .into_iter()
            .map(|r| (FileKind::Scenario, r))
            .collect::<Vec<_>>()
    };
    let load = |name: &str, set: &[String]| load_text(name, read(&scenarios.join(name)), set);
    let mut reads = Vec::new();
    for path in crate::toml_files("scenarios") {
        let name = path.file_name().unwrap().to_str().unwrap().to_string();
        let text = read(&path);
        if is_sweep(&text) {
            let sweep = shoal::sweep::spec::key_reads(&path, &text).expect("a bundled sweep");
            reads.extend(sweep.into_iter().map(|r| (FileKind::Sweep, r)));
        } else {
            reads.extend(load(&name, &[]));
        }
    }
    // Each channel model and topology file under a scenario it fits (the ocean's channels
    // need agents below the surface).
    for (folder, key) in [
        ("channel-models", "channel.file"),
        ("topologies", "topology.file"),
    ] {
        for path in crate::toml_files(folder) {
            let file = path.file_name().unwrap().to_str().unwrap();
            let base = if file.starts_with("ocean") {
                "ocean-formation.toml"
            } else {
                "paper-formation.toml"
            };
            let mut set = vec![format!("{key}=\"../{folder}/{file}\"")];
            // A sloping seabed is for `shoal tl` only (runs refuse it): read here flat at the
            // file's own depth, which its reader takes as no bathymetry.
            if let Some(ocean) = read(&path)
                .parse::<toml_edit::DocumentMut>()
                .unwrap()
                .get("ocean")
                && ocean.get("bathymetry").is_some()
            {
                let depth = ocean["depth_m"].as_float().unwrap();
                set.push(format!(
                    "channel.ocean.bathymetry=[[0.0, {depth}], [1.0, {depth}]]"
                ));
            }
            reads.extend(load(base, &set));
        }
    }
    let sweep =
        shoal::sweep::spec::key_reads(&scenarios.join("keys.toml"), SWEEP_SWITCH).expect("the sweep switch");
    reads.extend(sweep.into_iter().map(|r| (FileKind::Sweep, r)));
    for s in SWITCHES {
        let text: String = read(&scenarios.join(s.file))
            .lines()
            .filter(|l| !s.drop.iter().any(|d| l.starts_with(d)))
            .map(|l| format!("{l}\n"))
            .collect();
        let set: Vec<String> = s.set.iter().map(|s| s.to_string()).collect();
        reads.extend(load_text(s.file, text, &set));
    }
    reads
}

fn reference() -> Vec<keys::KeyDoc> {
    keys::collect(all_reads())
}

#[test]
fn keys_reference_is_current() {
    let path = repo().join("docs/keys.md");
    let text = read(&path);
    let header_end = text.find("\n## ").expect("docs/keys.md has its sections");
    let now = format!(
        "{}\n{}",
        &text[..header_end],
        keys::markdown(&reference()).trim_start()
    );
    crate::readme::bless_or_compare(&path, &text, &now);
}

#[test]
fn every_key_is_described_and_every_description_is_a_key() {
    let docs = reference();
    let missing: Vec<&str> = docs
        .iter()
        .filter(|d| d.about.is_empty())
        .map(|d| d.key.as_str())
        .collect();
    assert!(
        missing.is_empty(),
        "keys without a description in scenario::keys::ABOUT: {missing:?}"
    );
    let known: Vec<String> = docs
        .iter()
        .map(|d| {
            if d.files == ["sweep"] {
                format!("sweep:{}", d.key)
            } else {
                d.key.clone()
            }
        })
        .collect();
    let stale: Vec<&str> = keys::ABOUT
        .iter()
        .map(|(k, _)| *k)
        .filter(|k| !known.iter().any(|n| n == k))
        .collect();
    assert!(stale.is_empty(), "ABOUT describes keys nothing reads: {stale:?}");
}

/// A key the reader names literally but no bundled file or switch reaches would be missing
/// from the reference: every literal key in the scenario and sweep readers is in it.
#[test]
fn every_literal_key_in_the_readers_is_in_the_reference() {
    let docs = reference();
    let getters = [
        "f64",
        "u64",
        "count",
        "bool",
        "string",
        "choice",
        "point",
        "points",
        "boxes",
        "indices",
        "pairs",
        "array",
        "strings",
        "table_count",
    ];
    let mut missing = Vec::new();
    // The scenario's readers: one file per table in core/src/scenario/.
    let mut readers: Vec<(String, &str)> = std::fs::read_dir(repo().join("core/src/scenario"))
        .expect("core/src/scenario/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "rs"))
        .map(|p| {
            (
                format!("core/src/scenario/{}", p.file_name().unwrap().to_string_lossy()),
                "scenario",
            )
        })
        .collect();
    readers.sort();
    assert!(readers.len() >= 8, "readers not found: {readers:?}");
    readers.push(("core/src/sweep/spec.rs".to_string(), "sweep"));
    for (file, kind) in &readers {
        let (file, kind) = (file.as_str(), *kind);
        let text = read(&repo().join(file));
        for g in getters {
            let call = format!("cfg.{g}(");
            for (at, _) in text.match_indices(&call) {
                let Some(rest) = text[at + call.len()..].trim_start().strip_prefix('"') else {
                    continue;
                };
                let key = &rest[..rest.find('"').unwrap()];
                let found = docs
                    .iter()
                    .any(|d| d.key == key && (d.files == ["sweep"]) == (kind == "sweep"));
                if !found {
                    missing.push(format!("{file}: {key}"));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "read by the code, missing from docs/keys.md (add a switch to SWITCHES): {missing:?}"
    );
}
