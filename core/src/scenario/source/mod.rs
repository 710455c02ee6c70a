//! Layered TOML reading with exact error positions.
//!
//! A value is looked up in priority order: `--set` overrides, the scenario file, then a file
//! the scenario includes for that section (`[channel] file = ...`). Every read records its
//! key, so whatever a file holds that no read asked for is an unknown key, reported at its
//! line and column together with the keys that are allowed there.

mod reads;

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

use toml_edit::{Document, Item, Value};

pub use crate::error::{ConfigError, ErrorKind, Location, error_at};

/// One parsed TOML file, kept with its text so positions can be quoted.
pub struct SourceFile {
    pub path: PathBuf,
    text: String,
    doc: Document<String>,
}

mod input;
mod unknown;

pub use input::{MAX_INPUT_BYTES, csv_columns, csv_rows, field_at, is_plain_name, read_bounded, read_text};

impl SourceFile {
    pub fn load(path: &Path) -> Result<SourceFile, ConfigError> {
        Self::parse(path, read_text(path)?)
    }

    pub fn parse(path: &Path, text: String) -> Result<SourceFile, ConfigError> {
        match Document::parse(text.clone()) {
            Ok(doc) => Ok(SourceFile {
                path: path.to_path_buf(),
                text,
                doc,
            }),
            Err(e) => {
                let at = e.span().map(|s| s.start).unwrap_or(0);
                let reason = e.message().trim().to_string();
                Err(error_at(path, &text, at, ErrorKind::InvalidToml { reason }))
            }
        }
    }

    /// An error at byte `offset` of this file.
    pub fn error(&self, offset: usize, kind: impl Into<ErrorKind>) -> ConfigError {
        error_at(&self.path, &self.text, offset, kind)
    }

    /// Where top-level `key` is set in this file, if it is.
    pub fn position_of(&self, key: &str) -> Option<usize> {
        self.doc.get(key).map(|item| item.span().map_or(0, |s| s.start))
    }

    /// The string at top-level `key` (an included file's own `file`), with an error at its
    /// position for anything that is not a string.
    pub fn top_string(&self, key: &str) -> Result<Option<(String, usize)>, ConfigError> {
        let Some(item) = self.doc.get(key) else {
            return Ok(None);
        };
        let at = item.span().map(|s| s.start).unwrap_or(0);
        match item.as_str() {
            Some(v) => Ok(Some((v.to_string(), at))),
            None => Err(self.error(
                at,
                ErrorKind::WrongType {
                    key: key.to_string(),
                    expected: "a path (string)".into(),
                    found: kind(item).to_string(),
                },
            )),
        }
    }
}

/// The shortest period or step a scenario may ask for (1 µs; the clock counts nanoseconds).
pub const RESOLUTION_S: f64 = 1e-6;

/// The allowed values of a number, for validation and for the message that explains it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    pub max: f64,
    pub min_open: bool,
}

impl Range {
    /// 0 < x ≤ max.
    pub const fn positive(max: f64) -> Range {
        Range {
            min: 0.0,
            max,
            min_open: true,
        }
    }
    /// min ≤ x ≤ max.
    pub const fn closed(min: f64, max: f64) -> Range {
        Range {
            min,
            max,
            min_open: false,
        }
    }
    pub const ANY: Range = Range::closed(-1e12, 1e12);

    /// A period or step: at least [`RESOLUTION_S`], so that it can never round to zero on
    /// the nanosecond clock and reschedule an event at the same instant forever.
    pub const fn duration(max: f64) -> Range {
        Range::closed(RESOLUTION_S, max)
    }

    fn contains(&self, x: f64) -> bool {
        let lower = if self.min_open {
            x > self.min
        } else {
            x >= self.min
        };
        lower && x <= self.max
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let op = if self.min_open { "<" } else { "≤" };
        write!(f, "{} {op} x ≤ {}", self.min, self.max)
    }
}

/// Where a found value came from.
enum From<'a> {
    File(&'a SourceFile),
    Set(&'a str),
}

struct Found<'a> {
    item: &'a Item,
    from: From<'a>,
}

impl Found<'_> {
    fn error(&self, kind: impl Into<ErrorKind>) -> ConfigError {
        match self.from {
            From::File(src) => src.error(self.item.span().map(|s| s.start).unwrap_or(0), kind),
            From::Set(expr) => ConfigError::set(expr.to_string(), kind),
        }
    }

    fn wrong_type(&self, key: &str, expected: String) -> ConfigError {
        self.error(ErrorKind::WrongType {
            key: key.to_string(),
            expected,
            found: kind(self.item).to_string(),
        })
    }
}

/// A scenario being read: its file, the files it includes per section, and overrides.
pub struct Config {
    main: SourceFile,
    includes: Vec<(String, SourceFile)>,
    overrides: Vec<(String, String, Item)>,
    used: BTreeSet<String>,
    /// Keys asked about with [`Config::has`]: optional, even where their read has no default.
    probed: BTreeSet<String>,
    /// Every read, when asked for ([`Config::record_reads`]); a run's load records nothing.
    reads: Option<Vec<KeyRead>>,
    /// Included files that describe a device (a modem): a key of the reference they set that
    /// this scenario does not read is ignored, not refused (a typo still is).
    devices: Vec<PathBuf>,
}

/// What one read asked of a key: its type, its default and its allowed values, as the
/// reader states them. The key reference (docs/keys.md, `shoal keys`) is made of these.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyRead {
    /// The dotted key, with an array of tables' index written `[]` (`followers[].start`).
    pub key: String,
    pub kind: &'static str,
    /// As TOML would write it; `None` where the key is required.
    pub default: Option<String>,
    pub allowed: String,
}

impl Config {
    /// `overrides` are `key=value` strings; a value that is not valid TOML is a string.
    pub fn new(main: SourceFile, overrides: &[String]) -> Result<Config, ConfigError> {
        let mut parsed = Vec::new();
        for expr in overrides {
            let Some((key, raw)) = expr.split_once('=') else {
                let kind = ErrorKind::Syntax {
                    expected: "key=value, for example channel.range_m=80".into(),
                    found: format!("`{expr}`"),
                };
                return Err(ConfigError::set(expr.clone(), kind));
            };
            let raw = raw.trim();
            let value = raw
                .parse::<Value>()
                .unwrap_or_else(|_| Value::from(raw.to_string()));
            parsed.push((key.trim().to_string(), expr.clone(), Item::Value(value)));
        }
        Ok(Config {
            main,
            includes: Vec::new(),
            devices: Vec::new(),
            overrides: parsed,
            used: BTreeSet::new(),
            probed: BTreeSet::new(),
            reads: None,
        })
    }

    /// Records every read from now on (for the key reference; see [`Config::reads`]).
    pub fn record_reads(&mut self) {
        self.reads = Some(Vec::new());
    }

    /// Every read recorded so far, in the order asked.
    pub fn reads(&self) -> &[KeyRead] {
        self.reads.as_deref().unwrap_or_default()
    }

    /// Marks `key` as known and, when recording, what its read states (built only then).
    fn note(
        &mut self,
        key: &str,
        kind: &'static str,
        default: impl FnOnce() -> Option<String>,
        allowed: impl FnOnce() -> String,
    ) {
        self.used.insert(key.to_string());
        let Some(reads) = self.reads.as_mut() else {
            return;
        };
        let optional = self.probed.contains(key).then(|| super::keys::UNSET.to_string());
        reads.push(KeyRead {
            key: indices_as(key, "[]").replace(".[]", "[]"),
            kind,
            default: default().or(optional),
            allowed: allowed(),
        });
    }

    /// The last read recorded, for a reader that refines what it states.
    fn last_read(&mut self) -> Option<&mut KeyRead> {
        self.reads.as_mut().and_then(|r| r.last_mut())
    }

    pub fn main_path(&self) -> &Path {
        &self.main.path
    }

    /// Makes `file` the lower-priority source of every key under `section`.
    pub fn include(&mut self, section: &str, file: SourceFile) {
        self.includes.push((section.to_string(), file));
    }

    /// [`Config::include`] for a file that describes a device (a modem file): the keys it
    /// sets that the scenario's choices do not read are ignored.
    pub fn include_device(&mut self, section: &str, file: SourceFile) {
        self.devices.push(file.path.clone());
        self.include(section, file);
    }

    /// Resolves a path found at `key` relative to the scenario file's folder.
    pub fn relative_path(&self, relative: &str) -> PathBuf {
        self.main.path.parent().unwrap_or(Path::new(".")).join(relative)
    }

    fn find(&self, key: &str) -> Option<Found<'_>> {
        if let Some((_, expr, item)) = self.overrides.iter().rev().find(|(k, _, _)| k == key) {
            return Some(Found {
                item,
                from: From::Set(expr),
            });
        }
        if let Some(item) = lookup(self.main.doc.as_item(), key) {
            return Some(Found {
                item,
                from: From::File(&self.main),
            });
        }
        for (section, file) in &self.includes {
            if let Some(rest) = key
                .strip_prefix(section.as_str())
                .and_then(|r| r.strip_prefix('.'))
                && let Some(item) = lookup(file.doc.as_item(), rest)
            {
                return Some(Found {
                    item,
                    from: From::File(file),
                });
            }
        }
        None
    }

    /// A required key not found: blamed on a stray table near its own (`[leadr]` for
    /// `leader.start`), an unknown key before a missing one; else at the table it belongs in,
    /// where a file has that table (a channel file's `bottom = {…}`), else on the scenario.
    fn missing(&self, key: &str, what: &str) -> ConfigError {
        if let Some(e) = self.stray_table_near(key) {
            return e;
        }
        let kind = ErrorKind::Missing {
            key: key.to_string(),
            expected: what.to_string(),
        };
        let mut table = parent(key);
        while !table.is_empty() {
            if let Some(found) = self.find(table) {
                return found.error(kind);
            }
            table = parent(table);
        }
        ConfigError::file(self.main.path.display().to_string(), kind)
    }

    /// Whether `key` is written anywhere, without making it a known key (a switch between
    /// two forms of one value, each of whose keys is read after).
    pub fn is_set(&self, key: &str) -> bool {
        self.find(key).is_some()
    }

    pub fn has(&mut self, key: &str) -> bool {
        self.used.insert(key.to_string());
        if self.reads.is_some() {
            self.probed.insert(key.to_string());
        }
        self.find(key).is_some()
    }

    /// Where `key` is set, for messages about two keys: "line L of FILE", "--set", or
    /// "its default".
    pub fn place(&self, key: &str) -> String {
        match self.find(key) {
            Some(Found {
                from: From::File(src),
                item,
            }) => {
                let offset = item.span().map(|s| s.start).unwrap_or(0).min(src.text.len());
                let line = src.text[..offset].matches('\n').count() + 1;
                format!("line {line} of {}", src.path.display())
            }
            Some(Found {
                from: From::Set(_), ..
            }) => "--set".to_string(),
            None => "its default".to_string(),
        }
    }

    /// The folder of the file `key` is written in (the scenario's for `--set` or a default):
    /// a path a key names is relative to it.
    pub fn folder_of(&self, key: &str) -> PathBuf {
        let path = match self.find(key) {
            Some(Found {
                from: From::File(src),
                ..
            }) => &src.path,
            _ => &self.main.path,
        };
        path.parent().unwrap_or(Path::new(".")).to_path_buf()
    }

    /// An error about `key`, at its position when it is written somewhere.
    pub fn error(&self, key: &str, kind: impl Into<ErrorKind>) -> ConfigError {
        match self.find(key) {
            Some(found) => found.error(kind),
            None => ConfigError::file(self.main.path.display().to_string(), kind),
        }
    }
}

/// Whether a time in seconds is a whole number of nanoseconds (to the precision of its f64
/// product), so that the clock takes it as written: 4e-10 s, which would run as 0, and
/// 1.0000000004 s are not.
pub fn whole_nanoseconds(x: f64) -> bool {
    let ns = x * 1e9;
    (ns - ns.round()).abs() <= 1e-3 + ns.abs() * 1e-15 && (x == 0.0 || ns.round() != 0.0)
}

/// `path` with every index of an array of tables (`followers.2.start`) written `mark`.
fn indices_as(path: &str, mark: &str) -> String {
    path.split('.')
        .map(|s| {
            if !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()) {
                mark
            } else {
                s
            }
        })
        .collect::<Vec<_>>()
        .join(".")
}

fn parent(path: &str) -> &str {
    path.rsplit_once('.').map(|(p, _)| p).unwrap_or("")
}

/// Walks a dotted path (`a.b.2.c`, numbers index arrays of tables) from `root`.
fn lookup<'a>(root: &'a Item, key: &str) -> Option<&'a Item> {
    let mut segs = key.split('.');
    let mut cur = root;
    while let Some(seg) = segs.next() {
        cur = match cur {
            Item::ArrayOfTables(a) => a.get(seg.parse().ok()?)?.get(segs.next()?)?,
            other => other.get(seg)?,
        };
    }
    Some(cur)
}

fn kind(item: &Item) -> &'static str {
    match item {
        Item::None => "nothing",
        Item::Table(_) | Item::ArrayOfTables(_) => "a table",
        Item::Value(v) => match v {
            Value::String(_) => "a string",
            Value::Integer(_) => "an integer",
            Value::Float(_) => "a float",
            Value::Boolean(_) => "a boolean",
            Value::Datetime(_) => "a datetime",
            Value::Array(_) => "an array",
            Value::InlineTable(_) => "a table",
        },
    }
}
