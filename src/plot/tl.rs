//! `shoal tl`'s figures: TL against range for each receiver depth (`tl_range`) and the TL
//! field over range and depth (`tl_field`), from the core's tables ([`crate::tl`]).

use std::path::{Path, PathBuf};

use super::chart::{self, Chart, Figure, Heatmap, Kind, Series};
use crate::tl::{Request, Tables};

/// Draws both figures into `out`; returns the files written.
pub fn figures(
    channel: &Path,
    req: &Request,
    t: &Tables,
    out: &Path,
) -> Result<Vec<PathBuf>, super::PlotError> {
    let name = channel
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let f = t.frequency_hz;
    let curves = t
        .curves
        .iter()
        .enumerate()
        .map(|(di, (zr, points))| Series::new(format!("receiver at {zr} m"), points.clone(), Kind::Line, di))
        .collect();
    let figure = Figure {
        charts: vec![Chart {
            title: format!("{name}: {:.1} kHz, source at {} m", f / 1e3, req.source_depth_m),
            x_label: "range (m)".into(),
            y_label: "transmission loss (dB)".into(),
            series: curves,
            ..Chart::default()
        }],
        cols: 1,
        aspect: 0.62,
        width_in: chart::COLUMN_IN,
    };
    let mut files = chart::save(&figure, out, "tl_range")?;
    let heat = Heatmap {
        title: format!(
            "{name}: TL (dB), {:.1} kHz, source at {} m",
            f / 1e3,
            req.source_depth_m
        ),
        x_label: "range (m)".into(),
        y_label: "depth (m)".into(),
        value_label: "TL (dB)".into(),
        x: round_labels(&t.field_ranges_m, 6)
            .unwrap_or_else(|| t.field_ranges_m.iter().map(|r| format!("{r:.0}")).collect()),
        // Rows from the bottom of the figure up: deepest first, so depth grows downwards.
        y: round_labels(&t.field_depths_m, 8)
            .expect("the field's depths are evenly spaced")
            .into_iter()
            .rev()
            .collect(),
        values: t.field_db.iter().rev().cloned().collect(),
        log: false,
        width_in: chart::COLUMN_IN,
    };
    files.extend(super::save_heatmap(&heat, out, "tl_field")?);
    Ok(files)
}

/// Labels of a heatmap's cells centred at evenly spaced `centres` (increasing): at most `max`
/// ticks on steps of 1, 2 or 5 × 10ⁿ (docs/outputs.md's rule), each on the cell that holds it,
/// the other cells unlabelled; `None` where the centres are not evenly spaced (a list of
/// ranges), which keep their own values.
fn round_labels(centres: &[f64], max: usize) -> Option<Vec<String>> {
    let (first, last) = (*centres.first()?, *centres.last()?);
    let n = centres.len();
    if n < 2 {
        return None;
    }
    let cell = (last - first) / (n - 1) as f64;
    let even = centres
        .windows(2)
        .all(|w| ((w[1] - w[0]) - cell).abs() <= 1e-6 * cell.abs().max(1.0));
    if !even {
        return None;
    }
    let (lo, hi) = (first - 0.5 * cell, last + 0.5 * cell);
    let (ticks, step) = super::ticks::ticks(lo, hi, max, false);
    let mut out = vec![String::new(); n];
    for v in ticks {
        let i = (((v - lo) / cell).floor() as usize).min(n - 1);
        out[i] = super::ticks::tick_label(v, step, false);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The TL field's depth rows (60 over 100 m, centred at 0.83, 2.5, …) labelled on round
    /// depths (they read 12, 25, 38 m before), and a list of ranges keeps its own values.
    #[test]
    fn field_rows_are_labelled_on_round_depths() {
        let centres: Vec<f64> = (0..60).map(|j| 100.0 * (j as f64 + 0.5) / 60.0).collect();
        let labels = round_labels(&centres, 8).unwrap();
        let shown: Vec<&str> = labels
            .iter()
            .filter(|l| !l.is_empty())
            .map(String::as_str)
            .collect();
        assert_eq!(shown, ["0", "20", "40", "60", "80", "100"]);
        assert_eq!(labels[12], "20"); // the row from 20 to 21.7 m holds 20 m
        assert!(round_labels(&[100.0, 200.0, 5000.0], 6).is_none());
    }
}
