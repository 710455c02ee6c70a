//! Ray tracing in a depth-dependent ocean (Jensen, Kuperman, Porter & Schmidt, *Computational
//! Ocean Acoustics*, 2nd ed., ch. 3) and the arrivals it gives between a source and a
//! receiver.
//!
//! In a layer where c is linear in depth (gradient g), a ray keeps Snell's invariant
//! ξ = cos θ / c and its grazing angle θ (positive downwards) turns at the constant rate
//! dθ/ds = −ξ g: it is an arc of a circle, traced here exactly from layer boundary to layer
//! boundary, turning point or bounce, never by small steps. The surface reflects with −1, the
//! seabed with its plane-wave coefficient ([`Bottom::reflection`]). Water that changes with
//! range is crossed in steps of range, each a depth-dependent ocean
//! ([`Profiles::steps`](super::profile::Profiles::steps)).
//!
//! Arrivals at a receiver come from a fan of rays: two neighbouring rays that reach the
//! receiver's range with the same bounces on either side of its depth bracket an eigenray.
//! Its delay, angles and bounces are interpolated between them, and its amplitude is that of
//! the ray tube they bound (Jensen et al. Eq. 3.57, written for the depth spread at a fixed
//! range): |p / p₁ₘ|² = (c_r / c_s) · cos θ₀ / (r · |∂z/∂θ₀| · cos θ_r), times the bounces'
//! |R|² and Thorp absorption along the path. At a caustic ∂z/∂θ₀ → 0 and ray theory fails; the
//! spread is floored at (λ² r)^(1/3), the width of an Airy caustic's main lobe, so the
//! amplitude stays finite there.

use std::f64::consts::{PI, TAU};

use nalgebra::Complex;

use super::Ocean;
pub use super::eigenrays::Arrival;
use super::eigenrays::{Receivers, Sample, Tube, across_a_bounce, eigenray};
use super::profile::{Profile, Steps};
use crate::acoustic::propagation::thorp_db_per_km;

/// How many rays, over which angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fan {
    pub rays: usize,
    /// Launch angles from −`max_deg` to +`max_deg` (grazing, from the horizontal).
    pub max_deg: f64,
    /// A ray stops once its bounces have taken more than this from it (dB of power, 20 log10
    /// of the product of |R|); ∞ traces every ray to the last range.
    pub max_bounce_loss_db: f64,
    /// Whether the arrivals' phases count every caustic their paths passed (coherent TL;
    /// a few per cent of a table's time) or only their parity.
    pub caustics: bool,
}

impl Default for Fan {
    /// 2001 rays over ±80°: doubling the fan moves TL by less than 0.2 dB (median over three
    /// receiver depths and 25 ranges in the shallow-sand ocean at 10 kHz,
    /// `tests::the_default_fan_has_converged`). A ray stops once its bounces have left it
    /// less than 0.005 of its amplitude (46 dB), as Bellhop stops a ray: what it would still
    /// carry is 46 dB below an unreflected path's, and in a shadow zone it would give a TL of
    /// hundreds of dB where Bellhop's gives none.
    fn default() -> Fan {
        Fan {
            rays: 2001,
            max_deg: 80.0,
            max_bounce_loss_db: -20.0 * 0.005f64.log10(),
            caustics: true,
        }
    }
}

/// The steepest fan [`Fan::covering`] launches, degrees from the horizontal: a ray closer to
/// the vertical advances less than 2 cm in range per metre of depth.
const STEEPEST_DEG: f64 = 89.0;

impl Fan {
    /// The default fan, widened where a receiver needs steeper rays (issue 48: a near-vertical
    /// link got no arrival, or lost its reflected path): its edge a degree beyond the steepest
    /// path with at most one bounce (direct, off the surface, off the seabed under the source)
    /// from `zs` to any receiver at the shortest of `ranges`, at most [`STEEPEST_DEG`], with
    /// the default's spacing between rays. Where no path is steeper than 79° it is the default.
    pub fn covering(ocean: &Ocean, zs: f64, receiver_depths: &[f64], ranges: &[f64]) -> Fan {
        let fan = Fan::default();
        let (Some(&r), Some(seabed)) = (ranges.first(), Some(ocean.seabed(0.0))) else {
            return fan;
        };
        let steepest = receiver_depths
            .iter()
            .flat_map(|&zr| [(zr - zs).abs(), zs + zr, 2.0 * seabed - zs - zr])
            .map(|dz| dz.atan2(r).to_degrees())
            .fold(0.0, f64::max);
        if steepest + 1.0 <= fan.max_deg {
            return fan;
        }
        let max_deg = (steepest + 1.0).min(STEEPEST_DEG);
        let step = 2.0 * fan.max_deg / (fan.rays - 1) as f64;
        Fan {
            rays: (2.0 * max_deg / step).round() as usize + 1,
            max_deg,
            ..fan
        }
    }

    /// An upper-bound-minded count of the steps tracing this fan to `max_range_m` takes in
    /// `ocean`, crossing `ranges` receiver ranges: the steepest ray crosses the water column
    /// every depth / tan(`max_deg`) metres of range, one step per layer of the profile, and
    /// takes one more step at each range and at each step of water that changes with range
    /// (a bounce that ends a ray early is not counted).
    pub fn steps_bound(&self, ocean: &Ocean, max_range_m: f64, ranges: usize) -> f64 {
        let (nodes, walls) = match &ocean.profiles {
            Some(p) => (
                p.profiles.iter().map(|p| p.z.len()).max().unwrap_or(2),
                p.steps(max_range_m).walls.len(),
            ),
            None => (ocean.profile.z.len(), 0),
        };
        let layers = nodes.saturating_sub(1).max(1) as f64;
        self.rays as f64 * (self.crossings(ocean, max_range_m) * layers + (ranges + walls) as f64)
    }

    /// An upper-bound-minded count of the arrivals at one point `range_m` away: two images
    /// of the source (one down, one up) per crossing of the water column within the fan
    /// (297 measured against 568 in the shallow-sand ocean at 5 km).
    pub fn arrivals_bound(&self, ocean: &Ocean, range_m: f64) -> f64 {
        2.0 * self.crossings(ocean, range_m)
    }

    /// How often the steepest ray crosses the water column out to `range_m`, plus one.
    fn crossings(&self, ocean: &Ocean, range_m: f64) -> f64 {
        range_m * self.max_deg.to_radians().tan() / ocean.shallowest() + 1.0
    }
}

/// An angle brought back into [−π, π) after adding one in [−π, π].
fn wrap(x: f64) -> f64 {
    if x >= PI {
        x - TAU
    } else if x < -PI {
        x + TAU
    } else {
        x
    }
}

/// (θb − θa) folded into s·sin(mid)·sinc and s·cos(mid)·sinc: sin(x)/x, 1 at 0.
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
}

/// ∫ ds / c along an arc from θa to θb of a layer with gradient g, over arc length s:
/// (atanh sin θa − atanh sin θb) / g, written with ξ s / (θa − θb) = 1 / g so that it holds
/// as g → 0, where it is s / c at the middle; `gd_a` is atanh sin θa.
fn arc_delay(theta_a: f64, gd_a: f64, theta_b: f64, sin_b: f64, s: f64, xi: f64) -> f64 {
    let d = theta_a - theta_b;
    if d.abs() < 1e-7 {
        xi * s / (0.5 * (theta_a + theta_b)).cos()
    } else {
        xi * s * (gd_a - sin_b.atanh()) / d
    }
}

/// Traces one ray launched at grazing angle `theta0` from depth `zs` and hands `emit` where it
/// crosses each of the increasing `ranges`, in order; returns how many it reached. In water
/// that changes with range (`water`) each arc also ends at its step's end, where the ray
/// enters the next step's profile keeping sin θ / c (a ray that would turn back stops).
///
/// Under a bathymetry each arc is cut where it meets the seabed ([`Bathymetry::first_hit`](super::Bathymetry::first_hit)) and reflected
/// about the seabed's local slope α there: the grazing angle for the reflection coefficient is
/// θ − α and the ray leaves at 2α − θ (Snell's invariant ξ is the new angle's). A ray that an
/// upslope turns back towards the source (|2α − θ| ≥ 90°) stops, as its path back is no
/// longer outward.
fn trace(
    ocean: &Ocean,
    water: Option<&Steps>,
    zs: f64,
    theta0: f64,
    ranges: &[f64],
    min_refl: f64,
    mut emit: impl FnMut(usize, Sample),
) -> usize {
    let (walls, profiles): (&[f64], &[Profile]) = match water {
        Some(w) => (&w.walls, &w.profiles),
        None => (&[], std::slice::from_ref(&ocean.profile)),
    };
    let mut step = 0;
    let mut p = &profiles[0];
    let mut wall = walls.first().copied().unwrap_or(f64::INFINITY);
    let depth = ocean.depth_m;
    let mut xi = theta0.cos() / p.speed(zs);
    let (mut r, mut z, mut theta) = (0.0f64, zs, theta0);
    let (mut delay, mut path) = (0.0f64, 0.0f64);
    let (mut surface, mut bottom) = (0u32, 0u32);
    let (mut refl_abs, mut refl_arg) = (1.0f64, 0.0f64);
    let mut reached = 0usize;
    let mut layer = p.layer(zs);
    let r_max = ranges.last().copied().unwrap_or(0.0);
    // A ray that can neither advance nor turn would loop: bounded by a generous count.
    let mut steps = 0usize;
    while r <= r_max && reached < ranges.len() && steps < 10_000_000 {
        steps += 1;
        if r >= wall {
            // Into the next step of range-dependent water, across a vertical interface:
            // the vertical slowness sin θ / c carries over (Snell's law).
            step += 1;
            let next = &profiles[step];
            let sin_next = theta.sin() * next.speed(z) / p.speed(z);
            if sin_next.abs() >= 1.0 {
                break; // turned back towards the source
            }
            theta = sin_next.asin();
            xi = theta.cos() / next.speed(z);
            (p, layer, wall) = (
                next,
                next.layer(z),
                walls.get(step).copied().unwrap_or(f64::INFINITY),
            );
        }
        if theta == 0.0 && p.is_minimum(layer, z) {
            // Horizontal on a sound-speed minimum at a node (a channel's axis): the ray stays
            // on it, as one launched a millimetre off it stays within a millimetre (bending
            // towards the slower water from either side, it would flip between the layers).
            let c = p.c[layer];
            for (k, &range) in ranges.iter().enumerate().skip(reached) {
                if range > wall {
                    break;
                }
                let dr = range - r;
                emit(
                    k,
                    Sample {
                        z,
                        theta: 0.0,
                        sin: 0.0,
                        cos: xi * c,
                        c,
                        delay_s: delay + dr / c,
                        path_m: path + dr,
                        surface,
                        bottom,
                        refl_abs,
                        refl_arg,
                    },
                );
                reached = k + 1;
            }
            if wall.is_infinite() {
                return ranges.len();
            }
            // On to the next step of the water, where the axis may lie elsewhere.
            (delay, path, r) = (delay + (wall - r) / c, path + wall - r, wall);
            continue;
        }
        if theta == 0.0 {
            // Horizontal at a layer boundary: it bends towards the slower water.
            let (_, g) = p.at_in(layer, z);
            theta = if g > 0.0 { -1e-12 } else { 1e-12 };
        }
        let down = theta > 0.0;
        let (_, g) = p.at_in(layer, z);
        // The depth this arc is headed for, and the angle it would have there.
        let target = if down { p.z[layer + 1] } else { p.z[layer] };
        let c_target = p.at_in(layer, target).0;
        let cos_target = xi * c_target;
        let (mut z_end, mut theta_end, mut turned) = if cos_target <= 1.0 {
            let t = cos_target.acos();
            (target, if down { t } else { -t }, false)
        } else {
            // It turns inside the layer, where ξ c = 1.
            (p.z[layer] + (1.0 / xi - p.c[layer]) / g, 0.0, true)
        };
        let d = theta - theta_end;
        let mid = 0.5 * (theta + theta_end);
        let mut s = if turned && g != 0.0 {
            d / (xi * g)
        } else {
            (z_end - z) / (mid.sin() * sinc(0.5 * d))
        };
        let mut r_end = r + s * mid.cos() * sinc(0.5 * d);
        // The point of this arc `dr` further on: sin θ, θ, arc length and depth there.
        let (sin_a, c_a) = (theta.sin(), p.c[layer] + g * (z - p.z[layer]));
        let point = |dr: f64| {
            let sin_th = if g == 0.0 {
                sin_a
            } else {
                (sin_a - xi * g * dr).clamp(-1.0, 1.0)
            };
            let th = if g == 0.0 { theta } else { sin_th.asin() };
            let m = 0.5 * (theta + th);
            let chord = sinc(0.5 * (theta - th));
            let (m_sin, m_cos) = m.sin_cos();
            let ss = dr / (m_cos * chord);
            (sin_th, th, ss, z + ss * m_sin * chord)
        };
        // In range-dependent water the arc ends at the end of its step.
        let mut crossing = r_end > wall;
        if crossing {
            let (_, th, ss, zz) = point(wall - r);
            (r_end, z_end, theta_end, s, turned) = (wall, zz, th, ss, false);
        }
        // Under a bathymetry, the arc ends where it meets the seabed, if it does; an arc down
        // to the deepest point (the profile's end) meets it there.
        let slope = ocean.bathymetry.as_ref().and_then(|b| {
            // Where the arc's slope dz/dr = tan θ equals m (sin θ = m / √(1 + m²)).
            let level = |m: f64| (g != 0.0).then(|| (sin_a - m / m.hypot(1.0)) / (xi * g));
            match b.first_hit(r, r_end, |dr| point(dr).3, level) {
                Some((hit, m)) => {
                    let (_, th, ss, zz) = point(hit - r);
                    (r_end, z_end, theta_end, s, turned, crossing) = (hit, zz, th, ss, false, false);
                    Some(m)
                }
                None => (down && !turned && !crossing && layer + 2 == p.z.len())
                    .then(|| b.in_segment(b.segment(r_end), r_end).1),
            }
        });
        // Receiver ranges inside this arc.
        let gd_a = sin_a.atanh();
        while reached < ranges.len() && ranges[reached] <= r_end {
            let dr = ranges[reached] - r;
            let (sin_th, th, ss, zz) = point(dr);
            let c = if g == 0.0 { c_a } else { c_a + g * (zz - z) };
            emit(
                reached,
                Sample {
                    z: zz,
                    theta: th,
                    sin: sin_th,
                    cos: xi * c,
                    c,
                    delay_s: delay + arc_delay(theta, gd_a, th, sin_th, ss, xi),
                    path_m: path + ss,
                    surface,
                    bottom,
                    refl_abs,
                    refl_arg,
                },
            );
            reached += 1;
        }
        delay += arc_delay(theta, gd_a, theta_end, theta_end.sin(), s, xi);
        path += s;
        r = r_end;
        z = z_end;
        theta = theta_end;
        if let Some(m) = slope {
            bottom += 1;
            let alpha = m.atan();
            let c = p.at_in(layer, z).0;
            let rc = ocean.bottom.reflection((theta - alpha).abs(), c);
            refl_abs *= rc.norm();
            refl_arg = wrap(refl_arg + rc.arg());
            theta = 2.0 * alpha - theta;
            if refl_abs < min_refl || theta.abs() >= 0.5 * PI - 1e-9 {
                break;
            }
            xi = theta.cos() / c;
            // Just above the seabed, in the layer that holds it.
            let seabed = ocean.seabed(r);
            z = z.min(seabed - 1e-9 * (1.0 + seabed));
            layer = p.layer(z).min(p.z.len() - 2);
            continue;
        }
        if crossing {
            continue;
        }
        if turned {
            theta = if down { -1e-12 } else { 1e-12 };
            continue;
        }
        if down {
            if layer + 2 < p.z.len() {
                layer += 1;
            } else {
                z = depth;
                bottom += 1;
                let r = ocean.bottom.reflection(theta.abs(), p.c[p.c.len() - 1]);
                refl_abs *= r.norm();
                refl_arg = wrap(refl_arg + r.arg());
                theta = -theta;
                if refl_abs < min_refl {
                    break;
                }
            }
        } else if layer > 0 {
            layer -= 1;
        } else {
            z = 0.0;
            surface += 1;
            refl_arg = wrap(refl_arg + PI); // a pressure-release surface: R = −1
            theta = -theta;
        }
    }
    reached
}

/// Every arrival at each receiver depth and range, for a source at `zs` and `frequency_hz`
/// (absorption and the caustic floor depend on it): `[depth][range] → arrivals`, in the
/// order found. `ranges` are increasing and positive.
pub fn arrivals(
    ocean: &Ocean,
    zs: f64,
    receiver_depths: &[f64],
    ranges: &[f64],
    frequency_hz: f64,
    fan: Fan,
) -> Vec<Vec<Vec<Arrival>>> {
    let mut out = vec![vec![Vec::new(); ranges.len()]; receiver_depths.len()];
    arrivals_by_range(ocean, zs, receiver_depths, ranges, frequency_hz, fan, |k, at| {
        for (di, a) in at.iter().enumerate() {
            out[di][k] = a.clone();
        }
    });
    out
}

/// The arrivals range by range: `at_range(k, arrivals)` is called for every range `k` in
/// order, with the arrivals at each receiver depth there (buffers reused afterwards).
pub fn arrivals_by_range(
    ocean: &Ocean,
    zs: f64,
    receiver_depths: &[f64],
    ranges: &[f64],
    frequency_hz: f64,
    fan: Fan,
    mut at_range: impl FnMut(usize, &[Vec<Arrival>]),
) {
    let n = fan.rays.max(2);
    let step = 2.0 * fan.max_deg.to_radians() / (n - 1) as f64;
    let launch: Vec<f64> = (0..n)
        .map(|i| -fan.max_deg.to_radians() + i as f64 * step)
        .collect();
    // Samples range-major, so that the pairs of one range lie together in memory; a ray that
    // stopped early leaves NaN depths.
    let missing = Sample {
        z: f64::NAN,
        theta: 0.0,
        sin: 0.0,
        cos: 1.0,
        c: 1.0,
        delay_s: 0.0,
        path_m: 0.0,
        surface: 0,
        bottom: 0,
        refl_abs: 0.0,
        refl_arg: 0.0,
    };
    SAMPLES.with_borrow_mut(|by_range| {
        by_range.clear();
        by_range.resize(n * ranges.len(), missing);
        let min_refl = 10f64.powf(-fan.max_bounce_loss_db / 20.0);
        let water = ocean
            .profiles
            .as_ref()
            .map(|p| p.steps(ranges.last().copied().unwrap_or(0.0)));
        for (i, &t) in launch.iter().enumerate() {
            trace(ocean, water.as_ref(), zs, t, ranges, min_refl, |k, sample| {
                by_range[k * n + i] = sample
            });
        }
        let cs = ocean.profile.speed(zs);
        let absorption_per_m = thorp_db_per_km(frequency_hz / 1e3) / 1e3 * std::f64::consts::LN_10 / 10.0;
        // Receiver depths in order, so that each pair of rays finds the ones it brackets by
        // bisection instead of visiting every receiver.
        let mut order: Vec<usize> = (0..receiver_depths.len()).collect();
        order.sort_by(|&a, &b| receiver_depths[a].total_cmp(&receiver_depths[b]));
        let sorted: Vec<f64> = order.iter().map(|&i| receiver_depths[i]).collect();
        let mut speeds: Vec<f64> = receiver_depths.iter().map(|&z| ocean.profile.speed(z)).collect();
        let mut floors = vec![0.0; receiver_depths.len()];
        let mut at: Vec<Vec<Arrival>> = vec![Vec::new(); receiver_depths.len()];
        // Per pair of neighbouring rays: how often its tube, unfolded about the bounces, has
        // turned over so far (launched, the steeper ray is the deeper) — once at each
        // caustic, counted range by range, its parity whether it is turned over now (issue
        // 48: a path past two caustics gets −π, not the 0 its parity gives).
        let mut tubes: Vec<u32> = vec![0; if fan.caustics { n - 1 } else { 0 }];
        for (k, &range) in ranges.iter().enumerate() {
            if let Some(w) = &water {
                // The water at the receivers' range.
                let p = &w.profiles[w.at(range)];
                for (c, &z) in speeds.iter_mut().zip(receiver_depths) {
                    *c = p.speed(z);
                }
            }
            for (f, c) in floors.iter_mut().zip(&speeds) {
                *f = ((c / frequency_hz).powi(2) * range).cbrt();
            }
            let row = &by_range[k * n..(k + 1) * n];
            for (i, pair) in row.windows(2).enumerate() {
                let (a, b) = (&pair[0], &pair[1]);
                let launches = (launch[i], launch[i + 1], step);
                let same = a.surface == b.surface && a.bottom == b.bottom;
                if fan.caustics && same && a.z != b.z {
                    let over = (b.z < a.z) as u32 ^ ((a.surface + a.bottom) & 1);
                    tubes[i] += over ^ (tubes[i] & 1);
                }
                let caustics = tubes.get(i).copied().unwrap_or(0);
                if !same {
                    // One bounce apart: the pair straddles a boundary near this range.
                    let tube = Tube {
                        launches,
                        cs,
                        range,
                        absorption_per_m,
                        caustics,
                    };
                    let receivers = Receivers {
                        depths: receiver_depths,
                        speeds: &speeds,
                        floors: &floors,
                        sorted: &sorted,
                        order: &order,
                    };
                    across_a_bounce(a, b, ocean.seabed(range), tube, receivers, &mut at);
                    continue;
                }
                if !(a.z != b.z) {
                    continue;
                }
                let (lo, hi) = (a.z.min(b.z), a.z.max(b.z));
                let from = sorted.partition_point(|&z| z < lo);
                // A receiver exactly at a ray's depth is that ray's and the next's, never also
                // the pair's before (a horizontal ray on a channel's axis would count twice).
                let receivers = order[from..].iter().take_while(|&&di| receiver_depths[di] <= hi);
                for &di in receivers.filter(|&&di| receiver_depths[di] != b.z) {
                    at[di].push(eigenray(
                        a,
                        b,
                        launches,
                        receiver_depths[di],
                        speeds[di],
                        cs,
                        range,
                        floors[di],
                        absorption_per_m,
                        caustics,
                    ));
                }
            }
            at_range(k, &at);
            for a in &mut at {
                a.clear();
            }
        }
    })
}

thread_local! {
    /// One thread's samples of a fan (rays × ranges), kept between sources: a table traces
    /// several sources per thread, and a fresh buffer each time cost more in page faults than
    /// the tracing itself.
    static SAMPLES: std::cell::RefCell<Vec<Sample>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Incoherent transmission loss of a set of arrivals: −10 log10 Σ A², dB (∞ with none).
pub fn tl_incoherent(arrivals: &[Arrival]) -> f64 {
    let power: f64 = arrivals.iter().map(|a| a.amplitude * a.amplitude).sum();
    -10.0 * power.log10()
}

/// Semi-coherent transmission loss, as Bellhop's run type `S`: the arrivals' powers, each
/// times the Lloyd-mirror pattern of a source `source_depth_m` below the pressure-release
/// surface, 2 sin²(ω z_s sin θ₀ / c_s), dB: the surface's interference near the source kept,
/// the paths' phases further out averaged away.
pub fn tl_semicoherent(arrivals: &[Arrival], frequency_hz: f64, source_depth_m: f64, cs: f64) -> f64 {
    let k = 2.0 * PI * frequency_hz / cs;
    let power: f64 = arrivals
        .iter()
        .map(|a| {
            let lloyd = 2.0
                * (k * source_depth_m * a.launch_deg.to_radians().sin())
                    .sin()
                    .powi(2);
            a.amplitude * a.amplitude * lloyd
        })
        .sum();
    -10.0 * power.log10()
}

/// Coherent transmission loss: −20 log10 |Σ A e^{i(ω τ + φ)}|, dB.
pub fn tl_coherent(arrivals: &[Arrival], frequency_hz: f64) -> f64 {
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let p: Complex<f64> = arrivals
        .iter()
        .map(|a| Complex::from_polar(a.amplitude, omega * a.delay_s + a.phase_rad))
        .sum();
    -20.0 * p.norm().log10()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustic::ocean::{Bottom, Profile, Profiles};

    fn isovelocity(depth: f64, bottom: Bottom) -> Ocean {
        Ocean {
            depth_m: depth,
            profile: Profile {
                z: vec![0.0, depth],
                c: vec![1500.0, 1500.0],
            },
            bottom,
            bathymetry: None,
            grid: None,
            profiles: None,
            placed: None,
        }
    }

    /// A receiver almost under the source (issue 48: no arrival at all with the ±80° fan):
    /// the widened fan reaches it, and its direct, surface and seabed paths are the images'
    /// (delays to 1 µs, amplitudes to 2 %), in isovelocity water over a rigid seabed. A
    /// request no steeper than the default fan's keeps the default.
    #[test]
    fn a_near_vertical_link_gets_its_direct_and_reflected_paths() {
        let ocean = isovelocity(100.0, Bottom::Rigid);
        let (zs, zr, r) = (10.0, 90.0, 5.0);
        let narrow = &arrivals(&ocean, zs, &[zr], &[r], 1000.0, Fan::default())[0][0];
        assert!(
            narrow.iter().all(|a| (a.delay_s - 80.16 / 1500.0).abs() > 1e-4),
            "the ±80° fan has no direct path"
        );
        let fan = Fan::covering(&ocean, zs, &[zr], &[r]);
        assert!(fan.max_deg > 88.0 && fan.rays > 2001, "{fan:?}");
        let got = &arrivals(&ocean, zs, &[zr], &[r], 1000.0, fan)[0][0];
        let alpha = thorp_db_per_km(1.0) / 1e3;
        // The source's images: itself, across the surface (−zs), across the seabed (2D − zs).
        for zi in [zs, -zs, 200.0 - zs] {
            let length = (r * r + (zr - zi) * (zr - zi)).sqrt();
            let a = got
                .iter()
                .find(|a| (a.delay_s - length / 1500.0).abs() < 1e-6)
                .unwrap_or_else(|| panic!("no arrival for the image at {zi} m"));
            let want = 10f64.powf(-alpha * length / 20.0) / length;
            assert!(
                (a.amplitude / want - 1.0).abs() < 0.02,
                "image at {zi} m: {} against {want}",
                a.amplitude
            );
        }
        assert_eq!(Fan::covering(&ocean, 20.0, &[60.0], &[1000.0]), Fan::default());
    }

    /// The image method (Jensen et al. §3.6 / Fig. 1.4), computed independently: in
    /// isovelocity water between a pressure-release surface and a rigid bottom, the paths
    /// are the straight lines to the images of the source at ±zs + 2mD; each delay is its
    /// length / c, each amplitude 1 / length, and its sign (−1) per surface bounce.
    #[test]
    fn arrivals_in_isovelocity_water_are_the_images_of_the_source() {
        let (depth, zs, zr, r) = (100.0, 20.0, 60.0, 1000.0);
        let ocean = isovelocity(depth, Bottom::Rigid);
        let got = &arrivals(&ocean, zs, &[zr], &[r], 1000.0, Fan::default())[0][0];
        let alpha_db_per_m = thorp_db_per_km(1.0) / 1e3;
        // The images at 2mD ± zs, m = −2 … 2: the first ten paths.
        let mut matched = 0;
        for m in -2i32..=2 {
            for side in [1.0, -1.0] {
                let zi = 2.0 * m as f64 * depth + side * zs;
                let length = (r * r + (zr - zi) * (zr - zi)).sqrt();
                let want_delay = length / 1500.0;
                let a = got
                    .iter()
                    .find(|a| (a.delay_s - want_delay).abs() < 1e-6)
                    .unwrap_or_else(|| panic!("no arrival for the image at {zi} m"));
                // Spherical spreading and Thorp absorption along the image's straight path.
                assert!(
                    (20.0 * (a.amplitude * length).log10() + alpha_db_per_m * length).abs() < 0.01,
                    "image at {zi}: amplitude {} against 1/{length}",
                    a.amplitude
                );
                // −1 per surface bounce, +1 per bottom bounce: the image's sign.
                let want = if a.surface_bounces % 2 == 0 {
                    0.0
                } else {
                    std::f64::consts::PI
                };
                assert!(
                    (a.phase_rad.abs() - want).abs() < 1e-9,
                    "image at {zi}: phase {}",
                    a.phase_rad
                );
                matched += 1;
            }
        }
        assert_eq!(matched, 10);
        // The direct path comes first.
        let first = got.iter().map(|a| a.delay_s).fold(f64::INFINITY, f64::min);
        assert!(
            (first - (r * r + 40.0 * 40.0f64).sqrt() / 1500.0).abs() < 1e-7,
            "{first}"
        );
    }

    /// Over a tilted rigid seabed (isovelocity water, the seabed from 100 m at the source to
    /// 60 m at 2 km) the path with one bottom bounce is the source's image in the tilted plane:
    /// its delay to 0.1 µs, its amplitude within 0.2 dB of spherical spreading from the image
    /// (the tube is spread over the range from the source, as in Bellhop, not from the image),
    /// and its arrival angle is the image path's.
    #[test]
    fn a_bounce_off_a_sloping_seabed_comes_from_the_image_in_its_plane() {
        let mut ocean = isovelocity(100.0, Bottom::Rigid);
        ocean.bathymetry = Some(crate::acoustic::ocean::Bathymetry {
            r: vec![0.0, 2000.0],
            d: vec![100.0, 60.0],
        });
        let (zs, zr) = (20.0, 30.0);
        // The seabed z = 100 − 0.02 r; the source's image across it.
        let (m, z0) = (-0.02f64, 100.0);
        let (nr, nz) = (-m / m.hypot(1.0), 1.0 / m.hypot(1.0)); // the unit normal
        let dist = (zs - z0) * nz; // the source's signed distance (r = 0) from the plane
        let image = (-2.0 * dist * nr, zs - 2.0 * dist * nz);
        for r in [600.0, 1100.0, 1700.0] {
            let got = &arrivals(&ocean, zs, &[zr], &[r], 1000.0, Fan::default())[0][0];
            let a = got
                .iter()
                .find(|a| a.surface_bounces == 0 && a.bottom_bounces == 1)
                .unwrap_or_else(|| panic!("{r} m: no bottom bounce in {got:?}"));
            let length = (r - image.0).hypot(zr - image.1);
            assert!(
                (a.delay_s - length / 1500.0).abs() < 1e-7,
                "{r} m: {} s against {} s",
                a.delay_s,
                length / 1500.0
            );
            let db = 20.0 * (a.amplitude * length).log10() + thorp_db_per_km(1.0) * length / 1e3;
            assert!(
                db.abs() < 0.2,
                "{r} m: {db:.3} dB from the image's spherical spreading"
            );
            let want = ((zr - image.1) / (r - image.0)).atan().to_degrees();
            assert!(
                (a.arrival_deg - want).abs() < 0.01,
                "{r} m: {} ° against {want} °",
                a.arrival_deg
            );
        }
    }

    /// A seabed flat at `depth_m` traced as a bathymetry (bounces found by bisection, not at
    /// the profile's end) gives the flat ocean's arrivals to a millionth of a dB. (The reader
    /// makes a flat `bathymetry` the flat ocean itself: `tests/it/ocean.rs`.)
    #[test]
    fn a_flat_bathymetry_traces_as_the_flat_ocean() {
        let flat = isovelocity(100.0, Bottom::Rigid);
        let mut written = flat.clone();
        written.bathymetry = Some(crate::acoustic::ocean::Bathymetry {
            r: vec![0.0, 5000.0],
            d: vec![100.0, 100.0],
        });
        let trace = |o: &Ocean| arrivals(o, 20.0, &[10.0, 60.0], &[300.0, 2000.0], 10_000.0, Fan::default());
        let (a, b) = (trace(&flat), trace(&written));
        for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
            assert_eq!(x.len(), y.len());
            assert!((tl_incoherent(x) - tl_incoherent(y)).abs() < 1e-6);
        }
    }

    /// The three sums of `shoal tl --mode`: one arrival's coherent and incoherent TL agree;
    /// semi-coherently a horizontal launch is cancelled by its surface image (no power) and a
    /// launch where the source's image path is half a wavelength longer doubles it (−3.01 dB).
    #[test]
    fn the_three_sums_of_a_points_arrivals() {
        let a = Arrival {
            delay_s: 1.0,
            amplitude: 1e-3,
            phase_rad: 0.0,
            launch_deg: 0.0,
            arrival_deg: 0.0,
            surface_bounces: 0,
            bottom_bounces: 0,
        };
        assert!((tl_coherent(&[a], 1000.0) - tl_incoherent(&[a])).abs() < 1e-12);
        assert_eq!(tl_semicoherent(&[a], 1000.0, 20.0, 1500.0), f64::INFINITY);
        // k z_s sin θ₀ = π / 2 at 1 kHz, 1500 m/s, 20 m: sin θ₀ = 1500 / (4 · 1000 · 20).
        let steep = Arrival {
            launch_deg: (1500.0f64 / 80_000.0).asin().to_degrees(),
            ..a
        };
        let gain = tl_incoherent(&[steep]) - tl_semicoherent(&[steep], 1000.0, 20.0, 1500.0);
        assert!((gain - 10.0 * 2f64.log10()).abs() < 1e-9, "{gain}");
    }

    /// A source on the deep sound channel's axis, exactly on the profile's node there (Munk,
    /// 1300 m), is traced as one a millimetre off it: TL within 0.1 dB and the first arrival
    /// within a microsecond at receivers on the axis and off it (the horizontal ray used to
    /// flip between the two layers, leaving a hole in the fan: 10 dB too much at 1 km).
    #[test]
    fn a_source_on_the_channel_axis_node_is_one_a_millimetre_off_it() {
        let ocean = Ocean {
            depth_m: 5000.0,
            profile: Profile::munk(5000.0, 10.0),
            bottom: Bottom::Vacuum,
            bathymetry: None,
            grid: None,
            profiles: None,
            placed: None,
        };
        let (depths, ranges) = ([1300.0, 1000.0, 2000.0], [1000.0, 7000.0, 19_000.0, 43_000.0]);
        let on = arrivals(&ocean, 1300.0, &depths, &ranges, 1000.0, Fan::default());
        let off = arrivals(&ocean, 1300.001, &depths, &ranges, 1000.0, Fan::default());
        let first = |a: &[Arrival]| a.iter().map(|x| x.delay_s).fold(f64::INFINITY, f64::min);
        for (i, z) in depths.iter().enumerate() {
            for (k, r) in ranges.iter().enumerate() {
                let (a, b) = (&on[i][k], &off[i][k]);
                assert!(
                    (tl_incoherent(a) - tl_incoherent(b)).abs() < 0.1,
                    "{z} m, {r} m: {} against {} dB",
                    tl_incoherent(a),
                    tl_incoherent(b)
                );
                assert!(
                    (first(a) - first(b)).abs() < 1e-6,
                    "{z} m, {r} m: {} against {} s",
                    first(a),
                    first(b)
                );
            }
        }
    }

    /// A receiver half a metre above a rigid seabed, 3 km out, closer to it than the fan's rays
    /// are to each other there (about 4 m): every image path still arrives, with its delay
    /// and amplitude, paired across the bounce as Bellhop's beams reach it (it lost paths, and
    /// dB, before).
    #[test]
    fn a_receiver_near_the_seabed_keeps_every_image_path() {
        let (depth, zs, zr, r) = (100.0, 20.0, 99.5, 3000.0);
        let got = &arrivals(
            &isovelocity(depth, Bottom::Rigid),
            zs,
            &[zr],
            &[r],
            1000.0,
            Fan::default(),
        )[0][0];
        let alpha_db_per_m = thorp_db_per_km(1.0) / 1e3;
        for m in -2i32..=2 {
            for side in [1.0, -1.0] {
                let zi = 2.0 * m as f64 * depth + side * zs;
                let length = (r * r + (zr - zi) * (zr - zi)).sqrt();
                let a = got
                    .iter()
                    .find(|a| (a.delay_s - length / 1500.0).abs() < 1e-6)
                    .unwrap_or_else(|| panic!("no arrival for the image at {zi} m in {got:?}"));
                let db = 20.0 * (a.amplitude * length).log10() + alpha_db_per_m * length;
                assert!(db.abs() < 0.05, "image at {zi} m: {db:.3} dB");
            }
        }
    }

    /// Snell's law: along a traced ray cos θ / c(z) keeps its launch value.
    #[test]
    fn snells_invariant_is_conserved_along_a_ray() {
        let ocean = Ocean {
            depth_m: 5000.0,
            profile: Profile::munk(5000.0, 50.0),
            bottom: Bottom::Vacuum,
            bathymetry: None,
            grid: None,
            profiles: None,
            placed: None,
        };
        let ranges: Vec<f64> = (1..=200).map(|i| i as f64 * 500.0).collect();
        for theta0 in [-12.0f64, -3.0, 0.5, 7.0, 14.0] {
            let t0 = theta0.to_radians();
            let xi = t0.cos() / ocean.profile.speed(1000.0);
            trace(&ocean, None, 1000.0, t0, &ranges, 0.0, |_, s| {
                let got = s.theta.cos() / ocean.profile.speed(s.z);
                assert!((got - xi).abs() < 1e-12 * xi, "{theta0}°: {got} against {xi}");
            });
        }
    }

    /// Near the source every path but the direct one is far longer: TL → 20 log10 r.
    #[test]
    fn near_field_tl_is_spherical_spreading() {
        let ocean = isovelocity(
            200.0,
            Bottom::Fluid {
                sound_speed_mps: 1600.0,
                density_kg_m3: 1600.0,
                attenuation_db_per_wavelength: 0.5,
            },
        );
        let a = &arrivals(&ocean, 100.0, &[100.0], &[5.0, 10.0], 1000.0, Fan::default())[0];
        for (k, r) in [5.0f64, 10.0].iter().enumerate() {
            let direct = a[k]
                .iter()
                .find(|x| x.surface_bounces + x.bottom_bounces == 0)
                .unwrap();
            assert!(
                (-20.0 * direct.amplitude.log10() - 20.0 * r.log10()).abs() < 0.01,
                "{r} m: {}",
                direct.amplitude
            );
            assert!((tl_incoherent(&a[k]) - 20.0 * r.log10()).abs() < 0.3, "{r} m");
        }
    }

    #[test]
    fn the_default_fan_has_converged() {
        let ocean = isovelocity(
            100.0,
            Bottom::Fluid {
                sound_speed_mps: 1600.0,
                density_kg_m3: 1600.0,
                attenuation_db_per_wavelength: 0.5,
            },
        );
        let ranges: Vec<f64> = (1..=25).map(|i| i as f64 * 200.0).collect();
        let depths = [10.0, 50.0, 90.0];
        let tl = |fan: Fan| -> Vec<f64> {
            arrivals(&ocean, 20.0, &depths, &ranges, 10_000.0, fan)
                .iter()
                .flat_map(|d| d.iter().map(|a| tl_incoherent(a)))
                .collect()
        };
        let (base, fine) = (
            tl(Fan::default()),
            tl(Fan {
                rays: 4001,
                ..Fan::default()
            }),
        );
        let mut diff: Vec<f64> = base.iter().zip(&fine).map(|(a, b)| (a - b).abs()).collect();
        diff.sort_by(f64::total_cmp);
        assert!(
            diff[diff.len() / 2] < 0.2,
            "median |ΔTL| {}",
            diff[diff.len() / 2]
        );
    }

    /// Range-dependent water (issue 48) in a deep isovelocity column whose speed rises
    /// linearly with range, c(r) = c₀ + a r, the same at every depth (1500 m/s at the source,
    /// 1530 m/s at 10 km): a horizontal ray stays horizontal (its vertical slowness is 0 at
    /// every interface), so the direct path to a receiver at the source's depth arrives after
    /// ∫ dr / c = ln(c(R) / c₀) / a (to 1 ns); and water given at two ranges but the same at
    /// both traces as the range-independent water does (delays to 1 ps, amplitudes to 1e-9).
    #[test]
    fn range_dependent_water_takes_the_time_its_speeds_give() {
        let flat = |c: f64| Profile {
            z: vec![0.0, 4000.0],
            c: vec![c, c],
        };
        let ocean = Ocean {
            profiles: Some(Profiles {
                range_m: vec![0.0, 10_000.0],
                profiles: vec![flat(1500.0), flat(1530.0)],
            }),
            ..isovelocity(4000.0, Bottom::Vacuum)
        };
        let (z, ranges) = (2000.0, [2_000.0, 5_000.0, 10_000.0]);
        let got = arrivals(&ocean, z, &[z], &ranges, 1000.0, Fan::default());
        let a = 30.0 / 10_000.0;
        for (k, &r) in ranges.iter().enumerate() {
            let want = ((1500.0 + a * r) / 1500.0).ln() / a;
            let first = got[0][k].iter().map(|x| x.delay_s).fold(f64::INFINITY, f64::min);
            assert!((first - want).abs() < 1e-9, "{r} m: {first} against {want}");
        }
        let summer = crate::acoustic::ocean::summer();
        let twice = Ocean {
            profiles: Some(Profiles {
                range_m: vec![500.0, 1500.0],
                profiles: vec![summer.profile.clone(), summer.profile.clone()],
            }),
            ..summer.clone()
        };
        let ranges: Vec<f64> = (1..=20).map(|i| i as f64 * 150.0).collect();
        let (one, two) = (
            arrivals(&summer, 30.0, &[10.0, 80.0], &ranges, 10e3, Fan::default()),
            arrivals(&twice, 30.0, &[10.0, 80.0], &ranges, 10e3, Fan::default()),
        );
        for (a, b) in one.iter().flatten().zip(two.iter().flatten()) {
            assert_eq!(a.len(), b.len());
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x.delay_s - y.delay_s).abs() < 1e-12
                        && (x.amplitude - y.amplitude).abs() < 1e-9 * x.amplitude
                );
            }
        }
    }

    /// In the deep sound channel a refracted path passes a caustic at every turn of its
    /// family's envelope (issue 48): counted range by range, paths that never touched a
    /// boundary reach 60 km with −π/2 per caustic: one past one, and one past two (−π), which
    /// the tube's parity alone would give as 0.
    #[test]
    fn refracted_paths_count_every_caustic_they_pass() {
        let ocean = Ocean {
            profile: Profile::munk(5000.0, 10.0),
            ..isovelocity(5000.0, Bottom::Vacuum)
        };
        let ranges: Vec<f64> = (1..=120).map(|i| i as f64 * 500.0).collect();
        let got = arrivals(&ocean, 1000.0, &[1000.0], &ranges, 1000.0, Fan::default());
        let refracted: Vec<f64> = got[0]
            .last()
            .unwrap()
            .iter()
            .filter(|a| a.surface_bounces + a.bottom_bounces == 0)
            .map(|a| a.phase_rad)
            .collect();
        let quarter = std::f64::consts::FRAC_PI_2;
        assert!(
            refracted
                .iter()
                .all(|p| (p / quarter - (p / quarter).round()).abs() < 1e-9),
            "{refracted:?}"
        );
        for want in [-quarter, -PI] {
            assert!(
                refracted.iter().any(|p| (p - want).abs() < 1e-9),
                "no phase {want}: {refracted:?}"
            );
        }
    }
}
