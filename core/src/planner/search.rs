//! Time-expanded A* (paper §3, ARCHITECTURE.md §7): states (cell, t), edges (s, t) → (ŝ, t + 1) to a
//! 4- or 8-neighbour or a wait, Euclidean (or unit) edge cost plus whatever the other agents'
//! paths impose, and an admissible heuristic (constraint costs are never negative).

use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

use super::grid::{Cell, GridMap};

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Connectivity {
    Four,
    Eight,
}

/// How an agent may move and what moving costs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Moves {
    pub connectivity: Connectivity,
    /// Every move costs 1 (MAPF mode); otherwise the Euclidean distance between centres.
    pub unit_cost: bool,
    /// Cost of waiting one step anywhere but at the goal (waiting at the goal is free: the
    /// MovingAI convention counts an agent's cost up to its last arrival).
    pub wait_cost: f64,
}

impl Moves {
    /// MAPF benchmark mode: 4-connected, unit moves and waits.
    pub const MAPF: Moves = Moves {
        connectivity: Connectivity::Four,
        unit_cost: true,
        wait_cost: 1.0,
    };

    pub fn offsets(&self) -> &'static [(i64, i64)] {
        match self.connectivity {
            Connectivity::Four => &[(0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)],
            Connectivity::Eight => &[
                (0, 0),
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ],
        }
    }

    /// Cost of a move between neighbouring cells (not a wait).
    fn step_cost(&self, dx: i64, dy: i64) -> f64 {
        if self.unit_cost || dx == 0 || dy == 0 {
            1.0
        } else {
            std::f64::consts::SQRT_2
        }
    }

    /// The neighbour by (dx, dy) of cell `c` at (x, y), in its layer, if the agent may go
    /// there: in bounds, free, and for a diagonal without cutting a blocked corner.
    #[inline]
    pub fn neighbour(&self, map: &GridMap, c: Cell, x: usize, y: usize, dx: i64, dy: i64) -> Option<Cell> {
        let (nx, ny) = (x as i64 + dx, y as i64 + dy);
        if !map.in_bounds(nx, ny) {
            return None;
        }
        // The first cell of c's layer (0 on a planar map).
        let layer = c - map.cell(x, y);
        let next = layer + map.cell(nx as usize, ny as usize);
        let corner_ok = dx == 0
            || dy == 0
            || (map.is_free(layer + map.cell(nx as usize, y))
                && map.is_free(layer + map.cell(x, ny as usize)));
        (map.is_free(next) && corner_ok).then_some(next)
    }

    /// The free cells straight above and below `c` (the layers next to its own), where the
    /// map lets agents climb.
    #[inline]
    pub fn climbs(&self, map: &GridMap, c: Cell) -> impl Iterator<Item = Cell> {
        let (plane, layer) = (map.plane(), map.layer(c));
        let up = (map.climb && layer > 0).then(|| c - plane);
        let down = (map.climb && layer + 1 < map.layers()).then(|| c + plane);
        up.into_iter().chain(down).filter(|&n| map.is_free(n))
    }

    /// Cost of a step between layers from `a` to `b` (same column and row): 1 in unit mode,
    /// else the depth between them in cells.
    fn climb_cost(&self, map: &GridMap, a: Cell, b: Cell) -> f64 {
        if self.unit_cost {
            1.0
        } else {
            (map.z(a) - map.z(b)).abs()
        }
    }

    /// The part of the heuristic from `a` to `b` in depth: layers apart in unit mode, else
    /// depth in cells (0 on a planar map). Moves change either the plane or the layer, so it
    /// adds to the planar estimate.
    #[inline]
    fn heuristic_z(&self, map: &GridMap, a: Cell, b: Cell) -> f64 {
        if map.layers() == 1 {
            0.0
        } else if self.unit_cost {
            map.layer(a).abs_diff(map.layer(b)) as f64
        } else {
            (map.z(a) - map.z(b)).abs()
        }
    }

    /// Whether any path of these moves leads from `from` to `to` on `map` (a flood fill
    /// that ignores time and the other agents): false when `to` is walled in.
    pub fn reachable(&self, map: &GridMap, from: Cell, to: Cell) -> bool {
        let mut seen = vec![false; map.cells()];
        let mut stack = vec![from];
        seen[from] = true;
        while let Some(c) = stack.pop() {
            if c == to {
                return true;
            }
            let (x, y) = map.xy(c);
            let planar = self.offsets()[1..]
                .iter()
                .filter_map(|&(dx, dy)| self.neighbour(map, c, x, y, dx, dy));
            for n in planar.chain(self.climbs(map, c)) {
                if !std::mem::replace(&mut seen[n], true) {
                    stack.push(n);
                }
            }
        }
        false
    }

    /// The search's own cost of one step from `a` to `b`: waiting at the goal is free.
    pub fn edge_cost(&self, map: &GridMap, a: Cell, b: Cell, goal: Cell) -> f64 {
        if map.layer(a) != map.layer(b) {
            return self.climb_cost(map, a, b);
        }
        let ((ax, ay), (bx, by)) = (map.xy(a), map.xy(b));
        self.offset_cost(a, goal, bx as i64 - ax as i64, by as i64 - ay as i64)
    }

    /// [`Moves::edge_cost`] of the move by (dx, dy) from `a`.
    fn offset_cost(&self, a: Cell, goal: Cell, dx: i64, dy: i64) -> f64 {
        if (dx, dy) == (0, 0) {
            return if a == goal { 0.0 } else { self.wait_cost };
        }
        self.step_cost(dx, dy)
    }

    /// Admissible estimate of the cost from `a` to `b`: Manhattan, Chebyshev or octile.
    pub fn heuristic(&self, map: &GridMap, a: Cell, b: Cell) -> f64 {
        self.heuristic_xy(map.xy(a), map.xy(b)) + self.heuristic_z(map, a, b)
    }

    /// [`Moves::heuristic`] between cells given by their coordinates.
    fn heuristic_xy(&self, (ax, ay): (usize, usize), (bx, by): (usize, usize)) -> f64 {
        let (dx, dy) = ((ax as f64 - bx as f64).abs(), (ay as f64 - by as f64).abs());
        match (self.connectivity, self.unit_cost) {
            (Connectivity::Four, _) => dx + dy,
            (Connectivity::Eight, true) => dx.max(dy),
            (Connectivity::Eight, false) => dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy),
        }
    }

    /// The plain cost of a path: moves, plus waits before the last arrival at the goal.
    pub fn path_cost(&self, map: &GridMap, path: &[Cell]) -> f64 {
        let last = arrival(path);
        path.windows(2)
            .take(last)
            .map(|w| {
                let ((ax, ay), (bx, by)) = (map.xy(w[0]), map.xy(w[1]));
                if w[0] == w[1] {
                    self.wait_cost
                } else if map.layer(w[0]) != map.layer(w[1]) {
                    self.climb_cost(map, w[0], w[1])
                } else {
                    self.step_cost(bx as i64 - ax as i64, by as i64 - ay as i64)
                }
            })
            .sum()
    }
}

/// How far in time a search may look: until the others have stopped, plus three times
/// round the map.
pub fn horizon(map: &GridMap, others_settle: usize) -> usize {
    others_settle + 3 * (map.width + map.height)
}

/// Where `path` is at time t: its last cell once it has ended (agents rest at their goals).
pub fn at(path: &[Cell], t: usize) -> Cell {
    path[t.min(path.len() - 1)]
}

/// Index of the last arrival at the path's final cell (its MovingAI cost in unit mode).
pub fn arrival(path: &[Cell]) -> usize {
    let goal = *path.last().expect("paths are never empty");
    path.iter().rposition(|&c| c != goal).map(|i| i + 1).unwrap_or(0)
}

/// What the other agents' paths impose on one agent's search.
pub trait Constraints {
    /// Extra cost (≥ 0; ∞ forbids) of moving from `a` at time t to `b` at t + 1.
    fn cost(&self, a: Cell, b: Cell, t: usize) -> f64;
    /// After this time the others no longer move: the search may end at the goal.
    fn settle(&self) -> usize;
    /// Whether every cost is a whole number when the weights are (no distance terms): a
    /// hint for the open list, which changes the search's speed, not its answer.
    fn whole(&self) -> bool {
        true
    }
}

/// No other agents.
pub struct Alone;

impl Constraints for Alone {
    fn cost(&self, _: Cell, _: Cell, _: usize) -> f64 {
        0.0
    }
    fn settle(&self) -> usize {
        0
    }
}

/// A heap entry, greatest first as A* takes them: the smallest f; among equal f the deeper
/// (larger g); then the smaller state, for a deterministic order. f and g are never
/// negative, so their bits order as their values do.
#[derive(PartialEq, Eq, PartialOrd, Ord)]
struct Open {
    f: Reverse<u64>,
    g: u64,
    state: Reverse<u32>,
}

/// The open list: one heap of [`Open`] entries, or, where f takes few values (whole-number
/// costs), buckets by f, each a heap by (g, state), so that each push and pop works on a
/// small heap (paired whole-process `shoal plan` runs against the one heap: 0.90 on
/// random-32-32-10 at K = 200; 1.12 with π on room-32-32-4 at K = 100, whose fractional
/// costs leave a few states per bucket, hence the one heap there). Both give states in
/// the same order, so which one a search uses changes its speed, never its answer.
#[derive(Default)]
struct OpenList {
    by_f: bool,
    heap: BinaryHeap<Open>,
    buckets: BTreeMap<u64, BinaryHeap<(u64, Reverse<u32>)>>,
    /// Emptied buckets, kept for their allocations.
    spare: Vec<BinaryHeap<(u64, Reverse<u32>)>>,
}

impl OpenList {
    fn clear(&mut self, by_f: bool) {
        self.by_f = by_f;
        self.heap.clear();
        while let Some((_, mut b)) = self.buckets.pop_first() {
            b.clear();
            self.spare.push(b);
        }
    }

    fn push(&mut self, f: f64, g: f64, state: u32) {
        if !self.by_f {
            return self.heap.push(Open {
                f: Reverse(f.to_bits()),
                g: g.to_bits(),
                state: Reverse(state),
            });
        }
        let spare = &mut self.spare;
        self.buckets
            .entry(f.to_bits())
            .or_insert_with(|| spare.pop().unwrap_or_default())
            .push((g.to_bits(), Reverse(state)));
    }

    /// The next state to expand, with its g.
    fn pop(&mut self) -> Option<(f64, u32)> {
        if !self.by_f {
            return self.heap.pop().map(|o| (f64::from_bits(o.g), o.state.0));
        }
        let mut first = self.buckets.first_entry()?;
        let (g, Reverse(state)) = first.get_mut().pop().expect("no bucket is left empty");
        if first.get().is_empty() {
            self.spare.push(first.remove());
        }
        Some((f64::from_bits(g), state))
    }
}

/// Reusable A* buffers over cells × time.
#[derive(Default)]
pub struct Searcher {
    g: Vec<f64>,
    parent: Vec<u32>,
    stamp: Vec<u32>,
    generation: u32,
    open: OpenList,
}

/// A planned path: one cell per time step, and its cost including constraint costs.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    pub path: Vec<Cell>,
    pub cost: f64,
}

impl Searcher {
    /// Cheapest path from `start` to `goal` that is at the goal at some t ≥ settle, within
    /// `horizon` steps. `None` if there is none.
    pub fn plan(
        &mut self,
        map: &GridMap,
        start: Cell,
        goal: Cell,
        moves: &Moves,
        horizon: usize,
        c: &impl Constraints,
    ) -> Option<Planned> {
        let n = map.cells();
        let size = n * (horizon + 1);
        if self.g.len() < size {
            // Fresh zeroed buffers (the old contents are stale anyway: a state counts only once
            // stamped with this search's generation), so that the pages a search never
            // reaches are never touched: a warehouse map's cells × horizon is ~9 M states.
            self.g = vec![0.0; size];
            self.parent = vec![0; size];
            self.stamp = vec![0; size];
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        let generation = self.generation;
        self.open.clear(moves.unit_cost && c.whole());
        let settle = c.settle();
        let goal_xy = map.xy(goal);
        let s0 = start as u32;
        self.stamp[start] = generation;
        self.g[start] = 0.0;
        self.parent[start] = u32::MAX;
        self.open.push(moves.heuristic(map, start, goal), 0.0, s0);
        while let Some((g, state)) = self.open.pop() {
            let s = state as usize;
            if g > self.g[s] {
                continue; // a stale heap entry
            }
            let (cell, t) = (s % n, s / n);
            if cell == goal && t >= settle {
                return Some(Planned {
                    path: self.unwind(s, n),
                    cost: g,
                });
            }
            if t == horizon {
                continue;
            }
            // Coordinates from the offsets: no division per successor.
            let (x, y) = map.xy(cell);
            let hz = moves.heuristic_z(map, cell, goal);
            for &(dx, dy) in moves.offsets() {
                let Some(next) = moves.neighbour(map, cell, x, y, dx, dy) else {
                    continue;
                };
                let base = moves.offset_cost(cell, goal, dx, dy);
                let h =
                    || moves.heuristic_xy(((x as i64 + dx) as usize, (y as i64 + dy) as usize), goal_xy) + hz;
                self.relax(c, state, g, t, n, cell, next, base, h);
            }
            if map.climb {
                for next in moves.climbs(map, cell) {
                    let base = moves.climb_cost(map, cell, next);
                    let h = || moves.heuristic_xy((x, y), goal_xy) + moves.heuristic_z(map, next, goal);
                    self.relax(c, state, g, t, n, cell, next, base, h);
                }
            }
        }
        None
    }

    /// Offers state (`next`, t + 1), reached from `state` (`cell` at t, cost so far `g`) by a
    /// move costing `base` plus what the others impose, to the open list with heuristic `h`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn relax(
        &mut self,
        c: &impl Constraints,
        state: u32,
        g: f64,
        t: usize,
        n: usize,
        cell: Cell,
        next: Cell,
        base: f64,
        h: impl FnOnce() -> f64,
    ) {
        let generation = self.generation;
        let ns = (t + 1) * n + next;
        let seen = self.stamp[ns] == generation;
        if seen && g + base >= self.g[ns] {
            // No extra cost (never negative) could make this way better: the answer
            // does not depend on what the others impose here, so it is not looked up.
            return;
        }
        let extra = c.cost(cell, next, t);
        if !extra.is_finite() {
            return;
        }
        let ng = g + base + extra;
        if !seen || ng < self.g[ns] {
            self.stamp[ns] = generation;
            self.g[ns] = ng;
            self.parent[ns] = state;
            self.open.push(ng + h(), ng, ns as u32);
        }
    }

    fn unwind(&self, mut s: usize, n: usize) -> Vec<Cell> {
        let mut path = vec![s % n];
        while self.parent[s] != u32::MAX {
            s = self.parent[s] as usize;
            path.push(s % n);
        }
        path.reverse();
        path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constraint that makes some (cell, time) pairs expensive.
    struct Tolls(Vec<(Cell, usize, f64)>);
    impl Constraints for Tolls {
        fn cost(&self, _: Cell, b: Cell, t: usize) -> f64 {
            self.0
                .iter()
                .filter(|(c, tt, _)| *c == b && *tt == t + 1)
                .map(|x| x.2)
                .sum()
        }
        fn settle(&self) -> usize {
            self.0.iter().map(|x| x.1).max().unwrap_or(0)
        }
    }

    /// Exhaustive search over every move sequence up to `depth` steps.
    fn brute(map: &GridMap, start: Cell, goal: Cell, moves: &Moves, depth: usize, c: &Tolls) -> f64 {
        fn go(
            map: &GridMap,
            goal: Cell,
            moves: &Moves,
            c: &Tolls,
            path: &mut Vec<Cell>,
            depth: usize,
            best: &mut f64,
        ) {
            let t = path.len() - 1;
            let cell = path[t];
            if cell == goal && t >= c.settle() {
                let cost: f64 = (0..t)
                    .map(|w| {
                        moves.edge_cost(map, path[w], path[w + 1], goal) + c.cost(path[w], path[w + 1], w)
                    })
                    .sum();
                *best = best.min(cost);
            }
            if t == depth {
                return;
            }
            let (x, y) = map.xy(cell);
            let planar = moves
                .offsets()
                .iter()
                .filter_map(|&(dx, dy)| moves.neighbour(map, cell, x, y, dx, dy));
            let next: Vec<Cell> = planar.chain(moves.climbs(map, cell)).collect();
            for next in next {
                path.push(next);
                go(map, goal, moves, c, path, depth, best);
                path.pop();
            }
        }
        let mut best = f64::INFINITY;
        go(map, goal, moves, c, &mut vec![start], depth, &mut best);
        best
    }

    #[test]
    fn time_expanded_astar_matches_brute_force_on_small_grids() {
        let mut map = GridMap::parse_map(
            std::path::Path::new("t"),
            "type octile\nheight 3\nwidth 3\nmap\n...\n.@.\n...\n",
        )
        .unwrap();
        let cases = [
            (0, 8, vec![]),
            (0, 8, vec![(1, 1, 5.0), (2, 2, 5.0)]),
            (0, 2, vec![(1, 1, 9.0), (1, 2, 9.0), (2, 3, 0.5)]),
            (6, 2, vec![(3, 1, 2.0), (7, 1, 2.0), (3, 2, 2.0)]),
        ];
        let mut s = Searcher::default();
        for moves in [
            Moves::MAPF,
            Moves {
                connectivity: Connectivity::Eight,
                unit_cost: false,
                wait_cost: 0.5,
            },
        ] {
            for (start, goal, tolls) in &cases {
                let c = Tolls(tolls.clone());
                let got = s
                    .plan(&map, *start, *goal, &moves, 6, &c)
                    .expect("reachable")
                    .cost;
                let want = brute(&map, *start, *goal, &moves, 6, &c);
                assert!(
                    (got - want).abs() < 1e-9,
                    "{moves:?} {start}->{goal} {tolls:?}: {got} vs {want}"
                );
            }
        }
        // An open 4 × 4 grid, 8-connected: the diagonal costs 3√2.
        map = GridMap::open(4, 4, 1.0);
        let m8 = Moves {
            connectivity: Connectivity::Eight,
            unit_cost: false,
            wait_cost: 1.0,
        };
        let p = s.plan(&map, 0, 15, &m8, 10, &Alone).unwrap();
        assert!((p.cost - 3.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
        assert_eq!(p.path.len(), 4);
    }

    /// In three layers (0, 1 and 3 cells deep) with a wall in each: the search climbs
    /// between layers at their depth's cost, and matches brute force.
    #[test]
    fn layered_astar_matches_brute_force() {
        let plane = GridMap::parse_map(
            std::path::Path::new("t"),
            "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n",
        )
        .unwrap();
        let map = plane.with_layers(&[0.0, 1.0, 3.0], true);
        let m8 = Moves {
            connectivity: Connectivity::Eight,
            unit_cost: false,
            wait_cost: 0.5,
        };
        let mut s = Searcher::default();
        let (top, bottom) = (map.cell_in(0, 0, 0), map.cell_in(2, 0, 2));
        for (start, goal, tolls) in [
            (top, bottom, vec![]),
            (top, map.cell_in(0, 0, 2), vec![]),
            (bottom, top, vec![(map.cell_in(2, 1, 2), 1, 9.0)]),
        ] {
            let c = Tolls(tolls);
            let got = s.plan(&map, start, goal, &m8, 7, &c).expect("reachable").cost;
            assert!((got - brute(&map, start, goal, &m8, 7, &c)).abs() < 1e-9);
        }
        // Straight down from layer 0 to layer 2: 3 cells of depth.
        let p = s.plan(&map, top, map.cell_in(0, 0, 2), &m8, 7, &Alone).unwrap();
        assert_eq!(p.cost, 3.0);
        assert_eq!(m8.path_cost(&map, &p.path), 3.0);
        assert!(m8.reachable(&map, top, bottom));
    }

    #[test]
    fn waiting_at_the_goal_is_free_and_arrival_counts() {
        let map = GridMap::open(3, 1, 1.0);
        let c = Tolls(vec![(0, 6, 0.0)]); // forces the search to run until t = 6
        let p = Searcher::default()
            .plan(&map, 0, 2, &Moves::MAPF, 10, &c)
            .unwrap();
        assert_eq!(p.path.len(), 7);
        assert_eq!(arrival(&p.path), 2);
        assert_eq!(Moves::MAPF.path_cost(&map, &p.path), 2.0);
    }
}
