//! What a comparison table holds: its metrics, and for each comparison (a swept key against a
//! baseline value) its rows, cells and tests, with the verdict each test supports.

use super::format;
use crate::stats;

/// A metric of the table: a column's values, or whether any of its columns exceeds a limit in
/// a run (an event).
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// One column for values; for an event, the columns any of which may exceed the limit.
    pub columns: Vec<String>,
    pub event: Option<Limit>,
}

/// What an event's columns are held to: a number, or the run's value of another column.
#[derive(Debug, Clone, PartialEq)]
pub enum Limit {
    Value(f64),
    Column(String),
}

impl Metric {
    /// `NAME`, or an event `NAME>X` (`A|B>X`: any of the columns; X a number or a column).
    pub(super) fn parse(s: &str) -> Option<Metric> {
        let columns = |s: &str| s.split('|').map(|c| c.trim().to_string()).collect::<Vec<_>>();
        match s.split_once('>') {
            Some((names, x)) => {
                let x = x.trim();
                let event = match x.parse::<f64>() {
                    Ok(v) if v.is_finite() => Limit::Value(v),
                    Ok(_) => return None,
                    Err(_) if !x.is_empty() => Limit::Column(x.to_string()),
                    Err(_) => return None,
                };
                Some(Metric {
                    columns: columns(names),
                    event: Some(event),
                })
            }
            None => Some(Metric {
                columns: vec![s.trim().to_string()],
                event: None,
            }),
        }
    }

    /// The column of a metric of values (an event's first column).
    pub fn name(&self) -> &str {
        &self.columns[0]
    }

    pub fn is_event(&self) -> bool {
        self.event.is_some()
    }

    /// `m`, or `runs with a|b > 1`.
    pub fn label(&self) -> String {
        match &self.event {
            Some(Limit::Value(x)) => format!("runs with {} > {}", self.columns.join("|"), format::number(*x)),
            Some(Limit::Column(c)) => format!("runs with {} > {c}", self.columns.join("|")),
            None => self.columns[0].clone(),
        }
    }
}

/// One row of a comparison: a setting of the other swept keys and a value of the compared key.
pub struct Row {
    pub group: Vec<(String, String)>,
    pub value: String,
    pub runs: usize,
    /// One per metric.
    pub cells: Vec<Cell>,
}

/// One metric of one row.
pub enum Cell {
    Values {
        median: f64,
        q1: f64,
        q3: f64,
        /// Runs censored at the end (a time that never came), and which of median, q1 and
        /// q3 rest on one (a lower bound).
        censored: usize,
        bounds: [bool; 3],
        /// Against the baseline (none on the baseline's own row).
        against: Option<Comparison>,
    },
    Events {
        with: usize,
        of: usize,
        against: Option<Comparison>,
    },
}

impl Cell {
    pub fn against(&self) -> Option<&Comparison> {
        match self {
            Cell::Values { against, .. } | Cell::Events { against, .. } => against.as_ref(),
        }
    }

    pub(super) fn against_mut(&mut self) -> Option<&mut Comparison> {
        match self {
            Cell::Values { against, .. } | Cell::Events { against, .. } => against.as_mut(),
        }
    }
}

/// A row's metric against the baseline's.
pub struct Comparison {
    /// Difference of medians (for events: of the fractions of runs), its interval at the
    /// table's level (values only), p, and p after Holm over the table.
    pub difference: f64,
    pub interval: Option<(f64, f64)>,
    pub p: f64,
    pub holm: f64,
    /// The smallest effect worth reporting (values only; NaN for events), the TOST p of
    /// equivalence within ±δ, and that after Holm over the table's equivalence tests.
    pub delta: f64,
    pub equivalence: f64,
    pub equivalence_holm: f64,
}

/// What a comparison finds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Holds after Holm, and the difference is at least the smallest effect.
    Higher,
    Lower,
    /// Equivalent within ±δ (TOST, after Holm).
    Equivalent,
    /// Neither.
    None,
}

impl Comparison {
    pub fn verdict(&self) -> Verdict {
        let holds = self.holm < stats::ALPHA;
        let large = self.delta.is_nan() || self.difference.abs() >= self.delta;
        match () {
            _ if holds && large && self.difference > 0.0 => Verdict::Higher,
            _ if holds && large && self.difference < 0.0 => Verdict::Lower,
            _ if self.equivalence_holm < stats::ALPHA => Verdict::Equivalent,
            _ => Verdict::None,
        }
    }

    /// Holds after Holm, but smaller than the metric's smallest effect.
    pub fn small_but_holds(&self) -> bool {
        self.holm < stats::ALPHA && self.difference.abs() < self.delta
    }
}

/// One comparison: every value of a swept key against its baseline, per setting of the others.
pub struct Part {
    pub by: String,
    pub baseline: String,
    /// Whether replication k of every value ran on one seed (within each group).
    pub paired: bool,
    pub group_keys: Vec<String>,
    pub rows: Vec<Row>,
}

/// The whole table: its comparisons, tested as one family.
pub struct Comparisons {
    /// The sweep's swept keys, in runs.csv's order.
    pub swept: Vec<String>,
    pub metrics: Vec<Metric>,
    pub parts: Vec<Part>,
    /// The level of every interval: 1 − α/m over the table's m tests (Bonferroni).
    pub level: f64,
    /// Runs left out because they did not end `ok`, and torn rows of runs.csv left out.
    pub failed: usize,
    pub torn: usize,
}

impl Comparisons {
    /// Every comparison of the table, in order.
    pub fn tests(&self) -> impl Iterator<Item = &Comparison> {
        self.parts
            .iter()
            .flat_map(|p| &p.rows)
            .flat_map(|r| &r.cells)
            .filter_map(Cell::against)
    }
}
