//! Heatmaps: a grid of values in viridis (colour-blind safe, monotone in lightness) with its
//! colour bar, written as SVG, PNG and (feature `pdf`) PDF like every figure.

use super::chart::{Heatmap, axis, titled};
use super::files::{Drawn, Ink, write_files};
use super::text::{MARGIN_PT, TEXT_PT, X_BAND_PT, fit, labels, text_pt, thinned, title_band};
use super::ticks::{Ticked, significant, ticks};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};

/// Viridis (van der Walt & Smith, matplotlib 2.0) at t in [0, 1], from 9 anchors.
fn viridis(t: f64) -> RGBColor {
    const V: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 } * (V.len() - 1) as f64;
    let i = (t.floor() as usize).min(V.len() - 2);
    let f = t - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    RGBColor(
        mix(V[i].0, V[i + 1].0),
        mix(V[i].1, V[i + 1].1),
        mix(V[i].2, V[i + 1].2),
    )
}

/// A heatmap's plot with its axes: height over width.
const HEATMAP_ASPECT: f64 = 0.75;

/// A heatmap's size in points.
fn heatmap_size(h: &Heatmap) -> (f64, f64) {
    let width = h.width_in * 72.0;
    (width, width * HEATMAP_ASPECT + title_band(&h.title, width))
}

/// The height of a heatmap's plot and of its colour bar.
fn heatmap_plot_height(h: &Heatmap) -> f64 {
    let (width, height) = heatmap_size(h);
    height - title_band(&h.title, width) - 2.0 * MARGIN_PT - X_BAND_PT
}

fn draw_heatmap<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, h: &Heatmap, ink: Ink) -> Drawn {
    root.fill(&WHITE)?;
    let scaled = |v: f64| axis(v, h.log);
    let (lo, hi) = {
        let vals: Vec<f64> = h
            .values
            .iter()
            .flatten()
            .map(|&v| scaled(v))
            .filter(|v| v.is_finite())
            .collect();
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() {
            (lo, if hi > lo { hi } else { lo + 1.0 })
        } else {
            (0.0, 1.0)
        }
    };
    let t = |v: f64| (scaled(v) - lo) / (hi - lo);
    // The colour bar's ticks decide its band's width: bar, ticks, labels, then its name.
    let width = h.width_in * 72.0;
    let bar_len = heatmap_plot_height(h);
    let bar_ticks = ticks(lo, hi, ((bar_len / 20.0) as usize).max(2), h.log);
    let bar_labels = labels(&bar_ticks, h.log);
    let widest = bar_labels.iter().map(|l| text_pt(l, TEXT_PT)).fold(0.0, f64::max);
    let bar_band = 8.0 + 3.0 + widest + 6.0 + TEXT_PT + MARGIN_PT;
    let (w, _) = root.dim_in_pixel();
    let body = titled(&root, &h.title, ink)?;
    let (area, bar) = body.split_horizontally(w as i32 - ink.px(bar_band));
    let (nx, ny) = (h.x.len(), h.y.len());
    // Row labels take at most 40 % of the width; longer ones are cut short (…).
    let row_room = 0.4 * width;
    let rows: Vec<String> = h.y.iter().map(|l| fit(l, row_room)).collect();
    let y_widest = rows.iter().map(|l| text_pt(l, TEXT_PT)).fold(0.0, f64::max);
    let y_band_pt = y_widest + TEXT_PT + 12.0;
    let plot_w = width - bar_band - 2.0 * MARGIN_PT - y_band_pt;
    let plot_h = bar_len;
    let (cell_w, cell_h) = (plot_w / nx.max(1) as f64, plot_h / ny.max(1) as f64);
    // Numbers are thinned where they would run together (the rest can be read between
    // them); names are every one shown, each cut to its column where it must be.
    let xs = if h.x.iter().all(|l| l.parse::<f64>().is_ok()) {
        thinned(&h.x, cell_w, |l| text_pt(l, TEXT_PT) + 6.0)
    } else {
        h.x.iter().map(|l| fit(l, cell_w - 6.0)).collect()
    };
    let ys = thinned(&rows, cell_h, |_| TEXT_PT + 2.0);
    // Ticks at the labelled cells' centres only.
    let centres = |labels: &[String]| {
        (0..labels.len())
            .filter(|&i| !labels[i].is_empty())
            .map(|i| i as f64 + 0.5)
            .collect()
    };
    let mut chart = ChartBuilder::on(&area)
        .margin(ink.px(MARGIN_PT))
        .x_label_area_size(ink.px(X_BAND_PT))
        .y_label_area_size(ink.px(y_band_pt))
        .build_cartesian_2d(
            Ticked::new(0.0, nx as f64, centres(&xs)),
            Ticked::new(0.0, ny as f64, centres(&ys)),
        )?;
    let at = |labels: &[String], v: f64| labels.get(v.floor() as usize).cloned().unwrap_or_default();
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|v| at(&xs, *v))
        .y_label_formatter(&|v| at(&ys, *v))
        .x_desc(h.x_label.as_str())
        .y_desc(h.y_label.as_str())
        .axis_style(BLACK.stroke_width(ink.stroke(0.6)))
        .set_all_tick_mark_size(ink.px(2.5))
        .label_style(ink.font(TEXT_PT))
        .axis_desc_style(ink.font(TEXT_PT))
        .draw()?;
    // Each cell's value, where every value fits its cell (the colour bar says it otherwise).
    let cell_label = |v: f64| {
        if v.is_finite() {
            significant(v)
        } else {
            "–".into()
        }
    };
    let fits = h
        .values
        .iter()
        .flatten()
        .all(|&v| text_pt(&cell_label(v), TEXT_PT) + 2.0 <= cell_w)
        && TEXT_PT + 2.0 <= cell_h;
    for (j, row) in h.values.iter().enumerate() {
        for (i, &v) in row.iter().enumerate() {
            let fill = if scaled(v).is_finite() {
                viridis(t(v)).filled()
            } else {
                RGBColor(220, 220, 220).filled()
            };
            let (x, y) = (i as f64, j as f64);
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x, y), (x + 1.0, y + 1.0)],
                fill,
            )))?;
            if fits {
                let ink_colour = if t(v) > 0.6 { BLACK } else { WHITE };
                let style = ink
                    .font(TEXT_PT)
                    .color(&ink_colour)
                    .pos(Pos::new(HPos::Center, VPos::Center));
                chart.draw_series(std::iter::once(Text::new(
                    cell_label(v),
                    (x + 0.5, y + 0.5),
                    style,
                )))?;
            }
        }
    }
    // The colour bar, bottom to top from the smallest value to the largest, level with the plot.
    let top = MARGIN_PT;
    let bottom = top + bar_len;
    let steps = 64;
    for k in 0..steps {
        let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
        let y = |f: f64| ink.px(bottom - bar_len * f);
        bar.draw(&Rectangle::new(
            [(0, y(b)), (ink.px(8.0), y(a))],
            viridis((a + b) / 2.0).filled(),
        ))?;
    }
    let label_style = ink
        .font(TEXT_PT)
        .into_text_style(&bar)
        .pos(Pos::new(HPos::Left, VPos::Center));
    for (v, label) in bar_ticks.0.iter().zip(bar_labels) {
        let y = ink.px(bottom - bar_len * (v - lo) / (hi - lo));
        bar.draw(&PathElement::new(
            vec![(ink.px(8.0), y), (ink.px(11.0), y)],
            BLACK.stroke_width(ink.stroke(0.6)),
        ))?;
        bar.draw(&Text::new(label, (ink.px(12.0), y), label_style.clone()))?;
    }
    let name = if h.log {
        format!("{} (log scale)", h.value_label)
    } else {
        h.value_label.clone()
    };
    let along = ink
        .font(TEXT_PT)
        .transform(FontTransform::Rotate270)
        .into_text_style(&bar)
        .pos(Pos::new(HPos::Center, VPos::Top));
    bar.draw(&Text::new(
        name,
        (
            ink.px(bar_band - MARGIN_PT - TEXT_PT),
            ink.px((top + bottom) / 2.0),
        ),
        along,
    ))?;
    Ok(root.present()?)
}

/// [`save`] for a heatmap.
pub fn save_heatmap(h: &Heatmap, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, super::PlotError> {
    write_files(
        heatmap_size(h),
        dir,
        stem,
        |svg, ink| draw_heatmap(svg, h, ink),
        |png, ink| draw_heatmap(png, h, ink),
    )
}
