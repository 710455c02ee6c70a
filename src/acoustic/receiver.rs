//! One node's acoustic receiver and its MAC rules (DESIGN §5.3): half-duplex, collisions,
//! and the threshold receiver of ns-3's default underwater PHY (UanPhyGen with
//! UanPhyPerGenDefault): an idle receiver locks onto an arrival whose SINR at its start
//! reaches the acquisition threshold; later arrivals are interference only; the locked packet
//! is received if its lowest SINR stays at or above the decoding threshold; starting to
//! transmit abandons the reception in progress.
//!
//! Pure state: arrivals in, verdicts out. Times, powers and draws come from the caller.

use crate::engine::SimTime;

/// Why a reception was lost (every attempt has exactly one outcome).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Cause {
    /// Beyond π_kl, or too weak to be heard at all.
    Range,
    /// Erased by the loss model, or its SNR too low to decode.
    Channel,
    /// Destroyed by an overlapping reception.
    Collision,
    /// The receiver was transmitting.
    HalfDuplex,
}

impl Cause {
    pub const ALL: [Cause; 4] = [Cause::Range, Cause::Channel, Cause::Collision, Cause::HalfDuplex];
    pub fn index(self) -> usize {
        self as usize
    }
}

/// How the receiver decides about a locked packet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decoder {
    /// No power model: a packet is received unless another overlaps it (no capture).
    Overlap,
    /// Linear acquisition and decoding SINR thresholds (ns-3 defaults 10 dB and 8 dB).
    /// With `capture` false any overlap destroys both packets, whatever their SINR.
    Threshold {
        acquire: f64,
        decode: f64,
        capture: bool,
    },
    /// Lock onto whatever arrives at an idle receiver; the caller draws success from the
    /// PER at the lowest SINR.
    Ber { capture: bool },
}

impl Decoder {
    fn capture(&self) -> bool {
        match self {
            Decoder::Overlap => false,
            Decoder::Threshold { capture, .. } | Decoder::Ber { capture } => *capture,
        }
    }
}

/// What became of a reception when it ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// It was not the locked packet: its fate was decided when it started.
    NotLocked,
    Received,
    Lost(Cause),
    /// BER decoder: the caller draws against PER at `min_sinr` (linear), and attributes a
    /// failure to collision when the noise-only `snr` would have passed the same draw.
    Draw {
        min_sinr: f64,
        snr: f64,
    },
}

#[derive(Debug, Clone, Copy)]
struct Lock {
    key: u32,
    power: f64,
    min_sinr: f64,
    collided: bool,
}

/// Receiver state of one node.
#[derive(Debug, Clone, Default)]
pub struct Receiver {
    /// Arrivals in progress: (key, power). Kept small: only what overlaps in time.
    active: Vec<(u32, f64)>,
    lock: Option<Lock>,
    tx_until: SimTime,
}

impl Receiver {
    pub fn is_transmitting(&self, now: SimTime) -> bool {
        now < self.tx_until
    }

    /// The node starts transmitting until `until`. Returns the key of a reception it
    /// abandons (lost to half-duplex), if any.
    pub fn transmit(&mut self, until: SimTime) -> Option<u32> {
        self.tx_until = self.tx_until.max(until);
        self.lock.take().map(|l| l.key)
    }

    fn interference_except(&self, key: u32) -> f64 {
        self.active
            .iter()
            .filter(|(k, _)| *k != key)
            .map(|(_, p)| p)
            .sum()
    }

    /// An arrival begins with received power `power` over noise power `noise` (linear; any
    /// units for `Decoder::Overlap`). Returns `None` if the receiver locked onto it, or the
    /// cause it is already lost to.
    pub fn start(&mut self, now: SimTime, key: u32, power: f64, noise: f64, d: &Decoder) -> Option<Cause> {
        let others = self.interference_except(key);
        let overlapping = !self.active.is_empty();
        self.active.push((key, power));
        if self.is_transmitting(now) {
            return Some(Cause::HalfDuplex);
        }
        if let Some(lock) = &mut self.lock {
            if d.capture() {
                // Everything in the air but the locked packet itself interferes.
                let sinr = lock.power / (noise + others + power - lock.power);
                lock.min_sinr = lock.min_sinr.min(sinr);
            } else {
                lock.collided = true;
            }
            return Some(Cause::Collision);
        }
        if overlapping && !d.capture() {
            return Some(Cause::Collision);
        }
        let sinr = power / (noise + others);
        if let Decoder::Threshold { acquire, .. } = d
            && sinr < *acquire
        {
            return Some(if power / noise >= *acquire {
                Cause::Collision
            } else {
                Cause::Channel
            });
        }
        self.lock = Some(Lock {
            key,
            power,
            min_sinr: sinr,
            collided: false,
        });
        None
    }

    /// An arrival ends.
    pub fn end(&mut self, key: u32, noise: f64, d: &Decoder) -> End {
        if let Some(i) = self.active.iter().position(|(k, _)| *k == key) {
            self.active.swap_remove(i);
        }
        let Some(lock) = self.lock.filter(|l| l.key == key) else {
            return End::NotLocked;
        };
        self.lock = None;
        if lock.collided {
            return End::Lost(Cause::Collision);
        }
        let snr = lock.power / noise;
        match d {
            Decoder::Overlap => End::Received,
            Decoder::Threshold { decode, .. } => {
                if lock.min_sinr >= *decode {
                    End::Received
                } else if snr >= *decode {
                    End::Lost(Cause::Collision)
                } else {
                    End::Lost(Cause::Channel)
                }
            }
            Decoder::Ber { .. } => End::Draw {
                min_sinr: lock.min_sinr,
                snr,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T0: SimTime = SimTime(0);
    const TH: Decoder = Decoder::Threshold {
        acquire: 10.0,
        decode: 6.31, // 8 dB
        capture: true,
    };

    #[test]
    fn two_overlapping_packets_are_both_lost_without_capture() {
        let mut r = Receiver::default();
        assert_eq!(r.start(T0, 1, 1.0, 1.0, &Decoder::Overlap), None);
        assert_eq!(
            r.start(SimTime(5), 2, 1.0, 1.0, &Decoder::Overlap),
            Some(Cause::Collision)
        );
        assert_eq!(r.end(1, 1.0, &Decoder::Overlap), End::Lost(Cause::Collision));
        assert_eq!(r.end(2, 1.0, &Decoder::Overlap), End::NotLocked);
        // Alone again, the next one is received.
        assert_eq!(r.start(SimTime(9), 3, 1.0, 1.0, &Decoder::Overlap), None);
        assert_eq!(r.end(3, 1.0, &Decoder::Overlap), End::Received);
    }

    #[test]
    fn a_transmitting_node_hears_nothing_and_abandons_its_reception() {
        let mut r = Receiver::default();
        assert_eq!(r.start(T0, 1, 100.0, 1.0, &TH), None);
        assert_eq!(r.transmit(SimTime(10)), Some(1));
        assert_eq!(r.end(1, 1.0, &TH), End::NotLocked);
        assert_eq!(r.start(SimTime(5), 2, 1e6, 1.0, &TH), Some(Cause::HalfDuplex));
        assert_eq!(r.end(2, 1.0, &TH), End::NotLocked);
        assert_eq!(
            r.start(SimTime(10), 3, 1e6, 1.0, &TH),
            None,
            "free again once the transmission ends"
        );
    }

    #[test]
    fn threshold_receiver_captures_a_strong_packet() {
        let mut r = Receiver::default();
        // Strong packet locks (SINR 1000); a weak one arrives: interference only, and the
        // strong one's SINR stays 1000/(1+10) ≈ 91 > 6.31, so it is received.
        assert_eq!(r.start(T0, 1, 1000.0, 1.0, &TH), None);
        assert_eq!(r.start(SimTime(1), 2, 10.0, 1.0, &TH), Some(Cause::Collision));
        assert_eq!(r.end(2, 1.0, &TH), End::NotLocked);
        assert_eq!(r.end(1, 1.0, &TH), End::Received);
        // An equal-power overlap drags SINR to 1000/1001 < 6.31: lost to collision.
        assert_eq!(r.start(SimTime(2), 3, 1000.0, 1.0, &TH), None);
        assert_eq!(r.start(SimTime(3), 4, 1000.0, 1.0, &TH), Some(Cause::Collision));
        assert_eq!(r.end(3, 1.0, &TH), End::Lost(Cause::Collision));
    }

    #[test]
    fn threshold_receiver_rejects_weak_or_drowned_arrivals() {
        let mut r = Receiver::default();
        assert_eq!(
            r.start(T0, 1, 5.0, 1.0, &TH),
            Some(Cause::Channel),
            "SNR 7 dB < 10 dB"
        );
        // Idle, with that weak arrival still in the air: SINR 40/(1+5) < 10 though SNR 40 ≥ 10.
        assert_eq!(r.start(T0, 2, 40.0, 1.0, &TH), Some(Cause::Collision));
        r.end(1, 1.0, &TH);
        r.end(2, 1.0, &TH);
        assert_eq!(r.start(T0, 3, 40.0, 1.0, &TH), None);
        // Decoding threshold: locked at SINR 12, interference drops it to 12/1.5 = 8 (≥ 6.31).
        let mut r3 = Receiver::default();
        assert_eq!(r3.start(T0, 1, 12.0, 1.0, &TH), None);
        r3.start(T0, 2, 0.5, 1.0, &TH);
        assert_eq!(r3.end(1, 1.0, &TH), End::Received);
    }
}
