//! Errors in input files, with their position: a leaf module, so that every reader of a
//! file (scenarios, sweeps, MovingAI maps and scenario lists) reports the same way without
//! depending on the others. The command line turns them into exit code 2.

use std::path::Path;

/// A configuration error: where it is and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A problem at a position in a file, with the offending line quoted.
    #[error("{file}:{line}:{column}: {message}\n{snippet}")]
    At {
        file: String,
        line: usize,
        column: usize,
        message: String,
        snippet: String,
    },
    /// A problem with a whole file (missing, unreadable) or with no position in it.
    #[error("{file}: {message}")]
    File { file: String, message: String },
    /// A problem with a `--set key=value` override.
    #[error("--set {expr}: {message}")]
    Override { expr: String, message: String },
}

/// An error at byte `offset` of `text` (the file at `path`), with the line quoted.
pub fn error_at(path: &Path, text: &str, offset: usize, message: String) -> ConfigError {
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
    ConfigError::At {
        file: path.display().to_string(),
        line,
        column,
        message,
        snippet,
    }
}
