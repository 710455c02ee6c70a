//! Writing a figure: SVG (its size in inches), PNG at 300 dpi with the bundled font, and
//! a vector PDF (feature `pdf`) whose bytes are the same each time.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::PlotError;

/// DejaVu Sans (Bitstream Vera licence, see assets/fonts/DejaVuSans-LICENSE.txt).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(super) fn register_font() {
    REGISTER.call_once(|| {
        // The font is bundled and valid; a failure would only lose text in PNGs.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Points to pixels: 4/3 in the SVG (CSS's 96 px per inch), 300/72 in the PNG (300 dpi).
#[derive(Debug, Clone, Copy)]
pub struct Ink(f64);

impl Ink {
    pub const SVG: Ink = Ink(96.0 / 72.0);
    pub const PNG: Ink = Ink(300.0 / 72.0);

    pub fn px(self, pt: f64) -> i32 {
        (pt * self.0).round() as i32
    }

    /// Pixels back to points.
    pub(super) fn pt(self, px: f64) -> f64 {
        px / self.0
    }

    /// Text of `pt` points (plotters sets a font of size s at s / 1.24 pixels).
    pub(super) fn font(self, pt: f64) -> FontDesc<'static> {
        ("sans-serif", pt * self.0 * 1.24).into_font()
    }

    pub(super) fn stroke(self, pt: f64) -> u32 {
        self.px(pt).max(1) as u32
    }
}

/// What plotters could not draw: its message (its error types are generic over the backend).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> DrawError {
        DrawError(e.to_string())
    }
}

/// A drawing's result.
pub(super) type Drawn<T = ()> = Result<T, DrawError>;

pub(super) type Svg<'a> = DrawingArea<SVGBackend<'a>, Shift>;
pub(super) type Png<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Writes `stem.svg`, sized in inches, `stem.png` at 300 dpi and, with the `pdf` feature,
/// `stem.pdf` into `dir`; `size` is in points. Returns the paths.
pub(super) fn write_files(
    size: (f64, f64),
    dir: &Path,
    stem: &str,
    svg_draw: impl FnOnce(Svg<'_>, Ink) -> Drawn,
    png_draw: impl FnOnce(Png<'_>, Ink) -> Drawn,
) -> Result<Vec<PathBuf>, PlotError> {
    let svg_path = dir.join(format!("{stem}.svg"));
    let png_path = dir.join(format!("{stem}.png"));
    register_font();
    let pixels = |ink: Ink| (ink.px(size.0) as u32, ink.px(size.1) as u32);
    let (sw, sh) = pixels(Ink::SVG);
    let mut svg = String::new();
    svg_draw(
        SVGBackend::with_string(&mut svg, (sw, sh)).into_drawing_area(),
        Ink::SVG,
    )
    .map_err(|e| PlotError::output(&svg_path, e))?;
    // The drawing's units stay pixels (its viewBox); its size on paper is in inches.
    let svg = svg.replacen(
        &format!("width=\"{sw}\" height=\"{sh}\""),
        &format!(
            "width=\"{:.3}in\" height=\"{:.3}in\"",
            size.0 / 72.0,
            size.1 / 72.0
        ),
        1,
    );
    crate::output::write_atomic(svg_path.clone(), &svg).map_err(|e| PlotError::output(&svg_path, e))?;
    let (w, h) = pixels(Ink::PNG);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    png_draw(
        BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
        Ink::PNG,
    )
    .map_err(|e| PlotError::output(&png_path, e))?;
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // 300 dots per inch, as pixels per metre (pHYs): 300 / 0.0254.
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: DOTS_PER_METRE,
            yppu: DOTS_PER_METRE,
            unit: png::Unit::Meter,
        }));
        let mut wr = enc.write_header().map_err(|e| PlotError::output(&png_path, e))?;
        wr.write_image_data(&buf)
            .map_err(|e| PlotError::output(&png_path, e))?;
    }
    #[cfg_attr(not(feature = "pdf"), expect(unused_mut))]
    let mut files = vec![(png_path, bytes)];
    #[cfg(feature = "pdf")]
    {
        let pdf_path = dir.join(format!("{stem}.pdf"));
        let pdf = to_pdf(&svg).map_err(|e| PlotError::output(&pdf_path, format!("SVG to PDF: {e}")))?;
        files.push((pdf_path, pdf));
    }
    for (path, bytes) in &files {
        crate::output::write_atomic(path.clone(), bytes).map_err(|e| PlotError::output(path, e))?;
    }
    Ok(std::iter::once(svg_path)
        .chain(files.into_iter().map(|(p, _)| p))
        .collect())
}

/// 300 dpi in pixels per metre, as PNG's pHYs chunk gives resolution.
pub const DOTS_PER_METRE: u32 = 11_811;

/// The SVG as a vector PDF (svg2pdf, feature `pdf`), its text set in the bundled font, embedded as a subset.
#[cfg(feature = "pdf")]
fn to_pdf(svg: &str) -> Result<Vec<u8>, Box<dyn std::error::Error + Send + Sync>> {
    use svg2pdf::usvg;
    let mut opt = usvg::Options::default();
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(svg, &opt)?;
    let mut pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions::default(),
    )
    .map_err(|e| format!("{e:?}"))?;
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
    use super::super::chart::{Chart, Figure, Kind, Series, save};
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
        let dir = tempfile::tempdir().unwrap();
        let dir = dir.path();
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
            aspect: 0.75,
            width_in: 3.5,
        };
        let read = || std::fs::read(dir.join("f.pdf")).unwrap();
        save(&fig, dir, "f").unwrap();
        let first = read();
        save(&fig, dir, "f").unwrap();
        assert_eq!(first, read());
        assert!(first.starts_with(b"%PDF"));
        assert!(
            first.windows(9).any(|w| w == b"FontFile2"),
            "the font is embedded"
        );
    }
}
