//! Regression tests for the defects of issue 47, a class each: shallow water and unbounded
//! work, run folders read as input, outputs that escape their folder, merges and sends
//! accepted silently, misleading messages, and what a newcomer hit. Every input is written
//! here; no test may see an exit by a signal (134 is an abort).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use shoal::scenario::{self, ErrorKind};

use crate::{read, repo, tempdir};

fn shoal_in(dir: &Path, args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.code().is_some(),
        "{args:?} ended by a signal: {:?}",
        o.status
    );
    o
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A channel file of rays through `depth` m of isovelocity water over sand (the bundled
/// shallow-sand ocean at another depth), with `profile` rows if given.
fn ocean_channel(dir: &Path, name: &str, depth: &str, profile: Option<String>) -> PathBuf {
    let rows = profile.unwrap_or_else(|| format!("[[0.0, 1500.0], [{depth}, 1500.0]]"));
    let text = format!(
        r#"name = "{name}"
propagation = "rays"
frequency_khz = 25.0
loss = "snr"
modem = "fsk-1000"
receiver = "threshold"
mac = "aloha"
half_duplex = true
sound_speed_mps = 1500.0

[ocean]
depth_m = {depth}
sound_speed = {rows}
bottom = {{ sound_speed_mps = 1600.0, density_kg_m3 = 1600.0, attenuation_db_per_wavelength = 0.5 }}
"#
    );
    write(dir, &format!("{name}.toml"), &text)
}

/// A leader and one follower at 10 and 20 m over `channel` (a file in `dir`), for 10 s.
fn two_vehicles(dir: &Path, name: &str, channel: &str) -> PathBuf {
    let text = format!(
        r#"name = "{name}"
duration_s = 10.0
[leader]
depth_m = 10.0
start = [0.0, 0.0]
reference = "line"
destination = [10.0, 0.0]
[[followers]]
depth_m = 20.0
start = [5.0, 5.0]
slot = [2.0, 2.0]
[channel]
file = "{channel}"
"#
    );
    write(dir, &format!("{name}.toml"), &text)
}

// 1. Crashes and unbounded work

#[test]
fn a_40_m_harbour_runs_and_water_a_nanometre_deep_is_refused_at_load() {
    let dir = tempdir("harbour");
    ocean_channel(&dir, "harbour", "40.0", None);
    two_vehicles(&dir, "in-harbour", "harbour.toml");
    let o = shoal_in(&dir, &["run", "in-harbour.toml", "--out", "out", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(dir.join("out/summary.csv").is_file());
    ocean_channel(
        &dir,
        "film",
        "1e-9",
        Some("[[0.0, 1500.0], [1e-9, 1500.0]]".into()),
    );
    two_vehicles(&dir, "on-film", "film.toml");
    let e = scenario::load(&dir.join("on-film.toml"), &[]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::OutOfRange { key, .. } if key == "channel.ocean.depth_m"),
        "{e}"
    );
    // `shoal tl` through it is refused at the same key, and ends.
    let o = shoal_in(
        &dir,
        &[
            "tl",
            "film.toml",
            "--source-depth",
            "5e-10",
            "--receiver-depths",
            "5e-10",
            "--ranges",
            "100:1000:5",
            "--out",
            "tl",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`ocean.depth_m` = 1e-9"), "{}", stderr(&o));
}

fn tl_args<'a>(channel: &'a str, depths: &'a str, ranges: &'a str) -> Vec<&'a str> {
    vec![
        "tl",
        channel,
        "--source-depth",
        "0.5",
        "--receiver-depths",
        depths,
        "--ranges",
        ranges,
        "--out",
        "tl",
    ]
}

#[test]
fn tl_refuses_work_and_memory_over_its_budget_with_the_option_to_change() {
    let dir = tempdir("tl-budget");
    let sand = repo().join("channel-models/ocean-shallow-sand.toml");
    let sand = sand.to_str().unwrap();
    // --ranges at its documented maximum: arrivals of about 360 GB.
    let o = shoal_in(&dir, &tl_args(sand, "10,50,90", "100:100000:100000"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("GB of memory") && stderr(&o).contains("--max-memory-gb"),
        "{}",
        stderr(&o)
    );
    // Thousands of receiver depths.
    let depths: Vec<String> = (1..5000).map(|i| format!("{}", i as f64 * 0.0199)).collect();
    let o = shoal_in(&dir, &tl_args(sand, &depths.join(","), "100:5000:50"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("4999 receiver depths"), "{}", stderr(&o));
    // A metre of water to 1000 km: some 2e10 ray steps.
    ocean_channel(&dir, "tank", "1.0", None);
    let o = shoal_in(&dir, &tl_args("tank.toml", "0.5", "100:1000000:5"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("ray steps") && stderr(&o).contains("--max-ray-steps"),
        "{}",
        stderr(&o)
    );
    // The same request under a raised budget is not refused for its size (a smaller one, so
    // that the test stays quick).
    let o = shoal_in(
        &dir,
        &[
            tl_args("tank.toml", "0.5", "100:2000:5"),
            vec!["--max-ray-steps", "1e12"],
        ]
        .concat(),
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn a_run_whose_table_would_take_hours_is_refused_with_its_estimate() {
    let dir = tempdir("table-budget");
    ocean_channel(&dir, "tank", "1.0", None);
    let text = read(&two_vehicles(&dir, "in-tank", "tank.toml"))
        .replace("depth_m = 10.0", "depth_m = 0.5")
        .replace("depth_m = 20.0", "depth_m = 0.6");
    write(&dir, "in-tank.toml", &text);
    let e = scenario::load(&dir.join("in-tank.toml"), &["limits.max_events=1e8".into()]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::OverBudget { key, needs, .. } if key == "limits.max_events" && needs.contains("ray steps")),
        "{e}"
    );
}

/// A CTD cast of `n` points over 100 m: a thermocline (tanh) with sensor noise of 0.002 °C.
fn cast(n: usize) -> String {
    let rows: Vec<String> = (0..n)
        .map(|i| {
            let z = 100.0 * i as f64 / (n - 1) as f64;
            let noise = if n > 10 {
                0.002 * (((i * 7919) % 13) as f64 / 6.0 - 1.0)
            } else {
                0.0
            };
            let t = 16.0 - 4.0 * ((z - 30.0) / 10.0).tanh() + noise;
            format!("[{z:.6}, {t:.5}, 35.0]")
        })
        .collect();
    format!("[{}]", rows.join(", "))
}

/// The layers a ray steps through are what a table costs: a cast is traced as its shape
/// needs, not as finely as it was sampled (1,000 and 10,000 points of one thermocline trace
/// within two layers of each other, a few dozen in all). The time against a 10-point cast:
/// `cargo bench --bench ocean -- cast`.
#[test]
fn a_fine_ctd_cast_is_traced_as_its_shape_needs() {
    use shoal::acoustic::ocean::table;
    let dir = tempdir("cast");
    let mut layers = Vec::new();
    for n in [1_000, 10_000] {
        ocean_channel(&dir, &format!("cast{n}"), "100.0", Some(cast(n)));
        two_vehicles(&dir, &format!("run{n}"), &format!("cast{n}.toml"));
        let sc = scenario::load(&dir.join(format!("run{n}.toml")), &[]).unwrap();
        let ocean = sc.ocean.expect("rays");
        layers.push(ocean.profile.z.len() - 1);
        assert!(table::build_steps(&ocean, 5_000.0) < 1e10);
    }
    assert!(
        layers[1] <= 40 && layers[1].abs_diff(layers[0]) <= 2,
        "{layers:?}"
    );
}

#[test]
fn tl_refuses_receivers_on_the_surface_or_the_seabed() {
    let dir = tempdir("tl-boundary");
    let sand = repo().join("channel-models/ocean-shallow-sand.toml");
    for z in ["0", "100", "0,50"] {
        let mut args = tl_args(sand.to_str().unwrap(), z, "100,200");
        args[3] = "20";
        let o = shoal_in(&dir, &args);
        assert_eq!(o.status.code(), Some(2), "{z}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("outside the water (allowed 0 < z < 100"),
            "{}",
            stderr(&o)
        );
    }
}

/// A run of the bundled paper formation into `dir/run` (60 s).
fn paper_run(dir: &Path) -> PathBuf {
    let scenario = repo().join("scenarios/paper-formation.toml");
    let o = shoal_in(
        dir,
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            "run",
            "--quiet",
            "--set",
            "duration_s=60",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    dir.join("run")
}

/// `timeseries.csv` of `run` with its `n`-th data row's `column` set to `value`.
fn with_cell(run: &Path, n: usize, column: &str, value: &str) {
    let path = run.join("timeseries.csv");
    let text = read(&path);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let c = lines[0].split(',').position(|h| h == column).unwrap();
    let mut cells: Vec<String> = lines[n].split(',').map(str::to_string).collect();
    cells[c] = value.into();
    lines[n] = cells.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn a_run_folders_files_are_refused_with_file_line_and_column_where_they_are_not_data() {
    let dir = tempdir("run-files");
    let run = paper_run(&dir);
    let good = read(&run.join("timeseries.csv"));
    let commands: [&[&str]; 3] = [&["plot", "run"], &["plot", "run", "--animate"], &["view", "run"]];
    for (column, value, expected) in [
        ("x_m", "abc", "a number"),
        ("agent", "abc", "an index"),
        ("agent", "4000000000", "an index 0 ≤ i < 6"),
        ("agent", "-1", "an index"),
    ] {
        with_cell(&run, 7, column, value);
        for args in commands {
            let o = shoal_in(&dir, args);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{args:?} {column}={value}: {}",
                stderr(&o)
            );
            let col = good
                .lines()
                .next()
                .unwrap()
                .split(',')
                .position(|h| h == column)
                .unwrap()
                + 1;
            let want =
                format!("timeseries.csv:8: column {col} (`{column}`) = `{value}`: expected {expected}");
            assert!(
                stderr(&o).contains(&want),
                "{args:?}: {} (wanted {want})",
                stderr(&o)
            );
        }
        std::fs::write(run.join("timeseries.csv"), &good).unwrap();
    }
    // A torn last row is skipped, and said.
    std::fs::write(run.join("timeseries.csv"), &good[..good.len() - 7]).unwrap();
    let o = shoal_in(&dir, &["plot", "run"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let rows = good.lines().count();
    assert!(
        stderr(&o).contains(&format!("timeseries.csv:{rows}: skipped a torn row")),
        "{}",
        stderr(&o)
    );
    // A folder where a file should be, and a summary that is not one.
    std::fs::remove_file(run.join("timeseries.csv")).unwrap();
    std::fs::create_dir(run.join("timeseries.csv")).unwrap();
    for args in commands {
        let o = shoal_in(&dir, args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
    }
    std::fs::remove_file(run.join("summary.csv")).unwrap();
    std::fs::create_dir(run.join("summary.csv")).unwrap();
    let scenario = repo().join("scenarios/paper-formation.toml");
    let o = shoal_in(&dir, &["check", scenario.to_str().unwrap(), "--run", "run"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
}

// 2. Outputs that escape

#[test]
fn a_name_that_is_not_a_plain_file_name_is_refused_and_nothing_is_written_outside() {
    let dir = tempdir("names");
    let work = dir.join("work");
    std::fs::create_dir(&work).unwrap();
    let ideal = repo().join("channel-models/ideal.toml");
    let base = read(&two_vehicles(&work, "s", ideal.to_str().unwrap()));
    for name in ["../../x", "/abs", "", "a/b", "..", "a\\\\b"] {
        let text = base.replacen("name = \"s\"", &format!("name = \"{name}\""), 1);
        assert_ne!(text, base);
        write(&work, "s.toml", &text);
        let o = shoal_in(&work, &["run", "s.toml", "--quiet", "--set", "duration_s=1"]);
        assert_eq!(o.status.code(), Some(2), "{name:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("a plain file name"), "{}", stderr(&o));
    }
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["work"]);
    assert!(!work.join("results").exists() && !Path::new("/abs").exists());
    let sweep =
        "name = \"../up\"\nscenario = \"s.toml\"\nreplications = 1\n[[axes]]\nkey = \"seed\"\nvalues = [1]\n";
    write(&work, "sweep.toml", sweep);
    let o = shoal_in(&work, &["sweep", "sweep.toml", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// A sweep of two replications of the paper formation (20 s) in `dir/sweep.toml`, with its
/// run folders kept.
fn small_sweep(dir: &Path) -> PathBuf {
    let base = repo().join("scenarios/paper-formation.toml");
    let text = format!(
        "name = \"small\"\nscenario = \"{}\"\nreplications = 2\nmaster_seed = 3\nset = [\"duration_s=20\"]\nkeep = [\"timeseries.csv\"]\n[[axes]]\nkey = \"channel.range_m\"\nvalues = [30.0, 60.0]\n",
        base.display()
    );
    write(dir, "sweep.toml", &text)
}

#[test]
fn view_of_a_sweep_refuses_a_run_id_that_leaves_the_sweep() {
    let dir = tempdir("view-ids");
    small_sweep(&dir);
    let o = shoal_in(&dir, &["sweep", "sweep.toml", "--out", "s", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A run id rewritten to climb out of the sweep, where a run's files wait.
    let runs = read(&dir.join("s/runs.csv"));
    let first_id = runs
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .to_string();
    std::fs::create_dir_all(dir.join("outside")).unwrap();
    let kept = dir.join("s/runs").join(&first_id).join("timeseries.csv");
    if kept.exists() {
        std::fs::copy(&kept, dir.join("outside/timeseries.csv")).unwrap();
    }
    write(&dir, "s/runs.csv", &runs.replacen(&first_id, "../../outside", 1));
    let o = shoal_in(&dir, &["view", "s"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("run id `../../outside` is not a plain folder name"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("outside/view.html").exists());
}

// 3. Silent acceptance

#[test]
fn a_merge_of_an_incomplete_shard_set_names_what_is_missing_and_fails() {
    let dir = tempdir("merge");
    small_sweep(&dir);
    for (i, n) in [(0, 2), (1, 2), (0, 3)] {
        let out = format!("shard-{i}-of-{n}");
        let shard = format!("{i}/{n}");
        let o = shoal_in(
            &dir,
            &["sweep", "sweep.toml", "--shard", &shard, "--out", &out, "--quiet"],
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let manifest = |d: &str| -> serde_json::Value {
        serde_json::from_str(&read(&dir.join(d).join("manifest.json"))).unwrap()
    };
    // Both shards: complete.
    let o = shoal_in(&dir, &["merge", "shard-0-of-2", "shard-1-of-2", "--out", "all"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(manifest("all")["complete"], true);
    assert_eq!(manifest("all")["runs_planned"], 4);
    // One shard of two: every missing run named, exit 1, the manifest says so.
    let o = shoal_in(&dir, &["merge", "shard-0-of-2", "--out", "half"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let m = manifest("half");
    assert_eq!(
        (m["complete"].as_bool(), m["runs_planned"].as_u64()),
        (Some(false), Some(4))
    );
    let missing: Vec<String> = m["runs_missing"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert!(!missing.is_empty());
    for id in &missing {
        assert!(
            stderr(&o).contains(&format!("missing: run {id}")),
            "{}",
            stderr(&o)
        );
    }
    let o = shoal_in(&dir, &["merge", "shard-0-of-2", "--out", "half-ok", "--partial"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(manifest("half-ok")["complete"], false);
    // Shards of different counts.
    let o = shoal_in(&dir, &["merge", "shard-0-of-2", "shard-0-of-3", "--out", "mixed"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("a shard of another count"), "{}", stderr(&o));
    // A torn last row: named, its run missing.
    let path = dir.join("shard-1-of-2/runs.csv");
    let text = read(&path);
    std::fs::write(&path, &text[..text.len() - 5]).unwrap();
    let o = shoal_in(&dir, &["merge", "shard-0-of-2", "shard-1-of-2", "--out", "torn"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let rows = text.lines().count();
    assert!(
        stderr(&o).contains(&format!("runs.csv:{rows}: torn last row dropped")),
        "{}",
        stderr(&o)
    );
    assert_eq!(manifest("torn")["runs_missing"].as_array().unwrap().len(), 1);
}

/// Two nodes 100 m apart on ns-3's default modem (2 s packets at 80 bps), node 1 sending as
/// `schedule` has it.
fn two_nodes(dir: &Path, schedule: &str, extra: &str) -> PathBuf {
    write(dir, "sends.csv", schedule);
    let text = format!(
        r#"name = "two-nodes"
duration_s = 20.0
[nodes]
positions = [[0.0, 0.0, 50.0], [100.0, 0.0, 50.0]]
[traffic]
file = "sends.csv"
[output]
transmissions = true
[channel]
modem = "ns3-default"
frequency_khz = 10.0
propagation = "ideal"
loss = "snr"
receiver = "threshold"
mac = "aloha"
half_duplex = true
sound_speed_mps = 1500.0
{extra}
"#
    );
    write(dir, "two.toml", &text)
}

/// summary.csv's columns and values.
fn summary(path: &Path) -> std::collections::BTreeMap<String, String> {
    let text = read(path);
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string);
    header
        .zip(lines.next().unwrap().split(',').map(str::to_string))
        .collect()
}

#[test]
fn a_send_while_the_modem_is_sending_is_dropped_as_ns3_drops_it() {
    let dir = tempdir("half-duplex");
    // 160 bits on the air: 2 s at 80 bps. The second send starts 0.5 s into the first.
    two_nodes(&dir, "t_s,agent,bits\n1.0,1,160\n1.5,1,160\n6.0,1,160\n", "");
    let o = shoal_in(&dir, &["run", "two.toml", "--out", "out", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let two = summary(&dir.join("out/summary.csv"));
    assert_eq!(
        (two["mac_dropped"].as_str(), two["packets_sent"].as_str()),
        ("1", "2")
    );
    let sent: Vec<String> = read(&dir.join("out/transmissions.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    assert_eq!(sent, ["1", "6"]);
    // Poisson traffic under ALOHA and under TDMA (six agents, 0.5 s slots: a 3 s frame): a
    // modem's packets never overlap (256 + 24 bits at 1000 bps: 0.28 s on the air), and TDMA
    // sends at most one a frame.
    let scenario = repo().join("scenarios/paper-formation.toml");
    for (mac, gap) in [("aloha", 0.28), ("tdma", 3.0)] {
        let o = shoal_in(
            &dir,
            &[
                "run",
                scenario.to_str().unwrap(),
                "--out",
                mac,
                "--quiet",
                "--set",
                "traffic.pattern=\"poisson\"",
                "--set",
                "traffic.rate_hz=5",
                "--set",
                &format!("channel.mac=\"{mac}\""),
                "--set",
                "channel.tdma_slot_s=0.5",
                "--set",
                "channel.mac_header_bits=24",
                "--set",
                "output.transmissions=true",
                "--set",
                "duration_s=30",
            ],
        );
        assert_eq!(o.status.code(), Some(0), "{mac}: {}", stderr(&o));
        let mut by_agent: Vec<Vec<f64>> = vec![Vec::new(); 6];
        for line in read(&dir.join(mac).join("transmissions.csv")).lines().skip(1) {
            let f: Vec<&str> = line.split(',').collect();
            by_agent[f[1].parse::<usize>().unwrap()].push(f[0].parse().unwrap());
        }
        for times in &by_agent {
            assert!(times.len() >= 5, "{mac}: {} sends", times.len());
            for w in times.windows(2) {
                assert!(
                    w[1] - w[0] >= gap - 1e-9,
                    "{mac}: two packets {} s apart",
                    w[1] - w[0]
                );
            }
        }
        if mac == "aloha" {
            assert_ne!(summary(&dir.join(mac).join("summary.csv"))["mac_dropped"], "0");
        }
    }
}

#[test]
fn a_modem_file_that_names_another_modem_is_refused_at_its_line() {
    let dir = tempdir("modem-in-modem");
    let modem = read(&repo().join("channel-models/modems/fsk-1000.toml"));
    write(&dir, "mine.toml", &format!("{modem}\nmodem = \"janus-80\"\n"));
    let text = read(&two_nodes(&dir, "t_s,agent,bits\n1.0,1,160\n", ""))
        .replace("modem = \"ns3-default\"", "modem = \"mine.toml\"");
    write(&dir, "two.toml", &text);
    let e = scenario::load(&dir.join("two.toml"), &[]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::Conflict { key, with, .. } if key == "modem" && with == "channel.modem"),
        "{e}"
    );
    assert!(e.to_string().contains("mine.toml:"), "{e}");
}

#[test]
fn a_reversed_depth_band_of_nodes_is_refused() {
    let set = ["nodes.depth_m=[150.0, 10.0]".to_string()];
    let e = scenario::load(&repo().join("scenarios/bench-uan-50.toml"), &set).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::OutOfRange { key, allowed, .. } if key == "nodes.depth_m" && allowed == "[shallowest, deepest]"),
        "{e}"
    );
}

// 4. Messages that mislead

#[test]
fn a_real_key_beside_another_choice_says_which_choice_it_needs() {
    let set = |s: &str| vec![s.to_string()];
    let paper = repo().join("scenarios/paper-formation.toml");
    for (key, value, needs) in [
        ("channel.rician_k", "3", "`channel.fading = \"rician\"`"),
        ("traffic.rate_hz", "3", "`traffic.pattern = \"poisson\"`"),
        ("channel.fading", "\"rayleigh\"", "`channel.loss = \"snr\"`"),
        ("channel.frequency_khz", "25", "`channel.loss = \"snr\"`"),
    ] {
        let e = scenario::load(&paper, &set(&format!("{key}={value}"))).unwrap_err();
        assert!(
            matches!(e.kind(), ErrorKind::NotApplicable { key: k, needs: n } if k == key && n.starts_with(needs)),
            "{key}: {e}"
        );
    }
    // A bundled modem on a channel without `loss = "snr"`: for its energy figures.
    let sc = scenario::load(&paper, &set("channel.modem=\"ns3-default\"")).unwrap();
    assert!(sc.channel.power.tx_w > 0.0);
}

#[test]
fn a_typo_in_a_section_is_named_before_a_key_it_hides_is_missing() {
    let dir = tempdir("sections");
    let ideal = repo().join("channel-models/ideal.toml");
    let base = read(&two_vehicles(&dir, "base", ideal.to_str().unwrap()));
    write(&dir, "leadr.toml", &base.replacen("[leader]", "[leadr]", 1));
    let e = scenario::load(&dir.join("leadr.toml"), &[]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { key, hint } if key == "leadr" && hint.contains("`leader`")),
        "{e}"
    );
    write(
        &dir,
        "ouput.toml",
        &format!("{base}\n[ouput]\nsample_period_s = 1.0\n"),
    );
    let e = scenario::load(&dir.join("ouput.toml"), &[]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { key, hint } if key == "ouput" && hint.contains("did you mean `output`")),
        "{e}"
    );
    let paper = repo().join("scenarios/paper-formation.toml");
    let e = scenario::load(&paper, &["chanel.p=0.3".into()]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::UnknownKey { key, hint } if key == "chanel.p" && hint.contains("did you mean `channel.p`")),
        "{e}"
    );
}

#[test]
fn a_bom_is_stripped_a_crlf_column_is_right_and_a_channel_files_field_is_blamed_on_it() {
    let dir = tempdir("bom-crlf");
    two_nodes(&dir, "\u{feff}t_s,agent,bits\r\n1.0,1,160\r\n", "");
    scenario::load(&dir.join("two.toml"), &[]).expect("a BOM before the header is not text");
    two_nodes(&dir, "t_s,agent,bits\r\n1.0,1,160\r\n2.0,7,160\r\n", "");
    let e = scenario::load(&dir.join("two.toml"), &[]).unwrap_err();
    assert!(
        matches!(
            e.location(),
            shoal::scenario::Location::At {
                line: 3,
                column: 5,
                ..
            }
        ),
        "{e}"
    );
    // MovingAI files too.
    write(
        &dir,
        "w.map",
        "\u{feff}type octile\r\nheight 2\r\nwidth 2\r\nmap\r\n..\r\n..\r\n",
    );
    write(
        &dir,
        "w.scen",
        "\u{feff}version 1\r\n0\tw.map\t2\t2\t0\t0\t1\t1\t2\r\n",
    );
    let o = shoal_in(
        &dir,
        &[
            "plan", "--map", "w.map", "--scen", "w.scen", "--agents", "1", "--out", "p",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // A field missing from the channel file's `bottom = {…}`: that file and line.
    let text = read(&ocean_channel(&dir, "soft", "40.0", None));
    write(&dir, "soft.toml", &text.replace("density_kg_m3 = 1600.0, ", ""));
    two_vehicles(&dir, "on-soft", "soft.toml");
    let e = scenario::load(&dir.join("on-soft.toml"), &[]).unwrap_err();
    assert!(
        matches!(e.kind(), ErrorKind::Missing { key, .. } if key == "channel.ocean.bottom.density_kg_m3"),
        "{e}"
    );
    assert!(
        matches!(e.location(), shoal::scenario::Location::At { file, line: 14, .. } if file.ends_with("soft.toml")),
        "{e}"
    );
}

#[test]
fn help_texts_state_the_bounds_their_parsers_keep() {
    let o = shoal_in(&repo(), &["plan", "--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(
        help.contains("(finite, at least 1)") && help.contains("results/<map stem>-<agents>/plan/<planner>/"),
        "{help}"
    );
    let dir = tempdir("pi-bounds");
    let o = shoal_in(
        &dir,
        &[
            "plan", "--map", "m.map", "--scen", "s.scen", "--agents", "1", "--pi", "0.5",
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("1 ≤ x"), "{}", stderr(&o));
}

// 5. What a newcomer hit

#[test]
fn a_sweep_over_names_draws_every_name_and_no_empty_figure() {
    let dir = tempdir("string-axis");
    let base = repo().join("scenarios/policy-lossy.toml");
    let text = format!(
        "name = \"names\"\nscenario = \"{}\"\nreplications = 2\nmaster_seed = 5\nset = [\"duration_s=20\"]\n[[axes]]\nkey = \"topology.policy\"\nvalues = [\"fixed\", \"range\", \"hysteresis\", \"knn\"]\n[[axes]]\nkey = \"channel.p\"\nvalues = [0.1, 0.3]\n",
        base.display()
    );
    write(&dir, "names.toml", &text);
    let o = shoal_in(&dir, &["sweep", "names.toml", "--out", "s", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = shoal_in(&dir, &["plot", "s"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for figure in ["sweep_pdr.svg", "heatmap_pdr.svg"] {
        let svg = read(&dir.join("s").join(figure));
        for name in ["fixed", "range", "knn", "hyst"] {
            assert!(
                svg.lines().any(|l| l.starts_with(name)),
                "{figure} does not label {name}"
            );
        }
        assert!(
            svg.contains("<circle") || svg.contains("<rect"),
            "{figure} draws nothing"
        );
    }
}

#[test]
fn every_vehicle_of_an_animation_keeps_its_own_colour() {
    let dir = tempdir("gif-colours");
    let run = paper_run(&dir);
    let o = shoal_in(&dir, &["plot", "run", "--animate"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut d = options
        .read_info(std::fs::File::open(run.join("animation.gif")).unwrap())
        .unwrap();
    let frame = d.read_next_frame().unwrap().unwrap().buffer.to_vec();
    // Okabe–Ito's first six: the leader and AUV1–AUV5.
    let colours = [
        [0, 114, 178],
        [230, 159, 0],
        [0, 158, 115],
        [213, 94, 0],
        [204, 121, 167],
        [86, 180, 233],
    ];
    for c in colours {
        let n = frame.chunks_exact(4).filter(|p| p[..3] == c).count();
        assert!(n >= 20, "colour {c:?}: {n} pixels");
    }
}

#[test]
fn readmes_install_line_is_locked() {
    let readme = read(&repo().join("README.md"));
    assert!(readme.contains("cargo install --locked --path ."));
    assert!(!readme.contains("cargo install --path ."));
}
