//! `shoal table`'s output: Markdown (the default, as results/ tables read), CSV (one row per
//! comparison, for scripts) or LaTeX (booktabs, numbers in siunitx's `\num{}`).

use super::{Cell, Comparison, Comparisons, Part, Verdict};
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

/// The test each kind of metric gets, by design.
fn test_name(paired: bool, event: bool) -> &'static str {
    match (paired, event) {
        (true, false) => "wilcoxon",
        (false, false) => "mann-whitney",
        (true, true) => "mcnemar",
        (false, true) => "fisher",
    }
}

/// One line per (comparison, row, metric): every swept key's value, the compared key and its
/// baseline, the metric, its summary and its comparison, with full precision.
fn csv(c: &Comparisons) -> String {
    let mut head: Vec<String> = c.swept.clone();
    head.extend(
        [
            "by",
            "against",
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
    let mut text = head.iter().map(|x| csv_field(x)).collect::<Vec<_>>().join(",") + "\n";
    let f = |x: f64| if x.is_nan() { String::new() } else { format!("{x}") };
    for part in &c.parts {
        for r in &part.rows {
            let keys = c.swept.iter().map(|k| match *k == part.by {
                true => r.value.clone(),
                false => r
                    .group
                    .iter()
                    .find(|(g, _)| g == k)
                    .map(|(_, v)| v.clone())
                    .unwrap_or_default(),
            });
            for (m, cell) in c.metrics.iter().zip(&r.cells) {
                let mut line: Vec<String> = keys.clone().collect();
                line.extend([
                    part.by.clone(),
                    part.baseline.clone(),
                    r.runs.to_string(),
                    m.label(),
                ]);
                let summary: [String; 5] = match cell {
                    Cell::Values {
                        median,
                        q1,
                        q3,
                        censored,
                        ..
                    } => [f(*median), f(*q1), f(*q3), censored.to_string(), String::new()],
                    Cell::Events { with, .. } => [
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        with.to_string(),
                    ],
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
                        let test = test_name(part.paired, m.is_event()).to_string();
                        line.extend([f(a.difference), f(lo), f(hi), level, test, f(a.p), f(a.holm)]);
                        line.extend([f(a.delta), f(a.equivalence), f(a.equivalence_holm)]);
                        line.push(verdict_word(a.verdict()).into());
                    }
                    None => line.extend(std::iter::repeat_n(String::new(), 11)),
                }
                text += &(line.iter().map(|x| csv_field(x)).collect::<Vec<_>>().join(",") + "\n");
            }
        }
    }
    text
}

/// A CSV field, quoted where it holds a comma, a quote or a line end (RFC 4180).
fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    match s.contains([',', '"', '\n', '\r']) {
        true => format!("\"{}\"", s.replace('"', "\"\"")).into(),
        false => s.into(),
    }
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

/// Markdown or LaTeX: per comparison, a row per (group, value), a column per metric's
/// summary and one per its comparison with the baseline; then what the tests find.
fn grid(c: &Comparisons, latex: bool) -> String {
    let num = |x: f64| match latex && x.is_finite() {
        true => format!("\\num{{{}}}", number(x)),
        false => number(x),
    };
    let tests = c.tests().count();
    let mut t = String::new();
    for part in &c.parts {
        let mut head: Vec<String> = part.group_keys.clone();
        head.extend([part.by.clone(), "runs".into()]);
        for m in &c.metrics {
            head.push(match m.is_event() {
                false => format!("{} (median [IQR])", m.name()),
                true => m.label(),
            });
            head.push(format!("{}: against {} = {}", m.label(), part.by, part.baseline));
        }
        let mut lines: Vec<Vec<String>> = Vec::new();
        for r in &part.rows {
            let mut line: Vec<String> = r.group.iter().map(|(_, v)| v.clone()).collect();
            line.push(r.value.clone());
            line.push(r.runs.to_string());
            for cell in &r.cells {
                line.push(summary_text(cell, r.runs, &num));
                line.push(match cell.against() {
                    None => "(baseline)".into(),
                    Some(a) => comparison_text(a, &num),
                });
            }
            lines.push(line);
        }
        let notes = notes(c, part, tests);
        let verdicts = verdicts(c, part);
        if latex {
            t += &format!("\\begin{{tabular}}{{{}}}\n\\toprule\n", "l".repeat(head.len()));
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
            continue;
        }
        if !t.is_empty() {
            t += "\n";
        }
        t += &format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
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
    }
    t
}

/// A cell's summary: median [IQR] (a quantile resting on a censored run marked ≥, and the
/// runs that never did), or the runs with the event.
fn summary_text(cell: &Cell, runs: usize, num: &dyn Fn(f64) -> String) -> String {
    match cell {
        Cell::Values {
            median,
            q1,
            q3,
            censored,
            bounds,
            ..
        } => {
            let q = |x: f64, bound: bool| match bound {
                true => format!("≥ {}", num(x)),
                false => num(x),
            };
            let never = match censored {
                0 => String::new(),
                k => format!(" ({k} of {runs} never)"),
            };
            format!(
                "{} [{} – {}]{never}",
                q(*median, bounds[0]),
                q(*q1, bounds[1]),
                q(*q3, bounds[2])
            )
        }
        Cell::Events { with, of, .. } => format!("{with}/{of}"),
    }
}

/// A comparison: Δ [interval], p, Holm, and the equivalence test's Holm p.
fn comparison_text(a: &Comparison, num: &dyn Fn(f64) -> String) -> String {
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

/// What a comparison's table rests on: the design, the interval's level, the family, the
/// rules for findings and censoring, and what was left out.
fn notes(c: &Comparisons, part: &Part, tests: usize) -> String {
    let design = match part.paired {
        true => "runs paired by seed: Wilcoxon signed-rank test, exact McNemar test for runs with an event",
        false => "independent runs: Mann–Whitney U test, Fisher's exact test for runs with an event",
    };
    let mut notes = format!(
        "Against {} = {} ({design}; Δ: the difference of medians, or of the fractions of runs with the event, with its percentile-bootstrap {} % interval, Bonferroni-adjusted over the table's tests; Holm over the table's {tests} p values, α = {ALPHA}; a difference is a finding only when it holds and is at least the metric's smallest effect δ, and \"within ±δ\" is the two one-sided tests of equivalence (TOST) with the same rank test, Holm over the table).",
        part.by,
        part.baseline,
        level_text(c.level),
    );
    for (j, m) in c.metrics.iter().enumerate() {
        if m.is_event() || !censored_at_end(m.name()) {
            continue;
        }
        let never: usize = part
            .rows
            .iter()
            .map(|r| match &r.cells[j] {
                Cell::Values { censored, .. } => *censored,
                Cell::Events { .. } => 0,
            })
            .sum();
        let runs: usize = part.rows.iter().map(|r| r.runs).sum();
        if never == 0 {
            continue;
        }
        notes += &format!(
            " {}: a run where it never came ({never} of {runs}) counts as censored at the end of the group's longest run and ranks last; a quantile marked ≥ rests on one.",
            m.name()
        );
    }
    if c.failed > 0 {
        notes += &format!(" {} runs that did not end ok are left out.", c.failed);
    }
    if c.torn > 0 {
        notes += &format!(" {} torn rows of runs.csv are left out.", c.torn);
    }
    notes
}

/// One line per comparison with a verdict (a finding, or equivalence within ±δ), and per
/// difference that holds but is smaller than δ: which way it goes, where.
fn verdicts(c: &Comparisons, part: &Part) -> Vec<String> {
    let mut out = Vec::new();
    for r in &part.rows {
        for (m, cell) in c.metrics.iter().zip(&r.cells) {
            let Some(a) = cell.against() else { continue };
            let at: Vec<String> = r.group.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            let at = match at.is_empty() {
                true => String::new(),
                false => format!(" at {}", at.join(", ")),
            };
            let base = format!("{} = {}{at}", part.by, part.baseline);
            let (name, delta) = (m.name(), number(a.delta));
            let said = match (a.verdict(), m.is_event()) {
                (Verdict::Higher, false) => format!("{name} higher than at {base}"),
                (Verdict::Lower, false) => format!("{name} lower than at {base}"),
                (Verdict::Higher, true) => format!("more {} than at {base}", m.label()),
                (Verdict::Lower, true) => format!("fewer {} than at {base}", m.label()),
                (Verdict::Equivalent, _) => format!(
                    "{name} within ±{delta} of {base} (equivalent: TOST Holm p {})",
                    p_text(a.equivalence_holm)
                ),
                (Verdict::None, _) if a.small_but_holds() => format!(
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
            out.push(format!("{} = {}: {said}{holm}", part.by, r.value));
        }
    }
    out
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
