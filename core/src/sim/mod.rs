//! The simulation: a [`World`] of agents driven by the discrete-event core (ARCHITECTURE.md §1–2).
//!
//! One event's path: a `Beacon` packs the sender's estimate and velocity into a packet in the
//! slab and hands, to every agent within reach, an arrival that starts after distance / c and
//! ends one airtime later; its `RxEnd` event comes at the end (`link.rs`: loss, half-duplex,
//! collisions, each receiver resolving its own arrivals in time order). At a successful
//! `RxEnd` the receiver measures the relative position, stores the data, and runs its
//! controller (Eq. 27), whose force is then held. `PhysicsTick` integrates every vehicle
//! (RK4) and every estimate (Eq. 16) with that held force; it schedules `Sample` (records to
//! the sink) and, at the end, `End`.
//!
//! Owns the run loop and agent state. It does no I/O: records go to a [`Sink`].

mod feature;
mod features;
mod graph;
mod link;
mod paper;
mod payload;
mod perception;
mod planning;
mod recorder;
mod separation;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use nalgebra::Vector2;
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::acoustic::grid::Grid;
use crate::control::{self, V2};
use crate::engine::{Scheduler, SimTime, prefetch};
use crate::metrics::{AgentSample, RunStatus, Sink, Summary, TopologySample, quadratic_cost};
use crate::scenario::{ControlInput, Scenario};
use crate::seed::stream;
use crate::vehicle::{Actuation, Heading, State};

use payload::Payload;
use perception::{Heard, Perception};
use recorder::Recorder;

/// Event payloads: plain data, ids into the world's tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Event {
    /// Integrate every vehicle and estimate over the last `physics_dt`.
    PhysicsTick,
    /// Agent transmits its beacon.
    Beacon {
        agent: u32,
    },
    /// A contention window's back-off may be over (`mac = "cw"`): the agent sends if it is.
    Backoff {
        agent: u32,
    },
    /// Network-only runs with a MAC: every receiver resolves its arrivals up to now (they
    /// have no event per reception; this bounds what is held in flight).
    Settle,
    /// The last bit of reception `rx` reaches its receiver: delivery, or a loss.
    RxEnd {
        rx: u32,
    },
    /// Optional periodic controller update.
    ControlTick {
        agent: u32,
    },
    /// DPC's round 0: every agent plans alone (ARCHITECTURE.md §7).
    PlanRound,
    /// Agent's turn in a DPC round: it replans against the plans it has received.
    PlanTurn {
        agent: u32,
    },
    /// A finite-time consensus round (Lemma 5): every follower takes one step.
    ConsensusRound,
    /// Record the state to the sink.
    Sample,
    End,
}

struct Agent {
    state: State,
    /// sin ψ and cos ψ of `state`, and its inertial velocity R(ψ)[u, v]ᵀ, kept beside it so
    /// that they are computed once per physics step, not at every use.
    heading: Heading,
    vel: V2,
    est: V2,
    act: Actuation,
    /// Sorted by `from`; bounded by the neighbourhood, not by N.
    heard: Vec<Heard>,
    beacons_sent: u64,
}

/// Each agent's random streams, apart from the hot agent state (a ChaCha8 generator is a
/// few hundred bytes; keeping them out of `Agent` keeps the per-event working set small).
struct Streams {
    beacon: ChaCha8Rng,
    noise: ChaCha8Rng,
    /// The contention window's draws (`mac = "cw"`).
    backoff: ChaCha8Rng,
}

/// The result of a run.
pub struct Outcome {
    pub summary: Summary,
}

pub struct World<'a> {
    sc: &'a Scenario,
    sched: Scheduler<Event>,
    agents: Vec<Agent>,
    streams: Vec<Streams>,
    perception: Perception,
    /// Range culling, when the channel's reach is finite and the swarm is large.
    grid: Option<Grid>,
    /// Whether the grid is refiled lazily (else after every step), and how far any agent
    /// has moved since it was filed, at most `REFILE_MARGIN` of the reach.
    grid_lazy: bool,
    grid_drift_m: f64,
    dt: SimTime,
    end: SimTime,
    next_sample: SimTime,
    /// Packets, receptions and receivers: the acoustic network inside the run.
    link: link::LinkLayer,
    /// What the run measures as it goes.
    rec: Recorder,
    /// Every agent's position as of the last physics step (or the start), side by side:
    /// what a beacon's ranges, a delivery's measurement and the separation check read.
    positions: Vec<V2>,
    /// The separation check on a thread of its own, in swarms with a culling grid.
    beside: Option<separation::Beside>,
    /// Scratch: every agent's Eq. 16 correction in a physics step.
    corrections: Vec<V2>,
    /// Observer, finite-time consensus, planning: whichever the scenario asks for.
    features: Vec<Box<dyn feature::Feature>>,
    failure: Option<(RunStatus, String)>,
}

/// A run's window to another thread (see [`World::run_until_stopped`]).
#[derive(Debug, Default)]
pub struct Watch {
    /// Set to stop the run at its next look.
    pub stop: AtomicBool,
    /// Set with `stop` when a signal stopped the run (not its time limit).
    pub interrupted: AtomicBool,
    /// Simulated time reached, ns, and events run, at the last look.
    pub sim_time_ns: AtomicU64,
    pub events: AtomicU64,
}

impl Watch {
    /// A watch whose stop flag is already set (the run ends at its first look).
    pub fn stopped() -> Watch {
        let w = Watch::default();
        w.stop.store(true, Ordering::Relaxed);
        w
    }
}

/// How often network-only runs settle every receiver: once a simulated second keeps what is
/// held in flight to about a second of arrivals beyond the propagation delays.
const SETTLE_PERIOD: SimTime = SimTime(SimTime::NANOS_PER_SEC);

/// Vehicles stepped side by side in a physics step (`Model::step_lanes`).
const STEP_LANES: usize = 4;

/// Neighbours an agent's record has room for at the start: a lattice neighbourhood.
const HEARD_CAPACITY: usize = 8;

/// How far, as a fraction of the reach, agents may move before the culling grid is refiled
/// (when only beacons read it): a beacon then asks for everyone within reach plus the
/// drift of the filed positions, and the exact distance decides as before. The cells are
/// that much wider, and a hair more, so that rounding never puts a drifted neighbour two
/// cells away.
const REFILE_MARGIN: f64 = 0.125;

/// Swarms at least this large use the culling grid when the channel's reach is finite.
const GRID_MIN_AGENTS: usize = 32;

impl<'a> World<'a> {
    pub fn new(sc: &'a Scenario) -> World<'a> {
        let n = sc.agents.len();
        let agents = sc
            .agents
            .iter()
            .enumerate()
            .map(|(k, spec)| {
                let start = Vector2::from(spec.start);
                let mut init = stream(sc.seed, "initial-fix", k as u64);
                let fix_error = if k == 0 && sc.leader.is_virtual {
                    V2::zeros()
                } else {
                    gaussian2(&mut init, sc.estimator.initial_error_m)
                };
                let state = State::at(start, spec.heading_rad);
                let heading = Heading::of(spec.heading_rad);
                Agent {
                    state,
                    heading,
                    vel: state.velocity_at(heading),
                    est: start + fix_error,
                    act: Actuation::default(),
                    // Allocated here, in agent order, so that the records of agents near in
                    // order lie near in memory (first deliveries come in no order).
                    heard: Vec::with_capacity(HEARD_CAPACITY.min(n.saturating_sub(1))),
                    beacons_sent: 0,
                }
            })
            .collect();
        let mut budget = sc.channel.budget(sc.beacon.bits);
        // Rays through the ocean: its table, and the reach it gives.
        let ocean = match (&sc.ocean, &sc.channel.loss) {
            (Some(o), crate::acoustic::Loss::Snr(snr)) => {
                let deepest = sc.agents.iter().map(|a| a.depth_m).fold(0.0, f64::max);
                let (table, reach) =
                    crate::acoustic::ocean::table::for_channel(o, snr, sc.channel.range_m, deepest);
                budget.reach_m = reach;
                Some(table)
            }
            _ => None,
        };
        let reach = budget.reach_m;
        let culled = sc.channel.culling && reach.is_finite() && n >= GRID_MIN_AGENTS;
        // The check beside needs a grid of its own; without one it is cheap in place.
        let beside = (culled && !sc.network_only)
            .then(|| {
                separation::Beside::start(
                    sc.metrics.collision_distance_m,
                    sc.controller.avoidance.safe_m,
                    reach,
                    n,
                    sc.leader.is_virtual as usize,
                )
            })
            .flatten();
        // Refiled lazily when only beacons read it (links.csv books every agent a beacon's
        // cells hold, and a separation check in place reads the cells).
        let lazy = beside.is_some() && !sc.links_output;
        let grid = culled.then(|| {
            Grid::new(if lazy {
                reach * (1.0 + REFILE_MARGIN + 1e-6)
            } else {
                reach
            })
        });
        let streams = (0..n as u64)
            .map(|k| Streams {
                beacon: stream(sc.seed, "beacon", k),
                noise: stream(sc.seed, "measurement-noise", k),
                backoff: stream(sc.seed, "backoff", k),
            })
            .collect();
        let mut w = World {
            sc,
            streams,
            sched: Scheduler::with_capacity(4 * n + 16),
            agents,
            perception: Perception::new(sc),
            grid,
            grid_lazy: lazy,
            grid_drift_m: 0.0,
            dt: SimTime::from_secs_f64(sc.physics_dt_s),
            end: SimTime::from_secs_f64(sc.duration_s),
            next_sample: SimTime::ZERO,
            link: link::LinkLayer::new(sc, budget, ocean),
            rec: Recorder::new(sc),
            positions: Vec::new(),
            beside,
            corrections: Vec::new(),
            features: features::features(sc),
            failure: None,
        };
        w.schedule_start();
        w
    }

    fn schedule_start(&mut self) {
        let sc = self.sc;
        if sc.leader.is_virtual {
            self.place_virtual_leader(SimTime::ZERO);
        }
        self.refresh_positions();
        self.sched.schedule(SimTime::ZERO, Event::Sample);
        for k in 0..self.agents.len() {
            self.schedule_send(k, None);
        }
        if sc.network_only {
            if self.interacting() {
                self.sched.schedule(SETTLE_PERIOD, Event::Settle);
            }
            return; // nodes hold position: no physics, no control
        }
        self.sched.schedule(self.dt, Event::PhysicsTick);
        for f in &self.features {
            f.start(sc, &mut self.sched);
        }
        if !sc.leader.is_virtual {
            self.sched
                .schedule(SimTime::ZERO, Event::ControlTick { agent: 0 });
        }
        if sc.controller.period_s > 0.0 {
            for k in 1..self.agents.len() {
                self.sched
                    .schedule(SimTime::ZERO, Event::ControlTick { agent: k as u32 });
            }
        }
    }

    fn refresh_positions(&mut self) {
        self.positions.clear();
        self.positions
            .extend(self.agents.iter().map(|a| a.state.position()));
        let Some(g) = &mut self.grid else {
            return;
        };
        if self.grid_lazy {
            let drift = g.drift(&self.positions);
            if drift <= REFILE_MARGIN * self.link.budget.reach_m {
                self.grid_drift_m = drift;
                return;
            }
            self.grid_drift_m = 0.0;
        }
        g.rebuild(self.positions.iter().copied());
    }

    /// Runs to the end (or to the first numerical failure) and returns the summary.
    pub fn run<S: Sink>(self, sink: &mut S) -> Outcome {
        self.run_until_stopped(sink, None)
    }

    /// Like [`World::run`], watched from another thread: the run gives up (as timed out)
    /// once `watch.stop` is set, or (as failed) once the sink can no longer write, and it
    /// reports how far it has got; all every 4096 events. Sweeps use it for per-run time
    /// limits, the command line and the Python package for progress.
    pub fn run_until_stopped<S: Sink>(mut self, sink: &mut S, watch: Option<&Watch>) -> Outcome {
        // Looked at whenever the count of events passes a multiple of 4,096 (receptions
        // completed outside the queue count too, so it may jump past one).
        const LOOK_EVERY: u64 = 4096;
        let mut next_look = LOOK_EVERY;
        while let Some((now, event)) = self.sched.pop() {
            if let Some(&Event::Beacon { agent }) = self.sched.peek() {
                // The next beacon's sender is cold in a large swarm; this event's work hides the fetch.
                prefetch(&self.agents[agent as usize]);
                prefetch(&self.streams[agent as usize].beacon);
            }
            self.complete_due(self.sched.last_key(), sink);
            if self.sched.processed() >= next_look {
                next_look = (self.sched.processed() / LOOK_EVERY + 1) * LOOK_EVERY;
                if let Some(w) = watch {
                    w.sim_time_ns.store(now.0, Ordering::Relaxed);
                    w.events.store(self.sched.processed(), Ordering::Relaxed);
                }
                if let Some(w) = watch.filter(|w| w.stop.load(Ordering::Relaxed)) {
                    let why = if w.interrupted.load(Ordering::Relaxed) {
                        "interrupted"
                    } else {
                        "time limit exceeded"
                    };
                    self.failure = Some((
                        RunStatus::TimedOut,
                        format!("stopped at t = {} s: {why}", now.as_secs_f64()),
                    ));
                    break;
                }
                if sink.failed() {
                    self.failure = Some((
                        RunStatus::OutputFailed,
                        format!(
                            "stopped at t = {} s: an output file could not be written",
                            now.as_secs_f64()
                        ),
                    ));
                    break;
                }
            }
            match event {
                Event::PhysicsTick => self.physics_tick(now),
                Event::Beacon { agent } => self.beacon(now, agent as usize, sink),
                Event::Backoff { agent } => self.backoff(now, agent as usize, sink),
                Event::RxEnd { rx } => self.rx_end(now, rx as usize, sink),
                Event::Settle => {
                    self.settle_all(now, sink);
                    let next = now + SETTLE_PERIOD;
                    if next < self.end {
                        self.sched.schedule(next, Event::Settle);
                    }
                }
                Event::ControlTick { agent } => {
                    let k = agent as usize;
                    self.control(now, k);
                    let period = if k == 0 {
                        self.sc.leader.control_period_s
                    } else {
                        self.sc.controller.period_s
                    };
                    self.sched.schedule_in(SimTime::from_secs_f64(period), event);
                }
                Event::Sample => self.sample(now, sink),
                Event::PlanRound | Event::PlanTurn { .. } | Event::ConsensusRound => {
                    self.feature_event(now, Some(event), sink)
                }
                Event::End => {
                    self.settle_all(now, sink);
                    break;
                }
            }
            if self.failure.is_some() {
                break;
            }
        }
        self.finish(sink)
    }

    /// Eq. 14 over the last physics step: e_k = η_kd − η̂_k, T_k the held actuation.
    fn accumulate_cost(&mut self, now: SimTime) {
        let sc = self.sc;
        let dt = sc.physics_dt_s;
        let (q, f) = (sc.metrics.cost_q, sc.metrics.cost_f);
        let r0 = sc.leader.reference.at(now.as_secs_f64()).pos;
        let first = if sc.leader.is_virtual { 1 } else { 0 };
        for k in first..self.agents.len() {
            let a = &self.agents[k];
            let e = r0 + sc.offset(k) - a.est;
            let t = a.act.input;
            self.rec.control_cost += quadratic_cost([e.x, e.y], [t.x, t.y], q, f) * dt;
            self.rec.control_effort += t.norm_squared() * dt;
        }
    }

    /// Lets the features handle `event` (their own), or take their turn after a physics step
    /// (`None`); then runs the controllers they ask for.
    fn feature_event(&mut self, now: SimTime, event: Option<Event>, sink: &mut impl Sink) {
        let mut features = std::mem::take(&mut self.features);
        let mut cx = feature::Cx {
            sc: self.sc,
            now,
            agents: &self.agents,
            sched: &mut self.sched,
            sink,
            recontrol: Vec::new(),
        };
        for f in &mut features {
            match event {
                Some(e) if f.handle(e, &mut cx) => break,
                Some(_) => {}
                None => f.after_step(&mut cx),
            }
        }
        let recontrol = cx.recontrol;
        self.features = features;
        for k in recontrol {
            self.control(now, k);
        }
    }

    /// Packet `pid` from `l` reached `k` intact at `now`: measure and store (the caller runs
    /// k's controller).
    fn store(&mut self, now: SimTime, k: usize, pid: usize) {
        let p = &self.link.packets[pid];
        let l = p.from as usize;
        let noise = self.sc.estimator.noise_m;
        let true_rel = self.positions[l] - self.positions[k];
        // Through the ocean a modem ranges by the first arrival's travel time at the nominal
        // sound speed, so refraction and bounces bias the measured distance.
        let true_rel = if self.link.ocean.is_some() {
            let (zk, zl) = (self.link.depths[k], self.link.depths[l]);
            let travel = (now.0 - self.link.budget.airtime.0).saturating_sub(p.sent.0);
            let range = self.sc.channel.sound_speed(zk, zl) * SimTime(travel).as_secs_f64();
            let horizontal = (range * range - (zk - zl).powi(2)).max(0.0).sqrt();
            let h = true_rel.norm();
            if h > 0.0 {
                true_rel * (horizontal / h)
            } else {
                true_rel
            }
        } else {
            true_rel
        };
        let rel = true_rel + gaussian2(&mut self.streams[k].noise, noise);
        let agent = &mut self.agents[k];
        let heard = Heard {
            from: l,
            sent: p.sent,
            arrived: now,
            est: p.est,
            vel: p.vel,
            rel,
            used: false,
            carried: p.carried.clone(),
        };
        match agent.heard.binary_search_by_key(&l, |h| h.from) {
            Ok(i) => {
                let used = agent.heard[i].used;
                agent.heard[i] = Heard { used, ..heard };
            }
            Err(i) => agent.heard.insert(i, heard),
        }
    }

    /// Fills the perception's views with k's fresh neighbour data (ARCHITECTURE.md §4).
    fn build_views(&mut self, now: SimTime, k: usize) {
        let listens = k != 0 && self.features.iter().all(|f| f.listens(k));
        let a = &mut self.agents[k];
        self.perception
            .build(self.sc, k, &mut a.heard, now, a.vel, listens);
        for f in &self.features {
            f.narrow(k, now, &self.agents[k].heard, &mut self.perception);
        }
    }

    /// Eq. 16's correction for follower k. A memoryless policy decides a_kl from freshness
    /// and the design alone, so its hot path sums the time-aligned terms in place; policies
    /// with memory or ranking go through the full view.
    fn estimator_correction(&mut self, now: SimTime, k: usize) -> V2 {
        let sc = self.sc;
        if self.perception.memoryless() && !self.features.iter().any(|f| f.shapes_views()) {
            let a = &self.agents[k];
            self.perception
                .correction_in_place(sc, k, &a.heard, a.est, a.vel, now)
        } else {
            self.build_views(now, k);
            control::estimator_correction(sc.estimator.gain, self.agents[k].est, &self.perception.views)
        }
    }

    /// Controller update for agent k; the resulting force is held until the next update.
    fn control(&mut self, now: SimTime, k: usize) {
        let sc = self.sc;
        if k == 0 && sc.leader.is_virtual {
            return;
        }
        let ctl = &sc.controller;
        if k != 0 && self.features.is_empty() && self.perception.memoryless() {
            // A plain follower under a memoryless policy: Eq. 27 from its records as it reads
            // them, without storing the views.
            let agent = &self.agents[k];
            let mut f = control::Follower::new(
                &ctl.gains,
                &ctl.avoidance,
                ctl.avoidance_input,
                agent.est,
                agent.vel,
                sc.offset(k),
            );
            self.perception
                .hear_all(sc, k, &agent.heard, now, agent.vel, &mut f);
            return self.actuate(k, f.command());
        }
        for f in &mut self.features {
            f.before_control(k, now);
        }
        self.build_views(now, k);
        let agent = &self.agents[k];
        let vel = agent.vel;
        // A reference to track, for the leader and for followers a feature steers; otherwise
        // the consensus law of Eq. 27.
        let reference = self
            .features
            .iter()
            .find_map(|f| f.reference(sc, k, now))
            .or_else(|| (k == 0).then(|| sc.leader.reference.at(now.as_secs_f64())));
        let cmd = match reference {
            // Avoidance stays on as the safety layer.
            Some(r) => control::track(
                &sc.leader.gains,
                &ctl.gains,
                &ctl.avoidance,
                ctl.avoidance_input,
                &r,
                agent.est,
                vel,
                &self.perception.views,
            ),
            None => control::follower_accel(
                &ctl.gains,
                &ctl.avoidance,
                ctl.avoidance_input,
                agent.est,
                vel,
                sc.offset(k),
                &self.perception.views,
            ),
        };
        self.actuate(k, cmd);
    }

    /// Holds the force for k's command; the safety layer counts a clamped pair.
    fn actuate(&mut self, k: usize, cmd: control::Command) {
        let (sc, agent) = (self.sc, &self.agents[k]);
        let ctl = &sc.controller;
        self.rec.safety_violations += cmd.safety_violation as u64;
        let act = match ctl.input {
            ControlInput::Acceleration => sc.vehicle.actuation_at(&agent.state, agent.heading, &cmd.accel),
            ControlInput::Force => sc
                .vehicle
                .actuation_for_force(&agent.state, agent.heading, &cmd.accel),
        };
        self.agents[k].act = act;
    }

    fn physics_tick(&mut self, now: SimTime) {
        let sc = self.sc;
        let dt = sc.physics_dt_s;
        let leader_vel = self.agents[0].vel;
        let first = if sc.leader.is_virtual {
            self.place_virtual_leader(now);
            1
        } else {
            0
        };
        // Eq. 16's corrections first: each reads only its own agent's data.
        let mut corrections = std::mem::take(&mut self.corrections);
        corrections.clear();
        corrections.extend((first..self.agents.len()).map(|k| {
            if k == 0 {
                V2::zeros() // the leader anchors the estimates: dead reckoning only
            } else {
                self.estimator_correction(now, k)
            }
        }));
        // Then the vehicles, STEP_LANES side by side; each step is committed in agent order,
        // so a diverging run stops at the same agent as when they are stepped one by one.
        let n = self.agents.len();
        let mut k = first;
        while k < n && self.failure.is_none() {
            let c = &corrections[k - first..];
            if n - k >= STEP_LANES {
                self.step_agents::<STEP_LANES>(now, k, c);
                k += STEP_LANES;
            } else {
                self.step_agents::<1>(now, k, c);
                k += 1;
            }
        }
        self.corrections = corrections;
        if self.failure.is_some() {
            return;
        }
        let accel = (self.agents[0].vel - leader_vel).norm() / dt;
        self.rec.leader_accel_max = self.rec.leader_accel_max.max(accel);
        self.accumulate_cost(now);
        self.feature_event(now, None, &mut crate::metrics::NullSink); // a step records nothing
        self.refresh_positions();
        self.check_separation();
        if now >= self.next_sample {
            self.sched.schedule(now, Event::Sample);
        }
        if now >= self.end {
            self.sched.schedule(now, Event::End);
        } else {
            self.sched.schedule(now + self.dt, Event::PhysicsTick);
        }
    }

    /// Steps agents `k..k + L` side by side and integrates their estimates (Eq. 16, the
    /// dead-reckoning part by the trapezoid rule), committing them in agent order up to the
    /// first non-finite one, which records the failure.
    fn step_agents<const L: usize>(&mut self, now: SimTime, k: usize, corrections: &[V2]) {
        let sc = self.sc;
        let dt = sc.physics_dt_s;
        let mut stepped: [State; L] = std::array::from_fn(|i| self.agents[k + i].state);
        let vel = std::array::from_fn(|i| self.agents[k + i].vel);
        let act = std::array::from_fn(|i| self.agents[k + i].act);
        sc.vehicle.step_lanes(&mut stepped, vel, act, dt);
        let heading: [Heading; L] = std::array::from_fn(|i| Heading::of(stepped[i].eta.z));
        for i in 0..L {
            let a = &mut self.agents[k + i];
            let v_before = a.vel;
            a.state = stepped[i];
            a.heading = heading[i];
            a.vel = a.state.velocity_at(a.heading);
            a.est += (v_before + a.vel) * (dt / 2.0) + corrections[i] * dt;
            if !a.state.is_finite() || !a.est.iter().all(|x| x.is_finite()) {
                self.failure = Some((
                    RunStatus::Diverged,
                    format!(
                        "agent {} ({}) diverged: non-finite state at t = {} s",
                        k + i,
                        sc.agents[k + i].name,
                        now.as_secs_f64()
                    ),
                ));
                return;
            }
        }
    }

    fn place_virtual_leader(&mut self, now: SimTime) {
        let r = self.sc.leader.reference.at(now.as_secs_f64());
        let a = &mut self.agents[0];
        a.state = State::at(r.pos, 0.0);
        a.state.nu.x = r.vel.x;
        a.state.nu.y = r.vel.y;
        a.heading = Heading::of(a.state.eta.z);
        a.vel = a.state.velocity_at(a.heading);
        a.est = r.pos;
    }

    /// Separations after a physics step (the virtual leader takes no part).
    fn check_separation(&mut self) {
        match &mut self.beside {
            Some(b) => b.check(&self.positions),
            None => {
                let first = self.sc.leader.is_virtual as usize;
                self.rec
                    .separation
                    .check(self.grid.as_ref(), &self.positions, first);
            }
        }
    }

    fn sample(&mut self, now: SimTime, sink: &mut impl Sink) {
        let sc = self.sc;
        self.settle_all(now, sink); // what has arrived by now counts for AoI and the graph
        let t = now.as_secs_f64();
        let period = SimTime::from_secs_f64(sc.sample_period_s);
        self.next_sample = now + period;
        if sc.network_only {
            // Without physics ticks, samples drive themselves.
            let next = now + period;
            self.sched.schedule(
                next.min(self.end),
                if next < self.end {
                    Event::Sample
                } else {
                    Event::End
                },
            );
        }
        let r0 = sc.leader.reference.at(t).pos;
        for (k, a) in self.agents.iter().enumerate() {
            // Age of information of every neighbour k has heard from.
            for h in &a.heard {
                self.rec.aoi.record_time(now.saturating_sub(h.sent));
            }
            if k >= sc.timeseries_agents {
                continue;
            }
            let desired = r0 + sc.offset(k);
            sink.agent_sample(&AgentSample {
                t_s: t,
                agent: k,
                x_m: a.state.eta.x,
                y_m: a.state.eta.y,
                psi_rad: a.state.eta.z,
                u_mps: a.state.nu.x,
                v_mps: a.state.nu.y,
                r_radps: a.state.nu.z,
                xhat_m: a.est.x,
                yhat_m: a.est.y,
                ref_x_m: desired.x,
                ref_y_m: desired.y,
            });
        }
        if !sc.network_only {
            let leader_pos = self.agents[0].state.position();
            let errors = (1..self.agents.len())
                .map(|k| (self.agents[k].state.position() - leader_pos - sc.offset(k)).norm());
            self.rec
                .formation
                .record(t, errors, sc.metrics.settle_threshold_m);
        }
        let g = self.effective_graph(now);
        sink.topology_sample(&g);
    }

    /// The graph the agents actually use now: a_kl from each agent's fresh data and policy.
    fn effective_graph(&mut self, now: SimTime) -> TopologySample {
        let n = self.agents.len();
        let mut directed = Vec::new();
        for k in 0..n {
            self.build_views(now, k);
            directed.extend(
                self.perception
                    .views
                    .iter()
                    .zip(&self.perception.view_from)
                    .filter(|(v, _)| v.used)
                    .map(|(_, &l)| (k, l)),
            );
        }
        self.rec
            .graph
            .record(now, n, directed, self.sc.lambda2_max_agents)
    }

    fn finish(mut self, sink: &mut impl Sink) -> Outcome {
        let sc = self.sc;
        if let Some(b) = self.beside.take() {
            self.rec.separation = b.finish();
        }
        let nan = f64::NAN;
        let leader_pos = self.agents[0].state.position();
        let (formation_final, estimation_final, goal_error) = if sc.network_only {
            (nan, nan, nan)
        } else {
            let formation = (1..self.agents.len())
                .map(|k| (self.agents[k].state.position() - leader_pos - sc.offset(k)).norm())
                .fold(0.0, f64::max);
            let estimation = self
                .agents
                .iter()
                .map(|a| (a.est - a.state.position()).norm())
                .fold(0.0, f64::max);
            let goal = sc.leader.reference.at(sc.duration_s).pos;
            (formation, estimation, (leader_pos - goal).norm())
        };
        // Receptions still in flight at the end were neither delivered nor lost.
        let in_flight = self.in_flight();
        let energy_j = self.report_energy(sink);
        self.report_links(sink);
        sink.latency(&self.rec.latency);
        let (status, error) = match self.failure {
            Some((status, e)) => (status, e),
            None => (RunStatus::Ok, String::new()),
        };
        let mut summary = Summary {
            scenario: sc.name.clone(),
            seed: sc.seed,
            duration_s: sc.duration_s,
            agents: self.agents.len(),
            events: self.sched.processed(),
            formation_error_final_m: formation_final,
            estimation_error_final_m: estimation_final,
            leader_goal_error_m: goal_error,
            status,
            error,
            ..Summary::default()
        };
        self.rec.fill(sc, in_flight, &mut summary);
        summary.energy_total_j = energy_j;
        summary.energy_per_delivered_bit_j = energy_j / self.rec.delivered_bits as f64;
        feature::absent(&mut summary);
        for f in &self.features {
            f.fill(&mut summary);
        }
        Outcome { summary }
    }
}

/// Runs a scenario into a sink.
pub fn run<S: Sink>(sc: &Scenario, sink: &mut S) -> Outcome {
    World::new(sc).run(sink)
}

fn gaussian2(rng: &mut ChaCha8Rng, sigma: f64) -> V2 {
    if sigma == 0.0 {
        return V2::zeros();
    }
    let x: f64 = rng.sample(StandardNormal);
    let y: f64 = rng.sample(StandardNormal);
    V2::new(x, y) * sigma
}
