//! DPC inside the run (ARCHITECTURE.md §7): rounds on a schedule in which each agent replans from its
//! estimated position, best-responding to the latest plans it has *received*; plans travel in
//! beacons, so a lost packet means a stale plan. The controller then tracks the agent's own
//! plan.
//!
//! Turns follow a schedule every agent knows (agent k at k/n of each round), so an agent can
//! tell whether it holds the plan each agent it is bound to (its π pairs, everyone in a
//! connected team) made at that agent's last turn before its own; if not, its turn waits
//! for it, up to `planner.plan_wait_s` (issue 49: a plan made against a neighbour's replaced
//! plan is how a lossless run broke π). Waits point back in the schedule only, so two agents
//! never wait for each other. The pair weights grow by the offline planner's rule
//! (`planner::weight_step`).

use std::collections::HashMap;

use crate::acoustic::mean_snr::MeanSnr;
use crate::control::{RefPoint, V2};
use crate::engine::{Scheduler, SimTime};
use crate::metrics::{FeatureColumn, PlanPoint, Sink, Summary, Value};
use crate::planner::{self, Cell, Job, PlannerKind, Problem, Reservations, Searcher};
use crate::scenario::{OnArrival, PiKind, PlannerSpec, Scenario};

use super::Event;
use super::feature::{Cx, Feature, FeatureId, Registration};
use super::payload::{Payload, SharedPlan};
use super::perception::{Heard, Perception};

/// Its summary column (after `leader_accel_max_mps2`): the time during which the true
/// positions broke the planner's communication constraint π (a bound pair farther apart, or
/// a connected team's range graph split); NaN without π.
pub(super) const REGISTRATION: Registration = Registration {
    columns: &[FeatureColumn {
        name: "pi_broken_s",
        after: "leader_accel_max_mps2",
        absent: Value::Real(f64::NAN),
    }],
    build: |sc, id| {
        sc.planner
            .as_ref()
            .map(|ps| Box::new(Planning::new(sc, ps, id)) as Box<dyn Feature>)
    },
};

/// Its events: round 0 (the team's plan before launch), and agent k's turn as `what` = k.
const ROUND: u32 = u32::MAX;

/// Planning state of a run.
pub struct Planning {
    job: Job,
    kind: PlannerKind,
    goals: Vec<V2>,
    horizon_steps: usize,
    searcher: Searcher,
    table: Reservations,
    /// Each agent's own current plan.
    own: Vec<SharedPlan>,
    /// Each agent's local pair weights w_kl, grown when its plan and l's latest violate,
    /// and for how many of its turns in a row the pair has been violated.
    weights: Vec<HashMap<usize, (f64, u32)>>,
    /// Each agent's next turn in the schedule (its turn may wait past it).
    due: Vec<SimTime>,
    /// Whom each agent is bound to by π.
    partners: Vec<Vec<usize>>,
    /// How long a turn may wait for the partners' newest plans.
    plan_wait: SimTime,
    /// How often a waiting turn looks again: a physics step.
    poll: SimTime,
    /// Followers whose plan has brought them to their goal, with `on_arrival = "formation"`
    /// (they then hold the formation by Eq. 27).
    in_formation: Vec<bool>,
    on_arrival: OnArrival,
    /// Received plans older than this are not used.
    plan_timeout: SimTime,
    /// Each agent takes a turn this often.
    round_period: SimTime,
    /// π in metres, if the run has a communication constraint as a distance.
    pi_m: Option<f64>,
    /// π by the channel: its mean SNR and the SNR a bound pair needs, dB.
    pi_snr: Option<(MeanSnr, f64)>,
    /// Each agent's goal depth (its slot's at the leader's end), for plans in depth layers.
    goal_depths: Vec<f64>,
    /// The time the true positions have broken π so far.
    pi_broken_s: f64,
    id: FeatureId,
}

impl Planning {
    pub fn new(sc: &Scenario, ps: &PlannerSpec, id: FeatureId) -> Planning {
        let job = crate::scenario::planning_job(sc, ps);
        let n = sc.agents.len();
        let bound =
            |k: usize, l: usize| job.problem.connected || job.problem.contact.contains(&(k.min(l), k.max(l)));
        let partners = (0..n)
            .map(|k| {
                (0..n)
                    .filter(|&l| l != k && ps.has_pi() && ps.kind.uses_plans() && bound(k, l))
                    .collect()
            })
            .collect();
        let own = job
            .problem
            .tasks
            .iter()
            .map(|t| SharedPlan::new(vec![t.start], SimTime::ZERO, V2::zeros(), t.goal))
            .collect();
        Planning {
            goals: crate::scenario::goals(&sc.agents, &sc.leader.reference)
                .into_iter()
                .map(V2::from)
                .collect(),
            horizon_steps: (ps.horizon.as_secs_f64() / ps.step_s()).ceil().max(1.0) as usize,
            kind: ps.kind,
            job,
            searcher: Searcher::default(),
            table: Reservations::default(),
            own,
            weights: vec![HashMap::new(); n],
            due: vec![SimTime::ZERO; n],
            partners,
            plan_wait: ps.plan_wait,
            poll: sc.physics_dt,
            in_formation: vec![false; n],
            on_arrival: ps.on_arrival,
            plan_timeout: ps.plan_timeout,
            round_period: ps.round_period,
            pi_m: ps.pi_m,
            pi_snr: (ps.pi == PiKind::Channel).then(|| {
                let (layers, _) = crate::scenario::plan_layers(sc, ps);
                let deepest = layers
                    .iter()
                    .chain(sc.depth.as_ref().map(|d| &d.heave.max_depth_m))
                    .copied();
                let snr = MeanSnr::new(&sc.channel, sc.ocean.as_ref(), deepest.fold(0.0, f64::max));
                (snr.expect("planner.pi checked at load"), ps.pi_snr_db)
            }),
            goal_depths: (0..n).map(|k| sc.desired_depth(k, 1e12)).collect(),
            pi_broken_s: 0.0,
            id,
        }
    }

    /// Whether follower k has handed over from its plan to the formation law.
    fn in_formation(&self, k: usize) -> bool {
        self.in_formation[k]
    }

    /// With `on_arrival = "formation"`, follower k hands over (for good) once its plan has
    /// ended at its goal by `now`.
    fn note_arrival(&mut self, k: usize, now: SimTime) {
        if k == 0 || self.on_arrival != OnArrival::Formation || self.in_formation[k] {
            return;
        }
        self.in_formation[k] = self.arrived(&self.own[k], now);
    }

    /// Whether `plan` has ended at its agent's goal by `now`.
    fn arrived(&self, plan: &SharedPlan, now: SimTime) -> bool {
        let ends = plan.start.as_secs_f64() + (plan.cells.len() - 1) as f64 * self.job.step_s;
        plan.at_goal_from < plan.cells.len() && now.as_secs_f64() >= ends
    }

    /// Whether the true `positions` and `depths` break the communication constraint: a bound
    /// pair farther apart than π (through depth where plans are made in depth layers) or,
    /// with π by the channel, whose link's mean SNR is below `planner.pi_snr_db`; or (for a
    /// connected team) a range graph within π that falls apart; never without a constraint.
    fn pi_broken(&self, positions: &[V2], depths: &[f64]) -> bool {
        let layered = self.job.map.layers() > 1;
        let broken = |k: usize, l: usize| {
            let r = (positions[k] - positions[l]).norm();
            match (&self.pi_snr, self.pi_m) {
                (Some((snr, need)), _) => snr.snr_db(r, depths[k], depths[l]) < *need,
                (None, Some(pi)) if layered => (r * r + (depths[k] - depths[l]).powi(2)).sqrt() > pi,
                (None, Some(pi)) => r > pi,
                (None, None) => false,
            }
        };
        if !self.job.problem.connected {
            return self.job.problem.contact.iter().any(|&(k, l)| broken(k, l));
        }
        // Connected: grow the component of agent 0 over links within π.
        let n = positions.len();
        let mut reached = vec![false; n];
        let mut stack = vec![0];
        reached[0] = true;
        while let Some(k) = stack.pop() {
            for (l, r) in reached.iter_mut().enumerate() {
                if !*r && !broken(k, l) {
                    *r = true;
                    stack.push(l);
                }
            }
        }
        reached.contains(&false)
    }

    /// Agent k's depth on its plan at `at`, where plans are made in depth layers: its
    /// cells' layer depths, linear between steps, its goal depth from the step it reaches its
    /// goal for good.
    fn plan_depth(&self, k: usize, at: SimTime) -> Option<f64> {
        if !self.job.map.climb || self.in_formation(k) {
            return None;
        }
        let p = &self.own[k];
        let depth = |i: usize| {
            let i = i.min(p.cells.len() - 1);
            match i >= p.at_goal_from {
                true => self.goal_depths[k],
                false => self.job.map.z(p.cells[i]) * self.job.map.cell_m,
            }
        };
        let s = at.saturating_sub(p.start).as_secs_f64() / self.job.step_s;
        let i = s.floor() as usize;
        Some(depth(i) + (depth(i + 1) - depth(i)) * (s - s.floor()))
    }

    fn centre(&self, c: Cell) -> V2 {
        let (x, y) = self.job.map.xy(c);
        V2::new(
            self.job.origin[0] + x as f64 * self.job.map.cell_m,
            self.job.origin[1] + y as f64 * self.job.map.cell_m,
        )
    }

    /// Where agent k's plan is `step` steps in: cell centres, except that step 0 is where the
    /// plan was made from and a plan that ends at the goal is at the exact goal from the step
    /// it reaches the goal's cell for good.
    fn point(&self, k: usize, plan: &SharedPlan, step: usize) -> V2 {
        let cells = &plan.cells;
        let i = step.min(cells.len() - 1);
        if i >= plan.at_goal_from {
            self.goals[k]
        } else if i == 0 {
            plan.from
        } else {
            self.centre(cells[i])
        }
    }

    /// Agent k's reference on its own plan at `now`: position and velocity.
    fn plan_reference(&self, k: usize, now: SimTime) -> (V2, V2) {
        let p = &self.own[k];
        let s = now.saturating_sub(p.start).as_secs_f64() / self.job.step_s;
        let i = s.floor() as usize;
        let f = s - s.floor();
        let (a, b) = (self.point(k, p, i), self.point(k, p, i + 1));
        let vel = if i + 1 < p.cells.len() {
            (b - a) / self.job.step_s
        } else {
            V2::zeros()
        };
        (a + (b - a) * f, vel)
    }

    /// A received plan as it stands at `now`: the steps still ahead, up to the horizon, less
    /// the steps it only waits at its last cell (a path is read as staying there past its
    /// end): an answer to plans that end at their goals ends at its own, instead of waiting
    /// there as long as they do (and they, answering it, as long as it, which then never
    /// ends and never shows arrival).
    fn shifted(&self, plan: &SharedPlan, now: SimTime) -> Vec<Cell> {
        let elapsed = (now.saturating_sub(plan.start).as_secs_f64() / self.job.step_s).round() as usize;
        let from = elapsed.min(plan.cells.len() - 1);
        let mut to = (from + self.horizon_steps).min(plan.cells.len());
        while to - from > 1 && plan.cells[to - 1] == plan.cells[to - 2] {
            to -= 1;
        }
        plan.cells[from..to].to_vec()
    }

    /// One round for agent k at `now`, from its estimate `est`, given the plans it has
    /// received (agent → plan). Round 0 and the independent planner plan alone.
    /// Round 0, before the agents set off: the plan of the whole team, made as the planner
    /// makes it offline (DPC's iterations with every path known, as on deck before launch),
    /// from the known starts; each agent's step 0 is its estimate `ests[k]`.
    fn plan_together(&mut self, ests: &[V2]) {
        let plan = planner::plan(&self.job.map, &self.job.problem, self.kind);
        for (k, path) in plan.paths.into_iter().enumerate() {
            self.own[k] = SharedPlan::new(path, SimTime::ZERO, ests[k], self.job.problem.tasks[k].goal);
        }
    }

    /// A follower that has handed over to the formation law keeps its last plan, which shows
    /// the others that it has arrived.
    fn replan(&mut self, k: usize, now: SimTime, est: V2, depth: f64, received: &[(usize, SharedPlan)]) {
        if self.in_formation[k] {
            return;
        }
        let n = self.own.len();
        // An agent pushed into an obstacle plans its way out from the nearest free cell.
        let map = &self.job.map;
        let layer = match map.climb {
            true => map.nearest_layer(depth),
            false => map.layer(self.job.problem.tasks[k].start),
        };
        let near = map.nearest_cell(self.job.origin, [est.x, est.y]) + layer * map.plane();
        let start = self.job.map.nearest_free(near).unwrap_or(near);
        let goal = self.job.problem.tasks[k].goal;
        let mut paths: Vec<Vec<Cell>> = vec![vec![start]; n];
        let mut weights = Vec::new();
        if self.kind.uses_plans() {
            let mine = self.shifted(&self.own[k], now);
            paths[k] = mine;
            for (l, plan) in received {
                paths[*l] = self.shifted(plan, now);
            }
            // Eq. 31, locally, by the offline planner's rule: a pair still violated by the
            // plans k knows gets heavier, faster the more of k's turns in a row it stays so.
            for (l, _) in received {
                let (w, streak) = self.weights[k].entry(*l).or_insert((0.0, 0));
                match pair_violation(&self.job, k, *l, &paths[k], &paths[*l]) {
                    Some(v) => {
                        *streak += 1;
                        *w += planner::weight_step(self.job.problem.weight_step, *streak, &v);
                    }
                    None => *streak = 0,
                }
                let hard = self.kind == PlannerKind::Prioritized && *l < k;
                weights.push((*l, if hard { f64::INFINITY } else { *w }));
            }
        }
        // Hard constraints (prioritized) can leave no path: then plan alone.
        let path = self
            .respond(k, start, goal, &paths, weights)
            .or_else(|| self.respond(k, start, goal, &paths, Vec::new()))
            .unwrap_or_else(|| vec![start]);
        self.own[k] = SharedPlan::new(path, now, est, goal);
    }

    fn respond(
        &mut self,
        k: usize,
        start: Cell,
        goal: Cell,
        paths: &[Vec<Cell>],
        weights: Vec<(usize, f64)>,
    ) -> Option<Vec<Cell>> {
        planner::respond(
            &self.job.map,
            &self.job.problem,
            &mut self.searcher,
            &mut self.table,
            k,
            start,
            goal,
            paths,
            weights,
        )
    }

    /// World coordinates of every step of agent k's current plan, with absolute times.
    fn plan_points(&self, k: usize) -> Vec<(f64, V2)> {
        let p = &self.own[k];
        (0..p.cells.len())
            .map(|i| {
                (
                    p.start.as_secs_f64() + i as f64 * self.job.step_s,
                    self.point(k, p, i),
                )
            })
            .collect()
    }

    /// Agent k's plan as made at `now`, into plan.csv (with each step's depth, in layers).
    fn record(&self, k: usize, now: SimTime, sink: &mut dyn Sink) {
        let plan = &self.own[k];
        for (step, (t_s, p)) in self.plan_points(k).into_iter().enumerate() {
            let depth_m = match step >= plan.at_goal_from && self.job.map.climb {
                true => Some(self.goal_depths[k]),
                false => self.job.depth_m(plan.cells[step]),
            };
            sink.plan_point(&PlanPoint {
                round_t_s: now.as_secs_f64(),
                agent: k,
                step,
                t_s,
                x_m: p.x,
                y_m: p.y,
                depth_m,
            });
        }
    }

    /// Round 0: the team's plan, made together before launch. Then each agent takes its
    /// turn in every round, agent k at k/n of the round period, so that (as in the paper's
    /// Gauss–Seidel iteration) it answers plans its neighbours made since its own last turn,
    /// not plans everyone replaces at the same instant.
    fn round(&mut self, cx: &mut Cx<'_>) {
        let n = cx.agents.len();
        let ests: Vec<V2> = cx.agents.iter().map(|a| a.est).collect();
        self.plan_together(&ests);
        for k in 0..n {
            self.record(k, cx.now, cx.sink);
        }
        cx.recontrol.extend(0..n);
        for k in 0..n {
            let at = cx.now
                + SimTime::from_secs_f64(self.round_period.as_secs_f64() * (1.0 + k as f64 / n as f64));
            self.due[k] = at;
            cx.sched.schedule(at, self.id.event(k as u32));
        }
    }

    /// Whether agent k's turn due now must wait for the plan of a partner: the plan that
    /// partner made at its last turn due before k's (round 0's if none), not yet received. A
    /// partner whose received plan shows it arrived plans no more: it is not waited for.
    fn waits(&self, k: usize, now: SimTime, received: &[(usize, SharedPlan)]) -> bool {
        let due = self.due[k];
        let arrived = |l: usize| {
            received
                .iter()
                .any(|(from, p)| *from == l && self.arrived(p, now))
        };
        self.partners[k].iter().filter(|&&l| !arrived(l)).any(|&l| {
            // l's due turn is the one it has not taken yet; before k's, k waits for it.
            let before = if self.due[l] < due {
                self.due[l]
            } else {
                self.due[l].saturating_sub(self.round_period)
            };
            let first = self.round_period; // every agent's first turn is after one period
            let needed = if before < first { SimTime::ZERO } else { before };
            !received.iter().any(|(from, p)| *from == l && p.start >= needed)
        })
    }

    /// Agent k replans from its estimate against the plans it has received, and its
    /// controller picks up the new plan at once; its next turn is a round period later.
    fn turn(&mut self, k: usize, cx: &mut Cx<'_>) {
        let now = cx.now;
        let received: Vec<(usize, SharedPlan)> = cx.agents[k]
            .heard
            .iter()
            .filter(|h| now.saturating_sub(h.sent) <= self.plan_timeout)
            .filter_map(|h| h.plan().map(|p| (h.from, p.clone())))
            .collect();
        if now < self.due[k] + self.plan_wait && self.waits(k, now, &received) {
            cx.sched.schedule_in(self.poll, self.id.event(k as u32));
            return;
        }
        self.replan(k, now, cx.agents[k].est, cx.depths[k], &received);
        self.record(k, now, cx.sink);
        cx.recontrol.push(k);
        self.due[k] = self.due[k] + self.round_period;
        cx.sched.schedule(self.due[k], self.id.event(k as u32));
    }
}

impl Feature for Planning {
    fn start(&self, _sc: &Scenario, sched: &mut Scheduler<Event>) {
        sched.schedule(SimTime::ZERO, self.id.event(ROUND));
    }

    fn handle(&mut self, what: u32, cx: &mut Cx<'_>) {
        match what {
            ROUND => self.round(cx),
            agent => self.turn(agent as usize, cx),
        }
    }

    /// Adds the physics step to the time π is broken, if it is.
    fn after_step(&mut self, cx: &mut Cx<'_>) {
        if self.pi_m.is_none() && self.pi_snr.is_none() {
            return;
        }
        let positions: Vec<V2> = cx.agents.iter().map(|a| a.state.position()).collect();
        if self.pi_broken(&positions, cx.depths) {
            self.pi_broken_s += cx.sc.physics_dt.as_secs_f64();
        }
    }

    fn before_control(&mut self, k: usize, now: SimTime) {
        self.note_arrival(k, now);
    }

    fn shapes_views(&self) -> bool {
        true
    }

    /// Agents on their way use no one; followers in formation use Eq. 27.
    fn listens(&self, k: usize) -> bool {
        self.in_formation(k)
    }

    /// Eq. 27 after a plan with the neighbours that have arrived too, as their latest plans
    /// show: one still on its way would drag k out of its slot.
    fn narrow(&self, k: usize, now: SimTime, heard: &[Heard], p: &mut Perception) {
        if !self.in_formation(k) {
            return;
        }
        for (v, &l) in p.views.iter_mut().zip(&p.view_from).filter(|(v, _)| v.used) {
            let plan = heard
                .binary_search_by_key(&l, |h| h.from)
                .ok()
                .and_then(|i| heard[i].plan());
            v.used = plan.is_some_and(|plan| self.arrived(plan, now));
        }
    }

    fn reference(&self, _sc: &Scenario, k: usize, now: SimTime) -> Option<RefPoint> {
        (!self.in_formation(k)).then(|| {
            let (pos, vel) = self.plan_reference(k, now);
            RefPoint {
                pos,
                vel,
                acc: V2::zeros(),
            }
        })
    }

    fn depth_reference(&self, k: usize, at: SimTime) -> Option<f64> {
        self.plan_depth(k, at)
    }

    fn carry(&self, k: usize, c: &mut Payload) {
        c.plan = Some(self.own[k].clone());
    }

    fn fill(&self, s: &mut Summary) {
        if self.pi_m.is_some() || self.pi_snr.is_some() {
            s.set_feature("pi_broken_s", Value::Real(self.pi_broken_s));
        }
    }
}

/// How the plans of k and l violate their pairwise constraints, if they do.
fn pair_violation(job: &Job, k: usize, l: usize, pk: &[Cell], pl: &[Cell]) -> Option<planner::PairViolation> {
    let contact = job.problem.contact.contains(&(k.min(l), k.max(l)));
    let pair = Problem {
        tasks: vec![job.problem.tasks[k], job.problem.tasks[l]],
        contact: if contact { vec![(0, 1)] } else { vec![] },
        ..job.problem.clone()
    };
    planner::violations(&job.map, &pair, &[pk.to_vec(), pl.to_vec()]).remove(&(0, 1))
}
