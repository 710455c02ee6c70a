//! What the link layer reads of the ocean: transmission loss, first-arrival delay and RMS
//! delay spread tabulated once per run over (source depth, receiver depth, horizontal range),
//! and read by interpolation. Built on both cores, and kept in a process-wide cache keyed by
//! everything it depends on, so the runs of a sweep share one table.
//!
//! The first arrival is the earliest arrival that carries at least 1 % of the power at that
//! point (20 dB below the total): a weaker path ahead of the main ones (a beam grazing a shadow
//! edge) would not be detected by a modem, so it sets neither the delay nor the range.

use std::sync::{Arc, Mutex};

use super::Ocean;
use super::rays::{self, Fan};
use crate::acoustic::Snr;
use crate::acoustic::propagation::thorp_db_per_km;

/// A tabulated ocean: `values[(s · n_z + r) · n_r + i]` for source depth `sources[s]`,
/// receiver depth `receivers[r]` (`n_z` of them) and range `ranges[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Source and receiver depths, increasing: the same evenly spaced nodes for a run's
    /// table over a flat seabed, one source over a sea floor that changes in the plane
    /// (`sectors.rs`).
    pub sources: Vec<f64>,
    pub receivers: Vec<f64>,
    /// Whether the sources, and the receivers, are evenly spaced from 0 (read by arithmetic).
    even: (bool, bool),
    pub ranges: Vec<f64>,
    /// Incoherent TL, dB (∞ where no ray arrives), first-arrival delay and RMS delay spread,
    /// s. The delay is kept as its excess over the straight slant path at [`C_REF`], which
    /// varies slowly where the delay itself does not (a path straight down at short range).
    pub tl_db: Vec<f32>,
    pub first_excess_s: Vec<f32>,
    pub spread_s: Vec<f32>,
    /// The water's sound speed, and Thorp absorption at the table's frequency (dB/m), for the
    /// paths steeper than the fan reaches (see [`Table::path`]).
    pub profile: super::Profile,
    pub absorption_db_per_m: f64,
}

/// Paths steeper than this (from the horizontal) are read as straight lines: the table's
/// nodes around them may lie beyond the fan's ±80°, where no ray arrives.
const STEEP_DEG: f64 = 75.0;

/// What a path from one depth to another over a horizontal range gets from the ocean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    pub tl_db: f64,
    pub first_s: f64,
    pub spread_s: f64,
}

/// Depths per table: the water from the surface down to the table's deepest depth is sampled
/// at `deepest / (DEPTHS − 1)`.
pub const DEPTHS: usize = 41;
/// Ranges per table, evenly spaced up to its reach bound.
pub const RANGES: usize = 500;
/// The table's fan: half the rays of [`Fan::default`] (the table's interpolation error,
/// checked in `tests`, includes what this costs), each traced until its bounces have taken
/// 60 dB from it: a path that weak adds nothing a link could hear next to the paths that
/// reach the same point (the same test measured no difference), and the steep rays that
/// die on the seabed stop costing anything (a 5 km × 200 m table builds in half the time).
pub(super) const TABLE_FAN: Fan = Fan {
    rays: 1001,
    max_deg: 80.0,
    max_bounce_loss_db: 60.0,
    // A run's links sum their arrivals' powers: no phase is read.
    caustics: false,
};
/// The sound speed the first-arrival delays are referred to, m/s (any constant would do).
pub const C_REF: f64 = 1500.0;

/// The straight slant path between two depths over a horizontal range, in seconds at C_REF.
fn slant_s(zs: f64, zr: f64, r: f64) -> f64 {
    (r * r + (zs - zr).powi(2)).sqrt() / C_REF
}

/// A first arrival carries at least this share of the power at its point (−20 dB).
const FIRST_SHARE: f64 = 0.01;

impl Table {
    /// Tabulates `ocean` at `frequency_hz` out to `max_range_m`, for sources and receivers
    /// from the surface down to `max_depth_m` (the rays go wherever the water takes them).
    pub fn build(ocean: &Ocean, frequency_hz: f64, max_range_m: f64, max_depth_m: f64) -> Table {
        let deepest = max_depth_m.min(ocean.depth_m);
        let depths: Vec<f64> = (0..DEPTHS)
            .map(|j| deepest * j as f64 / (DEPTHS - 1) as f64)
            .collect();
        Table::build_at(ocean, frequency_hz, &depths, &depths, &ranges_to(max_range_m))
    }

    /// Tabulates `ocean` for sources at `sources` and receivers at `receivers` (both
    /// increasing), at `ranges` (evenly spaced from one step: [`ranges_to`]), the sources
    /// traced on both cores.
    pub fn build_at(
        ocean: &Ocean,
        frequency_hz: f64,
        sources: &[f64],
        receivers: &[f64],
        ranges: &[f64],
    ) -> Table {
        // Sources at the surface and the seabed radiate nothing into a pressure-release
        // boundary: they are traced from just inside the water.
        let seabed = ocean.seabed(0.0);
        let inside = |z: f64| z.clamp(1e-3 * seabed, 0.999 * seabed);
        let ns = sources.len();
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(ns);
        let mut parts: Vec<Vec<(f32, f32, f32)>> = vec![Vec::new(); ns];
        // One source is traced on the calling thread, which keeps its buffers (see
        // `rays::arrivals_by_range`): a fresh thread would fault them in again.
        if ns == 1 {
            parts[0] = one_source(ocean, inside(sources[0]), receivers, ranges, frequency_hz);
        } else {
            std::thread::scope(|scope| {
                let chunks: Vec<_> = (0..threads)
                    .map(|t| {
                        scope.spawn(move || {
                            (t..ns)
                                .step_by(threads)
                                .map(|s| {
                                    (
                                        s,
                                        one_source(
                                            ocean,
                                            inside(sources[s]),
                                            receivers,
                                            ranges,
                                            frequency_hz,
                                        ),
                                    )
                                })
                                .collect::<Vec<_>>()
                        })
                    })
                    .collect();
                for c in chunks {
                    for (s, v) in c.join().expect("a table thread does not panic") {
                        parts[s] = v;
                    }
                }
            });
        }
        let all: Vec<(f32, f32, f32)> = parts.into_iter().flatten().collect();
        let (nz, nr) = (receivers.len(), ranges.len());
        let first_excess_s = all
            .iter()
            .enumerate()
            .map(|(j, v)| {
                let (s, d, i) = (j / (nz * nr), j / nr % nz, j % nr);
                (v.1 as f64 - slant_s(sources[s], receivers[d], ranges[i])) as f32
            })
            .collect();
        Table {
            profile: ocean.profile.clone(),
            absorption_db_per_m: thorp_db_per_km(frequency_hz / 1e3) / 1e3,
            tl_db: all.iter().map(|v| v.0).collect(),
            first_excess_s,
            spread_s: all.iter().map(|v| v.2).collect(),
            even: (evenly_from_zero(sources), evenly_from_zero(receivers)),
            sources: sources.to_vec(),
            receivers: receivers.to_vec(),
            ranges: ranges.to_vec(),
        }
    }

    /// The table's size in memory, bytes.
    pub fn bytes(&self) -> usize {
        self.tl_db.len() * 3 * std::mem::size_of::<f32>()
            + (self.sources.len() + self.receivers.len() + self.ranges.len()) * std::mem::size_of::<f64>()
    }

    /// The largest range to which any depth pair's TL stays below `max_tl_db`.
    pub fn reach_m(&self, max_tl_db: f64) -> f64 {
        let n_r = self.ranges.len();
        let mut reach: f64 = 0.0;
        for (i, tl) in self.tl_db.iter().enumerate() {
            if (*tl as f64) <= max_tl_db {
                reach = reach.max(self.ranges[i % n_r]);
            }
        }
        reach
    }

    /// The path from depth `zs` to depth `zr` over horizontal range `r`: bilinear in depth and
    /// linear in range (TL in log-range, exact for spherical and cylindrical spreading); a cell
    /// with a corner where no ray arrives takes its nearest corner. A path steeper than
    /// [`STEEP_DEG`], or steeper than 45° with no arrival in the table, is the straight one
    /// (spherical spreading, absorption, the travel time at the water's mean slowness between
    /// the two depths). `None` beyond the table.
    pub fn path(&self, zs: f64, zr: f64, r: f64) -> Option<Path> {
        let last = *self.ranges.last()?;
        if !(r <= last) {
            return None;
        }
        // Steeper than θ from the horizontal: |Δz| > r tan θ (no arctangent per lookup).
        let dz = (zs - zr).abs();
        if dz > r * STEEP_DEG.to_radians().tan() {
            return Some(self.straight(zs, zr, r));
        }
        self.interpolated(zs, zr, r)
            .or_else(|| (dz > r).then(|| self.straight(zs, zr, r)))
    }

    /// The straight path between two depths: what the water gives a steep link.
    fn straight(&self, zs: f64, zr: f64, r: f64) -> Path {
        let slant = (r * r + (zs - zr).powi(2)).sqrt();
        // ∫ dz / c between the depths by the midpoint rule, per metre of depth.
        let slowness = (0..8)
            .map(|i| 1.0 / self.profile.speed(zs + (zr - zs) * (i as f64 + 0.5) / 8.0))
            .sum::<f64>()
            / 8.0;
        Path {
            tl_db: 20.0 * slant.max(1.0).log10() + self.absorption_db_per_m * slant,
            first_s: slant * slowness,
            spread_s: 0.0,
        }
    }

    fn interpolated(&self, zs: f64, zr: f64, r: f64) -> Option<Path> {
        let n_r = self.ranges.len();
        // The ranges are step, 2·step, …: the first is the step.
        let (step, first) = (self.ranges[0], self.ranges[0]);
        let (ri, wr, log_w) = if r <= first {
            // Below the first range: spherical spreading from it back to 1 m.
            (0, 0.0, None)
        } else {
            let x = (r - first) / step;
            let i = (x.floor() as usize).min(n_r - 2);
            let (a, b) = (self.ranges[i], self.ranges[i + 1]);
            (i, x - i as f64, Some((r / a).ln() / (b / a).ln()))
        };
        let ((si, si1, ws), (di, di1, wd)) = (
            cell(&self.sources, self.even.0, zs),
            cell(&self.receivers, self.even.1, zr),
        );
        let at = |s: usize, d: usize, i: usize| (s * self.receivers.len() + d) * n_r + i;
        let corners = [
            (si, di, (1.0 - ws) * (1.0 - wd)),
            (si1, di, ws * (1.0 - wd)),
            (si, di1, (1.0 - ws) * wd),
            (si1, di1, ws * wd),
        ];
        let mut out = Path {
            tl_db: 0.0,
            first_s: 0.0,
            spread_s: 0.0,
        };
        let ri1 = (ri + 1).min(n_r - 1);
        let finite = corners
            .iter()
            .all(|&(s, d, _)| self.tl_db[at(s, d, ri)].is_finite() && self.tl_db[at(s, d, ri1)].is_finite());
        if !finite {
            let &(s, d, _) = corners
                .iter()
                .max_by(|a, b| a.2.total_cmp(&b.2))
                .expect("four corners");
            let i = if wr < 0.5 { ri } else { ri1 };
            let j = at(s, d, i);
            return self.tl_db[j].is_finite().then(|| Path {
                tl_db: self.tl_db[j] as f64,
                first_s: slant_s(zs, zr, r) + self.first_excess_s[j] as f64,
                spread_s: self.spread_s[j] as f64,
            });
        }
        for (s, d, w) in corners {
            let (a, b) = (at(s, d, ri), at(s, d, ri1));
            let tl = match log_w {
                Some(lw) => self.tl_db[a] as f64 + lw * (self.tl_db[b] - self.tl_db[a]) as f64,
                None => self.tl_db[a] as f64 - 20.0 * (first / r.max(1.0)).log10(),
            };
            // Below the first range the excess delay stays as there, and the spread shrinks
            // with the range.
            let lerp = |v: &[f32], below: f64| match log_w {
                Some(_) => v[a] as f64 + wr * (v[b] - v[a]) as f64,
                None => v[a] as f64 * below,
            };
            out.tl_db += w * tl;
            out.first_s += w * lerp(&self.first_excess_s, 1.0);
            out.spread_s += w * lerp(&self.spread_s, r / first);
        }
        out.first_s += slant_s(zs, zr, r);
        Some(out)
    }
}

/// Whether `nodes` are `last · j / (n − 1)` for j = 0 … n − 1 (to rounding), as
/// [`Table::build`] makes them.
fn evenly_from_zero(nodes: &[f64]) -> bool {
    let n = nodes.len();
    let last = nodes[n - 1];
    n > 1 && (0..n).all(|j| (nodes[j] - last * j as f64 / (n - 1) as f64).abs() <= 1e-9 * last)
}

/// The nodes around depth `z` (clamped to the first and last) and the weight of the upper
/// one: arithmetic where the nodes are evenly spaced from 0 (`even`: a run's table), by
/// bisection otherwise.
fn cell(nodes: &[f64], even: bool, z: f64) -> (usize, usize, f64) {
    let n = nodes.len();
    if n == 1 {
        return (0, 0, 0.0);
    }
    if even {
        let x = (z / nodes[n - 1] * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 2);
        return (i, i + 1, x - i as f64);
    }
    let i = nodes.partition_point(|&v| v <= z).clamp(1, n - 1) - 1;
    let w = ((z - nodes[i]) / (nodes[i + 1] - nodes[i])).clamp(0.0, 1.0);
    (i, i + 1, w)
}

/// `RANGES` ranges evenly spaced up to `max_range_m`, from one step.
pub fn ranges_to(max_range_m: f64) -> Vec<f64> {
    let step = max_range_m / RANGES as f64;
    (1..=RANGES).map(|i| i as f64 * step).collect()
}

/// One source depth's row of the table: for each receiver depth and range, (TL, first
/// arrival, RMS spread).
fn one_source(ocean: &Ocean, zs: f64, depths: &[f64], ranges: &[f64], f: f64) -> Vec<(f32, f32, f32)> {
    let (nd, nr) = (depths.len(), ranges.len());
    let mut out = vec![(f32::INFINITY, f32::NAN, f32::NAN); nd * nr];
    rays::arrivals_by_range(ocean, zs, depths, ranges, f, TABLE_FAN, |k, at| {
        for (di, arrivals) in at.iter().enumerate() {
            let power = |a: &rays::Arrival| a.amplitude * a.amplitude;
            let total: f64 = arrivals.iter().map(power).sum();
            if total <= 0.0 {
                continue;
            }
            let first = arrivals
                .iter()
                .filter(|a| power(a) >= FIRST_SHARE * total)
                .map(|a| a.delay_s)
                .fold(f64::INFINITY, f64::min);
            let mean = arrivals.iter().map(|a| power(a) * a.delay_s).sum::<f64>() / total;
            let var = arrivals
                .iter()
                .map(|a| power(a) * (a.delay_s - mean).powi(2))
                .sum::<f64>()
                / total;
            out[di * nr + k] = ((-10.0 * total.log10()) as f32, first as f32, var.sqrt() as f32);
        }
    });
    out
}

/// How far a run's table reaches (see [`for_channel`]).
pub fn range_bound(snr: &Snr, range_m: Option<f64>) -> f64 {
    Snr {
        spreading_k: 1.0,
        lossless: false,
        ..*snr
    }
    .cull_range_m()
    .min(2e5)
    .min(range_m.unwrap_or(f64::INFINITY))
}

/// An upper-bound-minded count of the ray steps building a table out to `max_range_m` takes
/// ([`Fan::steps_bound`] for each source depth), for a run's budget.
pub fn build_steps(ocean: &Ocean, max_range_m: f64) -> f64 {
    DEPTHS as f64 * TABLE_FAN.steps_bound(ocean, max_range_m, RANGES)
}

/// The step the deepest depth of a run's table is rounded up to.
pub(super) const DEPTH_STEP_M: f64 = 50.0;

type Key = (String, u64, u64, u64);

/// Tables built in this process, by ocean, frequency and range bound.
static CACHE: Mutex<Vec<(Key, Arc<Table>)>> = Mutex::new(Vec::new());

/// The table of [`Table::build`], built once per process.
pub fn cached(ocean: &Ocean, frequency_hz: f64, max_range_m: f64, max_depth_m: f64) -> Arc<Table> {
    let key = (
        serde_json::to_string(ocean).expect("an ocean serializes"),
        frequency_hz.to_bits(),
        max_range_m.to_bits(),
        max_depth_m.to_bits(),
    );
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, t)) = cache.iter().find(|(k, _)| *k == key) {
        return t.clone();
    }
    let t = Arc::new(Table::build(ocean, frequency_hz, max_range_m, max_depth_m));
    if cache.len() >= 8 {
        cache.remove(0);
    }
    cache.push((key, t.clone()));
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustic::ocean::{Bottom, Profile, summer};

    /// The table read between its nodes against the arrivals computed at the point itself:
    /// 300 points off every node of the bundled summer profile, at 25 kHz out to 3 km. What
    /// interpolation adds (the same fan at the point): median ≤ 0.1 dB, 90th percentile
    /// ≤ 0.5 dB; with the table's fan's own error (the default fan at the point) the 90th
    /// percentile stays ≤ 0.75 dB. The largest differences (a few dB) sit at caustics and
    /// shadow edges, where TL changes by that much within a few metres of depth.
    #[test]
    fn interpolation_stays_close_to_the_point_itself() {
        let ocean = summer();
        let t = Table::build(&ocean, 25_000.0, 3_000.0, 200.0);
        let (mut same, mut default) = (Vec::new(), Vec::new());
        for i in 0..300 {
            // Depths and ranges that fall between the table's nodes.
            let zs = 7.3 + (i % 6) as f64 * 31.7;
            let zr = 12.9 + (i % 5) as f64 * 37.1;
            let r = 41.0 + i as f64 * 9.87;
            let Some(p) = t.path(zs, zr, r) else { continue };
            for (fan, diff) in [(TABLE_FAN, &mut same), (Fan::default(), &mut default)] {
                let point =
                    rays::tl_incoherent(&rays::arrivals(&ocean, zs, &[zr], &[r], 25_000.0, fan)[0][0]);
                if point.is_finite() && p.tl_db.is_finite() {
                    diff.push((p.tl_db - point).abs());
                }
            }
        }
        let quantiles = |d: &mut Vec<f64>| {
            d.sort_by(f64::total_cmp);
            (d[d.len() / 2], d[d.len() * 9 / 10])
        };
        let ((median, p90), (_, p90_default)) = (quantiles(&mut same), quantiles(&mut default));
        assert!(same.len() >= 290, "{} points", same.len());
        assert!(
            median <= 0.1 && p90 <= 0.5 && p90_default <= 0.75,
            "median {median:.2} dB, 90th percentile {p90:.2} dB ({p90_default:.2} dB with the default fan)"
        );
    }

    /// In isovelocity water at the reference speed the first arrival is the straight path:
    /// read between nodes, at short range between very different depths (steeper than the
    /// fan), and below the first range, the table gives its travel time to within a
    /// microsecond.
    #[test]
    fn first_arrivals_in_isovelocity_water_are_straight_paths() {
        let ocean = Ocean {
            depth_m: 100.0,
            profile: Profile {
                z: vec![0.0, 100.0],
                c: vec![C_REF, C_REF],
            },
            bottom: Bottom::Rigid,
            bathymetry: None,
            grid: None,
            profiles: None,
            placed: None,
        };
        let t = Table::build(&ocean, 25_000.0, 3_000.0, 100.0);
        for (zs, zr, r) in [
            (20.0, 70.0, 3.0),
            (21.3, 68.9, 0.5),
            (33.0, 47.0, 41.7),
            (12.0, 88.0, 1234.5),
        ] {
            let p = t.path(zs, zr, r).unwrap();
            let want = slant_s(zs, zr, r);
            assert!(
                (p.first_s - want).abs() < 1e-6,
                "{zs} → {zr} over {r} m: {} s against {want} s",
                p.first_s
            );
        }
    }

    #[test]
    fn spherical_spreading_below_the_first_range() {
        let t = Table::build(&summer(), 25_000.0, 3_000.0, 200.0);
        let (a, b) = (
            t.path(100.0, 100.0, t.ranges[0]).unwrap(),
            t.path(100.0, 100.0, 1.0).unwrap(),
        );
        assert!((a.tl_db - b.tl_db - 20.0 * t.ranges[0].log10()).abs() < 1e-9);
        assert!(t.path(100.0, 100.0, 3_001.0).is_none());
    }
}
