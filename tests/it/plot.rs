//! Figures: `shoal plot` on a run and on a sweep writes valid, non-empty SVG and PNG files
//! that a reader can read (no text over other text, one legend), and the committed paper
//! figures are what the documented commands produce.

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

/// A text element's box (x0, y0, x1, y1) in pixels and its text. The width is estimated at
/// half the font size per character, less than DejaVu Sans takes, so that a box found
/// overlapping surely does.
fn text_boxes(doc: &roxmltree::Document<'_>) -> Vec<([f64; 4], String)> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            let num = |a: &str| n.attribute(a).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
            let (x, y, size) = (num("x"), num("y"), num("font-size"));
            let text = n.text().unwrap_or("").trim().to_string();
            let w = 0.5 * size * text.chars().count() as f64;
            let (x0, x1) = match n.attribute("text-anchor") {
                Some("middle") => (x - w / 2.0, x + w / 2.0),
                Some("end") => (x - w, x),
                _ => (x, x + w),
            };
            let (y0, y1) = match n.attribute("dy") {
                Some("0.76em") => (y, y + size),
                Some("0.5ex") => (y - size / 2.0, y + size / 2.0),
                _ => (y - size, y),
            };
            // A rotated label (the y axis') runs along the vertical.
            let b = if n.attribute("transform").is_some_and(|t| t.starts_with("rotate")) {
                [x, y - w / 2.0, x + size, y + w / 2.0]
            } else {
                [x0, y0, x1, y1]
            };
            (b, text)
        })
        .filter(|(_, t)| !t.is_empty())
        .collect()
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
    let boxes = text_boxes(&doc);
    for (i, (a, ta)) in boxes.iter().enumerate() {
        for (b, tb) in &boxes[i + 1..] {
            let overlap = a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
            assert!(!overlap, "{}: \"{ta}\" runs into \"{tb}\"", path.display());
        }
    }
}

/// Each of `names` (legend entries) written at most once: one legend per figure.
fn one_legend(path: &Path, names: &[&str]) {
    let text = read(path);
    let doc = roxmltree::Document::parse(&text).unwrap();
    let boxes = text_boxes(&doc);
    for name in names {
        let n = boxes.iter().filter(|(_, t)| t == name).count();
        assert!(
            n <= 1,
            "{}: the legend entry {name} is written {n} times",
            path.display()
        );
    }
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
    let agents = ["leader", "AUV1", "AUV2", "AUV3", "AUV4", "AUV5"];
    one_legend(&dir.join("snapshots.svg"), &agents);
    one_legend(&dir.join("trajectories.svg"), &agents);
    let snapshots = read(&dir.join("snapshots.svg"));
    assert!(
        snapshots.contains("desired position"),
        "the snapshots' crosses are explained"
    );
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
    // Every figure of the sweep, the heatmaps too.
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            check_svg(&p);
        }
    }
    assert!(read(&out.join("sweep_pdr.svg")).contains("topology.policy = knn"));
    // Axes named with their unit.
    let svg = read(&out.join("sweep_formation_error_final_m.svg"));
    assert!(svg.contains("formation_error_final_m (m)") && svg.contains("formation error final (m)"));
}

#[test]
fn the_committed_trajectory_figure_is_what_the_documented_command_makes() {
    let dir = tempdir("plot-regen");
    let d = dir.to_str().unwrap();
    shoal(&["run", "scenarios/paper-formation.toml", "--out", d]);
    shoal(&["plot", d]);
    let committed = repo().join("results/paper/formation/trajectories.svg");
    assert!(
        read(&dir.join("trajectories.svg")) == read(&committed),
        "{} is stale: regenerate with bash results/paper/make.sh",
        committed.display()
    );
    assert_eq!(
        read(&dir.join("summary.csv")),
        read(&repo().join("results/paper/formation/summary.csv"))
    );
}
