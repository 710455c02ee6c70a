//! Errors in input files, with their position: a leaf module, so that every reader of a
//! file (scenarios, sweeps, MovingAI maps and scenario lists) reports the same way without
//! depending on the others. Where an error is ([`Location`]) is kept apart from what is
//! wrong ([`ErrorKind`], an enum carrying the key, value and allowed range), so that callers
//! and tests match kinds, not message text. The command line turns them into exit code 2.

use std::fmt;
use std::path::Path;

/// A configuration error: where it is and what is wrong (boxed, so that a `Result` that
/// may hold one stays small).
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError(Box<Parts>);

#[derive(Debug, Clone, PartialEq)]
struct Parts {
    location: Location,
    kind: ErrorKind,
}

/// Where a configuration error is.
#[derive(Debug, Clone, PartialEq)]
pub enum Location {
    /// A position in a file; `Display` quotes the line with a caret under the column.
    At {
        file: String,
        line: usize,
        column: usize,
        line_text: String,
    },
    /// A whole file (missing, unreadable), or a problem with no single position in it.
    File { file: String },
    /// A `--set key=value` override.
    Override { expr: String },
}

/// What is wrong. Each kind carries the keys and values it is about; its message names them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A required key is absent; `expected` says what it holds.
    #[error("missing required key `{key}` ({expected})")]
    Missing { key: String, expected: String },
    /// A value of the wrong type: `expected` names the type (and range), `found` what was there.
    #[error("`{key}` must be {expected}, found {found}")]
    WrongType {
        key: String,
        expected: String,
        found: String,
    },
    /// A value of the wrong shape (a list of points, a map header): `expected` says the shape.
    #[error("`{key}` must be {expected}")]
    Shape { key: String, expected: String },
    /// A list shorter than it must be.
    #[error("`{key}` needs at least {min} {items}, found {found}")]
    TooFew {
        key: String,
        items: &'static str,
        min: usize,
        found: usize,
    },
    /// A value outside its allowed range.
    #[error("`{key}` = {value} is out of range (allowed: {allowed})")]
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    /// A string that is none of the allowed choices.
    #[error("`{key}` = \"{value}\" is not allowed (allowed: {})", allowed.join(", "))]
    NotAllowed {
        key: String,
        value: String,
        allowed: Vec<String>,
    },
    /// A key no reader asked for; `hint` lists the keys allowed there.
    #[error("unknown key `{key}`{hint}")]
    UnknownKey { key: String, hint: String },
    /// Values that contradict each other: `key`'s against `with` (another key, a file, the
    /// scenario's agents); `reason` says how, naming both.
    #[error("{reason}")]
    Conflict {
        key: String,
        with: String,
        reason: String,
    },
    /// A value given twice where each may appear once (`what` says which).
    #[error("{what}")]
    Duplicate { key: String, what: String },
    /// A run whose estimate (`needs`: events, memory) is over the budget `key` = `budget`.
    #[error("{needs}, over the budget `{key}` = {budget}; raise it (--set {key}=...) to run it anyway")]
    OverBudget {
        key: String,
        needs: String,
        budget: String,
    },
    /// `file` keys that include each other: the chain of files, the first one again at its end.
    #[error("`file` includes form a cycle: {}", chain.join(" → "))]
    IncludeCycle { chain: Vec<String> },
    /// A line of a text format (MovingAI maps, scenario lists, schedules) that is not what
    /// the format has there.
    #[error("expected {expected}, found {found}")]
    Syntax { expected: String, found: String },
    /// The file ends before the format is complete.
    #[error("unexpected end of file: expected {expected}")]
    Truncated { expected: String },
    /// A file a configuration names (a sweep's scenario, a `set` entry) is itself refused.
    #[error("{what} is refused: {source}")]
    Refused { what: String, source: Box<ConfigError> },
    /// A key of the reference that the scenario's choices do not read (`channel.rician_k`
    /// beside `fading = "rayleigh"`): the choice it needs.
    #[error(
        "`{key}` applies only with {needs}: this scenario does not use it (remove it, or make that choice)"
    )]
    NotApplicable { key: String, needs: String },
    /// A sweep's axis or `set` key that the scenario has no reader for, with every value.
    #[error("the scenario has no key `{key}`{hint}")]
    NotInScenario { key: String, hint: String },
    /// The file is not valid TOML.
    #[error("invalid TOML: {reason}")]
    InvalidToml { reason: String },
    /// The file cannot be read.
    #[error("cannot read: {reason}")]
    Unreadable { reason: String },
}

impl ErrorKind {
    /// The key (or field) the error is about, where it has one.
    pub fn key(&self) -> Option<&str> {
        match self {
            ErrorKind::Missing { key, .. }
            | ErrorKind::WrongType { key, .. }
            | ErrorKind::Shape { key, .. }
            | ErrorKind::TooFew { key, .. }
            | ErrorKind::OutOfRange { key, .. }
            | ErrorKind::NotAllowed { key, .. }
            | ErrorKind::UnknownKey { key, .. }
            | ErrorKind::Conflict { key, .. }
            | ErrorKind::Duplicate { key, .. }
            | ErrorKind::OverBudget { key, .. }
            | ErrorKind::NotInScenario { key, .. }
            | ErrorKind::NotApplicable { key, .. } => Some(key),
            ErrorKind::IncludeCycle { .. }
            | ErrorKind::Syntax { .. }
            | ErrorKind::Truncated { .. }
            | ErrorKind::Refused { .. }
            | ErrorKind::InvalidToml { .. }
            | ErrorKind::Unreadable { .. } => None,
        }
    }

    /// `key` must be `expected` (a shape, not a type).
    pub fn shape(key: &str, expected: impl Into<String>) -> ErrorKind {
        ErrorKind::Shape {
            key: key.into(),
            expected: expected.into(),
        }
    }

    pub fn out_of_range(
        key: impl Into<String>,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> ErrorKind {
        ErrorKind::OutOfRange {
            key: key.into(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }

    /// `key`'s value contradicts `with`'s; `reason` says how, naming both.
    pub fn conflict(key: &str, with: &str, reason: impl Into<String>) -> ErrorKind {
        ErrorKind::Conflict {
            key: key.into(),
            with: with.into(),
            reason: reason.into(),
        }
    }
}

/// A number as a message quotes it: as written for everyday magnitudes, in scientific
/// notation where Display would print hundreds of digits (1e308) or a run of zeros (1e-12).
pub fn number_text(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-6..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0.location {
            Location::At {
                file,
                line,
                column,
                line_text,
            } => {
                let gutter = format!("{line:>5} | ");
                let under = " ".repeat(gutter.len() - 2);
                let caret = " ".repeat(column - 1);
                write!(
                    f,
                    "{file}:{line}:{column}: {}\n{gutter}{line_text}\n{under}| {caret}^",
                    self.0.kind
                )
            }
            Location::File { file } => write!(f, "{file}: {}", self.0.kind),
            Location::Override { expr } => write!(f, "--set {expr}: {}", self.0.kind),
        }
    }
}

impl std::error::Error for ConfigError {}

impl ConfigError {
    pub fn new(location: Location, kind: impl Into<ErrorKind>) -> ConfigError {
        ConfigError(Box::new(Parts {
            location,
            kind: kind.into(),
        }))
    }

    /// An error about a whole file.
    pub fn file(file: impl Into<String>, kind: impl Into<ErrorKind>) -> ConfigError {
        ConfigError::new(Location::File { file: file.into() }, kind)
    }

    /// An error about a `--set` override.
    pub fn set(expr: impl Into<String>, kind: impl Into<ErrorKind>) -> ConfigError {
        ConfigError::new(Location::Override { expr: expr.into() }, kind)
    }

    pub fn location(&self) -> &Location {
        &self.0.location
    }

    pub fn kind(&self) -> &ErrorKind {
        &self.0.kind
    }
}

/// An error at byte `offset` of `text` (the file at `path`), with the line quoted.
pub fn error_at(path: &Path, text: &str, offset: usize, kind: impl Into<ErrorKind>) -> ConfigError {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = before[line_start..].chars().count() + 1;
    let line_text = text[line_start..].lines().next().unwrap_or("").to_string();
    let location = Location::At {
        file: path.display().to_string(),
        line,
        column,
        line_text,
    };
    ConfigError::new(location, kind)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_error_at_an_offset_names_its_line_and_column_and_quotes_the_line() {
        let text = "a = 1\nbb = -2\n";
        let e = error_at(
            Path::new("s.toml"),
            text,
            text.find("-2").unwrap(),
            ErrorKind::OutOfRange {
                key: "bb".into(),
                value: "-2".into(),
                allowed: "0 ≤ x ≤ 5".into(),
            },
        );
        assert!(matches!(
            e.location(),
            Location::At {
                line: 2,
                column: 6,
                ..
            }
        ));
        assert_eq!(
            e.to_string(),
            "s.toml:2:6: `bb` = -2 is out of range (allowed: 0 ≤ x ≤ 5)\n    2 | bb = -2\n      |      ^"
        );
    }

    #[test]
    fn each_kind_names_its_key_and_says_what_is_wrong() {
        let few = ErrorKind::TooFew {
            key: "nodes.positions".into(),
            items: "positions",
            min: 2,
            found: 1,
        };
        assert_eq!(
            few.to_string(),
            "`nodes.positions` needs at least 2 positions, found 1"
        );
        assert_eq!(few.key(), Some("nodes.positions"));
        let c = ErrorKind::conflict(
            "beacon.jitter_s",
            "beacon.period_s",
            "the jitter must be below the period",
        );
        assert_eq!(c.to_string(), "the jitter must be below the period");
        assert_eq!(c.key(), Some("beacon.jitter_s"));
        let budget = ErrorKind::OverBudget {
            key: "limits.max_events".into(),
            needs: "the run would take about 2e9 events".into(),
            budget: "1e9".into(),
        };
        assert_eq!(
            budget.to_string(),
            "the run would take about 2e9 events, over the budget `limits.max_events` = 1e9; \
             raise it (--set limits.max_events=...) to run it anyway"
        );
        let cycle = ErrorKind::IncludeCycle {
            chain: vec!["a.toml".into(), "b.toml".into(), "a.toml".into()],
        };
        assert_eq!(
            cycle.to_string(),
            "`file` includes form a cycle: a.toml → b.toml → a.toml"
        );
        assert_eq!(cycle.key(), None);
        let inner = ConfigError::file(
            "s.toml",
            ErrorKind::Unreadable {
                reason: "gone".into(),
            },
        );
        let refused = ErrorKind::Refused {
            what: "the sweep's scenario".into(),
            source: Box::new(inner),
        };
        assert_eq!(
            refused.to_string(),
            "the sweep's scenario is refused: s.toml: cannot read: gone"
        );
        assert!(std::error::Error::source(&refused).is_some());
    }
}
