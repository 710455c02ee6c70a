//! Bellhop's own files for a `shoal tl` request (issue 48): the Acoustics Toolbox's
//! environment file (`.env`), under a bathymetry its piecewise-linear `.bty` and in water that
//! changes with range its `.ssp` (Bellhop's 'Q'), describing
//! the same water as shoal traces — the same profile nodes (c-linear, `C`), a pressure-release
//! surface (`V`), attenuation in dB per wavelength (`W`) and Thorp's volume attenuation (`T`),
//! the same seabed, source, receivers and ranges, and the same fan (2001 geometric beams over
//! ±80°, widened as shoal widens it for a steep receiver: `Fan::covering`). `scripts/bellhop/compare.py` runs Bellhop on them.

use std::fmt::Write as _;

use super::Request;
use crate::acoustic::ocean::{Bottom, Ocean, Profile};

/// Bellhop's run types: TL summed coherently, incoherently or semi-coherently, and the arrivals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunType {
    Coherent,
    Incoherent,
    SemiCoherent,
    Arrivals,
}

impl RunType {
    /// The run-type letters (with `G`: geometric hat-shaped beams in Cartesian coordinates).
    fn letters(self) -> &'static str {
        match self {
            RunType::Coherent => "CG",
            RunType::Incoherent => "IG",
            RunType::SemiCoherent => "SG",
            RunType::Arrivals => "AG",
        }
    }
}

/// The `.env` text of `request` through `ocean` at `frequency_hz`, titled `title`.
pub fn env_text(title: &str, ocean: &Ocean, request: &Request, frequency_hz: f64, run: RunType) -> String {
    let depth = ocean.depth_m;
    let mut t = String::new();
    // Water that changes with range is read from the .ssp beside ('Q'), on the nodes here.
    let interpolation = if ocean.profiles.is_some() { 'Q' } else { 'C' };
    let _ = writeln!(
        t,
        "'{title}'\n{frequency_hz}\n1\n'{interpolation}VWT'\n0 0.0 {depth}"
    );
    for z in nodes(ocean) {
        let _ = writeln!(t, "{z} {} /", ocean.profile.speed(z));
    }
    // The seabed: `*` reads the bathymetry from the .bty file beside.
    let bty = if ocean.bathymetry.is_some() { "*" } else { "" };
    match ocean.bottom {
        Bottom::Fluid {
            sound_speed_mps,
            density_kg_m3,
            attenuation_db_per_wavelength,
        } => {
            let rho = density_kg_m3 / 1000.0; // g/cm³
            let _ = writeln!(
                t,
                "'A{bty}' 0.0\n{depth} {sound_speed_mps} 0.0 {rho} {attenuation_db_per_wavelength} /"
            );
        }
        Bottom::Rigid => {
            let _ = writeln!(t, "'R{bty}' 0.0");
        }
        Bottom::Vacuum => {
            let _ = writeln!(t, "'V{bty}' 0.0");
        }
    }
    let list = |v: &[f64], scale: f64| {
        v.iter()
            .map(|x| format!("{}", x * scale))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let (zr, r) = (&request.receiver_depths_m, &request.ranges_m);
    let r_max_km = r.last().copied().unwrap_or(0.0) / 1000.0;
    let _ = writeln!(
        t,
        "1\n{} /\n{}\n{} /",
        request.source_depth_m,
        zr.len(),
        list(zr, 1.0)
    );
    let _ = writeln!(t, "{}\n{} /", r.len(), list(r, 1e-3));
    let fan = request.fan(ocean);
    let _ = writeln!(
        t,
        "'{}'\n{}\n-{:.1} {:.1} /",
        run.letters(),
        fan.rays,
        fan.max_deg,
        fan.max_deg
    );
    // Bellhop's step: a five-hundredth of the depth (its default, a tenth, integrates travel
    // time too coarsely along curved rays to compare delays to 0.1 ms); the box a little
    // beyond the water and the last range.
    let _ = writeln!(t, "{} {} {}", depth / 500.0, depth * 1.05, r_max_km * 1.02);
    t
}

/// The depths of the profile's nodes, or of every profile's where the water changes with
/// range (each profile, linear between its own nodes, is linear between these too).
fn nodes(ocean: &Ocean) -> Vec<f64> {
    let Some(ps) = &ocean.profiles else {
        return ocean.profile.z.clone();
    };
    let mut z: Vec<f64> = ps.profiles.iter().flat_map(|p| p.z.iter().copied()).collect();
    z.sort_by(f64::total_cmp);
    z.dedup();
    z
}

/// The `.ssp` text of water that changes with range (Bellhop's 'Q': the number of profiles,
/// their ranges in km, then a row of speeds per node of the `.env`'s profile), with the
/// first profile's water from range 0 and the last's out to `beyond_m` where they do not
/// reach (shoal's water beyond its end profiles; Bellhop refuses a ray outside the .ssp).
pub fn ssp_text(ocean: &Ocean, beyond_m: f64) -> Option<String> {
    let ps = ocean.profiles.as_ref()?;
    let mut columns: Vec<(f64, &Profile)> = ps.range_m.iter().copied().zip(&ps.profiles).collect();
    if columns[0].0 > 0.0 {
        columns.insert(0, (0.0, columns[0].1));
    }
    let &(last_r, last) = columns.last()?;
    if last_r < beyond_m {
        columns.push((beyond_m, last));
    }
    let mut t = format!("{}\n", columns.len());
    let ranges: Vec<String> = columns.iter().map(|(r, _)| format!("{}", r / 1000.0)).collect();
    let _ = writeln!(t, "{}", ranges.join(" "));
    for z in nodes(ocean) {
        let row: Vec<String> = columns.iter().map(|(_, p)| format!("{}", p.speed(z))).collect();
        let _ = writeln!(t, "{}", row.join(" "));
    }
    Some(t)
}

/// The `.bty` text of the ocean's bathymetry ('L': linear between points, range in km),
/// extended flat to `beyond_m` if it ends before (Bellhop refuses a ray outside it).
pub fn bty_text(ocean: &Ocean, beyond_m: f64) -> Option<String> {
    let b = ocean.bathymetry.as_ref()?;
    let mut points: Vec<(f64, f64)> = b.r.iter().copied().zip(b.d.iter().copied()).collect();
    let &(last_r, last_d) = points.last()?;
    if last_r < beyond_m {
        points.push((beyond_m, last_d));
    }
    let mut t = format!("'L'\n{}\n", points.len());
    for (r, d) in points {
        let _ = writeln!(t, "{} {d}", r / 1000.0);
    }
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustic::ocean::{Bathymetry, Profile};

    #[test]
    fn an_environment_names_every_part_of_the_ocean_in_bellhops_order() {
        let ocean = Ocean {
            depth_m: 100.0,
            profile: Profile {
                z: vec![0.0, 100.0],
                c: vec![1500.0, 1500.0],
            },
            bottom: Bottom::Fluid {
                sound_speed_mps: 1600.0,
                density_kg_m3: 1600.0,
                attenuation_db_per_wavelength: 0.5,
            },
            bathymetry: Some(Bathymetry {
                r: vec![0.0, 2000.0],
                d: vec![100.0, 40.0],
            }),
            grid: None,
            profiles: None,
            placed: None,
        };
        let req = Request {
            source_depth_m: 20.0,
            receiver_depths_m: vec![10.0, 50.0],
            ranges_m: vec![500.0, 1000.0],
            frequency_hz: None,
            mode: super::super::Mode::Incoherent,
            max_ray_steps: 1.0,
            max_memory_gb: 1.0,
            plane: None,
        };
        let env = env_text("sand", &ocean, &req, 25_000.0, RunType::Incoherent);
        assert_eq!(
            env,
            "'sand'\n25000\n1\n'CVWT'\n0 0.0 100\n0 1500 /\n100 1500 /\n'A*' 0.0\n100 1600 0.0 1.6 0.5 /\n\
             1\n20 /\n2\n10 50 /\n2\n0.5 1 /\n'IG'\n2001\n-80.0 80.0 /\n0.2 105 1.02\n"
        );
        assert_eq!(bty_text(&ocean, 3000.0).unwrap(), "'L'\n3\n0 100\n2 40\n3 40\n");
        assert_eq!(bty_text(&ocean, 1000.0).unwrap(), "'L'\n2\n0 100\n2 40\n");
    }
}
