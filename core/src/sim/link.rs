//! The link layer inside a run: broadcasting a beacon, handing each arrival to its receiver's
//! timeline (half-duplex, erasure, collisions, SINR: `acoustic::Receiver`), and the accounting
//! of every attempt by cause.
//!
//! Events: a beacon schedules nothing per arrival start. When receptions interact (a MAC),
//! each receiver resolves its arrivals in time order whenever it is settled: before it
//! transmits, at every `RxEnd` (runs whose agents act on deliveries), and on the periodic
//! `Settle` of network-only runs, which therefore have no event per reception at all.
//! Without a MAC a reception's fate is known when it is sent: it waits in `World::due`,
//! keyed as its `RxEnd` would be, and is completed just before the first later event.

use std::rc::Rc;

use rand::RngExt;
use rustc_hash::FxHashMap;

use crate::acoustic::loss::{DRAW_PER, uniform};
use std::collections::VecDeque;

use slab::Slab;

use crate::acoustic::{
    Arrival, Budget, Cause, End, Erasure, Fading, Loss, Mac, Meter, Receiver, RxModel, State,
};
use crate::engine::{SimTime, prefetch};
use crate::metrics::{AgentEnergy, LinkRow, ReceptionRecord, Sink, Transmission};
use crate::scenario::Scenario;
use crate::scenario::traffic::Traffic;

use super::{Event, HEARD_CAPACITY, Payload, V2, World};

/// The link layer's state in a run: packets in flight and their receptions, every agent's
/// receiver timeline, the per-link counters and the channel's constants.
pub(super) struct LinkLayer {
    /// Each agent's acoustic receiver (used only with a MAC).
    pub receivers: Vec<Receiver>,
    /// The channel's constants for this run.
    pub budget: Budget,
    /// The ocean's table when the channel traces rays (`propagation = "rays"`): each path's
    /// TL and first-arrival delay come from it instead of straight-line Thorp.
    pub ocean: Option<std::sync::Arc<crate::acoustic::ocean::table::Table>>,
    /// Scratch: receptions a receiver has just resolved.
    pub ended: Vec<(u32, End)>,
    /// (delay, power) of every pair k·n + l, for nodes that never move (empty otherwise).
    pub paths: Vec<(SimTime, f64)>,
    pub packets: Slab<Packet>,
    /// Receptions waiting for their receiver to settle them (runs with a MAC).
    pub receptions: Slab<Reception>,
    /// Scratch: the agents a broadcast may reach.
    pub candidates: Vec<u32>,
    /// Scratch beside `candidates`: each one's path from the sender, if within reach.
    pub candidate_paths: Vec<Option<(SimTime, f64)>>,
    /// Every agent's depth, m (fixed for the run).
    pub depths: Vec<f64>,
    /// Without a MAC a reception's fate is known when it is sent: it waits here in key
    /// order instead of in the event queue, and is completed just before the first event
    /// after it (see [`World::complete_due`]). Held by value, so that they are read in the
    /// order they were queued.
    pub due: VecDeque<Due>,
    pub links: Links,
    /// Gilbert–Elliott state per directed link (true: bad).
    pub erasure_state: FxHashMap<(u32, u32), bool>,
    /// Fading of each packet's power (the `snr` model's; none otherwise).
    pub fading: Fading,
    /// RMS multipath delay spread of each reception in the air, by (packet << 32 | to): kept
    /// only for `receptions.csv` through the ocean (straight lines have one path: 0).
    pub spreads: FxHashMap<u64, f32>,
    /// With a schedule (`traffic.file`): how many of each agent's sends have been made.
    pub sends_made: Vec<usize>,
    /// Each agent's packet waiting out a contention window (`mac = "cw"`).
    pub backoffs: Vec<Option<Backoff>>,
}

/// A packet waiting for `left` more of clear channel; `mark` is the receiver's clear time
/// when it was last looked at.
#[derive(Debug, Clone, Copy)]
pub(super) struct Backoff {
    left: SimTime,
    mark: SimTime,
}

/// How far from the back of `due` a new reception's place is looked for before bisecting.
const DUE_SCAN: usize = 16;

impl LinkLayer {
    pub fn new(
        sc: &Scenario,
        budget: Budget,
        ocean: Option<std::sync::Arc<crate::acoustic::ocean::table::Table>>,
    ) -> LinkLayer {
        let n = sc.agents.len();
        LinkLayer {
            ocean,
            receivers: (0..n)
                .map(|_| Receiver::new(Meter::new(sc.channel.power, sc.channel.battery_j)))
                .collect(),
            budget,
            ended: Vec::new(),
            paths: if sc.network_only && n <= PATH_CACHE_MAX_AGENTS {
                vec![(UNKNOWN_PATH, 0.0); n * n]
            } else {
                Vec::new()
            },
            packets: Slab::new(),
            receptions: Slab::new(),
            candidates: Vec::new(),
            candidate_paths: Vec::new(),
            depths: sc.agents.iter().map(|a| a.depth_m).collect(),
            due: VecDeque::new(),
            links: Links::new(n, sc.links_output),
            erasure_state: Default::default(),
            fading: match sc.channel.loss {
                Loss::Snr(s) => s.fading,
                Loss::Erasure(_) => Fading::None,
            },
            spreads: Default::default(),
            sends_made: vec![0; n],
            backoffs: vec![None; n],
        }
    }
}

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
    pub carried: Option<Rc<Payload>>,
    /// The sender's battery ran out before the packet's end, which it never sent: every
    /// reception is lost (to depletion), and interferes only until then.
    pub cut: Option<SimTime>,
}

/// One packet's arrival at one receiver.
#[derive(Debug, Clone, Copy)]
pub(super) struct Reception {
    packet: u32,
    to: u32,
    /// Row in the link table, or [`NO_LINK`] without `links.csv`.
    link: u32,
    /// What the receiver is handed: times, power, erasure (its key is this reception's).
    arrival: Arrival,
    /// Decided by the receiver, waiting for its `RxEnd` event to be acted on.
    outcome: Option<Result<(), Cause>>,
}

/// A reception of a run without a MAC, as it waits in `due`: its event key (whose time is
/// its end) and its outcome, decided when it is sent (nothing can change it then); 32 bytes
/// against 64 for a key beside a [`Reception`], so every insert moves half the bytes.
#[derive(Debug, Clone, Copy)]
pub(super) struct Due {
    key: u128,
    packet: u32,
    to: u32,
    link: u32,
    outcome: Result<(), Cause>,
}

impl Due {
    fn end(&self) -> SimTime {
        SimTime((self.key >> 64) as u64)
    }

    /// In the air from one airtime before its end (every frame of such a run is one airtime
    /// long).
    fn ended(&self, airtime: SimTime) -> Ended {
        Ended {
            packet: self.packet,
            to: self.to,
            link: self.link,
            start: self.end().saturating_sub(airtime),
            end: self.end(),
        }
    }
}

/// A reception at its end, as completing it needs it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Ended {
    packet: u32,
    to: u32,
    link: u32,
    start: SimTime,
    end: SimTime,
}

impl Reception {
    fn ended(&self) -> Ended {
        Ended {
            packet: self.packet,
            to: self.to,
            link: self.link,
            start: self.arrival.start,
            end: self.arrival.end,
        }
    }
}

const NO_LINK: u32 = u32::MAX;

/// A pair whose path has not been computed yet (see [`World::path`]); a negative power
/// marks one beyond reach.
pub(super) const UNKNOWN_PATH: SimTime = SimTime(u64::MAX);

/// Network-only runs up to this size keep every pair's delay and power (1 MB at 256 nodes).
pub(super) const PATH_CACHE_MAX_AGENTS: usize = 256;

/// Counters of one directed link (`links.csv`); kept only when that file is asked for. An
/// attempt is counted where it ends (delivered, a loss or in flight), so `sent` is their sum
/// and a beacon touches no row.
#[derive(Debug, Clone, Copy)]
struct LinkCounters {
    from: u32,
    to: u32,
    delivered: u32,
    lost: [u32; Cause::COUNT],
    /// Receptions still in the air at the end (set by [`World::in_flight`]).
    in_flight: u32,
}

/// The link table: a row per directed link that saw an attempt, and every delivery's
/// latency tagged with its row, so memory grows with links and deliveries, never with a
/// per-link list. Small swarms index rows directly by (to, from): the receptions a receiver
/// resolves then land in one contiguous stretch of rows.
#[derive(Debug, Default)]
pub(super) struct Links {
    /// `Some(n)`: row to·n + from, all n² rows allocated up front.
    dense: Option<usize>,
    row: FxHashMap<(u32, u32), u32>,
    rows: Vec<LinkCounters>,
    /// (row << 32) | latency in µs, one per delivery.
    latencies: Vec<u64>,
    /// Outcomes not yet added to their rows, as (row << 3) | outcome (0: delivered, 1 + the
    /// loss cause). A row is rarely in cache when its reception ends, so outcomes are added
    /// in batches, where the processor overlaps the misses, instead of one at a time.
    outcomes: Vec<u64>,
}

/// Outcomes held before they are added to the rows.
const OUTCOME_BATCH: usize = 1 << 16;

/// Swarms up to this size get the direct n² link table (32 MB at 1,000 nodes).
const DENSE_LINKS_MAX_AGENTS: usize = 1024;

fn counters(from: u32, to: u32) -> LinkCounters {
    LinkCounters {
        from,
        to,
        delivered: 0,
        lost: [0; Cause::COUNT],
        in_flight: 0,
    }
}

impl Links {
    pub(super) fn new(n: usize, wanted: bool) -> Links {
        if !wanted || n > DENSE_LINKS_MAX_AGENTS {
            return Links::default();
        }
        let n32 = n as u32;
        Links {
            dense: Some(n),
            rows: (0..n32)
                .flat_map(|t| (0..n32).map(move |f| counters(f, t)))
                .collect(),
            ..Links::default()
        }
    }

    /// Books one outcome of link `row`: `None` delivered, else lost to the cause.
    fn count(&mut self, row: u32, lost: Option<Cause>) {
        let code = lost.map_or(0, |c| 1 + c.index() as u64);
        self.outcomes.push(((row as u64) << 3) | code);
        if self.outcomes.len() >= OUTCOME_BATCH {
            self.flush();
        }
    }

    /// Adds the held outcomes to their rows.
    fn flush(&mut self) {
        for &x in &self.outcomes {
            let row = &mut self.rows[(x >> 3) as usize];
            match x & 7 {
                0 => row.delivered += 1,
                c => row.lost[c as usize - 1] += 1,
            }
        }
        self.outcomes.clear();
    }

    /// The row of link (from → to), made on its first attempt.
    fn row(&mut self, from: u32, to: u32) -> u32 {
        match self.dense {
            Some(n) => to * n as u32 + from,
            None => {
                let rows = &mut self.rows;
                *self.row.entry((from, to)).or_insert_with(|| {
                    rows.push(counters(from, to));
                    (rows.len() - 1) as u32
                })
            }
        }
    }
}

impl World<'_> {
    fn distance(&self, k: usize, l: usize) -> f64 {
        let (p, z) = (&self.positions, &self.link.depths);
        let d2 = (p[k] - p[l]).norm_squared();
        (d2 + (z[k] - z[l]).powi(2)).sqrt()
    }

    /// What k's beacon carries besides its estimate, if anything.
    fn carried(&self, k: usize) -> Option<Rc<Payload>> {
        let mut carried = Payload::default();
        for f in &self.features {
            f.carry(k, &mut carried);
        }
        let empty = carried.plan.is_none() && carried.extras == super::payload::Extras::default();
        (!empty).then(|| Rc::new(carried))
    }

    /// Propagation delay and received power from k to l, or `None` beyond reach. Nodes of
    /// network-only runs never move, so small ones keep every pair's values once computed.
    fn path(&mut self, k: usize, l: usize) -> Option<(SimTime, f64)> {
        let n = self.agents.len();
        if let Some(&(delay, power)) = self.link.paths.get(k * n + l)
            && delay != UNKNOWN_PATH
        {
            return (power >= 0.0).then_some((delay, power));
        }
        let d = self.distance(k, l);
        let ch = &self.sc.channel;
        let (zk, zl) = (self.link.depths[k], self.link.depths[l]);
        let path = (d <= self.link.budget.reach_m)
            .then(|| match &self.link.ocean {
                None => Some((ch.propagation(d, zk, zl), self.link.budget.rx_power(d))),
                // Through the ocean: the first arrival's delay and the arrivals' summed power
                // at the horizontal range (no arrival at all: nothing is heard, as beyond reach).
                Some(t) => t
                    .path(zk, zl, (self.positions[k] - self.positions[l]).norm())
                    .map(|p| {
                        (
                            SimTime::from_secs_f64(p.first_s),
                            self.link.budget.rx_power_tl(p.tl_db),
                        )
                    }),
            })
            .flatten();
        if let Some(slot) = self.link.paths.get_mut(k * n + l) {
            *slot = path.unwrap_or((SimTime::ZERO, -1.0));
        }
        path
    }

    /// The RMS delay spread of the arrivals from k to l through the ocean's table, s.
    fn spread(&self, t: &crate::acoustic::ocean::table::Table, k: usize, l: usize) -> f64 {
        let r = (self.positions[k] - self.positions[l]).norm();
        t.path(self.link.depths[k], self.link.depths[l], r)
            .map_or(0.0, |p| p.spread_s)
    }

    fn count_loss(&mut self, link: u32, cause: Cause) {
        self.rec.lost[cause.index()] += 1;
        if link != NO_LINK {
            self.link.links.count(link, Some(cause));
        }
    }

    /// Whether receptions interact at the receiver (any MAC), so that arrivals go through
    /// the receivers' timelines.
    pub(super) fn interacting(&self) -> bool {
        !matches!(self.sc.channel.mac, Mac::None)
    }

    /// Agent k's packet is due: it goes now (ALOHA, TDMA at its slot, no MAC), or, under
    /// carrier sense, now if the channel is clear, else after a back-off.
    pub(super) fn beacon(&mut self, now: SimTime, k: usize, sink: &mut impl Sink) {
        if self.interacting() {
            // Everything k heard up to now is decided before it sends (or senses).
            self.settle(k, now, sink);
        } else {
            self.link.receivers[k].clock(now);
        }
        if !self.link.receivers[k].alive() {
            // A spent battery: this modem sends nothing more.
            return;
        }
        let Mac::Cw { cw, slot_s } = self.sc.channel.mac else {
            self.send(now, k, sink);
            return self.schedule_send(k, Some(now));
        };
        self.schedule_send(k, Some(now));
        let modem = &self.link.receivers[k];
        if self.link.backoffs[k].is_some() {
            // ns-3's UanMacCw refuses a packet while another waits.
            self.rec.mac_dropped += 1;
        } else if modem.is_clear() {
            self.send(now, k, sink);
        } else {
            let slots = self.streams[k].backoff.random_range(0..cw);
            let left = SimTime::from_secs_f64(slots as f64 * slot_s);
            let at = modem.busy_until() + left;
            self.link.backoffs[k] = Some(Backoff {
                left,
                mark: modem.clear_time(),
            });
            self.sched.schedule(at, Event::Backoff { agent: k as u32 });
        }
    }

    /// A back-off may be over: the clear channel counted since the last look is taken off
    /// what is left; the agent sends once nothing is left on a clear channel, and looks again
    /// at the earliest time the rest could be over otherwise.
    pub(super) fn backoff(&mut self, now: SimTime, k: usize, sink: &mut impl Sink) {
        self.settle(k, now, sink);
        let modem = &self.link.receivers[k];
        let b = self.link.backoffs[k].as_mut().expect("a back-off is waiting");
        let counted = SimTime(modem.clear_time().0 - b.mark.0);
        b.mark = modem.clear_time();
        b.left = b.left.saturating_sub(counted);
        if b.left == SimTime::ZERO && modem.is_clear() {
            self.link.backoffs[k] = None;
            if modem.alive() {
                self.send(now, k, sink);
            }
        } else {
            // The rest counts down no earlier than the channel clears.
            let at = modem.busy_until().max(now) + b.left;
            self.sched.schedule(at, Event::Backoff { agent: k as u32 });
        }
    }

    /// Agent k transmits its packet now.
    fn send(&mut self, now: SimTime, k: usize, sink: &mut impl Sink) {
        let sc = self.sc;
        let ch = &sc.channel;
        let budget = self.link.budget;
        let interacting = self.interacting();
        let modem = &mut self.link.receivers[k];
        let sent_until = modem.transmission_end(now + budget.airtime);
        if interacting && ch.half_duplex {
            modem.transmit(sent_until);
        } else {
            modem.sending(sent_until);
        }
        let cut = (sent_until < now + budget.airtime).then(|| sent_until.saturating_sub(now));
        let sender = &mut self.agents[k];
        let seq = sender.beacons_sent;
        sender.beacons_sent += 1;
        if sc.transmissions_output {
            sink.transmission(&Transmission {
                t_s: now.as_secs_f64(),
                agent: k,
                x_m: sender.state.eta.x,
                y_m: sender.state.eta.y,
                depth_m: self.link.depths[k],
                bits: ch.frame_bits(sc.beacon.bits),
            });
        }
        let packet = Packet {
            from: k as u32,
            seq,
            sent: now,
            est: sender.est,
            vel: sender.vel,
            pending: 0,
            carried: self.carried(k),
            cut,
        };
        let id = self.link.packets.insert(packet) as u32;
        let n = self.agents.len();
        let mut candidates = std::mem::take(&mut self.link.candidates);
        match &self.grid {
            // Without links.csv an agent beyond reach in (x, y) is only a range loss, counted
            // below with those the grid never visits; with it, each such link books its own.
            Some(g) => {
                let within = if sc.links_output {
                    f64::INFINITY
                } else {
                    budget.reach_m + self.grid_drift_m
                };
                g.near(&self.positions[k], within, &mut candidates)
            }
            None => {
                candidates.clear();
                candidates.extend(0..n as u32);
            }
        }
        // Every other agent is one attempt; those the grid never visits are out of reach.
        self.rec.sent += n as u64 - 1;
        let visited = candidates.iter().filter(|&&l| l as usize != k).count();
        self.rec.lost[Cause::Range.index()] += (n - 1 - visited) as u64;
        // Without a MAC every path comes first, in a loop of its own: their square roots and
        // divisions do not wait on one another, nor on the filing of receptions below (a
        // measured gain there; with a MAC, where receptions cost more, it measured slower).
        let up_front = !interacting;
        let mut paths = std::mem::take(&mut self.link.candidate_paths);
        paths.clear();
        if up_front {
            let to = |&l: &u32| (l as usize != k).then(|| self.path(k, l as usize)).flatten();
            paths.extend(candidates.iter().map(to));
        }
        let mut pending = 0;
        for (i, &l) in candidates.iter().enumerate() {
            if l as usize == k {
                continue;
            }
            let link = if sc.links_output {
                self.link.links.row(k as u32, l)
            } else {
                NO_LINK
            };
            let l = l as usize;
            let path = if up_front { paths[i] } else { self.path(k, l) };
            let Some((delay, power)) = path else {
                self.count_loss(link, Cause::Range);
                continue;
            };
            let power = power * self.link.fading.gain(sc.seed, k as u64, l as u64, seq);
            if sc.receptions_output
                && let Some(t) = &self.link.ocean
            {
                let spread = self.spread(t, k, l);
                self.link
                    .spreads
                    .insert(((id as u64) << 32) | l as u64, spread as f32);
            }
            pending += 1;
            let start = now + delay;
            let end = start + cut.unwrap_or(budget.airtime);
            let erased = self.erased(k as u32, l as u32, seq);
            let mut reception = Reception {
                packet: id,
                to: l as u32,
                link,
                arrival: Arrival {
                    key: u32::MAX, // its slab key, once it has one
                    start,
                    end,
                    power,
                    erased,
                },
                outcome: None,
            };
            if interacting {
                let slot = self.link.receptions.vacant_entry();
                let rx = slot.key() as u32;
                reception.arrival.key = rx;
                slot.insert(reception);
                self.link.receivers[l].arrive(start, rx);
                if !sc.network_only {
                    self.sched.schedule(end, Event::RxEnd { rx });
                }
            } else {
                // Ends come almost in sending order: the place is looked for from the back, a
                // few entries deep (as before), and by bisection beyond, where many are in
                // flight (an airtime of many beacon periods) and a scan would be quadratic.
                let key = self.sched.reserve(end);
                let due_q = &self.link.due;
                let near = due_q.iter().rev().take(DUE_SCAN).position(|d| d.key < key);
                let at = match near {
                    Some(i) => due_q.len() - i,
                    None if due_q.len() <= DUE_SCAN => 0,
                    None => due_q.partition_point(|d| d.key < key),
                };
                let due = Due {
                    key,
                    packet: id,
                    to: l as u32,
                    link,
                    outcome: self.alone(&reception),
                };
                self.link.due.insert(at, due);
            }
        }
        self.link.candidates = candidates;
        self.link.candidate_paths = paths;
        if pending == 0 {
            self.link.packets.remove(id as usize);
        } else {
            self.link.packets[id as usize].pending = pending;
        }
    }

    /// Schedules agent k's next send after the one at `last` (`None`: its first), as the
    /// traffic pattern has it, when the MAC lets it go.
    pub(super) fn schedule_send(&mut self, k: usize, last: Option<SimTime>) {
        let sc = self.sc;
        let rng = &mut self.streams[k].beacon;
        let due = match (&sc.traffic, last) {
            (Traffic::Beacons, None) => SimTime::from_secs_f64(rng.random_range(0.0..sc.beacon.period_s)),
            (Traffic::Beacons, Some(now)) => {
                let jitter = if sc.beacon.jitter_s > 0.0 {
                    rng.random_range(-sc.beacon.jitter_s..sc.beacon.jitter_s)
                } else {
                    0.0
                };
                now + SimTime::from_secs_f64(sc.beacon.period_s + jitter)
            }
            (Traffic::Poisson { rate_hz }, last) => {
                let gap: f64 = rng.sample(rand_distr::Exp::new(*rate_hz).expect("a positive rate"));
                last.unwrap_or(SimTime::ZERO) + SimTime::from_secs_f64(gap)
            }
            (Traffic::File { sends, .. }, _) => {
                let made = &mut self.link.sends_made[k];
                let Some(&t) = sends[k].get(*made) else {
                    return;
                };
                *made += 1;
                t
            }
        };
        self.sched.schedule(
            sc.channel.transmit_time(k, due),
            Event::Beacon { agent: k as u32 },
        );
    }

    /// Resolves receiver `to`'s arrivals up to `now`. Receptions an agent acts on wait for
    /// their `RxEnd`; in network-only runs they are completed here.
    pub(super) fn settle(&mut self, to: usize, now: SimTime, sink: &mut impl Sink) {
        let b = self.link.budget;
        let mut ended = std::mem::take(&mut self.link.ended);
        let receptions = &self.link.receptions;
        let arrival = |key: u32| receptions[key as usize].arrival;
        self.link.receivers[to].advance(now, b.noise, &b.decoder, arrival, &mut ended);
        for (rx, end) in ended.drain(..) {
            let outcome = self.outcome(rx as usize, end);
            if self.sc.network_only {
                let r = self.link.receptions.remove(rx as usize);
                self.complete(r.ended(), outcome, sink);
            } else {
                self.link.receptions[rx as usize].outcome = Some(outcome);
            }
        }
        self.link.ended = ended;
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
    fn prefetch_due(&self) {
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
    fn act_on(&mut self, now: SimTime, r: Ended, outcome: Result<(), Cause>, sink: &mut impl Sink) {
        if let Some(to) = self.complete(r, outcome, sink)
            && !self.sc.network_only
        {
            self.control(now, to);
        }
    }

    /// Books a reception's outcome and frees its packet's share; on delivery the receiver
    /// stores the data, and its index is returned.
    fn complete(&mut self, r: Ended, outcome: Result<(), Cause>, sink: &mut impl Sink) -> Option<usize> {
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

    /// What a receiver's verdict means for the count (BER receivers draw here).
    fn outcome(&self, rx: usize, end: End) -> Result<(), Cause> {
        let r = &self.link.receptions[rx];
        if self.link.packets[r.packet as usize].cut.is_some() {
            return Err(Cause::Depleted);
        }
        match end {
            End::Received => Ok(()),
            End::Lost(cause) => Err(cause),
            End::Draw { min_sinr, snr } => self.per_draw(&self.link.receptions[rx], min_sinr, snr),
        }
    }

    /// Without a MAC receptions never interact: erasure, then the noise-only power budget.
    fn alone(&self, reception: &Reception) -> Result<(), Cause> {
        let r = &reception.arrival;
        if self.link.packets[reception.packet as usize].cut.is_some() {
            return Err(Cause::Depleted);
        }
        if r.erased {
            return Err(Cause::Channel);
        }
        match &self.sc.channel.loss {
            Loss::Erasure(_) => Ok(()),
            Loss::Snr(s) => {
                let snr = r.power / self.link.budget.noise;
                match s.receiver {
                    RxModel::Threshold { decoding_db, .. } => {
                        if crate::acoustic::propagation::to_db(snr) >= decoding_db {
                            Ok(())
                        } else {
                            Err(Cause::Channel)
                        }
                    }
                    RxModel::Ber { .. } => self.per_draw(reception, snr, snr),
                    RxModel::Umodem { acquisition_db } => {
                        if crate::acoustic::propagation::to_db(snr) >= acquisition_db {
                            self.per_draw(reception, snr, snr)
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
    fn erased(&mut self, from: u32, to: u32, seq: u64) -> bool {
        let Loss::Erasure(e) = self.sc.channel.loss else {
            return false;
        };
        let seed = self.sc.seed;
        let mut stateless = false;
        let bad = match e {
            Erasure::None => return false,
            Erasure::Bernoulli { .. } => &mut stateless,
            Erasure::GilbertElliott { .. } => self.link.erasure_state.entry((from, to)).or_default(),
        };
        e.erased(seed, from as u64, to as u64, seq, bad)
    }

    /// BER receiver: success against PER at the lowest SINR; a failure that the noise-only
    /// SNR would have survived with the same draw is blamed on the interference.
    fn per_draw(&self, r: &Reception, min_sinr: f64, snr: f64) -> Result<(), Cause> {
        let p = &self.link.packets[r.packet as usize];
        let bits = self.sc.beacon.bits;
        let u = uniform(self.sc.seed, DRAW_PER, p.from as u64, r.to as u64, p.seq);
        let ch = &self.sc.channel;
        if u >= ch.per(min_sinr, bits) {
            Ok(())
        } else if u >= ch.per(snr, bits) {
            Err(Cause::Collision)
        } else {
            Err(Cause::Channel)
        }
    }

    /// Receptions still in flight at the end: neither delivered nor lost, so left out of the
    /// links' `sent` (as `summary.csv` leaves them out of `packets_sent`) and counted in
    /// their own column. Returns how many there are.
    pub(super) fn in_flight(&mut self) -> u64 {
        let waiting = self.link.receptions.iter().map(|(_, r)| r.link);
        for link in waiting.chain(self.link.due.iter().map(|d| d.link)) {
            if link != NO_LINK {
                self.link.links.rows[link as usize].in_flight += 1;
            }
        }
        (self.link.receptions.len() + self.link.due.len()) as u64
    }

    /// Counts every modem's energy up to now, sends each agent's to the sink, and returns
    /// their sum, J.
    pub(super) fn report_energy(&mut self, sink: &mut impl Sink) -> f64 {
        let now = self.sched.now();
        let mut total = 0.0;
        for (agent, modem) in self.link.receivers.iter_mut().enumerate() {
            modem.clock(now);
            let m = &modem.meter;
            let secs = |s| m.time(s).as_secs_f64();
            let e = AgentEnergy {
                agent,
                energy_j: m.energy_j(),
                tx_s: secs(State::Tx),
                rx_s: secs(State::Rx),
                idle_s: secs(State::Idle),
                sleep_s: secs(State::Sleep),
                depleted_s: m.depleted().map_or(f64::NAN, SimTime::as_secs_f64),
            };
            total += e.energy_j;
            sink.energy(&e);
        }
        total
    }

    /// Sends every link's counters to the sink, in (from, to) order.
    pub(super) fn report_links(&mut self, sink: &mut impl Sink) {
        if !self.sc.links_output {
            return;
        }
        let links = &mut self.link.links;
        links.flush();
        links.latencies.sort_unstable();
        // Each row's latencies are one sorted run of `latencies`.
        let mut runs = vec![(0usize, 0usize); links.rows.len()];
        let mut i = 0;
        while i < links.latencies.len() {
            let row = (links.latencies[i] >> 32) as usize;
            let j = i + links.latencies[i..].partition_point(|&x| (x >> 32) as usize == row);
            runs[row] = (i, j);
            i = j;
        }
        let sent = |c: &LinkCounters| c.delivered + c.lost.iter().sum::<u32>();
        let mut order: Vec<usize> = match links.dense {
            Some(n) => (0..n).flat_map(|f| (0..n).map(move |t| t * n + f)).collect(),
            None => (0..links.rows.len()).collect(),
        };
        if links.dense.is_none() {
            order.sort_unstable_by_key(|&r| (links.rows[r].from, links.rows[r].to));
        }
        // Rows of links that saw no attempt (direct table) are not reported.
        order.retain(|&r| sent(&links.rows[r]) + links.rows[r].in_flight > 0);
        for r in order {
            let c = &links.rows[r];
            let (a, b) = runs[r];
            let lat = &links.latencies[a..b];
            sink.link(&LinkRow {
                from: c.from as usize,
                to: c.to as usize,
                sent: sent(c) as u64,
                delivered: c.delivered as u64,
                lost: c.lost.map(u64::from),
                in_flight: c.in_flight as u64,
                latency_p50_s: nearest_rank(lat, 0.5),
                latency_p99_s: nearest_rank(lat, 0.99),
            });
        }
    }
}

/// Nearest-rank quantile of one link's sorted tagged latencies (low 32 bits: µs), in
/// seconds (NaN when empty).
fn nearest_rank(sorted: &[u64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    (sorted[rank - 1] & 0xffff_ffff) as f64 / 1e6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_waiting_reception_is_half_a_key_beside_a_reception() {
        // What `Due` is for: the bytes every insert into `due` moves.
        assert_eq!(std::mem::size_of::<Due>(), 32);
        assert_eq!(std::mem::size_of::<(u128, Reception)>(), 64);
        let d = Due {
            key: (9u128 << 64) | 42,
            packet: 3,
            to: 7,
            link: NO_LINK,
            outcome: Err(Cause::Channel),
        };
        let e = d.ended(SimTime(4));
        assert_eq!((e.packet, e.to, e.link), (3, 7, NO_LINK));
        assert_eq!((e.start, e.end), (SimTime(5), SimTime(9)));
    }

    #[test]
    fn both_link_tables_book_the_same_outcomes() {
        // 5 agents: the direct table (row to·n + from) and the hashed one (rows on first use).
        let mut dense = Links::new(5, true);
        let mut sparse = Links {
            dense: None,
            ..Links::default()
        };
        assert_eq!(dense.rows.len(), 25);
        for t in [&mut dense, &mut sparse] {
            let a = t.row(1, 3);
            let b = t.row(4, 0);
            assert_eq!(t.row(1, 3), a, "one row per link");
            t.count(a, None);
            t.count(a, Some(Cause::Collision));
            t.count(b, Some(Cause::Range));
            t.flush();
            assert!(t.outcomes.is_empty());
            let (ra, rb) = (t.rows[a as usize], t.rows[b as usize]);
            assert_eq!((ra.from, ra.to, ra.delivered), (1, 3, 1));
            assert_eq!(ra.lost[Cause::Collision.index()], 1);
            assert_eq!((rb.from, rb.to, rb.lost[Cause::Range.index()]), (4, 0, 1));
        }
        assert_eq!(dense.row(1, 3), 3 * 5 + 1);
        assert_eq!(sparse.rows.len(), 2);
        // Without links.csv nothing is kept per link.
        assert!(Links::new(5, false).rows.is_empty());
    }

    #[test]
    fn a_links_latency_quantiles_are_nearest_rank() {
        // Row 7's latencies 1, 2, 3, 4 ms: p50 is the 2nd, p99 the 4th (rank ⌈q·n⌉).
        let tagged: Vec<u64> = [1000u64, 2000, 3000, 4000]
            .iter()
            .map(|us| (7 << 32) | us)
            .collect();
        assert_eq!(nearest_rank(&tagged, 0.5), 0.002);
        assert_eq!(nearest_rank(&tagged, 0.99), 0.004);
        assert!(nearest_rank(&[], 0.5).is_nan());
    }

    #[test]
    fn fixed_nodes_keep_each_pairs_path_once_computed() {
        let sc = crate::scenario::bundled("bench-uan-50.toml", &[]);
        let mut w = World::new(&sc);
        let n = sc.agents.len();
        assert_eq!(w.link.paths.len(), n * n, "network-only and small: a cache");
        assert_eq!(w.link.paths[n + 2].0, UNKNOWN_PATH);
        let first = w.path(1, 2);
        let (delay, power) = first.expect("bench-uan's nodes are within reach");
        // Delay = distance / c at the run's sound speed, power from the budget.
        let d = w.distance(1, 2);
        assert_eq!(
            delay,
            sc.channel.propagation(d, w.link.depths[1], w.link.depths[2])
        );
        assert_eq!(power, w.link.budget.rx_power(d));
        assert_eq!(w.link.paths[n + 2], (delay, power));
        assert_eq!(w.path(1, 2), first);
    }
}
