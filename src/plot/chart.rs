//! A small figure model (charts of line, point, cross and bar series, laid out in a grid)
//! rendered to SVG and to PNG with an embedded font, so text renders on machines without
//! system fonts.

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
    /// Half-widths of error bars, one per point.
    pub err: Option<Vec<f64>>,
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
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub charts: Vec<Chart>,
    pub cols: usize,
    pub size: (u32, u32),
}

fn color(i: usize) -> RGBColor {
    const P: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    P[i % P.len()]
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

fn draw_chart<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> Result<(), String> {
    let e = |x: DrawingAreaErrorKind<DB::ErrorType>| x.to_string();
    let xs = c.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let ys = c.series.iter().flat_map(|s| {
        s.points.iter().enumerate().flat_map(move |(i, p)| {
            let d = s.err.as_ref().map(|e| e[i]).unwrap_or(0.0);
            [p.1 - d, p.1 + d]
        })
    });
    let (mut x0, mut x1) = range(xs);
    let (mut y0, mut y1) = range(ys);
    if c.series.iter().any(|s| matches!(s.kind, Kind::Bars(_))) {
        y0 = y0.min(0.0);
    }
    if c.equal {
        let (w, h) = area.dim_in_pixel();
        let (sx, sy) = ((x1 - x0) / w.max(1) as f64, (y1 - y0) / h.max(1) as f64);
        let s = sx.max(sy);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1) = (cx - s * w as f64 / 2.0, cx + s * w as f64 / 2.0);
        (y0, y1) = (cy - s * h as f64 / 2.0, cy + s * h as f64 / 2.0);
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(e)?;
    let legend = c.series.iter().filter(|s| !s.name.is_empty()).count();
    for s in &c.series {
        let col = color(s.color);
        let style = ShapeStyle::from(&col).stroke_width(2);
        let ann = match s.kind {
            Kind::Line => chart
                .draw_series(LineSeries::new(s.points.iter().copied(), style))
                .map_err(e)?,
            Kind::Points => chart
                .draw_series(s.points.iter().map(|p| Circle::new(*p, 4, col.filled())))
                .map_err(e)?,
            Kind::Crosses => chart
                .draw_series(s.points.iter().map(|p| Cross::new(*p, 5, style)))
                .map_err(e)?,
            Kind::Bars(w) => chart
                .draw_series(s.points.iter().map(|p| {
                    Rectangle::new(
                        [(p.0 - w / 2.0, 0.0), (p.0 + w / 2.0, p.1)],
                        col.mix(0.7).filled(),
                    )
                }))
                .map_err(e)?,
        };
        if !s.name.is_empty() && legend <= 12 {
            ann.label(s.name.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], ShapeStyle::from(&col).stroke_width(2))
            });
        }
        if let Some(errs) = &s.err {
            chart
                .draw_series(
                    s.points
                        .iter()
                        .zip(errs)
                        .map(|(p, d)| ErrorBar::new_vertical(p.0, p.1 - d, p.1, p.1 + d, style, 6)),
                )
                .map_err(e)?;
        }
    }
    if legend > 0 && legend <= 12 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(e)?;
    }
    Ok(())
}

fn draw_figure<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let rows = f.charts.len().div_ceil(f.cols.max(1));
    let areas = root.split_evenly((rows, f.cols.max(1)));
    for (area, c) in areas.iter().zip(&f.charts) {
        draw_chart(area, c)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Writes `stem.svg` and `stem.png` into `dir`; returns both paths.
pub fn save(f: &Figure, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, super::PlotError> {
    write_files(f, dir, stem).map_err(super::PlotError::Output)
}

fn write_files(f: &Figure, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, String> {
    register_font();
    let mut svg = String::new();
    draw_figure(SVGBackend::with_string(&mut svg, f.size).into_drawing_area(), f)?;
    let svg_path = dir.join(format!("{stem}.svg"));
    crate::output::write_atomic(svg_path.clone(), &svg).map_err(|e| e.to_string())?;
    let (w, h) = f.size;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    draw_figure(
        BitMapBackend::with_buffer(&mut buf, f.size).into_drawing_area(),
        f,
    )?;
    let png_path = dir.join(format!("{stem}.png"));
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(&buf).map_err(|e| e.to_string())?;
    }
    let tmp = png_path.with_extension("png.tmp");
    std::fs::write(&tmp, &bytes)
        .and_then(|_| std::fs::rename(&tmp, &png_path))
        .map_err(|e| e.to_string())?;
    Ok(vec![svg_path, png_path])
}
