//! What a set of paths violates, pair by pair (paper Eq. 6 and its collision and safety
//! terms): collisions (same cell, or a swap), pairs closer than r_safe, and contact pairs
//! farther apart than π; and the pairs no plan can keep within π.

use rustc_hash::FxHashMap as HashMap;

use super::grid::{Cell, GridMap};
use super::problem::Problem;
use super::search::at;

/// Violations of one pair over all steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PairViolation {
    /// Steps with the same cell, plus swaps.
    pub collisions: u32,
    /// Steps closer than r_safe (not already collisions).
    pub too_close: u32,
    /// Steps farther apart than π (contact pairs only).
    pub comm: u32,
    /// Σ_t max(0, violation_t) in cells (a collision counts 1).
    pub amount: f64,
}

impl PairViolation {
    pub fn any(&self) -> bool {
        self.collisions + self.too_close + self.comm > 0
    }
}

/// Every pair's violations, over the time until the last agent stops moving.
pub fn violations(map: &GridMap, p: &Problem, paths: &[Vec<Cell>]) -> HashMap<(usize, usize), PairViolation> {
    let horizon = paths.iter().map(|q| q.len()).max().unwrap_or(1);
    let mut out: HashMap<(usize, usize), PairViolation> = HashMap::default();
    // The contact pairs (k < l), sorted, once each.
    let mut contact: Vec<(usize, usize)> = p.contact.iter().copied().filter(|&(k, l)| k < l).collect();
    contact.sort_unstable();
    contact.dedup();
    let collide = |k: usize, l: usize, out: &mut HashMap<(usize, usize), PairViolation>| {
        let v = out.entry((k.min(l), k.max(l))).or_default();
        v.collisions += 1;
        v.amount += 1.0;
    };
    // Collisions through the agents sorted by cell at each step, so large swarms stay
    // O(K log K · T); one buffer for every step.
    let mut by_cell: Vec<(Cell, usize)> = Vec::with_capacity(paths.len());
    for t in 0..horizon {
        by_cell.clear();
        by_cell.extend(paths.iter().enumerate().map(|(k, q)| (at(q, t), k)));
        by_cell.sort_unstable();
        for run in by_cell.chunk_by(|x, y| x.0 == y.0) {
            for (i, &(_, k)) in run.iter().enumerate() {
                for &(_, l) in &run[i + 1..] {
                    collide(k, l, &mut out);
                }
            }
        }
        if t + 1 < horizon {
            // Swaps: k goes a → b while l goes b → a (of several such l, the last before k).
            for (k, q) in paths.iter().enumerate() {
                let (a, b) = (at(q, t), at(q, t + 1));
                if a == b {
                    continue;
                }
                let from = by_cell.partition_point(|x| x.0 < b);
                let swapped = by_cell[from..]
                    .iter()
                    .take_while(|x| x.0 == b)
                    .map(|x| x.1)
                    .filter(|&l| l < k && at(&paths[l], t + 1) == a)
                    .last();
                if let Some(l) = swapped {
                    collide(k, l, &mut out);
                }
            }
        }
        if let Some(pi) = p.pi_cells().filter(|_| p.connected) {
            let cells: Vec<Cell> = paths.iter().map(|q| at(q, t)).collect();
            for (k, l, d) in spanning_tree(map, &cells) {
                if d > pi {
                    let v = out.entry((k, l)).or_default();
                    v.comm += 1;
                    v.amount += d - pi;
                }
            }
        }
        let comm = |k: usize, l: usize, d: f64, out: &mut HashMap<(usize, usize), PairViolation>| {
            let short = p.shortfall(map, at(&paths[k], t), at(&paths[l], t), d);
            if short > 0.0 {
                let v = out.entry((k, l)).or_default();
                v.comm += 1;
                v.amount += short;
            }
        };
        if p.r_safe_cells > 0.0 {
            for k in 0..paths.len() {
                for l in k + 1..paths.len() {
                    let d = map.dist(at(&paths[k], t), at(&paths[l], t));
                    if d > 0.0 && d < p.r_safe_cells {
                        let v = out.entry((k, l)).or_default();
                        v.too_close += 1;
                        v.amount += p.r_safe_cells - d;
                    }
                    if contact.binary_search(&(k, l)).is_ok() {
                        comm(k, l, d, &mut out);
                    }
                }
            }
        } else if p.pi.is_some() {
            // No safety radius: only the contact pairs can be violated by a distance.
            for &(k, l) in &contact {
                comm(k, l, map.dist(at(&paths[k], t), at(&paths[l], t)), &mut out);
            }
        }
    }
    out.retain(|_, v| v.any());
    out
}

/// The minimum spanning tree of `cells` under the distance between cell centres, as edges
/// (k, l, d) with k < l (Prim, O(K²)): the team's range graph is connected exactly when no
/// tree edge is longer than π.
pub fn spanning_tree(map: &GridMap, cells: &[Cell]) -> Vec<(usize, usize, f64)> {
    let n = cells.len();
    let mut edges = Vec::with_capacity(n.saturating_sub(1));
    if n < 2 {
        return edges;
    }
    let mut in_tree = vec![false; n];
    // Cheapest connection of each agent to the tree so far, and through whom.
    let mut best: Vec<(f64, usize)> = vec![(f64::INFINITY, 0); n];
    let mut last = 0;
    in_tree[0] = true;
    for _ in 1..n {
        let mut next = None;
        for j in 0..n {
            if in_tree[j] {
                continue;
            }
            let d = map.dist(cells[last], cells[j]);
            if d < best[j].0 {
                best[j] = (d, last);
            }
            if next.is_none_or(|m: usize| best[j].0 < best[m].0) {
                next = Some(j);
            }
        }
        let j = next.expect("an agent outside the tree");
        in_tree[j] = true;
        let (d, from) = best[j];
        edges.push((from.min(j), from.max(j), d));
        last = j;
    }
    edges
}

/// Pairs that break π already at their start or at their goal: no plan can keep them (or, for
/// a connected team, the spanning-tree edges too long at the start or the goal), as
/// (k, l, distance at the start, distance at the goal) in cells.
pub fn infeasible_pairs(map: &GridMap, p: &Problem) -> Vec<(usize, usize, f64, f64)> {
    if p.pi.is_none() {
        return Vec::new();
    }
    let pi = p.pi_cells().unwrap_or(f64::INFINITY);
    let starts: Vec<Cell> = p.tasks.iter().map(|t| t.start).collect();
    let goals: Vec<Cell> = p.tasks.iter().map(|t| t.goal).collect();
    let mut pairs: Vec<(usize, usize)> = p.contact.clone();
    if p.connected {
        for cells in [&starts, &goals] {
            pairs.extend(
                spanning_tree(map, cells)
                    .into_iter()
                    .filter(|e| e.2 > pi)
                    .map(|e| (e.0, e.1)),
            );
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
        .into_iter()
        .filter(|&(k, l)| {
            [&starts, &goals]
                .iter()
                .any(|c| p.shortfall(map, c[k], c[l], map.dist(c[k], c[l])) > 0.0)
        })
        .map(|(k, l)| (k, l, map.dist(starts[k], starts[l]), map.dist(goals[k], goals[l])))
        .collect()
}
