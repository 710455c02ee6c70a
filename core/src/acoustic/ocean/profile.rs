//! Sound-speed profiles c(z): nodes (depth, speed) with c linear between them, as Bellhop's
//! `C` (c-linear) interpolation takes them, so that both trace the same water.

use serde::Serialize;

/// The canonical Munk profile (Munk 1974; Jensen et al., *Computational Ocean Acoustics*,
/// 2nd ed., Eq. 5.98): c(z) = 1500 (1 + ε (η − 1 + e^(−η))), η = 2 (z − 1300) / 1300,
/// ε = 0.00737.
pub fn munk(z_m: f64) -> f64 {
    let eta = 2.0 * (z_m - 1300.0) / 1300.0;
    1500.0 * (1.0 + 0.00737 * (eta - 1.0 + (-eta).exp()))
}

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

    /// The layer holding depth `z`: index i with z[i] ≤ z ≤ z[i + 1] (clamped to the water).
    pub fn layer(&self, z: f64) -> usize {
        let i = self.z.partition_point(|&zi| zi <= z);
        i.clamp(1, self.z.len() - 1) - 1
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
}
