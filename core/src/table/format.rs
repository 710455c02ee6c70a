//! `shoal table`'s output: Markdown (the default, as results/ tables read), CSV (one row per
//! comparison, for scripts) or LaTeX (booktabs, numbers in siunitx's `\num{}`).

use super::{Cell, Comparison, Comparisons, Verdict};
use crate::metrics::censored_at_end;
use crate::stats::ALPHA;

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
pub enum Format {
    Markdown,
    Csv,
    Latex,
}

impl Format {
    /// Every format's name, as `--format` takes it.
    pub const NAMES: &'static [&'static str] = <Format as strum::VariantNames>::VARIANTS;
}

/// Three significant digits, plain below 10⁶ and above 10⁻³ (else scientific); NaN as "–".
pub fn number(x: f64) -> String {
    if x.is_nan() {
        return "–".into();
    }
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&e) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - e).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A p value as tables print it.
fn p_text(p: f64) -> String {
    match p {
        p if p.is_nan() => "–".into(),
        p if p < 0.001 => "< 0.001".into(),
        p => format!("{p:.3}"),
    }
}

/// The text of the table in `format`.
pub fn write(c: &Comparisons, format: Format) -> String {
    match format {
        Format::Csv => csv(c),
        Format::Markdown => grid(c, false),
        Format::Latex => grid(c, true),
    }
}

/// One line per (row, metric): the row's keys, the metric, its summary and its comparison,
/// with full precision.
fn csv(c: &Comparisons) -> String {
    let mut out: Vec<String> = c.group_keys.clone();
    out.push(c.by.clone());
    out.extend(
        [
            "runs",
            "metric",
            "median",
            "q1",
            "q3",
            "censored",
            "with_event",
            "difference",
            "ci_low",
            "ci_high",
            "ci_level",
            "test",
            "p",
            "p_holm",
            "delta",
            "p_equivalence",
            "p_equivalence_holm",
            "verdict",
        ]
        .map(String::from),
    );
    let mut text = out.join(",") + "\n";
    let f = |x: f64| if x.is_nan() { String::new() } else { format!("{x}") };
    for r in &c.rows {
        for (m, cell) in c.metrics.iter().zip(&r.cells) {
            let mut line: Vec<String> = r.group.iter().map(|(_, v)| v.clone()).collect();
            line.push(r.value.clone());
            line.push(r.runs.to_string());
            line.push(m.label());
            let (summary, test) = match cell {
                Cell::Values {
                    median,
                    q1,
                    q3,
                    censored,
                    ..
                } => (
                    [f(*median), f(*q1), f(*q3), censored.to_string(), String::new()],
                    if c.paired { "wilcoxon" } else { "mann-whitney" },
                ),
                Cell::Events { with, .. } => (
                    [
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        with.to_string(),
                    ],
                    if c.paired { "mcnemar" } else { "fisher" },
                ),
            };
            line.extend(summary);
            match cell.against() {
                Some(a) => {
                    let (lo, hi) = a.interval.unwrap_or((f64::NAN, f64::NAN));
                    let level = if a.interval.is_some() {
                        f(c.level)
                    } else {
                        String::new()
                    };
                    line.extend([
                        f(a.difference),
                        f(lo),
                        f(hi),
                        level,
                        test.into(),
                        f(a.p),
                        f(a.holm),
                    ]);
                    line.extend([f(a.delta), f(a.equivalence), f(a.equivalence_holm)]);
                    line.push(verdict_word(a.verdict()).into());
                }
                None => line.extend(std::iter::repeat_n(String::new(), 11)),
            }
            text += &(line.join(",") + "\n");
        }
    }
    text
}

/// A verdict as the CSV names it.
fn verdict_word(v: Verdict) -> &'static str {
    match v {
        Verdict::Higher => "higher",
        Verdict::Lower => "lower",
        Verdict::Equivalent => "equivalent",
        Verdict::None => "",
    }
}

/// The interval's level as a percentage, to 4 decimals without trailing zeros: 95, 99.9667.
fn level_text(level: f64) -> String {
    let t = format!("{:.4}", level * 100.0);
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Markdown or LaTeX: a row per (group, value), a column per metric's summary and one per
/// its comparison with the baseline; then what the tests find.
fn grid(c: &Comparisons, latex: bool) -> String {
    let num = |x: f64| match latex && x.is_finite() {
        true => format!("\\num{{{}}}", number(x)),
        false => number(x),
    };
    let mut head: Vec<String> = c.group_keys.clone();
    head.push(c.by.clone());
    head.push("runs".into());
    for m in &c.metrics {
        match m.event_above {
            None => head.push(format!("{} (median [IQR])", m.name)),
            Some(_) => head.push(m.label()),
        }
        head.push(format!("{}: against {} = {}", m.label(), c.by, c.baseline));
    }
    let mut lines: Vec<Vec<String>> = Vec::new();
    for r in &c.rows {
        let mut line: Vec<String> = r.group.iter().map(|(_, v)| v.clone()).collect();
        line.push(r.value.clone());
        line.push(r.runs.to_string());
        for cell in &r.cells {
            line.push(match cell {
                Cell::Values {
                    median,
                    q1,
                    q3,
                    censored,
                    bounds,
                    ..
                } => {
                    // A quantile resting on a censored run is a lower bound.
                    let q = |x: f64, bound: bool| match bound {
                        true => format!("≥ {}", num(x)),
                        false => num(x),
                    };
                    let never = match censored {
                        0 => String::new(),
                        k => format!(" ({k} of {} never)", r.runs),
                    };
                    format!(
                        "{} [{} – {}]{never}",
                        q(*median, bounds[0]),
                        q(*q1, bounds[1]),
                        q(*q3, bounds[2])
                    )
                }
                Cell::Events { with, of, .. } => format!("{with}/{of}"),
            });
            line.push(match cell.against() {
                None => "(baseline)".into(),
                Some(a) => {
                    let interval = a
                        .interval
                        .map(|(lo, hi)| format!(" [{}, {}]", num(lo), num(hi)))
                        .unwrap_or_default();
                    let within = match a.delta.is_nan() {
                        true => String::new(),
                        false => format!("; within ±{}: Holm {}", num(a.delta), p_text(a.equivalence_holm)),
                    };
                    format!(
                        "Δ {}{interval}, p {}, Holm {}{within}",
                        num(a.difference),
                        p_text(a.p),
                        p_text(a.holm)
                    )
                }
            });
        }
        lines.push(line);
    }
    let design = match c.paired {
        true => "runs paired by seed: Wilcoxon signed-rank test, exact McNemar test for runs with an event",
        false => "independent runs: Mann–Whitney U test, Fisher's exact test for runs with an event",
    };
    let tests = c
        .rows
        .iter()
        .flat_map(|r| &r.cells)
        .filter(|x| x.against().is_some())
        .count();
    let mut notes = format!(
        "Against {} = {} ({design}; Δ: the difference of medians, or of the fractions of runs with the event, with its percentile-bootstrap {} % interval, Bonferroni-adjusted over the table's tests; Holm over the table's {tests} p values, α = {ALPHA}; a difference is a finding only when it holds and is at least the metric's smallest effect δ, and \"within ±δ\" is the two one-sided tests of equivalence (TOST) with the same rank test, Holm over the table).",
        c.by,
        c.baseline,
        level_text(c.level),
    );
    for m in c
        .metrics
        .iter()
        .filter(|m| m.event_above.is_none() && censored_at_end(&m.name))
    {
        let never: usize = c
            .rows
            .iter()
            .filter_map(
                |r| match &r.cells[c.metrics.iter().position(|x| x == m).unwrap_or(0)] {
                    Cell::Values { censored, .. } => Some(*censored),
                    Cell::Events { .. } => None,
                },
            )
            .sum();
        let runs: usize = c.rows.iter().map(|r| r.runs).sum();
        notes += &format!(
            " {}: a run where it never came ({never} of {runs}) counts as censored at the end of the group's longest run and ranks last; a quantile marked ≥ rests on one.",
            m.name
        );
    }
    if c.failed > 0 {
        notes += &format!(" {} runs that did not end ok are left out.", c.failed);
    }
    if c.torn > 0 {
        notes += &format!(" {} torn rows of runs.csv are left out.", c.torn);
    }
    let verdicts = verdicts(c);
    if latex {
        let mut t = format!("\\begin{{tabular}}{{{}}}\n\\toprule\n", "l".repeat(head.len()));
        t += &(head.iter().map(|h| tex(h)).collect::<Vec<_>>().join(" & ") + " \\\\\n\\midrule\n");
        for l in &lines {
            t += &(l.iter().map(|x| tex_cell(x)).collect::<Vec<_>>().join(" & ") + " \\\\\n");
        }
        t += "\\bottomrule\n\\end{tabular}\n\n";
        t += &tex(&notes);
        t += "\n";
        for v in verdicts {
            t += &format!("\n{}\n", tex(&v));
        }
        return t;
    }
    let mut t = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for l in &lines {
        t += &format!("| {} |\n", l.join(" | "));
    }
    t += &format!("\n{notes}\n");
    if !verdicts.is_empty() {
        t += "\n";
    }
    for v in verdicts {
        t += &format!("- {v}\n");
    }
    t
}

/// One line per comparison with a verdict (a finding, or equivalence within ±δ), and per
/// difference that holds but is smaller than δ: which way it goes, where.
fn verdicts(c: &Comparisons) -> Vec<String> {
    let mut out = Vec::new();
    for r in &c.rows {
        for (m, cell) in c.metrics.iter().zip(&r.cells) {
            let Some(a) = cell.against() else { continue };
            let at: Vec<String> = r.group.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let at = match at.is_empty() {
                true => String::new(),
                false => format!(" at {}", at.join(", ")),
            };
            let base = format!("{} = {}{at}", c.by, c.baseline);
            let (event, name, delta) = (m.event_above.is_some(), &m.name, number(a.delta));
            let said = match (a.verdict(), event) {
                (Verdict::Higher, false) => format!("{name} higher than at {base}"),
                (Verdict::Lower, false) => format!("{name} lower than at {base}"),
                (Verdict::Higher, true) => format!("more {} than at {base}", m.label()),
                (Verdict::Lower, true) => format!("fewer {} than at {base}", m.label()),
                (Verdict::Equivalent, _) => format!(
                    "{name} within ±{delta} of {base} (equivalent: TOST Holm p {})",
                    p_text(a.equivalence_holm)
                ),
                (Verdict::None, _) if small_but_holds(a) => format!(
                    "{name} differs from {base} by {}, less than its smallest effect {delta} (no finding",
                    number(a.difference)
                ),
                (Verdict::None, _) => continue,
            };
            let holm = match a.verdict() {
                Verdict::Equivalent => String::new(),
                Verdict::None => format!("; Holm p {})", p_text(a.holm)),
                _ => format!(" (Holm p {})", p_text(a.holm)),
            };
            out.push(format!("{} = {}: {said}{holm}", c.by, r.value));
        }
    }
    out
}

/// A difference that holds after Holm but is smaller than the metric's smallest effect.
fn small_but_holds(a: &Comparison) -> bool {
    a.holm < ALPHA && a.difference.abs() < a.delta
}

/// Text for LaTeX: its special characters escaped.
fn tex(s: &str) -> String {
    s.replace('\\', "\\textbackslash{}")
        .replace('_', "\\_")
        .replace('%', "\\%")
        .replace('&', "\\&")
        .replace('#', "\\#")
        .replace('Δ', "$\\Delta$")
        .replace('α', "$\\alpha$")
        .replace('–', "--")
        .replace('<', "$<$")
        .replace('>', "$>$")
}

/// A cell's text for LaTeX, keeping its `\num{}`.
fn tex_cell(s: &str) -> String {
    s.split("\\num{")
        .enumerate()
        .map(|(i, part)| match i {
            0 => tex(part),
            _ => match part.split_once('}') {
                Some((n, rest)) => format!("\\num{{{n}}}{}", tex(rest)),
                None => tex(part),
            },
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_three_significant_digits() {
        assert_eq!(number(0.0123456), "0.0123");
        assert_eq!(number(123.456), "123");
        assert_eq!(number(1.5), "1.50");
        assert_eq!(number(1234567.0), "1.23e6");
        assert_eq!(number(f64::NAN), "–");
        assert_eq!(
            tex_cell("\\num{1.50} [\\num{0.100} – x_y]"),
            "\\num{1.50} [\\num{0.100} -- x\\_y]"
        );
    }
}
