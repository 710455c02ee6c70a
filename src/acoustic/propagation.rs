//! Underwater acoustic propagation (ARCHITECTURE.md §5): sound speed, absorption, transmission loss,
//! ambient noise, and bit and packet error rates.

/// Mackenzie (1981), "Nine-term equation for sound speed in the oceans", JASA 70(3):807–812.
/// `t_c` in °C (2–30), `s_psu` in psu (25–40), `depth_m` (0–8000). Returns m/s.
pub fn mackenzie(t_c: f64, s_psu: f64, depth_m: f64) -> f64 {
    let (t, s, d) = (t_c, s_psu - 35.0, depth_m);
    1448.96 + 4.591 * t - 5.304e-2 * t * t
        + 2.374e-4 * t.powi(3)
        + 1.340 * s
        + 1.630e-2 * d
        + 1.675e-7 * d * d
        - 1.025e-2 * t * s
        - 7.139e-13 * t * d.powi(3)
}

/// Thorp absorption α(f) in dB/km for f in kHz (valid above ~0.4 kHz):
/// 0.11f²/(1+f²) + 44f²/(4100+f²) + 2.75e−4 f² + 0.003.
pub fn thorp_db_per_km(f_khz: f64) -> f64 {
    let f2 = f_khz * f_khz;
    0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 2.75e-4 * f2 + 0.003
}

/// Transmission loss TL = k·10·log10(d_m) + d_km·α(f), dB (spreading factor k: 1 cylindrical,
/// 2 spherical, 1.5 "practical"). Distances below 1 m count as 1 m.
pub fn transmission_loss_db(distance_m: f64, f_khz: f64, k: f64) -> f64 {
    let d = distance_m.max(1.0);
    k * 10.0 * d.log10() + d / 1000.0 * thorp_db_per_km(f_khz)
}

/// Wenz-type ambient noise power spectral density in dB re µPa²/Hz at f kHz, with wind
/// speed `wind_mps` and shipping activity `shipping` in [0, 1] (Stojanovic 2007, "On the
/// relationship between capacity and distance in an underwater acoustic communication
/// channel", Eq. 7): turbulence, shipping, wind and thermal terms summed in power.
pub fn noise_psd_db(f_khz: f64, wind_mps: f64, shipping: f64) -> f64 {
    let lf = f_khz.log10();
    let turbulence = 17.0 - 30.0 * lf;
    let ship = 40.0 + 20.0 * (shipping - 0.5) + 26.0 * lf - 60.0 * (f_khz + 0.03).log10();
    let wind = 50.0 + 7.5 * wind_mps.sqrt() + 20.0 * lf - 40.0 * (f_khz + 0.4).log10();
    let thermal = -15.0 + 20.0 * lf;
    to_db(
        [turbulence, ship, wind, thermal]
            .iter()
            .map(|x| from_db(*x))
            .sum(),
    )
}

pub fn from_db(x: f64) -> f64 {
    10f64.powf(x / 10.0)
}

pub fn to_db(x: f64) -> f64 {
    10.0 * x.log10()
}

/// Digital modulations with a closed-form BER in AWGN.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Modulation {
    /// Coherent BPSK: ½ erfc(√(Eb/N0)).
    Bpsk,
    /// Coherent orthogonal BFSK: ½ erfc(√(Eb/N0 / 2)) (ARCHITECTURE.md §5).
    Bfsk,
}

/// Bit error rate for a linear Eb/N0.
pub fn ber(m: Modulation, eb_n0: f64) -> f64 {
    let x = match m {
        Modulation::Bpsk => eb_n0,
        Modulation::Bfsk => eb_n0 / 2.0,
    };
    0.5 * libm::erfc(x.max(0.0).sqrt())
}

/// Packet error rate PER = 1 − (1 − BER)^bits.
pub fn per(ber: f64, bits: u32) -> f64 {
    1.0 - (1.0 - ber).powi(bits as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thorp_check_values() {
        // ARCHITECTURE.md §5: 1.187 / 6.105 / 17.47 dB/km at 10 / 25 / 50 kHz.
        assert!(
            (thorp_db_per_km(10.0) - 1.187).abs() < 5e-4,
            "{}",
            thorp_db_per_km(10.0)
        );
        assert!(
            (thorp_db_per_km(25.0) - 6.105).abs() < 5e-4,
            "{}",
            thorp_db_per_km(25.0)
        );
        assert!(
            (thorp_db_per_km(50.0) - 17.47).abs() < 5e-3,
            "{}",
            thorp_db_per_km(50.0)
        );
    }

    #[test]
    fn noise_check_value() {
        // ARCHITECTURE.md §5: 29.37 dB re µPa²/Hz at 25 kHz, wind 1 m/s, shipping 0.
        let n = noise_psd_db(25.0, 1.0, 0.0);
        assert!((n - 29.37).abs() < 5e-3, "{n}");
    }

    #[test]
    fn transmission_loss_check_value() {
        // ARCHITECTURE.md §5: TL(1 km, 25 kHz, k = 1.5) = 51.10 dB.
        let tl = transmission_loss_db(1000.0, 25.0, 1.5);
        assert!((tl - 51.10).abs() < 5e-3, "{tl}");
    }

    #[test]
    fn mackenzie_check_value() {
        // ARCHITECTURE.md §5: 27 °C, 35 psu, 10 m → 1539.1 m/s.
        let c = mackenzie(27.0, 35.0, 10.0);
        assert!((c - 1539.1).abs() < 0.05, "{c}");
    }

    #[test]
    fn ber_reference_points() {
        // BPSK at Eb/N0 = 9.6 dB has BER ≈ 1e−5 (Proakis, Digital Communications, Fig. 5.2-4);
        // BFSK needs 3 dB more for the same BER.
        let b = ber(Modulation::Bpsk, from_db(9.6));
        assert!((b / 1e-5 - 1.0).abs() < 0.1, "{b}");
        assert!((ber(Modulation::Bfsk, from_db(12.6)) / b - 1.0).abs() < 0.05);
        assert_eq!(ber(Modulation::Bpsk, 0.0), 0.5);
        assert!((per(1e-3, 100) - (1.0 - 0.999f64.powi(100))).abs() < 1e-15);
    }
}
