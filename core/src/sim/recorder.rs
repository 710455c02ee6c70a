//! What a run measures as it goes (ARCHITECTURE.md §1): the link-level counts, the latency
//! and age-of-information histograms, the formation and separation trackers, the effective
//! graph's statistics and the integrals of Eq. 14. The handlers add to it; the summary is
//! read from it at the end. It holds no simulation state of its own.

use crate::metrics::{FormationTracker, Histogram, Summary};
use crate::scenario::Scenario;

use super::graph::EffectiveGraph;
use super::separation::Separation;

pub(super) struct Recorder {
    /// Link-level attempts, deliveries and losses by cause (range, channel, collision,
    /// half-duplex, depleted).
    pub sent: u64,
    pub delivered: u64,
    pub lost: crate::acoustic::ByCause<u64>,
    /// Payload bits delivered (headers apart).
    pub delivered_bits: u64,
    /// Packets the MAC refused (`mac = "cw"`: due while another waited).
    pub mac_dropped: u64,
    pub latency: Histogram,
    pub aoi: Histogram,
    pub formation: FormationTracker,
    pub separation: Separation,
    pub safety_violations: u64,
    pub graph: EffectiveGraph,
    /// Eq. 14: J = ½ Σ_k ∫ (e_kᵀ Q e_k + T_kᵀ F T_k) dt, and ∫ Σ ‖T_k‖² dt alone.
    pub control_cost: f64,
    pub control_effort: f64,
    /// The leader's largest acceleration over a physics step.
    pub leader_accel_max: f64,
}

impl Recorder {
    pub fn new(sc: &Scenario) -> Recorder {
        Recorder {
            sent: 0,
            delivered: 0,
            lost: Default::default(),
            delivered_bits: 0,
            mac_dropped: 0,
            latency: Histogram::default(),
            aoi: Histogram::default(),
            formation: FormationTracker::default(),
            separation: Separation::new(sc.metrics.collision_distance_m, sc.controller.avoidance.safe_m),
            safety_violations: 0,
            graph: EffectiveGraph::default(),
            control_cost: 0.0,
            control_effort: 0.0,
            leader_accel_max: 0.0,
        }
    }

    /// Writes what was recorded into the summary; `in_flight` receptions were neither
    /// delivered nor lost, so they leave `packets_sent`. Network-only runs have no vehicles:
    /// their formation, separation and acceleration figures are NaN.
    pub fn fill(&self, sc: &Scenario, in_flight: u64, s: &mut Summary) {
        let vehicles = |x: f64| if sc.network_only { f64::NAN } else { x };
        s.packets_sent = self.sent - in_flight;
        s.packets_delivered = self.delivered;
        s.lost = self.lost;
        s.mac_dropped = self.mac_dropped;
        s.latency_p50_s = self.latency.quantile_s(0.5);
        s.latency_p99_s = self.latency.quantile_s(0.99);
        s.aoi_p50_s = self.aoi.quantile_s(0.5);
        s.aoi_p99_s = self.aoi.quantile_s(0.99);
        s.formation_error_rms_m = vehicles(self.formation.rms());
        s.settle_time_s = vehicles(
            self.formation
                .settle_time(sc.sample_period.as_secs_f64(), sc.metrics.settle_threshold_m),
        );
        s.connected_fraction = self.graph.stats.connected_fraction();
        s.topology_switches = self.graph.stats.switches;
        s.mean_lambda2 = self.graph.stats.mean_lambda2();
        s.min_separation_m = vehicles(self.separation.min_m);
        s.control_cost = self.control_cost;
        s.control_effort = self.control_effort;
        s.collisions = self.separation.collisions();
        s.within_r = self.separation.within_r();
        s.safety_violations = self.safety_violations;
        s.leader_accel_max_mps2 = vehicles(self.leader_accel_max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_reads_what_was_recorded_and_network_runs_have_no_vehicle_figures() {
        let formation = crate::scenario::bundled("paper-formation.toml", &[]);
        let mut r = Recorder::new(&formation);
        (r.sent, r.delivered, r.lost) = (10, 6, crate::acoustic::ByCause([1, 1, 1, 0, 0]));
        r.separation.min_m = 2.5;
        r.leader_accel_max = 0.3;
        let mut s = Summary::default();
        r.fill(&formation, 1, &mut s);
        // 10 attempts, one still in flight: 9 = 6 delivered + 3 lost.
        assert_eq!(
            (s.packets_sent, s.packets_delivered, s.lost),
            (9, 6, crate::acoustic::ByCause([1, 1, 1, 0, 0]))
        );
        assert_eq!((s.min_separation_m, s.leader_accel_max_mps2), (2.5, 0.3));
        let network = crate::scenario::bundled("bench-uan-50.toml", &[]);
        let mut s = Summary::default();
        Recorder::new(&network).fill(&network, 0, &mut s);
        assert!(s.min_separation_m.is_nan() && s.leader_accel_max_mps2.is_nan() && s.settle_time_s.is_nan());
    }
}
