//! Scenario files (ARCHITECTURE.md §8): TOML, with included topology and channel files, validated into
//! a unit-carrying [`Scenario`]. Nothing downstream validates again.
//!
//! Owns reading and checking configuration; it builds no world and runs nothing.

pub mod budget;
pub mod keys;
pub mod modem;
pub mod ocean;
mod source;
pub mod traffic;

use std::path::{Path, PathBuf};

use nalgebra::Vector2;
use serde::Serialize;

pub use source::{
    Config, ConfigError, ErrorKind, KeyRead, Location, MAX_INPUT_BYTES, Range, SourceFile, error_at,
    read_text,
};

use crate::acoustic::{Channel, Erasure, Fading, Loss, Mac, Modulation, Power, RxModel, Snr, SoundSpeed};
use crate::control::{Avoidance, AvoidanceInput, FormationGains, LeaderGains, Reference};
use crate::planner::{Connectivity, GridMap, Job, Moves, PiGraph, PlannerKind, Problem, Task};
use crate::topology::policy::{self, Policy};
use crate::topology::{Design, Generator};
use crate::vehicle::{Hull, Model};

/// One agent's initial condition and place in the formation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentSpec {
    pub name: String,
    pub start: [f64; 2],
    pub heading_rad: f64,
    /// Constant depth; links use 3-D distance.
    pub depth_m: f64,
    /// δ_k: desired position relative to the leader's reference (0 for the leader).
    pub offset: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeaderSpec {
    pub reference: Reference,
    pub gains: LeaderGains,
    pub control_period_s: f64,
    /// A virtual leader moves exactly along its reference and is no body to collide with.
    pub is_virtual: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Beacon {
    pub period_s: f64,
    /// Each interval is `period_s` plus a uniform draw in ±`jitter_s`.
    pub jitter_s: f64,
    pub bits: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimator {
    /// i0 of Eq. 16.
    pub gain: f64,
    /// Standard deviation of each axis of a measured relative position, m.
    pub noise_m: f64,
    /// Standard deviation of each axis of the initial position fix, m.
    pub initial_error_m: f64,
    /// Extrapolate held data by velocity × age (ARCHITECTURE.md §4); false is the naive hold.
    pub time_align: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Controller {
    pub gains: FormationGains,
    pub avoidance: Avoidance,
    pub avoidance_input: AvoidanceInput,
    /// Optional periodic update besides the update on every packet arrival (0 = none).
    pub period_s: f64,
    /// How the law's output drives the vehicle (left out of the resolved configuration when
    /// it is the default, so the configuration hashes of existing scenarios stay as they were).
    #[serde(skip_serializing_if = "ControlInput::is_acceleration")]
    pub input: ControlInput,
}

/// What the output of Eq. 27 (and of the tracking law) is taken to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControlInput {
    /// An inertial acceleration, produced exactly by the computed-force map (inverse
    /// dynamics) before the thrusters' limit: shoal's default.
    Acceleration,
    /// An inertial force T_k in newtons, as the paper writes Eq. 27 (rotated into the body
    /// frame and clipped to the thrusters' limit, with no model of the hull behind it).
    Force,
}

impl ControlInput {
    fn is_acceleration(&self) -> bool {
        *self == ControlInput::Acceleration
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MetricsSpec {
    /// `settle_time_s` is when the formation error last rises above this.
    pub settle_threshold_m: f64,
    /// Two bodies closer than this are in collision.
    pub collision_distance_m: f64,
    /// Diagonals of Q and F in the quadratic performance index of Eq. 14.
    pub cost_q: [f64; 2],
    pub cost_f: [f64; 2],
}

/// Finite-time average consensus (Lemma 5) over the designed follower graph, one step per
/// round, on the followers' estimated positions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FiniteTimeSpec {
    pub start_s: f64,
    pub round_s: f64,
}

/// The fixed-time leader observer (Theorem 3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObserverSpec {
    pub beta: [f64; 2],
    pub gamma: f64,
    /// ū0: a bound on the leader's acceleration (Eq. 49).
    pub leader_accel_bound_mps2: f64,
    /// The observer has settled once its error stays below this.
    pub tolerance_m: f64,
    /// Followers track the observed leader plus their offset instead of running Eq. 27.
    pub use_for_control: bool,
    /// Where the estimates start: `None`, each follower's own position (knowing nothing of
    /// the leader); `Some(e)`, the leader's true start plus `e` metres in a direction of the
    /// follower's own (so that a sweep over `e` tests Theorem 3's convergence time against
    /// the initial error).
    pub initial_error_m: Option<f64>,
    /// Theorem 3's gains for the designed H = L + B, computed (and found to exist) at load;
    /// derived, so not part of the resolved configuration.
    #[serde(skip)]
    pub gains: crate::control::observer::FixedTimeGains,
}

/// Distributed Path Consensus inside the run (ARCHITECTURE.md §7): rounds on a schedule, plans sent
/// in beacons, the controller tracking the agent's own plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannerSpec {
    pub kind: PlannerKind,
    pub cell_m: f64,
    pub connectivity: Connectivity,
    /// Cost of a wait, in cells of travel.
    pub wait_cost: f64,
    /// π_kl, m (None: no communication constraint), for the pairs `pi_graph` names.
    pub pi_m: Option<f64>,
    /// Plans keep the bound pairs within π − this margin, so that vehicles tracking them a
    /// little off still keep π, m.
    pub pi_margin_m: f64,
    pub pi_graph: PiGraph,
    /// Pairs closer than this violate safety, m.
    pub r_safe_m: f64,
    pub max_iterations: usize,
    pub weight_step: f64,
    /// Speed along the plan: one grid step takes cell_m / speed_mps seconds.
    pub speed_mps: f64,
    /// A DPC round every this many seconds (round 0, at t = 0, plans everyone alone).
    pub round_period_s: f64,
    /// Plans are sent for this long ahead; beyond it an agent is assumed to stay put.
    pub horizon_s: f64,
    /// Open water around the agents' starts and goals, m.
    pub margin_m: f64,
    /// Obstacles, as boxes [x0, y0, x1, y1] in metres: grid cells whose centre lies in one are
    /// blocked (the vehicles themselves pass through them; the plans keep them out).
    pub obstacles: Vec<[f64; 4]>,
    /// A received plan older than this (since its beacon was sent) is no longer used.
    pub plan_timeout_s: f64,
    /// What a follower does once its plan has brought it to its goal.
    pub on_arrival: OnArrival,
}

/// A planned follower's law once its plan has ended at its goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnArrival {
    /// Keep tracking the plan's last point.
    Hold,
    /// Hold the formation by Eq. 27 (and correct its estimate by Eq. 16) with its neighbours,
    /// as the paper's controller does once the shape is reached.
    Formation,
}

impl PlannerSpec {
    pub fn step_s(&self) -> f64 {
        self.cell_m / self.speed_mps
    }
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scenario {
    pub name: String,
    pub seed: u64,
    pub duration_s: f64,
    /// `timeseries.csv` covers agents 0..this (all by default).
    pub timeseries_agents: usize,
    /// Keep per-link counters and latencies for `links.csv` (memory grows with links and
    /// deliveries).
    pub links_output: bool,
    /// Write `transmissions.csv` (every transmission, with the sender's position).
    pub transmissions_output: bool,
    /// Write `receptions.csv` (every reception's outcome: a per-reception trace).
    pub receptions_output: bool,
    /// λ2 of the effective graph is computed (dense) up to this many agents, NaN beyond.
    pub lambda2_max_agents: usize,
    /// Nodes hold position and only beacon: no physics, estimator or controller (for
    /// checking the link layer against other simulators).
    pub network_only: bool,
    pub physics_dt_s: f64,
    pub sample_period_s: f64,
    pub vehicle: Model,
    /// Agent 0 is the leader, 1..N the followers.
    pub agents: Vec<AgentSpec>,
    pub leader: LeaderSpec,
    pub topology_name: String,
    pub design: Design,
    pub policy: Policy,
    pub channel_name: String,
    pub channel: Channel,
    /// The ocean the channel traces rays through (`channel.propagation = "rays"`), or none
    /// for straight-line Thorp propagation.
    pub ocean: Option<crate::acoustic::ocean::Ocean>,
    pub beacon: Beacon,
    /// When agents send (beacons by default).
    pub traffic: traffic::Traffic,
    pub estimator: Estimator,
    pub controller: Controller,
    pub metrics: MetricsSpec,
    pub planner: Option<PlannerSpec>,
    pub finite_time: Option<FiniteTimeSpec>,
    pub observer: Option<ObserverSpec>,
}

impl Scenario {
    pub fn offset(&self, k: usize) -> Vector2<f64> {
        Vector2::from(self.agents[k].offset)
    }

    /// SHA-256 of the resolved configuration (as canonical JSON), for the manifest.
    pub fn config_hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let json = serde_json::to_string(self).expect("a scenario always serializes");
        let digest = Sha256::digest(json.as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }
}

const COORD: Range = Range::closed(-1e7, 1e7);
const MAX_AGENTS: usize = 100_000;

/// Loads and validates a scenario file with `--set key=value` overrides.
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, ConfigError> {
    load_source(SourceFile::load(path)?, overrides)
}

/// A bundled scenario (`scenarios/<name>`) with `key=value` overrides, for unit tests.
#[cfg(test)]
pub(crate) fn bundled(name: &str, overrides: &[&str]) -> Scenario {
    let path = crate::repo().join("scenarios").join(name);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load(&path, &overrides).expect("a bundled scenario")
}

/// Like [`load`] for scenario text that is not on disk; includes resolve against `path`'s
/// folder.
pub fn load_text(path: &Path, text: &str, overrides: &[String]) -> Result<Scenario, ConfigError> {
    load_source(SourceFile::parse(path, text.to_string())?, overrides)
}

fn load_source(main: SourceFile, overrides: &[String]) -> Result<Scenario, ConfigError> {
    read_all(&mut Config::new(main, overrides)?)
}

/// The reads that loading the scenario `main` makes: every key it asks for, with its type,
/// default and allowed values (the key reference, docs/keys.md, is made of these).
pub fn key_reads(main: SourceFile, overrides: &[String]) -> Result<Vec<KeyRead>, ConfigError> {
    let mut cfg = Config::new(main, overrides)?;
    cfg.record_reads();
    read_all(&mut cfg)?;
    Ok(cfg.reads().to_vec())
}

fn read_all(cfg: &mut Config) -> Result<Scenario, ConfigError> {
    for section in ["topology", "channel"] {
        let key = format!("{section}.file");
        if cfg.has(&key) {
            let rel = cfg.string(&key, None)?;
            let first = cfg.relative_path(&rel);
            include_chain(cfg, section, first)?;
        }
    }
    modem::include(cfg)?;
    let scenario = read(cfg)?;
    let max_events = cfg.f64(
        "limits.max_events",
        Some(budget::DEFAULT_MAX_EVENTS),
        Range::positive(1e18),
    )?;
    let max_memory_gb = cfg.f64(
        "limits.max_memory_gb",
        Some(budget::DEFAULT_MAX_MEMORY_GB),
        Range::positive(1e6),
    )?;
    cfg.finish()?;
    if scenario.duration_s < scenario.physics_dt_s {
        return Err(cfg.error(
            "duration_s",
            format!(
                "`duration_s` = {} is shorter than one physics step (`physics.dt_s` = {}, {}): a run lasts whole steps",
                scenario.duration_s,
                scenario.physics_dt_s,
                cfg.place("physics.dt_s")
            ),
        ));
    }
    check_budget(cfg, &scenario, max_events, max_memory_gb)?;
    // The planning job is built once for both checks, and only when one has work to do.
    if let Some(ps) = scenario
        .planner
        .as_ref()
        .filter(|p| !p.obstacles.is_empty() || p.pi_m.is_some())
    {
        let job = planning_job(&scenario, ps);
        check_obstacles(cfg, &scenario, ps, &job)?;
        check_pi_feasible(cfg, &scenario, ps, &job)?;
    }
    Ok(scenario)
}

/// Includes `path` for `section` and, in turn, the file its own `file` key names (relative
/// to it), to any depth: each later file is a lower-priority source than the one that names
/// it. A file met twice is a cycle, refused at the `file` key that closes it, naming the chain.
fn include_chain(cfg: &mut Config, section: &str, mut path: PathBuf) -> Result<(), ConfigError> {
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let mut chain = vec![canonical(cfg.main_path())];
    let mut named_at: Option<(SourceFile, usize)> = None;
    loop {
        let here = canonical(&path);
        if let Some(i) = chain.iter().position(|c| *c == here) {
            let names: Vec<String> = chain[i..]
                .iter()
                .chain(std::iter::once(&here))
                .map(|p| p.display().to_string())
                .collect();
            let message = format!("`file` includes form a cycle: {}", names.join(" → "));
            return Err(match named_at {
                Some((file, at)) => file.error(at, message),
                None => cfg.error(&format!("{section}.file"), message),
            });
        }
        chain.push(here);
        let file = SourceFile::load(&path)?;
        let next = file.top_string("file")?;
        match next {
            Some((rel, at)) => {
                let folder = path.parent().unwrap_or(Path::new(".")).to_path_buf();
                path = folder.join(rel);
                if let Some((prev, _)) = named_at.replace((file, at)) {
                    cfg.include(section, prev);
                }
            }
            None => {
                if let Some((prev, _)) = named_at.take() {
                    cfg.include(section, prev);
                }
                cfg.include(section, file);
                return Ok(());
            }
        }
    }
}

/// A run whose estimated events or memory ([`budget::estimate`]) exceed the budget is refused
/// before it starts, with the estimate and the key that raises the budget.
fn check_budget(cfg: &Config, sc: &Scenario, max_events: f64, max_memory_gb: f64) -> Result<(), ConfigError> {
    let e = budget::estimate(sc);
    let what = format!(
        "{} agents beaconing every {} s for {} s, each beacon heard by about {:.0}",
        sc.agents.len(),
        sc.beacon.period_s,
        sc.duration_s,
        e.neighbours
    );
    if e.events > max_events {
        return Err(cfg.error(
            "limits.max_events",
            format!(
                "the run would take about {:.2e} events ({what}), over the budget `limits.max_events` = {max_events:.2e}; raise it (--set limits.max_events=...) to run it anyway",
                e.events
            ),
        ));
    }
    let gb = e.memory_bytes / 1e9;
    if gb > max_memory_gb {
        return Err(cfg.error(
            "limits.max_memory_gb",
            format!(
                "the run would need about {gb:.1} GB of memory ({what}), over the budget `limits.max_memory_gb` = {max_memory_gb}; raise it (--set limits.max_memory_gb=...) to run it anyway"
            ),
        ));
    }
    Ok(())
}

/// No agent may start or end in an obstacle: refused at `planner.obstacles`, naming it.
fn check_obstacles(cfg: &Config, sc: &Scenario, ps: &PlannerSpec, job: &Job) -> Result<(), ConfigError> {
    for (k, t) in job.problem.tasks.iter().enumerate() {
        for (what, c) in [("starts", t.start), ("ends", t.goal)] {
            if !job.map.is_free(c) {
                let (x, y) = job.map.xy(c);
                return Err(cfg.error(
                    "planner.obstacles",
                    format!(
                        "{} {what} inside an obstacle (its cell is centred on ({:.1}, {:.1}) m)",
                        sc.agents[k].name,
                        job.origin[0] + x as f64 * ps.cell_m,
                        job.origin[1] + y as f64 * ps.cell_m
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// With a communication constraint, the pairs it binds must be within π at their starts and
/// at their goals, or no plan can keep them: refused at `planner.pi_m`, naming the pairs.
fn check_pi_feasible(cfg: &Config, sc: &Scenario, ps: &PlannerSpec, job: &Job) -> Result<(), ConfigError> {
    if ps.pi_m.is_none() {
        return Ok(());
    }
    let broken = crate::planner::infeasible_pairs(&job.map, &job.problem);
    if broken.is_empty() {
        return Ok(());
    }
    let pairs: Vec<String> = broken
        .iter()
        .take(10)
        .map(|&(k, l, ds, dg)| {
            format!(
                "{} and {} ({:.1} m at the start, {:.1} m at the goal)",
                sc.agents[k].name,
                sc.agents[l].name,
                ds * ps.cell_m,
                dg * ps.cell_m
            )
        })
        .collect();
    Err(cfg.error(
        "planner.pi_m",
        format!(
            "`planner.pi_m` = {}{} cannot be kept by {} pairs of the {:?} graph: {}",
            ps.pi_m.unwrap_or(0.0),
            if ps.pi_margin_m > 0.0 {
                format!(" less `planner.pi_margin_m` = {}", ps.pi_margin_m)
            } else {
                String::new()
            },
            broken.len(),
            ps.pi_graph,
            pairs.join("; ")
        ),
    ))
}

fn read(cfg: &mut Config) -> Result<Scenario, ConfigError> {
    let name = cfg.string("name", None)?;
    let seed = cfg.u64("seed", Some(1), i64::MAX as u64)?;
    let duration_s = cfg.f64("duration_s", None, Range::positive(1e7))?;
    let physics_dt_s = cfg.f64("physics.dt_s", Some(0.05), Range::duration(1.0))?;
    let sample_period_s = cfg.f64("output.sample_period_s", Some(1.0), Range::duration(1e6))?;
    let timeseries_agents = cfg.u64(
        "output.timeseries_agents",
        Some(MAX_AGENTS as u64),
        MAX_AGENTS as u64,
    )? as usize;
    let links_output = cfg.bool("output.links", true)?;
    let transmissions_output = cfg.bool("output.transmissions", false)?;
    let receptions_output = cfg.bool("output.receptions", false)?;
    let lambda2_max_agents = cfg.u64("output.lambda2_max_agents", Some(500), MAX_AGENTS as u64)? as usize;
    let vehicle = read_vehicle(cfg)?;
    let network_only = cfg.has("nodes.count") || cfg.has("nodes.positions");
    let (agents, leader) = if network_only {
        read_nodes(cfg, seed)?
    } else {
        read_formation(cfg, seed)?
    };
    let (topology_name, design, policy) = read_topology(cfg, agents.len())?;
    let (channel_name, channel, ocean) = read_channel(cfg, agents.len())?;
    if let Some(o) = &ocean
        && let Some(a) = agents
            .iter()
            .find(|a| !(a.depth_m > 0.0 && a.depth_m < o.depth_m))
    {
        return Err(cfg.error(
            "channel.ocean.depth_m",
            format!(
                "{} is at depth {} m: with `propagation = \"rays\"` every agent must be inside the water, 0 < depth < {} m (set the agents' `depth_m`)",
                a.name, a.depth_m, o.depth_m
            ),
        ));
    }
    let mut beacon = Beacon {
        period_s: cfg.f64("beacon.period_s", Some(1.0), Range::duration(3600.0))?,
        jitter_s: cfg.f64("beacon.jitter_s", Some(0.0), Range::closed(0.0, 3600.0))?,
        bits: cfg.count("beacon.bits", Some(256), 1, 1 << 20)? as u32,
    };
    let (traffic, frame_bits) = traffic::read(cfg, agents.len(), duration_s)?;
    if let Some(frame) = frame_bits {
        // A schedule's bits are on the air (transmissions.csv's): the payload is what the
        // MAC header leaves, and an explicit `beacon.bits` must agree with it.
        let header = channel.mac_header_bits;
        let payload = frame.checked_sub(header).filter(|&p| p > 0).ok_or_else(|| {
            cfg.error(
                "traffic.file",
                format!("the schedule's packets have {frame} bits on the air, no more than the MAC's {header}-bit header (`channel.mac_header_bits`)"),
            )
        })?;
        if cfg.is_set("beacon.bits") && beacon.bits != payload {
            return Err(cfg.error(
                "beacon.bits",
                format!(
                    "`beacon.bits` = {} but the schedule `traffic.file` ({}) sends {frame} bits on the air, a {payload}-bit payload after the {header}-bit MAC header",
                    beacon.bits,
                    cfg.place("traffic.file")
                ),
            ));
        }
        beacon.bits = payload;
    }
    // The shortest interval, period − jitter, must stay a period too.
    if beacon.jitter_s > beacon.period_s - source::RESOLUTION_S {
        return Err(cfg.error(
            "beacon.jitter_s",
            format!(
                "`beacon.jitter_s` = {} must be below `beacon.period_s` = {} (set at {}) by at least {} s",
                beacon.jitter_s,
                beacon.period_s,
                cfg.place("beacon.period_s"),
                source::RESOLUTION_S
            ),
        ));
    }
    let estimator = Estimator {
        gain: cfg.f64("estimator.gain", Some(0.2), Range::closed(0.0, 100.0))?,
        noise_m: cfg.f64("estimator.noise_m", Some(0.0), Range::closed(0.0, 1e4))?,
        initial_error_m: cfg.f64("estimator.initial_error_m", Some(0.0), Range::closed(0.0, 1e4))?,
        time_align: cfg.bool("estimator.time_align", true)?,
    };
    let controller = read_controller(cfg)?;
    let planner = read_planner(cfg, &controller, &leader.reference)?;
    if let Some(ps) = &planner {
        check_planning_grid(cfg, ps, &agents, &leader.reference)?;
    }
    let metrics = MetricsSpec {
        settle_threshold_m: cfg.f64("metrics.settle_threshold_m", Some(0.1), Range::positive(1e6))?,
        collision_distance_m: cfg.f64("metrics.collision_distance_m", Some(0.3), Range::closed(0.0, 1e3))?,
        cost_q: cfg.point("metrics.cost_q", Some([1.0, 1.0]), Range::closed(0.0, 1e9))?,
        cost_f: cfg.point("metrics.cost_f", Some([1.0, 1.0]), Range::closed(0.0, 1e9))?,
    };
    let finite_time = if cfg.bool("consensus.finite_time", false)? {
        Some(FiniteTimeSpec {
            start_s: cfg.f64("consensus.start_s", Some(1.0), Range::closed(0.0, 1e7))?,
            round_s: cfg.f64(
                "consensus.round_s",
                Some(2.0 * beacon.period_s),
                Range::duration(1e6),
            )?,
        })
    } else {
        None
    };
    let observer = if cfg.bool("observer.enabled", false)? {
        let gamma = cfg.f64("observer.gamma", Some(1.5), Range::closed(1.000001, 10.0))?;
        let beta = cfg.point("observer.beta", Some([1.0, 1.0]), Range::closed(1e-9, 1e6))?;
        let u0 = cfg.f64(
            "observer.leader_accel_bound_mps2",
            Some(0.1),
            Range::closed(0.0, 1e4),
        )?;
        // Theorem 3's gains exist only for an invertible H = L + B: found here, so that a run
        // never drops the observer (or its use for control) without a word.
        let h = design.pinned_laplacian();
        let Some(gains) = crate::control::observer::fixed_time_gains(&h, 1.0, u0, beta, gamma) else {
            return Err(cfg.error(
                "observer.enabled",
                "the fixed-time observer needs H = L + B invertible with a positive definite \
                 P-weighted form (Theorem 3): every follower must be connected to a pinned one \
                 in the designed graph (`topology.pinned`, `topology.edges`)"
                    .to_string(),
            ));
        };
        Some(ObserverSpec {
            beta,
            gamma,
            leader_accel_bound_mps2: u0,
            tolerance_m: cfg.f64("observer.tolerance_m", Some(1e-3), Range::positive(1e6))?,
            use_for_control: cfg.bool("observer.use_for_control", false)?,
            initial_error_m: match cfg
                .choice("observer.start", Some("own"), &["own", "offset"])?
                .as_str()
            {
                "offset" => Some(cfg.f64("observer.initial_error_m", Some(1.0), Range::closed(0.0, 1e7))?),
                _ => None,
            },
            gains,
        })
    } else {
        None
    };
    check_distinct(
        cfg,
        &agents,
        |a| [a.start[0], a.start[1], a.depth_m],
        "start",
        "start at the same point",
    )?;
    if planner.is_some() {
        // Goals are the leader's end plus each slot (the leader's is 0): two agents with one
        // goal make a plan no penalty can resolve.
        check_distinct(
            cfg,
            &agents,
            |a| [a.offset[0], a.offset[1], 0.0],
            "slot",
            "have the same slot",
        )?;
    }
    Ok(Scenario {
        name,
        seed,
        duration_s,
        timeseries_agents,
        links_output,
        transmissions_output,
        receptions_output,
        lambda2_max_agents,
        network_only,
        physics_dt_s,
        sample_period_s,
        vehicle,
        agents,
        leader,
        topology_name,
        design,
        policy,
        channel_name,
        channel,
        ocean,
        beacon,
        traffic,
        estimator,
        controller,
        metrics,
        planner,
        finite_time,
        observer,
    })
}

fn read_planner(
    cfg: &mut Config,
    ctl: &Controller,
    reference: &Reference,
) -> Result<Option<PlannerSpec>, ConfigError> {
    if !cfg.has("planner.kind") {
        return Ok(None);
    }
    if !matches!(reference, Reference::Path { .. }) {
        return Err(cfg.error(
            "planner.kind",
            "planning needs a `line` or `waypoints` leader reference: its end is the leader's goal",
        ));
    }
    let kind = cfg.choice("planner.kind", None, &PlannerKind::NAMES)?;
    let conn = cfg.u64("planner.connectivity", Some(8), 8)?;
    if conn != 4 && conn != 8 {
        return Err(cfg.error(
            "planner.connectivity",
            format!("`planner.connectivity` = {conn} (allowed: 4, 8)"),
        ));
    }
    let pi_m = if cfg.has("planner.pi_m") {
        Some(cfg.f64("planner.pi_m", None, Range::positive(1e6))?)
    } else {
        None
    };
    let pi_margin_m = cfg.f64(
        "planner.pi_margin_m",
        Some(0.0),
        Range::closed(0.0, pi_m.map_or(0.0, |pi| pi * (1.0 - 1e-9))),
    )?;
    Ok(Some(PlannerSpec {
        kind: PlannerKind::parse(&kind).expect("validated choice"),
        cell_m: cfg.f64("planner.cell_m", Some(1.0), Range::positive(1e4))?,
        connectivity: if conn == 4 {
            Connectivity::Four
        } else {
            Connectivity::Eight
        },
        wait_cost: cfg.f64("planner.wait_cost", Some(0.5), Range::closed(0.0, 100.0))?,
        pi_margin_m,
        pi_m,
        pi_graph: PiGraph::parse(&cfg.choice("planner.pi_graph", Some("designed"), &PiGraph::NAMES)?)
            .expect("validated choice"),
        r_safe_m: cfg.f64(
            "planner.r_safe_m",
            Some(ctl.avoidance.safe_m),
            Range::closed(0.0, 1e4),
        )?,
        max_iterations: cfg.u64("planner.max_iterations", Some(200), 100_000)? as usize,
        weight_step: cfg.f64("planner.weight_step", Some(1.0), Range::positive(1e6))?,
        speed_mps: cfg.f64("planner.speed_mps", Some(0.3), Range::positive(100.0))?,
        round_period_s: cfg.f64("planner.round_period_s", Some(5.0), Range::duration(1e6))?,
        horizon_s: cfg.f64("planner.horizon_s", Some(120.0), Range::positive(1e7))?,
        margin_m: cfg.f64("planner.margin_m", Some(10.0), Range::closed(0.0, 1e6))?,
        obstacles: cfg.boxes("planner.obstacles", Range::closed(-1e6, 1e6))?,
        plan_timeout_s: cfg.f64("planner.plan_timeout_s", Some(10.0), Range::duration(1e7))?,
        on_arrival: match cfg
            .choice("planner.on_arrival", Some("hold"), &["hold", "formation"])?
            .as_str()
        {
            "formation" => OnArrival::Formation,
            _ => OnArrival::Hold,
        },
    }))
}

fn read_vehicle(cfg: &mut Config) -> Result<Model, ConfigError> {
    let names = ["bluerov2", "cybership2", "remus100", "double-integrator"];
    let model = cfg.choice("vehicle.model", Some("bluerov2"), &names)?;
    if model == "double-integrator" {
        let max_accel_mps2 = cfg.f64("vehicle.max_accel_mps2", Some(1.0), Range::positive(1e4))?;
        return Ok(Model::DoubleIntegrator { max_accel_mps2 });
    }
    let preset = match model.as_str() {
        "cybership2" => Hull::CYBERSHIP2,
        "remus100" => Hull::REMUS100,
        _ => Hull::BLUEROV2,
    };
    let hull = Hull {
        max_force_n: cfg.f64(
            "vehicle.max_force_n",
            Some(preset.max_force_n),
            Range::positive(1e6),
        )?,
        ..preset
    };
    let heading_hold = cfg.bool("vehicle.heading_hold", false)?;
    Ok(Model::ThreeDof { hull, heading_hold })
}

fn read_formation(cfg: &mut Config, seed: u64) -> Result<(Vec<AgentSpec>, LeaderSpec), ConfigError> {
    let (leader_agent, leader) = read_leader(cfg)?;
    let mut agents = vec![leader_agent];
    if cfg.has("swarm.followers") {
        agents.extend(read_swarm(cfg, &agents[0], seed)?);
    } else {
        agents.extend(read_followers(cfg, &leader.reference)?);
        // Seed studies: each follower's start moved by a uniform draw within ±jitter_m per
        // axis, from a stream of its own (0, the default, keeps the starts as written).
        let jitter = cfg.f64("placement.jitter_m", Some(0.0), Range::closed(0.0, 1e5))?;
        if jitter > 0.0 {
            use rand::RngExt;
            let mut rng = crate::seed::stream(seed, "placement-jitter", 0);
            for a in &mut agents[1..] {
                a.start[0] += rng.random_range(-jitter..jitter);
                a.start[1] += rng.random_range(-jitter..jitter);
            }
        }
    }
    // Spreads the whole formation about the leader: every offset δ_k times this factor
    // (sweeping it tests the channel over growing spacing).
    let scale = cfg.f64("formation.scale", Some(1.0), Range::positive(1e4))?;
    for a in &mut agents[1..] {
        a.offset = [a.offset[0] * scale, a.offset[1] * scale];
    }
    Ok((agents, leader))
}

/// Network-only scenarios: nodes at `nodes.positions`, or `count` nodes placed uniformly at
/// random in an area and a depth band, from the run seed's "placement" stream.
fn read_nodes(cfg: &mut Config, seed: u64) -> Result<(Vec<AgentSpec>, LeaderSpec), ConfigError> {
    use rand::RngExt;
    let node = |i: usize, [x, y, z]: [f64; 3]| AgentSpec {
        name: format!("node{i}"),
        start: [x, y],
        heading_rad: 0.0,
        depth_m: z,
        offset: [0.0, 0.0],
    };
    let depths = Range::closed(0.0, 11_000.0);
    let agents: Vec<AgentSpec> = if cfg.has("nodes.positions") {
        let at = cfg.positions("nodes.positions", 2, COORD, depths)?;
        if cfg.has("nodes.count") {
            let n = cfg.u64("nodes.count", None, MAX_AGENTS as u64)? as usize;
            if n != at.len() {
                return Err(cfg.error(
                    "nodes.count",
                    format!(
                        "`nodes.count` = {n} but `nodes.positions` ({}) places {}",
                        cfg.place("nodes.positions"),
                        at.len()
                    ),
                ));
            }
        }
        at.into_iter().enumerate().map(|(i, p)| node(i, p)).collect()
    } else {
        let count = cfg.u64("nodes.count", None, MAX_AGENTS as u64)? as usize;
        if count < 2 {
            return Err(cfg.error(
                "nodes.count",
                format!("`nodes.count` = {count}: a network needs at least 2 nodes"),
            ));
        }
        let area = cfg.point("nodes.area_m", None, Range::positive(1e7))?;
        let depth = cfg.point("nodes.depth_m", Some([0.0, 0.0]), depths)?;
        let mut rng = crate::seed::stream(seed, "placement", 0);
        (0..count)
            .map(|i| {
                let x = rng.random_range(0.0..area[0]);
                let y = rng.random_range(0.0..area[1]);
                let z = if depth[1] > depth[0] {
                    rng.random_range(depth[0]..depth[1])
                } else {
                    depth[0]
                };
                node(i, [x, y, z])
            })
            .collect()
    };
    let leader = LeaderSpec {
        reference: Reference::Path {
            points: vec![agents[0].start],
            speed_mps: 1.0,
        },
        gains: LeaderGains { kp: 0.0, kd: 0.0 },
        control_period_s: 1.0,
        is_virtual: false,
    };
    Ok((agents, leader))
}

fn read_leader(cfg: &mut Config) -> Result<(AgentSpec, LeaderSpec), ConfigError> {
    let start = cfg.point("leader.start", None, COORD)?;
    let kind = cfg.choice(
        "leader.reference",
        Some("line"),
        &["line", "waypoints", "sinusoid"],
    )?;
    let reference = match kind.as_str() {
        "sinusoid" => Reference::Sinusoid {
            start,
            velocity: cfg.point("leader.velocity", None, Range::closed(-100.0, 100.0))?,
            amplitude_m: cfg.f64("leader.amplitude_m", None, Range::closed(0.0, 1e6))?,
            period_s: cfg.f64("leader.period_s", None, Range::positive(1e7))?,
        },
        _ => {
            let mut points = vec![start];
            if kind == "line" {
                points.push(cfg.point("leader.destination", None, COORD)?);
            } else {
                points.extend(cfg.points("leader.waypoints", 1, COORD)?);
            }
            Reference::Path {
                points,
                speed_mps: cfg.f64("leader.speed_mps", Some(0.3), Range::positive(100.0))?,
            }
        }
    };
    let agent = AgentSpec {
        name: cfg.string("leader.name", Some("Leader"))?,
        start,
        heading_rad: cfg.f64("leader.heading_rad", Some(0.0), Range::closed(-10.0, 10.0))?,
        depth_m: cfg.f64("leader.depth_m", Some(0.0), Range::closed(0.0, 11_000.0))?,
        offset: [0.0, 0.0],
    };
    let spec = LeaderSpec {
        reference,
        gains: LeaderGains {
            kp: cfg.f64("leader.kp", Some(0.2), Range::closed(0.0, 1e3))?,
            kd: cfg.f64("leader.kd", Some(0.8), Range::closed(0.0, 1e3))?,
        },
        control_period_s: cfg.f64("leader.control_period_s", Some(0.1), Range::duration(3600.0))?,
        is_virtual: cfg.bool("leader.virtual", false)?,
    };
    Ok((agent, spec))
}

/// The agents' goals: the leader's reference long after its end (where a path reference
/// holds), plus each agent's slot.
pub fn goals(agents: &[AgentSpec], reference: &Reference) -> Vec<[f64; 2]> {
    let end = reference.at(1e12).pos;
    agents
        .iter()
        .map(|a| [end.x + a.offset[0], end.y + a.offset[1]])
        .collect()
}

/// The planning job for a scenario's agents: open water around starts and goals.
pub fn planning_job(sc: &Scenario, ps: &PlannerSpec) -> Job {
    let goals = goals(&sc.agents, &sc.leader.reference);
    let pts: Vec<[f64; 2]> = sc
        .agents
        .iter()
        .map(|a| a.start)
        .chain(goals.iter().copied())
        .collect();
    // The size was checked at load (scenario::MAX_PLAN_CELLS).
    let (origin, size) = crate::planner::grid_around(&pts, ps.margin_m, ps.cell_m);
    let mut map = GridMap::open(size[0] as usize, size[1] as usize, ps.cell_m);
    for c in 0..map.cells() {
        let (x, y) = map.xy(c);
        let centre = [origin[0] + x as f64 * ps.cell_m, origin[1] + y as f64 * ps.cell_m];
        if ps.obstacles.iter().any(|b| inside(b, centre)) {
            map.block(c);
        }
    }
    let cell_of = |p: [f64; 2]| map.nearest_cell(origin, p);
    let tasks = sc
        .agents
        .iter()
        .zip(&goals)
        .map(|(a, g)| Task {
            start: cell_of(a.start),
            goal: cell_of(*g),
        })
        .collect();
    let d = &sc.design;
    let contact: Vec<(usize, usize)> = match ps.pi_graph {
        PiGraph::Designed => {
            let mut c = d.edge_list();
            c.extend(d.pinned.iter().map(|&k| (0, k)));
            c.sort_unstable();
            c
        }
        PiGraph::Chain => (1..sc.agents.len()).map(|k| (k - 1, k)).collect(),
        PiGraph::Connected => Vec::new(),
    };
    Job {
        problem: Problem {
            tasks,
            moves: Moves {
                connectivity: ps.connectivity,
                unit_cost: false,
                wait_cost: ps.wait_cost,
            },
            pi_cells: ps.pi_m.map(|pi| (pi - ps.pi_margin_m) / ps.cell_m),
            contact,
            connected: ps.pi_graph == PiGraph::Connected,
            r_safe_cells: ps.r_safe_m / ps.cell_m,
            max_iterations: ps.max_iterations,
            weight_step: ps.weight_step,
            threads: 1,
        },
        map,
        origin,
        step_s: ps.step_s(),
    }
}

/// Whether `p` lies in the box [x0, y0, x1, y1] (edges included).
fn inside(b: &[f64; 4], p: [f64; 2]) -> bool {
    (b[0]..=b[2]).contains(&p[0]) && (b[1]..=b[3]).contains(&p[1])
}

/// The planner's grid (`planner::grid_around` every start and goal, as the run builds it)
/// is refused beyond [`MAX_PLAN_CELLS`], which a tiny `planner.cell_m` or a huge margin
/// asks for.
fn check_planning_grid(
    cfg: &Config,
    ps: &PlannerSpec,
    agents: &[AgentSpec],
    reference: &Reference,
) -> Result<(), ConfigError> {
    let pts: Vec<[f64; 2]> = agents
        .iter()
        .map(|a| a.start)
        .chain(goals(agents, reference))
        .collect();
    let (_, [w, h]) = crate::planner::grid_around(&pts, ps.margin_m, ps.cell_m);
    let cells = w * h;
    if cells.is_nan() || cells > MAX_PLAN_CELLS as f64 {
        return Err(cfg.error(
            "planner.cell_m",
            format!(
                "`planner.cell_m` = {} with `planner.margin_m` = {} makes a {w:.0} × {h:.0} grid; at most {MAX_PLAN_CELLS} cells are allowed",
                ps.cell_m, ps.margin_m
            ),
        ));
    }
    Ok(())
}

/// The largest planning grid a scenario may ask for (cells).
pub const MAX_PLAN_CELLS: u64 = crate::planner::grid::MAX_CELLS as u64;

/// Two agents at the same start (they collide at t = 0) or with the same slot (they fight
/// over it): refused, naming both, at the later one's `followers.N.<field>` if a file writes
/// it (followers.N is agent N + 1).
fn check_distinct(
    cfg: &Config,
    agents: &[AgentSpec],
    at: impl Fn(&AgentSpec) -> [f64; 3],
    field: &str,
    what: &str,
) -> Result<(), ConfigError> {
    let mut order: Vec<usize> = (0..agents.len()).collect();
    let key = |k: usize| at(&agents[k]);
    order.sort_by(|&a, &b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(&b))
    });
    for w in order.windows(2) {
        let (a, b) = (w[0].min(w[1]), w[0].max(w[1]));
        if key(a) == key(b) {
            let place = if b == 0 {
                format!("leader.{field}")
            } else {
                format!("followers.{}.{field}", b - 1)
            };
            let p = key(a);
            return Err(cfg.error(
                &place,
                format!(
                    "agents {} and {} {what} ({}, {})",
                    agents[a].name, agents[b].name, p[0], p[1]
                ),
            ));
        }
    }
    Ok(())
}

/// Large formations: `swarm.followers` followers on a square lattice of `spacing_m` around
/// the leader (nearest lattice points first), each starting at its slot relative to the
/// leader's start plus a uniform offset within ±`jitter_m` per axis, at a depth uniform in
/// `depth_m = [shallowest, deepest]` (default 0).
fn read_swarm(cfg: &mut Config, leader: &AgentSpec, seed: u64) -> Result<Vec<AgentSpec>, ConfigError> {
    use rand::RngExt;
    let n = cfg.count("swarm.followers", None, 1, MAX_AGENTS as u64 - 1)? as usize;
    let spacing = cfg.f64("swarm.spacing_m", Some(10.0), Range::positive(1e5))?;
    let jitter = cfg.f64("swarm.jitter_m", Some(0.0), Range::closed(0.0, 1e5))?;
    let depth = cfg.point("swarm.depth_m", Some([0.0, 0.0]), Range::closed(0.0, 11_000.0))?;
    if depth[1] < depth[0] {
        return Err(cfg.error(
            "swarm.depth_m",
            format!("[{}, {}]: the shallowest depth comes first", depth[0], depth[1]),
        ));
    }
    // Depths from a stream of their own, so that placements without them stay as they were.
    let mut depths = crate::seed::stream(seed, "swarm-depth", 0);
    let m = ((n as f64 + 1.0).sqrt() / 2.0).ceil() as i64 + 1;
    let mut lattice: Vec<(i64, i64)> = (-m..=m)
        .flat_map(|i| (-m..=m).map(move |j| (i, j)))
        .filter(|p| *p != (0, 0))
        .collect();
    lattice.sort_by_key(|&(i, j)| (i * i + j * j, i, j));
    // The n lattice points nearest the leader, numbered row by row so that neighbours in
    // space are neighbours in memory (agents are stored by id).
    lattice.truncate(n);
    lattice.sort_by_key(|&(i, j)| (j, i));
    let mut rng = crate::seed::stream(seed, "swarm-placement", 0);
    Ok(lattice
        .into_iter()
        .enumerate()
        .map(|(k, (i, j))| {
            let offset = [i as f64 * spacing, j as f64 * spacing];
            let mut d = || {
                if jitter > 0.0 {
                    rng.random_range(-jitter..jitter)
                } else {
                    0.0
                }
            };
            AgentSpec {
                name: format!("AUV{}", k + 1),
                start: [
                    leader.start[0] + offset[0] + d(),
                    leader.start[1] + offset[1] + d(),
                ],
                heading_rad: 0.0,
                depth_m: if depth[1] > depth[0] {
                    depths.random_range(depth[0]..depth[1])
                } else {
                    depth[0]
                },
                offset,
            }
        })
        .collect())
}

fn read_followers(cfg: &mut Config, reference: &Reference) -> Result<Vec<AgentSpec>, ConfigError> {
    let n = cfg.table_count("followers")?;
    if n == 0 || n >= MAX_AGENTS {
        return Err(ConfigError::file(
            cfg.main_path().display().to_string(),
            format!(
                "needs between 1 and {} [[followers]] tables, found {n}",
                MAX_AGENTS - 1
            ),
        ));
    }
    // A `slot` is where the follower should be when the leader's reference ends.
    let end = match reference {
        Reference::Path { points, .. } => points.last().copied(),
        Reference::Sinusoid { .. } => None,
    };
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let key = |k: &str| format!("followers.{i}.{k}");
        let offset = match (cfg.has(&key("offset")), cfg.has(&key("slot")), end) {
            (true, _, _) => cfg.point(&key("offset"), None, COORD)?,
            (false, true, Some(end)) => {
                let s = cfg.point(&key("slot"), None, COORD)?;
                [s[0] - end[0], s[1] - end[1]]
            }
            _ => {
                return Err(cfg.error(
                    &format!("followers.{i}"),
                    format!(
                        "follower {} needs `offset = [dx, dy]` (or `slot = [x, y]` with a line or waypoints reference)",
                        i + 1
                    ),
                ));
            }
        };
        out.push(AgentSpec {
            name: cfg.string(&key("name"), Some(&format!("AUV{}", i + 1)))?,
            start: cfg.point(&key("start"), None, COORD)?,
            heading_rad: cfg.f64(&key("heading_rad"), Some(0.0), Range::closed(-10.0, 10.0))?,
            depth_m: cfg.f64(&key("depth_m"), Some(0.0), Range::closed(0.0, 11_000.0))?,
            offset,
        });
    }
    Ok(out)
}

fn read_topology(cfg: &mut Config, agents: usize) -> Result<(String, Design, Policy), ConfigError> {
    let followers = agents - 1;
    let name = cfg.string("topology.name", Some("inline"))?;
    // Without a graph, everyone is designed to use everyone (complete follower graph).
    let default = if cfg.has("topology.edges") {
        "explicit"
    } else {
        "complete"
    };
    let generator = cfg.choice(
        "topology.generator",
        Some(default),
        &["explicit", "ring", "star", "line", "complete"],
    )?;
    let all_to_all = generator == "complete";
    let edges = match Generator::parse(&generator) {
        Some(Generator::Complete) => Vec::new(),
        Some(g) => {
            let mut e = g.edges(followers);
            e.sort_unstable();
            e
        }
        None => {
            if cfg.has("topology.followers") {
                let n = cfg.u64("topology.followers", None, MAX_AGENTS as u64)? as usize;
                if n != followers {
                    let counted = if cfg.has("swarm.followers") {
                        format!("`swarm.followers`, {}", cfg.place("swarm.followers"))
                    } else {
                        "its [[followers]] tables".to_string()
                    };
                    return Err(cfg.error(
                        "topology.followers",
                        format!("topology `{name}` is for {n} followers but the scenario has {followers} ({counted})"),
                    ));
                }
            }
            let mut e = cfg.pairs("topology.edges", followers)?;
            e.sort_unstable();
            e.dedup();
            e
        }
    };
    let pinned = cfg.indices("topology.pinned", Some(vec![1]), followers)?;
    let policy_name = cfg.choice("topology.policy", Some("fixed"), Policy::NAMES)?;
    // Every policy's parameters may sit beside the choice, so switching policies with
    // --set topology.policy=... needs no other edit; each is checked against its range.
    let mut values = policy::Values::default();
    for p in Policy::params() {
        let key = format!("topology.{}", p.key);
        let value = match p.kind {
            policy::ParamKind::Positive { max } => cfg.f64(&key, Some(p.default), Range::positive(max))?,
            policy::ParamKind::Count => cfg.u64(&key, Some(p.default as u64), MAX_AGENTS as u64)? as f64,
        };
        values.0.push((p.key, value));
    }
    let policy = Policy::build(&policy_name, &values)
        .map_err(|e| cfg.error(&format!("topology.{}", e.key), e.message))?;
    Ok((
        name,
        Design {
            agents,
            edges,
            all_to_all,
            pinned,
        },
        policy,
    ))
}

fn read_channel(
    cfg: &mut Config,
    agents: usize,
) -> Result<(String, Channel, Option<crate::acoustic::ocean::Ocean>), ConfigError> {
    let name = cfg.string("channel.name", Some("inline"))?;
    // Rays through an ocean (acoustic::ocean) give each link its loss and first-arrival
    // delay; they need a power model to turn loss into reception.
    let propagation = cfg.choice("channel.propagation", Some("thorp"), &["thorp", "rays", "ideal"])?;
    let ocean = if propagation == "rays" {
        if cfg.choice(
            "channel.loss",
            Some("none"),
            &["none", "bernoulli", "gilbert-elliott", "snr"],
        )? != "snr"
        {
            return Err(cfg.error(
                "channel.propagation",
                "`propagation = \"rays\"` needs the power model `loss = \"snr\"` (the rays give the transmission loss)",
            ));
        }
        Some(ocean::read(cfg, "channel.ocean")?)
    } else {
        // A channel file's ocean under `propagation = "thorp"` (the straight-line model on
        // the same channel, for comparison) is still checked, and not used.
        if cfg.has("channel.ocean.depth_m") {
            ocean::read(cfg, "channel.ocean")?;
        }
        None
    };
    let range_m = if cfg.has("channel.range_m") {
        Some(cfg.f64("channel.range_m", None, Range::positive(1e7))?)
    } else {
        None
    };
    // Read whatever the receiver: a modem file states its modulation for every channel.
    let modulation = match cfg
        .choice("channel.modulation", Some("bfsk"), &["bpsk", "bfsk"])?
        .as_str()
    {
        "bpsk" => Modulation::Bpsk,
        _ => Modulation::Bfsk,
    };
    let prob = Range::closed(0.0, 1.0);
    let kind = cfg.choice(
        "channel.loss",
        Some("none"),
        &["none", "bernoulli", "gilbert-elliott", "snr"],
    )?;
    let loss = match kind.as_str() {
        "bernoulli" => Loss::Erasure(Erasure::Bernoulli {
            p: cfg.f64("channel.p", None, prob)?,
        }),
        "gilbert-elliott" => Loss::Erasure(Erasure::GilbertElliott {
            p_gb: cfg.f64("channel.p_gb", None, Range::closed(1e-9, 1.0))?,
            p_bg: cfg.f64("channel.p_bg", None, Range::closed(1e-9, 1.0))?,
            loss_good: cfg.f64("channel.loss_good", Some(0.0), prob)?,
            loss_bad: cfg.f64("channel.loss_bad", Some(1.0), prob)?,
        }),
        "snr" => {
            let receiver_kind = cfg.choice(
                "channel.receiver",
                Some("threshold"),
                &["threshold", "ber", "umodem"],
            )?;
            // Every receiver's thresholds may sit beside the choice (read, used when chosen), so
            // that `--set channel.receiver=...` switches receivers without another edit.
            let acquisition_db =
                cfg.f64("channel.acquisition_db", Some(10.0), Range::closed(-50.0, 100.0))?;
            let decoding_db = cfg.f64("channel.decoding_db", Some(8.0), Range::closed(-50.0, 100.0))?;
            let receiver = match receiver_kind.as_str() {
                "ber" => RxModel::Ber { modulation },
                "umodem" => RxModel::Umodem { acquisition_db },
                _ => RxModel::Threshold {
                    acquisition_db,
                    decoding_db,
                },
            };
            Loss::Snr(Snr {
                source_level_db: cfg.f64("channel.source_level_db", None, Range::closed(100.0, 250.0))?,
                frequency_khz: cfg.f64("channel.frequency_khz", None, Range::closed(0.4, 1000.0))?,
                bandwidth_khz: cfg.f64("channel.bandwidth_khz", None, Range::positive(1000.0))?,
                spreading_k: cfg.f64("channel.spreading_k", Some(1.5), Range::closed(1.0, 2.0))?,
                lossless: propagation == "ideal",
                wind_mps: cfg.f64("channel.wind_mps", Some(0.0), Range::closed(0.0, 50.0))?,
                shipping: cfg.f64("channel.shipping", Some(0.0), prob)?,
                receiver,
                capture: cfg.bool("channel.capture", true)?,
                cull_snr_db: cfg.f64("channel.cull_snr_db", Some(-10.0), Range::closed(-100.0, 0.0))?,
                fading: match cfg
                    .choice("channel.fading", Some("none"), &["none", "rayleigh", "rician"])?
                    .as_str()
                {
                    "rayleigh" => Fading::Rayleigh,
                    "rician" => Fading::Rician {
                        k: cfg.f64("channel.rician_k", None, Range::closed(0.0, 1000.0))?,
                    },
                    _ => Fading::None,
                },
            })
        }
        _ => Loss::Erasure(Erasure::None),
    };
    let chosen = cfg.choice("channel.mac", Some("aloha"), &["none", "aloha", "tdma", "cw"])?;
    // Every MAC's parameters may sit beside the choice (checked, and used only when chosen),
    // so that `--set channel.mac=...` switches MACs without another edit.
    let tdma = if chosen == "tdma" || cfg.has("channel.tdma_slot_s") {
        Some(Mac::Tdma {
            slot_s: cfg.f64("channel.tdma_slot_s", None, Range::duration(3600.0))?,
            slots: cfg.count("channel.tdma_slots", Some(agents as u64), 1, 1 << 20)? as u32,
        })
    } else {
        None
    };
    // ns-3's UanMacCw defaults: CW 10, SlotTime 20 ms.
    let cw = Mac::Cw {
        cw: cfg.count("channel.cw_slots", Some(10), 1, 1 << 20)? as u32,
        slot_s: cfg.f64("channel.cw_slot_s", Some(0.02), Range::duration(3600.0))?,
    };
    let mac = match chosen.as_str() {
        "none" => Mac::None,
        "tdma" => tdma.expect("read above"),
        "cw" => cw,
        _ => Mac::Aloha,
    };
    let sound = match cfg
        .choice(
            "channel.sound_speed",
            Some("constant"),
            &["constant", "mackenzie"],
        )?
        .as_str()
    {
        "mackenzie" => SoundSpeed::Mackenzie {
            temperature_c: cfg.f64("channel.temperature_c", None, Range::closed(-2.0, 40.0))?,
            salinity_psu: cfg.f64("channel.salinity_psu", Some(35.0), Range::closed(0.0, 45.0))?,
        },
        _ => SoundSpeed::Constant {
            c_mps: cfg.f64(
                "channel.sound_speed_mps",
                Some(1500.0),
                Range::closed(1300.0, 1700.0),
            )?,
        },
    };
    let channel = Channel {
        range_m,
        loss,
        mac,
        half_duplex: cfg.bool("channel.half_duplex", !matches!(mac, Mac::None))?,
        sound,
        bitrate_bps: cfg.f64("channel.bitrate_bps", Some(1000.0), Range::positive(1e9))?,
        preamble_s: cfg.f64("channel.preamble_s", Some(0.0), Range::closed(0.0, 60.0))?,
        // ns-3's UAN MACs put a 3-byte UanHeaderCommon (source, destination, type) on every
        // packet; without a MAC there is no framing.
        mac_header_bits: cfg.u64(
            "channel.mac_header_bits",
            Some(if matches!(mac, Mac::None) { 0 } else { 24 }),
            1 << 16,
        )? as u32,
        culling: cfg.bool("channel.culling", true)?,
        power: read_power(cfg)?,
        battery_j: if cfg.has("channel.battery_j") {
            Some(cfg.f64("channel.battery_j", None, Range::closed(0.0, 1e12))?)
        } else {
            None
        },
    };
    Ok((name, channel, ocean))
}

/// The modem's power by state (`channel.*_power_w`; defaults: ns-3's acoustic modem energy
/// model, [`Power::NS3`]).
fn read_power(cfg: &mut Config) -> Result<Power, ConfigError> {
    let watts = Range::closed(0.0, 1e5);
    let d = Power::NS3;
    Ok(Power {
        tx_w: cfg.f64("channel.tx_power_w", Some(d.tx_w), watts)?,
        rx_w: cfg.f64("channel.rx_power_w", Some(d.rx_w), watts)?,
        idle_w: cfg.f64("channel.idle_power_w", Some(d.idle_w), watts)?,
        sleep_w: cfg.f64("channel.sleep_power_w", Some(d.sleep_w), watts)?,
    })
}

fn read_controller(cfg: &mut Config) -> Result<Controller, ConfigError> {
    let safe_m = cfg.f64("controller.safe_distance_m", Some(0.5), Range::positive(1e3))?;
    let detect_m = cfg.f64("controller.detection_radius_m", Some(1.2), Range::positive(1e4))?;
    if detect_m <= safe_m {
        return Err(cfg.error(
            "controller.detection_radius_m",
            format!(
                "`controller.detection_radius_m` = {detect_m} must exceed `controller.safe_distance_m` = {safe_m} (set at {})",
                cfg.place("controller.safe_distance_m")
            ),
        ));
    }
    let input = cfg.choice(
        "controller.avoidance_input",
        Some("estimate"),
        &["estimate", "measured"],
    )?;
    Ok(Controller {
        gains: FormationGains {
            kp: cfg.f64("controller.kp", Some(0.1), Range::closed(0.0, 1e3))?,
            gamma: cfg.f64("controller.gamma", Some(2.0), Range::closed(0.0, 1e3))?,
            k_avoid: cfg.f64("controller.k_avoid", Some(1.0), Range::closed(0.0, 1e6))?,
        },
        avoidance: Avoidance { detect_m, safe_m },
        avoidance_input: if input == "measured" {
            AvoidanceInput::Measured
        } else {
            AvoidanceInput::Estimate
        },
        period_s: controller_period(cfg)?,
        input: match cfg
            .choice(
                "controller.input",
                Some("acceleration"),
                &["acceleration", "force"],
            )?
            .as_str()
        {
            "force" => ControlInput::Force,
            _ => ControlInput::Acceleration,
        },
    })
}

/// `controller.period_s`: 0 (update on arrivals only) or a period of at least
/// [`source::RESOLUTION_S`].
fn controller_period(cfg: &mut Config) -> Result<f64, ConfigError> {
    let key = "controller.period_s";
    let p = cfg.f64(key, Some(0.0), Range::closed(0.0, 3600.0))?;
    if p > 0.0 && p < source::RESOLUTION_S {
        return Err(cfg.error(
            key,
            ErrorKind::OutOfRange {
                key: key.to_string(),
                value: crate::error::number_text(p),
                allowed: format!("0, or {} ≤ x ≤ 3600", source::RESOLUTION_S),
            },
        ));
    }
    Ok(p)
}
