//! Keys no read asked for: refused at their line with the nearest name, the choice a key of
//! the reference needs, or the stray section that hides a required key.

use toml_edit::{Item, Value};

use super::{Config, ConfigError, ErrorKind, SourceFile, indices_as, lookup, parent};

impl Config {
    /// A top-level table of the main file that no read asks for and whose name is within
    /// the typo distance of `key`'s section, as an unknown key.
    pub(super) fn stray_table_near(&self, key: &str) -> Option<ConfigError> {
        let section = key.split('.').next()?;
        let table = self.main.doc.as_table();
        let (name, _) = table.iter().find(|(name, item)| {
            item.is_table()
                && *name != section
                && !self.used.iter().any(|u| u.split('.').next() == Some(*name))
                && strsim::damerau_levenshtein(name, section) <= (section.chars().count() / 3).max(1)
        })?;
        let at = table.key(name).and_then(|k| k.span()).map_or(0, |s| s.start);
        let kind = ErrorKind::UnknownKey {
            key: name.to_string(),
            hint: format!(" (did you mean `{section}`?)"),
        };
        Some(self.main.error(at, kind))
    }

    /// Fails on any key that no read asked for: in the files, and in the overrides.
    pub fn finish(&self) -> Result<(), ConfigError> {
        for (key, expr, _) in &self.overrides {
            if !self.used.contains(key) {
                if let Some(kind) = self.no_such_entry(key) {
                    return Err(ConfigError::set(expr.clone(), kind));
                }
                return Err(ConfigError::set(expr.clone(), self.unknown(key)));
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
            if self.devices.contains(&src.path) && crate::scenario::keys::needs(path).is_some() {
                return Ok(()); // it describes the device, and this channel does not use it
            }
            let at = span.or_else(|| item.span()).map(|s| s.start).unwrap_or(0);
            return Err(src.error(at, self.unknown(path)));
        }
        if is_table {
            self.check_unknown(src, item, path)?;
        }
        Ok(())
    }

    /// A key no read asked for: one of the reference that needs another choice, or else
    /// unknown, with the nearest name.
    fn unknown(&self, key: &str) -> ErrorKind {
        match crate::scenario::keys::needs(key) {
            Some(needs) => ErrorKind::NotApplicable {
                key: key.to_string(),
                needs,
            },
            None => ErrorKind::UnknownKey {
                key: key.to_string(),
                hint: self.allowed_hint(key),
            },
        }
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

    /// " (did you mean `channel.p`? there is no `chanel`)" for a key whose section no read
    /// has: the nearest section of the same depth by edit distance (Damerau–Levenshtein, at
    /// most a third of the name and at least 1).
    fn section_hint(&self, key: &str) -> String {
        let section = parent(key);
        let depth = section.split('.').count();
        let typed = indices_as(section, "#");
        let nearest = self
            .used
            .iter()
            .filter_map(|u| {
                let parts: Vec<&str> = u.split('.').collect();
                (parts.len() > depth).then(|| indices_as(&parts[..depth].join("."), "#"))
            })
            .map(|s| (strsim::damerau_levenshtein(&typed, &s), s))
            .filter(|(d, _)| *d <= (typed.chars().count() / 3).max(1))
            .min();
        nearest.map_or(String::new(), |(_, s)| {
            let rest = &key[section.len()..];
            format!(" (did you mean `{s}{rest}`? there is no `{section}`)")
        })
    }

    /// " (did you mean `x.b`?); allowed here: a, b, c" from the keys read beside the unknown
    /// `key`: the nearest one by edit distance (as above), if any, and every one; where nothing is read beside it, the nearest section ([`Config::section_hint`]).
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
            return self.section_hint(key);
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
