//! A small figure model (charts of line, point, cross and bar series, laid out in a grid,
//! and heatmaps) laid out in points for a paper's column or page and drawn to SVG, PNG and
//! PDF (files.rs). Colours are the Okabe–Ito palette (safe for the common colour-vision
//! deficiencies), heatmaps use viridis, one legend sits below the panels, and an axis may
//! be logarithmic.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::files::{Drawn, Ink, write_files};
use super::text::{
    MARGIN_PT, ROW_PT, TEXT_PT, TITLE_PT, X_BAND_PT, text_pt, title_band, title_lines, x_ticks, y_band,
};
use super::ticks::{Ticked, tick_label, ticks};

/// A journal's column and page widths, in inches.
pub const COLUMN_IN: f64 = 3.5;
pub const PAGE_IN: f64 = 7.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    Line,
    Points,
    Crosses,
    /// Vertical bars of the given width centred on each x.
    Bars(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub kind: Kind,
    /// Error bars as (low, high) values, one per point.
    pub err: Option<Vec<(f64, f64)>>,
    /// Palette index (series of one agent share a colour).
    pub color: usize,
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, kind: Kind, color: usize) -> Series {
        Series {
            name: name.into(),
            points,
            kind,
            err: None,
            color,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Same scale on both axes (maps).
    pub equal: bool,
    /// Logarithmic axes (positive values only; others are left out).
    pub log_x: bool,
    pub log_y: bool,
    /// Vertical lines across the chart at these x values, with their labels.
    pub marks_x: Vec<(f64, String)>,
    /// What the legend's entries are values of (a swept key), written before them.
    pub legend_title: String,
    /// Points the axes take in though nothing is drawn there: an animation's frames keep
    /// one extent.
    pub extent: Vec<(f64, f64)>,
    /// Names of the x values 0, 1, 2, … (a swept key whose values are names): every one
    /// labels its tick.
    pub x_categories: Vec<String>,
}

/// A grid of coloured cells: `values[j][i]` at column `x[i]`, row `y[j]` (NaN: no data).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: Vec<String>,
    pub y: Vec<String>,
    pub values: Vec<Vec<f64>>,
    /// Colours on a log scale (for values spanning decades; positive values only).
    pub log: bool,
    /// What the colours stand for, with its unit, along the colour bar.
    pub value_label: String,
    pub width_in: f64,
}

/// Charts in a grid of `cols` columns, `width_in` inches wide; one legend for all.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub charts: Vec<Chart>,
    pub cols: usize,
    /// A panel's height over its width (maps, `Chart::equal`, are sized to their data).
    pub aspect: f64,
    pub width_in: f64,
}

/// The palette index of grey: a legend entry that explains a marker, not a series.
pub const GREY: usize = usize::MAX;

fn color(i: usize) -> RGBColor {
    if i == GREY {
        return RGBColor(110, 110, 110);
    }
    // Okabe & Ito (2008), "Color Universal Design": distinguishable with the common
    // colour-vision deficiencies; blue, orange, bluish green, vermillion, reddish purple,
    // sky blue, yellow, black.
    const P: [RGBColor; 8] = [
        RGBColor(0, 114, 178),
        RGBColor(230, 159, 0),
        RGBColor(0, 158, 115),
        RGBColor(213, 94, 0),
        RGBColor(204, 121, 167),
        RGBColor(86, 180, 233),
        RGBColor(240, 228, 66),
        RGBColor(0, 0, 0),
    ];
    P[i % P.len()]
}

/// A value on an axis: log10 of it on a logarithmic one (NaN if not positive).
pub(super) fn axis(v: f64, log: bool) -> f64 {
    if !log {
        v
    } else if v > 0.0 {
        v.log10()
    } else {
        f64::NAN
    }
}

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// A series' points and error bars on the chart's axes (log10 of a value on a log axis).
struct Scaled<'s> {
    series: &'s Series,
    points: Vec<(f64, f64)>,
    err: Option<Vec<(f64, f64)>>,
}

fn finite(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

fn scaled(c: &Chart) -> Vec<Scaled<'_>> {
    c.series
        .iter()
        .map(|s| Scaled {
            series: s,
            points: s
                .points
                .iter()
                .map(|&(x, y)| (axis(x, c.log_x), axis(y, c.log_y)))
                .collect(),
            err: s.err.as_ref().map(|e| {
                e.iter()
                    .map(|&(lo, hi)| (axis(lo, c.log_y), axis(hi, c.log_y)))
                    .collect()
            }),
        })
        .collect()
}

/// Where a chart's data go in its panel: the axes' ranges (on their scales), ticks and steps,
/// and, in points, the y axis' band and the plot's size.
#[derive(Debug, Clone)]
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
    x_ticks: (Vec<f64>, f64),
    y_ticks: (Vec<f64>, f64),
    y_band: f64,
    plot: (f64, f64),
    /// The data's own extent, for sizing a map's panel.
    data: (f64, f64),
}

/// Lays `c` out in a panel of `panel` points with a y axis band at least `band` wide (so
/// that a figure's panels line up); a map's ranges are widened to one scale on both axes.
fn frame(c: &Chart, panel: (f64, f64), band: f64) -> Frame {
    let data = scaled(c);
    let xs = data
        .iter()
        .flat_map(|s| s.points.iter().filter(|p| finite(p)).map(|p| p.0))
        .chain(c.marks_x.iter().map(|m| axis(m.0, c.log_x)))
        .chain(c.extent.iter().map(|p| axis(p.0, c.log_x)));
    let ys = data.iter().flat_map(|s| {
        s.points
            .iter()
            .enumerate()
            .filter(|(_, p)| finite(p))
            .flat_map(|(i, p)| {
                let (lo, hi) = s.err.as_ref().map_or((p.1, p.1), |e| e[i]);
                [p.1, lo, hi]
            })
    });
    let x = range(xs);
    let mut y = range(ys.chain(c.extent.iter().map(|p| axis(p.1, c.log_y))));
    if c.series.iter().any(|s| matches!(s.kind, Kind::Bars(_))) {
        y.0 = y.0.min(0.0);
    }
    let title = title_band(&c.title, panel.0);
    let plot_h = (panel.1 - title - 2.0 * MARGIN_PT - X_BAND_PT).max(10.0);
    let y_max = ((plot_h / 15.0) as usize).max(2);
    let mut f = Frame {
        x,
        y,
        x_ticks: (Vec::new(), 1.0),
        y_ticks: ticks(y.0, y.1, y_max, c.log_y),
        y_band: 0.0,
        plot: (0.0, plot_h),
        data: (x.1 - x.0, y.1 - y.0),
    };
    // Twice: a map's widened y range may need a wider band for its labels.
    for _ in 0..2 {
        f.y_band = y_band(&f.y_ticks, c.log_y).max(band);
        f.plot.0 = (panel.0 - 2.0 * MARGIN_PT - f.y_band).max(10.0);
        if c.equal {
            let s = ((x.1 - x.0) / f.plot.0).max((y.1 - y.0) / f.plot.1);
            let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
            f.x = (cx - s * f.plot.0 / 2.0, cx + s * f.plot.0 / 2.0);
            f.y = (cy - s * f.plot.1 / 2.0, cy + s * f.plot.1 / 2.0);
            f.y_ticks = ticks(f.y.0, f.y.1, y_max, c.log_y);
        }
    }
    f.x_ticks = if c.x_categories.is_empty() {
        x_ticks(f.x.0, f.x.1, f.plot.0, c.log_x)
    } else {
        f.x = (-0.5, c.x_categories.len() as f64 - 0.5);
        ((0..c.x_categories.len()).map(|i| i as f64).collect(), 1.0)
    };
    f
}

/// The entries of a figure's one legend: every named series of its panels, once each.
fn legend_entries(charts: &[Chart]) -> Vec<&Series> {
    let mut out: Vec<&Series> = Vec::new();
    for s in charts.iter().flat_map(|c| &c.series) {
        if !s.name.is_empty()
            && !out
                .iter()
                .any(|o| o.name == s.name && o.color == s.color && o.kind == s.kind)
        {
            out.push(s);
        }
    }
    out
}

/// The first panel's legend title stands for the figure's.
fn legend_title(f: &Figure) -> &str {
    f.charts.first().map_or("", |c| c.legend_title.as_str())
}

/// Where legend entries go, in rows across `width` points after the title: each entry's
/// offset from the legend's top left, and the legend's height.
fn legend_rows(title: &str, named: &[&Series], width: f64) -> (Vec<(f64, f64)>, f64) {
    let lead = if title.is_empty() {
        0.0
    } else {
        text_pt(title, TEXT_PT) + 8.0
    };
    let (mut x, mut y) = (MARGIN_PT + lead, 0.0);
    let mut at = Vec::new();
    for s in named {
        let w = 16.0 + text_pt(&s.name, TEXT_PT) + 10.0;
        if x > MARGIN_PT && x + w > width - MARGIN_PT {
            (x, y) = (MARGIN_PT, y + ROW_PT);
        }
        at.push((x, y));
        x += w;
    }
    let height = if named.is_empty() {
        0.0
    } else {
        y + ROW_PT + MARGIN_PT
    };
    (at, height)
}

/// A figure's panel size and its total size, in points. Maps' panels take the height
/// the tallest map's data need (0.4 to 1.3 times the plot's width).
struct Layout {
    panel: (f64, f64),
    size: (f64, f64),
    /// The widest y axis band of the panels, which all take.
    band: f64,
}

fn layout(f: &Figure) -> Layout {
    let width = f.width_in * 72.0;
    let cols = f.cols.max(1);
    let rows = f.charts.len().div_ceil(cols).max(1);
    let pw = width / cols as f64;
    let title = f
        .charts
        .iter()
        .map(|c| title_band(&c.title, pw))
        .fold(0.0, f64::max);
    // The aspect is the plot's with its axes; a title above it adds its own height.
    let mut panel = (pw, pw * f.aspect + title);
    if f.charts.iter().any(|c| c.equal) {
        // A square panel first, then the height whose plot fits the data at its width.
        let plot_h = f
            .charts
            .iter()
            .map(|c| {
                let t = frame(c, (pw, pw), 0.0);
                let w = t.plot.0;
                (w * t.data.1 / t.data.0).clamp(0.4 * w, 1.3 * w)
            })
            .fold(0.0, f64::max);
        panel.1 = plot_h + title + 2.0 * MARGIN_PT + X_BAND_PT;
    }
    let band = f
        .charts
        .iter()
        .map(|c| frame(c, panel, 0.0).y_band)
        .fold(0.0, f64::max);
    let (_, legend) = legend_rows(legend_title(f), &legend_entries(&f.charts), width);
    Layout {
        panel,
        size: (width, panel.1 * rows as f64 + legend),
        band,
    }
}

/// A legend: each entry drawn as its series is (a line, a dot or a cross), then its name.
fn draw_legend<DB: DrawingBackend>(
    la: &DrawingArea<DB, Shift>,
    title: &str,
    named: &[&Series],
    ink: Ink,
) -> Drawn {
    let (w, _) = la.dim_in_pixel();
    let (at, _) = legend_rows(title, named, ink.pt(w as f64));
    let text = ink
        .font(TEXT_PT)
        .into_text_style(la)
        .pos(Pos::new(HPos::Left, VPos::Center));
    if !title.is_empty() && !named.is_empty() {
        la.draw(&Text::new(
            format!("{title}:"),
            (ink.px(MARGIN_PT), ink.px(ROW_PT / 2.0)),
            text.clone(),
        ))?;
    }
    for (s, (x, y)) in named.iter().zip(at) {
        let (x, y) = (x, y + ROW_PT / 2.0);
        let col = color(s.color);
        let style = ShapeStyle::from(&col).stroke_width(ink.stroke(1.2));
        let mid = (ink.px(x + 6.0), ink.px(y));
        match s.kind {
            Kind::Points => la.draw(&Circle::new(mid, ink.px(2.2), col.filled())),
            Kind::Crosses => la.draw(&Cross::new(mid, ink.px(2.8), style)),
            Kind::Line | Kind::Bars(_) => la.draw(&PathElement::new(
                vec![(ink.px(x), ink.px(y)), (ink.px(x + 12.0), ink.px(y))],
                style,
            )),
        }?;
        la.draw(&Text::new(
            s.name.clone(),
            (ink.px(x + 16.0), ink.px(y)),
            text.clone(),
        ))?;
    }
    Ok(())
}

/// A panel's title, centred in its band; returns the rest of the panel.
pub(super) fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    ink: Ink,
) -> Drawn<DrawingArea<DB, Shift>> {
    let (w, _) = area.dim_in_pixel();
    let width = ink.pt(w as f64);
    if title.is_empty() {
        return Ok(area.clone());
    }
    let (band, rest) = area.split_vertically(ink.px(title_band(title, width)));
    let style = ink
        .font(TITLE_PT)
        .into_text_style(&band)
        .pos(Pos::new(HPos::Center, VPos::Top));
    for (i, line) in title_lines(title, width).into_iter().enumerate() {
        let y = 4.0 + i as f64 * (TITLE_PT + 2.0);
        band.draw(&Text::new(line, (w as i32 / 2, ink.px(y)), style.clone()))?;
    }
    Ok(rest)
}

fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart, f: &Frame, ink: Ink) -> Drawn {
    let plot = titled(area, &c.title, ink)?;
    let (lx, ly) = (c.log_x, c.log_y);
    let mut chart = ChartBuilder::on(&plot)
        .margin(ink.px(MARGIN_PT))
        .x_label_area_size(ink.px(X_BAND_PT))
        .y_label_area_size(ink.px(f.y_band))
        .build_cartesian_2d(
            Ticked::new(f.x.0, f.x.1, f.x_ticks.0.clone()),
            Ticked::new(f.y.0, f.y.1, f.y_ticks.0.clone()),
        )?;
    let desc = |label: &str, log: bool| {
        if log {
            format!("{label} (log scale)")
        } else {
            label.to_string()
        }
    };
    let (xstep, ystep) = (f.x_ticks.1, f.y_ticks.1);
    chart
        .configure_mesh()
        .x_desc(desc(&c.x_label, lx))
        .y_desc(desc(&c.y_label, ly))
        .x_label_formatter(&|v| match c.x_categories.get(v.round().max(0.0) as usize) {
            Some(name) if !c.x_categories.is_empty() => {
                super::text::fit(name, f.plot.0 / c.x_categories.len() as f64 - 4.0)
            }
            _ => tick_label(*v, xstep, lx),
        })
        .y_label_formatter(&|v| tick_label(*v, ystep, ly))
        // A light major grid only: no minor lines competing with the data.
        .bold_line_style(BLACK.mix(0.12).stroke_width(ink.stroke(0.5)))
        .light_line_style(TRANSPARENT)
        .axis_style(BLACK.stroke_width(ink.stroke(0.6)))
        .set_all_tick_mark_size(ink.px(2.5))
        .label_style(ink.font(TEXT_PT))
        .axis_desc_style(ink.font(TEXT_PT))
        .draw()?;
    let (y0, y1) = f.y;
    for (x, label) in &c.marks_x {
        let x = axis(*x, lx);
        let style = ShapeStyle::from(&BLACK.mix(0.6)).stroke_width(ink.stroke(0.6));
        chart.draw_series(std::iter::once(PathElement::new(vec![(x, y0), (x, y1)], style)))?;
        chart.draw_series(std::iter::once(Text::new(
            format!(" {label}"),
            (x, y1 - 0.04 * (y1 - y0)),
            ink.font(TEXT_PT),
        )))?;
    }
    for s in scaled(c) {
        let col = color(s.series.color);
        let style = ShapeStyle::from(&col).stroke_width(ink.stroke(1.2));
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(finite).collect();
        match s.series.kind {
            Kind::Line => chart
                .draw_series(LineSeries::new(pts.iter().copied(), style))
                .map(|_| ()),
            Kind::Points => chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, ink.px(2.2), col.filled())))
                .map(|_| ()),
            Kind::Crosses => chart
                .draw_series(pts.iter().map(|p| Cross::new(*p, ink.px(2.8), style)))
                .map(|_| ()),
            Kind::Bars(w) => chart
                .draw_series(pts.iter().map(|p| {
                    Rectangle::new(
                        [(p.0 - w / 2.0, 0.0), (p.0 + w / 2.0, p.1)],
                        col.mix(0.7).filled(),
                    )
                }))
                .map(|_| ()),
        }?;
        if let Some(errs) = &s.err {
            chart.draw_series(
                s.points
                    .iter()
                    .zip(errs)
                    .filter(|(p, (lo, hi))| finite(p) && lo.is_finite() && hi.is_finite())
                    .map(|(p, &(lo, hi))| {
                        ErrorBar::new_vertical(p.0, lo, p.1, hi, style, ink.px(3.0) as u32)
                    }),
            )?;
        }
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure, l: &Layout, ink: Ink) -> Drawn {
    root.fill(&WHITE)?;
    let cols = f.cols.max(1);
    let rows = f.charts.len().div_ceil(cols).max(1);
    let (grid, legend) = root.split_vertically(ink.px(l.panel.1 * rows as f64));
    let areas = grid.split_evenly((rows, cols));
    for (area, c) in areas.iter().zip(&f.charts) {
        draw_chart(area, c, &frame(c, l.panel, l.band), ink)?;
    }
    draw_legend(&legend, legend_title(f), &legend_entries(&f.charts), ink)?;
    Ok(root.present()?)
}

/// Writes `stem.svg`, `stem.png` and (feature `pdf`) `stem.pdf` into `dir`; returns the paths.
pub fn save(f: &Figure, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, super::PlotError> {
    // Laid out once: its size for the files, its panels for both drawings.
    let l = layout(f);
    write_files(
        l.size,
        dir,
        stem,
        |svg, ink| draw_figure(svg, f, &l, ink),
        |png, ink| draw_figure(png, f, &l, ink),
    )
}

/// Writes `frames` (figures of one layout: the first's) as an animated GIF at 96 dpi, each
/// shown for `delay_cs` hundredths of a second, looping. Returns the path.
/// An animation's one palette: the series' colours ([`color`], grey among them) each with
/// its blends towards the white page (anti-aliased edges), and 16 greys for text and axes.
/// Every vehicle keeps its own colour (a quantiser fitted to the frames merged the
/// leader's blue with AUV2's bluish green).
fn gif_palette() -> Vec<[u8; 3]> {
    let mut p: Vec<[u8; 3]> = (0..=15u8).map(|g| [g * 17; 3]).collect();
    for c in (0..8).chain([GREY]).map(color) {
        for t in [1.0, 0.75, 0.5, 0.25] {
            let blend = |v: u8| (t * v as f64 + (1.0 - t) * 255.0).round() as u8;
            p.push([blend(c.0), blend(c.1), blend(c.2)]);
        }
    }
    p
}

/// The index of the palette's entry nearest to the pixel `rgb` (squared RGB distance).
fn closest(palette: &[[u8; 3]], rgb: &[u8]) -> u8 {
    let d = |c: &[u8; 3]| (0..3).map(|i| (c[i] as i32 - rgb[i] as i32).pow(2)).sum::<i32>();
    (0..palette.len()).min_by_key(|&i| d(&palette[i])).unwrap_or(0) as u8
}

pub fn save_gif(frames: &[Figure], path: &Path, delay_cs: u16) -> Result<PathBuf, super::PlotError> {
    let out = |e: String| super::PlotError::output(path, e);
    let first = frames.first().ok_or_else(|| out("no frames".into()))?;
    super::files::register_font();
    let l = layout(first);
    let ink = Ink::SVG;
    let (w, h) = (ink.px(l.size.0) as u32, ink.px(l.size.1) as u32);
    let too_big = || out(format!("{w} × {h} px is past a GIF's 65,535"));
    let (gw, gh) = (
        u16::try_from(w).map_err(|_| too_big())?,
        u16::try_from(h).map_err(|_| too_big())?,
    );
    let mut bytes = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut bytes, gw, gh, &[]).map_err(|e| out(e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| out(e.to_string()))?;
        let mut buf = vec![0u8; (w * h * 3) as usize];
        let palette = gif_palette();
        let mut nearest: std::collections::HashMap<[u8; 3], u8> = std::collections::HashMap::new();
        for f in frames {
            buf.fill(255);
            draw_figure(
                BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
                f,
                &l,
                ink,
            )
            .map_err(|e| out(e.to_string()))?;
            let pixels: Vec<u8> = buf
                .chunks_exact(3)
                .map(|p| {
                    *nearest
                        .entry([p[0], p[1], p[2]])
                        .or_insert_with(|| closest(&palette, p))
                })
                .collect();
            let mut frame = gif::Frame::from_palette_pixels(gw, gh, pixels, palette.as_flattened(), None);
            frame.delay = delay_cs;
            enc.write_frame(&frame).map_err(|e| out(e.to_string()))?;
        }
    }
    crate::output::write_atomic(path.to_path_buf(), &bytes).map_err(|e| out(e.to_string()))?;
    Ok(path.to_path_buf())
}
