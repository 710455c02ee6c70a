//! Range culling: a uniform grid over (x, y) with cells at least as wide as the largest
//! range at which anything is heard, so a query visits only the 3 × 3 cells around a point.
//!
//! The grid is dense over the agents' bounding box and rebuilt by a counting sort, so a
//! rebuild is O(N + cells) with no allocation in steady state and a lookup is arithmetic.

use nalgebra::Vector2;

use crate::engine::floor_to_i64;

#[derive(Debug, Default)]
pub struct Grid {
    /// Requested cell width (the reach); the actual one may be larger for sparse swarms.
    min_cell: f64,
    cell: f64,
    origin: (f64, f64),
    dims: (usize, usize),
    /// `start[c]..start[c + 1]` indexes `order` for cell c.
    start: Vec<u32>,
    order: Vec<u32>,
    /// Position of `order[i]`, so that a scan of a cell reads contiguous memory.
    filed: Vec<Vector2<f64>>,
    keys: Vec<u32>,
}

impl Grid {
    pub fn new(cell_m: f64) -> Grid {
        Grid {
            min_cell: cell_m,
            cell: cell_m,
            ..Default::default()
        }
    }

    fn key_of(&self, p: &Vector2<f64>) -> (i64, i64) {
        (
            floor_to_i64((p.x - self.origin.0) / self.cell),
            floor_to_i64((p.y - self.origin.1) / self.cell),
        )
    }

    /// Re-files every agent.
    pub fn rebuild(&mut self, positions: impl Iterator<Item = Vector2<f64>> + Clone) {
        let (mut x0, mut y0, mut x1, mut y1) =
            (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut n = 0usize;
        for p in positions.clone() {
            x0 = x0.min(p.x);
            y0 = y0.min(p.y);
            x1 = x1.max(p.x);
            y1 = y1.max(p.y);
            n += 1;
        }
        if n == 0 || !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
            self.dims = (0, 0);
            return;
        }
        // Keep at most ~4 cells per agent: a sparse swarm gets wider cells (still ≥ reach,
        // so the 3 × 3 neighbourhood still covers it).
        self.cell = self.min_cell;
        // Counted in floating point: a tiny reach would overflow an integer count.
        let cells_for = |c: f64| (((x1 - x0) / c).floor() + 1.0) * (((y1 - y0) / c).floor() + 1.0);
        while cells_for(self.cell) > (4 * n + 16) as f64 {
            self.cell *= 2.0;
        }
        self.origin = (x0, y0);
        self.dims = (
            ((x1 - x0) / self.cell).floor() as usize + 1,
            ((y1 - y0) / self.cell).floor() as usize + 1,
        );
        let cells = self.dims.0 * self.dims.1;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.keys.clear();
        for p in positions.clone() {
            let (cx, cy) = self.key_of(&p);
            let c = cy as usize * self.dims.0 + cx as usize;
            self.keys.push(c as u32);
            self.start[c + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        self.filed.clear();
        self.filed.resize(n, Vector2::zeros());
        let mut fill = self.start.clone();
        for ((i, &c), p) in self.keys.iter().enumerate().zip(positions) {
            let slot = fill[c as usize] as usize;
            self.order[slot] = i as u32;
            self.filed[slot] = p;
            fill[c as usize] += 1;
        }
    }

    /// Calls `f(a, b, d²)` once for every unordered pair of agents a < b in the same or
    /// adjacent cells (the pairs [`Grid::near`] would pair up), with their squared distance:
    /// each cell against itself and its four forward neighbours.
    pub fn for_each_pair(&self, mut f: impl FnMut(u32, u32, f64)) {
        let (w, h) = self.dims;
        let range = |c: usize| self.start[c] as usize..self.start[c + 1] as usize;
        for cy in 0..h {
            for cx in 0..w {
                let own = range(cy * w + cx);
                for i in own.clone() {
                    let (a, p) = (self.order[i], self.filed[i]);
                    for j in i + 1..own.end {
                        let b = self.order[j];
                        f(a.min(b), a.max(b), (self.filed[j] - p).norm_squared());
                    }
                }
                let forward = [
                    (cx + 1, cy),
                    (cx.wrapping_sub(1), cy + 1),
                    (cx, cy + 1),
                    (cx + 1, cy + 1),
                ];
                for (x, y) in forward {
                    if x >= w || y >= h {
                        continue;
                    }
                    let other = range(y * w + x);
                    for i in own.clone() {
                        let (a, p) = (self.order[i], self.filed[i]);
                        for j in other.clone() {
                            let b = self.order[j];
                            f(a.min(b), a.max(b), (self.filed[j] - p).norm_squared());
                        }
                    }
                }
            }
        }
    }

    /// How far any agent has moved from where it was filed: the largest
    /// ‖positions[a] − filed(a)‖ (infinite before the first filing).
    pub fn drift(&self, positions: &[Vector2<f64>]) -> f64 {
        if self.order.len() != positions.len() {
            return f64::INFINITY;
        }
        (self.order.iter().zip(&self.filed))
            .map(|(&a, f)| (positions[a as usize] - f).norm())
            .fold(0.0, f64::max)
    }

    /// Agents in the 3 × 3 cells around `p` that are within `within` of it in (x, y) as
    /// filed, in ascending id order (so scheduling order, and with it the results, do not
    /// depend on the grid). The test keeps a relative margin of 10⁻⁹ in d², so a caller's
    /// exact test of the distance still decides at the edge; `f64::INFINITY` keeps every
    /// agent of the cells.
    pub fn near(&self, p: &Vector2<f64>, within: f64, out: &mut Vec<u32>) {
        out.clear();
        let limit2 = within * within * (1.0 + 1e-9);
        let (cx, cy) = self.key_of(p);
        let (w, h) = (self.dims.0 as i64, self.dims.1 as i64);
        for y in (cy - 1).max(0)..=(cy + 1).min(h - 1) {
            for x in (cx - 1).max(0)..=(cx + 1).min(w - 1) {
                let c = (y * w + x) as usize;
                let cell = self.start[c] as usize..self.start[c + 1] as usize;
                out.extend(
                    cell.filter(|&i| (self.filed[i] - p).norm_squared() <= limit2)
                        .map(|i| self.order[i]),
                );
            }
        }
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_is_how_far_the_farthest_agent_moved_since_filing() {
        let mut pts: Vec<Vector2<f64>> = (0..50)
            .map(|i| Vector2::new(i as f64 * 3.0, (i % 7) as f64))
            .collect();
        let mut g = Grid::new(10.0);
        assert_eq!(g.drift(&pts), f64::INFINITY, "never filed");
        g.rebuild(pts.iter().copied());
        assert_eq!(g.drift(&pts), 0.0);
        pts[17].x += 3.0;
        pts[4].y -= 4.0;
        pts[30] += Vector2::new(3.0, 4.0);
        assert_eq!(g.drift(&pts), 5.0);
    }

    #[test]
    fn near_returns_every_agent_within_one_cell_width() {
        let pts: Vec<Vector2<f64>> = (0..200)
            .map(|i| Vector2::new((i * 37 % 1000) as f64, (i * 91 % 1000) as f64))
            .collect();
        for cell in [120.0, 3.0] {
            let mut g = Grid::new(cell);
            g.rebuild(pts.iter().copied());
            let mut out = Vec::new();
            for p in &pts {
                g.near(p, f64::INFINITY, &mut out);
                for (j, q) in pts.iter().enumerate() {
                    if (q - p).norm() <= cell {
                        assert!(out.binary_search(&(j as u32)).is_ok(), "cell {cell}");
                    }
                }
                // Within a radius: exactly the agents that close (none lost at the edge).
                let r = cell * 0.6;
                let mut within = out.clone();
                within.retain(|&j| (pts[j as usize] - p).norm() <= r);
                g.near(p, r, &mut out);
                assert!(within.iter().all(|j| out.binary_search(j).is_ok()), "cell {cell}");
                assert!(
                    out.iter()
                        .all(|&j| (pts[j as usize] - p).norm() <= r * (1.0 + 1e-9))
                );
            }
        }
    }

    #[test]
    fn pairs_are_the_pairs_near_finds_each_once() {
        let pts: Vec<Vector2<f64>> = (0..300)
            .map(|i| Vector2::new((i * 37 % 500) as f64 * 0.7, (i * 91 % 400) as f64 * 0.9))
            .collect();
        for cell in [40.0, 7.0] {
            let mut g = Grid::new(cell);
            g.rebuild(pts.iter().copied());
            let mut pairs = Vec::new();
            g.for_each_pair(|a, b, d2| {
                assert!(a < b);
                assert_eq!(d2, (pts[a as usize] - pts[b as usize]).norm_squared());
                pairs.push((a, b));
            });
            let mut expected = Vec::new();
            let mut out = Vec::new();
            for (a, p) in pts.iter().enumerate() {
                g.near(p, f64::INFINITY, &mut out);
                expected.extend(out.iter().filter(|&&b| b as usize > a).map(|&b| (a as u32, b)));
            }
            pairs.sort_unstable();
            assert_eq!(pairs, expected, "cell {cell}");
        }
    }
}
