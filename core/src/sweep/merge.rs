//! `shoal merge`: the shards of one sweep joined into one folder, checked against the
//! sweep's plan.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{RunSpec, SweepError, expand, header, load, out_err, read_rows, verify_row, write_sorted};
use crate::output::write_atomic;

/// What [`merge`] joined: the runs found, the runs the sweep plans, and the planned runs no
/// directory holds (a shard not given, a run not finished, a torn row).
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    pub runs: usize,
    pub planned: usize,
    pub missing: Vec<String>,
}

/// Joins the `runs.csv` of several shard directories of one sweep into `out`, checked
/// against the sweep's plan (its file, from the manifests, with the same fingerprint): refuses
/// directories of different sweeps (fingerprint or header), of different shard counts or the
/// same shard twice, and run ids found twice; drops rows the plan would not write (torn,
/// another width, another seed), naming each on stderr. The manifest's `runs_planned` is the
/// plan's, `runs_missing` names the planned runs not found and `complete` says whether none is.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged, SweepError> {
    let mut rows = BTreeMap::new();
    let mut first: Option<serde_json::Value> = None;
    // (shard index, count) of each directory: a whole sweep is shard 0 of 1.
    let mut shards: Vec<(u64, u64, &PathBuf)> = Vec::new();
    for dir in dirs {
        let mpath = dir.join("manifest.json");
        let m: serde_json::Value = crate::output::read_output(&mpath)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .ok_or_else(|| out_err(&mpath, "missing or unreadable sweep manifest"))?;
        if let Some(first) = &first
            && first["fingerprint"] != m["fingerprint"]
        {
            return Err(out_err(dir, "belongs to a different sweep (fingerprint differs)"));
        }
        let shard = &m["shard"];
        let (index, count) = (
            shard["index"].as_u64().unwrap_or(0),
            shard["count"].as_u64().unwrap_or(1),
        );
        if let Some((i, n, other)) = shards.iter().find(|(i, n, _)| *n != count || *i == index) {
            let what = if *n != count {
                "a shard of another count"
            } else {
                "the same shard"
            };
            return Err(out_err(
                dir,
                format!(
                    "is shard {index}/{count} and {} is shard {i}/{n}: {what} (merge the shards of one `--shard I/N` split)",
                    other.display()
                ),
            ));
        }
        shards.push((index, count, dir));
        first.get_or_insert(m);
    }
    let first = first.ok_or_else(|| out_err(out, "nothing to merge"))?;
    let sweep_file = first["sweep_file"].as_str().unwrap_or_default();
    let spec = load(Path::new(sweep_file)).map_err(|e| {
        out_err(
            &dirs[0],
            format!(
                "cannot check the shards against their sweep's plan: its file `{sweep_file}` is refused: {e}"
            ),
        )
    })?;
    if Some(spec.fingerprint.as_str()) != first["fingerprint"].as_str() {
        return Err(out_err(
            &dirs[0],
            format!(
                "cannot check the shards against their sweep's plan: `{sweep_file}` (or its scenario) changed since the shards ran (fingerprint differs)"
            ),
        ));
    }
    let plan = expand(&spec);
    let by_id: BTreeMap<&str, &RunSpec> = plan.iter().map(|r| (r.run_id.as_str(), r)).collect();
    // Every shard's runs.csv has the plan's header (read_rows refuses another, naming its column).
    let header = header(&spec);
    for dir in dirs {
        let rpath = dir.join("runs.csv");
        for (id, line) in read_rows(&rpath, &header, |f| verify_row(&header, &by_id, f))? {
            if rows.insert(id.clone(), line).is_some() {
                return Err(out_err(&rpath, format!("run {id} is in more than one directory")));
            }
        }
    }
    let missing: Vec<String> = plan
        .iter()
        .filter(|r| !rows.contains_key(&r.run_id))
        .map(|r| r.run_id.clone())
        .collect();
    std::fs::create_dir_all(out)?;
    write_sorted(&out.join("runs.csv"), &header, &rows)?;
    let mut m = first;
    m["shard"] = serde_json::Value::Null;
    m["merged_from"] = serde_json::json!(dirs.iter().map(|d| d.display().to_string()).collect::<Vec<_>>());
    m["runs_planned"] = serde_json::json!(plan.len());
    m["runs_done"] = serde_json::json!(rows.len());
    m["runs_missing"] = serde_json::json!(missing);
    m["complete"] = serde_json::json!(missing.is_empty());
    write_atomic(
        out.join("manifest.json"),
        &(serde_json::to_string_pretty(&m).expect("json") + "\n"),
    )?;
    Ok(Merged {
        runs: rows.len(),
        planned: plan.len(),
        missing,
    })
}
