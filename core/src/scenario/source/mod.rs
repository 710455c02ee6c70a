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

/// The largest input file read (scenarios, sweeps, channel and topology files, MovingAI
/// maps and scenario lists): 64 MiB, four times the text of the largest map the planner takes.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// The text of an input file, or an `Unreadable` error naming it: a file that is not a
/// regular file (a device such as `/dev/zero`, a pipe, a folder) or is larger than
/// [`MAX_INPUT_BYTES`] is refused before it is read.
pub fn read_text(path: &Path) -> Result<String, ConfigError> {
    use std::io::Read;
    let unreadable =
        |reason: String| ConfigError::file(path.display().to_string(), ErrorKind::Unreadable { reason });
    let meta = std::fs::metadata(path).map_err(|e| unreadable(e.to_string()))?;
    if !meta.is_file() {
        return Err(unreadable("not a regular file".into()));
    }
    let too_large = || {
        unreadable(format!(
            "larger than the {} MiB an input file may have",
            MAX_INPUT_BYTES >> 20
        ))
    };
    if meta.len() > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_INPUT_BYTES + 1).read_to_string(&mut text))
        .map_err(|e| unreadable(e.to_string()))?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    Ok(text)
}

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

    fn missing(&self, key: &str, what: &str) -> ConfigError {
        let kind = ErrorKind::Missing {
            key: key.to_string(),
            expected: what.to_string(),
        };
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

    /// Fails on any key that no read asked for: in the files, and in the overrides.
    pub fn finish(&self) -> Result<(), ConfigError> {
        for (key, expr, _) in &self.overrides {
            if !self.used.contains(key) {
                if let Some(kind) = self.no_such_entry(key) {
                    return Err(ConfigError::set(expr.clone(), kind));
                }
                let kind = ErrorKind::UnknownKey {
                    key: key.clone(),
                    hint: self.allowed_hint(key),
                };
                return Err(ConfigError::set(expr.clone(), kind));
            }
        }
        self.check_unknown(&self.main, self.main.doc.as_item(), "")?;
        for (section, file) in &self.includes {
            self.check_unknown(file, file.doc.as_item(), section)?;
        }
        Ok(())
    }

    /// Fails on any key under the main file's table `table` that no read asked for (a file
    /// read only in part, such as a channel file's `[ocean]` by `shoal tl`).
    pub fn finish_table(&self, table: &str) -> Result<(), ConfigError> {
        match lookup(self.main.doc.as_item(), table) {
            Some(item) => self.check_unknown(&self.main, item, table),
            None => Ok(()),
        }
    }

    fn check_unknown(&self, src: &SourceFile, item: &Item, prefix: &str) -> Result<(), ConfigError> {
        let join = |k: &str| {
            if prefix.is_empty() {
                k.to_string()
            } else {
                format!("{prefix}.{k}")
            }
        };
        match item {
            Item::Table(t) => {
                for (k, v) in t.iter() {
                    let path = join(k);
                    self.check_key(src, &path, t.key(k).and_then(|k| k.span()), v)?;
                }
            }
            Item::Value(Value::InlineTable(t)) => {
                for (k, v) in t.iter() {
                    let path = join(k);
                    let span = t.key(k).and_then(|k| k.span());
                    self.check_key(src, &path, span, &Item::Value(v.clone()))?;
                }
            }
            Item::ArrayOfTables(a) => {
                for (i, t) in a.iter().enumerate() {
                    for (k, v) in t.iter() {
                        let path = format!("{}.{i}.{k}", prefix);
                        self.check_key(src, &path, t.key(k).and_then(|k| k.span()), v)?;
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn check_key(
        &self,
        src: &SourceFile,
        path: &str,
        span: Option<std::ops::Range<usize>>,
        item: &Item,
    ) -> Result<(), ConfigError> {
        let is_table = matches!(
            item,
            Item::Table(_) | Item::ArrayOfTables(_) | Item::Value(Value::InlineTable(_))
        );
        let known = self.used.contains(path)
            || (is_table && self.used.iter().any(|u| u.starts_with(&format!("{path}."))));
        if !known {
            let at = span.or_else(|| item.span()).map(|s| s.start).unwrap_or(0);
            let kind = ErrorKind::UnknownKey {
                key: path.to_string(),
                hint: self.allowed_hint(path),
            };
            return Err(src.error(at, kind));
        }
        if is_table {
            self.check_unknown(src, item, path)?;
        }
        Ok(())
    }

    /// For `followers.9.start` where only `followers.0` to `followers.4` exist: the index is
    /// out of range (the key itself is known), with the entries there are.
    fn no_such_entry(&self, key: &str) -> Option<ErrorKind> {
        let parts: Vec<&str> = key.split('.').collect();
        let i = parts
            .iter()
            .position(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))?;
        let (table, rest) = (parts[..i].join("."), parts[i + 1..].join("."));
        let count = (0..)
            .take_while(|j| {
                let entry = format!("{table}.{j}");
                self.used
                    .iter()
                    .any(|u| u.starts_with(&format!("{entry}.")) || *u == entry)
            })
            .count();
        let known_elsewhere =
            rest.is_empty() || (0..count).any(|j| self.used.contains(&format!("{table}.{j}.{rest}")));
        (known_elsewhere && parts[i].parse::<usize>().is_ok_and(|n| n >= count)).then(|| {
            ErrorKind::OutOfRange {
                key: key.to_string(),
                value: parts[i].to_string(),
                allowed: match count {
                    0 => format!("no entry: the scenario has no `{table}`"),
                    n => format!(
                        "an index 0 ≤ x ≤ {}: the scenario has {n} `{table}` entries",
                        n - 1
                    ),
                },
            }
        })
    }

    /// " (did you mean `x.b`?); allowed here: a, b, c" from the keys read beside the unknown
    /// `key`: the nearest one by edit distance (Damerau–Levenshtein, at most a third of the
    /// name and at least 1), if any, and every one.
    fn allowed_hint(&self, key: &str) -> String {
        let parent = parent(key);
        let strip_index = |p: &str| indices_as(p, "#");
        let want = strip_index(parent);
        let mut names: Vec<String> = self
            .used
            .iter()
            .filter_map(|u| {
                let u = strip_index(u);
                let rest = if want.is_empty() {
                    Some(u.as_str())
                } else {
                    u.strip_prefix(&format!("{want}."))
                };
                rest.map(|r| r.split('.').next().unwrap_or(r).to_string())
            })
            .filter(|n| n != "#")
            .collect();
        names.sort();
        names.dedup();
        if names.is_empty() {
            return String::new();
        }
        let typed = key.rsplit('.').next().unwrap_or(key);
        let nearest = names
            .iter()
            .map(|n| (strsim::damerau_levenshtein(typed, n), n))
            .filter(|(d, _)| *d <= (typed.chars().count() / 3).max(1))
            .min();
        let mean = nearest.map_or(String::new(), |(_, n)| {
            let full = if parent.is_empty() {
                n.clone()
            } else {
                format!("{parent}.{n}")
            };
            format!(" (did you mean `{full}`?)")
        });
        format!("{mean}; allowed here: {}", names.join(", "))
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
            if s.bytes().all(|b| b.is_ascii_digit()) {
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
