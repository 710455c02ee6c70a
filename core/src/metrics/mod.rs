//! What a run measures, and the records the core hands to sinks (ARCHITECTURE.md §8).
//!
//! Owns the accumulation of metrics during a run and the summary row at its end. Records go
//! out through the [`Sink`] trait; this module never formats a file.

mod effects;

pub use effects::{SmallestEffect, censored_at_end, smallest_effect};

use crate::acoustic::{ByCause, Cause};

/// One agent's state at a sample instant: a row of `timeseries.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentSample {
    pub t_s: f64,
    pub agent: usize,
    pub x_m: f64,
    pub y_m: f64,
    pub psi_rad: f64,
    pub u_mps: f64,
    pub v_mps: f64,
    pub r_radps: f64,
    pub xhat_m: f64,
    pub yhat_m: f64,
    /// The agent's desired position η_kd = η_0d(t) + δ_k.
    pub ref_x_m: f64,
    pub ref_y_m: f64,
    /// Where vehicles move in depth: the depth and the desired depth (`depth_m`,
    /// `depth_desired_m`).
    pub depth: Option<(f64, f64)>,
}

/// The effective graph at a sample instant: a row of `topology.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopologySample {
    pub t_s: f64,
    /// Undirected edges {k, l} with a_kl or a_lk = 1.
    pub edges: usize,
    pub components: usize,
    /// λ2 of the symmetrised Laplacian of the effective graph.
    pub lambda2: f64,
    /// Directed a_kl changes since the previous sample.
    pub switches: usize,
}

/// One packet delivered to one receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Delivery {
    pub from: usize,
    pub to: usize,
    pub sent_s: f64,
    pub arrived_s: f64,
}

/// One transmission: a row of `transmissions.csv` (what `scripts/ns3/` replays in ns-3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transmission {
    pub t_s: f64,
    pub agent: usize,
    pub x_m: f64,
    pub y_m: f64,
    pub depth_m: f64,
    /// On the air: payload and MAC header.
    pub bits: u32,
}

/// One packet's arrival at one receiver and its outcome: a row of `receptions.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReceptionRecord {
    pub from: usize,
    pub to: usize,
    pub sent_s: f64,
    pub start_s: f64,
    pub end_s: f64,
    /// RMS multipath delay spread of the arrivals (power-weighted), s: 0 on straight lines.
    pub delay_spread_s: f64,
    /// `None`: delivered.
    pub outcome: Option<crate::acoustic::Cause>,
}

/// One directed link's counters over a run: a row of `links.csv`. Every completed attempt
/// has one outcome: `sent = delivered + Σ lost`; receptions still in the air at the end are
/// `in_flight`, not in `sent`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkRow {
    pub from: usize,
    pub to: usize,
    pub sent: u64,
    pub delivered: u64,
    /// By cause: range, channel, collision, half-duplex, depleted.
    pub lost: ByCause<u64>,
    pub in_flight: u64,
    pub latency_p50_s: f64,
    pub latency_p99_s: f64,
}

/// One modem's energy over a run: a row of `agents.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentEnergy {
    pub agent: usize,
    pub energy_j: f64,
    pub tx_s: f64,
    pub rx_s: f64,
    pub idle_s: f64,
    pub sleep_s: f64,
    /// When its battery ran out (NaN: it did not).
    pub depleted_s: f64,
}

/// One step of one agent's plan, as planned in one DPC round: a row of `plan.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanPoint {
    pub round_t_s: f64,
    pub agent: usize,
    pub step: usize,
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    /// The step's depth, m, for plans made in depth layers (`planner.depth_layers_m`, or π by
    /// the channel at fixed depths); `None` for plans in the plane.
    pub depth_m: Option<f64>,
}

/// Where the core sends records. CSV writers, plots and tests implement it.
pub trait Sink {
    fn agent_sample(&mut self, sample: &AgentSample);
    fn topology_sample(&mut self, sample: &TopologySample);
    /// Every delivery, for traces; most sinks ignore it.
    fn delivery(&mut self, _delivery: &Delivery) {}
    /// Each directed link's totals, once, at the end of the run.
    fn link(&mut self, _row: &LinkRow) {}
    /// Every step of every plan made in a DPC round.
    fn plan_point(&mut self, _p: &PlanPoint) {}
    /// Whether the sink can no longer write: the run then stops (looked at every 4,096
    /// events) instead of going on with its output lost.
    fn failed(&self) -> bool {
        false
    }
    /// Every delivery's latency, once, at the end of the run.
    fn latency(&mut self, _h: &Histogram) {}
    /// Every transmission (`output.transmissions`).
    fn transmission(&mut self, _t: &Transmission) {}
    /// Every reception's outcome (`output.receptions`), in the order they are decided.
    fn reception(&mut self, _r: &ReceptionRecord) {}
    /// Each modem's energy, once per agent, at the end of the run.
    fn energy(&mut self, _e: &AgentEnergy) {}
}

/// A sink that drops everything (benches).
pub struct NullSink;

impl Sink for NullSink {
    fn agent_sample(&mut self, _: &AgentSample) {}
    fn topology_sample(&mut self, _: &TopologySample) {}
}

/// A sink that keeps everything in memory (tests).
#[derive(Default)]
pub struct MemorySink {
    pub agents: Vec<AgentSample>,
    pub topology: Vec<TopologySample>,
    pub deliveries: Vec<Delivery>,
    pub links: Vec<LinkRow>,
    pub energy: Vec<AgentEnergy>,
}

impl Sink for MemorySink {
    fn agent_sample(&mut self, s: &AgentSample) {
        self.agents.push(*s);
    }
    fn topology_sample(&mut self, s: &TopologySample) {
        self.topology.push(*s);
    }
    fn delivery(&mut self, d: &Delivery) {
        self.deliveries.push(*d);
    }
    fn link(&mut self, row: &LinkRow) {
        self.links.push(*row);
    }
    fn energy(&mut self, e: &AgentEnergy) {
        self.energy.push(*e);
    }
}

/// The one-row result of a run: `summary.csv`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    pub scenario: String,
    pub seed: u64,
    pub duration_s: f64,
    pub agents: usize,
    pub events: u64,
    /// Link-level attempts: every (broadcast, other agent) pair, less those still in flight
    /// at the end.
    pub packets_sent: u64,
    pub packets_delivered: u64,
    /// Losses by cause: range, channel, collision, half-duplex, depleted.
    pub lost: ByCause<u64>,
    /// Packets the MAC refused to send (`mac = "cw"`: due while another waited); never
    /// sent, so in no other count.
    pub mac_dropped: u64,
    pub latency_p50_s: f64,
    pub latency_p99_s: f64,
    /// Age of information over every (agent, neighbour heard) pair at every sample.
    pub aoi_p50_s: f64,
    pub aoi_p99_s: f64,
    /// Largest follower distance from its slot relative to the leader's true position, at the end.
    pub formation_error_final_m: f64,
    /// RMS of every follower's slot distance over all samples.
    pub formation_error_rms_m: f64,
    /// Time after which the formation error stays below the threshold (NaN: never).
    pub settle_time_s: f64,
    /// Fraction of samples at which the effective graph is connected.
    pub connected_fraction: f64,
    /// Directed a_kl changes over the run.
    pub topology_switches: u64,
    pub mean_lambda2: f64,
    pub min_separation_m: f64,
    /// Eq. 14's J, and ∫ Σ ‖T_k‖² dt alone.
    pub control_cost: f64,
    pub control_effort: f64,
    pub collisions: u64,
    /// Pairs that came within the design distance r (`controller.safe_distance_m`), counted
    /// as collisions are: the safety the avoidance law (Eq. 25) is designed to keep.
    pub within_r: u64,
    /// Controller updates that found a neighbour inside the avoidance clamp.
    pub safety_violations: u64,
    pub estimation_error_final_m: f64,
    pub leader_goal_error_m: f64,
    /// The leader's largest true acceleration over a physics step, m/s² (Theorem 3 assumes
    /// it stays below the observer's ū0); NaN in network-only runs.
    pub leader_accel_max_mps2: f64,
    /// Every modem's energy over the run, J, and that per payload bit delivered (NaN when
    /// nothing was delivered).
    pub energy_total_j: f64,
    pub energy_per_delivered_bit_j: f64,
    /// How the run ended; the reason in `error` unless ok.
    pub status: RunStatus,
    pub error: String,
    /// The columns the run's features add (every registered feature's, with its absent
    /// values where the run lacks it: `sim::summary_column_names`), and their values.
    pub features: Vec<(FeatureColumn, Value)>,
}

/// A summary column a feature declares: its name, the column of the run's own it comes
/// after (features naming the same one follow in the order they are registered), and its
/// value in a run without the feature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureColumn {
    pub name: &'static str,
    pub after: &'static str,
    pub absent: Value,
}

/// A value in a summary column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    Real(f64),
    Count(u64),
}

impl Value {
    pub fn as_f64(self) -> f64 {
        match self {
            Value::Real(x) => x,
            Value::Count(n) => n as f64,
        }
    }

    fn text(self) -> String {
        match self {
            Value::Real(x) => num(x),
            Value::Count(n) => n.to_string(),
        }
    }
}

/// How a run ended, written as `status` in `summary.csv` and `runs.csv`. The command line
/// maps it to an exit code (`cli::Exit`): ok 0, invalid 2, every other 1.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, strum::EnumString, strum::IntoStaticStr, strum::VariantNames,
)]
#[strum(serialize_all = "snake_case")]
pub enum RunStatus {
    #[default]
    Ok,
    /// A vehicle's state or estimate became non-finite.
    Diverged,
    /// Stopped by the sweep's per-run time limit or an interrupt.
    TimedOut,
    /// An output file could not be written, so the run stopped.
    OutputFailed,
    /// The scenario (with a sweep point's values) was refused at load.
    Invalid,
    /// The run panicked: a bug in shoal (please report it); the sweep goes on.
    Panicked,
}

/// How a run failed; `Display` is the reason `summary.csv` and `runs.csv` write as `error`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("agent {agent} ({name}) diverged: non-finite state at t = {t_s} s")]
    Diverged { agent: usize, name: String, t_s: f64 },
    #[error("stopped at t = {t_s} s: time limit exceeded")]
    TimeLimit { t_s: f64 },
    #[error("stopped at t = {t_s} s: interrupted")]
    Interrupted { t_s: f64 },
    #[error("stopped at t = {t_s} s: an output file could not be written")]
    SinkFailed { t_s: f64 },
    /// A sweep point's scenario was refused at load.
    #[error("{0}")]
    Invalid(crate::error::ConfigError),
    /// The run's files could not be written (the I/O error's text).
    #[error("writing the run's files: {0}")]
    Files(String),
    /// A bug in shoal: the panic's message.
    #[error("the run panicked: {0}")]
    Panicked(String),
}

impl RunError {
    pub fn status(&self) -> RunStatus {
        match self {
            RunError::Diverged { .. } => RunStatus::Diverged,
            RunError::TimeLimit { .. } | RunError::Interrupted { .. } => RunStatus::TimedOut,
            RunError::SinkFailed { .. } | RunError::Files(_) => RunStatus::OutputFailed,
            RunError::Invalid(_) => RunStatus::Invalid,
            RunError::Panicked(_) => RunStatus::Panicked,
        }
    }
}

impl RunStatus {
    /// As `runs.csv` and `summary.csv` write it.
    pub fn as_str(self) -> &'static str {
        self.into()
    }

    pub fn is_ok(self) -> bool {
        self == RunStatus::Ok
    }
}

impl Summary {
    pub fn pdr(&self) -> f64 {
        if self.packets_sent == 0 {
            f64::NAN
        } else {
            self.packets_delivered as f64 / self.packets_sent as f64
        }
    }

    /// Column names in `summary.csv` order for a run whose registered features declare
    /// `features`.
    pub fn column_names(features: &[FeatureColumn]) -> Vec<&'static str> {
        let s = Summary {
            features: features.iter().map(|c| (*c, c.absent)).collect(),
            ..Summary::default()
        };
        s.columns().into_iter().map(|(k, _)| k).collect()
    }

    /// A feature's column, by name: its value (absent in a run without the feature), or
    /// None if no feature declares it.
    pub fn feature(&self, name: &str) -> Option<f64> {
        self.features
            .iter()
            .find(|(c, _)| c.name == name)
            .map(|(_, v)| v.as_f64())
    }

    /// Sets a feature's column (declared in `features`).
    pub fn set_feature(&mut self, name: &str, value: Value) {
        let slot = self.features.iter_mut().find(|(c, _)| c.name == name);
        slot.unwrap_or_else(|| panic!("no feature declares the summary column `{name}`"))
            .1 = value;
    }

    /// Column names and values, in `summary.csv` order: the run's own, each followed by the
    /// features' columns that come after it.
    pub fn columns(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        for (name, value) in self.own_columns() {
            out.push((name, value));
            for (c, v) in self.features.iter().filter(|(c, _)| c.after == name) {
                out.push((c.name, v.text()));
            }
        }
        out
    }

    /// The run's own columns, in `summary.csv` order.
    fn own_columns(&self) -> Vec<(&'static str, String)> {
        vec![
            ("scenario", self.scenario.clone()),
            ("seed", self.seed.to_string()),
            ("duration_s", num(self.duration_s)),
            ("agents", self.agents.to_string()),
            ("events", self.events.to_string()),
            ("packets_sent", self.packets_sent.to_string()),
            ("packets_delivered", self.packets_delivered.to_string()),
            ("pdr", num(self.pdr())),
            ("latency_p50_s", num(self.latency_p50_s)),
            ("latency_p99_s", num(self.latency_p99_s)),
            ("lost_range", self.lost[Cause::Range].to_string()),
            ("lost_channel", self.lost[Cause::Channel].to_string()),
            ("lost_collision", self.lost[Cause::Collision].to_string()),
            ("lost_half_duplex", self.lost[Cause::HalfDuplex].to_string()),
            ("lost_depleted", self.lost[Cause::Depleted].to_string()),
            ("mac_dropped", self.mac_dropped.to_string()),
            ("aoi_p50_s", num(self.aoi_p50_s)),
            ("aoi_p99_s", num(self.aoi_p99_s)),
            ("formation_error_final_m", num(self.formation_error_final_m)),
            ("formation_error_rms_m", num(self.formation_error_rms_m)),
            ("settle_time_s", num(self.settle_time_s)),
            ("connected_fraction", num(self.connected_fraction)),
            ("topology_switches", self.topology_switches.to_string()),
            ("mean_lambda2", num(self.mean_lambda2)),
            ("min_separation_m", num(self.min_separation_m)),
            ("collisions", self.collisions.to_string()),
            ("within_r", self.within_r.to_string()),
            ("control_cost", num(self.control_cost)),
            ("control_effort", num(self.control_effort)),
            ("safety_violations", self.safety_violations.to_string()),
            ("estimation_error_final_m", num(self.estimation_error_final_m)),
            ("leader_goal_error_m", num(self.leader_goal_error_m)),
            ("leader_accel_max_mps2", num(self.leader_accel_max_mps2)),
            ("energy_total_j", num(self.energy_total_j)),
            ("energy_per_delivered_bit_j", num(self.energy_per_delivered_bit_j)),
            ("status", self.status.as_str().to_string()),
            ("error", self.error.clone()),
        ]
    }
}

/// A float for CSV: shortest round-trip form, `nan`/`inf` spelled out, rounded to 1e−9 so
/// summation noise does not show as a difference.
pub fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        let r = (x * 1e9).round() / 1e9;
        if r == 0.0 { "0".into() } else { r.to_string() }
    }
}

/// Durations (latency, age of information) in microseconds, 1 µs to 1 h at 3 significant
/// digits.
#[derive(Clone)]
pub struct Histogram(hdrhistogram::Histogram<u64>);

impl Default for Histogram {
    fn default() -> Self {
        Histogram(
            hdrhistogram::Histogram::new_with_bounds(1, 3_600_000_000, 3).expect("static bounds are valid"),
        )
    }
}

impl Histogram {
    pub fn record(&mut self, seconds: f64) {
        let us = (seconds * 1e6).round().clamp(1.0, 3.6e9) as u64;
        self.0.saturating_record(us);
    }

    /// Records a simulated duration: the same as [`Histogram::record`] of its seconds,
    /// rounded to the µs in integers.
    pub fn record_time(&mut self, t: crate::engine::SimTime) {
        let us = t.as_micros_rounded().clamp(1, 3_600_000_000);
        self.0.saturating_record(us);
    }

    /// Every recorded value (seconds, at the histogram's precision) with its count.
    pub fn recorded(&self) -> Vec<(f64, u64)> {
        self.0
            .iter_recorded()
            .map(|v| (v.value_iterated_to() as f64 / 1e6, v.count_at_value()))
            .collect()
    }

    /// The q-quantile in seconds (NaN when empty).
    pub fn quantile_s(&self, q: f64) -> f64 {
        if self.0.is_empty() {
            f64::NAN
        } else {
            self.0.value_at_quantile(q) as f64 / 1e6
        }
    }
}

/// The integrand of Eq. 14 for one agent: ½ (eᵀ Q e + Tᵀ F T) with diagonal Q and F.
pub fn quadratic_cost(e: [f64; 2], t: [f64; 2], q: [f64; 2], f: [f64; 2]) -> f64 {
    0.5 * (q[0] * e[0] * e[0] + q[1] * e[1] * e[1] + f[0] * t[0] * t[0] + f[1] * t[1] * t[1])
}

/// Accumulates the effective graph over samples.
#[derive(Debug, Default)]
pub struct GraphStats {
    samples: u64,
    connected: u64,
    lambda2_sum: f64,
    pub switches: u64,
}

impl GraphStats {
    pub fn record(&mut self, g: &TopologySample) {
        self.samples += 1;
        self.connected += (g.components == 1) as u64;
        self.lambda2_sum += g.lambda2;
        self.switches += g.switches as u64;
    }

    pub fn connected_fraction(&self) -> f64 {
        self.connected as f64 / self.samples.max(1) as f64
    }

    pub fn mean_lambda2(&self) -> f64 {
        self.lambda2_sum / self.samples.max(1) as f64
    }
}

/// Accumulates the formation error over samples.
#[derive(Debug, Default)]
pub struct FormationTracker {
    sum_sq: f64,
    count: u64,
    last_above: Option<f64>,
    first_sample: Option<f64>,
    pub last_max: f64,
}

impl FormationTracker {
    /// Records one sample's per-follower errors.
    pub fn record(&mut self, t_s: f64, errors: impl Iterator<Item = f64>, threshold: f64) {
        let mut max = 0.0_f64;
        for e in errors {
            self.sum_sq += e * e;
            self.count += 1;
            max = max.max(e);
        }
        self.first_sample.get_or_insert(t_s);
        if max >= threshold {
            self.last_above = Some(t_s);
        }
        self.last_max = max;
    }

    pub fn rms(&self) -> f64 {
        if self.count == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.count as f64).sqrt()
        }
    }

    /// Time of the first sample after the last one above the threshold (NaN if the last
    /// sample is above it, 0 if none ever was).
    pub fn settle_time(&self, sample_period_s: f64, threshold: f64) -> f64 {
        match self.last_above {
            None => self.first_sample.unwrap_or(0.0),
            Some(_) if self.last_max >= threshold => f64::NAN,
            Some(t) => t + sample_period_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settle_time_is_after_the_last_excursion() {
        let mut f = FormationTracker::default();
        for (t, e) in [(0.0, 5.0), (1.0, 0.05), (2.0, 0.2), (3.0, 0.05), (4.0, 0.01)] {
            f.record(t, [e].into_iter(), 0.1);
        }
        assert_eq!(f.settle_time(1.0, 0.1), 3.0);
        f.record(5.0, [0.3].into_iter(), 0.1);
        assert!(f.settle_time(1.0, 0.1).is_nan());
    }

    #[test]
    fn durations_record_as_their_seconds_do() {
        let mut a = Histogram::default();
        let mut b = Histogram::default();
        for ns in [
            0u64,
            1,
            499,
            500,
            1_499,
            1_500,
            999_999_499,
            3_000_000_000_500,
            9_999_999_999_999,
        ] {
            a.record(crate::engine::SimTime(ns).as_secs_f64());
            b.record_time(crate::engine::SimTime(ns));
        }
        assert_eq!(a.recorded(), b.recorded());
    }

    #[test]
    fn latency_quantiles_in_seconds() {
        let mut l = Histogram::default();
        for ms in 1..=100 {
            l.record(ms as f64 / 1000.0);
        }
        assert!((l.quantile_s(0.5) - 0.050).abs() < 1e-4);
        assert!((l.quantile_s(0.99) - 0.099).abs() < 1e-4);
        assert!(Histogram::default().quantile_s(0.5).is_nan());
    }

    #[test]
    fn quadratic_cost_of_constant_error_and_force() {
        // Eq. 14 with e = (3, 4), T = (1, −2), Q = diag(2, 1), F = diag(1, 0.5) over 10 s:
        // ½ (2·9 + 16 + 1 + 0.5·4) · 10 = ½ · 37 · 10 = 185.
        let per_s = quadratic_cost([3.0, 4.0], [1.0, -2.0], [2.0, 1.0], [1.0, 0.5]);
        let j: f64 = (0..1000).map(|_| per_s * 0.01).sum();
        assert!((j - 185.0).abs() < 1e-9, "{j}");
    }

    #[test]
    fn numbers_format_stably() {
        assert_eq!(num(0.1 + 0.2), "0.3");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(f64::NAN), "nan");
    }

    #[test]
    fn a_run_error_gives_its_status_and_the_reason_summary_csv_writes() {
        let e = RunError::Diverged {
            agent: 2,
            name: "AUV2".into(),
            t_s: 1.5,
        };
        assert_eq!(e.status(), RunStatus::Diverged);
        assert_eq!(
            e.to_string(),
            "agent 2 (AUV2) diverged: non-finite state at t = 1.5 s"
        );
        let limit = RunError::TimeLimit { t_s: 3.0 };
        assert_eq!(
            (limit.status(), limit.to_string().as_str()),
            (RunStatus::TimedOut, "stopped at t = 3 s: time limit exceeded")
        );
        assert_eq!(RunError::Interrupted { t_s: 3.0 }.status(), RunStatus::TimedOut);
        assert_eq!(
            RunError::SinkFailed { t_s: 0.5 }.status(),
            RunStatus::OutputFailed
        );
        assert_eq!(
            RunError::Files("disk full".into()).to_string(),
            "writing the run's files: disk full"
        );
        assert_eq!(RunError::Panicked("a bug".into()).status().as_str(), "panicked");
    }
}
