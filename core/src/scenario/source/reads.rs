//! The typed reads of a [`Config`]: numbers in a range, counts, flags, strings, choices,
//! points, boxes, index lists and pairs, each recording its key (and its default and range
//! for the key reference) and refusing a value of the wrong type or out of range at its line
//! and column.

use toml_edit::{Item, Value};

use super::{Config, Found, Range, kind, whole_nanoseconds};
use crate::engine::SimTime;
use crate::error::{ConfigError, ErrorKind};

/// An enum a key chooses among, its names derived (strum's `EnumString`, `IntoStaticStr`
/// and `VariantNames`).
pub trait Choice: Copy + std::str::FromStr + strum::VariantNames + Into<&'static str> {}

impl<T: Copy + std::str::FromStr + strum::VariantNames + Into<&'static str>> Choice for T {}

impl Config {
    pub fn f64(&mut self, key: &str, default: Option<f64>, range: Range) -> Result<f64, ConfigError> {
        self.note(
            key,
            "number",
            || default.map(crate::error::number_text),
            || range.to_string(),
        );
        let Some(found) = self.find(key) else {
            return default.ok_or_else(|| self.missing(key, &format!("a number, {range}")));
        };
        let x = number(found.item).ok_or_else(|| found.wrong_type(key, format!("a number ({range})")))?;
        let refused = |allowed: String| {
            found.error(ErrorKind::out_of_range(
                key,
                crate::error::number_text(x),
                allowed,
            ))
        };
        if !range.contains(x) {
            return Err(refused(range.to_string()));
        }
        if key.ends_with("_s") && !whole_nanoseconds(x) {
            return Err(refused(format!(
                "{range}, in whole nanoseconds (the clock's resolution; a time is never rounded)"
            )));
        }
        Ok(x)
    }

    /// A time (`key` in seconds, ending in `_s`) as the clock takes it: whole nanoseconds,
    /// checked by [`Config::f64`].
    pub fn time(&mut self, key: &str, default: Option<f64>, range: Range) -> Result<SimTime, ConfigError> {
        self.f64(key, default, range).map(SimTime::from_secs_f64)
    }

    pub fn u64(&mut self, key: &str, default: Option<u64>, max: u64) -> Result<u64, ConfigError> {
        self.count(key, default, 0, max)
    }

    /// A whole number in `min..=max` (a count that must not be zero has `min` 1).
    pub fn count(&mut self, key: &str, default: Option<u64>, min: u64, max: u64) -> Result<u64, ConfigError> {
        self.note(
            key,
            "integer",
            || default.map(|d| d.to_string()),
            || format!("{min} ≤ x ≤ {max}"),
        );
        let Some(found) = self.find(key) else {
            return default.ok_or_else(|| self.missing(key, "a whole number"));
        };
        match found.item.as_integer() {
            Some(i) if i >= min as i64 && i as u64 <= max => Ok(i as u64),
            Some(i) => Err(found.error(ErrorKind::out_of_range(
                key,
                i.to_string(),
                format!("{min} ≤ x ≤ {max}"),
            ))),
            None => Err(found.wrong_type(key, format!("a whole number ({min} ≤ x ≤ {max})"))),
        }
    }

    pub fn bool(&mut self, key: &str, default: bool) -> Result<bool, ConfigError> {
        self.note(key, "boolean", || Some(default.to_string()), String::new);
        let Some(found) = self.find(key) else {
            return Ok(default);
        };
        found
            .item
            .as_bool()
            .ok_or_else(|| found.wrong_type(key, "true or false".into()))
    }

    pub fn string(&mut self, key: &str, default: Option<&str>) -> Result<String, ConfigError> {
        self.note(key, "string", || default.map(|d| format!("{d:?}")), String::new);
        let Some(found) = self.find(key) else {
            return default
                .map(str::to_string)
                .ok_or_else(|| self.missing(key, "a string"));
        };
        found
            .item
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| found.wrong_type(key, "a string".into()))
    }

    /// A string that names an output folder (a scenario's or a sweep's `name`): a plain file
    /// name, so that nothing is written outside the folder it goes in.
    pub fn folder_name(&mut self, key: &str) -> Result<String, ConfigError> {
        let v = self.string(key, None)?;
        if super::is_plain_name(&v) {
            return Ok(v);
        }
        let allowed = "a plain file name (it names the output folder): not empty, `.` or `..`, without `/`, `\\`, `:` or control characters";
        Err(self.error(key, ErrorKind::out_of_range(key, format!("{v:?}"), allowed)))
    }

    /// One of an enum's values, by its name: the names, in the order the key reference lists
    /// them, are the enum's (strum's `VariantNames`, kebab-case unless the enum says).
    pub fn choice<T: Choice>(&mut self, key: &str, default: Option<T>) -> Result<T, ConfigError> {
        let s = self.chosen(key, default.map(Into::into), T::VARIANTS)?;
        s.parse().map_err(|_| self.not_allowed(key, s, T::VARIANTS))
    }

    /// A string that must be one of `allowed` (names known only at run time: vehicle models,
    /// modems, switching policies).
    pub fn one_of(
        &mut self,
        key: &str,
        default: Option<&str>,
        allowed: &[&str],
    ) -> Result<String, ConfigError> {
        let s = self.chosen(key, default, allowed)?;
        if allowed.contains(&s.as_str()) {
            Ok(s)
        } else {
            Err(self.not_allowed(key, s, allowed))
        }
    }

    /// The string read for a choice among `allowed`, recorded as one.
    fn chosen(&mut self, key: &str, default: Option<&str>, allowed: &[&str]) -> Result<String, ConfigError> {
        let s = self.string(key, default)?;
        if let Some(read) = self.last_read() {
            read.kind = "choice";
            read.allowed = allowed.join(", ");
        }
        Ok(s)
    }

    fn not_allowed(&self, key: &str, value: String, allowed: &[&str]) -> ConfigError {
        let found = self.find(key).expect("a default is always allowed");
        found.error(ErrorKind::NotAllowed {
            key: key.to_string(),
            value,
            allowed: allowed.iter().map(|a| a.to_string()).collect(),
        })
    }

    /// A 2-D point `[x, y]` with both coordinates in `range`.
    pub fn point(
        &mut self,
        key: &str,
        default: Option<[f64; 2]>,
        range: Range,
    ) -> Result<[f64; 2], ConfigError> {
        let text = crate::error::number_text;
        self.note(
            key,
            "[x, y]",
            || default.map(|[x, y]| format!("[{}, {}]", text(x), text(y))),
            || format!("each {range}"),
        );
        let Some(found) = self.find(key) else {
            return default.ok_or_else(|| self.missing(key, "a point [x, y]"));
        };
        point(&found, key, range)
    }

    /// A list of points `[[x, y], ...]` (at least `min_len`).
    pub fn points(&mut self, key: &str, min_len: usize, range: Range) -> Result<Vec<[f64; 2]>, ConfigError> {
        self.note(
            key,
            "[[x, y], ...]",
            || None,
            || format!("at least {min_len}; each coordinate {range}"),
        );
        let Some(found) = self.find(key) else {
            return Err(self.missing(key, "a list of points [[x, y], ...]"));
        };
        let arr = points_of(&found, key, "a list of points [[x, y], ...]", min_len)?;
        arr.iter()
            .map(|v| {
                let xy = point_of(v)
                    .ok_or_else(|| found.error(ErrorKind::shape(key, "a list of points [[x, y], ...]")))?;
                check_point(&found, key, xy, range)
            })
            .collect()
    }

    /// A list of numbers `[a, b, ...]`, each in `range`, strictly increasing (empty if absent).
    pub fn increasing(&mut self, key: &str, range: Range) -> Result<Vec<f64>, ConfigError> {
        self.note(
            key,
            "[x, ...]",
            || Some("[]".into()),
            || format!("each {range}, increasing"),
        );
        let Some(found) = self.find(key) else {
            return Ok(Vec::new());
        };
        let shape = || found.error(ErrorKind::shape(key, "a list of numbers [x, ...]"));
        let a = found.item.as_array().ok_or_else(shape)?;
        let xs: Vec<f64> = a
            .iter()
            .map(|v| value_number(v).ok_or_else(shape))
            .collect::<Result<_, _>>()?;
        if let Some(x) = xs.iter().find(|x| !range.contains(**x)) {
            return Err(found.error(ErrorKind::out_of_range(key, text_of(*x), range.to_string())));
        }
        if let Some(w) = xs.windows(2).find(|w| w[1] <= w[0]) {
            let value = format!("{} after {}", text_of(w[1]), text_of(w[0]));
            return Err(found.error(ErrorKind::out_of_range(key, value, "increasing values")));
        }
        Ok(xs)
    }

    /// A list of axis-aligned boxes `[[x0, y0, x1, y1], ...]` with x0 < x1, y0 < y1 and every
    /// coordinate in `range` (empty if absent).
    pub fn boxes(&mut self, key: &str, range: Range) -> Result<Vec<[f64; 4]>, ConfigError> {
        self.note(
            key,
            "[[x0, y0, x1, y1], ...]",
            || Some("[]".into()),
            || format!("x0 < x1, y0 < y1; each {range}"),
        );
        let Some(found) = self.find(key) else {
            return Ok(Vec::new());
        };
        let shape = || ErrorKind::shape(key, "a list of boxes [[x0, y0, x1, y1], ...]");
        let arr = found.item.as_array().ok_or_else(|| found.error(shape()))?;
        arr.iter()
            .enumerate()
            .map(|(i, v)| {
                let b = v
                    .as_array()
                    .filter(|a| a.len() == 4)
                    .and_then(|a| a.iter().map(value_number).collect::<Option<Vec<f64>>>())
                    .ok_or_else(|| found.error(shape()))?;
                let bx = [b[0], b[1], b[2], b[3]];
                let at = format!("{key}[{i}]");
                if !bx.iter().all(|c| range.contains(*c)) {
                    let allowed = format!("each coordinate {range}");
                    return Err(found.error(ErrorKind::out_of_range(at, format!("{bx:?}"), allowed)));
                }
                if bx[0] >= bx[2] || bx[1] >= bx[3] {
                    let allowed = "a box with x0 < x1 and y0 < y1";
                    return Err(found.error(ErrorKind::out_of_range(at, format!("{bx:?}"), allowed)));
                }
                Ok(bx)
            })
            .collect()
    }

    /// A list of at least `min_len` points `[[x, y, depth], ...]`, x and y in `xy`, depth in
    /// `depth`.
    pub fn positions(
        &mut self,
        key: &str,
        min_len: usize,
        xy: Range,
        depth: Range,
    ) -> Result<Vec<[f64; 3]>, ConfigError> {
        self.note(
            key,
            "[[x, y, depth], ...]",
            || None,
            || format!("at least {min_len}; x, y: {xy}; depth: {depth}"),
        );
        let Some(found) = self.find(key) else {
            return Err(self.missing(key, "a list of positions [[x, y, depth], ...]"));
        };
        let shape = || ErrorKind::shape(key, "a list of positions [[x, y, depth], ...]");
        let arr = found.item.as_array().ok_or_else(|| found.error(shape()))?;
        if arr.len() < min_len {
            return Err(found.error(ErrorKind::TooFew {
                key: key.into(),
                items: "positions",
                min: min_len,
                found: arr.len(),
            }));
        }
        arr.iter()
            .enumerate()
            .map(|(i, v)| {
                let p = v
                    .as_array()
                    .filter(|a| a.len() == 3)
                    .and_then(|a| a.iter().map(value_number).collect::<Option<Vec<f64>>>())
                    .ok_or_else(|| found.error(shape()))?;
                if !(xy.contains(p[0]) && xy.contains(p[1]) && depth.contains(p[2])) {
                    let (at, allowed) = (format!("{key}[{i}]"), format!("x, y: {xy}; depth: {depth}"));
                    return Err(found.error(ErrorKind::out_of_range(at, format!("{p:?}"), allowed)));
                }
                Ok([p[0], p[1], p[2]])
            })
            .collect()
    }

    /// A point `[x, y]` or, where vehicles move in depth, `[x, y, depth]` (issue 49): the
    /// horizontal point and the depth if given.
    pub fn point_depth(&mut self, key: &str, range: Range, depth: Range) -> Result<DepthPoint, ConfigError> {
        self.note(
            key,
            "[x, y] or [x, y, depth]",
            || None,
            || format!("x, y: {range}; depth: {depth}"),
        );
        let Some(found) = self.find(key) else {
            return Err(self.missing(key, "a point [x, y] or [x, y, depth]"));
        };
        let v = found.item.as_value();
        let p = v.and_then(|v| numbers(v, &[2, 3]));
        let p = p.ok_or_else(|| found.error(ErrorKind::shape(key, "a point [x, y] or [x, y, depth]")))?;
        check_depth_point(&found, key, &p, range, depth)
    }

    /// A list of points `[[x, y], ...]` or `[[x, y, depth], ...]` (all alike; at least
    /// `min_len`), as [`Config::point_depth`] reads one.
    pub fn points_depth(
        &mut self,
        key: &str,
        min_len: usize,
        range: Range,
        depth: Range,
    ) -> Result<Vec<DepthPoint>, ConfigError> {
        let allowed =
            || format!("at least {min_len}, all [x, y] or all [x, y, depth]; x, y: {range}; depth: {depth}");
        self.note(key, "[[x, y], ...] or [[x, y, depth], ...]", || None, allowed);
        let expected = "a list of points [[x, y], ...] or [[x, y, depth], ...], all alike";
        let Some(found) = self.find(key) else {
            return Err(self.missing(key, expected));
        };
        let arr = points_of(&found, key, expected, min_len)?;
        let dims = arr
            .iter()
            .next()
            .and_then(|v| v.as_array())
            .map_or(2, |a| a.len());
        arr.iter()
            .enumerate()
            .map(|(i, v)| {
                let p = numbers(v, &[dims]).ok_or_else(|| found.error(ErrorKind::shape(key, expected)))?;
                check_depth_point(&found, &format!("{key}[{i}]"), &p, range, depth)
            })
            .collect()
    }

    /// A list of whole numbers each in `0..=max`.
    pub fn indices(
        &mut self,
        key: &str,
        default: Option<Vec<usize>>,
        max: usize,
    ) -> Result<Vec<usize>, ConfigError> {
        self.note(
            key,
            "[k, ...]",
            || default.as_ref().map(|d| format!("{d:?}")),
            || "agent numbers 1 ≤ k ≤ the followers".into(),
        );
        let Some(found) = self.find(key) else {
            // A default is held to the same rule as a written value.
            let d = default.ok_or_else(|| self.missing(key, "a list of agent numbers"))?;
            if d.iter().any(|&k| k < 1 || k > max) {
                let (value, allowed) = (format!("{d:?} (the default)"), format!("agents 1 ≤ k ≤ {max}"));
                return Err(self.error(key, ErrorKind::out_of_range(key, value, allowed)));
            }
            return Ok(d);
        };
        let bad = || {
            found.error(ErrorKind::shape(
                key,
                format!("a list of agent numbers 1 ≤ k ≤ {max}"),
            ))
        };
        let arr = found.item.as_array().ok_or_else(bad)?;
        arr.iter()
            .map(|v| match v.as_integer() {
                Some(i) if i >= 1 && i as usize <= max => Ok(i as usize),
                _ => Err(bad()),
            })
            .collect()
    }

    /// A list of pairs `[[k, l], ...]` of whole numbers each in `1..=max`.
    pub fn pairs(&mut self, key: &str, max: usize) -> Result<Vec<(usize, usize)>, ConfigError> {
        self.note(
            key,
            "[[k, l], ...]",
            || None,
            || "agent numbers 1 ≤ k, l ≤ the followers, k ≠ l".into(),
        );
        let Some(found) = self.find(key) else {
            return Err(self.missing(key, "a list of edges [[k, l], ...]"));
        };
        let bad = || {
            let expected = format!("a list of edges [[k, l], ...] with 1 ≤ k, l ≤ {max}, k ≠ l");
            found.error(ErrorKind::shape(key, expected))
        };
        let arr = found.item.as_array().ok_or_else(bad)?;
        arr.iter()
            .map(|v| {
                let pair = v.as_array().filter(|a| a.len() == 2).ok_or_else(bad)?;
                let get = |i: usize| pair.get(i).and_then(Value::as_integer);
                match (get(0), get(1)) {
                    (Some(a), Some(b))
                        if a != b && (1..=max as i64).contains(&a) && (1..=max as i64).contains(&b) =>
                    {
                        Ok((a.min(b) as usize, a.max(b) as usize))
                    }
                    _ => Err(bad()),
                }
            })
            .collect()
    }

    /// The elements of the array at `key`, as TOML values (`None` if absent).
    pub fn array(&mut self, key: &str) -> Result<Option<Vec<Value>>, ConfigError> {
        self.note(
            key,
            "array",
            || Some(crate::scenario::keys::UNSET.into()),
            String::new,
        );
        let Some(found) = self.find(key) else {
            return Ok(None);
        };
        match found.item.as_array() {
            Some(a) => Ok(Some(a.iter().cloned().collect())),
            None => Err(found.error(ErrorKind::WrongType {
                key: key.into(),
                expected: "an array".into(),
                found: kind(found.item).into(),
            })),
        }
    }

    /// A list of strings (empty if absent).
    pub fn strings(&mut self, key: &str) -> Result<Vec<String>, ConfigError> {
        let values = self.array(key)?;
        if let Some(read) = self.last_read() {
            read.kind = "[string, ...]";
            read.default = Some("[]".into());
        }
        let Some(values) = values else {
            return Ok(Vec::new());
        };
        let found = self.find(key).expect("just read");
        values
            .iter()
            .map(|v| {
                v.as_str()
                    .map(str::to_string)
                    .ok_or_else(|| found.error(ErrorKind::shape(key, "a list of strings")))
            })
            .collect()
    }

    /// Number of tables in the array of tables `key` (`[[key]]`), 0 if absent.
    pub fn table_count(&mut self, key: &str) -> Result<usize, ConfigError> {
        self.note(
            key,
            "[[table]]",
            || Some(crate::scenario::keys::UNSET.into()),
            String::new,
        );
        match self.find(key) {
            None => Ok(0),
            Some(found) => match found.item {
                Item::ArrayOfTables(a) => Ok(a.len()),
                other => Err(found.error(ErrorKind::WrongType {
                    key: key.into(),
                    expected: format!("tables written [[{key}]]"),
                    found: kind(other).into(),
                })),
            },
        }
    }
}

fn number(item: &Item) -> Option<f64> {
    value_number(item.as_value()?)
}

fn value_number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f.value()),
        Value::Integer(i) => Some(*i.value() as f64),
        _ => None,
    }
}

/// The array of points a key holds, at least `min_len` of them (`expected` names its shape).
fn points_of<'f>(
    found: &Found<'f>,
    key: &str,
    expected: &str,
    min_len: usize,
) -> Result<&'f toml_edit::Array, ConfigError> {
    let arr = found
        .item
        .as_array()
        .ok_or_else(|| found.error(ErrorKind::shape(key, expected)))?;
    if arr.len() < min_len {
        return Err(found.error(ErrorKind::TooFew {
            key: key.into(),
            items: "points",
            min: min_len,
            found: arr.len(),
        }));
    }
    Ok(arr)
}

fn text_of(x: f64) -> String {
    crate::error::number_text(x)
}

/// A point and, where it has one, its depth.
pub type DepthPoint = ([f64; 2], Option<f64>);

/// The numbers of an array of one of the lengths `lens`.
fn numbers(v: &Value, lens: &[usize]) -> Option<Vec<f64>> {
    let a = v.as_array().filter(|a| lens.contains(&a.len()))?;
    a.iter().map(value_number).collect()
}

fn check_depth_point(
    found: &Found<'_>,
    key: &str,
    p: &[f64],
    range: Range,
    depth: Range,
) -> Result<DepthPoint, ConfigError> {
    let z = p.get(2).copied();
    if !(range.contains(p[0]) && range.contains(p[1]) && z.is_none_or(|z| depth.contains(z))) {
        let allowed = format!("x, y: {range}; depth: {depth}");
        return Err(found.error(ErrorKind::out_of_range(key, format!("{p:?}"), allowed)));
    }
    Ok(([p[0], p[1]], z))
}

fn point_of(v: &Value) -> Option<[f64; 2]> {
    let a = v.as_array().filter(|a| a.len() == 2)?;
    Some([value_number(a.get(0)?)?, value_number(a.get(1)?)?])
}

fn point(found: &Found<'_>, key: &str, range: Range) -> Result<[f64; 2], ConfigError> {
    let xy = found
        .item
        .as_value()
        .and_then(point_of)
        .ok_or_else(|| found.error(ErrorKind::shape(key, "a point [x, y] of two numbers")))?;
    check_point(found, key, xy, range)
}

fn check_point(found: &Found<'_>, key: &str, xy: [f64; 2], range: Range) -> Result<[f64; 2], ConfigError> {
    if !xy.iter().all(|c| range.contains(*c)) {
        let (value, allowed) = (
            format!("[{}, {}]", xy[0], xy[1]),
            format!("each coordinate {range}"),
        );
        return Err(found.error(ErrorKind::out_of_range(key, value, allowed)));
    }
    Ok(xy)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::super::SourceFile;
    use super::*;

    /// A key's values as an enum: kebab-case names, in the order declared.
    #[derive(
        Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
    )]
    #[strum(serialize_all = "kebab-case")]
    enum Loss {
        None,
        GilbertElliott,
    }

    fn config(text: &str) -> Config {
        Config::new(SourceFile::parse(Path::new("t.toml"), text.into()).unwrap(), &[]).unwrap()
    }

    #[test]
    fn a_choice_is_its_enum_and_a_refusal_lists_the_derived_names_in_order() {
        let got = config("loss = \"gilbert-elliott\"").choice("loss", Some(Loss::None));
        assert_eq!(got.unwrap(), Loss::GilbertElliott);
        assert_eq!(config("").choice("loss", Some(Loss::None)).unwrap(), Loss::None);
        let e = config("x = 1\nloss = \"snr\"")
            .choice::<Loss>("loss", None)
            .unwrap_err();
        assert_eq!(
            e.kind(),
            &ErrorKind::NotAllowed {
                key: "loss".into(),
                value: "snr".into(),
                allowed: vec!["none".into(), "gilbert-elliott".into()],
            }
        );
        assert!(e.to_string().contains("t.toml:2:8"), "{e}");
        // The key reference records the choice and its names.
        let mut c = config("");
        c.record_reads();
        c.choice("loss", Some(Loss::None)).unwrap();
        let read = &c.reads()[0];
        assert_eq!(
            (read.kind, read.allowed.as_str()),
            ("choice", "none, gilbert-elliott")
        );
    }

    #[test]
    fn one_of_takes_names_known_at_run_time() {
        let models = ["a", "b"];
        assert_eq!(config("m = \"b\"").one_of("m", None, &models).unwrap(), "b");
        assert!(config("m = \"c\"").one_of("m", None, &models).is_err());
    }
}
