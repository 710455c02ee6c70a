//! The sea floor under a swarm (issue 48): depths on a regular grid in the plane, bilinear
//! between nodes, and the section of it under a link, traced in the vertical plane between
//! the two vehicles (N×2D, as Bellhop3D's Nx2D mode traces each bearing on its own).
//!
//! In a run, a section `bathymetry = [[range_m, depth_m], ...]` lies along the x axis from
//! x = 0 (its first depth before it, its last beyond): vehicles along one line over it see the
//! section itself.

use serde::Serialize;

use super::profile::{Profile, Profiles, douglas_peucker, kept};
use super::{Bathymetry, Ocean};

/// The points of a section under a link closer than this to the line through their
/// neighbours are dropped before tracing, m: a tenth of the 1 m a multibeam survey resolves
/// at 100 m of water.
const SEABED_TOLERANCE_M: f64 = 0.1;

/// Depths on a regular grid: `depth[j · nx + i]` at (x0 + i·dx, y0 + j·dy). Beyond the grid
/// the depths of its edge continue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grid {
    /// The file it was read from, as the channel file names it (the ocean's identity in a
    /// table cache is its serialized form).
    pub file: String,
    pub x0: f64,
    pub y0: f64,
    pub dx: f64,
    pub dy: f64,
    pub nx: usize,
    pub ny: usize,
    pub depth: Vec<f64>,
}

impl Grid {
    /// The depth at (x, y): bilinear in the cell that holds it.
    pub fn depth_at(&self, x: f64, y: f64) -> f64 {
        let axis = |v: f64, v0: f64, dv: f64, n: usize| {
            if n == 1 {
                return (0, 0, 0.0);
            }
            let u = ((v - v0) / dv).clamp(0.0, (n - 1) as f64);
            let i = (u.floor() as usize).min(n - 2);
            (i, i + 1, u - i as f64)
        };
        let (i0, i1, wx) = axis(x, self.x0, self.dx, self.nx);
        let (j0, j1, wy) = axis(y, self.y0, self.dy, self.ny);
        let d = |i: usize, j: usize| self.depth[j * self.nx + i];
        (1.0 - wy) * ((1.0 - wx) * d(i0, j0) + wx * d(i1, j0))
            + wy * ((1.0 - wx) * d(i0, j1) + wx * d(i1, j1))
    }

    /// The shallowest node, m.
    pub(super) fn shallowest(&self) -> f64 {
        self.depth.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

/// Sound-speed profiles placed in the plane (issue 48), at `x_m, y_m`: the water at a point is
/// their inverse-distance blend (Shepard's, weights 1/d², a profile's own water at its own
/// point), depth by depth on the nodes of them all.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Placed {
    pub points: Vec<[f64; 2]>,
    pub profiles: Vec<Profile>,
    /// The depths of every profile's nodes.
    nodes: Vec<f64>,
}

/// Along a link's plane the water of placed profiles is taken this often, m, linear between:
/// an inverse-distance field bends on the scale of the distance between profiles (hundreds
/// of metres to kilometres for CTD casts from a survey).
const PLACED_STEP_M: f64 = 50.0;

impl Placed {
    pub fn new(points: Vec<[f64; 2]>, profiles: Vec<Profile>) -> Placed {
        let mut nodes: Vec<f64> = profiles.iter().flat_map(|p| p.z.iter().copied()).collect();
        nodes.sort_by(f64::total_cmp);
        nodes.dedup();
        Placed {
            points,
            profiles,
            nodes,
        }
    }

    /// The water at (x, y).
    pub fn at(&self, x: f64, y: f64) -> Profile {
        if let Some(i) = self.points.iter().position(|p| *p == [x, y]) {
            return self.profiles[i].clone();
        }
        let w: Vec<f64> = self
            .points
            .iter()
            .map(|p| 1.0 / ((p[0] - x).powi(2) + (p[1] - y).powi(2)))
            .collect();
        let total: f64 = w.iter().sum();
        let c = self
            .nodes
            .iter()
            .map(|&z| {
                w.iter()
                    .zip(&self.profiles)
                    .map(|(w, p)| w * p.speed(z))
                    .sum::<f64>()
                    / total
            })
            .collect();
        Profile {
            z: self.nodes.clone(),
            c,
        }
    }
}

impl Ocean {
    /// The seabed's depth under the point (x, y) of a run's plane, m.
    pub fn floor_at(&self, x: f64, y: f64) -> f64 {
        match (&self.grid, &self.bathymetry) {
            (Some(g), _) => g.depth_at(x, y),
            (None, Some(b)) => b.depth(x.max(0.0)),
            (None, None) => self.depth_m,
        }
    }

    /// Whether the sea floor is flat at `depth_m` everywhere.
    pub fn is_flat(&self) -> bool {
        self.grid.is_none() && self.bathymetry.is_none()
    }

    /// The ocean in the vertical plane from `(x, y)` along `bearing_rad` (from the x axis)
    /// out to `reach_m`: the section of the sea floor under that line as a piecewise-linear
    /// bathymetry (at the grid lines it crosses and halfway between, where a bilinear surface
    /// bends; at a section's own points), for [`super::rays`] to trace.
    pub fn plane(&self, x: f64, y: f64, bearing_rad: f64, reach_m: f64) -> Ocean {
        let (cos, sin) = (bearing_rad.cos(), bearing_rad.sin());
        // Distances along the line where it crosses a line of nodes.
        let crossings = |v: f64, v0: f64, dv: f64, n: usize, dir: f64| -> Vec<f64> {
            if dir.abs() < 1e-12 || n < 2 {
                return Vec::new();
            }
            (0..n)
                .map(|i| (v0 + i as f64 * dv - v) / dir)
                .filter(|s| *s > 0.0 && *s < reach_m)
                .collect()
        };
        let mut s: Vec<f64> = match (&self.grid, &self.bathymetry) {
            (Some(g), _) => {
                let mut s = crossings(x, g.x0, g.dx, g.nx, cos);
                s.extend(crossings(y, g.y0, g.dy, g.ny, sin));
                s
            }
            (None, Some(b)) => {
                b.r.iter()
                    .filter_map(|&r| {
                        let d = (r - x) / cos;
                        (cos.abs() > 1e-12 && d > 0.0 && d < reach_m).then_some(d)
                    })
                    .collect()
            }
            (None, None) => Vec::new(),
        };
        let water = self.water_along([x, y], [cos, sin], reach_m);
        if self.is_flat() {
            return Ocean {
                profile: water.0,
                profiles: water.1,
                placed: None,
                ..self.clone()
            };
        }
        s.push(0.0);
        s.push(reach_m);
        s.sort_by(f64::total_cmp);
        s.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
        if self.grid.is_some() {
            let mids: Vec<f64> = s.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
            s.extend(mids);
            s.sort_by(f64::total_cmp);
        }
        let d: Vec<f64> = s
            .iter()
            .map(|&r| self.floor_at(x + r * cos, y + r * sin))
            .collect();
        let flat = d.iter().all(|&v| v == self.depth_m);
        // Each point costs every ray a step: those a line through their neighbours matches
        // within SEABED_TOLERANCE_M go (a grid's flat floor away from a feature).
        let keep = douglas_peucker(&s, &d, SEABED_TOLERANCE_M);
        let (s, d) = (kept(&s, &keep), kept(&d, &keep));
        Ocean {
            grid: None,
            bathymetry: (!flat).then_some(Bathymetry { r: s, d }),
            profile: water.0,
            profiles: water.1,
            ..self.clone()
        }
    }

    /// The water in the plane from `from` along the unit vector `dir`, out to `reach_m`:
    /// the profile at the source, and where it changes along the line, profiles along it.
    /// Profiles placed in the plane are taken every [`PLACED_STEP_M`]; profiles at ranges
    /// (laid along x from x = 0, as a section is) where the line crosses their x — exact
    /// between them, c being linear in x there and x in the distance along the line.
    fn water_along(&self, from: [f64; 2], dir: [f64; 2], reach_m: f64) -> (Profile, Option<Profiles>) {
        let ([x, y], [cos, sin]) = (from, dir);
        let (s, profiles): (Vec<f64>, Vec<Profile>) = match (&self.placed, &self.profiles) {
            (Some(placed), _) => {
                let n = (reach_m / PLACED_STEP_M).ceil().max(1.0) as usize;
                (0..=n)
                    .map(|i| {
                        let d = reach_m * i as f64 / n as f64;
                        (d, placed.at(x + d * cos, y + d * sin))
                    })
                    .unzip()
            }
            (None, Some(ps)) => crossing_x(ps, x, cos, reach_m),
            (None, None) => return (self.profile.clone(), None),
        };
        let first = profiles[0].clone();
        if profiles.iter().all(|p| *p == first) {
            return (first, None);
        }
        (first, Some(Profiles { range_m: s, profiles }))
    }
}

/// The profiles at ranges `ps` (along x) where a line from x with cosine `cos` crosses
/// them, and at its start.
fn crossing_x(ps: &Profiles, x: f64, cos: f64, reach_m: f64) -> (Vec<f64>, Vec<Profile>) {
    let mut s: Vec<f64> = ps
        .range_m
        .iter()
        .map(|&r| (r - x) / cos)
        .filter(|d| cos.abs() > 1e-12 && *d > 0.0 && *d < reach_m)
        .collect();
    s.push(0.0);
    s.sort_by(f64::total_cmp);
    s.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let profiles = s.iter().map(|&d| ps.at(x + d * cos)).collect();
    (s, profiles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustic::ocean::{Bottom, Profile};

    fn grid() -> Grid {
        // A plane sloping in x (1 m per 10 m) and a bump in y at the middle row.
        Grid {
            file: "g.csv".into(),
            x0: 0.0,
            y0: 0.0,
            dx: 100.0,
            dy: 50.0,
            nx: 3,
            ny: 3,
            depth: vec![100.0, 110.0, 120.0, 90.0, 100.0, 110.0, 100.0, 110.0, 120.0],
        }
    }

    #[test]
    fn depths_are_bilinear_between_nodes_and_continue_beyond_the_edge() {
        let g = grid();
        assert_eq!(g.depth_at(0.0, 0.0), 100.0);
        assert_eq!(g.depth_at(50.0, 0.0), 105.0);
        assert_eq!(g.depth_at(100.0, 25.0), 105.0);
        // The centre of the first cell: the mean of its four corners.
        assert_eq!(g.depth_at(50.0, 25.0), (100.0 + 110.0 + 90.0 + 100.0) / 4.0);
        assert_eq!(g.depth_at(-500.0, 0.0), 100.0);
        assert_eq!(g.depth_at(900.0, 900.0), 120.0);
    }

    fn ocean(grid: Option<Grid>, bathymetry: Option<Bathymetry>) -> Ocean {
        Ocean {
            depth_m: 120.0,
            profile: Profile {
                z: vec![0.0, 120.0],
                c: vec![1500.0, 1500.0],
            },
            profiles: None,
            placed: None,
            bottom: Bottom::Rigid,
            bathymetry,
            grid,
        }
    }

    #[test]
    fn a_plane_over_the_grid_samples_its_crossings_and_midpoints() {
        let o = ocean(Some(grid()), None);
        // Along y = 0 in +x: a line from 100 m down to 120 m at the last nodes, flat beyond
        // to 300 m (the points between, on those lines, dropped).
        let p = o.plane(0.0, 0.0, 0.0, 300.0);
        let b = p.bathymetry.unwrap();
        assert_eq!(b.r, vec![0.0, 200.0, 300.0]);
        assert_eq!(b.d, vec![100.0, 120.0, 120.0]);
        // Along y = 25 (between rows of nodes): 95 m, 105 m, 115 m at the nodes' x, kept
        // where the slope changes.
        let b = o.plane(0.0, 25.0, 0.0, 300.0).bathymetry.unwrap();
        assert_eq!((b.r.len(), b.d[0]), (3, 95.0));
        // Diagonally, every depth is the grid's own at that point.
        let p = o.plane(10.0, 5.0, 0.4, 250.0).bathymetry.unwrap();
        for (r, d) in p.r.iter().zip(&p.d) {
            assert_eq!(*d, o.floor_at(10.0 + r * 0.4f64.cos(), 5.0 + r * 0.4f64.sin()));
        }
    }

    #[test]
    fn a_section_lies_along_x_in_a_run() {
        let b = Bathymetry {
            r: vec![0.0, 1000.0],
            d: vec![100.0, 50.0],
        };
        let o = ocean(None, Some(b));
        assert_eq!(o.floor_at(-10.0, 7.0), 100.0);
        assert_eq!(o.floor_at(500.0, 7.0), 75.0);
        // From x = 500 towards −x: the section read backwards, flat at 100 m past x = 0.
        let p = o
            .plane(500.0, 0.0, std::f64::consts::PI, 800.0)
            .bathymetry
            .unwrap();
        assert_eq!(p.r.len(), 3);
        assert!((p.d[0] - 75.0).abs() < 1e-9 && (p.d[1] - 100.0).abs() < 1e-9 && p.d[2] == 100.0);
        // Across it (along y) the water is level at the point's depth.
        let p = o
            .plane(500.0, 0.0, std::f64::consts::FRAC_PI_2, 800.0)
            .bathymetry
            .unwrap();
        assert!(p.d.iter().all(|&d| (d - 75.0).abs() < 1e-9));
    }

    /// Profiles placed in the plane blend by inverse distance (1/d²): a profile's own water
    /// at its point, the mean of two halfway between them (on the nodes of both), and a
    /// plane between them takes that water every 50 m or closer, from the source's point.
    #[test]
    fn placed_profiles_blend_by_inverse_distance_along_a_plane() {
        let a = Profile {
            z: vec![0.0, 120.0],
            c: vec![1500.0, 1500.0],
        };
        let b = Profile {
            z: vec![0.0, 60.0, 120.0],
            c: vec![1520.0, 1490.0, 1490.0],
        };
        let placed = Placed::new(vec![[0.0, 0.0], [1000.0, 0.0]], vec![a.clone(), b.clone()]);
        assert_eq!(placed.at(0.0, 0.0), a);
        assert_eq!(placed.at(1000.0, 0.0), b);
        let close = |p: &Profile, c: &[f64]| {
            p.z == [0.0, 60.0, 120.0] && p.c.iter().zip(c).all(|(a, b)| (a - b).abs() < 1e-9)
        };
        let mid = placed.at(500.0, 0.0);
        assert!(close(&mid, &[1510.0, 1495.0, 1495.0]), "{mid:?}");
        // A quarter of the way: weights 1/250² and 1/750², 9 : 1.
        assert!((placed.at(250.0, 0.0).speed(0.0) - (9.0 * 1500.0 + 1520.0) / 10.0).abs() < 1e-9);
        let o = Ocean {
            placed: Some(placed.clone()),
            ..ocean(None, None)
        };
        let p = o.plane(0.0, 0.0, 0.0, 1000.0);
        assert!(p.placed.is_none() && p.profile == a);
        let along = p.profiles.unwrap();
        assert_eq!((along.range_m.len(), along.range_m[1]), (21, 50.0));
        assert!(close(&along.at(500.0), &mid.c));
        // Along y from halfway, every point is as far from one as from the other: the mean.
        let across = o.plane(500.0, 0.0, std::f64::consts::FRAC_PI_2, 1000.0);
        let along_y = across.profiles.map_or(vec![across.profile], |p| p.profiles);
        assert!(along_y.iter().all(|p| close(p, &mid.c)));
    }
}
