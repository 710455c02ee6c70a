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
pub fn is_plain_name(s: &str) -> bool {
    !s.is_empty()
        && s != "."
        && s != ".."
        && !s
            .chars()
            .any(|c| c == '/' || c == '\\' || c == ':' || c.is_control())
}
