//! Regression tests for the defects of issue 26, a class each: plans marked solved that are
//! not, options that were ignored, signals, unbounded work, silent rounding, includes, sweep
//! files checked late, resume, and misleading messages. Every input is written here.

use shoal::acoustic::Cause;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use shoal::scenario::{self, ErrorKind};

use crate::{read, repo, tempdir};

fn shoal(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shoal"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A bundled scenario with overrides, which must be refused.
fn refused(name: &str, set: &[&str]) -> scenario::ConfigError {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    scenario::load(&repo().join("scenarios").join(name), &set).expect_err("refused")
}

fn scenario_path(name: &str) -> String {
    repo().join("scenarios").join(name).display().to_string()
}

/// A 6 × 6 map whose cell (4, 4) is closed off by a wall, and two agents: agent 0 free,
/// agent 1 bound for the walled-in cell.
fn walled_instance(dir: &Path) {
    write(
        dir,
        "w.map",
        "type octile\nheight 6\nwidth 6\nmap\n......\n......\n......\n...@@@\n...@..\n...@..\n",
    );
    write(
        dir,
        "w.scen",
        "version 1\n0\tw.map\t6\t6\t0\t0\t2\t0\t2\n0\tw.map\t6\t6\t0\t5\t4\t4\t9\n",
    );
}

#[test]
fn a_goal_walled_in_makes_the_plan_unsolved_for_every_planner() {
    let dir = tempdir("walled");
    walled_instance(&dir);
    for planner in ["dpc", "independent", "prioritized"] {
        let o = shoal(
            &[
                "plan",
                "--map",
                "w.map",
                "--scen",
                "w.scen",
                "--agents",
                "2",
                "--planner",
                planner,
                "--out",
                planner,
            ],
            &dir,
        );
        assert_eq!(o.status.code(), Some(1), "{planner}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("agent 1 does not reach its goal (4, 4)") && stderr(&o).contains("walled in"),
            "{planner}: {}",
            stderr(&o)
        );
        let out = dir.join(planner);
        let summary = read(&out.join("plan_summary.csv"));
        assert!(summary.trim_end().ends_with(",false"), "{planner}: {summary}");
    }
}

#[test]
fn a_scenario_goal_walled_in_by_obstacles_is_unsolved() {
    // paper-dpc's AUV1 sent to (60, 60), ringed by four boxes (cells are 1 m).
    let dir = tempdir("walled-scenario");
    let ring = "planner.obstacles=[[57,56.5,63,57.5],[57,62.5,63,63.5],[56.5,57,57.5,63],[62.5,57,63.5,63]]";
    let o = shoal(
        &[
            "plan",
            &scenario_path("paper-dpc.toml"),
            "--set",
            "followers.0.slot=[60,60]",
            "--set",
            ring,
            "--set",
            "planner.pi_m=1000",
            "--out",
            "p",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("does not reach its goal") && stderr(&o).contains("walled in"),
        "{}",
        stderr(&o)
    );
    assert!(
        read(&dir.join("p/plan_summary.csv"))
            .trim_end()
            .ends_with(",false")
    );
}

#[test]
fn unknown_map_terrain_is_refused_with_its_line_and_column() {
    let dir = tempdir("terrain");
    write(&dir, "m.map", "type octile\nheight 2\nwidth 3\nmap\n...\n.?.\n");
    write(&dir, "m.scen", "version 1\n0\tm.map\t3\t2\t0\t0\t2\t0\t2\n");
    let o = shoal(
        &["plan", "--map", "m.map", "--scen", "m.scen", "--agents", "1"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("m.map:6:2: `terrain` = \"?\" is not allowed"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn scen_rows_that_do_not_fit_the_map_are_refused() {
    let dir = tempdir("scen-rows");
    write(
        &dir,
        "m.map",
        "type octile\nheight 3\nwidth 3\nmap\n...\n...\n...\n",
    );
    for (row2, want) in [
        ("0\tm.map\t3\t3\t2\t2\t0\t2\tnan", "`optimal length` = nan"),
        ("0\tm.map\t4\t3\t2\t2\t0\t2\t2", "map width `4` does not match"),
        (
            "0\tm.map\t3\t3\t0\t0\t0\t2\t2",
            "also the start of the agent on line 2",
        ),
    ] {
        write(
            &dir,
            "m.scen",
            &format!("version 1\n0\tm.map\t3\t3\t0\t0\t2\t0\t2\n{row2}\n"),
        );
        let o = shoal(
            &["plan", "--map", "m.map", "--scen", "m.scen", "--agents", "2"],
            &dir,
        );
        assert_eq!(o.status.code(), Some(2), "{row2}");
        assert!(
            stderr(&o).contains("m.scen:3:1") && stderr(&o).contains(want),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn plan_options_apply_or_are_refused_and_meaningless_values_are_refused() {
    let dir = tempdir("plan-options");
    let dpc = scenario_path("paper-dpc.toml");
    for (args, want) in [
        (vec!["plan", &dpc, "--pi", "3"], "--set planner.pi_m"),
        (
            vec!["plan", &dpc, "--connectivity", "4"],
            "--set planner.connectivity",
        ),
        (
            vec!["plan", &dpc, "--pi-graph", "chain", "--pi", "3"],
            "with a scenario",
        ),
        (
            vec![
                "plan", "--map", "m", "--scen", "s", "--agents", "2", "--pi", "nan",
            ],
            "1 ≤ x < ∞",
        ),
        (
            vec!["plan", "--map", "m", "--scen", "s", "--agents", "0"],
            "--agents",
        ),
        (vec!["sweep", "x.toml", "--jobs", "0"], "--jobs"),
        (
            vec!["scen", "--map", "m", "--agents", "2", "--pi", "inf"],
            "1 ≤ x < ∞",
        ),
    ] {
        let o = shoal(&args, &dir);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(want), "{args:?}: {}", stderr(&o));
    }
}

/// Sends `signal` to a command started in `dir` after `wait`, and returns its exit code and
/// how long it took to stop.
fn interrupt(args: &[&str], dir: &Path, signal: &str, wait: Duration) -> (Option<i32>, Duration) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .current_dir(dir)
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(wait);
    let sent = Instant::now();
    let killed = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    (status.code(), sent.elapsed())
}

fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "tmp") {
                found.push(p);
            }
        }
    }
    found
}

#[test]
fn run_plan_plot_and_check_exit_130_on_sigint_and_sigterm_leaving_no_temporary_files() {
    let dir = tempdir("signals");
    // A big run to plot: scale-1000 for 20 s with every agent's samples (27 MB, seconds to draw).
    let plotted = dir.join("plotted");
    let o = shoal(
        &[
            "run",
            &scenario_path("scale-1000.toml"),
            "--set",
            "duration_s=20",
            "--set",
            "output.sample_period_s=0.1",
            "--set",
            "output.timeseries_agents=1000",
            "--quiet",
            "--out",
            plotted.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let scale = scenario_path("scale-1000.toml");
    // A plan that takes seconds (DPC, 400 agents on a 32 × 32 map), to be interrupted.
    let map = repo().join("mapf/random-32-32-10.map").display().to_string();
    let scen = repo()
        .join("mapf/random-32-32-10-random-1.scen")
        .display()
        .to_string();
    let commands: Vec<(&str, Vec<&str>)> = vec![
        ("run", vec!["run", &scale, "--quiet", "--out", "run-out"]),
        (
            "plan",
            vec![
                "plan", "--map", &map, "--scen", &scen, "--agents", "400", "--out", "plan-out",
            ],
        ),
        ("plot", vec!["plot", plotted.to_str().unwrap()]),
        ("check", vec!["check", &scale]),
    ];
    for (name, args) in &commands {
        for signal in ["INT", "TERM"] {
            // `check` is quick: the signal comes right after the handlers are set up.
            let wait = Duration::from_millis(if *name == "check" { 30 } else { 700 });
            let (code, took) = interrupt(args, &dir, signal, wait);
            if *name == "check" && code == Some(0) {
                continue; // finished before the signal: nothing to interrupt
            }
            assert_eq!(code, Some(130), "{name} on SIG{signal}");
            assert!(
                took < Duration::from_secs(5),
                "{name} on SIG{signal} took {took:?}"
            );
            assert_eq!(temporaries(&dir), Vec::<PathBuf>::new(), "{name} on SIG{signal}");
        }
    }
}

#[test]
fn a_huge_sweep_is_counted_and_refused_without_being_made() {
    let dir = tempdir("huge-sweep");
    let base = scenario_path("policy-lossy.toml");
    write(
        &dir,
        "huge.toml",
        &format!(
            "name = \"h\"\nscenario = \"{base}\"\nreplications = 1000000\n\
             [[axes]]\nkey = \"seed\"\nstart = 0\nstop = 99999\nstep = 1\n\
             [[axes]]\nkey = \"channel.p\"\nstart = 0\nstop = 0.99999\nstep = 0.00001\n"
        ),
    );
    let o = shoal(&["sweep", "huge.toml", "--list"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("10000000000000000 runs") && stderr(&o).contains("at most 1000000 runs"),
        "{}",
        stderr(&o)
    );
    // A large sweep within the limit lists as a stream: the first line comes at once.
    write(
        &dir,
        "big.toml",
        &format!(
            "name = \"b\"\nscenario = \"{base}\"\nreplications = 10\n\
             [[axes]]\nkey = \"seed\"\nstart = 0\nstop = 99999\nstep = 1\n"
        ),
    );
    let spec = shoal::sweep::load(&dir.join("big.toml")).unwrap();
    assert_eq!(spec.run_count(), 1_000_000);
    assert_eq!(spec.runs().nth(123_456).unwrap(), spec.run(123_456));
}

#[test]
fn inputs_that_are_not_regular_files_or_too_large_are_refused() {
    let dir = tempdir("not-files");
    for args in [
        vec!["run", "/dev/zero"],
        vec!["check", "."],
        vec!["check", "/dev/null"],
    ] {
        let o = shoal(&args, &dir);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(
            stderr(&o).contains("not a regular file"),
            "{args:?}: {}",
            stderr(&o)
        );
    }
    let big = dir.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(scenario::MAX_INPUT_BYTES + 1).unwrap(); // sparse: no disk used
    let o = shoal(&["check", "big.toml"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("larger than the 64 MiB"), "{}", stderr(&o));
    // A map header asking for 10¹⁰ cells is refused before anything is allocated.
    write(&dir, "h.map", "type octile\nheight 100000\nwidth 100000\nmap\n");
    let o = shoal(
        &["plan", "--map", "h.map", "--scen", "h.map", "--agents", "1"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("h.map:3:1") && stderr(&o).contains("at most 16777216 cells"));
}

#[test]
fn runs_beyond_the_budget_are_refused_with_the_estimate_and_the_key() {
    let e = refused("bench-uan-200.toml", &["nodes.count=100000"]);
    let text = e.to_string();
    assert!(
        text.contains("limits.max_events") && text.contains("100000 agents"),
        "{text}"
    );
    // Raising the budget on purpose lets it load.
    let set = [
        "nodes.count=100000",
        "limits.max_events=1e12",
        "limits.max_memory_gb=1e5",
    ];
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    assert!(scenario::load(&repo().join("scenarios/bench-uan-200.toml"), &set).is_ok());
    // A 1.4 µs beacon period in a run shorter than one physics step: refused, not stretched.
    let e = refused(
        "paper-formation.toml",
        &["duration_s=1e-5", "beacon.period_s=1.4e-6", "beacon.jitter_s=0"],
    );
    assert!(e.to_string().contains("shorter than one physics step"), "{e}");
}

#[test]
fn times_are_never_rounded_silently() {
    for set in [
        "duration_s=4e-10",
        "topology.timeout_s=4e-10",
        "duration_s=1.0000000004",
    ] {
        let e = refused("paper-formation.toml", &[set]);
        match e.kind() {
            ErrorKind::OutOfRange { allowed, .. } => assert!(allowed.contains("whole nanoseconds"), "{e}"),
            _ => panic!("{set}: {e}"),
        }
    }
    let dir = tempdir("sweep-rounding");
    let base = scenario_path("policy-lossy.toml");
    for (axis, want) in [
        (
            "key = \"duration_s\"\nstart = 1\nstop = 1.000000001\nstep = 1e-10",
            "value 1 (1.0) and value 2 are the same point",
        ),
        (
            "key = \"channel.p\"\nvalues = [0.1, 0.2, 0.1]",
            "value 1 (0.1) and value 3 are the same point",
        ),
    ] {
        write(
            &dir,
            "s.toml",
            &format!("name = \"s\"\nscenario = \"{base}\"\n[[axes]]\n{axis}\n"),
        );
        let o = shoal(&["sweep", "s.toml", "--list"], &dir);
        assert_eq!(o.status.code(), Some(2), "{axis}");
        assert!(
            stderr(&o).contains(want) && stderr(&o).contains("s.toml:"),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn nested_includes_are_followed_and_cycles_named() {
    let dir = tempdir("includes");
    let scenario = |channel: &str| {
        read(&repo().join("scenarios/paper-formation.toml"))
            .replace("\"../channel-models/ideal.toml\"", &format!("\"{channel}\""))
            .replace("\"../topologies/", &format!("\"{}/topologies/", repo().display()))
    };
    // outer → inner: the inner file's Bernoulli loss applies (an ideal channel loses nothing).
    write(
        &dir,
        "inner.toml",
        &read(&repo().join("channel-models/bernoulli.toml")),
    );
    write(&dir, "outer.toml", "file = \"inner.toml\"\nname = \"outer\"\n");
    let sc = scenario::load(&write(&dir, "chain.toml", &scenario("outer.toml")), &[]).unwrap();
    assert_eq!(sc.channel_name, "outer", "the outer file overrides the inner one");
    let (summary, _) = crate::run(&sc);
    assert!(
        summary.lost[Cause::Channel] > 0,
        "the inner file's loss model runs"
    );
    // A file that includes itself, and two that include each other.
    write(&dir, "self.toml", "file = \"self.toml\"\n");
    write(&dir, "a.toml", "file = \"b.toml\"\n");
    write(&dir, "b.toml", "file = \"a.toml\"\n");
    for (name, want) in [("self.toml", "self.toml → "), ("a.toml", "a.toml → ")] {
        let e = scenario::load(&write(&dir, "cyc.toml", &scenario(name)), &[]).unwrap_err();
        assert!(
            e.to_string().contains("includes form a cycle") && e.to_string().contains(want),
            "{e}"
        );
    }
}

#[test]
fn sweep_files_are_checked_against_the_scenario_at_load() {
    let dir = tempdir("sweep-load");
    let base = scenario_path("policy-lossy.toml");
    for (body, want) in [
        (
            format!("scenario = \"{base}\"\n[[axes]]\nkey = \"channel.pp\"\nvalues = [0.1]\n"),
            "s.toml:4:7: the scenario has no key `channel.pp`",
        ),
        (
            format!("scenario = \"{base}\"\nset = [\"duration_s\"]\n"),
            "s.toml:3:7: a `set` entry is refused",
        ),
        (
            format!("scenario = \"{base}\"\nset = [\"duration_s=-1\"]\n"),
            "a `set` entry is refused",
        ),
        (
            "scenario = \"s.toml\"\n".to_string(),
            "the sweep's scenario is refused",
        ),
    ] {
        write(&dir, "s.toml", &format!("name = \"s\"\n{body}"));
        let o = shoal(&["sweep", "s.toml", "--list"], &dir);
        assert_eq!(o.status.code(), Some(2), "{body}");
        assert!(stderr(&o).contains(want), "{body}: {}", stderr(&o));
    }
}

#[test]
fn resume_reruns_rows_that_do_not_match_the_plan() {
    let dir = tempdir("resume-verify");
    let base = scenario_path("policy-lossy.toml");
    write(
        &dir,
        "s.toml",
        &format!(
            "name = \"s\"\nscenario = \"{base}\"\nreplications = 2\nset = [\"duration_s=5\"]\n\
             [[axes]]\nkey = \"channel.p\"\nvalues = [0.0, 0.3]\n"
        ),
    );
    let o = shoal(
        &["sweep", "s.toml", "--out", "clean", "--quiet", "--jobs", "1"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let clean = read(&dir.join("clean/runs.csv"));
    // A copy whose first data row has a wrong seed and the second a metric that is not a
    // number, each put before its good copy (the first row of an id used to win).
    let mut lines: Vec<String> = clean.lines().map(str::to_string).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let seed_col = header.iter().position(|h| *h == "seed").unwrap();
    let pdr_col = header.iter().position(|h| *h == "pdr").unwrap();
    let mut bad_seed: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    bad_seed[seed_col] = "12345".into();
    let mut bad_metric: Vec<String> = lines[2].split(',').map(str::to_string).collect();
    bad_metric[pdr_col] = "NOT_A_NUMBER".into();
    lines.insert(1, bad_seed.join(","));
    lines.insert(2, bad_metric.join(","));
    std::fs::create_dir_all(dir.join("damaged")).unwrap();
    std::fs::copy(dir.join("clean/manifest.json"), dir.join("damaged/manifest.json")).unwrap();
    write(&dir, "damaged/runs.csv", &(lines.join("\n") + "\n"));
    let o = shoal(
        &["sweep", "s.toml", "--out", "damaged", "--resume", "--quiet"],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`seed` is `12345`")
            && stderr(&o).contains("`pdr` = `NOT_A_NUMBER` is not a number"),
        "{}",
        stderr(&o)
    );
    assert_eq!(read(&dir.join("damaged/runs.csv")), clean);
    // A mangled header names the column that differs.
    write(
        &dir,
        "damaged/runs.csv",
        &clean.replacen("point_id", "pointid", 1),
    );
    let o = shoal(
        &["sweep", "s.toml", "--out", "damaged", "--resume", "--quiet"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("at column 2: `pointid`, expected `point_id`"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn messages_name_what_is_wrong() {
    let dir = tempdir("messages");
    let formation = scenario_path("paper-formation.toml");
    let o = shoal(&["check", &formation, "--set", "followers.9.start=[1,2]"], &dir);
    assert!(
        stderr(&o).contains("the scenario has 5 `followers` entries"),
        "{}",
        stderr(&o)
    );
    let o = shoal(&["check", &formation, "--set", "physics.dt_s=1e308"], &dir);
    assert!(stderr(&o).contains("= 1e308 is out of range"), "{}", stderr(&o));
    write(&dir, "a-file", "");
    let o = shoal(&["run", &formation, "--out", "a-file", "--quiet"], &dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("exists and is not a folder"),
        "{}",
        stderr(&o)
    );
    let sweep = scenario_path("loss-sweep.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .current_dir(&dir)
        .args(["sweep", &sweep, "--list"])
        .env("SLURM_ARRAY_TASK_ID", "5")
        .env("SLURM_ARRAY_TASK_COUNT", "2")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("SLURM_ARRAY_TASK_ID=5"), "{}", stderr(&o));
}

/// A mistyped key names the nearest known one, in a file and in an override.
#[test]
fn unknown_keys_suggest_the_nearest_known_one() {
    let e = shoal::scenario::load(
        &crate::repo().join("scenarios/paper-formation.toml"),
        &["controller.kpp=1".to_string()],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("unknown key `controller.kpp` (did you mean `controller.kp`?)"),
        "{e}"
    );
    let dir = crate::tempdir("did-you-mean");
    let text = std::fs::read_to_string(crate::repo().join("scenarios/paper-formation.toml"))
        .unwrap()
        .replace("gamma = 4.0", "gama = 4.0")
        .replace("\"../", &format!("\"{}/", crate::repo().display()));
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let e = shoal::scenario::load(&dir.join("s.toml"), &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("(did you mean `controller.gamma`?)"), "{e}");
    // Nothing near: no suggestion.
    let e = shoal::scenario::load(
        &crate::repo().join("scenarios/paper-formation.toml"),
        &["controller.zzzzzz=1".to_string()],
    )
    .unwrap_err()
    .to_string();
    assert!(!e.contains("did you mean"), "{e}");
}
