//! The validated scenario: what the reader makes of every table, in SI units and checked
//! ranges, for the world to build itself from.

use nalgebra::Vector2;
use serde::Serialize;

use super::traffic;
use crate::acoustic::Channel;
use crate::control::{Avoidance, AvoidanceInput, FormationGains, LeaderGains, Reference};
use crate::engine::SimTime;
use crate::planner::{Connectivity, PiGraph, PlannerKind};
use crate::topology::Design;
use crate::topology::policy::Policy;
use crate::vehicle::Model;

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
    /// Desired depth relative to the leader's where vehicles move in depth (issue 49): the
    /// third coordinate of `offset` or `slot`, or a swarm follower's start depth less the
    /// leader's.
    #[serde(skip_serializing_if = "is_zero")]
    pub depth_offset_m: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Depth as a state (issue 49): the vehicles' depth channel and their pressure sensors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DepthSpec {
    pub heave: crate::vehicle::Heave,
    /// Standard deviation of a depth reading (a pressure sensor), m.
    pub noise_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LeaderSpec {
    pub reference: Reference,
    pub gains: LeaderGains,
    #[serde(rename = "control_period_s", serialize_with = "crate::engine::serialize_secs")]
    pub control_period: SimTime,
    /// A virtual leader moves exactly along its reference and is no body to collide with.
    pub is_virtual: bool,
    /// The leader follows the terrain at this height above the sea floor under its reference
    /// instead of the reference's depth (vehicles that move in depth).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitude_m: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Beacon {
    #[serde(rename = "period_s", serialize_with = "crate::engine::serialize_secs")]
    pub period: SimTime,
    /// Each interval is `period` plus a uniform draw in ±`jitter`.
    #[serde(rename = "jitter_s", serialize_with = "crate::engine::serialize_secs")]
    pub jitter: SimTime,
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
    #[serde(rename = "period_s", serialize_with = "crate::engine::serialize_secs")]
    pub period: SimTime,
    /// How the law's output drives the vehicle (left out of the resolved configuration when
    /// it is the default, so the configuration hashes of existing scenarios stay as they were).
    #[serde(skip_serializing_if = "ControlInput::is_acceleration")]
    pub input: ControlInput,
}

/// What the output of Eq. 27 (and of the tracking law) is taken to be.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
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
    #[serde(rename = "start_s", serialize_with = "crate::engine::serialize_secs")]
    pub start: SimTime,
    #[serde(rename = "round_s", serialize_with = "crate::engine::serialize_secs")]
    pub round: SimTime,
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
    /// π_kl, m (None: no communication constraint, or π by the channel), for the pairs
    /// `pi_graph` names.
    pub pi_m: Option<f64>,
    /// What π is: a distance (`pi_m`) or the channel's reach (issue 49).
    pub pi: PiKind,
    /// With `pi = "channel"`: a bound pair keeps a link whose mean SNR is at least this, dB.
    pub pi_snr_db: f64,
    /// Plans keep the SNR this far above `pi_snr_db`, dB (as `pi_margin_m` for a distance).
    pub pi_margin_db: f64,
    /// Depths the plans may use (a grid in (x, y, depth), issue 49); empty: the plane.
    pub depth_layers_m: Vec<f64>,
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
    #[serde(rename = "round_period_s", serialize_with = "crate::engine::serialize_secs")]
    pub round_period: SimTime,
    /// An agent's turn waits at most this long for the newest plans of the agents it is
    /// bound to (issue 49): plans made at their turns before its own.
    #[serde(rename = "plan_wait_s", serialize_with = "crate::engine::serialize_secs")]
    pub plan_wait: SimTime,
    /// Plans are sent for this long ahead; beyond it an agent is assumed to stay put.
    #[serde(rename = "horizon_s", serialize_with = "crate::engine::serialize_secs")]
    pub horizon: SimTime,
    /// Open water around the agents' starts and goals, m.
    pub margin_m: f64,
    /// Obstacles, as boxes [x0, y0, x1, y1] in metres: grid cells whose centre lies in one are
    /// blocked (the vehicles themselves pass through them; the plans keep them out).
    pub obstacles: Vec<[f64; 4]>,
    /// A received plan older than this (since its beacon was sent) is no longer used.
    #[serde(rename = "plan_timeout_s", serialize_with = "crate::engine::serialize_secs")]
    pub plan_timeout: SimTime,
    /// What a follower does once its plan has brought it to its goal.
    pub on_arrival: OnArrival,
}

impl PlannerSpec {
    /// Whether the plans keep a communication constraint π.
    pub fn has_pi(&self) -> bool {
        self.pi_m.is_some() || self.pi == PiKind::Channel
    }
}

/// What the planner's π_kl is (`planner.pi`).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
#[serde(rename_all = "kebab-case")]
pub enum PiKind {
    /// A distance, `planner.pi_m` (the paper's).
    Distance,
    /// The channel's reach: the mean SNR of the link at the plan's positions and depths.
    Channel,
}

/// A planned follower's law once its plan has ended at its goal.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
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
    #[serde(rename = "duration_s", serialize_with = "crate::engine::serialize_secs")]
    pub duration: SimTime,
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
    #[serde(rename = "physics_dt_s", serialize_with = "crate::engine::serialize_secs")]
    pub physics_dt: SimTime,
    #[serde(rename = "sample_period_s", serialize_with = "crate::engine::serialize_secs")]
    pub sample_period: SimTime,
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
    /// Vehicles move in depth (`vehicle.heave_time_constant_s`); none: each keeps its depth.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth: Option<DepthSpec>,
}

impl Scenario {
    pub fn offset(&self, k: usize) -> Vector2<f64> {
        Vector2::from(self.agents[k].offset)
    }

    /// The depth agent k should be at at `t_s`: the leader's reference depth (its start depth
    /// if the reference has none) plus k's depth offset.
    pub fn desired_depth(&self, k: usize, t_s: f64) -> f64 {
        let leader = match (self.leader.altitude_m, &self.ocean) {
            (Some(h), Some(o)) => {
                let p = self.leader.reference.at(t_s).pos;
                o.floor_at(p.x, p.y) - h
            }
            _ => self
                .leader
                .reference
                .depth_at(t_s)
                .unwrap_or(self.agents[0].depth_m),
        };
        leader + self.agents[k].depth_offset_m
    }

    /// SHA-256 of the resolved configuration (as canonical JSON), for the manifest.
    pub fn config_hash(&self) -> String {
        use sha2::{Digest, Sha256};
        let json = serde_json::to_string(self).expect("a scenario always serializes");
        let digest = Sha256::digest(json.as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }
}
