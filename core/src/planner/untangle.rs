//! Ways out for DPC where best responses alone do not get there: a pair that keeps colliding
//! (a deadlock such as a head-on swap in a corridor) is planned in turn or jointly, and an
//! iteration that reaches its cap gives way to prioritized replanning.

use rustc_hash::FxHashMap as HashMap;

use super::grid::{Cell, GridMap, Task};
use super::others::{ByAgent, Imposed};
use super::problem::Problem;
use super::reservations::Reservations;
use super::search::{Constraints, Moves, Searcher, horizon};
use super::violations::PairViolation;

/// Two agents' new paths: (agent, path) each.
pub(super) type PairPaths = [(usize, Vec<Cell>); 2];

/// New paths for a pair that keeps colliding, each against the others' paths in `paths`
/// (filed in `table`, which is left as it was): planned in turn if that works, else jointly.
pub(super) fn untangle(
    map: &GridMap,
    p: &Problem,
    s: &mut Searcher,
    table: &mut Reservations,
    paths: &[Vec<Cell>],
    (a, b): (usize, usize),
    weights: &ByAgent,
) -> Option<PairPaths> {
    in_turn(map, p, s, table, paths, (a, b), weights).or_else(|| {
        let ca = Imposed::new(map, p, a, paths, table, weights.row(a, b));
        let cb = Imposed::new(map, p, b, paths, table, weights.row(b, a));
        let h = horizon(map, ca.settle.max(cb.settle));
        let (pa, pb) = joint(map, &p.moves, (&p.tasks[a], &ca), (&p.tasks[b], &cb), h)?;
        Some([(a, pa), (b, pb)])
    })
}

/// The pair planned in turn (prioritized planning of two; Silver 2005): one agent
/// best-responds to everyone but the other, then the other to everyone with that path as a
/// hard constraint. Of the two orders the cheaper (penalties included) is kept, a first on a
/// tie; `None` if neither order leaves the second agent a path. Two single-agent searches
/// where the joint search's states are pairs of cells: room-32-32-4 with π = 10 and K = 100
/// took 8.1 s with the joint search alone and takes 0.8 s with this first.
pub(super) fn in_turn(
    map: &GridMap,
    p: &Problem,
    s: &mut Searcher,
    table: &mut Reservations,
    paths: &[Vec<Cell>],
    (a, b): (usize, usize),
    weights: &ByAgent,
) -> Option<PairPaths> {
    let mut best: Option<(f64, PairPaths)> = None;
    let mut trial = paths.to_vec();
    for (one, two) in [(a, b), (b, a)] {
        let c1 = Imposed::new(map, p, one, paths, table, weights.row(one, two));
        let Some(first) = c1.answer(s, &p.tasks[one]) else {
            continue;
        };
        table.remove(one, &paths[one]);
        table.add(one, &first.path);
        trial[one] = first.path.clone();
        let mut w2 = weights.row(two, usize::MAX);
        w2.iter_mut()
            .filter(|w| w.0 == one)
            .for_each(|w| w.1 = f64::INFINITY);
        let c2 = Imposed::new(map, p, two, &trial, table, w2);
        let second = c2.answer(s, &p.tasks[two]);
        table.remove(one, &first.path);
        table.add(one, &paths[one]);
        trial[one] = paths[one].clone();
        if let Some(second) = second
            && best.as_ref().is_none_or(|x| first.cost + second.cost < x.0)
        {
            best = Some((first.cost + second.cost, [(one, first.path), (two, second.path)]));
        }
    }
    best.map(|x| x.1)
}

/// When the penalty iteration stalls (its cap reached with pairs still violated), every agent
/// of a colliding pair in `v`, in index order, replans with every other agent's path as a
/// hard constraint (prioritized planning from where DPC stands) and keeps what it finds: a
/// collision gives way to a detour wherever there is one. A communication constraint may stay
/// broken; the plan is solved only if nothing is left violated.
pub(super) fn give_way(
    map: &GridMap,
    p: &Problem,
    s: &mut Searcher,
    table: &mut Reservations,
    paths: &mut [Vec<Cell>],
    v: &HashMap<(usize, usize), PairViolation>,
) {
    let k = paths.len();
    let mut colliding = vec![false; k];
    for (&(a, b), x) in v {
        if x.collisions > 0 {
            colliding[a] = true;
            colliding[b] = true;
        }
    }
    for i in (0..k).filter(|&i| colliding[i]) {
        if let Some(path) = around_the_others(map, p, s, table, paths, i) {
            table.refile(paths, i, path);
        }
    }
}

/// Agent `i`'s cheapest path with every other agent's path as a hard constraint.
pub(super) fn around_the_others(
    map: &GridMap,
    p: &Problem,
    s: &mut Searcher,
    table: &Reservations,
    paths: &[Vec<Cell>],
    i: usize,
) -> Option<Vec<Cell>> {
    let hard = (0..paths.len())
        .filter(|&l| l != i)
        .map(|l| (l, f64::INFINITY))
        .collect();
    let c = Imposed::new(map, p, i, paths, table, hard);
    c.answer(s, &p.tasks[i]).map(|x| x.path)
}

/// States a joint search of a pair may expand before it gives up.
const JOINT_BUDGET: usize = 200_000;

/// The cheapest pair of paths for two agents that never meet (no shared cell, no swap), each
/// against its own constraints from the other agents: A* over (cell_a, cell_b, t) with the
/// sum of the two single-agent heuristics. `None` beyond `horizon` or [`JOINT_BUDGET`].
fn joint(
    map: &GridMap,
    moves: &Moves,
    (ta, ca): (&Task, &Imposed),
    (tb, cb): (&Task, &Imposed),
    horizon: usize,
) -> Option<(Vec<Cell>, Vec<Cell>)> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    type State = (Cell, Cell, usize);
    let settle = ca.settle.max(cb.settle);
    let h = |a: Cell, b: Cell| moves.heuristic(map, a, ta.goal) + moves.heuristic(map, b, tb.goal);
    let mut best: HashMap<State, (f64, Option<State>)> = HashMap::default();
    // Ordered by f, then deeper g first, then the state, so the search is deterministic.
    let mut open: BinaryHeap<Reverse<(u64, Reverse<u64>, State)>> = BinaryHeap::new();
    let key = |x: f64| x.to_bits(); // non-negative floats order as their bits
    let start = (ta.start, tb.start, 0);
    best.insert(start, (0.0, None));
    open.push(Reverse((key(h(ta.start, tb.start)), Reverse(0), start)));
    let mut expanded = 0;
    while let Some(Reverse((_, Reverse(gbits), s))) = open.pop() {
        let g = f64::from_bits(gbits);
        if g > best[&s].0 {
            continue;
        }
        let (a, b, t) = s;
        if a == ta.goal && b == tb.goal && t >= settle {
            let (mut pa, mut pb) = (Vec::new(), Vec::new());
            let mut at = Some(s);
            while let Some(x) = at {
                pa.push(x.0);
                pb.push(x.1);
                at = best[&x].1;
            }
            pa.reverse();
            pb.reverse();
            return Some((pa, pb));
        }
        expanded += 1;
        if expanded > JOINT_BUDGET {
            return None;
        }
        if t == horizon {
            continue;
        }
        // Each agent's moves on their own, with their costs against the others (≤ 9 in the
        // plane, 2 between layers).
        let steps = |c: Cell, goal: Cell, others: &Imposed| {
            let (x, y) = map.xy(c);
            let mut out = [(0, 0.0); 11];
            let mut n = 0;
            let planar = moves
                .offsets()
                .iter()
                .filter_map(|&(dx, dy)| moves.neighbour(map, c, x, y, dx, dy));
            for next in planar.chain(moves.climbs(map, c)) {
                let cost = moves.edge_cost(map, c, next, goal) + others.cost(c, next, t);
                if cost.is_finite() {
                    out[n] = (next, cost);
                    n += 1;
                }
            }
            (out, n)
        };
        let (from_a, na_count) = steps(a, ta.goal, ca);
        let (from_b, nb_count) = steps(b, tb.goal, cb);
        for &(na, cost_a) in &from_a[..na_count] {
            for &(nb, cost_b) in &from_b[..nb_count] {
                if na == nb || (na == b && nb == a) {
                    continue; // the pair meets: forbidden here
                }
                let ng = g + cost_a + cost_b;
                let ns = (na, nb, t + 1);
                if best.get(&ns).is_none_or(|x| ng < x.0) {
                    best.insert(ns, (ng, Some(s)));
                    open.push(Reverse((key(ng + h(na, nb)), Reverse(ng.to_bits()), ns)));
                }
            }
        }
    }
    None
}
