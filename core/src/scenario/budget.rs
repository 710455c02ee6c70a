//! What a run will cost, estimated from the scenario before anything is built, so that a run
//! that would take days or exhaust memory is refused with the estimate and the key to raise
//! (`limits.max_events`, `limits.max_memory_gb`) instead of being started.
//!
//! The estimate is an upper-bound-minded count, not a prediction: every agent beacons every
//! `beacon.period_s` over the run (which lasts whole physics steps), and each beacon reaches
//! the agents within the channel's reach at the starting density (all of them when the reach
//! is unlimited or the swarm is smaller than it). Each reception is an event, and while in
//! the air (airtime plus the longest propagation delay) it holds a record; with `links.csv`
//! every delivery's latency is kept until the end.

use super::Scenario;

/// The default budget: about an hour of events at the measured 3–5 M events/s of the scale
/// benches (docs/performance.md), and 8 GiB of memory (a third of the machines the project
/// runs on).
pub const DEFAULT_MAX_EVENTS: f64 = 1e10;
pub const DEFAULT_MAX_MEMORY_GB: f64 = 8.0;

/// Bytes a reception in the air holds (its `DecidedReception` record, or a `Reception` in the slab).
const IN_FLIGHT_BYTES: f64 = 64.0;
/// Bytes per agent beside its neighbour records: its vehicle, estimate, streams and grid slot.
const AGENT_BYTES: f64 = 4096.0;
/// Bytes a neighbour record holds (one per heard neighbour), and a `links.csv` row.
const NEIGHBOUR_BYTES: f64 = 128.0;
/// Bytes a delivery's latency takes until `links.csv` is written (one u64).
const LATENCY_BYTES: f64 = 8.0;

/// A run's estimated size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Agents each beacon reaches.
    pub neighbours: f64,
    pub events: f64,
    pub memory_bytes: f64,
}

/// The estimate for `sc` (see the module's comment).
pub fn estimate(sc: &Scenario) -> Estimate {
    let n = sc.agents.len() as f64;
    let run_s = (sc.duration.as_secs_f64() / sc.physics_dt.as_secs_f64())
        .ceil()
        .max(1.0)
        * sc.physics_dt.as_secs_f64();
    let reach = sc.channel.reach_m();
    let neighbours = if reach.is_finite() {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for a in &sc.agents {
            for i in 0..2 {
                lo[i] = lo[i].min(a.start[i]);
                hi[i] = hi[i].max(a.start[i]);
            }
        }
        let disc = std::f64::consts::PI * reach * reach;
        let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(disc);
        (n * disc / area).min(n - 1.0)
    } else {
        n - 1.0
    }
    .max(0.0);
    let rate_hz = sc.traffic.rate_hz(
        sc.beacon.period.as_secs_f64(),
        sc.agents.len(),
        sc.duration.as_secs_f64(),
    );
    let beacons = n * run_s * rate_hz;
    let receptions = beacons * neighbours;
    let events = beacons + receptions + n * run_s / sc.physics_dt.as_secs_f64();
    let depth = sc.agents.iter().map(|a| a.depth_m.abs()).fold(0.0, f64::max);
    let farthest = if reach.is_finite() { reach } else { 1e5 };
    let delay = farthest.hypot(depth) / sc.channel.sound_speed(depth, depth);
    let in_air = sc.channel.airtime(sc.beacon.bits).as_secs_f64() + delay;
    let in_flight = (n * rate_hz * neighbours * in_air).min(receptions);
    let mut memory = in_flight * IN_FLIGHT_BYTES + n * (AGENT_BYTES + neighbours * NEIGHBOUR_BYTES);
    if sc.links_output {
        memory += receptions * LATENCY_BYTES + n * neighbours * NEIGHBOUR_BYTES;
    }
    Estimate {
        neighbours,
        events,
        memory_bytes: memory,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::bundled;

    #[test]
    fn the_paper_formation_is_a_few_hundred_thousand_events() {
        // 6 agents, 1 Hz beacons heard by the 5 others, 300 s, 0.05 s steps:
        // 6·300 beacons + 5·6·300 receptions + 6·6000 steps = 1800 + 9000 + 36000.
        let e = estimate(&bundled("paper-formation.toml", &[]));
        assert_eq!(e.neighbours, 5.0);
        assert!((e.events - 46_800.0).abs() < 1e-6, "{}", e.events);
    }

    #[test]
    fn a_lattice_hears_its_neighbourhood_not_the_swarm() {
        // scale-1000: a 10 m lattice and a 15 m reach, so about π·15²/10² ≈ 7 neighbours.
        let e = estimate(&bundled("scale-1000.toml", &[]));
        assert!((5.0..9.0).contains(&e.neighbours), "{}", e.neighbours);
        assert!(e.events < DEFAULT_MAX_EVENTS && e.memory_bytes < DEFAULT_MAX_MEMORY_GB * 1e9);
    }
}
