//! The acoustic channel between agents (ARCHITECTURE.md §5): who can hear whom, when a packet
//! arrives, and with what power; loss models, the receiver and the MAC. Files live in
//! `channel-models/`.
//!
//! Owns link physics only: distances in, delays, powers and verdicts out. It never sees the
//! scheduler, the agents' controllers or any file.

pub mod energy;
pub mod fading;
pub mod grid;
pub mod loss;
pub mod mean_snr;
pub mod ocean;
pub mod propagation;
pub mod receiver;

use serde::Serialize;

pub use energy::{Meter, Power, State};
pub use fading::Fading;
pub use loss::Erasure;
pub use propagation::Modulation;
pub use receiver::{Arrival, ByCause, Cause, Decoder, End, Receiver};

use crate::engine::SimTime;
use propagation::{from_db, noise_psd_db, transmission_loss_db};

/// How the speed of sound is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "sound_speed", rename_all = "kebab-case")]
pub enum SoundSpeed {
    Constant {
        c_mps: f64,
    },
    /// Mackenzie (1981) at the mean depth of the two ends of a link.
    Mackenzie {
        temperature_c: f64,
        salinity_psu: f64,
    },
}

/// The receiver of the `snr` model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "receiver", rename_all = "kebab-case")]
pub enum RxModel {
    /// ns-3's default: acquisition and decoding SINR thresholds in dB.
    Threshold { acquisition_db: f64, decoding_db: f64 },
    /// PER = 1 − (1 − BER(Eb/N0))^bits at the lowest SINR during the packet.
    Ber { modulation: Modulation },
    /// The WHOI Micro-Modem's coded FH-FSK (ns-3's UanPhyPerUmodem, its single-error term
    /// corrected, [`propagation::umodem_per`]) at the lowest SINR, after acquisition at
    /// `acquisition_db` as the threshold receiver's.
    Umodem { acquisition_db: f64 },
}

/// The power budget SNR = SL − TL(d, f) − NL(f) − 10·log10(B) (ARCHITECTURE.md §5.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Snr {
    pub source_level_db: f64,
    pub frequency_khz: f64,
    pub bandwidth_khz: f64,
    pub spreading_k: f64,
    /// No transmission loss at any distance (ns-3's UanPropModelIdeal; `propagation =
    /// "ideal"`): the received power is the source level.
    pub lossless: bool,
    pub wind_mps: f64,
    pub shipping: f64,
    pub receiver: RxModel,
    /// A locked packet survives weaker overlaps while its SINR allows (false: any overlap
    /// destroys both).
    pub capture: bool,
    /// Arrivals weaker than noise + this (dB) are neither received nor counted as
    /// interference: the range-culling cut-off (each such arrival would move SINR by
    /// at most 10·log10(1 + 10^(x/10)) dB, 0.41 dB at −10 dB). Culling reads the mean power:
    /// with fading, a culled arrival would need a gain of 18 dB or more to be decoded at the
    /// default thresholds (probability e^(−63) under Rayleigh fading).
    pub cull_snr_db: f64,
    /// Per packet and link, on top of the mean received power.
    pub fading: Fading,
}

impl Snr {
    /// Noise power in the band, linear µPa².
    pub fn noise_power(&self) -> f64 {
        from_db(
            noise_psd_db(self.frequency_khz, self.wind_mps, self.shipping)
                + 10.0 * (self.bandwidth_khz * 1e3).log10(),
        )
    }

    /// Received power SL − TL(d), linear µPa².
    pub fn rx_power(&self, distance_m: f64) -> f64 {
        if self.lossless {
            return from_db(self.source_level_db);
        }
        from_db(self.source_level_db - transmission_loss_db(distance_m, self.frequency_khz, self.spreading_k))
    }

    /// Noise-only SNR at `distance_m`, dB.
    pub fn snr_db(&self, distance_m: f64) -> f64 {
        propagation::to_db(self.rx_power(distance_m) / self.noise_power())
    }

    /// The distance at which the noise-only SNR falls to `cull_snr_db` (bisection; TL grows
    /// monotonically with distance).
    pub fn cull_range_m(&self) -> f64 {
        let (mut lo, mut hi) = (1.0, 1e3);
        while self.snr_db(hi) > self.cull_snr_db && hi < 1e8 {
            hi *= 2.0;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.snr_db(mid) > self.cull_snr_db {
                lo = mid
            } else {
                hi = mid
            }
        }
        hi
    }
}

/// What removes packets besides range and the MAC.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum Loss {
    /// No power model: erasures from `Erasure`, overlaps always collide.
    Erasure(Erasure),
    Snr(Snr),
}

/// Medium access.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "mac", rename_all = "kebab-case")]
pub enum Mac {
    /// No MAC at all: receptions never interact (no collisions, no half-duplex); the
    /// ideal and pure-erasure channels.
    None,
    /// Transmit whenever a beacon is due; overlapping receptions interfere.
    Aloha,
    /// Node i transmits only at the start of slot i mod `slots` of each frame.
    Tdma { slot_s: f64, slots: u32 },
    /// Carrier sense with a contention window, as ns-3's UanMacCw: a packet due while the
    /// channel is clear goes at once; one due while it is busy (anything in the air, or the
    /// node sending) waits a uniform whole number of slots in [0, `cw`), counted down only
    /// while the channel is clear; a packet due while another waits is dropped.
    Cw { cw: u32, slot_s: f64 },
}

/// A channel: range limit, loss, receiver, MAC, sound speed and modem timing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Channel {
    /// π_kl: nothing is heard beyond it (paper Eq. 6). `None`: no hard limit.
    pub range_m: Option<f64>,
    pub loss: Loss,
    pub mac: Mac,
    /// A transmitting node receives nothing.
    pub half_duplex: bool,
    pub sound: SoundSpeed,
    pub bitrate_bps: f64,
    pub preamble_s: f64,
    /// Bits the MAC adds to every packet, counted in the airtime and the PER
    /// (`channel.mac_header_bits`; defaults: 0 without a MAC, 24 for ALOHA and TDMA, the
    /// 3-byte UanHeaderCommon (source, destination, type) of ns-3's UAN MACs).
    pub mac_header_bits: u32,
    /// Visit only nodes within reach through a spatial grid (results are identical; false
    /// visits every node, for checking).
    pub culling: bool,
    /// The modem's power by state.
    pub power: Power,
    /// Every modem's battery, J (`None`: never runs out).
    pub battery_j: Option<f64>,
}

impl Channel {
    /// The ideal channel: no range limit, no loss, receptions never interact.
    pub fn ideal() -> Channel {
        Channel {
            range_m: None,
            loss: Loss::Erasure(Erasure::None),
            mac: Mac::None,
            half_duplex: false,
            sound: SoundSpeed::Constant { c_mps: 1500.0 },
            bitrate_bps: 1000.0,
            preamble_s: 0.0,
            mac_header_bits: 0,
            culling: true,
            power: Power::NS3,
            battery_j: None,
        }
    }

    /// Largest distance at which anything is heard (∞ when unlimited).
    pub fn reach_m(&self) -> f64 {
        let hard = self.range_m.unwrap_or(f64::INFINITY);
        match &self.loss {
            Loss::Snr(s) => hard.min(s.cull_range_m()),
            Loss::Erasure(_) => hard,
        }
    }

    /// Bits on the air for a `payload_bits` payload: payload plus the MAC header.
    pub fn frame_bits(&self, payload_bits: u32) -> u32 {
        payload_bits + self.mac_header_bits
    }

    /// Airtime of a `payload_bits` payload = (payload + MAC header) / bitrate + preamble.
    pub fn airtime(&self, payload_bits: u32) -> SimTime {
        SimTime::from_secs_f64(self.frame_bits(payload_bits) as f64 / self.bitrate_bps + self.preamble_s)
    }

    /// Sound speed on a link between depths `za` and `zb`.
    pub fn sound_speed(&self, za: f64, zb: f64) -> f64 {
        match self.sound {
            SoundSpeed::Constant { c_mps } => c_mps,
            SoundSpeed::Mackenzie {
                temperature_c,
                salinity_psu,
            } => propagation::mackenzie(temperature_c, salinity_psu, 0.5 * (za + zb)),
        }
    }

    /// Propagation delay distance / c.
    pub fn propagation(&self, distance_m: f64, za: f64, zb: f64) -> SimTime {
        SimTime::from_secs_f64(distance_m / self.sound_speed(za, zb))
    }

    /// The receiver rule for this channel.
    pub fn decoder(&self) -> Decoder {
        match &self.loss {
            Loss::Erasure(_) => Decoder::Overlap,
            Loss::Snr(s) => match s.receiver {
                RxModel::Threshold {
                    acquisition_db,
                    decoding_db,
                } => Decoder::Threshold {
                    acquire: from_db(acquisition_db),
                    decode: from_db(decoding_db),
                    capture: s.capture,
                },
                RxModel::Ber { .. } => Decoder::Ber {
                    acquire: None,
                    capture: s.capture,
                },
                RxModel::Umodem { acquisition_db } => Decoder::Ber {
                    acquire: Some(from_db(acquisition_db)),
                    capture: s.capture,
                },
            },
        }
    }

    /// PER at linear SINR for a `payload_bits` payload and its MAC header (BER and Micro-Modem
    /// receivers).
    pub fn per(&self, sinr: f64, payload_bits: u32) -> f64 {
        let bits = self.frame_bits(payload_bits);
        match &self.loss {
            Loss::Snr(Snr {
                receiver: RxModel::Ber { modulation },
                bandwidth_khz,
                ..
            }) => {
                // Eb/N0 = SINR · B / R.
                let eb_n0 = sinr * bandwidth_khz * 1e3 / self.bitrate_bps;
                propagation::per(propagation::ber(*modulation, eb_n0), bits)
            }
            Loss::Snr(Snr {
                receiver: RxModel::Umodem { .. },
                ..
            }) => propagation::umodem_per(propagation::to_db(sinr), bits),
            _ => 0.0,
        }
    }

    /// When node `node` may transmit a beacon due at `due`.
    pub fn transmit_time(&self, node: usize, due: SimTime) -> SimTime {
        match self.mac {
            Mac::None | Mac::Aloha | Mac::Cw { .. } => due,
            Mac::Tdma { slot_s, slots } => {
                let slot = SimTime::from_secs_f64(slot_s).0.max(1);
                let frame = slot * slots as u64;
                let offset = (node as u64 % slots as u64) * slot;
                let k = due.0.saturating_sub(offset).div_ceil(frame);
                SimTime(offset + k * frame)
            }
        }
    }
}

/// A channel's constants for one run, computed once because each costs transcendental
/// functions (the noise power, the reach, the decoder's linear thresholds, the airtime), and
/// the received power as a cheap function of distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Budget {
    pub reach_m: f64,
    /// Noise power in the band, linear (1 without a power model).
    pub noise: f64,
    pub decoder: Decoder,
    pub airtime: SimTime,
    /// ln of the source level (linear), the spreading factor k, and Thorp absorption in
    /// nepers per metre: P(d) = exp(ln_sl − k ln d − absorption · d), the linear form of
    /// SL − TL(d) (ARCHITECTURE.md §5.2). `None` without a power model.
    thorp: Option<(f64, f64, f64)>,
}

impl Budget {
    /// Received power after a transmission loss of `tl_db`, linear: SL − TL.
    pub fn rx_power_tl(&self, tl_db: f64) -> f64 {
        const DB: f64 = std::f64::consts::LN_10 / 10.0;
        self.thorp.map_or(1.0, |(ln_sl, _, _)| (ln_sl - tl_db * DB).exp())
    }

    /// Received power at `distance_m`, linear; equals [`Snr::rx_power`] (to rounding).
    pub fn rx_power(&self, distance_m: f64) -> f64 {
        let Some((ln_sl, k, absorption)) = self.thorp else {
            return 1.0;
        };
        let d = distance_m.max(1.0);
        if k == 1.5 {
            // The common "practical" spreading: d^1.5 without a logarithm.
            (ln_sl - absorption * d).exp() / (d * d.sqrt())
        } else {
            (ln_sl - k * d.ln() - absorption * d).exp()
        }
    }
}

impl Channel {
    /// The constants of this channel for `payload_bits` beacons.
    pub fn budget(&self, payload_bits: u32) -> Budget {
        const DB: f64 = std::f64::consts::LN_10 / 10.0; // nepers per dB (power)
        let thorp = match &self.loss {
            Loss::Snr(s) if s.lossless => Some((s.source_level_db * DB, 0.0, 0.0)),
            Loss::Snr(s) => Some((
                s.source_level_db * DB,
                s.spreading_k,
                propagation::thorp_db_per_km(s.frequency_khz) / 1000.0 * DB,
            )),
            Loss::Erasure(_) => None,
        };
        Budget {
            reach_m: self.reach_m(),
            noise: match &self.loss {
                Loss::Snr(s) => s.noise_power(),
                Loss::Erasure(_) => 1.0,
            },
            decoder: self.decoder(),
            airtime: self.airtime(payload_bits),
            thorp,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_is_distance_over_c_plus_airtime() {
        let c = Channel {
            range_m: Some(100.0),
            preamble_s: 0.01,
            ..Channel::ideal()
        };
        assert_eq!(c.propagation(1500.0, 0.0, 0.0), SimTime::from_secs_f64(1.0));
        assert_eq!(c.airtime(256), SimTime::from_secs_f64(0.266));
        assert_eq!(c.reach_m(), 100.0);
    }

    #[test]
    fn the_mac_header_is_on_the_air() {
        // ns-3's ALOHA frames a 32-byte payload with its 3-byte UanHeaderCommon: 280 bits,
        // 0.28 s at 1000 bps.
        let c = Channel {
            mac: Mac::Aloha,
            mac_header_bits: 24,
            ..Channel::ideal()
        };
        assert_eq!(c.frame_bits(256), 280);
        assert_eq!(c.airtime(256), SimTime::from_secs_f64(0.28));
    }

    #[test]
    fn tdma_defers_to_the_nodes_own_slot() {
        let c = Channel {
            mac: Mac::Tdma {
                slot_s: 1.0,
                slots: 4,
            },
            ..Channel::ideal()
        };
        let s = |x: f64| SimTime::from_secs_f64(x);
        assert_eq!(c.transmit_time(2, s(0.5)), s(2.0));
        assert_eq!(c.transmit_time(2, s(2.0)), s(2.0));
        assert_eq!(c.transmit_time(2, s(2.1)), s(6.0));
        assert_eq!(c.transmit_time(5, s(0.0)), s(1.0), "node 5 shares slot 1 of 4");
    }

    #[test]
    fn snr_budget_at_one_km() {
        // SNR = 190 − 51.10 − (29.37 + 10·log10(5000)) = 190 − 51.10 − 66.36 = 72.54 dB.
        let s = Snr {
            source_level_db: 190.0,
            frequency_khz: 25.0,
            bandwidth_khz: 5.0,
            spreading_k: 1.5,
            lossless: false,
            wind_mps: 1.0,
            shipping: 0.0,
            receiver: RxModel::Threshold {
                acquisition_db: 10.0,
                decoding_db: 8.0,
            },
            capture: true,
            cull_snr_db: -10.0,
            fading: Fading::None,
        };
        assert!((s.snr_db(1000.0) - 72.54).abs() < 0.01, "{}", s.snr_db(1000.0));
        let r = s.cull_range_m();
        assert!((s.snr_db(r) + 10.0).abs() < 1e-6);
        // The budget's closed form is the same power, for every spreading factor.
        for k in [1.0, 1.5, 2.0] {
            let s = Snr { spreading_k: k, ..s };
            let c = Channel {
                loss: Loss::Snr(s),
                ..Channel::ideal()
            };
            let b = c.budget(256);
            assert_eq!(b.noise, s.noise_power());
            for d in [0.5, 1.0, 37.0, 1000.0, 2828.4, 50_000.0] {
                let rel = b.rx_power(d) / s.rx_power(d) - 1.0;
                assert!(rel.abs() < 1e-12, "k {k}, d {d}: {rel}");
            }
        }
    }
}
