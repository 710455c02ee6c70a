//! The link layer inside a run: broadcasting a beacon, the arrival window at each receiver
//! (half-duplex, erasure, collisions, SINR), and the accounting of every attempt by cause.

use rand::RngExt;

use crate::acoustic::loss::{DRAW_PER, uniform};
use crate::acoustic::{Cause, End, Loss, Mac, RxModel};
use crate::engine::SimTime;
use crate::metrics::{LinkRow, Sink};

use super::{Event, V2, World};

/// A broadcast in flight: what the sender knew when it sent.
#[derive(Debug, Clone)]
pub(super) struct Packet {
    pub from: u32,
    /// The sender's beacon counter: keys the per-link random draws.
    pub seq: u64,
    pub sent: SimTime,
    pub est: V2,
    pub vel: V2,
    /// Receptions still to complete; the slab slot is freed at zero.
    pub pending: u32,
    /// The sender's current plan (planning runs only).
    pub plan: Option<super::planning::SharedPlan>,
    pub extras: super::paper::Extras,
}

/// One packet's arrival at one receiver.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reception {
    packet: u32,
    to: u32,
    /// Received power (linear; 1 without a power model).
    power: f64,
    /// Already decided: lost to this cause.
    fate: Option<Cause>,
    /// Whether the receiver saw its start (and so must see its end).
    started: bool,
}

/// Counters of one directed link.
#[derive(Debug, Default)]
pub(super) struct LinkStats {
    sent: u64,
    delivered: u64,
    lost: [u64; 4],
    latency_us: Vec<u32>,
}

impl World<'_> {
    fn distance(&self, k: usize, l: usize) -> f64 {
        let (a, b) = (&self.agents[k], &self.agents[l]);
        let d2 = (a.state.position() - b.state.position()).norm_squared();
        (d2 + (a.depth_m - b.depth_m).powi(2)).sqrt()
    }

    fn count_loss(&mut self, from: u32, to: u32, cause: Cause) {
        self.lost[cause.index()] += 1;
        if self.sc.links_output {
            self.links.entry((from, to)).or_default().lost[cause.index()] += 1;
        }
    }

    pub(super) fn beacon(&mut self, now: SimTime, k: usize) {
        let sc = self.sc;
        let ch = &sc.channel;
        let airtime = ch.airtime(sc.beacon.bits);
        if ch.half_duplex
            && let Some(abandoned) = self.receivers[k].transmit(now + airtime)
        {
            self.receptions[abandoned as usize].fate = Some(Cause::HalfDuplex);
        }
        let sender = &mut self.agents[k];
        let seq = sender.beacons_sent;
        sender.beacons_sent += 1;
        let packet = Packet {
            from: k as u32,
            seq,
            sent: now,
            est: sender.est,
            vel: sender.state.velocity(),
            pending: 0,
            plan: self.planning.as_ref().map(|p| p.own[k].clone()),
            extras: super::paper::Extras {
                observed: self.observer.as_ref().filter(|_| k > 0).map(|o| o.estimate[k]),
                consensus: self
                    .finite_time
                    .as_ref()
                    .filter(|f| k > 0 && f.round > 0)
                    .map(|f| f.value[k]),
            },
        };
        let id = self.packets.insert(packet);
        let n = self.agents.len();
        let mut candidates = std::mem::take(&mut self.candidates);
        match &self.grid {
            Some(g) => g.near(&self.agents[k].state.position(), &mut candidates),
            None => {
                candidates.clear();
                candidates.extend(0..n as u32);
            }
        }
        // Every other agent is one attempt; those the grid never visits are out of reach.
        self.sent += n as u64 - 1;
        let visited = candidates.iter().filter(|&&l| l as usize != k).count();
        self.lost[Cause::Range.index()] += (n - 1 - visited) as u64;
        let reach = ch.reach_m();
        let mut pending = 0;
        for &l in &candidates {
            let l = l as usize;
            if l == k {
                continue;
            }
            if sc.links_output {
                self.links.entry((k as u32, l as u32)).or_default().sent += 1;
            }
            let d = self.distance(k, l);
            if d > reach {
                self.count_loss(k as u32, l as u32, Cause::Range);
                continue;
            }
            pending += 1;
            let power = ch.powers(d).0;
            let rx = self.receptions.insert(Reception {
                packet: id as u32,
                to: l as u32,
                power,
                fate: None,
                started: false,
            }) as u32;
            let start = now + ch.propagation(d, self.agents[k].depth_m, self.agents[l].depth_m);
            // Without a MAC receptions never interact: the arrival's start changes nothing,
            // so only its end is an event.
            if !matches!(ch.mac, Mac::None) {
                self.sched.schedule(start, Event::RxStart { rx });
            }
            self.sched.schedule(start + airtime, Event::RxEnd { rx });
        }
        self.candidates = candidates;
        if pending == 0 {
            self.packets.remove(id);
        } else {
            self.packets[id].pending = pending;
        }
        let jitter = if sc.beacon.jitter_s > 0.0 {
            self.streams[k]
                .beacon
                .random_range(-sc.beacon.jitter_s..sc.beacon.jitter_s)
        } else {
            0.0
        };
        let due = now + SimTime::from_secs_f64(sc.beacon.period_s + jitter);
        self.sched
            .schedule(ch.transmit_time(k, due), Event::Beacon { agent: k as u32 });
    }

    pub(super) fn rx_start(&mut self, now: SimTime, rx: usize) {
        let ch = &self.sc.channel;
        let r = self.receptions[rx];
        let to = r.to as usize;
        let receiver_busy = ch.half_duplex && self.receivers[to].is_transmitting(now);
        // Erasure models drop the packet before it can interfere: the channel ate it.
        if !receiver_busy && self.erased(&r) {
            self.receptions[rx].fate = Some(Cause::Channel);
            return;
        }
        let noise = ch.powers(1.0).1;
        let decoder = ch.decoder();
        let verdict = self.receivers[to].start(now, rx as u32, r.power, noise, &decoder);
        let rec = &mut self.receptions[rx];
        rec.started = true;
        rec.fate = verdict;
    }

    pub(super) fn rx_end(&mut self, now: SimTime, rx: usize, sink: &mut impl Sink) {
        let sc = self.sc;
        let ch = &sc.channel;
        let mut r = self.receptions.remove(rx);
        if matches!(ch.mac, Mac::None) && self.erased(&r) {
            r.fate = Some(Cause::Channel); // no RxStart without a MAC: the erasure is decided here
        }
        let p = if self.packets[r.packet as usize].pending <= 1 {
            self.packets.remove(r.packet as usize)
        } else {
            let q = &mut self.packets[r.packet as usize];
            q.pending -= 1;
            q.clone()
        };
        let noise = ch.powers(1.0).1;
        let end = if r.started {
            self.receivers[r.to as usize].end(rx as u32, noise, &ch.decoder())
        } else {
            End::NotLocked
        };
        let outcome = match (r.fate, end) {
            (Some(cause), _) => Err(cause),
            (None, End::Received) => Ok(()),
            (None, End::Lost(cause)) => Err(cause),
            (None, End::Draw { min_sinr, snr }) => self.per_draw(&p, r.to, min_sinr, snr),
            // Never started (no MAC): only the power budget can still fail it.
            (None, End::NotLocked) if !r.started => self.noise_only(&p, r.to, r.power / noise),
            (None, End::NotLocked) => Err(Cause::Collision),
        };
        match outcome {
            Err(cause) => self.count_loss(p.from, r.to, cause),
            Ok(()) => {
                self.delivered += 1;
                let latency = now.saturating_sub(p.sent).as_secs_f64();
                self.latency.record(latency);
                if sc.links_output {
                    let link = self.links.entry((p.from, r.to)).or_default();
                    link.delivered += 1;
                    link.latency_us.push((latency * 1e6).round() as u32);
                }
                sink.delivery(&crate::metrics::Delivery {
                    from: p.from as usize,
                    to: r.to as usize,
                    sent_s: p.sent.as_secs_f64(),
                    arrived_s: now.as_secs_f64(),
                });
                self.deliver(now, r.to as usize, &p);
            }
        }
    }

    /// Whether the erasure model (if any) drops this arrival, stepping its link's state.
    fn erased(&mut self, r: &Reception) -> bool {
        let Loss::Erasure(e) = self.sc.channel.loss else {
            return false;
        };
        if matches!(e, crate::acoustic::Erasure::None) {
            return false;
        }
        let p = &self.packets[r.packet as usize];
        let (from, seq) = (p.from, p.seq);
        let bad = self.erasure_state.entry((from, r.to)).or_default();
        e.erased(self.sc.seed, from as u64, r.to as u64, seq, bad)
    }

    /// BER receiver: success against PER at the lowest SINR; a failure that the noise-only
    /// SNR would have survived with the same draw is blamed on the interference.
    fn per_draw(&self, p: &Packet, to: u32, min_sinr: f64, snr: f64) -> Result<(), Cause> {
        let bits = self.sc.beacon.bits;
        let u = uniform(self.sc.seed, DRAW_PER, p.from as u64, to as u64, p.seq);
        let ch = &self.sc.channel;
        if u >= ch.per(min_sinr, bits) {
            Ok(())
        } else if u >= ch.per(snr, bits) {
            Err(Cause::Collision)
        } else {
            Err(Cause::Channel)
        }
    }

    /// Without a MAC, the `snr` model still decides each packet on its noise-only SNR.
    fn noise_only(&self, p: &Packet, to: u32, snr: f64) -> Result<(), Cause> {
        match &self.sc.channel.loss {
            Loss::Erasure(_) => Ok(()),
            Loss::Snr(s) => match s.receiver {
                RxModel::Threshold { decoding_db, .. } => {
                    if crate::acoustic::propagation::to_db(snr) >= decoding_db {
                        Ok(())
                    } else {
                        Err(Cause::Channel)
                    }
                }
                RxModel::Ber { .. } => self.per_draw(p, to, snr, snr),
            },
        }
    }

    /// Sends every link's counters to the sink, in (from, to) order.
    pub(super) fn report_links(&self, sink: &mut impl Sink) {
        if !self.sc.links_output {
            return;
        }
        let mut keys: Vec<&(u32, u32)> = self.links.keys().collect();
        keys.sort_unstable();
        for key in keys {
            let s = &self.links[key];
            let mut lat = s.latency_us.clone();
            lat.sort_unstable();
            sink.link(&LinkRow {
                from: key.0 as usize,
                to: key.1 as usize,
                sent: s.sent,
                delivered: s.delivered,
                lost: s.lost,
                latency_p50_s: nearest_rank(&lat, 0.5),
                latency_p99_s: nearest_rank(&lat, 0.99),
            });
        }
    }
}

/// Nearest-rank quantile of sorted microseconds, in seconds (NaN when empty).
fn nearest_rank(sorted_us: &[u32], q: f64) -> f64 {
    if sorted_us.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * sorted_us.len() as f64).ceil() as usize).clamp(1, sorted_us.len());
    sorted_us[rank - 1] as f64 / 1e6
}
