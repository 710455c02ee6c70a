//! `shoal view`: the page carries the run's data and the viewer, nothing from the network;
//! a sweep's page lists its runs and links the kept ones. (What the page draws is checked in
//! a real browser by scripts/viewer/browser_test.py, which `.ci/run` runs.)

use crate::{read, repo, shoal, tempdir};

/// The JSON a page carries.
fn data_of(page: &str) -> serde_json::Value {
    let start = page
        .find("data-kind=")
        .and_then(|i| page[i..].find('>').map(|j| i + j + 1))
        .expect("data script");
    let end = start + page[start..].find("</script>").expect("closed");
    serde_json::from_str(&page[start..end]).expect("the data is JSON")
}

#[test]
fn a_run_page_carries_every_agent_at_every_sample_and_needs_no_network() {
    let dir = tempdir("view-run");
    let d = dir.to_str().unwrap();
    let sets = ["--set", "duration_s=30", "--set", "output.receptions=true"];
    assert!(
        shoal(
            &[
                &["run", "scenarios/dpc-obstacles.toml", "--out", d, "--quiet"][..],
                &sets
            ]
            .concat()
        )
        .status
        .success()
    );
    let out = shoal(&["view", d]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let page = read(&dir.join("view.html"));
    for remote in ["http://", "https://", "src=\"", "<link"] {
        assert!(!page.contains(remote), "the page loads nothing: found {remote}");
    }
    let data = data_of(&page);
    let ts = read(&dir.join("timeseries.csv"));
    let rows: Vec<&str> = ts.lines().skip(1).collect();
    let agents = data["agents"].as_array().unwrap();
    let times = data["times"].as_array().unwrap();
    assert_eq!(
        agents.len() * times.len(),
        rows.len(),
        "every row of timeseries.csv is in the page"
    );
    assert_eq!(agents[1]["name"], "AUV1", "names from the scenario");
    // The last row: the last agent at the last time, as 32-bit floats.
    let last: Vec<f64> = rows[rows.len() - 1]
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let x = agents[agents.len() - 1]["x"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    assert!((x - last[2]).abs() < 1e-4, "{x} against {}", last[2]);
    assert_eq!(
        data["obstacles"].as_array().unwrap().len(),
        3,
        "the wall's three boxes"
    );
    assert!(
        data["plans"].as_array().is_some_and(|p| !p.is_empty()),
        "DPC plans"
    );
    assert!(
        data["packets"].as_array().is_some_and(|p| !p.is_empty()),
        "packets from receptions.csv"
    );
}

#[test]
fn a_sweep_page_lists_every_run_and_links_the_kept_ones() {
    let dir = tempdir("view-sweep");
    let sweep = dir.join("s.toml");
    std::fs::write(
        &sweep,
        format!(
            "name = \"s\"\nscenario = \"{}\"\nreplications = 2\nkeep = [\"timeseries.csv\", \"summary.csv\"]\n\
             set = [\"duration_s=10\"]\n[[axes]]\nkey = \"channel.range_m\"\nvalues = [30.0, 100.0]\n",
            repo().join("scenarios/paper-formation.toml").display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    assert!(
        shoal(&[
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet"
        ])
        .status
        .success()
    );
    let o = shoal(&["view", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let data = data_of(&read(&out.join("view.html")));
    assert_eq!(data["rows"].as_array().unwrap().len(), 4);
    let links = data["links"].as_array().unwrap();
    assert!(
        links
            .iter()
            .all(|l| l.as_str().is_some_and(|l| l.ends_with("/view.html")))
    );
    for l in links {
        assert!(out.join(l.as_str().unwrap()).exists(), "{l} written");
    }
}

#[test]
fn a_folder_without_a_run_is_refused_with_exit_2() {
    let dir = tempdir("view-empty");
    let o = shoal(&["view", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("neither a run"));
    // A time series with its header alone: nothing to replay, said, not a broken page.
    std::fs::write(
        dir.join("timeseries.csv"),
        "t_s,agent,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,xhat_m,yhat_m,ref_x_m,ref_y_m,err_x_m,err_y_m\n",
    )
    .unwrap();
    let o = shoal(&["view", dir.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no samples to replay"));
}

/// A run over a sea floor that is not flat (issue 48): the page carries the floor under the
/// tracks (65 × 65 nodes, the grid's depths there) and every agent's depth, for the shading
/// and the side view; over a flat floor it carries none.
#[test]
fn a_run_page_over_a_ridge_carries_the_sea_floor_and_the_depths() {
    let dir = tempdir("view-ridge");
    let d = dir.to_str().unwrap();
    let run = |set: &[&str]| {
        let args = [
            &[
                "run",
                "scenarios/ocean-ridge-swarm.toml",
                "--out",
                d,
                "--quiet",
                "--set",
                "duration_s=20",
            ][..],
            set,
        ]
        .concat();
        assert!(shoal(&args).status.success());
        assert!(shoal(&["view", d]).status.success());
        data_of(&read(&dir.join("view.html")))
    };
    let data = run(&[]);
    let seabed = &data["seabed"];
    assert_eq!(seabed["n"], 65);
    let depth: Vec<f64> = seabed["depth"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(depth.len(), 65 * 65);
    // The ridge's crest (50 m) and the flat floor beside it (200 m) are both under the map.
    let (lo, hi) = depth
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    assert!(lo < 60.0 && hi > 199.0, "{lo} – {hi} m");
    let agents = data["agents"].as_array().unwrap();
    assert!(
        agents
            .iter()
            .all(|a| a["depth_m"].as_f64().is_some_and(|z| (5.0..=45.0).contains(&z)))
    );
    let flat = run(&["--set", "channel.file=\"../channel-models/ocean-summer.toml\""]);
    assert!(flat["seabed"].is_null());
}
