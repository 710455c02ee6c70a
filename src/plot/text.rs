//! Text in a figure, in points: the type sizes and margins, how wide a text is, titles
//! broken to fit, tick labels that fit side by side, and labels shortened or thinned to fit.

use super::ticks::{tick_label, ticks};

/// Type sizes in points (1/72 in): placed at its width, a figure shows 8–9 pt text.
pub(super) const TITLE_PT: f64 = 9.0;
pub(super) const TEXT_PT: f64 = 8.0;

/// Space around a panel's plot, and a legend row's height, in points.
pub(super) const MARGIN_PT: f64 = 4.0;
pub(super) const ROW_PT: f64 = 11.0;

/// The x axis' band below a plot: tick labels, then the axis' name.
pub(super) const X_BAND_PT: f64 = 2.0 * TEXT_PT + 10.0;

/// A title broken into lines that fit `width` points, at spaces.
pub(super) fn title_lines(title: &str, width: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in title.split_whitespace() {
        match lines.last_mut() {
            Some(l) if text_pt(&format!("{l} {word}"), TITLE_PT) <= width - 2.0 * MARGIN_PT => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// The band a title takes above its plot, in points (none for no title).
pub(super) fn title_band(title: &str, width: f64) -> f64 {
    match title_lines(title, width).len() {
        0 => 0.0,
        n => n as f64 * (TITLE_PT + 2.0) + 4.0,
    }
}

/// A text's width in points, for layout: DejaVu Sans's glyphs average about 0.6 em (digits
/// 0.636 em).
pub(super) fn text_pt(s: &str, size: f64) -> f64 {
    0.62 * size * s.chars().count() as f64
}

pub(super) fn labels(t: &(Vec<f64>, f64), log: bool) -> Vec<String> {
    t.0.iter().map(|v| tick_label(*v, t.1, log)).collect()
}

/// The y axis' band: its widest tick label, the tick marks, and its name turned on its side.
pub(super) fn y_band(t: &(Vec<f64>, f64), log: bool) -> f64 {
    let widest = labels(t, log)
        .iter()
        .map(|l| text_pt(l, TEXT_PT))
        .fold(0.0, f64::max);
    widest + TEXT_PT + 12.0
}

/// As many x ticks as fit side by side with a space between their labels.
pub(super) fn x_ticks(lo: f64, hi: f64, width: f64, log: bool) -> (Vec<f64>, f64) {
    let mut max = ((width / 22.0) as usize).max(2);
    loop {
        let t = ticks(lo, hi, max, log);
        let need: f64 = labels(&t, log).iter().map(|l| text_pt(l, TEXT_PT) + 8.0).sum();
        if need <= width || max <= 2 {
            return t;
        }
        max -= 1;
    }
}

/// `label` cut to `room` points, its end replaced by an ellipsis where it is longer.
pub(super) fn fit(label: &str, room: f64) -> String {
    if text_pt(label, TEXT_PT) <= room {
        return label.to_string();
    }
    let keep = ((room / text_pt("x", TEXT_PT)) as usize).saturating_sub(1);
    label.chars().take(keep).chain(std::iter::once('…')).collect()
}

/// Labels of a heatmap's columns or rows, every `k`-th one where they would run together
/// (labels a caller left empty already say which cells go unlabelled: kept as they are).
pub(super) fn thinned(labels: &[String], room_each: f64, size: impl Fn(&str) -> f64) -> Vec<String> {
    if labels.iter().any(String::is_empty) {
        return labels.to_vec();
    }
    let need = labels.iter().map(|l| size(l)).fold(0.0, f64::max);
    let k = (need / room_each.max(1e-9)).ceil().max(1.0) as usize;
    labels
        .iter()
        .enumerate()
        .map(|(i, l)| if i % k == 0 { l.clone() } else { String::new() })
        .collect()
}
