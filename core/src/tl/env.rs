//! Reading an Acoustics Toolbox environment file (`.env`, with its `.bty` and `.ssp` beside it), so that
//! users of Bellhop bring their environments to `shoal tl --bellhop ENV` unchanged (issue
//! 48). What shoal models is read; what it does not is refused at its line and column with
//! the option named: more than one medium, a profile interpolated other than c-linear (`C`,
//! or `Q` per range from the `.ssp` beside), a surface other than pressure release (`V`) or with altimetry,
//! no Thorp volume attenuation (shoal always applies it: `T`), a seabed other than a fluid
//! half-space (`A`, no shear), rigid (`R`) or vacuum (`V`), several source depths, and run
//! types other than TL (`C`, `I`, `S`) and arrivals (`A`, traced incoherently).
//!
//! The records are Fortran list-directed: values separated by blanks or commas, a `/` ending
//! a record early, `!` a comment. A list of N values given as its first and last (then `/`)
//! is N evenly spaced values, as Bellhop reads it.

use std::path::Path;

use super::Mode;
use crate::acoustic::ocean::{Bathymetry, Bottom, Ocean, Profile, Profiles};
use crate::scenario::{ConfigError, ErrorKind, error_at};

/// What an environment file asks for besides its ocean.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvRequest {
    pub frequency_hz: f64,
    pub source_depth_m: f64,
    pub receiver_depths_m: Vec<f64>,
    pub ranges_m: Vec<f64>,
    pub mode: Mode,
}

/// A value of a record and where it starts.
struct Token<'a> {
    text: &'a str,
    at: usize,
}

/// The file as records (its non-blank lines), each a list of tokens.
struct Records<'a> {
    path: &'a Path,
    text: &'a str,
    lines: Vec<(usize, Vec<Token<'a>>)>,
    next: usize,
}

impl<'a> Records<'a> {
    fn new(path: &'a Path, text: &'a str) -> Records<'a> {
        let mut lines = Vec::new();
        let mut offset = 0;
        for line in text.split_inclusive('\n') {
            let start = offset;
            offset += line.len();
            let tokens = tokens(line, start);
            if !tokens.is_empty() || line.trim_start().starts_with('/') {
                lines.push((start, tokens));
            }
        }
        Records {
            path,
            text,
            lines,
            next: 0,
        }
    }

    fn error(&self, at: usize, kind: ErrorKind) -> ConfigError {
        error_at(self.path, self.text, at, kind)
    }

    /// The next record (its index), or an error naming what was expected there.
    fn record(&mut self, what: &str) -> Result<usize, ConfigError> {
        if self.next >= self.lines.len() {
            let expected = what.to_string();
            return Err(self.error(self.text.len(), ErrorKind::Truncated { expected }));
        }
        self.next += 1;
        Ok(self.next - 1)
    }

    /// Record `rec`'s values.
    fn values(&self, rec: usize) -> &[Token<'a>] {
        &self.lines[rec].1
    }

    /// Where record `rec`'s `i`-th value starts (the record's start if it has none).
    fn at(&self, rec: usize, i: usize) -> usize {
        self.lines[rec].1.get(i).map_or(self.lines[rec].0, |t| t.at)
    }

    /// Refuses record `rec`'s `i`-th value.
    fn bad(&self, rec: usize, i: usize, key: &str, allowed: &str) -> ConfigError {
        let found = self.values(rec).get(i).map_or("", |t| t.text);
        self.error(self.at(rec, i), ErrorKind::out_of_range(key, found, allowed))
    }

    /// The record's `i`-th value as a number in `allowed`.
    fn number(
        &self,
        rec: usize,
        i: usize,
        key: &str,
        ok: impl Fn(f64) -> bool,
        allowed: &str,
    ) -> Result<f64, ConfigError> {
        let Some(t) = self.values(rec).get(i) else {
            let expected = format!("{key} ({allowed})");
            let kind = ErrorKind::Missing {
                key: key.into(),
                expected,
            };
            return Err(self.error(self.lines[rec].0, kind));
        };
        t.text
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && ok(*v))
            .ok_or_else(|| self.bad(rec, i, key, allowed))
    }

    /// A quoted option string (its letters, padded with blanks to at least 8).
    fn options(&mut self, what: &str) -> Result<(usize, String), ConfigError> {
        let rec = self.record(what)?;
        let t = self
            .values(rec)
            .first()
            .map_or(("", self.lines[rec].0), |t| (t.text, t.at));
        let letters = t.0.trim_matches(|c| c == '\'' || c == '"');
        // Where its first letter is (after the quote).
        let first = t.1 + usize::from(letters.len() < t.0.len());
        Ok((first, format!("{letters:<8}")))
    }

    fn refuse(&self, at: usize, key: &str, found: char, allowed: &str, why: &str) -> ConfigError {
        let allowed = format!("{allowed}; {why}");
        self.error(at, ErrorKind::out_of_range(key, format!("'{found}'"), allowed))
    }

    /// A count and then its list: `n`, then n values (or the first and last of n evenly
    /// spaced ones, then `/`), each checked by `ok`.
    fn list(
        &mut self,
        what: &str,
        scale: f64,
        ok: impl Fn(f64) -> bool,
        allowed: &str,
    ) -> Result<Vec<f64>, ConfigError> {
        let rec = self.record(&format!("the number of {what}"))?;
        let n = self.number(
            rec,
            0,
            &format!("the number of {what}"),
            |v| (1.0..=1e5).contains(&v) && v.fract() == 0.0,
            "a whole number 1 to 100000",
        )? as usize;
        let rec = self.record(&format!("the {what}"))?;
        let given: Vec<f64> = (0..self.values(rec).len().min(n))
            .map(|i| self.number(rec, i, what, &ok, allowed))
            .collect::<Result<_, _>>()?;
        let mut v: Vec<f64> = match given.len() {
            k if k == n => given,
            2 => (0..n)
                .map(|i| given[0] + (given[1] - given[0]) * i as f64 / (n - 1) as f64)
                .collect(),
            k => {
                let allowed = format!("{n} values, or the first and last of {n} evenly spaced ones");
                let kind = ErrorKind::out_of_range(what, format!("{k} values"), allowed);
                return Err(self.error(self.at(rec, 0), kind));
            }
        };
        v.sort_by(f64::total_cmp);
        v.dedup();
        Ok(v.into_iter().map(|x| x * scale).collect())
    }
}

/// The values of one line: up to a `/` or a `!`, quoted strings kept whole.
fn tokens(line: &str, start: usize) -> Vec<Token<'_>> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b' ' | b'\t' | b',' | b'\r' | b'\n' => i += 1,
            b'/' | b'!' => break,
            q @ (b'\'' | b'"') => {
                let end = line[i + 1..].find(q as char).map_or(line.len(), |e| i + 2 + e);
                out.push(Token {
                    text: &line[i..end.min(line.len())],
                    at: start + i,
                });
                i = end;
            }
            _ => {
                let end = line[i..]
                    .find([' ', '\t', ',', '/', '!', '\r', '\n'])
                    .map_or(line.len(), |e| i + e);
                out.push(Token {
                    text: &line[i..end],
                    at: start + i,
                });
                i = end;
            }
        }
    }
    out
}

/// Reads the environment at `path` (and its `.bty` where the seabed's options ask for one).
pub fn read(path: &Path) -> Result<(Ocean, EnvRequest), ConfigError> {
    let text = crate::scenario::read_text(path)?;
    let mut r = Records::new(path, &text);
    r.record("the title")?;
    let rec = r.record("the frequency, Hz")?;
    let frequency_hz = r.number(
        rec,
        0,
        "frequency",
        |f| (10.0..=1e6).contains(&f),
        "10 ≤ f ≤ 1000000 Hz",
    )?;
    let rec = r.record("the number of media")?;
    r.number(
        rec,
        0,
        "NMEDIA",
        |n| n == 1.0,
        "1: shoal models one water column over a half-space",
    )?;
    let (at, top) = r.options("the top options, e.g. 'CVWT'")?;
    let c: Vec<char> = top.chars().collect();
    if c[0] != 'C' && c[0] != 'Q' {
        return Err(r.refuse(
            at,
            "the profile's interpolation",
            c[0],
            "'C' (c-linear) or 'Q' (c-linear in depth and range, from the .ssp beside)",
            "shoal traces arcs through c-linear layers",
        ));
    }
    if c[1] != 'V' {
        return Err(r.refuse(
            at + 1,
            "the surface",
            c[1],
            "'V' (pressure release)",
            "shoal's surface reflects with −1",
        ));
    }
    let units = c[2];
    if !matches!(units, 'W' | 'M' | 'F' | 'N') {
        return Err(r.refuse(
            at + 2,
            "the attenuation's units",
            units,
            "'W' (dB/λ), 'M' (dB/m), 'F' (dB/(m kHz)) or 'N' (Np/m)",
            "shoal takes the seabed's in dB per wavelength",
        ));
    }
    if c[3] != 'T' {
        return Err(r.refuse(
            at + 3,
            "the volume attenuation",
            c[3],
            "'T' (Thorp)",
            "shoal always applies Thorp's absorption",
        ));
    }
    if c[4] == '*' || c[4] == '~' {
        return Err(r.refuse(
            at + 4,
            "the altimetry",
            c[4],
            "' ' (a flat surface)",
            "shoal's surface is flat",
        ));
    }
    let rec = r.record("NMESH SIGMA Z_MAX")?;
    let depth_m = r.number(
        rec,
        2,
        "Z_MAX",
        |d| (1.0..=11_000.0).contains(&d),
        "1 ≤ depth ≤ 11000 m",
    )?;
    let (mut z, mut cs) = (Vec::new(), Vec::new());
    while z.last() != Some(&depth_m) {
        let rec = r.record("a profile point `z c /` down to Z_MAX")?;
        let zi = r.number(
            rec,
            0,
            "z",
            |v| v >= z.last().map_or(0.0, |l| l + 1e-9) && v <= depth_m,
            "depths increasing from 0 to Z_MAX",
        )?;
        let ci = r.number(
            rec,
            1,
            "c",
            |v| (1300.0..=1800.0).contains(&v),
            "1300 ≤ c ≤ 1800 m/s",
        )?;
        if r.values(rec).len() > 2 {
            r.number(rec, 2, "cs", |v| v == 0.0, "0: shoal's water has no shear")?;
        }
        z.push(zi);
        cs.push(ci);
    }
    if z[0] != 0.0 {
        let kind = ErrorKind::out_of_range(
            "z",
            z[0].to_string(),
            "a profile that starts at the surface, z = 0",
        );
        return Err(r.error(0, kind));
    }
    let (at, bot) = r.options("the bottom options, e.g. 'A*'")?;
    let b: Vec<char> = bot.chars().collect();
    let bottom = match b[0] {
        'A' => {
            let rec = r.record("the half-space: `Z_MAX cp cs rho ap /`")?;
            let cp = r.number(
                rec,
                1,
                "cp",
                |v| (100.0..=10_000.0).contains(&v),
                "100 ≤ cp ≤ 10000 m/s",
            )?;
            if r.values(rec).len() > 2 {
                r.number(rec, 2, "cs", |v| v == 0.0, "0: shoal's seabed is a fluid")?;
            }
            let rho = r.number(rec, 3, "rho", |v| (0.1..=10.0).contains(&v), "0.1 ≤ ρ ≤ 10 g/cm³")?;
            let a = if r.values(rec).len() > 4 {
                r.number(rec, 4, "ap", |v| v >= 0.0, "≥ 0")?
            } else {
                0.0
            };
            // To dB per wavelength λ = cp / f.
            let per_wavelength = match units {
                'M' => a * cp / frequency_hz,
                'F' => a * cp / 1000.0,
                'N' => a * 20.0 / std::f64::consts::LN_10 * cp / frequency_hz,
                _ => a,
            };
            Bottom::Fluid {
                sound_speed_mps: cp,
                density_kg_m3: rho * 1000.0,
                attenuation_db_per_wavelength: per_wavelength,
            }
        }
        'R' => Bottom::Rigid,
        'V' => Bottom::Vacuum,
        other => {
            return Err(r.refuse(
                at,
                "the bottom",
                other,
                "'A' (a fluid half-space), 'R' (rigid) or 'V' (vacuum)",
                "shoal's seabed is one of these",
            ));
        }
    };
    let bathymetry = match b[1] {
        '*' | '~' => read_bty(&path.with_extension("bty"), depth_m)?,
        _ => None,
    };
    let (profile, profiles) = match c[0] {
        'Q' => read_ssp(&path.with_extension("ssp"), &z)?,
        _ => (Profile { z, c: cs }, None),
    };
    let sources = r.list("source depths", 1.0, |v| v > 0.0 && v < depth_m, "0 < z < Z_MAX")?;
    if sources.len() > 1 {
        let kind = ErrorKind::out_of_range(
            "NSD",
            sources.len().to_string(),
            "1: shoal tl traces one source depth",
        );
        return Err(r.error(r.at(r.next - 2, 0), kind));
    }
    let receiver_depths_m = r.list(
        "receiver depths",
        1.0,
        |v| v >= 0.0 && v <= depth_m,
        "0 ≤ z ≤ Z_MAX",
    )?;
    let ranges_m = r.list(
        "receiver ranges (km)",
        1e3,
        |v| v > 0.0 && v <= 1e3,
        "0 < r ≤ 1000 km",
    )?;
    let (at, run) = r.options("the run type, e.g. 'I'")?;
    let mode = match run.chars().next().unwrap_or(' ') {
        'C' => Mode::Coherent,
        'I' | 'A' | 'a' => Mode::Incoherent,
        'S' => Mode::SemiCoherent,
        other => {
            return Err(r.refuse(
                at,
                "the run type",
                other,
                "'C', 'I', 'S' (TL) or 'A' (arrivals)",
                "shoal tl writes TL and arrivals, not ray or eigenray plots",
            ));
        }
    };
    // Bellhop's receivers at the surface or seabed lie on a boundary: shoal's lie inside.
    let inside = |v: f64| v.clamp(1e-3, depth_m - 1e-3);
    let mut receiver_depths_m: Vec<f64> = receiver_depths_m.into_iter().map(inside).collect();
    receiver_depths_m.dedup();
    Ok((
        Ocean {
            depth_m,
            profile,
            bottom,
            bathymetry,
            grid: None,
            profiles,
            placed: None,
        },
        EnvRequest {
            frequency_hz,
            source_depth_m: sources[0],
            receiver_depths_m,
            ranges_m,
            mode,
        },
    ))
}

/// A `.ssp` file (Bellhop's 'Q'): the number of profiles, their ranges in km (increasing),
/// then for each depth `z` of the `.env`'s profile the speeds there in every profile, read as
/// one stream of values (Fortran's list-directed reads cross lines). The water before range
/// 0 is cut at the source, as a `.bty`'s is: the profile there, and the profiles from there
/// on (`None` where they are all the same).
fn read_ssp(path: &Path, z: &[f64]) -> Result<(Profile, Option<Profiles>), ConfigError> {
    let text = crate::scenario::read_text(path)?;
    let mut r = Records::new(path, &text);
    let rec = r.record("the number of profiles")?;
    let n = r.number(
        rec,
        0,
        "the number of profiles",
        |v| (1.0..=1e5).contains(&v) && v.fract() == 0.0,
        "a whole number 1 to 100000",
    )? as usize;
    // The values that follow, in order, with their records.
    let mut values = Vec::new();
    let mut next = |r: &mut Records<'_>, what: &str| -> Result<(usize, usize), ConfigError> {
        while values.is_empty() {
            let rec = r.record(what)?;
            values.extend((0..r.values(rec).len()).rev().map(|i| (rec, i)));
        }
        Ok(values.pop().expect("filled above"))
    };
    let mut ranges: Vec<f64> = Vec::new();
    for _ in 0..n {
        let after = ranges.last().copied().unwrap_or(f64::NEG_INFINITY);
        let (rec, i) = next(&mut r, "the profiles' ranges, km")?;
        ranges.push(r.number(rec, i, "range", |v| v * 1e3 > after, "ranges increasing, km")? * 1e3);
    }
    let mut speeds = vec![Vec::with_capacity(z.len()); n];
    for &zi in z {
        for column in speeds.iter_mut() {
            let (rec, i) = next(&mut r, &format!("the speeds at {zi} m, one per profile"))?;
            column.push(r.number(
                rec,
                i,
                "c",
                |v| (1300.0..=1800.0).contains(&v),
                "1300 ≤ c ≤ 1800 m/s",
            )?);
        }
    }
    let all = Profiles {
        profiles: speeds.into_iter().map(|c| Profile { z: z.to_vec(), c }).collect(),
        range_m: ranges,
    };
    // From the source on: the water at range 0, then the profiles beyond it.
    let beyond = all.range_m.partition_point(|&x| x <= 0.0);
    let mut cut = Profiles {
        range_m: vec![0.0],
        profiles: vec![all.at(0.0)],
    };
    cut.range_m.extend(&all.range_m[beyond..]);
    cut.profiles.extend(all.profiles[beyond..].iter().cloned());
    let at_source = cut.profiles[0].clone();
    let changes = cut.profiles.iter().any(|p| *p != at_source);
    Ok((at_source, changes.then_some(cut)))
}

/// A `.bty` file: `'L'` (linear; `'C'`, curvilinear, is read as linear between its points),
/// the number of points, then `range_km depth_m` per point. Points before range 0 are cut
/// at 0. `None` where it is flat at `depth_m`.
fn read_bty(path: &Path, depth_m: f64) -> Result<Option<Bathymetry>, ConfigError> {
    let text = crate::scenario::read_text(path)?;
    let mut r = Records::new(path, &text);
    let (at, kind) = r.options("the interpolation, 'L'")?;
    let k = kind.chars().next().unwrap_or(' ');
    if !matches!(k, 'L' | 'C') {
        return Err(r.refuse(
            at,
            "the bathymetry's interpolation",
            k,
            "'L' (linear) or 'C'",
            "shoal's seabed is linear between points",
        ));
    }
    let rec = r.record("the number of points")?;
    let n = r.number(
        rec,
        0,
        "the number of points",
        |v| (1.0..=1e6).contains(&v) && v.fract() == 0.0,
        "a whole number 1 to 1000000",
    )? as usize;
    let (mut ranges, mut depths) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let rec = r.record("a point `range_km depth_m`")?;
        let after = ranges.last().copied().unwrap_or(f64::NEG_INFINITY);
        let ri = r.number(rec, 0, "range", |v| v * 1e3 > after, "ranges increasing, km")? * 1e3;
        let di = r.number(
            rec,
            1,
            "depth",
            |v| v > 0.0 && v <= depth_m,
            &format!("0 < depth ≤ Z_MAX = {depth_m}"),
        )?;
        ranges.push(ri);
        depths.push(di);
    }
    if ranges[0] > 0.0 {
        let kind = ErrorKind::out_of_range(
            "range",
            (ranges[0] / 1e3).to_string(),
            "a first point at or before the source, range ≤ 0",
        );
        return Err(r.error(r.at(2, 0), kind));
    }
    // Cut at the source: the depth there, and the points beyond.
    let from_first = Bathymetry {
        r: ranges.iter().map(|v| v - ranges[0]).collect(),
        d: depths.clone(),
    };
    let at0 = from_first.depth(-ranges[0]);
    let mut r0 = vec![0.0];
    let mut d0 = vec![at0];
    for (ri, di) in ranges.iter().zip(&depths) {
        if *ri > 0.0 {
            r0.push(*ri);
            d0.push(*di);
        }
    }
    if d0.iter().all(|&d| d == depth_m) {
        return Ok(None);
    }
    if r0.len() == 1 {
        r0.push(1.0);
        d0.push(at0);
    }
    Ok(Some(Bathymetry { r: r0, d: d0 }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustic::ocean::{Profile, Profiles};
    use crate::tl::Request;
    use crate::tl::bellhop::{RunType, bty_text, env_text};

    fn upslope() -> Ocean {
        Ocean {
            bathymetry: Some(Bathymetry {
                r: vec![0.0, 5000.0],
                d: vec![200.0, 50.0],
            }),
            ..crate::acoustic::ocean::summer()
        }
    }

    /// What `--write-env` writes reads back as the same ocean and request.
    #[test]
    fn shoals_own_environment_reads_back_as_itself() {
        let dir = tempfile::tempdir().unwrap();
        let ocean = upslope();
        let req = Request {
            source_depth_m: 20.0,
            receiver_depths_m: vec![10.0, 45.0],
            ranges_m: vec![500.0, 1000.0, 4000.0],
            frequency_hz: None,
            mode: Mode::Coherent,
            max_ray_steps: 1e10,
            max_memory_gb: 8.0,
            plane: None,
        };
        let env = dir.path().join("u.env");
        std::fs::write(&env, env_text("u", &ocean, &req, 25_000.0, RunType::Coherent)).unwrap();
        std::fs::write(dir.path().join("u.bty"), bty_text(&ocean, 4080.0).unwrap()).unwrap();
        let (o, got) = read(&env).unwrap();
        assert_eq!(
            (o.profile, o.bottom, o.depth_m),
            (ocean.profile, ocean.bottom, 200.0)
        );
        assert_eq!(o.bathymetry, ocean.bathymetry);
        assert_eq!(
            got,
            EnvRequest {
                frequency_hz: 25_000.0,
                source_depth_m: 20.0,
                receiver_depths_m: vec![10.0, 45.0],
                ranges_m: vec![500.0, 1000.0, 4000.0],
                mode: Mode::Coherent,
            }
        );
    }

    /// A classic Acoustics Toolbox layout: comments, commas, receivers given as first and last
    /// of an evenly spaced list, the seabed's attenuation in dB/m.
    #[test]
    fn a_toolbox_environment_with_its_shorthands() {
        let dir = tempfile::tempdir().unwrap();
        let env = dir.path().join("p.env");
        let text = "'Pekeris'  ! title\n50.0\n1\n'CVMT'\n0  0.0  100.0\n 0.0  1500.0 /\n 100.0 1500.0 /\n'A' 0.0\n 100.0  1600.0 0.0 1.8 0.16 /\n1\n50.0 /\n11\n0.0 100.0 /\n3\n1.0, 5.0, 10.0 /\n'I'\n0\n-80 80 /\n0.0 110.0 10.1\n";
        std::fs::write(&env, text).unwrap();
        let (o, req) = read(&env).unwrap();
        assert_eq!(req.receiver_depths_m.len(), 11);
        assert_eq!(req.receiver_depths_m[1], 10.0);
        assert_eq!(
            (req.receiver_depths_m[0], req.receiver_depths_m[10]),
            (1e-3, 100.0 - 1e-3)
        );
        assert_eq!(req.ranges_m, vec![1000.0, 5000.0, 10_000.0]);
        // 0.16 dB/m at 50 Hz in 1600 m/s sediment (λ = 32 m): 5.12 dB per wavelength.
        let Bottom::Fluid {
            attenuation_db_per_wavelength,
            density_kg_m3,
            ..
        } = o.bottom
        else {
            panic!()
        };
        assert!((attenuation_db_per_wavelength - 5.12).abs() < 1e-9 && density_kg_m3 == 1800.0);
    }

    #[test]
    fn what_shoal_does_not_model_is_refused_at_its_option() {
        let dir = tempfile::tempdir().unwrap();
        let base = "'t'\n25000\n1\n'CVWT'\n0 0.0 100\n0 1500 /\n100 1500 /\n'R' 0.0\n1\n20 /\n1\n50 /\n1\n1 /\n'I'\n";
        for (from, to, line, column, words) in [
            ("'CVWT'", "'SVWT'", 4, 2, "c-linear"),
            ("'CVWT'", "'CAWT'", 4, 3, "pressure release"),
            ("'CVWT'", "'CVW '", 4, 5, "Thorp"),
            ("1\n'CVWT'", "2\n'CVWT'", 3, 1, "one water column"),
            ("'R' 0.0", "'G' 0.0", 8, 2, "a fluid half-space"),
            ("1\n20 /", "2\n20 40 /", 9, 1, "one source depth"),
            ("'I'", "'R'", 15, 2, "not ray or eigenray plots"),
            ("0 1500 /", "0 3000 /", 6, 3, "1300 ≤ c ≤ 1800"),
        ] {
            let env = dir.path().join("x.env");
            std::fs::write(&env, base.replacen(from, to, 1)).unwrap();
            let e = read(&env).unwrap_err().to_string();
            assert!(
                e.contains(&format!("x.env:{line}:{column}")) && e.contains(words),
                "{to}: {e}"
            );
        }
    }

    /// Water that changes with range goes to Bellhop as 'Q' and its `.ssp` (the profiles on
    /// the nodes of them all, the last one's water carried out past the box) and reads back
    /// as the same water; a `.ssp` with a speed out of range is refused at its line and
    /// column, one with too few speeds where they end.
    #[test]
    fn water_that_changes_with_range_reads_back_from_its_ssp() {
        let dir = tempfile::tempdir().unwrap();
        let summer = crate::acoustic::ocean::summer();
        let winter = Profile {
            z: vec![0.0, 200.0],
            c: vec![1495.0, 1498.0],
        };
        let ocean = Ocean {
            profiles: Some(Profiles {
                range_m: vec![0.0, 2000.0, 3000.0],
                profiles: vec![summer.profile.clone(), summer.profile.clone(), winter.clone()],
            }),
            ..summer
        };
        let req = Request {
            source_depth_m: 20.0,
            receiver_depths_m: vec![10.0],
            ranges_m: vec![500.0, 5000.0],
            frequency_hz: None,
            mode: Mode::Incoherent,
            max_ray_steps: 1e10,
            max_memory_gb: 8.0,
            plane: None,
        };
        let env = dir.path().join("f.env");
        let text = env_text("f", &ocean, &req, 25_000.0, RunType::Incoherent);
        assert!(text.contains("'QVWT'"), "{text}");
        let ssp = crate::tl::bellhop::ssp_text(&ocean, 5200.0).unwrap();
        assert_eq!(ssp.lines().take(2).collect::<Vec<_>>(), ["4", "0 2 3 5.2"]);
        std::fs::write(&env, &text).unwrap();
        let e = read(&env).unwrap_err().to_string();
        assert!(e.contains("f.ssp: cannot read"), "{e}");
        std::fs::write(dir.path().join("f.ssp"), &ssp).unwrap();
        let (o, _) = read(&env).unwrap();
        assert_eq!(o.profile, ocean.profile);
        let got = o.profiles.unwrap();
        assert_eq!(got.range_m, [0.0, 2000.0, 3000.0, 5200.0]);
        for r in [0.0, 1000.0, 2500.0, 3000.0, 9000.0] {
            for z in [0.0, 30.0, 50.0, 120.0, 200.0] {
                let (a, b) = (
                    got.at(r).speed(z),
                    ocean.profiles.as_ref().unwrap().at(r).speed(z),
                );
                assert!((a - b).abs() < 1e-9, "{r} m, {z} m: {a} against {b}");
            }
        }
        std::fs::write(dir.path().join("f.ssp"), ssp.replacen("1498", "3000", 1)).unwrap();
        let e = read(&env).unwrap_err().to_string();
        assert!(e.contains("f.ssp:5:") && e.contains("1300 ≤ c ≤ 1800"), "{e}");
        std::fs::write(dir.path().join("f.ssp"), "2\n0 5\n1500 1500\n1490\n").unwrap();
        let e = read(&env).unwrap_err().to_string();
        assert!(e.contains("f.ssp:") && e.contains("the speeds at 50 m"), "{e}");
    }
}
