//! Filing receptions: each receiver's arrivals resolved in time order when it is settled
//! (`acoustic::Receiver`), a reception known in advance completed at its turn, and what a
//! completed reception does (the receiver measures and its controller runs).

use crate::acoustic::loss::{DRAW_PER, uniform};

use crate::acoustic::{Cause, End, Erasure, Loss, RxModel};
use crate::engine::{Scheduler, SimTime, prefetch};
use crate::metrics::{ReceptionRecord, Sink};

use super::link::{DUE_SCAN, DecidedReception, Ended, LinkLayer, Reception};
use super::links::NO_LINK;
use super::{Event, HEARD_CAPACITY, World};
use crate::scenario::Scenario;

impl World<'_> {
    /// Resolves receiver `to`'s arrivals up to `now`. Receptions an agent acts on wait for
    /// their `RxEnd`; in network-only runs they are completed here.
    pub(super) fn settle(&mut self, to: usize, now: SimTime, sink: &mut impl Sink) {
        let b = self.link.budget;
        let LinkLayer {
            receivers,
            receptions,
            ended,
            ..
        } = &mut self.link;
        let arrival = |key: u32| receptions[key as usize].arrival;
        receivers[to].advance(now, b.noise, &b.decoder, arrival, ended);
        // By index: completing a reception borrows the world, not the list (which it leaves alone).
        for i in 0..self.link.ended.len() {
            let (rx, end) = self.link.ended[i];
            let outcome = self.link.outcome(self.sc, rx as usize, end);
            if self.sc.network_only {
                let r = self.link.receptions.remove(rx as usize);
                self.complete(r.ended(), outcome, sink);
            } else {
                self.link.receptions[rx as usize].outcome = Some(outcome);
            }
        }
        self.link.ended.clear();
    }

    /// Settles every receiver (network-only runs: before samples, periodically, at the end).
    pub(super) fn settle_all(&mut self, now: SimTime, sink: &mut impl Sink) {
        if self.interacting() && self.sc.network_only {
            for k in 0..self.link.receivers.len() {
                self.settle(k, now, sink);
            }
        }
    }

    /// Completes the receptions waiting in `due` (runs without a MAC) whose end comes before
    /// the event of key `before`, in the order their `RxEnd` events would have run: each
    /// counts as one event, and nothing else runs between them.
    pub(super) fn complete_due(&mut self, before: u128, sink: &mut impl Sink) {
        while self.link.due.front().is_some_and(|d| d.key < before) {
            let d = self.link.due.pop_front().expect("looked at above");
            self.prefetch_due();
            self.sched.count_processed();
            // Decided when sent, unless the receiver's battery has run out since.
            let modem = &mut self.link.receivers[d.to as usize];
            modem.clock(d.end());
            let outcome = if modem.alive() {
                d.outcome
            } else {
                Err(Cause::Depleted)
            };
            let airtime = self.link.packets[d.packet as usize]
                .cut
                .unwrap_or(self.link.budget.airtime);
            self.act_on(d.end(), d.ended(airtime), outcome, sink);
        }
    }

    /// Brings into cache what the next receptions in `due` will touch: the receiver's record
    /// two ahead, then its neighbour records one ahead (found through the record). In swarms
    /// larger than the cache these are misses otherwise.
    pub(super) fn prefetch_due(&self) {
        let receiver = |ahead: usize| self.link.due.get(ahead);
        if let Some(r) = receiver(1) {
            prefetch(&self.agents[r.to as usize]);
        }
        if let Some(r) = receiver(0) {
            let heard = &self.agents[r.to as usize].heard;
            prefetch(&heard[..heard.len().min(HEARD_CAPACITY)]);
        }
    }

    /// The last bit of reception `rx` has arrived (runs with a MAC): its receiver settles up
    /// to now, which decides it, and it is acted on.
    pub(super) fn rx_end(&mut self, now: SimTime, rx: usize, sink: &mut impl Sink) {
        let to = self.link.receptions[rx].to as usize;
        self.settle(to, now, sink);
        let r = self.link.receptions.remove(rx);
        let outcome = r.outcome.expect("a reception is decided by its end");
        self.act_on(now, r.ended(), outcome, sink);
    }

    /// Completes reception `r` at its end, and runs the receiver's controller on a delivery.
    pub(super) fn act_on(
        &mut self,
        now: SimTime,
        r: Ended,
        outcome: Result<(), Cause>,
        sink: &mut impl Sink,
    ) {
        if let Some(to) = self.complete(r, outcome, sink)
            && !self.sc.network_only
        {
            self.control(now, to);
        }
    }

    /// Books a reception's outcome and frees its packet's share; on delivery the receiver
    /// stores the data, and its index is returned.
    pub(super) fn complete(
        &mut self,
        r: Ended,
        outcome: Result<(), Cause>,
        sink: &mut impl Sink,
    ) -> Option<usize> {
        let pid = r.packet as usize;
        let to = r.to as usize;
        if self.sc.receptions_output {
            let p = &self.link.packets[pid];
            let spread = self.link.spreads.remove(&(((pid as u64) << 32) | to as u64));
            sink.reception(&ReceptionRecord {
                from: p.from as usize,
                to,
                sent_s: p.sent.as_secs_f64(),
                start_s: r.start.as_secs_f64(),
                end_s: r.end.as_secs_f64(),
                delay_spread_s: spread.map_or(0.0, f64::from),
                outcome: outcome.err(),
            });
        }
        let delivered = match outcome {
            Err(cause) => {
                self.count_loss(r.link, cause);
                None
            }
            Ok(()) => {
                self.rec.delivered += 1;
                self.rec.delivered_bits += self.sc.beacon.bits as u64;
                let p = &self.link.packets[pid];
                let latency = r.end.saturating_sub(p.sent);
                self.rec.latency.record_time(latency);
                if r.link != NO_LINK {
                    self.link.links.count(r.link, None);
                    let us = latency.as_micros_rounded().min(u32::MAX as u64);
                    self.link.links.latencies.push(((r.link as u64) << 32) | us);
                }
                sink.delivery(&crate::metrics::Delivery {
                    from: p.from as usize,
                    to,
                    sent_s: p.sent.as_secs_f64(),
                    arrived_s: r.end.as_secs_f64(),
                });
                self.store(r.end, to, pid);
                Some(to)
            }
        };
        let p = &mut self.link.packets[pid];
        p.pending -= 1;
        if p.pending == 0 {
            self.link.packets.remove(pid);
        }
        delivered
    }
}

/// A reception's verdict from the channel: what the link layer decides from the scenario's
/// channel alone (no world).
impl LinkLayer {
    /// Files a reception sent now. With a MAC it goes on its receiver's timeline (and, where
    /// agents act on receptions, gets its `RxEnd` event); without one its outcome is decided
    /// at once and it waits in `due`, in key order.
    pub(super) fn file(
        &mut self,
        sc: &Scenario,
        sched: &mut Scheduler<Event>,
        mut reception: Reception,
        interacting: bool,
    ) {
        let (start, end) = (reception.arrival.start, reception.arrival.end);
        if interacting {
            let slot = self.receptions.vacant_entry();
            let rx = slot.key() as u32;
            reception.arrival.key = rx;
            let to = reception.to as usize;
            slot.insert(reception);
            self.receivers[to].arrive(start, rx);
            if !sc.network_only {
                sched.schedule(end, Event::RxEnd { rx });
            }
        } else {
            // Ends come almost in sending order: the place is looked for from the back, a few
            // entries deep, and by bisection beyond, where many are in flight (an airtime of
            // many beacon periods) and a scan would be quadratic.
            let key = sched.reserve(end);
            let due_q = &self.due;
            let near = due_q.iter().rev().take(DUE_SCAN).position(|d| d.key < key);
            let at = match near {
                Some(i) => due_q.len() - i,
                None if due_q.len() <= DUE_SCAN => 0,
                None => due_q.partition_point(|d| d.key < key),
            };
            let due = DecidedReception {
                key,
                packet: reception.packet,
                to: reception.to,
                link: reception.link,
                outcome: self.alone(sc, &reception),
            };
            self.due.insert(at, due);
        }
    }

    /// What a receiver's verdict means for the count (BER receivers draw here).
    pub(super) fn outcome(&self, sc: &Scenario, rx: usize, end: End) -> Result<(), Cause> {
        let r = &self.receptions[rx];
        if self.packets[r.packet as usize].cut.is_some() {
            return Err(Cause::Depleted);
        }
        match end {
            End::Received => Ok(()),
            End::Lost(cause) => Err(cause),
            End::Draw { min_sinr, snr } => self.per_draw(sc, &self.receptions[rx], min_sinr, snr),
        }
    }

    /// Without a MAC receptions never interact: erasure, then the noise-only power budget.
    pub(super) fn alone(&self, sc: &Scenario, reception: &Reception) -> Result<(), Cause> {
        let r = &reception.arrival;
        if self.packets[reception.packet as usize].cut.is_some() {
            return Err(Cause::Depleted);
        }
        if r.erased {
            return Err(Cause::Channel);
        }
        match &sc.channel.loss {
            Loss::Erasure(_) => Ok(()),
            Loss::Snr(s) => {
                let snr = r.power / self.budget.noise;
                match s.receiver {
                    RxModel::Threshold { decoding_db, .. } => {
                        if crate::acoustic::propagation::to_db(snr) >= decoding_db {
                            Ok(())
                        } else {
                            Err(Cause::Channel)
                        }
                    }
                    RxModel::Ber { .. } => self.per_draw(sc, reception, snr, snr),
                    RxModel::Umodem { acquisition_db } => {
                        if crate::acoustic::propagation::to_db(snr) >= acquisition_db {
                            self.per_draw(sc, reception, snr, snr)
                        } else {
                            Err(Cause::Channel)
                        }
                    }
                }
            }
        }
    }

    /// Whether the erasure model (if any) drops packet `seq` on link (from → to), stepping
    /// the link's Gilbert–Elliott chain once per packet that reaches the receiver.
    pub(super) fn erased(&mut self, sc: &Scenario, from: u32, to: u32, seq: u64) -> bool {
        let Loss::Erasure(e) = sc.channel.loss else {
            return false;
        };
        let seed = sc.seed;
        let mut stateless = false;
        let bad = match e {
            Erasure::None => return false,
            Erasure::Bernoulli { .. } => &mut stateless,
            Erasure::GilbertElliott { .. } => self.erasure_state.entry((from, to)).or_default(),
        };
        e.erased(seed, from as u64, to as u64, seq, bad)
    }

    /// BER receiver: success against PER at the lowest SINR; a failure that the noise-only
    /// SNR would have survived with the same draw is blamed on the interference.
    pub(super) fn per_draw(
        &self,
        sc: &Scenario,
        r: &Reception,
        min_sinr: f64,
        snr: f64,
    ) -> Result<(), Cause> {
        let p = &self.packets[r.packet as usize];
        let bits = sc.beacon.bits;
        let u = uniform(sc.seed, DRAW_PER, p.from as u64, r.to as u64, p.seq);
        let ch = &sc.channel;
        if u >= ch.per(min_sinr, bits) {
            Ok(())
        } else if u >= ch.per(snr, bits) {
            Err(Cause::Collision)
        } else {
            Err(Cause::Channel)
        }
    }
}
