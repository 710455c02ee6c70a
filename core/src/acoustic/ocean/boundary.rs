//! The ocean's boundaries: a pressure-release surface and a seabed that is a lossy fluid
//! half-space (or rigid, or pressure-release), with the plane-wave (Rayleigh) reflection
//! coefficient of Jensen et al., *Computational Ocean Acoustics*, 2nd ed., §1.6.

use nalgebra::Complex;
use serde::Serialize;

/// Water density, kg/m³ (the reference of a seabed's density, as Bellhop's 1 g/cm³).
pub const WATER_DENSITY_KG_M3: f64 = 1000.0;

/// What is below the water.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Bottom {
    /// A fluid half-space: compressional speed, density and attenuation in dB per wavelength.
    Fluid {
        sound_speed_mps: f64,
        density_kg_m3: f64,
        attenuation_db_per_wavelength: f64,
    },
    /// Reflection coefficient +1.
    Rigid,
    /// Reflection coefficient −1.
    Vacuum,
}

/// 1 / (40 π log10 e): converts dB per wavelength into the imaginary part of the wavenumber
/// relative to its real part (Jensen et al. Eq. 1.46).
const DB_PER_WAVELENGTH: f64 = 1.0 / (40.0 * std::f64::consts::PI * std::f64::consts::LOG10_E);

impl Bottom {
    /// The plane-wave reflection coefficient at grazing angle `theta` (radians from the
    /// horizontal) for water of speed `c_water` just above:
    /// R = (ρ₂ k₁z − ρ₁ k₂z) / (ρ₂ k₁z + ρ₁ k₂z), with k₂ = (ω / c₂)(1 + i η α) and
    /// Im k₂z ≥ 0 (a wave that decays into the seabed).
    pub fn reflection(&self, theta: f64, c_water: f64) -> Complex<f64> {
        match *self {
            Bottom::Rigid => Complex::new(1.0, 0.0),
            Bottom::Vacuum => Complex::new(-1.0, 0.0),
            Bottom::Fluid {
                sound_speed_mps: c2,
                density_kg_m3: rho2,
                attenuation_db_per_wavelength: alpha,
            } => {
                // Wavenumbers over ω, which cancels.
                let (k1z, kr) = (theta.sin() / c_water, theta.cos() / c_water);
                let k2 = Complex::new(1.0, DB_PER_WAVELENGTH * alpha) / c2;
                let mut k2z = (k2 * k2 - kr * kr).sqrt();
                if k2z.im < 0.0 {
                    k2z = -k2z;
                }
                let (a, b) = (rho2 * k1z, WATER_DENSITY_KG_M3 * k2z);
                (a - b) / (a + b)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAND: Bottom = Bottom::Fluid {
        sound_speed_mps: 1600.0,
        density_kg_m3: 1600.0,
        attenuation_db_per_wavelength: 0.0,
    };

    #[test]
    fn normal_incidence_is_the_impedance_contrast() {
        // (ρ₂c₂ − ρ₁c₁) / (ρ₂c₂ + ρ₁c₁) = (1600·1600 − 1000·1500) / (… + …) = 1.06e6 / 4.06e6.
        let r = SAND.reflection(std::f64::consts::FRAC_PI_2, 1500.0);
        assert!((r.re - 1.06 / 4.06).abs() < 1e-12 && r.im.abs() < 1e-12, "{r}");
    }

    #[test]
    fn below_the_critical_angle_a_lossless_seabed_reflects_everything() {
        // cos θc = c₁ / c₂ = 1500 / 1600: θc = 20.36°.
        let critical = (1500.0f64 / 1600.0).acos();
        assert!((critical.to_degrees() - 20.364).abs() < 1e-3);
        for theta in [0.01, 0.5 * critical, 0.999 * critical] {
            let r = SAND.reflection(theta, 1500.0);
            assert!((r.norm() - 1.0).abs() < 1e-9, "{theta}: |R| = {}", r.norm());
        }
        // Just above it, energy enters the seabed.
        assert!(SAND.reflection(1.05 * critical, 1500.0).norm() < 0.99);
        // Attenuation in the seabed takes a little even below it (Jensen et al. Fig. 1.23).
        let lossy = Bottom::Fluid {
            sound_speed_mps: 1600.0,
            density_kg_m3: 1600.0,
            attenuation_db_per_wavelength: 0.5,
        };
        let r = lossy.reflection(0.5 * critical, 1500.0).norm();
        assert!(r < 1.0 && r > 0.9, "{r}");
    }

    #[test]
    fn rigid_and_pressure_release_bottoms() {
        assert_eq!(Bottom::Rigid.reflection(0.3, 1500.0), Complex::new(1.0, 0.0));
        assert_eq!(Bottom::Vacuum.reflection(0.3, 1500.0), Complex::new(-1.0, 0.0));
    }
}
