//! `shoal tl`'s tables: transmission loss and arrivals through a channel file's ocean, as
//! ocean acousticians look at them: `tl.csv`, `arrivals.csv`, and the numbers of the TL field
//! over range and depth and of TL against range for each receiver depth (the application
//! draws them: `plot::tl`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub mod bellhop;
pub mod env;

use crate::acoustic::ocean::{self, Arrival, Fan, Ocean};
use crate::output::write_atomic;
use crate::scenario::{Config, ConfigError, Range, SourceFile};

/// What `shoal tl` computes.
pub struct Request {
    pub source_depth_m: f64,
    pub receiver_depths_m: Vec<f64>,
    pub ranges_m: Vec<f64>,
    /// The channel file's `frequency_khz` when not given.
    pub frequency_hz: Option<f64>,
    /// How the arrivals' pressures sum into TL (Bellhop's three run types).
    pub mode: Mode,
    /// The budget: the request is refused before tracing when its estimate
    /// ([`Request::estimate`]) needs more ray steps or memory than these.
    pub max_ray_steps: f64,
    pub max_memory_gb: f64,
    /// Under a grid bathymetry (or a section laid along x, as a run lays it): the point of the
    /// plane the source is at and the bearing traced (degrees from the x axis), `--from` and
    /// `--bearing`.
    pub plane: Option<([f64; 2], f64)>,
}

/// How `shoal tl` sums a point's arrivals into TL, as Bellhop's run types `C`, `I` and `S`:
/// coherently (their phases, [`ocean::tl_coherent`]), incoherently (their powers), or
/// semi-coherently (their powers, each weighted by the source's Lloyd-mirror pattern,
/// [`ocean::tl_semicoherent`]).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
)]
#[strum(serialize_all = "lowercase")]
pub enum Mode {
    Coherent,
    #[default]
    Incoherent,
    SemiCoherent,
}

impl Mode {
    /// TL of `arrivals` at `frequency_hz` from a source at `source_depth_m` (speed `cs` there).
    pub fn tl(self, arrivals: &[Arrival], frequency_hz: f64, source_depth_m: f64, cs: f64) -> f64 {
        match self {
            Mode::Coherent => ocean::tl_coherent(arrivals, frequency_hz),
            Mode::Incoherent => ocean::tl_incoherent(arrivals),
            Mode::SemiCoherent => ocean::tl_semicoherent(arrivals, frequency_hz, source_depth_m, cs),
        }
    }
}

/// `shoal tl`'s default budget: 1e10 estimated ray steps, 860 times the bundled Munk ocean's
/// to 60 km (1.2e7, traced in 0.1 s here for 3 depths × 60 ranges), and the memory a run may
/// take by default (`limits.max_memory_gb`).
pub const DEFAULT_MAX_RAY_STEPS: f64 = 1e10;
pub const DEFAULT_MAX_MEMORY_GB: f64 = crate::scenario::budget::DEFAULT_MAX_MEMORY_GB;

/// Bytes an arrival holds while traced, and its row of arrivals.csv (at most).
const ARRIVAL_BYTES: f64 = (std::mem::size_of::<Arrival>() + 160) as f64;
/// Bytes a row of tl.csv takes (at most).
const ROW_BYTES: f64 = 160.0;

/// Why `shoal tl` stopped: its input is refused (exit 2: [`TlError::is_input`]) or an output
/// could not be written (1).
#[derive(Debug, thiserror::Error)]
pub enum TlError {
    #[error("{0}")]
    Channel(#[from] ConfigError),
    #[error("{channel}: no `frequency_khz`: give --frequency-hz")]
    NoFrequency { channel: String },
    #[error("--source-depth {z}: allowed 0 < z < {depth} (the water depth at the source)")]
    SourceDepth { z: f64, depth: f64 },
    #[error(
        "--receiver-depths: {z} is outside the water (allowed 0 < z < {depth}: at the surface and the seabed the field is the boundary's, not the water's)"
    )]
    ReceiverDepth { z: f64, depth: f64 },
    #[error(
        "{needs}, more than the budget ({option} {budget:e}): trace fewer ranges or receiver depths, or raise {option}"
    )]
    OverBudget {
        needs: String,
        option: &'static str,
        budget: f64,
    },
    #[error("{path}: {message}")]
    Output { path: String, message: String },
    #[error(
        "{channel}: `shoal tl` traces one section from its source: under a grid bathymetry, or in profiles placed at x_m, y_m, give the source's point and the bearing traced, --from X,Y --bearing DEG"
    )]
    NoPlane { channel: String },
}

impl TlError {
    /// Whether the input was refused (rather than an output not written).
    pub fn is_input(&self) -> bool {
        !matches!(self, TlError::Output { .. })
    }
}

/// `--ranges` refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--ranges {0}: expected START:STOP:N or a list such as 100,200,500 (0 < r ≤ 1e6 m)")]
pub struct RangesError(pub String);

/// Rows of the TL field figure (depths from the surface to the seabed), and its columns at
/// most (evenly chosen among the request's ranges).
const FIELD_DEPTHS: usize = 60;
const FIELD_RANGES: usize = 400;

/// Reads `ocean` and `frequency_khz` from a channel file (or a Bellhop `.env`, [`env`]); only the `[ocean]` table is checked
/// for unknown keys (the rest of the file is the link layer's).
pub fn read_channel(path: &Path) -> Result<(Ocean, Option<f64>), ConfigError> {
    if path.extension().is_some_and(|e| e == "env") {
        return env::read(path).map(|(o, req)| (o, Some(req.frequency_hz)));
    }
    let mut cfg = Config::new(SourceFile::load(path)?, &[])?;
    let o = crate::scenario::ocean::read(&mut cfg, "ocean")?;
    let f = if cfg.has("frequency_khz") {
        Some(cfg.f64("frequency_khz", None, Range::positive(1e4))? * 1e3)
    } else {
        None
    };
    cfg.finish_table("ocean")?;
    Ok((o, f))
}

/// `START:STOP:N` (N values, linear, both ends included) or a comma-separated list, in
/// metres, each > 0 and at most 10⁶; sorted, at most 100,000.
pub fn parse_ranges(s: &str) -> Result<Vec<f64>, RangesError> {
    let bad = || RangesError(s.to_string());
    let mut v: Vec<f64> = if let [a, b, n] = s.split(':').collect::<Vec<_>>()[..] {
        let (a, b): (f64, f64) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim().parse().map_err(|_| bad())?,
        );
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if !(2..=100_000).contains(&n) || !(b > a) {
            return Err(bad());
        }
        (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
    } else {
        s.split(',')
            .map(|x| x.trim().parse::<f64>().map_err(|_| bad()))
            .collect::<Result<_, _>>()?
    };
    if v.is_empty() || v.len() > 100_000 || v.iter().any(|r| !(*r > 0.0 && *r <= 1e6)) {
        return Err(bad());
    }
    v.sort_by(f64::total_cmp);
    v.dedup();
    Ok(v)
}

/// What `shoal tl` computed.
#[derive(Debug, Clone)]
pub struct Tables {
    /// The frequency traced, Hz (the request's or the channel file's).
    pub frequency_hz: f64,
    pub tl_csv: String,
    pub arrivals_csv: String,
    /// For each receiver depth: (range m, TL dB) where TL is finite.
    pub curves: Vec<(f64, Vec<(f64, f64)>)>,
    /// The field's depths, m, from the surface down, its ranges, m, and its incoherent TL,
    /// dB (capped at 160; NaN in the seabed), one row per depth and one value per range.
    pub field_depths_m: Vec<f64>,
    pub field_ranges_m: Vec<f64>,
    pub field_db: Vec<Vec<f64>>,
}

/// The channel file's ocean and the frequency of the request, its depths checked: the
/// source above the seabed at its range, the receivers inside the water.
fn prepare(channel: &Path, req: &Request) -> Result<(Ocean, f64), TlError> {
    let (ocean, file_f) = read_channel(channel)?;
    // The vertical plane traced: from the point along the bearing, to a little beyond the
    // last range (as the .bty written for Bellhop reaches).
    let ocean = match req.plane {
        Some(([x, y], deg)) => {
            let last = req.ranges_m.last().copied().unwrap_or(0.0);
            ocean.plane(x, y, deg.to_radians(), 1.02 * last)
        }
        None if ocean.grid.is_some() || ocean.placed.is_some() => {
            return Err(TlError::NoPlane {
                channel: channel.display().to_string(),
            });
        }
        None => ocean,
    };
    let f = req.frequency_hz.or(file_f).ok_or_else(|| TlError::NoFrequency {
        channel: channel.display().to_string(),
    })?;
    let depth = ocean.depth_m;
    let z = req.source_depth_m;
    if !(z > 0.0 && z < ocean.seabed(0.0)) {
        return Err(TlError::SourceDepth {
            z,
            depth: ocean.seabed(0.0),
        });
    }
    if let Some(&z) = req.receiver_depths_m.iter().find(|z| !(**z > 0.0 && **z < depth)) {
        return Err(TlError::ReceiverDepth { z, depth });
    }
    Ok((ocean, f))
}

/// Writes Bellhop's files for the request into `dir` instead of tracing it: `NAME.env`
/// (TL in the request's mode) and `NAME-arrivals.env` (the arrivals), each with its `.bty` under a
/// bathymetry and its `.ssp` in water that changes with range, NAME being the channel file's stem ([`bellhop`]); returns the files written.
pub fn write_env(channel: &Path, req: &Request, dir: &Path) -> Result<Vec<PathBuf>, TlError> {
    let (ocean, f) = prepare(channel, req)?;
    let io = |e: std::io::Error| TlError::Output {
        path: dir.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    let name = channel
        .file_stem()
        .map_or_else(|| "shoal".into(), |s| s.to_string_lossy().into_owned());
    let beyond = 1.02 * req.ranges_m.last().copied().unwrap_or(0.0);
    let mut written = Vec::new();
    let tl_run = match req.mode {
        Mode::Coherent => bellhop::RunType::Coherent,
        Mode::Incoherent => bellhop::RunType::Incoherent,
        Mode::SemiCoherent => bellhop::RunType::SemiCoherent,
    };
    for (root, run) in [
        (name.clone(), tl_run),
        (format!("{name}-arrivals"), bellhop::RunType::Arrivals),
    ] {
        let env = dir.join(format!("{root}.env"));
        write_atomic(env.clone(), bellhop::env_text(&name, &ocean, req, f, run)).map_err(io)?;
        written.push(env);
        let beside = [
            ("bty", bellhop::bty_text(&ocean, beyond)),
            ("ssp", bellhop::ssp_text(&ocean, 1.05 * beyond)),
        ];
        for (ext, text) in beside {
            if let Some(text) = text {
                let path = dir.join(format!("{root}.{ext}"));
                write_atomic(path.clone(), text).map_err(io)?;
                written.push(path);
            }
        }
    }
    Ok(written)
}

/// Traces the request through the channel file's ocean.
pub fn compute(channel: &Path, req: &Request) -> Result<Tables, TlError> {
    let (ocean, f) = prepare(channel, req)?;
    let depth = ocean.depth_m;
    let cs = ocean.profile.speed(req.source_depth_m);
    let field: Vec<f64> = (0..FIELD_DEPTHS)
        .map(|j| depth * (j as f64 + 0.5) / FIELD_DEPTHS as f64)
        .collect();
    let n_r = req.ranges_m.len();
    let field_ranges: Vec<f64> = if n_r <= FIELD_RANGES {
        req.ranges_m.clone()
    } else {
        (0..FIELD_RANGES)
            .map(|i| req.ranges_m[i * (n_r - 1) / (FIELD_RANGES - 1)])
            .collect()
    };
    req.check_budget(&ocean, &field_ranges)?;
    // One trace of the fan for the receivers and the field where they share their ranges (at
    // most FIELD_RANGES of them), else a second one for the field's.
    let trace = |depths: &[f64], ranges: &[f64]| {
        ocean::arrivals(&ocean, req.source_depth_m, depths, ranges, f, req.fan(&ocean))
    };
    let (all, field_all) = if field_ranges.len() == n_r {
        let depths: Vec<f64> = req.receiver_depths_m.iter().chain(&field).copied().collect();
        let mut all = trace(&depths, &req.ranges_m);
        let field_all = all.split_off(req.receiver_depths_m.len());
        (all, field_all)
    } else {
        (
            trace(&req.receiver_depths_m, &req.ranges_m),
            trace(&field, &field_ranges),
        )
    };
    let (mut tl_csv, mut arr_csv) = (
        String::from(
            "source_depth_m,receiver_depth_m,range_m,tl_db,first_arrival_s,strongest_arrival_s,arrivals\n",
        ),
        String::from(
            "receiver_depth_m,range_m,delay_s,amplitude_db,phase_rad,launch_deg,arrival_deg,surface_bounces,bottom_bounces\n",
        ),
    );
    let num = crate::metrics::num;
    let mut curves = Vec::new();
    for (di, &zr) in req.receiver_depths_m.iter().enumerate() {
        let mut points = Vec::new();
        for (k, &r) in req.ranges_m.iter().enumerate() {
            let a: &[Arrival] = &all[di][k];
            let tl = req.mode.tl(a, f, req.source_depth_m, cs);
            let first = a.iter().map(|x| x.delay_s).fold(f64::NAN, f64::min);
            let strongest = a
                .iter()
                .max_by(|x, y| x.amplitude.total_cmp(&y.amplitude))
                .map_or(f64::NAN, |x| x.delay_s);
            let _ = writeln!(
                tl_csv,
                "{},{},{},{},{},{},{}",
                num(req.source_depth_m),
                num(zr),
                num(r),
                num(tl),
                num(first),
                num(strongest),
                a.len()
            );
            let mut sorted = a.to_vec();
            sorted.sort_by(|x, y| x.delay_s.total_cmp(&y.delay_s));
            for x in &sorted {
                let _ = writeln!(
                    arr_csv,
                    "{},{},{},{},{},{},{},{},{}",
                    num(zr),
                    num(r),
                    num(x.delay_s),
                    num(20.0 * x.amplitude.log10()),
                    num(x.phase_rad),
                    num(x.launch_deg),
                    num(x.arrival_deg),
                    x.surface_bounces,
                    x.bottom_bounces
                );
            }
            if tl.is_finite() {
                points.push((r, tl));
            }
        }
        curves.push((zr, points));
    }
    let field_db = (0..FIELD_DEPTHS)
        .map(|j| {
            // A cell in the seabed (under a bathymetry) has no value.
            (field_all[j].iter().zip(&field_ranges))
                .map(|(a, &r)| {
                    if field[j] < ocean.seabed(r) {
                        req.mode.tl(a, f, req.source_depth_m, cs).min(160.0)
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect();
    Ok(Tables {
        frequency_hz: f,
        tl_csv,
        arrivals_csv: arr_csv,
        curves,
        field_depths_m: field,
        field_ranges_m: field_ranges,
        field_db,
    })
}

impl Request {
    /// The fan traced: the default, widened where a receiver needs steeper rays
    /// ([`Fan::covering`]).
    pub fn fan(&self, ocean: &Ocean) -> Fan {
        Fan::covering(
            ocean,
            self.source_depth_m,
            &self.receiver_depths_m,
            &self.ranges_m,
        )
    }

    /// What tracing the request takes, before it is traced: ray steps (the receivers' trace,
    /// and the field's where it has ranges of its own, [`Fan::steps_bound`]) and bytes (every arrival kept with its row of
    /// arrivals.csv, [`Fan::arrivals_bound`], the field's while traced, and tl.csv).
    pub fn estimate(&self, ocean: &Ocean, field_ranges: &[f64]) -> (f64, f64) {
        let fan = self.fan(ocean);
        let last = |r: &[f64]| r.last().copied().unwrap_or(0.0);
        let mut steps = fan.steps_bound(ocean, last(&self.ranges_m), self.ranges_m.len());
        if field_ranges.len() != self.ranges_m.len() {
            steps += fan.steps_bound(ocean, last(field_ranges), field_ranges.len()); // traced apart
        }
        let arrivals = |r: &[f64]| r.iter().map(|&r| fan.arrivals_bound(ocean, r)).sum::<f64>();
        let points = (self.receiver_depths_m.len() * self.ranges_m.len()) as f64;
        let bytes = self.receiver_depths_m.len() as f64 * arrivals(&self.ranges_m) * ARRIVAL_BYTES
            + FIELD_DEPTHS as f64 * arrivals(field_ranges) * std::mem::size_of::<Arrival>() as f64
            + points * ROW_BYTES;
        (steps, bytes)
    }

    fn check_budget(&self, ocean: &Ocean, field_ranges: &[f64]) -> Result<(), TlError> {
        let (steps, bytes) = self.estimate(ocean, field_ranges);
        let what = format!(
            "{} receiver depths × {} ranges out to {} m in {} m of water",
            self.receiver_depths_m.len(),
            self.ranges_m.len(),
            self.ranges_m.last().copied().unwrap_or(0.0),
            ocean.depth_m
        );
        if !(steps <= self.max_ray_steps) {
            return Err(TlError::OverBudget {
                needs: format!("tracing would take about {steps:.2e} ray steps ({what})"),
                option: "--max-ray-steps",
                budget: self.max_ray_steps,
            });
        }
        let gb = bytes / 1e9;
        if !(gb <= self.max_memory_gb) {
            return Err(TlError::OverBudget {
                needs: format!("the arrivals would need about {gb:.1} GB of memory ({what})"),
                option: "--max-memory-gb",
                budget: self.max_memory_gb,
            });
        }
        Ok(())
    }
}

impl Tables {
    /// Writes `tl.csv` and `arrivals.csv` into `out`; returns the files written.
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>, TlError> {
        let io = |e: std::io::Error| TlError::Output {
            path: out.display().to_string(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(out).map_err(io)?;
        write_atomic(out.join("tl.csv"), &self.tl_csv).map_err(io)?;
        write_atomic(out.join("arrivals.csv"), &self.arrivals_csv).map_err(io)?;
        Ok(vec![out.join("tl.csv"), out.join("arrivals.csv")])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_depths_outside_the_water_are_refused_by_kind() {
        assert_eq!(parse_ranges("100:300:3").unwrap(), [100.0, 200.0, 300.0]);
        assert_eq!(parse_ranges("500, 100,100").unwrap(), [100.0, 500.0]);
        assert_eq!(parse_ranges("0:10:2"), Err(RangesError("0:10:2".into())));
        assert_eq!(parse_ranges("10:5:3"), Err(RangesError("10:5:3".into())));
        let channel = crate::repo().join("channel-models/ocean-summer.toml");
        let req = |source_depth_m, receiver_depths_m| Request {
            source_depth_m,
            receiver_depths_m,
            ranges_m: vec![100.0],
            frequency_hz: None,
            mode: Mode::Incoherent,
            max_ray_steps: DEFAULT_MAX_RAY_STEPS,
            max_memory_gb: DEFAULT_MAX_MEMORY_GB,
            plane: None,
        };
        let depth = read_channel(&channel).unwrap().0.depth_m;
        let e = compute(&channel, &req(depth, vec![10.0])).unwrap_err();
        assert!(
            matches!(e, TlError::SourceDepth { z, .. } if z == depth) && e.is_input(),
            "{e}"
        );
        let e = compute(&channel, &req(20.0, vec![depth + 1.0])).unwrap_err();
        assert!(matches!(e, TlError::ReceiverDepth { .. }), "{e}");
        let t = compute(&channel, &req(20.0, vec![10.0])).unwrap();
        assert_eq!(
            t.tl_csv.lines().count(),
            2,
            "a header and one receiver at one range"
        );
    }
}
