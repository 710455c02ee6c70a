//! An agent's controller step (ARCHITECTURE.md §4): a reception stored as a measurement,
//! the views of its fresh neighbours, Eq. 16's correction, and the formation law's force (Eq.
//! 27) turned into a held actuation.

use super::perception::Heard;
use super::{World, gaussian2};
use crate::control::{self, V2};
use crate::engine::SimTime;
use crate::scenario::ControlInput;

impl World<'_> {
    /// Packet `pid` from `l` reached `k` intact at `now`: measure and store (the caller runs
    /// k's controller).
    pub(super) fn store(&mut self, now: SimTime, k: usize, pid: usize) {
        let p = &self.link.packets[pid];
        let l = p.from as usize;
        let noise = self.sc.estimator.noise_m;
        let true_rel = self.space.positions[l] - self.space.positions[k];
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
            payload: p.payload.clone(),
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
    pub(super) fn build_views(&mut self, now: SimTime, k: usize) {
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
    pub(super) fn estimator_correction(&mut self, now: SimTime, k: usize) -> V2 {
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
    pub(super) fn control(&mut self, now: SimTime, k: usize) {
        let sc = self.sc;
        if k == 0 && sc.leader.is_virtual {
            return;
        }
        let ctl = &sc.controller;
        if k != 0 && self.features.is_empty() && self.perception.memoryless() && self.depth.is_none() {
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
        let depth_target = self
            .depth_views(now, k)
            .map(|consensus| self.planned_depth(k, now).or(consensus));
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
        if let Some(target) = depth_target {
            self.command_depth(k, target, cmd.climb);
        }
    }

    /// Holds the force for k's command; the safety layer counts a clamped pair.
    pub(super) fn actuate(&mut self, k: usize, cmd: control::Command) {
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
}
