//! `shoal tl`'s tables: transmission loss and arrivals through a channel file's ocean, as
//! ocean acousticians look at them: `tl.csv`, `arrivals.csv`, and the numbers of the TL field
//! over range and depth and of TL against range for each receiver depth (the application
//! draws them: `plot::tl`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
}

/// Why `shoal tl` stopped: its input is refused (exit 2) or an output could not be written (1).
#[derive(Debug)]
pub enum TlError {
    Input(String),
    Output(String),
}

/// Rows of the TL field figure (depths from the surface to the seabed).
const FIELD_DEPTHS: usize = 60;

/// Reads `ocean` and `frequency_khz` from a channel file; only the `[ocean]` table is checked
/// for unknown keys (the rest of the file is the link layer's).
pub fn read_channel(path: &Path) -> Result<(Ocean, Option<f64>), ConfigError> {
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
pub fn parse_ranges(s: &str) -> Result<Vec<f64>, String> {
    let bad = || format!("--ranges {s}: expected START:STOP:N or a list such as 100,200,500 (0 < r ≤ 1e6 m)");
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
    /// The field's depths, m, from the surface down, and its incoherent TL, dB (capped at
    /// 160), one row per depth and one value per range.
    pub field_depths_m: Vec<f64>,
    pub field_db: Vec<Vec<f64>>,
}

/// Traces the request through the channel file's ocean.
pub fn compute(channel: &Path, req: &Request) -> Result<Tables, TlError> {
    let bad = TlError::Input;
    let (ocean, file_f) = read_channel(channel).map_err(|e| bad(e.to_string()))?;
    let f = req.frequency_hz.or(file_f).ok_or_else(|| {
        bad(format!(
            "{}: no `frequency_khz`: give --frequency-hz",
            channel.display()
        ))
    })?;
    let d = ocean.depth_m;
    if !(req.source_depth_m > 0.0 && req.source_depth_m < d) {
        return Err(bad(format!(
            "--source-depth {}: allowed 0 < z < {d} (the water depth)",
            req.source_depth_m
        )));
    }
    if let Some(z) = req.receiver_depths_m.iter().find(|z| !(**z >= 0.0 && **z <= d)) {
        return Err(bad(format!(
            "--receiver-depths: {z} is outside the water (0 ≤ z ≤ {d})"
        )));
    }
    let field: Vec<f64> = (0..FIELD_DEPTHS)
        .map(|j| d * (j as f64 + 0.5) / FIELD_DEPTHS as f64)
        .collect();
    let depths: Vec<f64> = req.receiver_depths_m.iter().chain(&field).copied().collect();
    let all = ocean::arrivals(
        &ocean,
        req.source_depth_m,
        &depths,
        &req.ranges_m,
        f,
        Fan::default(),
    );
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
            let tl = ocean::tl_incoherent(a);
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
            let row = &all[req.receiver_depths_m.len() + j];
            row.iter().map(|a| ocean::tl_incoherent(a).min(160.0)).collect()
        })
        .collect();
    Ok(Tables {
        frequency_hz: f,
        tl_csv,
        arrivals_csv: arr_csv,
        curves,
        field_depths_m: field,
        field_db,
    })
}

impl Tables {
    /// Writes `tl.csv` and `arrivals.csv` into `out`; returns the files written.
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>, TlError> {
        let io = |e: std::io::Error| TlError::Output(format!("{}: {e}", out.display()));
        std::fs::create_dir_all(out).map_err(io)?;
        write_atomic(out.join("tl.csv"), &self.tl_csv).map_err(io)?;
        write_atomic(out.join("arrivals.csv"), &self.arrivals_csv).map_err(io)?;
        Ok(vec![out.join("tl.csv"), out.join("arrivals.csv")])
    }
}
