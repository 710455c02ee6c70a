//! `shoal tl` on the bundled oceans (issue 27): its files and columns, its refusals, and
//! golden TL values in `tests/golden/tl.csv`, so that a change to the tracer that moves a
//! number fails until re-blessed on purpose (`SHOAL_BLESS=1 cargo test ocean`).

use shoal::acoustic::Cause;
use shoal::scenario;
use std::process::Command;

use crate::{read, repo, shoal, tempdir};

const CASES: [(&str, &str, &str, &str); 3] = [
    ("ocean-shallow-sand", "20", "10,50,90", "500,1000,2000,5000"),
    ("ocean-munk", "1000", "200,1000,3000", "5000,20000,40000,60000"),
    ("ocean-summer", "20", "10,50,150", "200,500,1000,3000"),
];

fn tl(channel: &str, zs: &str, depths: &str, ranges: &str, out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shoal"))
        .arg("tl")
        .arg(repo().join("channel-models").join(format!("{channel}.toml")))
        .args([
            "--source-depth",
            zs,
            "--receiver-depths",
            depths,
            "--ranges",
            ranges,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn tl_writes_its_tables_and_figures_and_matches_the_golden_values() {
    let dir = tempdir("tl");
    let mut golden = String::from("channel,source_depth_m,receiver_depth_m,range_m,tl_db,first_arrival_s\n");
    for (channel, zs, depths, ranges) in CASES {
        let out = dir.join(channel);
        let o = tl(channel, zs, depths, ranges, &out);
        assert!(
            o.status.success(),
            "{channel}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        for f in [
            "tl.csv",
            "arrivals.csv",
            "tl_field.png",
            "tl_range.svg",
            "tl_range.pdf",
        ] {
            let wanted = !f.ends_with(".pdf") || cfg!(feature = "pdf");
            assert_eq!(
                out.join(f).exists(),
                wanted,
                "{channel}: {f} (PDF with feature pdf)"
            );
        }
        let table = read(&out.join("tl.csv"));
        let mut lines = table.lines();
        assert_eq!(
            lines.next().unwrap(),
            "source_depth_m,receiver_depth_m,range_m,tl_db,first_arrival_s,strongest_arrival_s,arrivals"
        );
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            golden += &format!("{channel},{},{},{},{},{}\n", f[0], f[1], f[2], f[3], f[4]);
        }
        let arrivals = read(&out.join("arrivals.csv"));
        assert!(arrivals.starts_with(
            "receiver_depth_m,range_m,delay_s,amplitude_db,phase_rad,launch_deg,arrival_deg,surface_bounces,bottom_bounces\n"
        ));
    }
    let path = repo().join("tests/golden/tl.csv");
    if std::env::var_os("SHOAL_BLESS").is_some() {
        std::fs::write(&path, &golden).unwrap();
    }
    assert_eq!(
        read(&path),
        golden,
        "TL through the bundled oceans moved: if intended, `SHOAL_BLESS=1 cargo test ocean` and say why in the commit"
    );
}

#[test]
fn tl_refuses_what_is_outside_the_water_or_malformed() {
    let dir = tempdir("tl-bad");
    for (zs, depths, ranges, want) in [
        ("150", "10", "100,200", "--source-depth 150"),
        ("20", "10,120", "100,200", "outside the water"),
        ("20", "10", "5000:100:3", "--ranges"),
        ("20", "10", "0,100", "--ranges"),
    ] {
        let o = tl("ocean-shallow-sand", zs, depths, ranges, &dir.join("o"));
        assert_eq!(o.status.code(), Some(2), "{zs} {depths} {ranges}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(want),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // An ocean table with a typo, and a profile that does not reach the seabed.
    for (table, want) in [
        (
            "depth_m = 100.0\nsound_speed = \"munk\"\nbottm = \"rigid\"\n",
            "unknown key `ocean.bottm`",
        ),
        (
            "depth_m = 100.0\nsound_speed = [[0.0, 1500.0], [50.0, 1500.0]]\n",
            "must start at depth 0 and end at `depth_m` = 100",
        ),
    ] {
        let file = dir.join("c.toml");
        std::fs::write(&file, format!("frequency_khz = 10.0\n[ocean]\n{table}")).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
            .arg("tl")
            .arg(&file)
            .args([
                "--source-depth",
                "20",
                "--receiver-depths",
                "10",
                "--ranges",
                "100,200",
                "--out",
            ])
            .arg(dir.join("o"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(want),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // Rays need the power model.
    let e = shoal::scenario::load(
        &repo().join("scenarios/ocean-summer-swarm.toml"),
        &["channel.loss=\"none\"".to_string()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("needs the power model"), "{e}");
}

/// A run through the summer ocean takes each link's loss and delay from the rays: it is
/// deterministic, and differs from the straight-line model on the same nodes.
#[test]
fn a_run_through_the_ocean_uses_the_rays() {
    let set = ["duration_s=120", "nodes.count=12"];
    let rays = crate::scenario("ocean-summer-swarm.toml", &set);
    assert!(rays.ocean.is_some());
    let (a, _) = crate::run(&rays);
    let (b, _) = crate::run(&rays);
    assert_eq!(a.status, shoal::metrics::RunStatus::Ok, "{}", a.error);
    assert_eq!((a.packets_delivered, a.lost), (b.packets_delivered, b.lost));
    let thorp = crate::scenario(
        "ocean-summer-swarm.toml",
        &[set[0], set[1], "channel.propagation=\"thorp\""],
    );
    assert!(thorp.ocean.is_none());
    let (t, _) = crate::run(&thorp);
    assert_eq!(
        a.packets_sent + a.lost[Cause::Range],
        t.packets_sent + t.lost[Cause::Range],
        "the same attempts"
    );
    assert_ne!(
        (a.packets_delivered, a.latency_p50_s.to_bits()),
        (t.packets_delivered, t.latency_p50_s.to_bits()),
        "rays and straight lines give the same links"
    );
    // Every agent must be inside the water.
    let e = shoal::scenario::load(
        &repo().join("scenarios/ocean-summer-swarm.toml"),
        &["nodes.depth_m=[150.0, 250.0]".to_string()],
    )
    .unwrap_err();
    assert!(e.to_string().contains("inside the water"), "{e}");
}

/// `shoal run` of a short summer-ocean run with `receptions.csv`; returns its rows.
fn receptions(dir: &std::path::Path, set: &[&str]) -> Vec<Vec<String>> {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_shoal"));
    cmd.arg("run")
        .arg(repo().join("scenarios/ocean-summer-swarm.toml"))
        .args(["--out"])
        .arg(dir);
    for s in ["duration_s=60", "nodes.count=12", "output.receptions=true"]
        .iter()
        .chain(set)
    {
        cmd.args(["--set", s]);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = read(&dir.join("receptions.csv"));
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "from,to,sent_s,start_s,end_s,outcome,delay_spread_s"
    );
    lines.map(|l| l.split(',').map(String::from).collect()).collect()
}

/// Every reception through the ocean records the RMS delay spread of its arrivals: multipath
/// spreads them by up to tens of milliseconds in 200 m of water over 2 km; straight lines
/// have one path, so 0.
#[test]
fn receptions_record_their_delay_spread() {
    let dir = tempdir("spread");
    let rays = receptions(&dir.join("rays"), &[]);
    let spreads: Vec<f64> = rays.iter().map(|r| r[6].parse().unwrap()).collect();
    assert!(spreads.len() > 100, "{} receptions", spreads.len());
    assert!(spreads.iter().all(|&s| (0.0..0.2).contains(&s)), "{spreads:?}");
    let positive = spreads.iter().filter(|&&s| s > 1e-4).count();
    assert!(
        positive * 2 > spreads.len(),
        "{positive} of {} spread",
        spreads.len()
    );
    let thorp = receptions(&dir.join("thorp"), &["channel.propagation=\"thorp\""]);
    assert!(thorp.iter().all(|r| r[6] == "0.000000000"));
}

/// Fading draws a gain per packet and link: the same seed gives the same receptions; the same
/// attempts are made, and Rayleigh fading loses some that the mean power delivers and
/// delivers some that it loses; Rician fading with a large K is nearly none.
#[test]
fn fading_is_seeded_and_changes_the_outcomes() {
    let dir = tempdir("fading");
    let outcomes = |rows: Vec<Vec<String>>| -> std::collections::BTreeMap<String, bool> {
        rows.into_iter()
            .map(|r| (format!("{},{},{}", r[0], r[1], r[2]), r[5] == "delivered"))
            .collect()
    };
    let plain = outcomes(receptions(&dir.join("none"), &[]));
    let faded = outcomes(receptions(&dir.join("a"), &["channel.fading=\"rayleigh\""]));
    assert_eq!(
        faded,
        outcomes(receptions(&dir.join("b"), &["channel.fading=\"rayleigh\""]))
    );
    assert_eq!(
        plain.keys().collect::<Vec<_>>(),
        faded.keys().collect::<Vec<_>>(),
        "the same attempts"
    );
    let flips = |other: &std::collections::BTreeMap<String, bool>, to: bool| {
        plain.iter().filter(|(k, d)| **d != to && other[*k] == to).count()
    };
    let (lost, saved) = (flips(&faded, false), flips(&faded, true));
    assert!(lost > 0 && saved > 0, "{lost} lost, {saved} saved by fading");
    let rician = outcomes(receptions(
        &dir.join("k"),
        &["channel.fading=\"rician\"", "channel.rician_k=1000"],
    ));
    let changed = flips(&rician, false) + flips(&rician, true);
    assert!(
        changed * 4 < lost + saved,
        "K = 1000 is nearly no fading: {changed} changed against {} under Rayleigh",
        lost + saved
    );
    for (set, want) in [
        (&["channel.fading=\"rician\""][..], "channel.rician_k"),
        (
            &["channel.fading=\"rician\"", "channel.rician_k=-1"][..],
            "channel.rician_k",
        ),
        (&["channel.fading=\"ricean\""][..], "channel.fading"),
    ] {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let e = shoal::scenario::load(&repo().join("scenarios/ocean-summer-swarm.toml"), &set).unwrap_err();
        assert!(e.to_string().contains(want), "{e}");
    }
}

/// `[ocean] bathymetry` (issue 48): a seabed flat at `depth_m` is the flat ocean, byte for byte;
/// bad points are refused at the key with their line; a run over it loads, and refuses a
/// vehicle below the seabed under its start.
#[test]
fn a_bathymetry_is_read_flat_as_flat_and_refused_where_it_cannot_be() {
    let dir = tempdir("bathymetry");
    let sand = read(&repo().join("channel-models/ocean-shallow-sand.toml"));
    let with = |name: &str, points: &str| {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, format!("{sand}bathymetry = {points}\n")).unwrap();
        path
    };
    let run_tl = |channel: &std::path::Path, out: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
            .arg("tl")
            .arg(channel)
            .args([
                "--source-depth",
                "20",
                "--receiver-depths",
                "10,50,90",
                "--ranges",
                "100:5000:50",
                "--out",
            ])
            .arg(dir.join(out))
            .output()
            .unwrap();
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let flat = with("flat", "[[0.0, 100.0], [3000.0, 100.0]]");
    assert_eq!(run_tl(&flat, "flat").0, Some(0));
    assert_eq!(
        run_tl(&repo().join("channel-models/ocean-shallow-sand.toml"), "plain").0,
        Some(0)
    );
    assert_eq!(read(&dir.join("flat/tl.csv")), read(&dir.join("plain/tl.csv")));
    assert_eq!(
        read(&dir.join("flat/arrivals.csv")),
        read(&dir.join("plain/arrivals.csv"))
    );
    for (name, points, want) in [
        (
            "deeper",
            "[[0.0, 100.0], [3000.0, 120.0]]",
            "`ocean.bathymetry[1]` = [3000, 120] is out of range",
        ),
        (
            "backwards",
            "[[0.0, 100.0], [3000.0, 80.0], [2000.0, 60.0]]",
            "`ocean.bathymetry[2]`",
        ),
        ("late", "[[10.0, 100.0], [3000.0, 80.0]]", "`ocean.bathymetry[0]`"),
        ("one", "[[0.0, 100.0]]", "at least 2"),
        (
            "shallow-source",
            "[[0.0, 15.0], [3000.0, 80.0]]",
            "--source-depth 20: allowed 0 < z < 15",
        ),
    ] {
        let (code, err) = run_tl(&with(name, points), name);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(err.contains(want), "{name}: {err}");
        if name != "shallow-source" {
            let line = sand.lines().count() + 1;
            assert!(err.contains(&format!("{name}.toml:{line}:")), "{name}: {err}");
        }
    }
    // A run over the section (along x) loads; a vehicle below the seabed under its start
    // (53 m at x = 4.9 km) is refused there.
    let upslope = format!(
        "channel.file=\"{}\"",
        repo().join("channel-models/ocean-upslope.toml").display()
    );
    let formation = repo().join("scenarios/ocean-formation.toml");
    scenario::load(&formation, std::slice::from_ref(&upslope)).unwrap();
    let below = [
        upslope,
        "leader.start=[4900.0, 20.0]".into(),
        "leader.depth_m=60.0".into(),
    ];
    let e = scenario::load(&formation, &below).unwrap_err();
    assert!(
        matches!(e.kind(), shoal::scenario::ErrorKind::Conflict { key, .. } if key == "channel.ocean.bathymetry"),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("0 < depth < 53 m (the seabed under its start (4900, 20))"),
        "{e}"
    );
}

/// `bathymetry = "FILE.csv"` (issue 48): the bundled ridge is the formula
/// scripts/bathymetry/make-grids.py writes; a grid with a bad row is refused by `shoal run`
/// with its file, line and column (exit 2), and a node placed below the ridge is refused.
#[test]
fn a_grid_bathymetry_is_read_and_refused_where_it_is_bad() {
    let ridge = repo().join("scenarios/ocean-ridge-swarm.toml");
    let sc = scenario::load(&ridge, &[]).unwrap();
    let o = sc.ocean.as_ref().unwrap();
    let g = o.grid.as_ref().unwrap();
    assert_eq!((g.nx, g.ny, g.dx, g.dy), (41, 41, 50.0, 50.0));
    let formula = |x: f64| 200.0 - 150.0 * (-((x - 1000.0) / 150.0f64).powi(2)).exp();
    for x in [0.0, 950.0, 1000.0, 1250.0] {
        // At the nodes, the formula to the file's three decimals.
        let at = o.floor_at(x, 700.0);
        assert!((at - formula(x)).abs() < 1e-3, "{x}: {at}");
    }
    // Between them, the line between the nodes either side.
    let between = 0.4 * formula(1200.0) + 0.6 * formula(1250.0);
    assert!((o.floor_at(1230.0, 712.5) - between).abs() < 1e-3);
    // A grid flat at `depth_m` is the flat ocean itself: the same ocean as ocean-summer's.
    let flat_dir = tempdir("flat-grid");
    let flat: String = std::iter::once("x_m,y_m,depth_m\n".to_string())
        .chain((0..4).map(|n| format!("{},{},200\n", n % 2 * 100, n / 2 * 100)))
        .collect();
    std::fs::write(flat_dir.join("flat.csv"), flat).unwrap();
    let channel = read(&repo().join("channel-models/ocean-ridge.toml")).replace("ridge.csv", "flat.csv");
    std::fs::write(flat_dir.join("ocean-flat.toml"), channel).unwrap();
    let set = |file: &std::path::Path| vec![format!("channel.file=\"{}\"", file.display())];
    let over_flat_grid = scenario::load(&ridge, &set(&flat_dir.join("ocean-flat.toml"))).unwrap();
    let summer = scenario::load(&ridge, &set(&repo().join("channel-models/ocean-summer.toml"))).unwrap();
    assert_eq!(over_flat_grid.ocean, summer.ocean);
    let deep = scenario::load(&ridge, &["nodes.depth_m=[5.0, 120.0]".into()]).unwrap_err();
    assert!(deep.to_string().contains("the seabed under its start"), "{deep}");
    let dir = tempdir("grid");
    std::fs::write(
        dir.join("g.csv"),
        "x_m,y_m,depth_m\n0,0,200\n2000,0,200\n0,2000,200\n2000,2000,-3\n",
    )
    .unwrap();
    let channel = read(&repo().join("channel-models/ocean-ridge.toml")).replace("ridge.csv", "g.csv");
    std::fs::write(dir.join("ocean-bad.toml"), channel).unwrap();
    let set = format!("channel.file=\"{}\"", dir.join("ocean-bad.toml").display());
    let out = dir.join("out");
    let o = shoal(&[
        "run",
        ridge.to_str().unwrap(),
        "--set",
        &set,
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("g.csv:5:11") && err.contains("`depth_m` = -3 is out of range"),
        "{err}"
    );
    // `shoal tl` traces one section of a grid: without --from and --bearing it says so; a
    // section of it over flat floor (west of the ridge, the grid's edge continuing) traces as
    // the flat summer ocean itself, byte for byte; one across the ridge casts its shadow.
    let tl = |channel: &str, extra: &[&str], out: &str| {
        let o = shoal_tl(
            &repo().join(channel),
            "10,40",
            "100:1900:19",
            extra,
            &dir.join(out),
        );
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let (code, err) = tl("channel-models/ocean-ridge.toml", &[], "tl");
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("`shoal tl` traces one section") && err.contains("--from X,Y --bearing DEG"),
        "{err}"
    );
    let west = ["--from", "300,700", "--bearing", "180"];
    assert_eq!(tl("channel-models/ocean-ridge.toml", &west, "west").0, Some(0));
    assert_eq!(tl("channel-models/ocean-summer.toml", &[], "summer").0, Some(0));
    assert_eq!(read(&dir.join("west/tl.csv")), read(&dir.join("summer/tl.csv")));
    let east = ["--from", "300,700", "--bearing", "0"];
    assert_eq!(tl("channel-models/ocean-ridge.toml", &east, "east").0, Some(0));
    let tl_at = |out: &str| -> Vec<f64> {
        read(&dir.join(out).join("tl.csv"))
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(1) == Some("40"))
            .map(|l| l.split(',').nth(3).unwrap().parse().unwrap_or(f64::INFINITY))
            .collect()
    };
    // 1.9 km east, past the crest at 0.7 km: the deep receiver loses more than over flat water.
    let (flat, ridge) = (tl_at("summer"), tl_at("east"));
    assert!(
        ridge.last().unwrap() > flat.last().unwrap(),
        "{ridge:?} against {flat:?}"
    );
}

/// `shoal tl --write-env DIR` writes Bellhop's files for the request (the upslope's with their
/// .bty) and traces nothing; scripts/bellhop/compare.py runs Bellhop on exactly these.
#[test]
fn tl_writes_bellhops_own_files_for_a_request() {
    let dir = tempdir("write-env");
    let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .arg("tl")
        .arg(repo().join("channel-models/ocean-upslope.toml"))
        .args([
            "--source-depth",
            "20",
            "--receiver-depths",
            "10,45",
            "--ranges",
            "100,8000",
            "--write-env",
        ])
        .arg(dir.join("env"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let mut files: Vec<String> = std::fs::read_dir(dir.join("env"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "ocean-upslope-arrivals.bty",
            "ocean-upslope-arrivals.env",
            "ocean-upslope.bty",
            "ocean-upslope.env"
        ]
    );
    let env = read(&dir.join("env/ocean-upslope.env"));
    assert!(
        env.contains("'A*' 0.0\n200 1600 0.0 1.6 0.5 /") && env.contains("'IG'"),
        "{env}"
    );
    assert!(read(&dir.join("env/ocean-upslope-arrivals.env")).contains("'AG'"));
    assert_eq!(
        read(&dir.join("env/ocean-upslope.bty")),
        "'L'\n3\n0 200\n5 50\n10 50\n"
    );
}

/// `shoal tl --bellhop ENV` (issue 48): the environment `--write-env` wrote traces to the same
/// tables as the channel file it came from, request and all; an option shoal does not model
/// is refused at its line and column (exit 2), and --bellhop stands alone.
#[test]
fn tl_reads_bellhops_own_files_back() {
    let dir = tempdir("read-env");
    let tl = |args: &[&str]| {
        let o = shoal(&[&["tl"][..], args].concat());
        (o.status.code(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let channel = repo().join("channel-models/ocean-upslope.toml");
    let channel = channel.to_str().unwrap();
    let request = [
        "--source-depth",
        "20",
        "--receiver-depths",
        "10,45",
        "--ranges",
        "500,1000,4000",
    ];
    let path = |p: &str| dir.join(p).to_str().unwrap().to_string();
    let (env, a, b) = (path("env"), path("a"), path("b"));
    assert_eq!(
        tl(&[&[channel][..], &request, &["--write-env", &env]].concat()).0,
        Some(0)
    );
    assert_eq!(
        tl(&[&[channel][..], &request, &["--out", &a]].concat()).0,
        Some(0)
    );
    let env_file = path("env/ocean-upslope.env");
    let (code, err) = tl(&["--bellhop", &env_file, "--out", &b]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(read(&dir.join("a/tl.csv")), read(&dir.join("b/tl.csv")));
    assert_eq!(
        read(&dir.join("a/arrivals.csv")),
        read(&dir.join("b/arrivals.csv"))
    );
    let bad = read(&dir.join("env/ocean-upslope.env")).replace("'CVWT'", "'CVW '");
    std::fs::write(dir.join("env/bad.env"), bad).unwrap();
    let (code, err) = tl(&["--bellhop", &path("env/bad.env"), "--out", &b]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("bad.env:4:5") && err.contains("Thorp"), "{err}");
    let (code, err) = tl(&["--bellhop", &env_file, "--source-depth", "30", "--out", &b]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("cannot be used with"), "{err}");
}

/// `shoal tl --mode`: Bellhop's three sums; a coherent TL swings around the incoherent one,
/// an unknown mode is refused (exit 2), and `--write-env` names the mode's run type.
#[test]
fn tl_sums_arrivals_in_the_mode_asked_for() {
    let dir = tempdir("tl-mode");
    let tl_in = |mode: &str, out: &str| {
        Command::new(env!("CARGO_BIN_EXE_shoal"))
            .arg("tl")
            .arg(repo().join("channel-models/ocean-shallow-sand.toml"))
            .args([
                "--source-depth",
                "20",
                "--receiver-depths",
                "50",
                "--ranges",
                "100:5000:50",
                "--mode",
                mode,
            ])
            .args(if out == "env" {
                vec!["--write-env"]
            } else {
                vec!["--out"]
            })
            .arg(dir.join(out))
            .output()
            .unwrap()
    };
    let tl_db = |out: &str| -> Vec<f64> {
        read(&dir.join(out).join("tl.csv"))
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
            .collect()
    };
    for mode in ["coherent", "incoherent", "semicoherent"] {
        assert_eq!(tl_in(mode, mode).status.code(), Some(0), "{mode}");
    }
    let (c, i, s) = (tl_db("coherent"), tl_db("incoherent"), tl_db("semicoherent"));
    let mean = |v: &[f64], w: &[f64]| v.iter().zip(w).map(|(a, b)| a - b).sum::<f64>() / v.len() as f64;
    assert!(
        c.iter().zip(&i).any(|(a, b)| (a - b).abs() > 3.0),
        "coherent TL has its interference"
    );
    assert!(
        mean(&c, &i).abs() < 3.0 && mean(&s, &i).abs() < 3.0,
        "{} {}",
        mean(&c, &i),
        mean(&s, &i)
    );
    assert_ne!(s, i);
    assert_eq!(tl_in("bogus", "bogus").status.code(), Some(2));
    assert_eq!(tl_in("coherent", "env").status.code(), Some(0));
    assert!(read(&dir.join("env/ocean-shallow-sand.env")).contains("'CG'"));
}

/// `[[ocean.profiles]]` (issue 48): water that changes with range. Profiles all alike are
/// the one profile; `sound_speed` beside them, or ranges that do not increase, are refused at
/// the key with file and line (exit 2). ocean-front.toml's water is summer water out to
/// 2 km: `shoal tl` there gives ocean-summer.toml's numbers byte for byte, and beyond the
/// front its own.
#[test]
fn water_that_changes_with_range_is_read_and_refused_where_it_cannot_be() {
    let dir = tempdir("profiles");
    let front = read(&repo().join("channel-models/ocean-front.toml"));
    let write = |name: &str, text: String| {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let summer_rows = "sound_speed = [[0.0, 1520.0], [50.0, 1490.0], [200.0, 1490.0]]";
    let alike = write(
        "alike",
        front.replace("[[0.0, 1495.0], [200.0, 1498.0]]", &summer_rows[14..]),
    );
    let formation = repo().join("scenarios/ocean-formation.toml");
    let load = |channel: &std::path::Path| {
        scenario::load(&formation, &[format!("channel.file=\"{}\"", channel.display())])
    };
    let summer = load(&repo().join("channel-models/ocean-summer.toml")).unwrap();
    assert_eq!(load(&alike).unwrap().ocean, summer.ocean);
    let both = write(
        "both",
        front.replace("[ocean]\n", &format!("[ocean]\n{summer_rows}\n")),
    );
    let backwards = write("backwards", front.replace("range_m = 3000.0", "range_m = 1000.0"));
    for (path, key, line) in [
        (&both, "`sound_speed` and `[[profiles]]`", 21),
        (&backwards, "range_m", 34),
    ] {
        let set = format!("channel.file=\"{}\"", path.display());
        let out = dir.join("out");
        let o = shoal(&[
            "run",
            formation.to_str().unwrap(),
            "--set",
            &set,
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        let name = path.file_name().unwrap().to_string_lossy();
        assert!(
            err.contains(key) && err.contains(&format!("{name}:{line}:")),
            "{err}"
        );
    }
    let tl = |channel: &str, out: &str| {
        let o = shoal_tl(
            &repo().join(channel),
            "10,50,150",
            "200:6000:30",
            &[],
            &dir.join(out),
        );
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        read(&dir.join(out).join("tl.csv"))
            .lines()
            .skip(1)
            .map(|l| {
                (
                    l.split(',').nth(2).unwrap().parse::<f64>().unwrap(),
                    l.to_string(),
                )
            })
            .collect::<Vec<_>>()
    };
    let (in_front, in_summer) = (
        tl("channel-models/ocean-front.toml", "front"),
        tl("channel-models/ocean-summer.toml", "summer"),
    );
    for ((r, a), (_, b)) in in_front.iter().zip(&in_summer) {
        if *r < 2000.0 {
            assert_eq!(a, b);
        } else if *r > 3000.0 {
            assert_ne!(a, b);
        }
    }
}

/// Profiles placed at `x_m, y_m` (issue 48): `shoal tl` needs a plane through them (exit 2
/// without, naming --from), traces one with it, and a run loads them; an entry with a
/// `range_m` among placed ones is refused at its key.
#[test]
fn profiles_placed_in_the_plane_need_a_plane_and_are_read() {
    let dir = tempdir("placed");
    let front = read(&repo().join("channel-models/ocean-front.toml"));
    let placed = front
        .replace("range_m = 0.0", "x_m = 0.0\ny_m = 0.0")
        .replace("range_m = 2000.0", "x_m = 2000.0\ny_m = 0.0")
        .replace("range_m = 3000.0", "x_m = 3000.0\ny_m = 500.0");
    let path = dir.join("placed.toml");
    std::fs::write(&path, &placed).unwrap();
    let tl = |extra: &[&str]| shoal_tl(&path, "10,50", "200:4000:20", extra, &dir.join("tl"));
    let o = tl(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--from X,Y --bearing DEG"));
    let o = tl(&["--from", "0,0", "--bearing", "0"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&dir.join("tl/tl.csv")).lines().count(), 41);
    let formation = repo().join("scenarios/ocean-formation.toml");
    let set = |p: &std::path::Path| vec![format!("channel.file=\"{}\"", p.display())];
    let sc = scenario::load(&formation, &set(&path)).unwrap();
    assert_eq!(sc.ocean.unwrap().placed.unwrap().points.len(), 3);
    let mixed = dir.join("mixed.toml");
    std::fs::write(
        &mixed,
        placed.replacen("x_m = 2000.0\ny_m = 0.0", "range_m = 2000.0", 1),
    )
    .unwrap();
    let e = scenario::load(&formation, &set(&mixed)).unwrap_err().to_string();
    assert!(e.contains("x_m") && e.contains("mixed.toml:"), "{e}");
}

/// `shoal tl CHANNEL` from a source at 20 m to `depths` over `ranges`, with `extra`, into `out`.
fn shoal_tl(
    channel: &std::path::Path,
    depths: &str,
    ranges: &str,
    extra: &[&str],
    out: &std::path::Path,
) -> std::process::Output {
    let (channel, out) = (channel.to_str().unwrap(), out.to_str().unwrap());
    let request = [
        "tl",
        channel,
        "--source-depth",
        "20",
        "--receiver-depths",
        depths,
        "--ranges",
        ranges,
    ];
    shoal(&[&request[..], extra, &["--out", out]].concat())
}
