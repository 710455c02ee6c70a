//! Axis ticks as a reader expects them: steps of 1, 2 or 5 × 10ⁿ, labels with exactly the
//! decimals the step needs, scientific notation for large and small values, and decades on
//! a logarithmic axis.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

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

/// A tick's label with exactly the decimals its step needs (integers for whole steps, zero
/// too); beyond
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
        // Zero as its neighbours are written ("0.0" beside "0.1"), or "0" beside 2×10⁻⁴.
        return if step < 1e-3 { "0".into() } else { plain(0.0, step) };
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

/// `v` with the decimals `step` needs, and a minus sign (−), not a hyphen, as type sets it.
fn plain(v: f64, step: f64) -> String {
    let decimals = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
    format!("{v:.decimals$}").replace('-', "−")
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
pub(super) struct Ticked {
    coord: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ticked {
    pub(super) fn new(lo: f64, hi: f64, ticks: Vec<f64>) -> Ticked {
        Ticked {
            coord: (lo..hi).into(),
            ticks,
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.coord.map(v, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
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

/// A value as a reader expects it in a table cell: three significant digits.
pub fn significant(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

#[cfg(test)]
mod tests {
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
        assert_eq!(labels(0.0, 0.35, 5, false), ["0.0", "0.1", "0.2", "0.3"]);
        assert_eq!(labels(0.0, 300.0, 4, false), ["0", "100", "200", "300"]);
        assert_eq!(labels(1.0, 1.07, 4, false), ["1.00", "1.02", "1.04", "1.06"]);
        assert_eq!(labels(0.0, 4e5, 3, false), ["0", "2×10⁵", "4×10⁵"]);
        assert_eq!(labels(0.0, 0.0004, 3, false), ["0", "2×10⁻⁴", "4×10⁻⁴"]);
        assert_eq!(labels(-0.2, 0.2, 3, false), ["−0.2", "0.0", "0.2"]);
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
