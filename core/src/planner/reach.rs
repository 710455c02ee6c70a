//! π as the channel gives it (issue 49, `planner.pi = "channel"`): a pair is in contact where
//! the mean SNR of its link, at the two cells' depths and their horizontal distance, is at
//! least the SNR π asks for. On a grid the horizontal distance between two cell centres is
//! the root of a whole number, so the margins are a table over (layer, layer, dx² + dy²),
//! filled once by the caller from the channel (the planner does no acoustics).

use super::grid::{Cell, GridMap};

/// The most a pair can fall short, dB: where no ray arrives at all the shortfall is this,
/// so that a plan through a shadow costs a great deal without being forbidden outright.
pub const MAX_SHORTFALL_DB: f64 = 100.0;

/// Mean SNR margins (SNR less the SNR π asks for, dB) between every two layers at every
/// whole squared horizontal distance up to `d2_max` cells²; beyond it, out of reach.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    layers: usize,
    d2_max: usize,
    margin_db: Vec<f32>,
}

impl Reach {
    /// The table of `margin(la, lb, d2)` for `layers` layers up to `d2_max`.
    pub fn new(layers: usize, d2_max: usize, mut margin: impl FnMut(usize, usize, usize) -> f64) -> Reach {
        let mut margin_db = Vec::with_capacity(layers * layers * (d2_max + 1));
        for la in 0..layers {
            for lb in 0..layers {
                margin_db.extend((0..=d2_max).map(|d2| margin(la, lb, d2).max(-MAX_SHORTFALL_DB) as f32));
            }
        }
        Reach {
            layers,
            d2_max,
            margin_db,
        }
    }

    /// The margin between layers `la` and `lb` at squared horizontal distance `d2`, dB.
    pub fn margin_db(&self, la: usize, lb: usize, d2: usize) -> f64 {
        if d2 > self.d2_max {
            return -MAX_SHORTFALL_DB;
        }
        self.margin_db[(la * self.layers + lb) * (self.d2_max + 1) + d2] as f64
    }

    /// How many dB the link between cells `a` and `b` falls short (0 if it holds).
    #[inline(never)]
    pub fn shortfall_db(&self, map: &GridMap, a: Cell, b: Cell) -> f64 {
        (-self.margin_db(map.layer(a), map.layer(b), map.planar_d2(a, b))).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Margins are read back by layer pair and squared distance, floored at the shortfall
    /// cap, and out of reach beyond the table.
    #[test]
    fn margins_are_read_by_layers_and_squared_distance() {
        let map = GridMap::open(4, 4, 2.0).with_layers(&[10.0, 30.0], true);
        let reach = Reach::new(2, 18, |la, lb, d2| {
            10.0 * la as f64 - lb as f64 - d2 as f64 - if d2 == 17 { 1e9 } else { 0.0 }
        });
        let (a, b) = (map.cell_in(0, 0, 1), map.cell_in(3, 1, 0)); // d² = 9 + 1
        assert_eq!(reach.margin_db(1, 0, 10), 0.0);
        assert_eq!(reach.shortfall_db(&map, a, b), 0.0);
        assert_eq!(reach.shortfall_db(&map, b, a), 11.0); // 0 − 1 − 10
        assert_eq!(reach.margin_db(0, 0, 17), -MAX_SHORTFALL_DB);
        assert_eq!(reach.margin_db(0, 0, 19), -MAX_SHORTFALL_DB);
    }
}
