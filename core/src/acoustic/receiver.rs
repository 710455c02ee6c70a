//! One node's acoustic receiver and its MAC rules (ARCHITECTURE.md §5.3): half-duplex, collisions,
//! and the threshold receiver of ns-3's default underwater PHY (UanPhyGen with
//! UanPhyPerGenDefault): an idle receiver locks onto an arrival whose SINR at its start
//! reaches the acquisition threshold; later arrivals are interference only; the locked packet
//! is received if its lowest SINR stays at or above the decoding threshold; starting to
//! transmit abandons the reception in progress.
//!
//! Pure state: arrivals in, verdicts out. Times, powers and draws come from the caller.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use super::energy::{Meter, State};
use crate::engine::SimTime;

/// Why a reception was lost (every attempt has exactly one outcome).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    strum::IntoStaticStr,
    strum::EnumCount,
    strum::VariantArray,
)]
#[strum(serialize_all = "snake_case")]
pub enum Cause {
    /// Beyond π_kl, or too weak to be heard at all.
    Range,
    /// Erased by the loss model, or its SNR too low to decode.
    Channel,
    /// Destroyed by an overlapping reception.
    Collision,
    /// The receiver was transmitting.
    HalfDuplex,
    /// The receiver's battery had run out (`channel.battery_j`).
    Depleted,
}

/// One value per loss cause, indexed by [`Cause`] (in its order: range, channel,
/// collision, half-duplex, depleted).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ByCause<T>(pub [T; Cause::COUNT]);

impl<T> std::ops::Index<Cause> for ByCause<T> {
    type Output = T;

    fn index(&self, c: Cause) -> &T {
        &self.0[c.index()]
    }
}

impl<T> std::ops::IndexMut<Cause> for ByCause<T> {
    fn index_mut(&mut self, c: Cause) -> &mut T {
        &mut self.0[c.index()]
    }
}

impl<T: Copy> ByCause<T> {
    /// The values in [`Cause`] order.
    pub fn iter(&self) -> impl Iterator<Item = T> + '_ {
        self.0.iter().copied()
    }

    pub fn map<U>(self, f: impl FnMut(T) -> U) -> ByCause<U> {
        ByCause(self.0.map(f))
    }
}

impl Cause {
    pub const COUNT: usize = <Cause as strum::EnumCount>::COUNT;
    pub const ALL: &'static [Cause] = <Cause as strum::VariantArray>::VARIANTS;

    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in CSV files (`lost_<name>` columns, `receptions.csv`).
    pub fn name(self) -> &'static str {
        self.into()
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
    Ber { acquire: Option<f64>, capture: bool },
}

impl Decoder {
    fn capture(&self) -> bool {
        match self {
            Decoder::Overlap => false,
            Decoder::Threshold { capture, .. } | Decoder::Ber { capture, .. } => *capture,
        }
    }

    /// The SINR an arrival needs to be acquired, if any.
    fn acquire(&self) -> Option<f64> {
        match self {
            Decoder::Overlap | Decoder::Ber { acquire: None, .. } => None,
            Decoder::Threshold { acquire, .. }
            | Decoder::Ber {
                acquire: Some(acquire),
                ..
            } => Some(*acquire),
        }
    }
}

/// What became of a reception when it ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    Received,
    Lost(Cause),
    /// BER decoder: the caller draws against PER at `min_sinr` (linear), and attributes a
    /// failure to collision when the noise-only `snr` would have passed the same draw.
    Draw {
        min_sinr: f64,
        snr: f64,
    },
}

/// One packet's arrival at this receiver, as the channel computed it when it was sent.
#[derive(Debug, Clone, Copy)]
pub struct Arrival {
    /// The caller's id of the reception.
    pub key: u32,
    pub start: SimTime,
    pub end: SimTime,
    /// Received power (linear; any units for `Decoder::Overlap`).
    pub power: f64,
    /// Erased by the loss model: lost to the channel, and never interferes.
    pub erased: bool,
}

/// An arrival in the air at this receiver.
#[derive(Debug, Clone, Copy)]
struct InAir {
    key: u32,
    end: SimTime,
    power: f64,
    /// Erased arrivals take up no power.
    interferes: bool,
    /// Already decided: lost to this cause (`None`: the locked packet).
    fate: Option<Cause>,
}

impl InAir {
    fn interference(&self) -> f64 {
        if self.interferes { self.power } else { 0.0 }
    }
}

#[derive(Debug, Clone, Copy)]
struct Lock {
    key: u32,
    power: f64,
    min_sinr: f64,
    collided: bool,
}

/// Receiver state of one node, with its own timeline: arrivals are handed over when they
/// are sent and resolved in time order by [`Receiver::advance`], so the simulation needs no
/// event per arrival start, and none per end unless someone acts on the delivery.
#[derive(Debug, Clone, Default)]
pub struct Receiver {
    /// Arrivals whose first bit has not been processed yet, as (start ns << 32 | key), so
    /// that the heap orders them by (start, key) with one integer compare; the rest of an
    /// arrival is looked up when it starts.
    pending: BinaryHeap<Reverse<u128>>,
    /// Arrivals in the air, in order of their end. Small: only what overlaps in time.
    air: VecDeque<InAir>,
    lock: Option<Lock>,
    tx_until: SimTime,
    /// The end of the modem's latest transmission (deaf or not).
    sending_until: SimTime,
    /// Interfering arrivals in the air now: the channel is busy while any is (carrier sense
    /// as ns-3's UanPhyGen has it: any arrival's power is far above its 10 dB CCA threshold).
    loud: u32,
    /// Time the channel has been clear (nothing interfering in the air, not sending), up to
    /// `clear_at`: what a contention window counts down.
    clear: SimTime,
    clear_at: SimTime,
    /// The modem's energy, counted along this timeline.
    pub meter: Meter,
}

impl Receiver {
    pub fn new(meter: Meter) -> Receiver {
        Receiver {
            meter,
            ..Receiver::default()
        }
    }

    /// Brings the timeline's two integrals up to `t`: the clear-channel time (nothing
    /// interfering in the air, not sending) and the modem's energy in the states it has been
    /// in (transmitting until `sending_until`, then receiving while locked on a packet, else
    /// idle).
    pub fn clock(&mut self, t: SimTime) {
        if self.loud == 0 {
            self.clear.0 += t.saturating_sub(self.clear_at.max(self.sending_until)).0;
        }
        self.clear_at = self.clear_at.max(t);
        let m = &mut self.meter;
        if self.sending_until > m.since() {
            m.advance(t.min(self.sending_until), State::Tx);
        }
        let state = if self.lock.is_some() {
            State::Rx
        } else {
            State::Idle
        };
        m.advance(t, state);
    }

    /// The modem sends until `until` (after [`Receiver::clock`] to now): counted as
    /// transmitting, without the deafness of [`Receiver::transmit`] (full duplex, or no MAC).
    pub fn sending(&mut self, until: SimTime) {
        self.sending_until = self.sending_until.max(until);
    }

    /// When a transmission from now (after [`Receiver::clock`]) to `until` ends: at
    /// `until`, or when the battery runs out first.
    pub fn transmission_end(&self, until: SimTime) -> SimTime {
        self.meter.lasts_until(State::Tx, until)
    }

    /// Whether the channel is clear at the time clocked to: nothing interfering in the air
    /// and not sending.
    pub fn is_clear(&self) -> bool {
        self.loud == 0 && self.sending_until <= self.clear_at
    }

    /// The earliest the channel can be clear again: the end of what interferes in the air
    /// now and of the node's own transmission (later arrivals may keep it busy longer).
    pub fn busy_until(&self) -> SimTime {
        let air = self
            .air
            .iter()
            .rev()
            .find(|a| a.interferes)
            .map_or(SimTime::ZERO, |a| a.end);
        air.max(self.sending_until)
    }

    /// Time the channel has been clear since the start, up to the time clocked to.
    pub fn clear_time(&self) -> SimTime {
        self.clear
    }

    /// Whether the modem still has energy (after [`Receiver::clock`] to now).
    pub fn alive(&self) -> bool {
        self.meter.depleted().is_none()
    }

    /// Whether the node is still sending a packet at `now`: a modem has one transmitter.
    pub fn is_sending(&self, now: SimTime) -> bool {
        now < self.sending_until
    }

    fn is_transmitting(&self, now: SimTime) -> bool {
        now < self.tx_until
    }

    /// Arrivals handed over and not yet ended.
    #[cfg(test)]
    fn in_flight(&self) -> usize {
        self.pending.len() + self.air.len()
    }

    /// Hands over an arrival starting at `start`, known to the caller as `key`; nothing is
    /// decided before [`Receiver::advance`] reaches it.
    pub fn arrive(&mut self, start: SimTime, key: u32) {
        self.pending
            .push(Reverse(((start.0 as u128) << 32) | key as u128));
    }

    /// The node starts transmitting until `until` (call [`Receiver::advance`] to now first):
    /// the reception in progress is abandoned, lost to half-duplex.
    pub fn transmit(&mut self, until: SimTime) {
        self.sending(until);
        self.tx_until = self.tx_until.max(until);
        if let Some(l) = self.lock.take()
            && let Some(a) = self.air.iter_mut().find(|a| a.key == l.key)
        {
            a.fate = Some(Cause::HalfDuplex);
        }
    }

    /// Processes every arrival start and end up to and including `now`, in time order (an
    /// end before a start at the same instant), and appends each ended arrival with its
    /// outcome to `ended`. `arrival` gives the whole arrival of a key handed over.
    pub fn advance(
        &mut self,
        now: SimTime,
        noise: f64,
        d: &Decoder,
        arrival: impl Fn(u32) -> Arrival,
        ended: &mut Vec<(u32, End)>,
    ) {
        loop {
            let next_end = self.air.front().map(|a| a.end);
            let next_start = self.pending.peek().map(|p| SimTime((p.0 >> 32) as u64));
            match (next_start, next_end) {
                (_, Some(e)) if e <= now && next_start.is_none_or(|s| e <= s) => {
                    self.clock(e);
                    let a = self.air.pop_front().expect("peeked");
                    self.loud -= a.interferes as u32;
                    ended.push((a.key, self.end(a, noise, d)));
                }
                (Some(s), _) if s <= now => {
                    let key = self.pending.pop().expect("peeked").0 as u32;
                    self.start(arrival(key), noise, d);
                }
                _ => return self.clock(now),
            }
        }
    }

    fn start(&mut self, a: Arrival, noise: f64, d: &Decoder) {
        self.clock(a.start);
        if !self.alive() {
            // A modem without energy hears nothing.
            return self.push_air(a, Some(Cause::Depleted), false);
        }
        let transmitting = self.is_transmitting(a.start);
        if a.erased && !transmitting {
            // The loss model ate it before it could interfere.
            return self.push_air(a, Some(Cause::Channel), false);
        }
        let fate = self.decide_start(&a, noise, d, transmitting);
        self.push_air(a, fate, true);
    }

    /// Inserts in end order (arrivals of equal airtime come in end order: a push at the back).
    fn push_air(&mut self, a: Arrival, fate: Option<Cause>, interferes: bool) {
        let entry = InAir {
            key: a.key,
            end: a.end,
            power: a.power,
            interferes,
            fate,
        };
        let at = self.air.iter().rposition(|x| x.end <= a.end).map_or(0, |i| i + 1);
        self.air.insert(at, entry);
        self.loud += interferes as u32;
    }

    /// The threshold receiver's rule at an arrival's first bit: `None` if it locks.
    fn decide_start(&mut self, a: &Arrival, noise: f64, d: &Decoder, transmitting: bool) -> Option<Cause> {
        if transmitting {
            return Some(Cause::HalfDuplex);
        }
        let others: f64 = self.air.iter().map(InAir::interference).sum();
        if let Some(lock) = &mut self.lock {
            if d.capture() {
                // Everything in the air but the locked packet itself interferes.
                let sinr = lock.power / (noise + others - lock.power + a.power);
                lock.min_sinr = lock.min_sinr.min(sinr);
            } else {
                lock.collided = true;
            }
            return Some(Cause::Collision);
        }
        if self.air.iter().any(|x| x.interferes) && !d.capture() {
            return Some(Cause::Collision);
        }
        let sinr = a.power / (noise + others);
        if let Some(acquire) = d.acquire()
            && sinr < acquire
        {
            return Some(if a.power / noise >= acquire {
                Cause::Collision
            } else {
                Cause::Channel
            });
        }
        self.lock = Some(Lock {
            key: a.key,
            power: a.power,
            min_sinr: sinr,
            collided: false,
        });
        None
    }

    fn end(&mut self, a: InAir, noise: f64, d: &Decoder) -> End {
        if let Some(cause) = a.fate {
            return End::Lost(cause);
        }
        // `advance` has clocked the timeline to this end before taking it off the air.
        let lock = self.lock.take().expect("an undecided arrival is the locked one");
        if !self.alive() {
            return End::Lost(Cause::Depleted);
        }
        debug_assert_eq!(lock.key, a.key);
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

    const TH: Decoder = Decoder::Threshold {
        acquire: 10.0,
        decode: 6.31, // 8 dB
        capture: true,
    };
    const AIR: u64 = 100;

    /// Arrivals (key, start, power, erased) known to a test.
    #[derive(Default)]
    struct Book(std::collections::HashMap<u32, Arrival>);

    impl Book {
        fn arrival(&self, key: u32) -> Arrival {
            self.0[&key]
        }
    }

    /// Hands over arrivals (key, start, power), runs to `until`, and returns the outcomes.
    fn run(r: &mut Receiver, arrivals: &[(u32, u64, f64)], until: u64, d: &Decoder) -> Vec<(u32, End)> {
        let mut book = Book::default();
        for &(key, start, power) in arrivals {
            add(r, &mut book, key, start, power, false);
        }
        advance(r, &book, until, d)
    }

    fn add(r: &mut Receiver, book: &mut Book, key: u32, start: u64, power: f64, erased: bool) {
        let a = Arrival {
            key,
            start: SimTime(start),
            end: SimTime(start + AIR),
            power,
            erased,
        };
        book.0.insert(key, a);
        r.arrive(a.start, key);
    }

    fn advance(r: &mut Receiver, book: &Book, until: u64, d: &Decoder) -> Vec<(u32, End)> {
        let mut out = Vec::new();
        r.advance(SimTime(until), 1.0, d, |k| book.arrival(k), &mut out);
        out
    }

    #[test]
    fn two_overlapping_packets_are_both_lost_without_capture() {
        let mut r = Receiver::default();
        let d = Decoder::Overlap;
        let out = run(&mut r, &[(2, 5, 1.0), (1, 0, 1.0)], 200, &d);
        assert_eq!(
            out,
            vec![(1, End::Lost(Cause::Collision)), (2, End::Lost(Cause::Collision))],
            "resolved in time order, whatever the hand-over order"
        );
        // Alone again, the next one is received.
        assert_eq!(run(&mut r, &[(3, 300, 1.0)], 400, &d), vec![(3, End::Received)]);
    }

    #[test]
    fn nothing_is_decided_before_its_end() {
        let mut r = Receiver::default();
        let mut book = Book::default();
        add(&mut r, &mut book, 1, 0, 100.0, false);
        assert_eq!(advance(&mut r, &book, 99, &TH), vec![]);
        assert_eq!(r.in_flight(), 1);
        assert_eq!(advance(&mut r, &book, 100, &TH), vec![(1, End::Received)]);
        assert_eq!(r.in_flight(), 0);
    }

    #[test]
    fn a_transmitting_node_hears_nothing_and_abandons_its_reception() {
        let mut r = Receiver::default();
        run(&mut r, &[(1, 0, 100.0)], 5, &TH);
        r.transmit(SimTime(50));
        let out = run(&mut r, &[(2, 10, 1e6), (3, 50, 1e6)], 1000, &TH);
        assert_eq!(
            out,
            vec![
                (1, End::Lost(Cause::HalfDuplex)),
                (2, End::Lost(Cause::HalfDuplex)),
                // Free again once the transmission ends, but packet 2 still interferes.
                (3, End::Lost(Cause::Collision)),
            ]
        );
    }

    #[test]
    fn threshold_receiver_captures_a_strong_packet() {
        let mut r = Receiver::default();
        // Strong packet locks (SINR 1000); a weak one arrives: interference only, and the
        // strong one's SINR stays 1000/(1+10) ≈ 91 > 6.31, so it is received.
        let out = run(&mut r, &[(1, 0, 1000.0), (2, 1, 10.0)], 200, &TH);
        assert_eq!(out, vec![(1, End::Received), (2, End::Lost(Cause::Collision))]);
        // An equal-power overlap drags SINR to 1000/1001 < 6.31: lost to collision.
        let out = run(&mut r, &[(3, 300, 1000.0), (4, 301, 1000.0)], 500, &TH);
        assert_eq!(
            out,
            vec![(3, End::Lost(Cause::Collision)), (4, End::Lost(Cause::Collision))]
        );
    }

    #[test]
    fn threshold_receiver_rejects_weak_or_drowned_arrivals() {
        let mut r = Receiver::default();
        // SNR 7 dB < 10 dB; then, with that weak arrival in the air, SINR 40/(1+5) < 10
        // though SNR 40 ≥ 10.
        let out = run(&mut r, &[(1, 0, 5.0), (2, 0, 40.0)], 200, &TH);
        assert_eq!(
            out,
            vec![(1, End::Lost(Cause::Channel)), (2, End::Lost(Cause::Collision))]
        );
        assert_eq!(run(&mut r, &[(3, 300, 40.0)], 500, &TH), vec![(3, End::Received)]);
        // Decoding threshold: locked at SINR 12, interference drops it to 12/1.5 = 8 (≥ 6.31).
        let mut r3 = Receiver::default();
        let out = run(&mut r3, &[(1, 0, 12.0), (2, 0, 0.5)], 200, &TH);
        assert_eq!(out[0], (1, End::Received));
    }

    #[test]
    fn the_channel_is_clear_while_nothing_interferes_and_the_node_is_not_sending() {
        let mut r = Receiver::default();
        let mut book = Book::default();
        add(&mut r, &mut book, 1, 50, 1000.0, false); // in the air 50–150
        add(&mut r, &mut book, 2, 60, 1000.0, true); // erased: takes up no power
        advance(&mut r, &book, 100, &TH);
        assert!(!r.is_clear());
        assert_eq!((r.clear_time(), r.busy_until()), (SimTime(50), SimTime(150)));
        advance(&mut r, &book, 300, &TH);
        assert!(r.is_clear());
        assert_eq!(r.clear_time(), SimTime(200), "0–50 and 150–300");
        // Sending 300–350 is busy too; the meter counts it as transmitting, the lock as receiving.
        r.sending(SimTime(350));
        assert!(!r.is_clear());
        r.clock(SimTime(400));
        assert_eq!(r.clear_time(), SimTime(250));
        assert_eq!(r.meter.time(State::Tx), SimTime(50));
        assert_eq!(r.meter.time(State::Rx), SimTime(100));
        assert_eq!(r.meter.time(State::Idle), SimTime(250));
    }

    #[test]
    fn erased_arrivals_do_not_interfere() {
        let mut r = Receiver::default();
        let mut book = Book::default();
        add(&mut r, &mut book, 1, 0, 1000.0, true);
        add(&mut r, &mut book, 2, 10, 100.0, false);
        let out = advance(&mut r, &book, 500, &TH);
        assert_eq!(out, vec![(1, End::Lost(Cause::Channel)), (2, End::Received)]);
    }
}
