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
        x: t.field_ranges_m.iter().map(|r| format!("{r:.0}")).collect(),
        // Rows from the bottom of the figure up: deepest first, so depth grows downwards.
        y: t.field_depths_m.iter().rev().map(|z| format!("{z:.0}")).collect(),
        values: t.field_db.iter().rev().cloned().collect(),
        log: false,
        width_in: chart::COLUMN_IN,
    };
    files.extend(super::save_heatmap(&heat, out, "tl_field")?);
    Ok(files)
}
