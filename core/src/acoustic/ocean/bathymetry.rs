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

    /// Where an arc from range `r0` to `r_end` first meets this seabed, and the seabed's slope
    /// there: `depth_at(dr)` is the arc's depth `dr` beyond `r0` (monotonic along one arc), and
    /// `level(m)` the `dr` where the arc's slope is `m`. Between two points of the bathymetry the
    /// seabed is a line and the arc a circle, so their difference is convex or concave: its sign
    /// at the ends and at its extremum finds every crossing, then bisection the first to 10⁻⁹ m.
    pub(super) fn first_hit(
        &self,
        r0: f64,
        r_end: f64,
        depth_at: impl Fn(f64) -> f64,
        level: impl Fn(f64) -> Option<f64>,
    ) -> Option<(f64, f64)> {
        let mut i = self.segment(r0);
        let mut ra = r0;
        while ra < r_end {
            let rb = self.r.get(i + 1).map_or(r_end, |&next| next.min(r_end));
            let (_, m) = self.in_segment(i, ra);
            // Below the seabed where positive.
            // The arc starts in the water (a reflected ray a nanometre above the seabed).
            let f = |x: f64| depth_at(x - r0) - self.in_segment(i, x).0;
            let mut xs = vec![ra];
            if let Some(dr) = level(m).filter(|dr| *dr > ra - r0 && *dr < rb - r0) {
                xs.push(r0 + dr);
            }
            xs.push(rb);
            for w in xs.windows(2) {
                if f(w[1]) >= 0.0 {
                    let (mut lo, mut hi) = (w[0], w[1]);
                    while hi - lo > 1e-9 * (1.0 + hi) {
                        let mid = 0.5 * (lo + hi);
                        if f(mid) >= 0.0 { hi = mid } else { lo = mid }
                    }
                    return Some((lo, m));
                }
            }
            ra = rb;
            i += 1;
        }
        None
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
