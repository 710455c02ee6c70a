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
/// 0.11f²/(1+f²) + 44f²/(4100+f²) + 2.75e−4 f² + 0.003, the form ns-3's UanPropModelThorp
/// uses (so the link layer delivers what ns-3's does). Bellhop's `T` option ends in
/// 3.0e−4 f² + 3.3e−3 instead: 0.0159 dB/km more at 25 kHz and 0.0903 dB/km at 60 kHz, what
/// is left of the flat oceans' |ΔTL| against it (`tests::thorp_against_bellhops_form`).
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
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    serde::Serialize,
    strum::EnumString,
    strum::IntoStaticStr,
    strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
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

/// The weight spectrum B_d of the rate-½, constraint-length-9 convolutional code at
/// distances d = 12, 14, …, 26 (the terms ns-3's UanPhyPerUmodem sums; Proakis, Digital
/// Communications, Table 8.2-2's code with d_free = 12).
const UMODEM_SPECTRUM: [(i32, f64); 8] = [
    (12, 33.0),
    (14, 281.0),
    (16, 2179.0),
    (18, 15035.0),
    (20, 105166.0),
    (22, 692330.0),
    (24, 4580007.0),
    (26, 29692894.0),
];

/// Decoded bit error probability of the WHOI Micro-Modem's coded FH-FSK at a SINR of
/// `sinr_db` (taken as Eb/N0, as ns-3's UanPhyPerUmodem does): channel symbol errors
/// p = 1 / (2 + Eb/N0) (noncoherent FSK in fading), and the union bound over the code's
/// weight spectrum, P_b = Σ_d B_d · P_d with P_d = p^d Σ_{k<d} C(d−1+k, k) (1 − p)^k.
pub fn umodem_bit_error(sinr_db: f64) -> f64 {
    let p = 1.0 / (2.0 + from_db(sinr_db));
    UMODEM_SPECTRUM
        .iter()
        .map(|&(d, weight)| {
            // Σ_{k<d} C(d−1+k, k) (1−p)^k, each binomial from the last: C(d+k, k+1) =
            // C(d−1+k, k) · (d+k) / (k+1).
            let (mut term, mut sum) = (1.0, 0.0);
            for k in 0..d {
                sum += term;
                term *= (d + k) as f64 / (k + 1) as f64 * (1.0 - p);
            }
            weight * p.powi(d) * sum
        })
        .sum()
}

/// PER of the Micro-Modem's coded FH-FSK for a `bits`-bit packet: lost when two or more of
/// its bits are in error, 1 − (1 − P_b)^n − n P_b (1 − P_b)^(n−1); certain loss at or below
/// 6 dB and none at or above 10 dB, as in ns-3's UanPhyPerUmodem. ns-3 writes the single-error
/// term with a fixed 288 in place of n, which makes the PER negative for packets shorter than
/// 288 bits at moderate SINR (−0.148 for 160 bits at 8 dB) and too high for longer ones; here
/// n is the packet's own length (results/ns3/README.md).
pub fn umodem_per(sinr_db: f64, bits: u32) -> f64 {
    if sinr_db >= 10.0 {
        return 0.0;
    }
    if sinr_db <= 6.0 {
        return 1.0;
    }
    let pb = umodem_bit_error(sinr_db);
    let n = bits as f64;
    let ok = (1.0 - pb).powf(n) + n * pb * (1.0 - pb).powf(n - 1.0);
    (1.0 - ok).clamp(0.0, 1.0)
}

/// Packet error rate PER = 1 − (1 − BER)^bits.
pub fn per(ber: f64, bits: u32) -> f64 {
    1.0 - (1.0 - ber).powi(bits as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The difference from Bellhop's Thorp (its AttenMod.f90 `T` option: 3.3e−3 + 0.11 f²/(1+f²)
    /// + 44 f²/(4100+f²) + 3.0e−4 f²), dB/km: 0.0159 at 25 kHz, 0.0903 at 60 kHz.
    #[test]
    fn thorp_against_bellhops_form() {
        let bellhop = |f: f64| {
            let f2 = f * f;
            3.3e-3 + 0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 3.0e-4 * f2
        };
        assert!((bellhop(25.0) - thorp_db_per_km(25.0) - 0.015925).abs() < 1e-9);
        assert!((bellhop(60.0) - thorp_db_per_km(60.0) - 0.0903).abs() < 1e-9);
    }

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
    fn umodem_per_against_ns3s_check_value() {
        // ns-3's uan-test.cc: UanPhyPerUmodem::CalcPer(1000-byte packet, 9 dB) = 0.539 ± 0.001,
        // computed with its fixed 288-bit single-error term: the same bit error probability
        // gives that value with 288, and 0.192 with the packet's own 8000 bits.
        let pb = umodem_bit_error(9.0);
        let ns3 = 1.0 - (1.0 - pb).powi(8000) - 288.0 * pb * (1.0 - pb).powi(7999);
        assert!((ns3 - 0.539).abs() < 0.001, "{ns3}");
        assert!(
            (umodem_per(9.0, 8000) - 0.19232).abs() < 1e-4,
            "{}",
            umodem_per(9.0, 8000)
        );
        // Where ns-3's 288 goes negative (160 bits at 8 dB: −0.148), the PER stays a probability.
        let short = 1.0
            - (1.0 - umodem_bit_error(8.0)).powi(160)
            - 288.0 * umodem_bit_error(8.0) * (1.0 - umodem_bit_error(8.0)).powi(159);
        assert!((short + 0.14844).abs() < 1e-4, "{short}");
        assert!(
            (umodem_per(8.0, 160) - 0.04707).abs() < 1e-4,
            "{}",
            umodem_per(8.0, 160)
        );
        assert_eq!((umodem_per(10.0, 8000), umodem_per(6.0, 8)), (0.0, 1.0));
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
