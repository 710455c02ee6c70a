//! Vehicles that move in depth (issue 49): what a run writes and draws, and what a scenario
//! may not ask for.

use crate::{read, repo, run, scenario, shoal, tempdir};

/// A run in depth adds `depth_m` and `depth_desired_m` to timeseries.csv (a run in the
/// plane keeps its columns), `shoal plot` draws depth against time, and `shoal view`'s
/// page carries each vehicle's depth per sample.
#[test]
fn a_run_in_depth_writes_its_depths_plots_them_and_replays_them() {
    let dir = tempdir("depth-run");
    let d = dir.to_str().unwrap();
    let o = shoal(&[
        "run",
        "scenarios/depth-formation.toml",
        "--out",
        d,
        "--quiet",
        "--set",
        "duration_s=40",
        "--plot",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ts = read(&dir.join("timeseries.csv"));
    let header = ts.lines().next().unwrap();
    assert!(
        header.ends_with(",err_x_m,err_y_m,depth_m,depth_desired_m"),
        "{header}"
    );
    // The leader dives along its line: deeper at 40 s than at its start (30 m).
    let leader_depth = |t: &str| -> f64 {
        let row = ts.lines().find(|l| l.starts_with(&format!("{t},0,"))).unwrap();
        row.split(',').nth(14).unwrap().parse().unwrap()
    };
    assert_eq!(leader_depth("0.000000"), 30.0);
    assert!(leader_depth("40.000000") > 33.0, "{}", leader_depth("40.000000"));
    let svg = read(&dir.join("depth.svg"));
    assert!(
        svg.contains("depth (m)") && svg.contains("AUV5"),
        "the depth figure names its axis and vehicles"
    );
    let o = shoal(&["view", d]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = read(&dir.join("view.html"));
    let depths = page.matches("\"depth\":[").count();
    assert_eq!(depths, 6, "every vehicle's depths are on the page");
    // A run in the plane: no depth columns, no depth figure.
    let flat = tempdir("depth-flat");
    let f = flat.to_str().unwrap();
    let o = shoal(&[
        "run",
        "scenarios/ocean-formation.toml",
        "--out",
        f,
        "--quiet",
        "--set",
        "duration_s=5",
        "--plot",
    ]);
    assert!(o.status.success());
    assert!(
        read(&flat.join("timeseries.csv"))
            .lines()
            .next()
            .unwrap()
            .ends_with(",err_y_m")
    );
    assert!(!flat.join("depth.svg").exists());
}

/// Depths where the vehicles cannot go, or for vehicles that keep theirs, are refused with
/// the file, line and key (exit 2).
#[test]
fn depths_a_scenario_cannot_have_are_refused_at_their_key() {
    let cases: [(&str, &str, &str, &[&str]); 5] = [
        // A path in depth for vehicles in the plane.
        (
            "\nheave = true",
            "\nheave = false",
            "destination",
            &["`leader.destination` asks for a depth", "vehicle.heave = true"],
        ),
        (
            "model = \"bluerov2\"",
            "model = \"cybership2\"",
            "heave",
            &["CyberShip II", "no depth to control"],
        ),
        (
            "max_depth_m = 100.0",
            "max_depth_m = 250.0",
            "max_depth_m",
            &["reaches the sea floor", "200 m"],
        ),
        (
            "max_depth_m = 100.0",
            "max_depth_m = 55.0",
            "max_depth_m",
            &["Leader is to reach depth 60 m", "[0, 55] m"],
        ),
        (
            "destination = [37.5, 44.0, 60.0]",
            "destination = [37.5, 44.0, -4.0]",
            "destination",
            &["out of range", "depth: 0 ≤ x ≤ 11000"],
        ),
    ];
    refused_at_their_key("depth-bad", "depth-formation.toml", &cases);
}

/// Each case (text replaced, by what, the key whose line the error names, what it says) of
/// the bundled `scenario`, checked by `shoal check`: exit 2 at that key's line.
fn refused_at_their_key(name: &str, scenario: &str, cases: &[(&str, &str, &str, &[&str])]) {
    let dir = tempdir(name);
    // Its files named from the repository, so that the cases may lie elsewhere.
    let root = repo().display().to_string();
    let base = read(&repo().join("scenarios").join(scenario)).replace("\"../", &format!("\"{root}/"));
    for (i, (from, to, key, says)) in cases.iter().enumerate() {
        assert!(base.contains(from), "{from}");
        let text = base.replacen(from, to, 1);
        let path = dir.join(format!("case{i}.toml"));
        std::fs::write(&path, &text).unwrap();
        let o = shoal(&["check", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{to}: {err}");
        let line = text
            .lines()
            .position(|l| l.trim_start().starts_with(key))
            .unwrap()
            + 1;
        assert!(
            err.contains(&format!("case{i}.toml:{line}:")),
            "{to}: the key's line {line}: {err}"
        );
        for s in *says {
            assert!(err.contains(s), "{to}: {s:?} in {err}");
        }
    }
}

/// DPC on the channel's reach in depth layers (scenarios/dpc-channel-depth.toml): the team
/// crosses the wall and dives from 10 m to its slots at 90 m through the 50 m layer as its
/// plans say, and keeps every bound pair's link above `planner.pi_snr_db` throughout;
/// planned alone, the team breaks it for minutes.
#[test]
fn dpc_on_the_channel_keeps_its_links_and_moves_through_its_depth_layers() {
    let sc = scenario("dpc-channel-depth.toml", &[]);
    let (summary, sink) = run(&sc);
    assert!(summary.status.is_ok(), "{:?}", summary.status);
    assert_eq!(summary.feature("pi_broken_s").unwrap(), 0.0);
    let end = sink.agents.iter().filter(|s| s.t_s == sc.duration.as_secs_f64());
    for s in end {
        let (z, _) = s.depth.unwrap();
        assert!((z - 90.0).abs() < 0.5, "agent {} ends at {z} m", s.agent);
    }
    // Some follower holds the middle layer for a while on its way down.
    let at_50 = sink
        .agents
        .iter()
        .filter(|s| s.agent > 0 && (s.depth.unwrap().0 - 50.0).abs() < 0.5)
        .count();
    assert!(at_50 > 20, "{at_50} samples at 50 m");
    let alone = scenario("dpc-channel-depth.toml", &["planner.kind=independent"]);
    let (ind, _) = run(&alone);
    assert!(
        ind.feature("pi_broken_s").unwrap() > 60.0,
        "{:?}",
        ind.feature("pi_broken_s")
    );
}

/// Planning on the channel's reach or in depth, refused where it cannot be made: with the
/// file, line and key, and why (exit 2).
#[test]
fn plans_on_the_channel_or_in_depth_that_cannot_be_made_are_refused() {
    let cases: [(&str, &str, &str, &[&str]); 6] = [
        (
            "pi = \"channel\"",
            "pi = \"channel\"\npi_m = 300.0",
            "pi_m",
            &["takes π from the channel"],
        ),
        (
            "ocean-summer.toml\"\nmodem = \"whoi-psk-5400\"\nfrequency_khz = 25.0\nsource_level_db = 185.0\nbandwidth_khz = 5.0\nbitrate_bps = 5400.0\nmac = \"tdma\"\ntdma_slot_s = 0.16",
            "bernoulli.toml\"\np = 0.0",
            "pi =",
            &["channel.loss = \"snr\""],
        ),
        (
            "depth_layers_m = [10.0, 50.0, 90.0]",
            "depth_layers_m = [10.0, 50.0, 120.0]",
            "depth_layers_m",
            &["120", "0 .. 100 m"],
        ),
        (
            "depth_layers_m = [10.0, 50.0, 90.0]",
            "depth_layers_m = [10.0, 50.0, 50.0]",
            "depth_layers_m",
            &["50 after 50", "increasing"],
        ),
        (
            "depth_layers_m = [10.0, 50.0, 90.0]",
            "depth_layers_m = []",
            "pi =",
            &["give `planner.depth_layers_m`"],
        ),
        (
            "pi = \"channel\"",
            "pi = \"channel\"\npi_graph = \"connected\"",
            "pi_graph",
            &["`designed` or `chain`"],
        ),
    ];
    refused_at_their_key("dpc-channel-bad", "dpc-channel-depth.toml", &cases);
    // Layers for vehicles that keep their depths, in a plan with neither π nor obstacles.
    let layers: [(&str, &str, &str, &[&str]); 1] = [(
        "pi_m = 42.0",
        "depth_layers_m = [5.0, 10.0]",
        "depth_layers_m",
        &["set `vehicle.heave = true`"],
    )];
    refused_at_their_key("dpc-layers-bad", "paper-dpc.toml", &layers);
}

/// On straight lines the mean SNR planning reads is the budget's SL − TL(d) − NL − 10 log10 B
/// (Thorp at the slant range: ns-3's UanPropModelThorp with the `spreading_k` of the file),
/// and nothing beyond the channel's range.
#[test]
fn the_mean_snr_on_straight_lines_is_the_power_budget() {
    use shoal::acoustic::propagation::{noise_psd_db, transmission_loss_db};
    use shoal::acoustic::{Loss, mean_snr::MeanSnr};
    let sc = scenario("battery-formation.toml", &[]);
    let Loss::Snr(s) = &sc.channel.loss else {
        panic!("an SNR channel")
    };
    let m = MeanSnr::new(&sc.channel, None, 100.0).unwrap();
    let d = (300.0f64.powi(2) + 40.0f64.powi(2)).sqrt();
    let nl = noise_psd_db(s.frequency_khz, s.wind_mps, s.shipping) + 10.0 * (s.bandwidth_khz * 1e3).log10();
    let want = s.source_level_db - transmission_loss_db(d, s.frequency_khz, s.spreading_k) - nl;
    assert!((m.snr_db(300.0, 10.0, 50.0) - want).abs() < 1e-9);
    assert_eq!(
        m.snr_db(sc.channel.reach_m() + 1.0, 10.0, 10.0),
        f64::NEG_INFINITY
    );
}

/// Plans in depth layers write each step's depth into plan.csv (`depth_m`, one of the
/// layers'); plans in the plane keep their columns.
#[test]
fn plans_in_depth_write_their_depths() {
    let dir = tempdir("plan-depth");
    let d = dir.to_str().unwrap();
    let o = shoal(&["plan", "scenarios/dpc-channel-depth.toml", "--out", d]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plan = read(&dir.join("plan.csv"));
    let mut lines = plan.lines();
    assert_eq!(lines.next(), Some("round_t_s,agent,step,t_s,x_m,y_m,depth_m"));
    let depths: Vec<f64> = lines
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        depths.iter().all(|z| [10.0, 50.0, 90.0].contains(z)),
        "{depths:?}"
    );
    assert!(depths.contains(&10.0) && depths.contains(&90.0));
    let o = shoal(&["plan", "scenarios/dpc-obstacles.toml", "--out", d]);
    assert!(o.status.success());
    let plan = read(&dir.join("plan.csv"));
    assert_eq!(plan.lines().next(), Some("round_t_s,agent,step,t_s,x_m,y_m"));
}
