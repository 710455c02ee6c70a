//! Range culling: a uniform grid over (x, y) with cells as wide as the largest range at which
//! anything is heard, so a broadcast visits only the 3 × 3 cells around its sender.


use nalgebra::Vector2;

#[derive(Debug, Default)]
pub struct Grid {
    cell: f64,
    cells: rustc_hash::FxHashMap<(i64, i64), Vec<u32>>,
}

impl Grid {
    pub fn new(cell_m: f64) -> Grid {
        Grid {
            cell: cell_m,
            cells: Default::default(),
        }
    }

    fn key(&self, p: &Vector2<f64>) -> (i64, i64) {
        ((p.x / self.cell).floor() as i64, (p.y / self.cell).floor() as i64)
    }

    /// Re-files every agent, keeping the cells' allocations.
    pub fn rebuild(&mut self, positions: impl Iterator<Item = Vector2<f64>>) {
        for v in self.cells.values_mut() {
            v.clear();
        }
        for (i, p) in positions.enumerate() {
            let k = self.key(&p);
            self.cells.entry(k).or_default().push(i as u32);
        }
    }

    /// Agents in the 3 × 3 cells around `p`, in ascending id order (so scheduling order,
    /// and with it the results, do not depend on the grid).
    pub fn near(&self, p: &Vector2<f64>, out: &mut Vec<u32>) {
        self.near_unordered(p, out);
        out.sort_unstable();
    }

    /// Like [`Grid::near`], in no particular order (for order-free uses such as distances).
    pub fn near_unordered(&self, p: &Vector2<f64>, out: &mut Vec<u32>) {
        out.clear();
        let (cx, cy) = self.key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = self.cells.get(&(cx + dx, cy + dy)) {
                    out.extend_from_slice(v);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_returns_every_agent_within_one_cell_width() {
        let pts: Vec<Vector2<f64>> = (0..200)
            .map(|i| Vector2::new((i * 37 % 1000) as f64, (i * 91 % 1000) as f64))
            .collect();
        let mut g = Grid::new(120.0);
        g.rebuild(pts.iter().copied());
        let mut out = Vec::new();
        for p in &pts {
            g.near(p, &mut out);
            for (j, q) in pts.iter().enumerate() {
                if (q - p).norm() <= 120.0 {
                    assert!(out.binary_search(&(j as u32)).is_ok());
                }
            }
        }
    }
}
