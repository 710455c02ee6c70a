//! Reading an input file (bounded, regular files only) and the names that become folders.

use std::path::Path;

use super::{ConfigError, ErrorKind};

/// The largest input file read (scenarios, sweeps, channel and topology files, MovingAI
/// maps and scenario lists): 64 MiB, four times the text of the largest map the planner takes.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The text of an input file (without a leading byte-order mark), or an `Unreadable` error
/// naming it: a file that is not a regular file (a device such as `/dev/zero`, a pipe, a
/// folder) or is larger than [`MAX_INPUT_BYTES`] is refused before it is read.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    let mut text = read_bounded(path, MAX_INPUT_BYTES, "an input file").map_err(|e| {
        let reason = e.to_string();
        ConfigError::file(path.display().to_string(), ErrorKind::Unreadable { reason })
    })?;
    // A byte-order mark (spreadsheets write one before a CSV's header) is not text.
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// The text of `path` if it is a regular file of at most `max` bytes (never reading more);
/// otherwise `InvalidData` saying why (`what` names the kind of file in the message).
pub fn read_bounded(path: &Path, max: u64, what: &str) -> std::io::Result<String> {
    use std::io::Read;
    let refuse = |why: String| std::io::Error::new(std::io::ErrorKind::InvalidData, why);
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse("not a regular file".into()));
    }
    let too_large = || refuse(format!("larger than the {} MiB {what} may have", max >> 20));
    if meta.len() > max {
        return Err(too_large());
    }
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(max + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > max {
        return Err(too_large());
    }
    Ok(text)
}

/// Whether `s` may name a folder inside another: a plain file name, not empty, `.` or `..`,
/// without a path separator, a drive or a control character (a scenario's `name`, a sweep's
/// run id).
/// The columns `names` in the header (first line) of the CSV `text` read from `path`, by
/// name, or an error at the header saying it must have them (`expected`).
pub fn csv_columns<const N: usize>(
    path: &Path,
    text: &str,
    names: [&str; N],
    expected: &str,
) -> Result<[usize; N], ConfigError> {
    let header = text.lines().next().unwrap_or("").trim_end();
    let found: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut columns = [0; N];
    for (c, name) in columns.iter_mut().zip(names) {
        *c = found.iter().position(|n| *n == name).ok_or_else(|| {
            let kind = ErrorKind::Syntax {
                expected: expected.to_string(),
                found: format!("`{header}`"),
            };
            super::error_at(path, text, 0, kind)
        })?;
    }
    Ok(columns)
}

/// The rows after the header of the CSV `text`: each non-blank line's byte offset and its
/// fields (split at commas, not trimmed).
pub fn csv_rows(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    let mut offset = 0;
    text.split_inclusive('\n')
        .map(move |line| {
            let start = offset;
            offset += line.len();
            (start, line)
        })
        .skip(1)
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(start, line)| (start, line.trim_end().split(',').collect()))
}

/// The byte offset of field `i` of a row at `start` (the row's end past its last field).
pub fn field_at(start: usize, fields: &[&str], i: usize) -> usize {
    start
        + fields[..i.min(fields.len())]
            .iter()
            .map(|f| f.len() + 1)
            .sum::<usize>()
}

pub fn is_plain_name(s: &str) -> bool {
    !s.is_empty()
        && s != "."
        && s != ".."
        && !s
            .chars()
            .any(|c| c == '/' || c == '\\' || c == ':' || c.is_control())
}
