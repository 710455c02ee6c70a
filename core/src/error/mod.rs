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
    /// A position in a file, with the offending line quoted.
    At {
        file: String,
        line: usize,
        column: usize,
        snippet: String,
    },
    /// A whole file (missing, unreadable), or a problem with no single position in it.
    File { file: String },
    /// A `--set key=value` override.
    Override { expr: String },
}

/// What is wrong.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A required key is absent; `expected` says what it holds.
    Missing { key: String, expected: String },
    /// A value of the wrong type: `expected` names the type (and range), `found` what was there.
    WrongType {
        key: String,
        expected: String,
        found: String,
    },
    /// A value outside its allowed range.
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    /// A string that is none of the allowed choices.
    NotAllowed {
        key: String,
        value: String,
        allowed: Vec<String>,
    },
    /// A key no reader asked for; `hint` lists the keys allowed there.
    UnknownKey { key: String, hint: String },
    /// The file is not valid TOML.
    InvalidToml { reason: String },
    /// The file cannot be read.
    Unreadable { reason: String },
    /// Anything else: values that contradict each other, malformed map rows, ...
    Invalid { message: String },
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorKind::Missing { key, expected } => write!(f, "missing required key `{key}` ({expected})"),
            ErrorKind::WrongType { key, expected, found } => {
                write!(f, "`{key}` must be {expected}, found {found}")
            }
            ErrorKind::OutOfRange { key, value, allowed } => {
                write!(f, "`{key}` = {value} is out of range (allowed: {allowed})")
            }
            ErrorKind::NotAllowed { key, value, allowed } => {
                write!(
                    f,
                    "`{key}` = \"{value}\" is not allowed (allowed: {})",
                    allowed.join(", ")
                )
            }
            ErrorKind::UnknownKey { key, hint } => write!(f, "unknown key `{key}`{hint}"),
            ErrorKind::InvalidToml { reason } => write!(f, "invalid TOML: {reason}"),
            ErrorKind::Unreadable { reason } => write!(f, "cannot read: {reason}"),
            ErrorKind::Invalid { message } => f.write_str(message),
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

impl From<String> for ErrorKind {
    fn from(message: String) -> ErrorKind {
        ErrorKind::Invalid { message }
    }
}

impl From<&str> for ErrorKind {
    fn from(message: &str) -> ErrorKind {
        ErrorKind::Invalid {
            message: message.to_string(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0.location {
            Location::At {
                file,
                line,
                column,
                snippet,
            } => write!(f, "{file}:{line}:{column}: {}\n{snippet}", self.0.kind),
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
    let line_text = text[line_start..].lines().next().unwrap_or("");
    let gutter = format!("{line:>5} | ");
    let snippet = format!(
        "{gutter}{line_text}\n{}| {}^",
        " ".repeat(gutter.len() - 2),
        " ".repeat(column - 1)
    );
    let location = Location::At {
        file: path.display().to_string(),
        line,
        column,
        snippet,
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
}
