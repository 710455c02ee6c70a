//! A small figure model (charts of line, point, cross and bar series, laid out in a grid,
//! and heatmaps) rendered to SVG, to PNG and to vector PDF, with an embedded font (in the PNG
//! and, subset, in the PDF), so text renders on machines without system fonts. Colours are
//! the Okabe–Ito palette (safe for the common colour-vision deficiencies), heatmaps use
//! viridis, legends sit outside the data, and an axis may be logarithmic.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

/// DejaVu Sans (Bitstream Vera licence, see assets/fonts/DejaVuSans-LICENSE.txt).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The font is bundled and valid; a failure would only lose text in PNGs.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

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
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub charts: Vec<Chart>,
    pub cols: usize,
    pub size: (u32, u32),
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

/// A value on an axis: log10 of it on a logarithmic one (NaN if not positive).
fn axis(v: f64, log: bool) -> f64 {
    if !log {
        v
    } else if v > 0.0 {
        v.log10()
    } else {
        f64::NAN
    }
}

/// A tick label: the value itself, three significant digits.
fn tick(v: f64, log: bool) -> String {
    let v = if log { 10f64.powf(v) } else { v };
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// Where an axis from `lo` to `hi` gets at most `max` ticks: every multiple of the smallest
/// step of 1, 2 or 5 × 10ⁿ that keeps to `max` (on a logarithmic axis, where `lo` and `hi`
/// are log10 values, whole decades only). Returns the ticks and their step.
pub fn ticks(lo: f64, hi: f64, max: usize, log: bool) -> (Vec<f64>, f64) {
    if !(hi > lo) || !lo.is_finite() || !hi.is_finite() || max < 2 {
        return (Vec::new(), 1.0);
    }
    let span = |s: f64| ((lo / s - 1e-9).ceil() as i64, (hi / s + 1e-9).floor() as i64);
    let mut mag = 10f64.powf(((hi - lo) / max as f64).log10().floor() - 1.0);
    if log {
        mag = mag.max(1.0);
    }
    loop {
        for m in [1.0, 2.0, 5.0] {
            let step = m * mag;
            let (first, last) = span(step);
            if last - first < max as i64 {
                return ((first..=last).map(|k| k as f64 * step).collect(), step);
            }
        }
        mag *= 10.0;
    }
}

/// A tick's label with exactly the decimals its step needs (integers for whole steps); beyond
/// 10⁵ or below 10⁻³ in scientific notation, and on a logarithmic axis (`v` the log10
/// value) as the decade's value.
pub fn tick_label(v: f64, step: f64, log: bool) -> String {
    if log {
        let k = v.round() as i32;
        return match k {
            -3..=4 => plain(10f64.powi(k), 10f64.powi(k.min(0))),
            _ => format!("10{}", superscript(k)),
        };
    }
    if v.abs() < step * 1e-6 {
        return "0".into();
    }
    if v.abs() >= 1e5 || v.abs() < 1e-3 {
        let e = v.abs().log10().floor() as i32;
        return format!(
            "{}×10{}",
            plain(v / 10f64.powi(e), step / 10f64.powi(e)),
            superscript(e)
        );
    }
    plain(v, step)
}

fn plain(v: f64, step: f64) -> String {
    let decimals = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

fn superscript(k: i32) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d.to_digit(10).unwrap_or(0) as usize],
        })
        .collect()
}

/// plotters' f64 axis with the ticks given: labels and major grid lines there, no minor ones.
struct Ticked {
    coord: plotters::coord::types::RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Ticked {
        Ticked {
            coord: (lo..hi).into(),
            ticks,
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.coord.map(v, limit)
    }
    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }
    fn range(&self) -> std::ops::Range<f64> {
        self.coord.range()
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

/// The series a legend lists: those with a name.
fn legend_entries(c: &Chart) -> Vec<&Series> {
    c.series.iter().filter(|s| !s.name.is_empty()).collect()
}

/// A legend, one entry a row from the top of `la`, each drawn as its series is (a line, a
/// dot or a cross), so that markers are explained where the series are.
fn draw_legend<DB: DrawingBackend>(la: &DrawingArea<DB, Shift>, named: &[&Series]) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    for (i, s) in named.iter().enumerate() {
        let y = 40 + 20 * i as i32;
        let col = color(s.color);
        let style = ShapeStyle::from(&col).stroke_width(2);
        match s.kind {
            Kind::Points => la.draw(&Circle::new((16, y), 4, col.filled())),
            Kind::Crosses => la.draw(&Cross::new((16, y), 5, style)),
            Kind::Line | Kind::Bars(_) => {
                la.draw(&PathElement::new(vec![(6, y), (26, y)], style.stroke_width(3)))
            }
        }
        .map_err(e)?;
        la.draw(&Text::new(s.name.clone(), (32, y - 7), ("sans-serif", 12)))
            .map_err(e)?;
    }
    Ok(())
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &Chart,
    legend: bool,
) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    // Points and bars on the axes' scales (log10 of the value on a logarithmic axis).
    type Scaled<'s> = (&'s Series, Vec<(f64, f64)>, Option<Vec<(f64, f64)>>);
    let series: Vec<Scaled<'_>> = c
        .series
        .iter()
        .map(|s| {
            let pts = s
                .points
                .iter()
                .map(|&(x, y)| (axis(x, c.log_x), axis(y, c.log_y)))
                .collect();
            let err = s.err.as_ref().map(|e| {
                e.iter()
                    .map(|&(lo, hi)| (axis(lo, c.log_y), axis(hi, c.log_y)))
                    .collect()
            });
            (s, pts, err)
        })
        .collect();
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let xs = series
        .iter()
        .flat_map(|(_, p, _)| p.iter().filter(|p| finite(p)).map(|p| p.0))
        .chain(c.marks_x.iter().map(|m| axis(m.0, c.log_x)));
    let ys = series.iter().flat_map(|(_, p, err)| {
        p.iter()
            .enumerate()
            .filter(|(_, p)| finite(p))
            .flat_map(move |(i, p)| {
                let (lo, hi) = err.as_ref().map_or((p.1, p.1), |e| e[i]);
                [p.1, lo, hi]
            })
    });
    let (mut x0, mut x1) = range(xs);
    let (mut y0, mut y1) = range(ys);
    if c.series.iter().any(|s| matches!(s.kind, Kind::Bars(_))) {
        y0 = y0.min(0.0);
    }
    // The legend goes beside the data, not over it.
    let named = legend_entries(c);
    let (plot, legend_area) = if legend && !named.is_empty() && named.len() <= 12 {
        let (w, _) = area.dim_in_pixel();
        let (a, b) = area.split_horizontally(w.saturating_sub(190));
        (a, Some(b))
    } else {
        (area.clone(), None)
    };
    if c.equal {
        let (w, h) = plot.dim_in_pixel();
        let (sx, sy) = ((x1 - x0) / w.max(1) as f64, (y1 - y0) / h.max(1) as f64);
        let s = sx.max(sy);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1) = (cx - s * w as f64 / 2.0, cx + s * w as f64 / 2.0);
        (y0, y1) = (cy - s * h as f64 / 2.0, cy + s * h as f64 / 2.0);
    }
    let (lx, ly) = (c.log_x, c.log_y);
    // One x label per 70 px and one y label per 45 px at most, so that none run together.
    let (pw, ph) = plot.dim_in_pixel();
    let (xt, xstep) = ticks(x0, x1, (pw as usize / 70).max(3), lx);
    let (yt, ystep) = ticks(y0, y1, (ph as usize / 45).max(2), ly);
    let mut chart = ChartBuilder::on(&plot)
        .caption(&c.title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(Ticked::new(x0, x1, xt), Ticked::new(y0, y1, yt))
        .map_err(e)?;
    let x_desc = if lx {
        format!("{} (log scale)", c.x_label)
    } else {
        c.x_label.clone()
    };
    let y_desc = if ly {
        format!("{} (log scale)", c.y_label)
    } else {
        c.y_label.clone()
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| tick_label(*v, xstep, lx))
        .y_label_formatter(&|v| tick_label(*v, ystep, ly))
        // A light major grid only: no minor lines competing with the data.
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(e)?;
    for (x, label) in &c.marks_x {
        let x = axis(*x, lx);
        let style = ShapeStyle::from(&BLACK.mix(0.6)).stroke_width(1);
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x, y0), (x, y1)], style)))
            .map_err(e)?;
        chart
            .draw_series(std::iter::once(Text::new(
                format!(" {label}"),
                (x, y1 - 0.04 * (y1 - y0)),
                ("sans-serif", 12),
            )))
            .map_err(e)?;
    }
    for (s, pts, err) in &series {
        let col = color(s.color);
        let style = ShapeStyle::from(&col).stroke_width(2);
        let pts: Vec<(f64, f64)> = pts.iter().copied().filter(finite).collect();
        match s.kind {
            Kind::Line => chart
                .draw_series(LineSeries::new(pts.iter().copied(), style))
                .map(|_| ()),
            Kind::Points => chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 4, col.filled())))
                .map(|_| ()),
            Kind::Crosses => chart
                .draw_series(pts.iter().map(|p| Cross::new(*p, 5, style)))
                .map(|_| ()),
            Kind::Bars(w) => chart
                .draw_series(pts.iter().map(|p| {
                    Rectangle::new(
                        [(p.0 - w / 2.0, 0.0), (p.0 + w / 2.0, p.1)],
                        col.mix(0.7).filled(),
                    )
                }))
                .map(|_| ()),
        }
        .map_err(e)?;
        if let Some(errs) = err {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|&(x, y)| (axis(x, lx), axis(y, ly)))
                        .zip(errs)
                        .filter(|(p, (lo, hi))| finite(p) && lo.is_finite() && hi.is_finite())
                        .map(|(p, &(lo, hi))| ErrorBar::new_vertical(p.0, lo, p.1, hi, style, 6)),
                )
                .map_err(e)?;
        }
    }
    if let Some(la) = legend_area {
        draw_legend(&la, &named)?;
    }
    Ok(())
}

fn draw_heatmap<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, h: &Heatmap) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let (w, _) = root.dim_in_pixel();
    let (area, bar) = root.split_horizontally(w.saturating_sub(110));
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
    let (nx, ny) = (h.x.len(), h.y.len());
    let mut chart = ChartBuilder::on(&area)
        .caption(&h.title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
        .map_err(e)?;
    let xl = |v: &f64| {
        h.x.get(v.floor() as usize)
            .filter(|_| v.fract() == 0.5)
            .cloned()
            .unwrap_or_default()
    };
    let yl = |v: &f64| {
        h.y.get(v.floor() as usize)
            .filter(|_| v.fract() == 0.5)
            .cloned()
            .unwrap_or_default()
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(2 * nx + 1)
        .y_labels(2 * ny + 1)
        .x_label_formatter(&xl)
        .y_label_formatter(&yl)
        .x_desc(h.x_label.as_str())
        .y_desc(h.y_label.as_str())
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(e)?;
    for (j, row) in h.values.iter().enumerate() {
        for (i, &v) in row.iter().enumerate() {
            let fill = if scaled(v).is_finite() {
                viridis(t(v)).filled()
            } else {
                RGBColor(220, 220, 220).filled()
            };
            let (x, y) = (i as f64, j as f64);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x, y), (x + 1.0, y + 1.0)],
                    fill,
                )))
                .map_err(e)?;
            let ink = if t(v) > 0.6 { BLACK } else { WHITE };
            let label = if v.is_finite() {
                tick(v, false)
            } else {
                "–".into()
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label,
                    (x + 0.08, y + 0.6),
                    ("sans-serif", 11).into_font().color(&ink),
                )))
                .map_err(e)?;
        }
    }
    // The colour bar: bottom to top from the smallest to the largest value.
    let (_, bh) = bar.dim_in_pixel();
    let (top, bottom) = (40i32, bh as i32 - 50);
    let steps = 64;
    for k in 0..steps {
        let f = k as f64 / (steps - 1) as f64;
        let y = bottom - ((bottom - top) as f64 * f) as i32;
        bar.draw(&Rectangle::new([(10, y - 3), (30, y + 3)], viridis(f).filled()))
            .map_err(e)?;
    }
    // Ticks along the bar at round values, as on an axis.
    let (bar_ticks, step) = ticks(lo, hi, ((bottom - top) as usize / 45).max(2), h.log);
    for v in bar_ticks {
        let y = bottom - ((bottom - top) as f64 * (v - lo) / (hi - lo)) as i32;
        bar.draw(&PathElement::new(vec![(30, y), (34, y)], BLACK.stroke_width(1)))
            .map_err(e)?;
        bar.draw(&Text::new(
            tick_label(v, step, h.log),
            (36, y - 6),
            ("sans-serif", 12),
        ))
        .map_err(e)?;
    }
    if h.log {
        bar.draw(&Text::new("(log scale)", (4, bottom + 14), ("sans-serif", 11)))
            .map_err(e)?;
    }
    let along = ("sans-serif", 12).into_font().transform(FontTransform::Rotate270);
    bar.draw(&Text::new(
        h.value_label.clone(),
        (92, (top + bottom) / 2 + 40),
        along,
    ))
    .map_err(e)?;
    root.present().map_err(|e| e.to_string())
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    // Panels that list the same series share one legend, at the figure's right.
    let key = |c: &Chart| {
        legend_entries(c)
            .iter()
            .map(|s| (s.name.clone(), s.color, format!("{:?}", s.kind)))
            .collect::<Vec<_>>()
    };
    let shared = f.charts.len() > 1
        && !key(&f.charts[0]).is_empty()
        && f.charts.iter().all(|c| key(c) == key(&f.charts[0]));
    let (grid, legend) = if shared {
        let (w, _) = root.dim_in_pixel();
        let (a, b) = root.split_horizontally(w.saturating_sub(170));
        (a, Some(b))
    } else {
        (root.clone(), None)
    };
    let rows = f.charts.len().div_ceil(f.cols.max(1));
    let areas = grid.split_evenly((rows, f.cols.max(1)));
    for (area, c) in areas.iter().zip(&f.charts) {
        draw_chart(area, c, !shared)?;
    }
    if let Some(la) = legend {
        draw_legend(&la, &legend_entries(&f.charts[0]))?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `stem.svg`, `stem.png` and `stem.pdf` into `dir`; returns the paths.
pub fn save(f: &Figure, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, super::PlotError> {
    write_files(
        f.size,
        dir,
        stem,
        |svg| draw_figure(svg, f),
        |png| draw_figure(png, f),
    )
    .map_err(super::PlotError::Output)
}

/// [`save`] for a heatmap.
pub fn save_heatmap(
    h: &Heatmap,
    size: (u32, u32),
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, super::PlotError> {
    write_files(
        size,
        dir,
        stem,
        |svg| draw_heatmap(svg, h),
        |png| draw_heatmap(png, h),
    )
    .map_err(super::PlotError::Output)
}

type Svg<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Png<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn write_files(
    size: (u32, u32),
    dir: &Path,
    stem: &str,
    svg_draw: impl FnOnce(Svg<'_>) -> Result<(), String>,
    png_draw: impl FnOnce(Png<'_>) -> Result<(), String>,
) -> Result<Vec<PathBuf>, String> {
    register_font();
    let mut svg = String::new();
    svg_draw(SVGBackend::with_string(&mut svg, size).into_drawing_area())?;
    let svg_path = dir.join(format!("{stem}.svg"));
    crate::output::write_atomic(svg_path.clone(), &svg).map_err(|e| e.to_string())?;
    let (w, h) = size;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    png_draw(BitMapBackend::with_buffer(&mut buf, size).into_drawing_area())?;
    let png_path = dir.join(format!("{stem}.png"));
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(&buf).map_err(|e| e.to_string())?;
    }
    #[cfg_attr(not(feature = "pdf"), expect(unused_mut))]
    let mut files = vec![(png_path, bytes)];
    #[cfg(feature = "pdf")]
    files.push((dir.join(format!("{stem}.pdf")), to_pdf(&svg)?));
    for (path, bytes) in &files {
        let tmp = path.with_extension("tmp");
        std::fs::write(&tmp, bytes)
            .and_then(|_| std::fs::rename(&tmp, path))
            .map_err(|e| e.to_string())?;
    }
    Ok(std::iter::once(svg_path)
        .chain(files.into_iter().map(|(p, _)| p))
        .collect())
}

/// The SVG as a vector PDF (svg2pdf, feature `pdf`), its text set in the bundled font, embedded as a subset.
#[cfg(feature = "pdf")]
fn to_pdf(svg: &str) -> Result<Vec<u8>, String> {
    use svg2pdf::usvg;
    let mut opt = usvg::Options::default();
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| format!("SVG to PDF: {e}"))?;
    let mut pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| format!("SVG to PDF: {e:?}"))?;
    sort_resource_entries(&mut pdf);
    Ok(pdf)
}

/// svg2pdf writes a page's resource dictionaries (`/XObject <<`, `/ExtGState <<`, ...) in
/// hash-map order, which changes from run to run; their entries, one `/name N 0 R` per line,
/// are sorted here so that the same figure gives the same bytes. Lines only move within
/// their dictionary, so every object keeps its offset and the cross-reference table holds.
#[cfg(feature = "pdf")]
fn sort_resource_entries(pdf: &mut [u8]) {
    let entry = |l: &[u8]| {
        let t = l.trim_ascii_start();
        t.first() == Some(&b'/') && t.ends_with(b" 0 R") && t.iter().filter(|&&c| c == b' ').count() == 3
    };
    // (start, end) of every line, its newline left out.
    let mut lines: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    for (i, &c) in pdf.iter().enumerate() {
        if c == b'\n' {
            lines.push((start, i));
            start = i + 1;
        }
    }
    let (mut i, mut in_stream) = (0, false);
    while i < lines.len() {
        let line = &pdf[lines[i].0..lines[i].1];
        if in_stream {
            in_stream = line != b"endstream";
        } else if line == b"stream" {
            in_stream = true;
        } else if line.ends_with(b"<<") {
            let mut j = i + 1;
            while j < lines.len() && entry(&pdf[lines[j].0..lines[j].1]) {
                j += 1;
            }
            if j > i + 2 {
                let (from, to) = (lines[i + 1].0, lines[j - 1].1);
                let mut block: Vec<Vec<u8>> =
                    lines[i + 1..j].iter().map(|&(a, b)| pdf[a..b].to_vec()).collect();
                block.sort();
                pdf[from..to].copy_from_slice(&block.join(&b'\n'));
            }
            i = j;
            continue;
        }
        i += 1;
    }
}

#[cfg(all(test, feature = "pdf"))]
mod tests {
    use super::*;

    #[test]
    fn resource_entries_are_sorted_in_place_and_streams_left_alone() {
        let mut pdf = b"<<\n  /XObject <<\n    /xo9 12 0 R\n    /xo10 3 0 R\n  >>\n>>\nstream\n/b 2 0 R\n/a 1 0 R\nendstream\n".to_vec();
        let len = pdf.len();
        sort_resource_entries(&mut pdf);
        assert_eq!(pdf.len(), len, "offsets of every object unchanged");
        let text = String::from_utf8(pdf).unwrap();
        assert!(text.contains("    /xo10 3 0 R\n    /xo9 12 0 R\n"), "{text}");
        assert!(
            text.contains("stream\n/b 2 0 R\n/a 1 0 R\nendstream"),
            "stream bytes untouched: {text}"
        );
    }

    #[test]
    fn a_figure_is_a_pdf_with_its_font_embedded_and_the_same_bytes_each_time() {
        let dir = std::env::temp_dir().join(format!("shoal-pdf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let chart = Chart {
            title: "t".into(),
            series: (0..3)
                .map(|i| {
                    Series::new(
                        format!("s{i}"),
                        vec![(1.0, 1.0 + i as f64), (100.0, 2.0)],
                        Kind::Line,
                        i,
                    )
                })
                .collect(),
            log_x: true,
            ..Default::default()
        };
        let fig = Figure {
            charts: vec![chart],
            cols: 1,
            size: (400, 300),
        };
        let read = || std::fs::read(dir.join("f.pdf")).unwrap();
        save(&fig, &dir, "f").unwrap();
        let first = read();
        save(&fig, &dir, "f").unwrap();
        assert_eq!(first, read());
        assert!(first.starts_with(b"%PDF"));
        assert!(
            first.windows(9).any(|w| w == b"FontFile2"),
            "the font is embedded"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[cfg(test)]
mod tick_tests {
    use super::{tick_label, ticks};

    fn labels(lo: f64, hi: f64, max: usize, log: bool) -> Vec<String> {
        let (t, step) = ticks(lo, hi, max, log);
        t.iter().map(|v| tick_label(*v, step, log)).collect()
    }

    #[test]
    fn steps_are_one_two_or_five_times_a_power_of_ten() {
        for (lo, hi, max) in [
            (0.0, 7.3, 8),
            (22.0, 29.5, 5),
            (0.0, 0.35, 5),
            (-3.0, 1e4, 6),
            (1.0, 1.07, 4),
        ] {
            let (t, step) = ticks(lo, hi, max, false);
            let m = step / 10f64.powf(step.log10().floor());
            assert!(
                [1.0, 2.0, 5.0].iter().any(|x| (m - x).abs() < 1e-9),
                "{lo}..{hi}: step {step}"
            );
            assert!(t.len() <= max && t.len() >= 2, "{lo}..{hi}: {t:?}");
            assert!(t.iter().all(|v| *v >= lo - 1e-9 && *v <= hi + 1e-9));
        }
    }

    /// The labels the issue found ("1.00, 2.00 …" for an edge count, "5.0010.015.0…") come
    /// out with the decimals their step needs.
    #[test]
    fn labels_carry_exactly_the_decimals_of_their_step() {
        assert_eq!(
            labels(-0.35, 7.35, 8, false),
            ["0", "1", "2", "3", "4", "5", "6", "7"]
        );
        assert_eq!(labels(21.6, 29.4, 5, false), ["22", "24", "26", "28"]);
        assert_eq!(labels(0.0, 0.35, 5, false), ["0", "0.1", "0.2", "0.3"]);
        assert_eq!(labels(0.0, 300.0, 4, false), ["0", "100", "200", "300"]);
        assert_eq!(labels(1.0, 1.07, 4, false), ["1.00", "1.02", "1.04", "1.06"]);
        assert_eq!(labels(0.0, 4e5, 3, false), ["0", "2×10⁵", "4×10⁵"]);
        assert_eq!(labels(0.0, 0.0004, 3, false), ["0", "2×10⁻⁴", "4×10⁻⁴"]);
    }

    #[test]
    fn a_log_axis_is_labelled_at_decades() {
        assert_eq!(
            labels(-2.2, 3.1, 8, true),
            ["0.01", "0.1", "1", "10", "100", "1000"]
        );
        assert_eq!(labels(-6.5, 0.5, 4, true), ["10⁻⁶", "10⁻⁴", "0.01", "1"]);
    }
}
