//! The `[ocean]` table of a channel file (issue 27), read and validated into an
//! [`Ocean`] like every other table: line and column, and the allowed range, on refusal.

use crate::acoustic::ocean::{Bathymetry, Bottom, Ocean, Placed, Profile, Profiles};
use crate::acoustic::propagation::mackenzie;

use super::{Config, ConfigError, ErrorKind, Range};

/// Spacing at which a profile given by a formula (`"munk"`) is sampled before it is
/// simplified as a cast is (to [`PROFILE_TOLERANCE_MPS`], its axis kept), m: Munk's
/// curvature is below 2e-4 s⁻¹/m, so segments of 1 m are within 3e-5 m/s of it; the nodes
/// kept, within 0.05 m/s, lie every 30 m near the surface and up to a kilometre apart in the
/// deep, where it is almost straight (44 nodes for 5000 m of water instead of 501 at 10 m).
const FORMULA_STEP_M: f64 = 1.0;

/// A tabulated profile's nodes closer than this to the line through their neighbours are
/// merged before tracing, m/s: below Mackenzie's (1981) equation's standard error of
/// 0.070 m/s, and below what a CTD's temperature (±0.01 °C ≈ 0.03 m/s) resolves.
pub const PROFILE_TOLERANCE_MPS: f64 = 0.05;

/// The shallowest ocean, m: the rays bounce every depth / tan 80° metres, so water much
/// shallower than a vehicle's length only costs time (a tank is a metre or two).
const MIN_DEPTH_M: f64 = 1.0;

/// A bottom given by name (not as a fluid half-space).
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum BottomKind {
    Rigid,
    Vacuum,
}

/// Reads the ocean table at `table` (`ocean` in a channel file, `channel.ocean` in a
/// scenario): `depth_m`, `sound_speed` as `[[depth, m/s], ...]`, `[[depth, °C, psu], ...]`
/// (Mackenzie 1981) or `"munk"` (or `[[profiles]]` that change with range, [`read_water`]),
/// `surface = "vacuum"` and `bottom` (a fluid half-space
/// `{ sound_speed_mps, density_kg_m3, attenuation_db_per_wavelength }`, or `"rigid"` or
/// `"vacuum"`), and `bathymetry` (a seabed that changes along the path, [`Bathymetry`], or
/// the name of a CSV grid of it in the plane, [`super::grid`]).
pub fn read(cfg: &mut Config, table: &str) -> Result<Ocean, ConfigError> {
    let key = |k: &str| format!("{table}.{k}");
    let depth_m = cfg.f64(&key("depth_m"), None, Range::closed(MIN_DEPTH_M, 11_000.0))?;
    let (profile, profiles, placed) = read_water(cfg, table, depth_m)?;
    cfg.one_of(&key("surface"), Some("vacuum"), &["vacuum"])?;
    let bk = key("bottom");
    let bottom = if cfg.is_set(&format!("{bk}.sound_speed_mps")) || cfg.is_set(&format!("{bk}.density_kg_m3"))
    {
        Bottom::Fluid {
            sound_speed_mps: cfg.f64(
                &format!("{bk}.sound_speed_mps"),
                None,
                Range::closed(100.0, 10_000.0),
            )?,
            density_kg_m3: cfg.f64(
                &format!("{bk}.density_kg_m3"),
                None,
                Range::closed(100.0, 10_000.0),
            )?,
            attenuation_db_per_wavelength: cfg.f64(
                &format!("{bk}.attenuation_db_per_wavelength"),
                Some(0.0),
                Range::closed(0.0, 50.0),
            )?,
        }
    } else {
        match cfg.choice(&bk, Some(BottomKind::Rigid))? {
            BottomKind::Rigid => Bottom::Rigid,
            BottomKind::Vacuum => Bottom::Vacuum,
        }
    };
    let bk = key("bathymetry");
    // A file's name (a grid in the plane), or else a section (a list of points).
    let (grid, bathymetry) = if cfg.array(&bk).is_err() && cfg.has(&bk) {
        let name = cfg.string(&bk, None)?;
        let grid = super::grid::read(&cfg.folder_of(&bk).join(&name), &name, depth_m)?;
        // A grid flat at `depth_m` is the flat ocean itself, as a flat section is.
        (grid.depth.iter().any(|&d| d != depth_m).then_some(grid), None)
    } else {
        (None, read_bathymetry(cfg, &bk, depth_m)?)
    };
    Ok(Ocean {
        depth_m,
        profile,
        profiles,
        placed,
        bottom,
        bathymetry,
        grid,
    })
}

/// The water: `sound_speed` (the same at every range), or `[[profiles]]` entries, each a
/// `sound_speed` and either a `range_m` from the source (interpolated between them in range,
/// [`Profiles`], Bellhop's 'Q') or a point `x_m, y_m` in a run's plane (blended by inverse
/// distance, [`Placed`]), all entries alike. Giving both `sound_speed` and entries is refused.
fn read_water(cfg: &mut Config, table: &str, depth_m: f64) -> Result<Water, ConfigError> {
    let depth_key = format!("{table}.depth_m");
    let ss = format!("{table}.sound_speed");
    let pk = format!("{table}.profiles");
    let n = cfg.table_count(&pk)?;
    if n == 0 {
        return Ok((read_profile(cfg, &ss, &depth_key, depth_m)?, None, None));
    }
    if cfg.has(&ss) {
        let reason = "`sound_speed` and `[[profiles]]` both give the water: give it as one profile or as profiles at ranges, not both";
        return Err(cfg.error(&ss, ErrorKind::conflict(&ss, &pk, reason)));
    }
    let (mut range_m, mut points, mut profiles) = (Vec::new(), Vec::new(), Vec::new());
    // Placed in the plane where the first entry gives a point.
    let placed = cfg.has(&format!("{pk}.0.x_m")) || cfg.has(&format!("{pk}.0.y_m"));
    for i in 0..n {
        let sk = format!("{pk}.{i}.sound_speed");
        if placed {
            let at = |k: &str| format!("{pk}.{i}.{k}");
            let p = [
                cfg.f64(&at("x_m"), None, Range::closed(-1e7, 1e7))?,
                cfg.f64(&at("y_m"), None, Range::closed(-1e7, 1e7))?,
            ];
            if let Some(j) = points.iter().position(|q| *q == p) {
                let reason = format!("entry {j} is placed at ({}, {}) too", p[0], p[1]);
                return Err(cfg.error(
                    &at("x_m"),
                    ErrorKind::conflict(&at("x_m"), &format!("{pk}.{j}.x_m"), reason),
                ));
            }
            points.push(p);
            profiles.push(read_profile(cfg, &sk, &depth_key, depth_m)?);
            continue;
        }
        let rk = format!("{pk}.{i}.range_m");
        let r = cfg.f64(&rk, None, Range::closed(0.0, 1e7))?;
        if let Some(&previous) = range_m.last()
            && !(r > previous)
        {
            let allowed =
                format!("ranges increasing from one entry to the next (the one before: {previous})");
            return Err(cfg.error(&rk, ErrorKind::out_of_range(&rk, r.to_string(), allowed)));
        }
        range_m.push(r);
        profiles.push(read_profile(cfg, &sk, &depth_key, depth_m)?);
    }
    let first = profiles[0].clone();
    if profiles.iter().all(|p| *p == first) {
        return Ok((first, None, None));
    }
    if placed {
        // A run's water is the blend at each point; `shoal tl` takes a plane's.
        let placed = Placed::new(points, profiles);
        return Ok((placed.at(0.0, 0.0), None, Some(placed)));
    }
    Ok((first, Some(Profiles { range_m, profiles }), None))
}

/// The water as `read_water` gives it: the profile at the source (or at the plane's
/// origin), and the profiles at ranges or in the plane where it changes.
type Water = (Profile, Option<Profiles>, Option<Placed>);

/// One profile at `ss`: `[[depth, m/s], ...]`, `[[depth, °C, psu], ...]` (Mackenzie 1981) or
/// `"munk"`, from the surface to `depth_m`.
fn read_profile(cfg: &mut Config, ss: &str, depth_key: &str, depth_m: f64) -> Result<Profile, ConfigError> {
    // A list of rows, or else the name of a formula (a string that is not a list).
    let rows = cfg.array(ss).ok().flatten();
    Ok(if let Some(rows) = rows {
        let mut z = Vec::new();
        let mut c = Vec::new();
        for (i, row) in rows.iter().enumerate() {
            let at = format!("{ss}[{i}]");
            let nums: Option<Vec<f64>> = row.as_array().map(|a| {
                a.iter()
                    .filter_map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                    .collect()
            });
            let point = match nums.as_deref() {
                Some(&[d, s]) if row.as_array().is_some_and(|a| a.len() == 2) => (d, s),
                Some(&[d, t, s]) if row.as_array().is_some_and(|a| a.len() == 3) => {
                    if !(-2.0..=40.0).contains(&t) || !(0.0..=45.0).contains(&s) {
                        let allowed = "Mackenzie's range, −2–40 °C and 0–45 psu";
                        let kind = ErrorKind::out_of_range(at, format!("[{d}, {t}, {s}]"), allowed);
                        return Err(cfg.error(ss, kind));
                    }
                    (d, mackenzie(t, s, d))
                }
                _ => {
                    return Err(cfg.error(ss, ErrorKind::shape(&at, "[depth m, m/s] or [depth m, °C, psu]")));
                }
            };
            let previous = z.last().copied().unwrap_or(-1.0);
            // Written so that a NaN depth fails the comparisons and is refused.
            #[allow(clippy::nonminimal_bool)]
            let misplaced = !(point.0 > previous && point.0 <= depth_m);
            if misplaced || !(1300.0..=1800.0).contains(&point.1) {
                let value = format!("depth {} and speed {} m/s", point.0, point.1);
                let allowed =
                    format!("depths increasing from 0 to `depth_m` = {depth_m}, speeds 1300–1800 m/s");
                return Err(cfg.error(ss, ErrorKind::out_of_range(at, value, allowed)));
            }
            z.push(point.0);
            c.push(point.1);
        }
        if z.first() != Some(&0.0) || z.last() != Some(&depth_m) {
            let reason = format!("the profile must start at depth 0 and end at `depth_m` = {depth_m}");
            return Err(cfg.error(ss, ErrorKind::conflict(ss, depth_key, reason)));
        }
        // What the rays trace (Profile::simplified): nodes within Mackenzie's own standard
        // error of a line through their neighbours add layers, not water.
        Profile { z, c }.simplified(PROFILE_TOLERANCE_MPS)
    } else {
        cfg.one_of(ss, None, &["munk"])?;
        Profile::munk_simplified(depth_m, FORMULA_STEP_M, PROFILE_TOLERANCE_MPS)
    })
}

/// `bathymetry = [[range_m, depth_m], ...]`: the seabed along the path from the source,
/// linear between points (Bellhop's 'L'), flat beyond the last; ranges increasing from 0,
/// depths inside `depth_m` (the deepest point, where the profile ends). A seabed flat at
/// `depth_m` is the flat ocean itself.
fn read_bathymetry(cfg: &mut Config, key: &str, depth_m: f64) -> Result<Option<Bathymetry>, ConfigError> {
    if !cfg.has(key) {
        return Ok(None);
    }
    let points = cfg.points(key, 2, Range::closed(0.0, 1e7))?;
    for (i, w) in points.iter().enumerate() {
        let after = i.checked_sub(1).map(|j| points[j][0]);
        let misplaced = match after {
            None => w[0] != 0.0,
            Some(previous) => !(w[0] > previous),
        };
        if misplaced || !(w[1] > 0.0 && w[1] <= depth_m) {
            let allowed =
                format!("ranges increasing from 0, depths 0 < d ≤ `depth_m` = {depth_m} (the deepest point)");
            let kind =
                ErrorKind::out_of_range(format!("{key}[{i}]"), format!("[{}, {}]", w[0], w[1]), allowed);
            return Err(cfg.error(key, kind));
        }
    }
    if points.iter().all(|p| p[1] == depth_m) {
        return Ok(None);
    }
    Ok(Some(Bathymetry {
        r: points.iter().map(|p| p[0]).collect(),
        d: points.iter().map(|p| p[1]).collect(),
    }))
}
