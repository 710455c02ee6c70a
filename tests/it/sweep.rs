//! Sweeps that researchers can trust: parallel, sharded, resumed and extended sweeps give
//! the same rows as one plain run of the sweep.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{read, repo, tempdir};

fn shoal(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args(args)
        .current_dir(repo())
        .output()
        .expect("shoal runs");
    assert!(
        out.status.success(),
        "shoal {args:?}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A sweep file over the lossy formation, shortened to 40 s per run.
fn sweep_file(dir: &Path, p_values: &str, reps: u32) -> PathBuf {
    let base = repo().join("scenarios/policy-lossy.toml");
    let text = format!(
        r#"name = "t"
scenario = "{}"
replications = {reps}
master_seed = 7
set = ["duration_s=40", "output.sample_period_s=2"]
[[axes]]
key = "channel.p"
values = {p_values}
[[axes]]
key = "topology.policy"
values = ["fixed", "knn"]
"#,
        base.display()
    );
    let path = dir.join("sweep.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(file: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    shoal(&args);
}

/// Starts `shoal sweep FILE --out OUT --jobs 1` and returns, with the sweep still running,
/// once its runs.csv has more than `rows` lines (or after about four seconds).
fn spawn_until_rows(file: &Path, out: &Path, rows: usize) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--jobs",
            "1",
            "--quiet",
        ])
        .current_dir(repo())
        .spawn()
        .unwrap();
    let runs = out.join("runs.csv");
    for _ in 0..2000 {
        if std::fs::read_to_string(&runs)
            .map(|t| t.lines().count() > rows)
            .unwrap_or(false)
        {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child
}

fn rows(path: &Path) -> Vec<String> {
    read(path).lines().map(str::to_string).collect()
}

#[test]
fn jobs_1_and_jobs_2_give_byte_identical_runs_csv() {
    let dir = tempdir("sweep-jobs");
    let file = sweep_file(&dir, "[0.0, 0.3]", 3);
    sweep(&file, &dir.join("j1"), &["--jobs", "1"]);
    sweep(&file, &dir.join("j2"), &["--jobs", "2"]);
    let a = read(&dir.join("j1/runs.csv"));
    assert_eq!(a, read(&dir.join("j2/runs.csv")));
    assert_eq!(a.lines().count(), 1 + 12);
    let header = a.lines().next().unwrap();
    assert!(header.starts_with("run_id,point_id,rep,seed,channel.p,topology.policy,status,error,"));
    let manifest: serde_json::Value = serde_json::from_str(&read(&dir.join("j1/manifest.json"))).unwrap();
    assert_eq!(manifest["complete"], true);
    assert_eq!(manifest["runs_done"], 12);
}

#[test]
fn three_shards_merged_equal_the_unsharded_sweep() {
    let dir = tempdir("sweep-shards");
    let file = sweep_file(&dir, "[0.0, 0.3]", 3);
    sweep(&file, &dir.join("all"), &[]);
    let mut shard_dirs = Vec::new();
    for i in 0..3 {
        let d = dir.join(format!("s{i}"));
        sweep(&file, &d, &["--shard", &format!("{i}/3")]);
        assert_eq!(rows(&d.join("runs.csv")).len(), 1 + 4);
        shard_dirs.push(d.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged");
    let mut args = vec!["merge"];
    args.extend(shard_dirs.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    shoal(&args);
    assert_eq!(read(&merged.join("runs.csv")), read(&dir.join("all/runs.csv")));
    // A shard twice is a duplicate; a shard of another sweep is a mismatch.
    let dup = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args([
            "merge",
            &shard_dirs[0],
            &shard_dirs[0],
            "--out",
            dir.join("dup").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(dup.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&dup.stderr).contains("the same shard"));
    let other_dir = tempdir("sweep-shards-other");
    let other = sweep_file(&other_dir, "[0.5]", 1);
    sweep(&other, &other_dir.join("o"), &[]);
    let bad = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args([
            "merge",
            &shard_dirs[0],
            other_dir.join("o").to_str().unwrap(),
            "--out",
            dir.join("bad").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("different sweep"));
}

#[test]
fn a_sweep_killed_part_way_resumes_to_exactly_one_row_per_run() {
    let dir = tempdir("sweep-kill");
    let file = sweep_file(&dir, "[0.0, 0.1, 0.2, 0.3, 0.4]", 6);
    sweep(&file, &dir.join("clean"), &["--jobs", "1"]);
    let out = dir.join("killed");
    // Kill it once some rows are written (or give up waiting and kill it anyway).
    let mut child = spawn_until_rows(&file, &out, 5);
    let runs = out.join("runs.csv");
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let partial = std::fs::read_to_string(&runs).unwrap_or_default().lines().count();
    assert!(
        partial < 61,
        "the kill came after the sweep finished; nothing was tested"
    );
    // Make it worse: a duplicated row and a torn last line, as an unlucky kill could leave.
    let text = read(&runs);
    let dup = text.lines().nth(1).unwrap_or("").to_string();
    std::fs::write(&runs, format!("{text}{dup}\n{}", &dup[..dup.len() / 2])).unwrap();
    sweep(&file, &out, &["--resume", "--jobs", "2"]);
    let resumed = read(&runs);
    assert_eq!(
        resumed,
        read(&dir.join("clean/runs.csv")),
        "resumed after {partial} lines"
    );
    assert_eq!(resumed.lines().count(), 1 + 60);
    // Resuming a complete sweep runs nothing and changes nothing.
    let again = shoal(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
        "--quiet",
    ]);
    assert!(String::from_utf8_lossy(&again.stdout).contains("60 already done, 0 run"));
    assert_eq!(read(&runs), resumed);
}

#[test]
fn adding_an_axis_value_leaves_earlier_runs_unchanged() {
    let dir = tempdir("sweep-extend");
    sweep(&sweep_file(&dir, "[0.1, 0.3]", 2), &dir.join("a"), &[]);
    let dir2 = tempdir("sweep-extend-2");
    sweep(
        &sweep_file(&dir2, "[0.0, 0.1, 0.2, 0.3]", 2),
        &dir2.join("b"),
        &[],
    );
    let a = rows(&dir.join("a/runs.csv"));
    let b = rows(&dir2.join("b/runs.csv"));
    assert_eq!((a.len(), b.len()), (1 + 8, 1 + 16));
    for line in &a[1..] {
        assert!(b.contains(line), "row changed when the axis grew: {line}");
    }
}

#[test]
fn a_failing_run_is_recorded_and_the_rest_complete() {
    let dir = tempdir("sweep-fail");
    let base = repo().join("scenarios/paper-formation.toml");
    let file = dir.join("fail.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"fail\"\nscenario = \"{}\"\nset = [\"duration_s=20\"]\n[[axes]]\nkey = \"controller.kp\"\nvalues = [0.3, -1.0, 0.5]\n",
            base.display()
        ),
    )
    .unwrap();
    // The sweep completes the other runs and says, by exit code 1, that one was not ok.
    let out = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--out",
            dir.join("o").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .expect("shoal runs");
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("1 runs not ok"));
    let text = read(&dir.join("o/runs.csv"));
    let statuses: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap())
        .collect();
    assert_eq!(statuses.iter().filter(|s| **s == "ok").count(), 2, "{text}");
    assert_eq!(statuses.iter().filter(|s| **s == "invalid").count(), 1, "{text}");
    assert!(text.contains("`controller.kp` = -1 is out of range"));
    // One run alone from the sweep reproduces its row's metrics.
    let id = text
        .lines()
        .skip(1)
        .find(|l| l.contains(",ok,"))
        .unwrap()
        .split(',')
        .next()
        .unwrap();
    // The run alone, into `name`, with `extra` arguments.
    let alone = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let o = out.to_str().unwrap();
        shoal(
            &[
                &["run", "--sweep", file.to_str().unwrap(), "--only", id, "--out", o][..],
                extra,
            ]
            .concat(),
        );
        out
    };
    let one = alone("one", &[]);
    let summary = read(&one.join("summary.csv"));
    let row = text.lines().find(|l| l.starts_with(id)).unwrap();
    let events = summary.lines().nth(1).unwrap().split(',').nth(4).unwrap();
    assert!(
        row.contains(&format!(",{events},")),
        "same events: {row} vs {summary}"
    );
    // `--set` comes after the sweep's own overrides: an output switch adds its file and
    // changes nothing else.
    let again = alone("again", &["--set", "output.receptions=true"]);
    assert!(again.join("receptions.csv").exists(), "--set is applied");
    assert_eq!(read(&again.join("summary.csv")), summary);
}

#[test]
fn an_interrupted_sweep_exits_130_and_resumes() {
    let dir = tempdir("sweep-int");
    let file = sweep_file(&dir, "[0.0, 0.1, 0.2, 0.3, 0.4]", 20);
    let out = dir.join("o");
    let mut child = spawn_until_rows(&file, &out, 3);
    let runs = out.join("runs.csv");
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let code = child.wait().unwrap().code();
    let done = read(&runs).lines().count() - 1;
    assert!(
        done < 200,
        "the signal came after the sweep finished; nothing was tested"
    );
    assert_eq!(code, Some(130));
    sweep(&file, &out, &["--jobs", "1", "--resume"]);
    assert_eq!(read(&runs).lines().count(), 1 + 200);
}

#[test]
fn plain_threads_write_the_runs_csv_that_the_tokio_runner_writes() {
    // The Python package's workers (the core's `sweep::Threads`) against the command line's.
    let dir = tempdir("sweep-threads");
    let file = sweep_file(&dir, "[0.0, 0.3]", 2);
    sweep(&file, &dir.join("tokio"), &["--jobs", "2"]);
    let spec = shoal::sweep::load(&file).unwrap();
    let opts = shoal::sweep::Options {
        out: dir.join("threads"),
        jobs: 2,
        shard: None,
        resume: false,
    };
    let r = shoal::sweep::run(&spec, &opts, &shoal::sweep::Threads::default()).unwrap();
    assert_eq!((r.planned, r.ran, r.failed, r.interrupted), (8, 8, 0, false));
    assert_eq!(
        read(&dir.join("tokio/runs.csv")),
        read(&dir.join("threads/runs.csv"))
    );
}

#[test]
fn runs_over_the_time_limit_are_recorded_as_timed_out_and_stopped_workers_start_none() {
    let dir = tempdir("sweep-limit");
    let mut spec = shoal::sweep::load(&sweep_file(&dir, "[0.0]", 2)).unwrap();
    spec.time_limit_s = 1e-6;
    spec.set.push("duration_s=600".into()); // past the first look at the watch (4,096 events)
    let opts = |out: &str| shoal::sweep::Options {
        out: dir.join(out),
        jobs: 2,
        shard: None,
        resume: false,
    };
    let r = shoal::sweep::run(&spec, &opts("limited"), &shoal::sweep::Threads::default()).unwrap();
    assert_eq!((r.ran, r.failed), (4, 4));
    let lines = rows(&dir.join("limited/runs.csv"));
    let status = lines[0].split(',').position(|c| c == "status").unwrap();
    for line in &lines[1..] {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields[status], "timed_out", "{line}");
        assert!(fields[status + 1].ends_with("time limit exceeded"), "{line}");
    }
    let stopped = shoal::sweep::Threads {
        stop: std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true)),
    };
    let r = shoal::sweep::run(&spec, &opts("stopped"), &stopped).unwrap();
    assert_eq!((r.planned, r.ran, r.interrupted), (4, 0, true));
    assert_eq!(rows(&dir.join("stopped/runs.csv")).len(), 1);
}

/// Every bundled sweep draws its own seeds (issue 53): a paired sweep's seed is a hash of
/// (master seed, replication), so two sweeps with one master seed run on one seed list, and
/// their tables would not be independent evidence.
#[test]
fn no_two_bundled_sweeps_share_a_master_seed() {
    let mut seen: std::collections::BTreeMap<String, String> = Default::default();
    for entry in std::fs::read_dir(repo().join("scenarios")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = read(&path);
        if !text.contains("[[axes]]") {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let seed = text
            .lines()
            .find_map(|l| l.strip_prefix("master_seed"))
            .map(|l| {
                l.trim_start_matches([' ', '='])
                    .split_whitespace()
                    .next()
                    .unwrap_or("")
                    .to_string()
            })
            .unwrap_or_else(|| panic!("{name}: no master_seed"));
        if let Some(other) = seen.insert(seed.clone(), name.clone()) {
            panic!("{name} and {other} share master_seed = {seed}");
        }
    }
    assert!(seen.len() >= 20, "{seen:?}");
}
