//! Depth as a state inside a run (issue 49, ARCHITECTURE.md §3): each vehicle's depth
//! autopilot (`vehicle::Heave`), the depth its controller commands, and its pressure sensor.
//!
//! The horizontal law stays Eq. 27 (with Eq. 25's potential in three dimensions, through
//! each view's `dz`). In depth, a pressure sensor measures a vehicle's own depth directly
//! (`estimator.depth_noise_m`), so Eq. 16 has nothing to estimate there: the estimate of a
//! vehicle's position is (Eq. 16's x̂, ŷ, its depth reading). Beacons carry the reading and
//! the depth rate. Follower k commands the consensus depth of the neighbours it uses, led by
//! their rates over the autopilot's time constant T (as Eq. 27's γ term leads by the
//! neighbours' velocities): z_c = mean_l (ẑ_l + T ẇ_l + δz_k − δz_l)
//! (`control::consensus_depth`), ẑ_l brought to now by its rate where the estimator
//! time-aligns, plus T times the potential's push in depth. The
//! leader commands its reference's depth T ahead, z_ref(t + T), which a first-order
//! autopilot follows without lag on a steady dive. A follower that uses no one holds its
//! command. At a consensus fixed point (everyone at its slot depth, at rest) z_c = z and
//! nobody moves.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::World;
use crate::control;
use crate::engine::SimTime;
use crate::scenario::{DepthSpec, Scenario};
use crate::seed::stream;

/// Every vehicle's depth channel.
pub(super) struct Depths {
    spec: DepthSpec,
    /// Each vehicle's depth now, m (the link layer holds a copy for the paths).
    pub z: Vec<f64>,
    /// The held depth command z_c, m (within the depth limits).
    pub command: Vec<f64>,
    /// ż over the last physics step, m/s.
    pub rate: Vec<f64>,
    /// Each vehicle's pressure sensor noise, a stream of its own (runs in the plane draw
    /// nothing from it).
    noise: Vec<ChaCha8Rng>,
}

impl Depths {
    pub fn new(sc: &Scenario) -> Option<Depths> {
        let spec = sc.depth?;
        let z: Vec<f64> = sc.agents.iter().map(|a| a.depth_m).collect();
        Some(Depths {
            spec,
            command: z.clone(),
            rate: vec![0.0; z.len()],
            noise: (0..z.len() as u64)
                .map(|k| stream(sc.seed, "depth-noise", k))
                .collect(),
            z,
        })
    }

    /// Agent k's depth reading now.
    pub fn reading(&mut self, k: usize) -> f64 {
        let sigma = self.spec.noise_m;
        if sigma > 0.0 {
            let n: f64 = self.noise[k].sample(StandardNormal);
            self.z[k] + sigma * n
        } else {
            self.z[k]
        }
    }

    /// Every vehicle `dt` seconds on towards its held command (agents `first..`).
    fn step(&mut self, first: usize, dt: f64) {
        for k in first..self.z.len() {
            let z = self.spec.heave.step(self.z[k], self.command[k], dt);
            self.rate[k] = (z - self.z[k]) / dt;
            self.z[k] = z;
        }
    }
}

impl World<'_> {
    /// After the vehicles' physics step: every depth moved (a virtual leader is at its
    /// reference's), and the link layer's copy refreshed.
    pub(super) fn step_depths(&mut self, now: SimTime) {
        let sc = self.sc;
        let Some(d) = &mut self.depth else {
            return;
        };
        let first = sc.leader.is_virtual as usize;
        if first == 1 {
            let t = now.as_secs_f64();
            let (z, dt) = (sc.desired_depth(0, t), sc.physics_dt.as_secs_f64());
            d.rate[0] = (z - d.z[0]) / dt;
            d.z[0] = z;
        }
        d.step(first, sc.physics_dt.as_secs_f64());
        self.link.depths.copy_from_slice(&d.z);
    }

    /// Fills the views' `dz` (k's reading less each neighbour's, brought to now) for Eq. 25 in
    /// three dimensions, and returns the depth k is to command before the potential's push:
    /// the led consensus depth of the neighbours it uses (the leader: its reference's, T
    /// ahead), or none if it uses no one.
    pub(super) fn depth_views(&mut self, now: SimTime, k: usize) -> Option<Option<f64>> {
        let sc = self.sc;
        let d = self.depth.as_mut()?;
        let t = d.spec.heave.time_constant_s;
        let own = d.reading(k);
        let heard = &self.agents[k].heard;
        let mut used = Vec::new();
        for (v, &l) in self.perception.views.iter_mut().zip(&self.perception.view_from) {
            let Ok(i) = heard.binary_search_by_key(&l, |h| h.from) else {
                continue;
            };
            let h = &heard[i];
            let Some((z, w)) = h.depth() else {
                continue;
            };
            let age = if sc.estimator.time_align {
                now.saturating_sub(h.sent).as_secs_f64()
            } else {
                0.0
            };
            let z = z + w * age;
            v.dz = own - z;
            if v.used {
                used.push((z, w, sc.agents[l].depth_offset_m));
            }
        }
        Some(match k {
            0 => Some(sc.desired_depth(0, now.as_secs_f64() + t)),
            _ => control::consensus_depth(sc.agents[k].depth_offset_m, t, used.into_iter()),
        })
    }

    /// The depth a feature (a plan in depth layers) has k command now: its depth T ahead, which
    /// a first-order autopilot follows without lag on a steady climb.
    pub(super) fn planned_depth(&self, k: usize, now: SimTime) -> Option<f64> {
        let lead = self.depth.as_ref()?.spec.heave.time_constant_s;
        let at = now + SimTime::from_secs_f64(lead);
        self.features.iter().find_map(|f| f.depth_reference(k, at))
    }

    /// Holds k's depth command after its controller update: `target` from
    /// [`World::depth_views`] (k's last command if none) plus T · `climb`, the potential's
    /// push in depth from the command made with those views, within the depth limits.
    pub(super) fn command_depth(&mut self, k: usize, target: Option<f64>, climb: f64) {
        let Some(d) = &mut self.depth else {
            return;
        };
        let heave = &d.spec.heave;
        let base = target.unwrap_or(d.command[k]);
        d.command[k] = heave.limit(base + heave.time_constant_s * climb);
    }
}

#[cfg(test)]
mod tests {
    use crate::metrics::MemorySink;
    use crate::scenario::bundled;
    use crate::sim::run;

    /// The bundled depth formation: the leader dives from 30 m to 60 m along its path and
    /// the followers, starting at 20–70 m, end at their slots' depths (within 0.5 m), having
    /// moved only through what they heard.
    #[test]
    fn followers_reach_their_slot_depths_through_what_they_hear() {
        let sc = bundled("depth-formation.toml", &[]);
        let mut sink = MemorySink::default();
        let out = run(&sc, &mut sink);
        assert!(out.summary.status.is_ok(), "{:?}", out.summary.status);
        let end = sink.agents.iter().filter(|s| s.t_s == sc.duration.as_secs_f64());
        let mut seen = 0;
        for s in end {
            let (z, want) = s.depth.expect("a run in depth samples depths");
            assert!((want - sc.desired_depth(s.agent, s.t_s)).abs() < 1e-12);
            assert!((z - want).abs() < 0.5, "agent {}: {z} m, wants {want} m", s.agent);
            seen += 1;
        }
        assert_eq!(seen, sc.agents.len());
    }

    /// Without a channel nobody hears the leader: followers hold their start depths while
    /// the leader dives.
    #[test]
    fn a_follower_that_hears_no_one_holds_its_depth() {
        let sc = bundled(
            "depth-formation.toml",
            &["channel.range_m=0.001", "duration_s=60"],
        );
        let mut sink = MemorySink::default();
        run(&sc, &mut sink);
        let last = sink.agents.iter().rev().find(|s| s.agent == 2).unwrap();
        assert_eq!(last.depth.unwrap().0, sc.agents[2].depth_m);
        let leader = sink.agents.iter().rev().find(|s| s.agent == 0).unwrap();
        assert!(leader.depth.unwrap().0 > sc.agents[0].depth_m + 10.0);
    }
}
