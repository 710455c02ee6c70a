//! Sound-speed profiles c(z): nodes (depth, speed) with c linear between them, as Bellhop's
//! `C` (c-linear) interpolation takes them, so that both trace the same water.

use serde::Serialize;

/// The canonical Munk profile (Munk 1974; Jensen et al., *Computational Ocean Acoustics*,
/// 2nd ed., Eq. 5.98): c(z) = 1500 (1 + ε (η − 1 + e^(−η))), η = 2 (z − 1300) / 1300,
/// ε = 0.00737.
pub fn munk(z_m: f64) -> f64 {
    let eta = 2.0 * (z_m - MUNK_AXIS_M) / MUNK_AXIS_M;
    1500.0 * (1.0 + 0.00737 * (eta - 1.0 + (-eta).exp()))
}

/// The depth of the Munk profile's axis, its minimum, m.
pub const MUNK_AXIS_M: f64 = 1300.0;

/// A piecewise-linear profile from the surface (z = 0) to the seabed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profile {
    /// Depths of the nodes, m, increasing from 0 to the water depth.
    pub z: Vec<f64>,
    /// Sound speed at each node, m/s.
    pub c: Vec<f64>,
}

impl Profile {
    /// The Munk profile sampled every `step_m` from the surface to `depth_m`.
    pub fn munk(depth_m: f64, step_m: f64) -> Profile {
        let n = (depth_m / step_m).ceil() as usize;
        let z: Vec<f64> = (0..=n).map(|i| (i as f64 * step_m).min(depth_m)).collect();
        let c = z.iter().map(|&z| munk(z)).collect();
        Profile { z, c }
    }

    /// The Munk profile down to `depth_m` as the rays trace it: sampled every `step_m` and
    /// [`Profile::simplified`] to `tolerance_mps` on either side of its axis (1300 m), which
    /// stays a node, so that a source on the axis is one on the profile's minimum (issue 48).
    pub fn munk_simplified(depth_m: f64, step_m: f64, tolerance_mps: f64) -> Profile {
        let fine = Profile::munk(depth_m, step_m);
        let Some(axis) = fine
            .z
            .iter()
            .position(|&z| z == MUNK_AXIS_M)
            .filter(|&i| i + 1 < fine.z.len())
        else {
            return fine.simplified(tolerance_mps);
        };
        let part = |r: std::ops::RangeInclusive<usize>| {
            Profile {
                z: fine.z[r.clone()].to_vec(),
                c: fine.c[r].to_vec(),
            }
            .simplified(tolerance_mps)
        };
        let (mut upper, lower) = (part(0..=axis), part(axis..=fine.z.len() - 1));
        upper.z.extend(&lower.z[1..]);
        upper.c.extend(&lower.c[1..]);
        upper
    }

    /// The profile with the nodes dropped that the straight line between the nodes kept on
    /// either side matches within `tolerance_mps` (Douglas–Peucker in c): a ray steps through
    /// every layer, so a fine CTD cast (10,000 points) would cost a thousand times a coarse
    /// one while its nodes differ from a line by less than its own error. The first and last
    /// nodes, and every node further than the tolerance from the line, stay.
    pub fn simplified(&self, tolerance_mps: f64) -> Profile {
        let keep = douglas_peucker(&self.z, &self.c, tolerance_mps);
        Profile {
            z: kept(&self.z, &keep),
            c: kept(&self.c, &keep),
        }
    }

    /// The layer holding depth `z`: index i with z[i] ≤ z ≤ z[i + 1] (clamped to the water).
    pub fn layer(&self, z: f64) -> usize {
        let i = self.z.partition_point(|&zi| zi <= z);
        i.clamp(1, self.z.len() - 1) - 1
    }

    /// Whether depth `z` is the node at the top of layer `i` and the speed is least there
    /// (slower than the nodes above and below: the axis of a sound channel).
    pub fn is_minimum(&self, i: usize, z: f64) -> bool {
        i >= 1
            && i + 1 < self.z.len()
            && z == self.z[i]
            && self.c[i] < self.c[i - 1]
            && self.c[i] < self.c[i + 1]
    }

    /// c(z) and dc/dz in the layer `i`.
    pub fn at_in(&self, i: usize, z: f64) -> (f64, f64) {
        let g = (self.c[i + 1] - self.c[i]) / (self.z[i + 1] - self.z[i]);
        (self.c[i] + g * (z - self.z[i]), g)
    }

    /// c(z).
    pub fn speed(&self, z: f64) -> f64 {
        self.at_in(self.layer(z), z).0
    }
}

/// Sound speed that changes with range (issue 48): profiles at increasing ranges from the
/// source, c linear in range between two neighbours at every depth (Bellhop's 'Q'
/// interpolation, bilinear in each cell), the first's before it and the last's beyond it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Profiles {
    pub range_m: Vec<f64>,
    pub profiles: Vec<Profile>,
}

/// The most a ray's water changes from one step in range to the next, m/s (see
/// [`Profiles::steps`]): the smallest difference a profile keeps between its nodes (a cast
/// is simplified to 0.05 m/s, below Mackenzie's standard error: `scenario::ocean`).
pub const STEP_MPS: f64 = 0.05;

/// The water a ray crosses, step by step in range: `profiles[k]` from `walls[k − 1]` to
/// `walls[k]` (the first from the source, the last to any range).
#[derive(Debug, Clone, PartialEq)]
pub struct Steps {
    pub walls: Vec<f64>,
    pub profiles: Vec<Profile>,
}

impl Steps {
    /// The step holding range `r` (a wall belongs to the step after it).
    pub fn at(&self, r: f64) -> usize {
        self.walls.partition_point(|&w| w <= r)
    }

    /// Where step `k` ends (∞ for the last).
    pub fn wall(&self, k: usize) -> f64 {
        self.walls.get(k).copied().unwrap_or(f64::INFINITY)
    }
}

impl Profiles {
    /// The profile at range `r`: the two around it blended at every node of either.
    pub fn at(&self, r: f64) -> Profile {
        let i = self.range_m.partition_point(|&x| x <= r);
        if i == 0 {
            return self.profiles[0].clone();
        }
        if i == self.range_m.len() {
            return self.profiles[i - 1].clone();
        }
        let (a, b) = (&self.profiles[i - 1], &self.profiles[i]);
        let w = (r - self.range_m[i - 1]) / (self.range_m[i] - self.range_m[i - 1]);
        let mut z: Vec<f64> = a.z.iter().chain(&b.z).copied().collect();
        z.sort_by(f64::total_cmp);
        z.dedup();
        let c = z
            .iter()
            .map(|&z| (1.0 - w) * a.speed(z) + w * b.speed(z))
            .collect();
        Profile { z, c }
    }

    /// The steps a ray takes through this water out to `reach_m`: between two profiles,
    /// steps of equal length, as many as keep the change from one step to the next within
    /// [`STEP_MPS`] at every depth, each step's water the profile at its middle (exact at the
    /// middle, its mean over the step: c is linear in range there).
    pub fn steps(&self, reach_m: f64) -> Steps {
        let mut walls = Vec::new();
        let mut profiles = vec![self.profiles[0].clone()];
        for (i, w) in self.range_m.windows(2).enumerate() {
            if w[0] >= reach_m {
                break;
            }
            let (a, b) = (&self.profiles[i], &self.profiles[i + 1]);
            let change =
                a.z.iter()
                    .chain(&b.z)
                    .map(|&z| (a.speed(z) - b.speed(z)).abs())
                    .fold(0.0, f64::max);
            let n = ((change / STEP_MPS).ceil() as usize).max(1);
            let dr = (w[1] - w[0]) / n as f64;
            for j in 0..n {
                walls.push(w[0] + j as f64 * dr);
                profiles.push(self.at(w[0] + (j as f64 + 0.5) * dr));
            }
        }
        // Beyond the last profile (or past the reach), the last step's water stays.
        let last = self.range_m.len() - 1;
        if self.range_m[last] < reach_m {
            walls.push(self.range_m[last]);
            profiles.push(self.profiles[last].clone());
        }
        // A first wall at range 0 (a first profile at the source) leaves an empty first step.
        if walls.first() == Some(&0.0) {
            walls.remove(0);
            profiles.remove(0);
        }
        Steps { walls, profiles }
    }
}

/// The points of the polyline (x, y) (x increasing) to keep so that the line between kept
/// neighbours matches every dropped point within `tolerance` in y (Douglas–Peucker): the
/// first and last, and each further than the tolerance from the line through its span's.
pub fn douglas_peucker(x: &[f64], y: &[f64], tolerance: f64) -> Vec<bool> {
    let n = x.len();
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut spans = vec![(0usize, n - 1)];
    while let Some((a, b)) = spans.pop() {
        let line = |i: usize| y[a] + (y[b] - y[a]) * (x[i] - x[a]) / (x[b] - x[a]);
        let far = (a + 1..b)
            .map(|i| (i, (y[i] - line(i)).abs()))
            .max_by(|p, q| p.1.total_cmp(&q.1));
        if let Some((i, off)) = far
            && off > tolerance
        {
            keep[i] = true;
            spans.push((a, i));
            spans.push((i, b));
        }
    }
    keep
}

/// The values of `v` that `keep` keeps.
pub fn kept(v: &[f64], keep: &[bool]) -> Vec<f64> {
    v.iter().zip(keep).filter(|(_, k)| **k).map(|(x, _)| *x).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn munk_has_its_axis_at_1300_m_and_1500_m_s() {
        // η = 0 at the axis: c = 1500 (1 + ε (0 − 1 + 1)) = 1500 exactly.
        assert_eq!(munk(1300.0), 1500.0);
        // Jensen et al. Fig. 5.23: about 1549 m/s at the surface, 1531 m/s at 5000 m.
        assert!((munk(0.0) - 1548.5).abs() < 0.5, "{}", munk(0.0));
        assert!((munk(5000.0) - 1551.9).abs() < 0.5, "{}", munk(5000.0));
        let p = Profile::munk(5000.0, 100.0);
        assert_eq!(p.z.len(), 51);
        assert!((p.speed(1300.0) - 1500.0).abs() < 1e-9);
        assert!((p.speed(1350.0) - 0.5 * (munk(1300.0) + munk(1400.0))).abs() < 1e-9);
    }

    /// A cast of 10,001 points on two straight segments with ±0.02 m/s of noise keeps the
    /// ends and the kink (within the tolerance, 0.05 m/s, everywhere); a kink the size of the
    /// tolerance stays; a coarse profile is unchanged.
    #[test]
    fn a_fine_cast_simplifies_to_its_shape() {
        let z: Vec<f64> = (0..=10_000).map(|i| i as f64 * 0.02).collect();
        let shape = |z: f64| {
            if z < 50.0 {
                1520.0 - 0.6 * z
            } else {
                1490.0 + 0.01 * (z - 50.0)
            }
        };
        let c: Vec<f64> = z
            .iter()
            .enumerate()
            .map(|(i, &z)| shape(z) + 0.02 * ((i * 7919) % 13) as f64 / 6.0 - 0.02)
            .collect();
        let fine = Profile { z, c };
        let s = fine.simplified(0.05);
        assert!(s.z.len() <= 20, "{} nodes", s.z.len());
        assert_eq!((s.z[0], *s.z.last().unwrap()), (0.0, 200.0));
        for (z, c) in fine.z.iter().zip(&fine.c) {
            assert!(
                (s.speed(*z) - c).abs() <= 0.05 + 1e-9,
                "{z} m: {} against {c}",
                s.speed(*z)
            );
        }
        let summer = Profile {
            z: vec![0.0, 50.0, 200.0],
            c: vec![1520.0, 1490.0, 1490.0],
        };
        assert_eq!(summer.simplified(0.05), summer);
        let line = Profile {
            z: vec![0.0, 10.0, 20.0],
            c: vec![1500.0, 1501.0, 1502.0],
        };
        assert_eq!(line.simplified(0.05).z, [0.0, 20.0]);
    }

    /// Bellhop's 'Q' at a point between two profiles is the line between them in range at
    /// every depth (nodes of either kept); the steps keep each change within 0.05 m/s and
    /// take the water at each step's middle.
    #[test]
    fn profiles_are_linear_in_range_and_stepped_finely() {
        let a = Profile {
            z: vec![0.0, 100.0],
            c: vec![1500.0, 1500.0],
        };
        let b = Profile {
            z: vec![0.0, 50.0, 100.0],
            c: vec![1510.0, 1490.0, 1500.0],
        };
        let ps = Profiles {
            range_m: vec![1000.0, 2000.0],
            profiles: vec![a.clone(), b.clone()],
        };
        assert_eq!(ps.at(0.0), a);
        assert_eq!(ps.at(5000.0), b);
        let mid = ps.at(1250.0);
        assert_eq!(mid.z, [0.0, 50.0, 100.0]);
        assert_eq!(mid.c, [1502.5, 1497.5, 1500.0]);
        let steps = ps.steps(10_000.0);
        // 10 m/s apart at most: 200 steps of 5 m between the profiles, the first's water
        // from the source to 1 km, the last's beyond 2 km.
        assert_eq!(steps.walls.len(), 201);
        assert_eq!(
            (steps.walls[0], steps.walls[1], steps.walls[200]),
            (1000.0, 1005.0, 2000.0)
        );
        assert_eq!(steps.profiles[0], a);
        assert_eq!(steps.profiles[1], ps.at(1002.5));
        assert_eq!(*steps.profiles.last().unwrap(), b);
        assert_eq!((steps.at(999.0), steps.at(1000.0), steps.at(1e6)), (0, 1, 201));
        assert_eq!(steps.wall(201), f64::INFINITY);
        // From the source's own profile there is no empty first step.
        let at_source = Profiles {
            range_m: vec![0.0, 1000.0],
            ..ps
        };
        assert_eq!(at_source.steps(500.0).walls[0], 5.0);
    }

    /// Munk as the rays trace it: within 0.05 m/s of the formula everywhere (checked every
    /// 0.5 m), its axis a node, and 44 nodes for 5000 m of water.
    #[test]
    fn munk_is_traced_as_its_shape_needs_with_its_axis_a_node() {
        let p = Profile::munk_simplified(5000.0, 1.0, 0.05);
        assert_eq!(p.z.len(), 44);
        let axis = p.z.iter().position(|&z| z == MUNK_AXIS_M).unwrap();
        assert!(p.is_minimum(axis, MUNK_AXIS_M));
        for i in 0..=10_000 {
            let z = i as f64 * 0.5;
            assert!((p.speed(z) - munk(z)).abs() <= 0.05 + 1e-9, "{z} m");
        }
        // Shallower than the axis, the profile is simplified whole.
        assert_eq!(
            Profile::munk_simplified(1000.0, 1.0, 0.05).z.last(),
            Some(&1000.0)
        );
    }
}
