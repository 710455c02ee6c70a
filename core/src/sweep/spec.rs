//! Sweep files (ARCHITECTURE.md §8–9): a base scenario, axes over any scenario key, replications and a
//! master seed, expanded into runs whose ids and seeds depend only on their parameter values.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};
use toml_edit::Value;

use crate::scenario::{Config, ConfigError, ErrorKind, Range, SourceFile};
use crate::seed;

/// One axis: one key, or several keys stepping together, and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub keys: Vec<String>,
    /// Each entry gives one TOML value per key (as text, ready for `--set`).
    pub values: Vec<Vec<String>>,
}

/// A validated sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub path: PathBuf,
    pub name: String,
    pub scenario: PathBuf,
    pub replications: u64,
    pub master_seed: u64,
    /// Replication k of every point runs with the same seed (common random numbers), so that
    /// two settings are compared run by run, on the same draws.
    pub paired: bool,
    pub axes: Vec<Axis>,
    /// Overrides applied to every run before the swept values (`set = ["duration_s=60"]`).
    pub set: Vec<String>,
    /// Per-run files to keep under `runs/<run_id>/` (none by default).
    pub keep: Vec<String>,
    /// Wall-clock limit per run, s (0: none).
    pub time_limit_s: f64,
    /// SHA-256 of the sweep file and the base scenario's text: shards of one sweep agree.
    pub fingerprint: String,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// Position in the expanded sweep (for sharding only; never for seeds).
    pub index: usize,
    pub run_id: String,
    pub point_id: String,
    pub rep: u64,
    pub seed: u64,
    /// (key, TOML value) for every swept key.
    pub params: Vec<(String, String)>,
}

impl RunSpec {
    /// The `--set` overrides that make this run from the base scenario: the sweep's fixed
    /// ones, then the swept values, then the seed.
    pub fn overrides(&self, fixed: &[String]) -> Vec<String> {
        let mut o = fixed.to_vec();
        o.extend(self.params.iter().map(|(k, v)| format!("{k}={v}")));
        o.push(format!("seed={}", self.seed));
        o
    }
}

pub const KEEPABLE: [&str; 5] = [
    "summary.csv",
    "timeseries.csv",
    "topology.csv",
    "links.csv",
    "manifest.json",
];

/// Reads and validates a sweep file.
pub fn load(path: &Path) -> Result<SweepSpec, ConfigError> {
    load_text(path, &crate::scenario::read_text(path)?)
}

/// Validates the text of a sweep file at `path` (its base scenario is read from disk,
/// relative to it).
pub fn load_text(path: &Path, sweep_text: &str) -> Result<SweepSpec, ConfigError> {
    let src = SourceFile::parse(path, sweep_text.to_string())?;
    read(&mut Config::new(src, &[])?, path, sweep_text)
}

/// The reads that loading the sweep file `text` at `path` makes (for the key reference).
pub fn key_reads(path: &Path, text: &str) -> Result<Vec<crate::scenario::KeyRead>, ConfigError> {
    let mut cfg = Config::new(SourceFile::parse(path, text.to_string())?, &[])?;
    cfg.record_reads();
    read(&mut cfg, path, text)?;
    Ok(cfg.reads().to_vec())
}

fn read(cfg: &mut Config, path: &Path, sweep_text: &str) -> Result<SweepSpec, ConfigError> {
    let name = cfg.folder_name("name")?;
    let scenario = cfg.string("scenario", None)?;
    let scenario = cfg.relative_path(&scenario);
    let replications = cfg.count("replications", Some(1), 1, 1_000_000)?;
    let master_seed = cfg.u64("master_seed", Some(1), u64::MAX)?;
    let paired = cfg.bool("paired", false)?;
    let set = cfg.strings("set")?;
    let keep = cfg.strings("keep")?;
    if let Some(bad) = keep.iter().find(|k| !KEEPABLE.contains(&k.as_str())) {
        return Err(cfg.error(
            "keep",
            ErrorKind::NotAllowed {
                key: "keep".into(),
                value: bad.clone(),
                allowed: KEEPABLE.iter().map(|k| k.to_string()).collect(),
            },
        ));
    }
    let time_limit_s = cfg.f64("time_limit_s", Some(0.0), Range::closed(0.0, 1e7))?;
    let mut axes = Vec::new();
    for i in 0..cfg.table_count("axes")? {
        axes.push(read_axis(cfg, i)?);
    }
    let mut seen = std::collections::BTreeSet::new();
    for key in axes.iter().flat_map(|a| &a.keys) {
        if !seen.insert(key.clone()) {
            let what = format!("key `{key}` is swept by two axes");
            return Err(cfg.error(
                "axes",
                ErrorKind::Duplicate {
                    key: key.clone(),
                    what,
                },
            ));
        }
    }
    cfg.finish()?;
    let base_text = crate::scenario::read_text(&scenario)
        .map_err(|e| cfg.error("scenario", refused("the sweep's scenario", e)))?;
    let fingerprint = seed::hex(&Sha256::digest(
        format!("{sweep_text}\u{0}{base_text}").as_bytes(),
    ));
    let spec = SweepSpec {
        path: path.to_path_buf(),
        name,
        scenario,
        replications,
        master_seed,
        paired,
        axes,
        set,
        keep,
        time_limit_s,
        fingerprint,
    };
    let runs = spec.run_count();
    if runs > MAX_RUNS {
        let value = format!("{runs} runs (the product of its axes' lengths and replications)");
        let kind = ErrorKind::out_of_range("axes", value, format!("at most {MAX_RUNS} runs"));
        return Err(cfg.error("axes", kind));
    }
    check_against_scenario(cfg, &spec)?;
    Ok(spec)
}

/// What every run would be refused for is refused at load, at the sweep file's line: the
/// base scenario itself (not a scenario, unreadable, a key it does not know), a `set` entry
/// (no `=`, an unknown key, a value it refuses: every run has it), and an axis key the
/// scenario does not know for any of the axis' values (each tried with the other axes at
/// their first value). A value that only some points refuse stays those points' `invalid`.
fn check_against_scenario(cfg: &mut Config, spec: &SweepSpec) -> Result<(), ConfigError> {
    use crate::error::Location;
    let set_index = |e: &ConfigError| match e.location() {
        Location::Override { expr } => spec.set.iter().position(|s| s == expr),
        _ => None,
    };
    let firsts: Vec<String> = (spec.axes.iter())
        .flat_map(|a| a.keys.iter().zip(&a.values[0]).map(|(k, v)| format!("{k}={v}")))
        .collect();
    let load = |extra: &[String]| {
        let overrides: Vec<String> = spec.set.iter().chain(extra).cloned().collect();
        crate::scenario::load(&spec.scenario, &overrides)
    };
    let in_scenario = |e: &ConfigError| match e.location() {
        Location::At { file, .. } | Location::File { file } => *file == spec.scenario.display().to_string(),
        Location::Override { .. } => false,
    };
    let whole_file = |e: &ConfigError| {
        in_scenario(e)
            && matches!(
                e.kind(),
                ErrorKind::UnknownKey { .. }
                    | ErrorKind::InvalidToml { .. }
                    | ErrorKind::Unreadable { .. }
                    | ErrorKind::Missing { .. }
            )
    };
    if let Err(e) = load(&[]) {
        if set_index(&e).is_some() {
            return Err(cfg.error("set", refused("a `set` entry", e)));
        }
        // Refused with the axes' first values too: no point of the sweep could repair it.
        if whole_file(&e) && load(&firsts).err().is_some_and(|e| whole_file(&e)) {
            return Err(cfg.error("scenario", refused("the sweep's scenario", e)));
        }
    }
    for (i, axis) in spec.axes.iter().enumerate() {
        for (j, key) in axis.keys.iter().enumerate() {
            let unknown_every_time = axis.values.iter().take(16).all(|row| {
                let mut extra = firsts.clone();
                extra.push(format!("{key}={}", row[j]));
                matches!(load(&extra), Err(e) if matches!(e.kind(), ErrorKind::UnknownKey { key: k, .. } if k == key))
            });
            if unknown_every_time {
                let at = if axis.keys.len() == 1 && cfg.has(&format!("axes.{i}.key")) {
                    format!("axes.{i}.key")
                } else {
                    format!("axes.{i}.keys")
                };
                let hint = match load(&[format!("{key}={}", axis.values[0][j])]) {
                    Err(e) => match e.kind() {
                        ErrorKind::UnknownKey { hint, .. } => hint.clone(),
                        _ => String::new(),
                    },
                    Ok(_) => String::new(),
                };
                return Err(cfg.error(
                    &at,
                    ErrorKind::NotInScenario {
                        key: key.clone(),
                        hint,
                    },
                ));
            }
        }
    }
    Ok(())
}

fn read_axis(cfg: &mut Config, i: usize) -> Result<Axis, ConfigError> {
    let at = |k: &str| format!("axes.{i}.{k}");
    let keys = if cfg.has(&at("keys")) {
        cfg.strings(&at("keys"))?
    } else {
        vec![cfg.string(&at("key"), None)?]
    };
    if keys.is_empty() {
        return Err(none(cfg, &at("keys"), "keys"));
    }
    let values: Vec<Vec<String>> = if cfg.has(&at("values")) {
        let raw = cfg.array(&at("values"))?.unwrap_or_default();
        let mut out = Vec::new();
        for v in raw {
            let row = match (&v, keys.len()) {
                (_, 1) => vec![text(&v)],
                (Value::Array(a), n) if a.len() == n => a.iter().map(text).collect(),
                _ => {
                    let n = keys.len();
                    let expected = format!("a list of values, each a list of {n} values (one per key)");
                    return Err(cfg.error(&at("values"), ErrorKind::shape(&at("values"), expected)));
                }
            };
            out.push(row);
        }
        out
    } else {
        // A numeric range: start, start + step, ... up to stop (inclusive, within 1e−9 step).
        let start = cfg.f64(&at("start"), None, Range::ANY)?;
        let stop = cfg.f64(&at("stop"), None, Range::ANY)?;
        let step = cfg.f64(&at("step"), None, Range::positive(1e12))?;
        if keys.len() != 1 || stop < start {
            let kind = ErrorKind::conflict(
                &at("start"),
                &at("stop"),
                "a range axis has one key and start ≤ stop",
            );
            return Err(cfg.error(&at("start"), kind));
        }
        let n = ((stop - start) / step + 1e-9).floor() as u64 + 1;
        if n > 100_000 {
            let kind =
                ErrorKind::out_of_range(at("step"), format!("{step}, {n} values"), "at most 100000 values");
            return Err(cfg.error(&at("step"), kind));
        }
        (0..n)
            .map(|j| vec![number_text(start + j as f64 * step)])
            .collect()
    };
    if values.is_empty() {
        return Err(none(cfg, &at("values"), "values"));
    }
    // Two equal values would be one point under one id: refused, naming both (a range's
    // values are written to 1e-9, so a finer step collides here too).
    let mut first = std::collections::HashMap::new();
    for (j, row) in values.iter().enumerate() {
        if let Some(prev) = first.insert(row, j) {
            let what = if cfg.has(&at("values")) { "values" } else { "step" };
            let same = format!(
                "axis {}: value {} ({}) and value {} are the same point; each value may appear once",
                i + 1,
                prev + 1,
                row.join(", "),
                j + 1
            );
            return Err(cfg.error(
                &at(what),
                ErrorKind::Duplicate {
                    key: at(what),
                    what: same,
                },
            ));
        }
    }
    Ok(Axis { keys, values })
}

/// An axis with no `items` at `key`.
fn none(cfg: &Config, key: &str, items: &'static str) -> ConfigError {
    let kind = ErrorKind::TooFew {
        key: key.into(),
        items,
        min: 1,
        found: 0,
    };
    cfg.error(key, kind)
}

fn refused(what: &str, e: ConfigError) -> ErrorKind {
    ErrorKind::Refused {
        what: what.into(),
        source: Box::new(e),
    }
}

/// A TOML value as text for `--set` (strings quoted, no decoration).
fn text(v: &Value) -> String {
    let mut v = v.clone();
    v.decor_mut().clear();
    v.to_string()
}

/// A float written so that 0.1 + 0.2 reads 0.3 and integers keep a decimal point.
fn number_text(x: f64) -> String {
    let r = (x * 1e9).round() / 1e9;
    let s = r.to_string();
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// The value as it goes into a CSV column: strings unquoted.
pub fn display_value(toml_text: &str) -> String {
    match toml_text.parse::<Value>() {
        Ok(Value::String(s)) => s.value().clone(),
        _ => toml_text.to_string(),
    }
}

/// The most runs a sweep may plan (the product of its axes' lengths and its replications),
/// counted before any run is made.
pub const MAX_RUNS: u128 = 1_000_000;

impl SweepSpec {
    /// How many runs the sweep plans: the product of its axes' lengths times replications,
    /// in u128 so that no grid overflows it.
    pub fn run_count(&self) -> u128 {
        self.axes.iter().fold(self.replications as u128, |n, a| {
            n.saturating_mul(a.values.len() as u128)
        })
    }

    /// The run at position `index` (below [`SweepSpec::run_count`]): the points are the
    /// Cartesian product of the axes, the last axis fastest, each repeated `replications`
    /// times.
    pub fn run(&self, index: usize) -> RunSpec {
        let rep = index as u64 % self.replications;
        let mut point = index as u64 / self.replications;
        let mut rows = Vec::with_capacity(self.axes.len());
        for axis in self.axes.iter().rev() {
            let n = axis.values.len() as u64;
            rows.push(&axis.values[(point % n) as usize]);
            point /= n;
        }
        rows.reverse();
        let params: Vec<(String, String)> = (self.axes.iter().zip(rows))
            .flat_map(|(axis, row)| axis.keys.iter().cloned().zip(row.iter().cloned()))
            .collect();
        let mut canon: Vec<String> = params.iter().map(|(k, v)| format!("{k}={v}")).collect();
        canon.sort();
        let canon = canon.join("\n");
        let point_id = seed::point_id(&canon);
        RunSpec {
            index,
            run_id: format!("{point_id}-{rep:04}"),
            seed: seed::run_seed(self.master_seed, if self.paired { "" } else { &canon }, rep),
            point_id,
            rep,
            params,
        }
    }

    /// Every run, in order, made one at a time (`--list` streams them).
    pub fn runs(&self) -> impl Iterator<Item = RunSpec> + '_ {
        (0..self.run_count() as usize).map(|i| self.run(i))
    }
}

/// Expands the sweep into runs: the Cartesian product of the axes, times replications.
/// A point's id hashes its (key, value) pairs; a run's seed hashes the master seed, those
/// pairs (none in a `paired` sweep) and the replication; neither depends on the run's position.
pub fn expand(spec: &SweepSpec) -> Vec<RunSpec> {
    spec.runs().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(axes: Vec<Axis>) -> SweepSpec {
        SweepSpec {
            path: "s.toml".into(),
            name: "t".into(),
            scenario: "x.toml".into(),
            replications: 2,
            master_seed: 9,
            paired: false,
            axes,
            set: vec![],
            keep: vec![],
            time_limit_s: 0.0,
            fingerprint: String::new(),
        }
    }

    fn axis(key: &str, values: &[&str]) -> Axis {
        Axis {
            keys: vec![key.into()],
            values: values.iter().map(|v| vec![v.to_string()]).collect(),
        }
    }

    #[test]
    fn a_paired_sweep_gives_every_point_the_same_seeds() {
        let mut s = spec(vec![axis("channel.p", &["0.1", "0.2"])]);
        let seeds = |s: &SweepSpec| s.runs().map(|r| (r.rep, r.seed)).collect::<Vec<_>>();
        let unpaired = seeds(&s);
        assert_ne!(unpaired[0].1, unpaired[2].1, "rep 0 of two points");
        s.paired = true;
        let paired = seeds(&s);
        assert_eq!(paired[0], paired[2]);
        assert_eq!(paired[1], paired[3]);
        assert_ne!(paired[0].1, paired[1].1, "two replications");
    }

    #[test]
    fn adding_an_axis_value_keeps_existing_ids_and_seeds() {
        let a = expand(&spec(vec![
            axis("channel.p", &["0.1", "0.2"]),
            axis("topology.policy", &["\"knn\""]),
        ]));
        let b = expand(&spec(vec![
            axis("channel.p", &["0.0", "0.1", "0.2"]),
            axis("topology.policy", &["\"knn\""]),
        ]));
        assert_eq!((a.len(), b.len()), (4, 6));
        for r in &a {
            let same = b.iter().find(|s| s.run_id == r.run_id).expect("still there");
            assert_eq!((same.seed, &same.params), (r.seed, &r.params));
        }
        let mut ids: Vec<_> = b.iter().map(|r| &r.run_id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 6, "ids are unique");
    }

    #[test]
    fn ranges_step_exactly() {
        assert_eq!(number_text(0.1 + 0.2), "0.3");
        assert_eq!(number_text(3.0), "3.0");
        assert_eq!(display_value("\"knn\""), "knn");
        assert_eq!(display_value("0.3"), "0.3");
    }
}
