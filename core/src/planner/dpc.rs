//! Distributed Path Consensus (paper Eq. 5–8, 29–33; ARCHITECTURE.md §7) and its baselines.
//!
//! Iteration 0 plans every agent alone. Then, while any pairwise constraint is violated and
//! the iteration cap is not reached: the weight w_kl of every still-violated pair grows by a
//! step (n steps in the n-th iteration in a row of a pair that breaks only a distance), and
//! every agent in a violated pair best-responds to the others' latest paths with the cost
//! c(P) + 2 Σ_l w_kl Σ_t max(0, violation_t) (Eq. 32–33). Constraints per pair and step:
//! a collision (same cell, or a swap), closer than r_safe, or — for pairs that must stay in
//! contact — farther apart than π_kl (Eq. 6, made soft by Eq. 30).

use rustc_hash::FxHashMap as HashMap;

use super::grid::{Cell, GridMap, Task};
use super::others::{ByAgent, Imposed};
pub use super::problem::Problem;
use super::reservations::Reservations;
use super::responses;
use super::search::{Moves, Planned, Searcher, arrival, horizon};
use super::untangle::{around_the_others, give_way, untangle};
pub use super::violations::{PairViolation, infeasible_pairs, spanning_tree, violations};

/// Which planner.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    serde::Serialize,
    strum::EnumString,
    strum::IntoStaticStr,
    strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
#[serde(rename_all = "kebab-case")]
pub enum PlannerKind {
    Dpc,
    /// A* per agent, no coordination.
    Independent,
    /// Agents in index order, each avoiding (as hard constraints) the paths before it.
    Prioritized,
}

impl PlannerKind {
    /// Every planner's name, as `planner.kind` and `--planner` take it.
    pub const NAMES: &'static [&'static str] = <PlannerKind as strum::VariantNames>::VARIANTS;

    pub fn name(self) -> &'static str {
        self.into()
    }

    /// Whether this planner plans against the others' plans (Independent does not, so in a
    /// run it has nothing to wait for).
    pub fn uses_plans(self) -> bool {
        self != PlannerKind::Independent
    }
}

/// Which pairs must stay within π (`--pi-graph`, `planner.pi_graph`).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    serde::Serialize,
    strum::EnumString,
    strum::IntoStaticStr,
    strum::VariantNames,
)]
#[strum(serialize_all = "kebab-case")]
#[serde(rename_all = "kebab-case")]
pub enum PiGraph {
    /// Consecutive agents (k, k + 1): the sparsest graph that keeps the team connected.
    Chain,
    /// The scenario's designed graph and the pinned agents' links to the leader.
    Designed,
    /// The range graph of the whole team stays connected at every step (connected MAPF:
    /// Tateo et al., AAAI 2018; Queffelec et al.), whichever pairs carry it.
    Connected,
}

/// The result of planning.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub paths: Vec<Vec<Cell>>,
    pub iterations: usize,
    /// Every agent ends at its goal and no pair is violated.
    pub solved: bool,
    /// Agents whose path does not end at their goal (a goal walled in, or out of reach
    /// within the search horizon): any one makes the plan unsolved.
    pub unreached: Vec<usize>,
    /// Final pair weights (k < l), for inspection and tests.
    pub weights: HashMap<(usize, usize), f64>,
}

/// Plans every agent with the chosen planner. A plan in which an agent does not end at its
/// goal is never solved, whatever the pairs' violations.
pub fn plan(map: &GridMap, p: &Problem, kind: PlannerKind) -> Plan {
    let mut plan = plan_with(map, p, kind);
    plan.unreached = (p.tasks.iter().zip(&plan.paths))
        .enumerate()
        .filter(|(_, (t, path))| path.last() != Some(&t.goal))
        .map(|(i, _)| i)
        .collect();
    plan.solved &= plan.unreached.is_empty();
    plan
}

fn plan_with(map: &GridMap, p: &Problem, kind: PlannerKind) -> Plan {
    let k = p.tasks.len();
    let mut s = Searcher::default();
    match kind {
        PlannerKind::Independent => Plan {
            paths: p.tasks.iter().map(|t| alone(map, p, &mut s, t)).collect(),
            iterations: 0,
            solved: true,
            unreached: vec![],
            weights: HashMap::default(),
        },
        PlannerKind::Prioritized => {
            let mut paths: Vec<Vec<Cell>> = Vec::with_capacity(k);
            let mut table = Reservations::new(map.cells(), 0..k);
            let mut solved = true;
            for (i, t) in p.tasks.iter().enumerate() {
                let hard = (0..i).map(|l| (l, f64::INFINITY)).collect();
                let c = Imposed::new(map, p, i, &paths, &table, hard);
                let path = match c.answer(&mut s, t) {
                    Some(Planned { path, .. }) => path,
                    None => {
                        solved = false;
                        alone(map, p, &mut s, t)
                    }
                };
                table.add(i, &path);
                paths.push(path);
            }
            let solved = solved && violations(map, p, &paths).is_empty();
            Plan {
                paths,
                iterations: 0,
                solved,
                unreached: vec![],
                weights: HashMap::default(),
            }
        }
        PlannerKind::Dpc => dpc(map, p, s),
    }
}

/// Iteration 0: the agent's shortest path, ignoring everyone (its start if unreachable).
fn alone(map: &GridMap, p: &Problem, s: &mut Searcher, t: &Task) -> Vec<Cell> {
    s.plan(
        map,
        t.start,
        t.goal,
        &p.moves,
        horizon(map, 0),
        &super::search::Alone,
    )
    .map(|x| x.path)
    .unwrap_or_else(|| vec![t.start])
}

fn dpc(map: &GridMap, p: &Problem, s: Searcher) -> Plan {
    let k = p.tasks.len();
    // One searcher per thread of the best responses; the first is this thread's.
    let mut crew: Vec<Searcher> = std::iter::once(s)
        .chain((1..p.threads.max(1)).map(|_| Searcher::default()))
        .collect();
    let mut paths: Vec<Vec<Cell>> = p.tasks.iter().map(|t| alone(map, p, &mut crew[0], t)).collect();
    let mut table = Reservations::of(map.cells(), &paths);
    let shortest: Vec<f64> = paths.iter().map(|q| p.moves.path_cost(map, q)).collect();
    let mut weights: HashMap<(usize, usize), f64> = HashMap::default();
    // Consecutive iterations each pair has collided.
    let mut stalled: HashMap<(usize, usize), u32> = HashMap::default();
    // Consecutive iterations each pair has been violated.
    let mut violated_for: HashMap<(usize, usize), u32> = HashMap::default();
    let mut iterations = 0;
    loop {
        let v = violations(map, p, &paths);
        if v.is_empty() {
            improve(map, p, &mut crew[0], &mut table, &mut paths, &shortest);
            return Plan {
                paths,
                iterations,
                solved: true,
                unreached: vec![],
                weights,
            };
        }
        if iterations == p.max_iterations {
            give_way(map, p, &mut crew[0], &mut table, &mut paths, &v);
            return Plan {
                solved: violations(map, p, &paths).is_empty(),
                paths,
                iterations,
                unreached: vec![],
                weights,
            };
        }
        iterations += 1;
        violated_for.retain(|pair, _| v.contains_key(pair));
        // Eq. 31: only still-violated pairs get heavier (faster the longer they stay so).
        let mut involved = vec![false; k];
        let mut pairs: Vec<(usize, usize)> = v.keys().copied().collect();
        pairs.sort_unstable();
        for &(a, b) in &pairs {
            let streak = violated_for.entry((a, b)).or_insert(0);
            *streak += 1;
            *weights.entry((a, b)).or_insert(0.0) += weight_step(p.weight_step, *streak, &v[&(a, b)]);
            involved[a] = true;
            involved[b] = true;
        }
        // Gauss–Seidel best responses (Eq. 33): each agent sees the others' latest paths.
        let order: Vec<usize> = (0..k).filter(|&i| involved[i]).collect();
        let by_agent = ByAgent::new(k, &weights);
        responses::sweep(map, p, &mut crew, &mut table, &mut paths, &order, &by_agent);
        // A pair that keeps colliding is often a deadlock no single best response can break
        // (a head-on swap in a corridor: one must give way into a pocket while the other
        // passes). After STALL iterations it is untangled.
        for &(a, b) in &pairs {
            let stuck = stalled.entry((a, b)).or_insert(0);
            if v[&(a, b)].collisions == 0 {
                *stuck = 0;
                continue;
            }
            *stuck += 1;
            if *stuck < STALL {
                continue;
            }
            *stuck = 0;
            if let Some(answers) = untangle(map, p, &mut crew[0], &mut table, &paths, (a, b), &by_agent) {
                for (l, q) in answers {
                    table.refile(&mut paths, l, q);
                }
            }
        }
    }
}

/// How much a pair's weight grows (Eq. 31) in the `streak`-th consecutive iteration it is
/// violated. A pair that only breaks π or r_safe gets `step · streak`: where keeping π needs
/// a detour that neither agent takes against the other's fixed path, a constant step lets the
/// weight creep up for dozens of iterations (room-32-32-4, K = 50, before this rule: one pair
/// stayed violated from iteration 15 to 94), while the growing step reaches a needed weight w in about √(2w)
/// of them; penalty methods grow their penalty parameter for the same reason. A colliding
/// pair keeps the constant step: its deadlocks are untangled instead (untangle.rs).
pub fn weight_step(step: f64, streak: u32, v: &PairViolation) -> f64 {
    if v.collisions > 0 {
        step
    } else {
        step * streak as f64
    }
}

/// Once DPC has removed every violation (and π binds no pair), each agent in turn, the
/// longest detour from its `shortest` path first, replans with every other agent's path as a
/// hard constraint and keeps the new path if it is cheaper. The plan stays free of
/// violations (checked, or the pass is undone) and its sum of costs can only fall: the
/// penalties that separated the agents leave detours that are no longer needed.
fn improve(
    map: &GridMap,
    p: &Problem,
    s: &mut Searcher,
    table: &mut Reservations,
    paths: &mut [Vec<Cell>],
    shortest: &[f64],
) {
    if p.pi.is_some() {
        return;
    }
    let k = paths.len();
    let before = paths.to_vec();
    let mut cost: Vec<f64> = paths.iter().map(|q| p.moves.path_cost(map, q)).collect();
    for _pass in 0..PASSES {
        let mut order: Vec<usize> = (0..k).filter(|&i| cost[i] > shortest[i]).collect();
        order.sort_by(|&a, &b| {
            (cost[b] - shortest[b])
                .total_cmp(&(cost[a] - shortest[a]))
                .then(a.cmp(&b))
        });
        let mut changed = false;
        for i in order {
            if let Some(path) = around_the_others(map, p, s, table, paths, i) {
                let new = p.moves.path_cost(map, &path);
                if new < cost[i] {
                    cost[i] = new;
                    table.refile(paths, i, path);
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    if !violations(map, p, paths).is_empty() {
        paths.clone_from_slice(&before);
    }
}

const PASSES: usize = 3;

/// Iterations a pair may keep colliding before it is untangled.
const STALL: u32 = 4;

/// One agent's best response (Eq. 33) to the others' paths: `paths[l]` for every `l` in
/// `weights`, each with its weight w_me,l (∞ makes it a hard constraint). `table` is
/// scratch space, left empty.
#[allow(clippy::too_many_arguments)]
pub fn respond(
    map: &GridMap,
    p: &Problem,
    s: &mut Searcher,
    table: &mut Reservations,
    me: usize,
    start: Cell,
    goal: Cell,
    paths: &[Vec<Cell>],
    weights: Vec<(usize, f64)>,
) -> Option<Vec<Cell>> {
    let others: Vec<usize> = weights.iter().map(|w| w.0).collect();
    table.reset(map.cells(), others.iter().copied());
    for &l in &others {
        table.add(l, &paths[l]);
    }
    let c = Imposed::new(map, p, me, paths, table, weights);
    let path = c.answer(s, &Task { start, goal }).map(|x| x.path);
    for &l in &others {
        table.remove(l, &paths[l]);
    }
    path
}

/// Sum of costs (MovingAI convention in unit mode: each agent's last arrival time; otherwise
/// the Euclidean length plus waits before the last arrival), in cells.
pub fn sum_of_costs(map: &GridMap, moves: &Moves, paths: &[Vec<Cell>]) -> f64 {
    paths.iter().map(|q| moves.path_cost(map, q)).sum()
}

pub fn makespan(paths: &[Vec<Cell>]) -> usize {
    paths.iter().map(|q| arrival(q)).max().unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::Pi;
    use crate::planner::search::Alone;
    use crate::planner::untangle::in_turn;

    fn task(map: &GridMap, start: (usize, usize), goal: (usize, usize)) -> Task {
        Task {
            start: map.cell(start.0, start.1),
            goal: map.cell(goal.0, goal.1),
        }
    }

    fn problem(tasks: Vec<Task>) -> Problem {
        Problem {
            tasks,
            moves: Moves::MAPF,
            pi: None,
            contact: vec![],
            connected: false,
            r_safe_cells: 0.0,
            max_iterations: 100,
            weight_step: 1.0,
            threads: 1,
        }
    }

    #[test]
    fn a_pair_that_stays_apart_gets_heavier_faster() {
        let comm = PairViolation {
            comm: 2,
            amount: 2.36,
            ..PairViolation::default()
        };
        let collision = PairViolation {
            collisions: 1,
            amount: 1.0,
            ..PairViolation::default()
        };
        // After n iterations a π-only pair weighs step · n(n + 1)/2, a colliding one step · n.
        let after = |v: &PairViolation, n: u32| (1..=n).map(|i| weight_step(0.5, i, v)).sum::<f64>();
        assert_eq!(after(&comm, 10), 0.5 * 55.0);
        assert_eq!(after(&collision, 10), 0.5 * 10.0);
    }

    #[test]
    fn a_walled_in_goal_makes_every_planner_unsolved() {
        // Agent 1's goal (4, 4) is closed off by a wall around it; agent 0 is free.
        let mut map = GridMap::open(6, 6, 1.0);
        for (x, y) in [(3, 3), (4, 3), (5, 3), (3, 4), (3, 5)] {
            map.block(map.cell(x, y));
        }
        let p = problem(vec![task(&map, (0, 0), (2, 0)), task(&map, (0, 5), (4, 4))]);
        assert!(!Moves::MAPF.reachable(&map, p.tasks[1].start, p.tasks[1].goal));
        assert!(Moves::MAPF.reachable(&map, p.tasks[0].start, p.tasks[0].goal));
        for kind in [
            PlannerKind::Dpc,
            PlannerKind::Independent,
            PlannerKind::Prioritized,
        ] {
            let got = plan(&map, &p, kind);
            assert!(!got.solved, "{kind:?}");
            assert_eq!(got.unreached, vec![1], "{kind:?}");
            assert_eq!(got.paths[0].last(), Some(&p.tasks[0].goal), "{kind:?}");
        }
    }

    #[test]
    fn one_agent_dpc_equals_astar() {
        let map = GridMap::open(6, 5, 1.0);
        let t = Task {
            start: 0,
            goal: map.cell(5, 4),
        };
        let want = Searcher::default()
            .plan(&map, t.start, t.goal, &Moves::MAPF, 40, &Alone)
            .unwrap();
        let got = plan(&map, &problem(vec![t]), PlannerKind::Dpc);
        assert_eq!(got.paths[0], want.path);
        assert_eq!(got.iterations, 0);
        assert!(got.solved);
    }

    #[test]
    fn a_two_agent_crossing_is_resolved() {
        // Two agents cross at the centre of an open 5 × 5 grid at the same instant.
        let map = GridMap::open(5, 5, 1.0);
        let tasks = vec![task(&map, (0, 2), (4, 2)), task(&map, (2, 0), (2, 4))];
        let p = problem(tasks);
        let ind = plan(&map, &p, PlannerKind::Independent);
        let v = violations(&map, &p, &ind.paths);
        assert_eq!(v[&(0, 1)].collisions, 1, "independent plans meet at the centre");
        let d = plan(&map, &p, PlannerKind::Dpc);
        assert!(
            d.solved && violations(&map, &p, &d.paths).is_empty(),
            "{:?}",
            d.paths
        );
        assert_eq!(d.iterations, 1);
        // One of them waits a step or sidesteps: the sum of costs grows by exactly one... or two.
        let soc = sum_of_costs(&map, &p.moves, &d.paths);
        assert!((9.0..=10.0).contains(&soc), "{soc}");
        for (q, t) in d.paths.iter().zip(&p.tasks) {
            assert_eq!((q[0], *q.last().unwrap()), (t.start, t.goal));
        }
    }

    #[test]
    fn penalties_rise_only_on_violated_pairs() {
        // Agents 0 and 1 cross; agent 2 is far away and never conflicts.
        let map = GridMap::open(7, 7, 1.0);
        let tasks = vec![
            task(&map, (0, 3), (6, 3)),
            task(&map, (6, 3), (0, 3)),
            task(&map, (0, 0), (1, 0)),
        ];
        let d = plan(&map, &problem(tasks), PlannerKind::Dpc);
        assert!(d.solved);
        assert!(d.weights.get(&(0, 1)).copied().unwrap_or(0.0) > 0.0);
        assert!(
            !d.weights.contains_key(&(0, 2)) && !d.weights.contains_key(&(1, 2)),
            "{:?}",
            d.weights
        );
    }

    #[test]
    fn a_communication_constraint_keeps_a_pair_on_one_side_of_a_pillar() {
        // Side by side below a 3-wide pillar, goals side by side above it: alone, each takes
        // its own side and they end up 4 cells apart; with π = 3 DPC sends both one way.
        let text = "type octile\nheight 7\nwidth 9\nmap\n.........\n.........\n...@@@...\n...@@@...\n...@@@...\n.........\n.........\n";
        let map = GridMap::parse_map(std::path::Path::new("pillar"), text).unwrap();
        let tasks = vec![task(&map, (3, 6), (3, 0)), task(&map, (5, 6), (5, 0))];
        let mut p = problem(tasks);
        p.moves = Moves {
            connectivity: super::super::search::Connectivity::Eight,
            unit_cost: false,
            wait_cost: 0.5,
        };
        p.pi = Some(Pi::Cells(3.0));
        p.contact = vec![(0, 1)];
        let comm = |paths: &[Vec<Cell>]| violations(&map, &p, paths).values().map(|v| v.comm).sum::<u32>();
        let ind = plan(&map, &p, PlannerKind::Independent);
        assert!(
            comm(&ind.paths) > 0,
            "alone they split around the pillar: {:?}",
            ind.paths
        );
        let d = plan(&map, &p, PlannerKind::Dpc);
        assert!(d.solved, "{:?}", d.paths);
        assert_eq!(comm(&d.paths), 0);
        assert!(violations(&map, &p, &d.paths).is_empty());
    }

    /// π by the channel in two layers: the link fades at 3–5 cells (a shadow zone) unless both
    /// ends are in the deeper layer. Agent 0 crosses the shadow in the
    /// deep layer; agent 1, which starts and ends shallow at x = 0, keeps its link only by
    /// climbing down to agent 0's layer while it passes, and DPC finds that plan.
    #[test]
    fn dpc_changes_layers_to_keep_a_channel_link() {
        let shadow = |la: usize, lb: usize, d2: usize| {
            if (la, lb) != (1, 1) && (9..=25).contains(&d2) {
                -5.0
            } else {
                10.0
            }
        };
        let reach = std::sync::Arc::new(super::super::Reach::new(2, 200, shadow));
        let run = |climb: bool| {
            let map = GridMap::open(9, 1, 1.0).with_layers(&[0.0, 1.0], climb);
            let mut p = problem(vec![
                Task {
                    start: map.cell_in(1, 0, 1),
                    goal: map.cell_in(8, 0, 1),
                },
                Task {
                    start: map.cell_in(0, 0, 0),
                    goal: map.cell_in(0, 0, 0),
                },
            ]);
            p.pi = Some(Pi::Channel(reach.clone()));
            p.contact = vec![(0, 1)];
            let d = plan(&map, &p, PlannerKind::Dpc);
            let broken = violations(&map, &p, &d.paths)
                .values()
                .map(|v| v.comm)
                .sum::<u32>();
            (
                broken,
                d.paths[1].iter().map(|&c| map.layer(c)).collect::<Vec<_>>(),
            )
        };
        let (broken, layers) = run(true);
        assert_eq!(broken, 0, "agent 1's layers {layers:?}");
        assert!(layers.contains(&1) && layers.last() == Some(&0), "{layers:?}");
        // Held in its layer, agent 1 cannot keep the link while agent 0 crosses the shadow.
        let (broken, layers) = run(false);
        assert!(broken > 0 && !layers.contains(&1), "{broken} {layers:?}");
    }

    #[test]
    fn the_spanning_tree_is_minimal_and_spans() {
        let map = GridMap::open(20, 20, 1.0);
        // Three close agents and one far away: the far one hangs on its nearest, agent 1
        // (√85 away, closer than agent 2 at 10).
        let cells = [map.cell(0, 0), map.cell(1, 0), map.cell(0, 2), map.cell(10, 2)];
        let tree = spanning_tree(&map, &cells);
        assert_eq!(tree, vec![(0, 1, 1.0), (0, 2, 2.0), (1, 3, 85f64.sqrt())]);
    }

    #[test]
    fn pairs_beyond_pi_at_their_start_or_goal_are_found_before_planning() {
        let map = GridMap::open(20, 5, 1.0);
        let mut p = problem(vec![
            task(&map, (0, 0), (0, 4)),
            task(&map, (2, 0), (2, 4)),
            task(&map, (9, 0), (3, 4)),
        ]);
        p.pi = Some(Pi::Cells(3.0));
        p.contact = vec![(0, 1), (1, 2)];
        // Agent 2 starts 7 cells from agent 1: the pair (1, 2) cannot be kept.
        assert_eq!(infeasible_pairs(&map, &p), vec![(1, 2, 7.0, 1.0)]);
        // A connected team: the same bridge is the tree edge that is too long.
        p.contact.clear();
        p.connected = true;
        assert_eq!(infeasible_pairs(&map, &p), vec![(1, 2, 7.0, 1.0)]);
        p.pi = Some(Pi::Cells(8.0));
        assert!(infeasible_pairs(&map, &p).is_empty());
    }

    #[test]
    fn a_connected_team_stays_connected_around_a_pillar() {
        // The pillar case with three agents and no designated pairs: alone, the outer two
        // split around the pillar and the team's range graph breaks; DPC keeps it connected.
        let text = "type octile\nheight 7\nwidth 9\nmap\n.........\n.........\n...@@@...\n...@@@...\n...@@@...\n.........\n.........\n";
        let map = GridMap::parse_map(std::path::Path::new("pillar"), text).unwrap();
        let tasks = vec![
            task(&map, (2, 6), (2, 0)),
            task(&map, (4, 6), (4, 0)),
            task(&map, (6, 6), (6, 0)),
        ];
        let mut p = problem(tasks);
        p.moves = Moves {
            connectivity: super::super::search::Connectivity::Eight,
            unit_cost: false,
            wait_cost: 0.5,
        };
        p.pi = Some(Pi::Cells(2.5));
        p.connected = true;
        assert!(infeasible_pairs(&map, &p).is_empty());
        let comm = |paths: &[Vec<Cell>]| violations(&map, &p, paths).values().map(|v| v.comm).sum::<u32>();
        let ind = plan(&map, &p, PlannerKind::Independent);
        assert!(comm(&ind.paths) > 0, "alone the team splits: {:?}", ind.paths);
        let d = plan(&map, &p, PlannerKind::Dpc);
        assert!(d.solved, "{:?}", d.paths);
        assert!(violations(&map, &p, &d.paths).is_empty());
    }

    #[test]
    fn a_head_on_swap_in_a_corridor_with_a_pocket_is_solved() {
        // A 1-wide corridor with one side pocket half way: whoever reaches the pocket must
        // duck into it while the other waits a step and passes. No single best response can
        // do that alone, nor can the two in turn (whoever goes first passes the pocket before
        // the other can reach it), so the pair is planned jointly once it has collided for
        // STALL iterations.
        let text = "type octile\nheight 3\nwidth 7\nmap\n@@@.@@@\n.......\n@@@@@@@\n";
        let map = GridMap::parse_map(std::path::Path::new("corridor"), text).unwrap();
        let p = problem(vec![task(&map, (0, 1), (6, 1)), task(&map, (6, 1), (0, 1))]);
        let alone: Vec<Vec<Cell>> = plan(&map, &p, PlannerKind::Independent).paths;
        let mut table = Reservations::of(map.cells(), &alone);
        let none = ByAgent::new(2, &HashMap::default());
        let mut s = Searcher::default();
        assert_eq!(in_turn(&map, &p, &mut s, &mut table, &alone, (0, 1), &none), None);
        assert!(!violations(&map, &p, &alone).is_empty());
        let d = plan(&map, &p, PlannerKind::Dpc);
        assert!(d.solved, "{:?}", d.paths);
        assert!(violations(&map, &p, &d.paths).is_empty());
        // One of them waits in the pocket: the only cell off the corridor.
        let pocket = map.cell(3, 0);
        assert!(d.paths.iter().any(|q| q.contains(&pocket)), "{:?}", d.paths);
        // Optimal: 8 steps for the one that ducks (6 + in and out), 7 for the one that waits.
        assert_eq!(sum_of_costs(&map, &p.moves, &d.paths), 15.0);
    }

    #[test]
    fn a_pair_in_a_corridor_with_a_pocket_near_one_end_is_planned_in_turn() {
        // The pocket next to agent 0's start: agent 1 goes straight, agent 0 ducks in and
        // waits until it has passed (in turn, agent 1 first); agent 0 first leaves agent 1
        // no way past.
        let text = "type octile\nheight 3\nwidth 7\nmap\n@.@@@@@\n.......\n@@@@@@@\n";
        let map = GridMap::parse_map(std::path::Path::new("corridor"), text).unwrap();
        let p = problem(vec![task(&map, (0, 1), (6, 1)), task(&map, (6, 1), (0, 1))]);
        let alone: Vec<Vec<Cell>> = plan(&map, &p, PlannerKind::Independent).paths;
        let mut table = Reservations::of(map.cells(), &alone);
        let mut s = Searcher::default();
        let [(first, q1), (second, q0)] = in_turn(
            &map,
            &p,
            &mut s,
            &mut table,
            &alone,
            (0, 1),
            &ByAgent::new(2, &HashMap::default()),
        )
        .expect("in turn");
        assert_eq!((first, second), (1, 0));
        assert_eq!(q1, alone[1], "the first goes its own way");
        let paths = vec![q0, q1];
        assert!(violations(&map, &p, &paths).is_empty(), "{paths:?}");
        assert!(
            paths[0].contains(&map.cell(1, 0)),
            "agent 0 ducks into the pocket: {paths:?}"
        );
        // Agent 1: 6 moves; agent 0: in at t = 2, out at t = 6 (agent 1 has passed), 5 more.
        assert_eq!(sum_of_costs(&map, &p.moves, &paths), 6.0 + 11.0);
        // The table is left as it was: both paths alone meet in the middle at t = 3.
        let mut at = Vec::new();
        table.at(map.cell(3, 1), 3, |l| at.push(l));
        assert_eq!(at, [0, 1]);
    }

    #[test]
    fn a_stalled_iteration_gives_way_to_a_collision_free_plan() {
        // The crossing of a_two_agent_crossing_is_resolved with no iteration allowed: the
        // fallback plans the colliding pair in order, the second around the first.
        let map = GridMap::open(5, 5, 1.0);
        let mut p = problem(vec![task(&map, (0, 2), (4, 2)), task(&map, (2, 0), (2, 4))]);
        p.max_iterations = 0;
        assert!(!violations(&map, &p, &plan(&map, &p, PlannerKind::Independent).paths).is_empty());
        let d = plan(&map, &p, PlannerKind::Dpc);
        assert_eq!(d.iterations, 0);
        assert!(violations(&map, &p, &d.paths).is_empty(), "{:?}", d.paths);
        assert!(d.solved);
    }
}
