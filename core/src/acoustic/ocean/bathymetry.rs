//! A seabed that changes along the path (issue 48): depth linear in range between points, as
//! Bellhop's 'L' (piecewise-linear) bathymetry takes them, constant beyond the last point.

use serde::Serialize;

/// A section of the sea floor along the direction of propagation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bathymetry {
    /// Ranges of the points, m, increasing from 0 at the source.
    pub r: Vec<f64>,
    /// The depth at each point, m.
    pub d: Vec<f64>,
}

impl Bathymetry {
    /// The segment holding range `r`: i with r[i] ≤ r < r[i + 1]; the last point's index
    /// beyond it (where the seabed is flat).
    pub fn segment(&self, r: f64) -> usize {
        self.r.partition_point(|&ri| ri <= r).saturating_sub(1)
    }

    /// The seabed's depth and slope (dD/dr, positive where it deepens) in segment `i` at `r`.
    pub fn in_segment(&self, i: usize, r: f64) -> (f64, f64) {
        match (self.r.get(i + 1), self.d.get(i + 1)) {
            (Some(&r1), Some(&d1)) => {
                let m = (d1 - self.d[i]) / (r1 - self.r[i]);
                (self.d[i] + m * (r - self.r[i]), m)
            }
            _ => (self.d[i], 0.0),
        }
    }

    /// The seabed's depth at range `r`.
    pub fn depth(&self, r: f64) -> f64 {
        self.in_segment(self.segment(r), r).0
    }

    /// The shallowest point.
    pub fn shallowest(&self) -> f64 {
        self.d.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_linear_between_points_and_flat_beyond() {
        let b = Bathymetry {
            r: vec![0.0, 1000.0, 3000.0],
            d: vec![200.0, 100.0, 100.0],
        };
        assert_eq!(b.depth(0.0), 200.0);
        assert_eq!(b.depth(500.0), 150.0);
        assert_eq!(b.in_segment(b.segment(500.0), 500.0), (150.0, -0.1));
        assert_eq!(b.depth(2000.0), 100.0);
        assert_eq!(b.in_segment(b.segment(9000.0), 9000.0), (100.0, 0.0));
        assert_eq!(b.shallowest(), 100.0);
    }
}
