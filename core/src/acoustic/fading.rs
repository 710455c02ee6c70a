//! Small-scale fading: a power gain |h|² of mean 1 per packet and link, on top of the mean
//! received power of the propagation model (`channel.fading`, with `loss = "snr"`).
//!
//! h = √(K/(K+1)) + √(1/(K+1)) · w with w circular complex Gaussian of unit power: Rayleigh
//! fading is K = 0 (|h|² exponential), Rician fading with factor K keeps a steady part K times
//! the scattered one (UnetStack's default channel draws Rician fading the same way). The draws
//! are [`uniform`] draws keyed by (seed, link, packet), so they are independent per link and
//! per packet and the same in every run of the scenario and seed.

use serde::Serialize;

use super::loss::{DRAW_FADE_AMPLITUDE, DRAW_FADE_PHASE, uniform};

/// Fading of each packet's received power.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "fading", rename_all = "kebab-case")]
pub enum Fading {
    None,
    Rayleigh,
    /// K: the steady (line-of-sight) part's power over the scattered part's.
    Rician {
        k: f64,
    },
}

impl Fading {
    /// The power gain of packet `seq` from `from` to `to` (1 without fading).
    pub fn gain(&self, seed: u64, from: u64, to: u64, seq: u64) -> f64 {
        let k = match *self {
            Fading::None => return 1.0,
            Fading::Rayleigh => 0.0,
            Fading::Rician { k } => k,
        };
        // |w|² = −ln u is exponential of mean 1 (u in (0, 1]); its phase is uniform.
        let scattered = -(1.0 - uniform(seed, DRAW_FADE_AMPLITUDE, from, to, seq)).ln();
        let phase = std::f64::consts::TAU * uniform(seed, DRAW_FADE_PHASE, from, to, seq);
        let (a2, b2) = (k / (k + 1.0), 1.0 / (k + 1.0));
        a2 + b2 * scattered + 2.0 * (a2 * b2 * scattered).sqrt() * phase.cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains(f: Fading, n: u64) -> Vec<f64> {
        let mut g: Vec<f64> = (0..n).map(|i| f.gain(11, 3, 4, i)).collect();
        g.sort_by(f64::total_cmp);
        g
    }

    /// Kolmogorov–Smirnov distance between sorted draws and a CDF.
    fn ks(sorted: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
        let n = sorted.len() as f64;
        sorted
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let c = cdf(x);
                (c - i as f64 / n).abs().max((c - (i + 1) as f64 / n).abs())
            })
            .fold(0.0, f64::max)
    }

    /// Rayleigh fading's power gain is exponential of mean 1: P(|h|² ≤ x) = 1 − e^(−x). With
    /// 100,000 draws the KS distance of a correct sampler stays below 1.63/√n = 0.0052 with
    /// probability 0.99 (the KS table's 1 % point).
    #[test]
    fn rayleigh_power_is_exponential() {
        let g = gains(Fading::Rayleigh, 100_000);
        let d = ks(&g, |x| 1.0 - (-x).exp());
        assert!(d < 0.0052, "KS distance {d}");
    }

    /// Rician fading's power gain: the CDF is 1 − Q₁(√(2K), x·√(2(K+1))) (Marcum Q), here by
    /// integrating its density f(x) = (K+1) e^(−K−(K+1)x) I₀(2√(K(K+1)x)) numerically; mean 1
    /// and variance (1 + 2K)/(K + 1)² (Simon & Alouini, *Digital Communication over Fading
    /// Channels*, 2nd ed., §2.2.1.2).
    #[test]
    fn rician_power_matches_its_density_and_moments() {
        for k in [1.0, 4.0, 10.0] {
            let g = gains(Fading::Rician { k }, 100_000);
            let n = g.len() as f64;
            let mean = g.iter().sum::<f64>() / n;
            let var = g.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
            let want_var = (1.0 + 2.0 * k) / (k + 1.0).powi(2);
            assert!((mean - 1.0).abs() < 0.01, "K {k}: mean {mean}");
            assert!(
                (var / want_var - 1.0).abs() < 0.03,
                "K {k}: variance {var} against {want_var}"
            );
            // The CDF on a fine grid by the trapezoid rule, read by linear interpolation.
            let density =
                |x: f64| (k + 1.0) * (-k - (k + 1.0) * x).exp() * bessel_i0(2.0 * (k * (k + 1.0) * x).sqrt());
            let (h, top) = (1e-4, 8.0);
            let mut cdf = vec![0.0];
            for i in 0..(top / h) as usize {
                let x = i as f64 * h;
                cdf.push(cdf[i] + 0.5 * h * (density(x) + density(x + h)));
            }
            let at = |x: f64| {
                let i = ((x / h) as usize).min(cdf.len() - 2);
                cdf[i] + (x / h - i as f64) * (cdf[i + 1] - cdf[i])
            };
            let d = ks(&g, at);
            assert!(d < 0.0052, "K {k}: KS distance {d}");
        }
    }

    /// Modified Bessel function I₀ by its power series Σ ((x/2)^m / m!)², enough terms for x ≤ 40.
    fn bessel_i0(x: f64) -> f64 {
        let (mut sum, mut term) = (1.0, 1.0);
        for m in 1..200 {
            term *= (x / 2.0) / m as f64;
            sum += term * term;
            if term * term < 1e-17 * sum {
                break;
            }
        }
        sum
    }

    #[test]
    fn no_fading_is_unit_gain_and_draws_are_keyed() {
        assert_eq!(Fading::None.gain(1, 2, 3, 4), 1.0);
        let f = Fading::Rayleigh;
        assert_eq!(f.gain(1, 2, 3, 4), f.gain(1, 2, 3, 4));
        assert_ne!(f.gain(1, 2, 3, 4), f.gain(1, 3, 2, 4));
        assert_ne!(f.gain(1, 2, 3, 4), f.gain(1, 2, 3, 5));
    }
}
