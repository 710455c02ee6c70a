//! Figures: `shoal plot` on a run and on a sweep writes valid, non-empty SVG and PNG files,
//! and the committed paper figures are what the documented commands produce.

use std::path::Path;
use std::process::Command;

use crate::{read, repo, tempdir};

fn shoal(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
        .args(args)
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "shoal {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn check_svg(path: &Path) {
    let text = read(path);
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert!(
        doc.descendants().count() > 50,
        "{} has almost nothing in it",
        path.display()
    );
}

fn check_png(path: &Path) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert!(info.width >= 400 && info.height >= 300);
    let first = &buf[..3];
    assert!(
        buf.chunks(3).filter(|px| *px != first).count() > 1000,
        "{} is blank",
        path.display()
    );
}

#[test]
fn plot_of_the_paper_formation_run_writes_every_figure() {
    let dir = tempdir("plot-run");
    let d = dir.to_str().unwrap();
    shoal(&["run", "scenarios/paper-formation.toml", "--out", d]);
    shoal(&["plot", d]);
    for stem in [
        "trajectories",
        "snapshots",
        "tracking_error_x",
        "tracking_error_y",
        "topology",
        "latency",
    ] {
        check_svg(&dir.join(format!("{stem}.svg")));
        check_png(&dir.join(format!("{stem}.png")));
    }
}

#[test]
fn plot_of_a_sweep_writes_metric_figures() {
    let dir = tempdir("plot-sweep");
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        format!(
            "name = \"s\"\nscenario = \"{}\"\nreplications = 3\nset = [\"duration_s=30\"]\n[[axes]]\nkey = \"channel.p\"\nvalues = [0.0, 0.3, 0.6]\n[[axes]]\nkey = \"topology.policy\"\nvalues = [\"fixed\", \"knn\"]\n",
            repo().join("scenarios/policy-lossy.toml").display()
        ),
    )
    .unwrap();
    let out = dir.join("out");
    shoal(&[
        "sweep",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    shoal(&["plot", out.to_str().unwrap()]);
    for m in ["formation_error_final_m", "pdr"] {
        check_svg(&out.join(format!("sweep_{m}.svg")));
        check_png(&out.join(format!("sweep_{m}.png")));
    }
    assert!(read(&out.join("sweep_pdr.svg")).contains("topology.policy = knn"));
}

#[test]
fn the_committed_trajectory_figure_is_what_the_documented_command_makes() {
    let dir = tempdir("plot-regen");
    let d = dir.to_str().unwrap();
    shoal(&["run", "scenarios/paper-formation.toml", "--out", d]);
    shoal(&["plot", d]);
    let committed = repo().join("results/paper/formation/trajectories.svg");
    assert_eq!(
        read(&dir.join("trajectories.svg")),
        read(&committed),
        "regenerate with bash results/paper/make.sh"
    );
    assert_eq!(
        read(&dir.join("summary.csv")),
        read(&repo().join("results/paper/formation/summary.csv"))
    );
}
