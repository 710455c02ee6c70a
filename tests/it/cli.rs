//! The command line's contract: outputs, determinism, and exit code 2 with a position for
//! bad input.

use crate::{read, shoal, tempdir};

#[test]
fn run_writes_every_output_and_is_byte_identical_for_the_same_seed() {
    let a = tempdir("det-a");
    let b = tempdir("det-b");
    let sc = "scenarios/paper-formation.toml";
    for dir in [&a, &b] {
        let out = shoal(&[
            "run",
            sc,
            "--out",
            dir.to_str().unwrap(),
            "--seed",
            "3",
            "--set",
            "duration_s=60",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    for f in ["summary.csv", "timeseries.csv", "topology.csv"] {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between identical runs"
        );
    }
    let summary = read(&a.join("summary.csv"));
    let header = summary.lines().next().unwrap();
    for col in [
        "scenario",
        "seed",
        "duration_s",
        "agents",
        "events",
        "packets_sent",
        "packets_delivered",
        "pdr",
        "latency_p50_s",
        "latency_p99_s",
        "formation_error_final_m",
        "formation_error_rms_m",
        "settle_time_s",
        "min_separation_m",
        "collisions",
        "estimation_error_final_m",
        "leader_goal_error_m",
    ] {
        assert!(header.split(',').any(|c| c == col), "summary.csv lacks {col}");
    }
    assert!(
        summary
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("paper-formation,3,60,6,")
    );
    assert_eq!(
        read(&a.join("timeseries.csv")).lines().next().unwrap(),
        "t_s,agent,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,xhat_m,yhat_m,ref_x_m,ref_y_m,err_x_m,err_y_m"
    );
    assert_eq!(
        read(&a.join("topology.csv")).lines().next().unwrap(),
        "t_s,edges,components,lambda2,switches"
    );
    let manifest: serde_json::Value = serde_json::from_str(&read(&a.join("manifest.json"))).unwrap();
    assert_eq!(manifest["seed"], 3);
    assert_eq!(manifest["config_sha256"].as_str().unwrap().len(), 64);
    // A different seed changes the jittered beacon times, hence the results.
    let c = tempdir("det-c");
    shoal(&[
        "run",
        sc,
        "--out",
        c.to_str().unwrap(),
        "--seed",
        "4",
        "--set",
        "duration_s=60",
    ]);
    assert_ne!(read(&a.join("timeseries.csv")), read(&c.join("timeseries.csv")));
}

#[test]
fn check_prints_the_house_graph_spectrum_and_bounds() {
    let out = shoal(&["check", "scenarios/paper-formation.toml"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("spectrum: 0.0000, 1.3820, 2.3820, 3.6180, 4.6180"),
        "{text}"
    );
    assert!(text.contains("lambda2 = 1.3820"));
    assert!(text.contains(
        "Theorem 1 on L (the paper's statement, designed graph): eigenvalues 0.0000, 1.3820, 2.3820, 3.6180, 4.6180; spectrum real, so any gamma > 0 converges: gamma = 4 (pass); the paper's sufficient bound max sqrt(2/Re lambda) = 1.2030 (met)"
    ), "{text}");
    // The law as built: kp H, whose smallest eigenvalue 0.160 gives √(2 / (0.3 · 0.160)).
    let built = (2.0f64 / (0.3 * 0.16)).sqrt();
    assert!((built - 6.455).abs() < 0.005, "{built}");
    assert!(text.contains("kp = 0.3): eigenvalues 0.0480, 0.4239, 0.7468, 1.1463, 1.5350; spectrum real, so any gamma > 0 converges: gamma = 4 (pass); the paper's sufficient bound max sqrt(2/Re lambda) = 6.4558 (not met, not needed)"), "{text}");
    // A policy that leaves followers without a path to the leader fails, whatever gamma.
    let out = shoal(&[
        "check",
        "scenarios/policy-lossy.toml",
        "--set",
        "topology.policy=knn",
        "--set",
        "topology.k=1",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("(the graph knn builds at the start: 5 links, 0 of them one way): eigenvalues 0.0000, 0.0000, 0.3000, 0.6000, 0.6000; a follower without a path to the leader (an eigenvalue with Re <= 0): no gamma converges (FAIL)"),
        "{text}"
    );
    assert!(text.contains("estimator delay bound"));
    // Directed: knn on the ocean swarm's lattice builds one-way links, a complex spectrum,
    // and Theorem 1 asks γ above a bound; γ = 0.01 misses it.
    let out = shoal(&[
        "check",
        "scenarios/ocean-swarm.toml",
        "--set",
        "topology.policy=knn",
        "--set",
        "controller.gamma=0.01",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("27 of them one way"), "{text}");
    assert!(
        text.contains("spectrum complex, so gamma > 1.1894 is needed: gamma = 0.01 (FAIL)"),
        "{text}"
    );
    // --run reads a run's summary; a folder without one is bad input.
    let out = shoal(&["check", "scenarios/paper-formation.toml", "--run", "no/such/run"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/run/summary.csv"));
}

/// Writes `body` as a scenario beside the bundled ones' includes and runs `shoal run` on it.
fn run_bad(tag: &str, body: &str) -> (i32, String) {
    let dir = tempdir(tag);
    let path = dir.join("bad.toml");
    std::fs::write(&path, body).unwrap();
    let out = shoal(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    assert!(!dir.join("out/summary.csv").exists(), "no output for bad input");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const GOOD: &str = "name = \"t\"\nduration_s = 10.0\n[leader]\nstart = [0, 0]\ndestination = [5, 0]\n[[followers]]\nstart = [3, 3]\noffset = [1, 1]\n";

#[test]
fn malformed_toml_gives_exit_2_with_the_line() {
    let (code, err) = run_bad("malformed", &format!("{GOOD}[physics\ndt_s = 0.1\n"));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad.toml:9:"), "names line 9: {err}");
    assert!(err.contains("invalid TOML"), "{err}");
}

#[test]
fn unknown_key_gives_exit_2_with_line_column_and_allowed_keys() {
    let (code, err) = run_bad("unknown", &format!("{GOOD}[physics]\ndt_s = 0.1\nd_ts = 0.2\n"));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad.toml:11:1: unknown key `physics.d_ts`"), "{err}");
    assert!(err.contains("allowed here: dt_s"), "{err}");
}

#[test]
fn out_of_range_value_gives_exit_2_with_line_and_range() {
    let (code, err) = run_bad("range", &format!("{GOOD}[physics]\ndt_s = -0.1\n"));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.toml:10:8: `physics.dt_s` = -0.1 is out of range (allowed: 0.000001 ≤ x ≤ 1)"),
        "{err}"
    );
}

#[test]
fn bad_choice_and_bad_override_are_exit_2() {
    let (code, err) = run_bad("choice", &format!("{GOOD}[vehicle]\nmodel = \"submarine\"\n"));
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.toml:10:9")
            && err.contains("allowed: bluerov2, cybership2, remus100, double-integrator"),
        "{err}"
    );
    let out = shoal(&[
        "run",
        "scenarios/paper-formation.toml",
        "--set",
        "controller.kp=fast",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("--set controller.kp=fast: `controller.kp` must be a number")
    );
    let out = shoal(&[
        "run",
        "scenarios/paper-formation.toml",
        "--set",
        "controller.kpp=1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown key `controller.kpp`"));
}

#[test]
fn errors_in_an_included_file_name_that_file() {
    let dir = tempdir("include");
    std::fs::write(dir.join("chan.toml"), "model = \"range-disk\"\nrange_m = -5\n").unwrap();
    let path = dir.join("s.toml");
    std::fs::write(&path, format!("{GOOD}[channel]\nfile = \"chan.toml\"\n")).unwrap();
    let out = shoal(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("chan.toml:2:11: `channel.range_m` = -5 is out of range"),
        "{err}"
    );
}

mod parser_never_panics {
    use proptest::prelude::*;

    use crate::repo;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        // Bad input is an error, never a panic: arbitrary text, and the bundled scenario with
        // a stretch of it replaced by arbitrary text.
        #[test]
        fn arbitrary_text(text in "\\PC{0,400}") {
            let _ = shoal::scenario::load_text(&repo().join("scenarios/x.toml"), &text, &[]);
        }

        #[test]
        fn mutated_scenario(at in 0usize..3000, len in 0usize..40, junk in "[ -~\\n]{0,40}") {
            let base = std::fs::read_to_string(repo().join("scenarios/paper-formation.toml")).unwrap();
            let at = at.min(base.len());
            let end = (at + len).min(base.len());
            if base.is_char_boundary(at) && base.is_char_boundary(end) {
                let text = format!("{}{}{}", &base[..at], junk, &base[end..]);
                let _ = shoal::scenario::load_text(&repo().join("scenarios/x.toml"), &text, &[]);
            }
        }
    }
}

/// One map from outcome to exit code for every command: 0 ok, 1 a run failed, 2 bad input
/// (130, interrupted, is the sweep's, tested with the resume test's signal).
#[test]
fn every_command_follows_the_exit_code_map() {
    let dir = tempdir("exit-map");
    let code = |args: &[&str]| shoal(args).status.code();
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // run: a diverging run is written, with its status, and exits 1.
    let diverged = out("diverged");
    let args = [
        "run",
        "scenarios/paper-formation.toml",
        "--set",
        "estimator.gain=100",
        "--set",
        "physics.dt_s=1",
        "--set",
        "duration_s=20",
        "--out",
        &diverged,
    ];
    assert_eq!(code(&args), Some(1));
    let summary = read(&dir.join("diverged/summary.csv"));
    assert!(summary.contains(",diverged,agent "), "{summary}");
    let ok = out("ok");
    assert_eq!(
        code(&[
            "run",
            "scenarios/paper-formation.toml",
            "--set",
            "duration_s=5",
            "--out",
            &ok
        ]),
        Some(0)
    );
    assert_eq!(
        code(&["run", "scenarios/paper-formation.toml", "--set", "nope=1"]),
        Some(2)
    );
    // plot: no data is bad input; a run's folder draws.
    let empty = out("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_eq!(code(&["plot", &empty]), Some(2));
    assert_eq!(code(&["plot", &ok]), Some(0));
    // merge: folders that are not shards of one sweep are bad input.
    assert_eq!(code(&["merge", &empty, "--out", &out("merged")]), Some(2));
    // plan: a missing map is bad input.
    let missing = out("missing.map");
    assert_eq!(
        code(&["plan", "--map", &missing, "--scen", &missing, "--agents", "2"]),
        Some(2)
    );
}

/// README's first command: `run --plot` draws the run's figures beside its files.
#[test]
fn run_with_plot_draws_the_figures() {
    let dir = tempdir("run-plot");
    let out = dir.join("o");
    let o = shoal(&[
        "run",
        "scenarios/paper-formation.toml",
        "--plot",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "summary.csv",
        "snapshots.png",
        "trajectories.png",
        "trajectories.svg",
        "topology.pdf",
    ] {
        let wanted = !f.ends_with(".pdf") || cfg!(feature = "pdf");
        assert_eq!(out.join(f).exists(), wanted, "{f} (PDF with feature pdf)");
    }
}
