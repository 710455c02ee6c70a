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

/// What a reader sees in an SVG figure: no text over other text; every text 8–9 pt when
/// the figure is placed at its width (the SVG's width in inches); every axis named with a
/// unit (`categorical` names excepted); tick labels with the decimals their step needs.
fn check_svg(path: &Path, categorical: &[&str]) {
    let text = read(path);
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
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
    // Type size on paper: pixels per inch from the viewBox and the width in inches.
    let inches: f64 = root
        .attribute("width")
        .and_then(|w| w.strip_suffix("in"))
        .and_then(|w| w.parse().ok())
        .unwrap_or_else(|| panic!("{}: the width is not in inches", path.display()));
    let view_w: f64 = root
        .attribute("viewBox")
        .unwrap()
        .split(' ')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    let texts: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text") && !n.text().unwrap_or("").trim().is_empty())
        .collect();
    for n in &texts {
        let px: f64 = n.attribute("font-size").unwrap().parse().unwrap();
        let pt = px * 72.0 * inches / view_w;
        assert!(
            (7.9..=9.1).contains(&pt),
            "{}: \"{}\" is set at {pt:.1} pt, not 8-9",
            path.display(),
            n.text().unwrap().trim()
        );
    }
    // Axis names: the y axis' turned on its side, the x axis' set on its band's bottom
    // (plotters writes dy="-0.5ex" for that alone).
    let names = texts
        .iter()
        .filter(|n| {
            n.attribute("transform").is_some_and(|t| t.starts_with("rotate"))
                || n.attribute("dy") == Some("-0.5ex")
        })
        .map(|n| n.text().unwrap().trim().to_string());
    let mut count = 0;
    for name in names {
        count += 1;
        let unit = name
            .split('(')
            .skip(1)
            .any(|u| !u.starts_with("log scale") && u.contains(')'));
        assert!(
            unit || categorical.contains(&name.as_str()),
            "{}: the axis \"{name}\" has no unit",
            path.display()
        );
    }
    assert!(count >= 2, "{}: {count} axis names", path.display());
    // Tick labels: a row under an x axis (centred, hanging) or a column beside a y axis or a
    // colour bar (centred on the tick): texts written one after another on one line.
    type Line<'a> = (&'a str, &'a str, i64);
    let mut groups: Vec<(Line<'_>, Vec<String>)> = Vec::new();
    for n in &texts {
        let (anchor, dy) = (
            n.attribute("text-anchor").unwrap_or(""),
            n.attribute("dy").unwrap_or(""),
        );
        let coord = |a: &str| n.attribute(a).unwrap().parse::<f64>().unwrap().round() as i64;
        let key = match (anchor, dy) {
            ("middle", "0.76em") => (anchor, dy, coord("y")),
            ("end" | "start", "0.5ex") => (anchor, dy, coord("x")),
            _ => ("", "", 0),
        };
        let label = n.text().unwrap().trim().to_string();
        match groups.last_mut() {
            Some((k, labels)) if *k == key => labels.push(label),
            _ => groups.push((key, vec![label])),
        }
    }
    for (_, labels) in groups.iter().filter(|(k, l)| !k.0.is_empty() && l.len() >= 2) {
        let values: Option<Vec<f64>> = labels.iter().map(|l| l.replace('−', "-").parse().ok()).collect();
        let Some(mut values) = values else { continue };
        let decimals = |l: &str| l.split_once('.').map_or(0, |(_, d)| d.len());
        values.sort_by(f64::total_cmp);
        let decades = values
            .iter()
            .all(|v| *v > 0.0 && (v.log10() - v.log10().round()).abs() < 1e-9);
        if decades {
            continue;
        }
        let step = values
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let need = (-step.log10() - 1e-9).ceil().max(0.0) as usize;
        for l in labels {
            assert_eq!(
                decimals(l),
                need,
                "{}: tick label {l} in {labels:?} (step {step})",
                path.display()
            );
        }
    }
}

/// A figure of 50 rectangles and the given texts (x, y, anchor, dy, pt, text, rotated), for
/// showing that `check_svg` finds what it looks for.
fn synthetic_svg(texts: &[(f64, f64, &str, &str, f64, &str, bool)]) -> tempfile::TempPath {
    let mut svg = String::from(
        r#"<svg width="3.500in" height="2.000in" viewBox="0 0 336 192" xmlns="http://www.w3.org/2000/svg">"#,
    );
    for i in 0..50 {
        svg += &format!(r#"<rect x="{i}" y="0" width="1" height="1"/>"#);
    }
    for (x, y, anchor, dy, pt, text, rotated) in texts {
        let turn = if *rotated {
            format!(r#" transform="rotate(270, {x}, {y})""#)
        } else {
            String::new()
        };
        svg += &format!(
            r#"<text x="{x}" y="{y}" dy="{dy}" text-anchor="{anchor}" font-size="{}"{turn}>{text}</text>"#,
            pt * 96.0 / 72.0
        );
    }
    svg += "</svg>";
    // A file per figure (the tests run at once), removed when dropped.
    let file = tempfile::Builder::new().suffix(".svg").tempfile().unwrap();
    std::fs::write(file.path(), svg).unwrap();
    file.into_temp_path()
}

/// An axis named with its unit and ticks 0.0, 0.5, 1.0: what `check_svg` passes.
const GOOD: [(f64, f64, &str, &str, f64, &str, bool); 5] = [
    (5.0, 80.0, "middle", "0.76em", 8.0, "y (m)", true),
    (40.0, 20.0, "end", "0.5ex", 8.0, "1.0", false),
    (40.0, 60.0, "end", "0.5ex", 8.0, "0.5", false),
    (40.0, 100.0, "end", "0.5ex", 8.0, "0.0", false),
    (150.0, 180.0, "middle", "-0.5ex", 8.0, "t (s)", false),
];

#[test]
fn the_reader_check_passes_a_good_figure() {
    check_svg(&synthetic_svg(&GOOD), &[]);
}

#[test]
#[should_panic(expected = "tick label 1 in")]
fn the_reader_check_finds_ticks_without_their_decimals() {
    let mut t = GOOD;
    t[1].5 = "1";
    check_svg(&synthetic_svg(&t), &[]);
}

#[test]
#[should_panic(expected = "has no unit")]
fn the_reader_check_finds_an_axis_without_a_unit() {
    let mut t = GOOD;
    t[4].5 = "time";
    check_svg(&synthetic_svg(&t), &[]);
}

#[test]
#[should_panic(expected = "pt, not 8-9")]
fn the_reader_check_finds_text_too_small_for_print() {
    let mut t = GOOD;
    t[2].4 = 6.0;
    check_svg(&synthetic_svg(&t), &[]);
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

/// A PNG at 300 dpi: its pHYs chunk says so, and it is `inches` wide at that resolution.
fn check_png(path: &Path, inches: f64) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let dims = reader.info().pixel_dims.expect("a resolution");
    assert_eq!(
        (dims.xppu, dims.unit),
        (11_811, png::Unit::Meter),
        "{}: 300 dpi",
        path.display()
    );
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.width, (inches * 300.0).round() as u32, "{}", path.display());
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
        check_svg(&dir.join(format!("{stem}.svg")), &[]);
        check_png(&dir.join(format!("{stem}.png")), 3.5);
    }
    let agents = ["leader", "AUV1", "AUV2", "AUV3", "AUV4", "AUV5"];
    one_legend(&dir.join("snapshots.svg"), &agents);
    one_legend(&dir.join("trajectories.svg"), &agents);
    let snapshots = read(&dir.join("snapshots.svg"));
    assert!(
        snapshots.contains("desired position"),
        "the snapshots' crosses are explained"
    );
    // A page-wide figure, and widths that are not one.
    shoal(&["plot", d, "--width", "page"]);
    check_svg(&dir.join("snapshots.svg"), &[]);
    check_png(&dir.join("snapshots.png"), 7.0);
    assert!(read(&dir.join("trajectories.svg")).starts_with("<svg width=\"7.000in\""));
    for bad in ["1", "wide", "30"] {
        let o = Command::new(env!("CARGO_BIN_EXE_shoal"))
            .args(["plot", d, "--width", bad])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "--width {bad}: {err}");
        assert!(err.contains("2 to 20"), "--width {bad}: {err}");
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
    // Every figure of the sweep, the heatmaps too (their rows are the policies: no unit).
    let mut n = 0;
    for e in std::fs::read_dir(&out).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            check_svg(&p, &["topology.policy"]);
            check_png(&p.with_extension("png"), 3.5);
            n += 1;
        }
    }
    assert!(n >= 10, "{n} figures");
    let pdr = read(&out.join("sweep_pdr.svg"));
    assert!(
        pdr.contains("topology.policy:") && pdr.contains(">\nknn\n<"),
        "the legend names the group key, then its values"
    );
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

#[test]
fn animate_writes_a_looping_gif_of_the_map_a_slide_wide() {
    let dir = tempdir("plot-animate");
    let d = dir.to_str().unwrap();
    // 60 s sampled every 0.5 s: 121 samples, every one a frame (under the 150 cap).
    shoal(&[
        "run",
        "scenarios/paper-formation.toml",
        "--out",
        d,
        "--set",
        "duration_s=60",
    ]);
    shoal(&["plot", d, "--animate"]);
    let file = std::fs::File::open(dir.join("animation.gif")).expect("animation.gif");
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = options.read_info(file).expect("a GIF");
    assert_eq!(dec.width(), 672, "7 in at 96 dpi");
    let (mut frames, mut delays, mut first, mut last) = (0, Vec::new(), Vec::new(), Vec::new());
    while let Some(f) = dec.read_next_frame().expect("frames decode") {
        frames += 1;
        delays.push(f.delay);
        if frames == 1 {
            first = f.buffer.to_vec();
        }
        last = f.buffer.to_vec();
    }
    assert_eq!(frames, 121);
    assert!(
        delays.iter().all(|d| *d == shoal::plot::FRAME_CS),
        "10 frames a second"
    );
    assert_ne!(first, last, "the vehicles move");
}
