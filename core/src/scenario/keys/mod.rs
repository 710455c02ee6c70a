//! The reference of every key a scenario, channel model, topology or sweep file accepts
//! (docs/keys.md, `shoal keys`). A key's type, default and allowed values are what its read
//! states ([`KeyRead`]), collected by loading the bundled files; what it does is [`ABOUT`].
//! `tests/it/keys.rs` writes docs/keys.md from them and fails when it is stale.

mod about;

use std::collections::BTreeMap;

use super::KeyRead;
pub use about::{ABOUT, NEEDS, needs, reference_name};

/// Which kind of file a read came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FileKind {
    Scenario,
    Sweep,
}

/// One key of the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyDoc {
    pub key: String,
    pub kind: String,
    pub unit: &'static str,
    /// `None`: required (where it is read at all).
    pub default: Option<String>,
    pub allowed: String,
    pub files: Vec<&'static str>,
    pub about: &'static str,
}

/// The unit a key's name ends in (the project's naming rule: `_s`, `_m`, `_mps`, …).
pub fn unit(key: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 16] = [
        ("_db_per_wavelength", "dB/λ"),
        ("_mps2", "m/s²"),
        ("_mps", "m/s"),
        ("_kg_m3", "kg/m³"),
        ("_khz", "kHz"),
        ("_hz", "Hz"),
        ("_db", "dB"),
        ("_rad", "rad"),
        ("_psu", "psu"),
        ("_memory_gb", "GiB"),
        ("_c", "°C"),
        ("_s", "s"),
        ("_m", "m"),
        ("_bps", "bit/s"),
        ("_w", "W"),
        ("_force_n", "N"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| key.ends_with(s))
        .map_or("", |(_, u)| u)
}

/// Every key with the reads that asked for it, merged: kinds joined by "or", and a default
/// or allowed set that differs between reads given as "depends".
pub fn collect(reads: impl IntoIterator<Item = (FileKind, KeyRead)>) -> Vec<KeyDoc> {
    let mut by_key: BTreeMap<(FileKind, String), Vec<KeyRead>> = BTreeMap::new();
    for (file, r) in reads {
        by_key.entry((file, r.key.clone())).or_default().push(r);
    }
    by_key
        .into_iter()
        .map(|((file, key), reads)| {
            let mut kinds: Vec<&str> = reads.iter().map(|r| r.kind).collect();
            kinds.sort();
            kinds.dedup();
            let one = |f: fn(&KeyRead) -> Option<String>| {
                let first = f(&reads[0]);
                if reads.iter().all(|r| f(r) == first) {
                    first
                } else {
                    Some("depends".to_string())
                }
            };
            let files = match file {
                FileKind::Sweep => vec!["sweep"],
                FileKind::Scenario if key.starts_with("channel.") && key != "channel.file" => {
                    vec!["scenario", "channel model"]
                }
                FileKind::Scenario if key.starts_with("topology.") && key != "topology.file" => {
                    vec!["scenario", "topology"]
                }
                FileKind::Scenario => vec!["scenario"],
            };
            let lookup = if file == FileKind::Sweep {
                format!("sweep:{key}")
            } else {
                key.clone()
            };
            let about = about(&lookup).unwrap_or("");
            // A default that derives from other keys is stated in words in `about`.
            let default = if about.contains("(default: ") {
                Some("depends".to_string())
            } else {
                one(|r| r.default.clone())
            };
            KeyDoc {
                unit: unit(&key),
                kind: kinds.join(" or "),
                default,
                allowed: one(|r| Some(r.allowed.clone())).unwrap_or_default(),
                files,
                about,
                key,
            }
        })
        .collect()
}

/// What `key` does (sweep keys are looked up as `sweep:KEY`).
pub fn about(key: &str) -> Option<&'static str> {
    ABOUT.iter().find(|(k, _)| *k == key).map(|(_, a)| *a)
}

/// The heading a key is listed under: top-level keys first, then each table (an array of
/// tables with its entries' keys), then the sweep file's keys.
fn section(d: &KeyDoc) -> (u8, String) {
    if d.files == ["sweep"] {
        return (2, "Sweep files".into());
    }
    match d.key.split_once(['.', '[']) {
        Some((table, _)) if d.key.contains("[]") => (1, format!("`[[{table}]]`")),
        Some((table, _)) => (1, format!("`[{table}]`")),
        None if d.kind == "[[table]]" => (1, format!("`[[{}]]`", d.key)),
        None => (0, "Top level".into()),
    }
}

/// The reference as Markdown, one line per key under a heading per table: what docs/keys.md
/// holds below its header and what `shoal keys` prints.
pub fn markdown(docs: &[KeyDoc]) -> String {
    let mut sorted: Vec<&KeyDoc> = docs.iter().collect();
    sorted.sort_by_key(|d| (section(d), d.key.clone()));
    let mut out = String::new();
    let mut current = None;
    for d in sorted {
        let here = section(d);
        if current.as_ref() != Some(&here) {
            out.push_str(&format!("\n## {}\n\n", here.1));
            current = Some(here);
        }
        out.push_str(&line(d));
        out.push('\n');
    }
    out
}

fn line(d: &KeyDoc) -> String {
    let mut facts = vec![d.kind.clone()];
    if !d.unit.is_empty() {
        facts.push(d.unit.to_string());
    }
    facts.push(match d.default.as_deref() {
        None => "required".to_string(),
        Some(UNSET) => "optional".to_string(),
        Some("depends") => "default: see text".to_string(),
        Some(v) => format!("default `{v}`"),
    });
    match d.allowed.as_str() {
        "" => {}
        "depends" => facts.push("allowed: see text".into()),
        a => facts.push(a.to_string()),
    }
    facts.push(format!("in: {}", d.files.join(", ")));
    format!("- `{}` ({}): {}", d.key, facts.join("; "), d.about)
}

/// The default of a key that may be left out and has no default value.
pub const UNSET: &str = "unset";

#[cfg(test)]
mod tests {
    use super::unit;

    #[test]
    fn a_unit_comes_from_the_name_s_suffix() {
        let cases = [
            ("duration_s", "s"),
            ("channel.range_m", "m"),
            ("leader_accel_max_mps2", "m/s²"),
            ("leader.speed_mps", "m/s"),
            ("channel.frequency_khz", "kHz"),
            ("channel.p_gb", ""),
            ("limits.max_memory_gb", "GiB"),
            ("vehicle.max_force_n", "N"),
            ("r_radps", ""),
            ("pdr", ""),
        ];
        for (key, want) in cases {
            assert_eq!(unit(key), want, "{key}");
        }
    }
}
