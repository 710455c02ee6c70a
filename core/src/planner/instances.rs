//! Benchmark instances whose communication constraint binds and can be kept: MovingAI-format
//! scenario lists in which consecutive agents (k, k + 1) are within π of each other at their
//! starts and at their goals, so a chain, and with it the whole team's range graph, is
//! connected at both ends. Seeded: the same map, count, π and seed give the same file.
//!
//! Placement: every start and goal lies in the map's largest 4-connected region (so every
//! goal is reachable); agent 0's start is uniform over that region and agent k's uniform over
//! its free cells within π of agent k − 1's start and not yet taken; goals likewise, from
//! their own uniform first cell. A placement that runs into a dead end is drawn again.

use rand::RngExt;

use super::grid::{Cell, GridMap, Task};

/// Draws a placement at most this many times before giving up.
const ATTEMPTS: usize = 1000;

/// Why no instance was generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenerateError {
    #[error("the map's largest open region has {cells} cells, fewer than {needed} starts and goals")]
    TooSmall { cells: usize, needed: usize },
    #[error("no placement of {k} agents within pi = {pi} found in {ATTEMPTS} draws")]
    NoPlacement { k: usize, pi: f64 },
}

/// `k` tasks on `map` with consecutive starts, and consecutive goals, within `pi` cells
/// (between cell centres), and the 4-connected shortest length of each.
pub fn generate(map: &GridMap, k: usize, pi: f64, seed: u64) -> Result<Vec<(Task, usize)>, GenerateError> {
    let region = largest_region(map);
    if region.len() < 2 * k {
        return Err(GenerateError::TooSmall {
            cells: region.len(),
            needed: 2 * k,
        });
    }
    let mut rng = crate::seed::stream(seed, "scen-generator", k as u64);
    let mut chain = |taken: &mut Vec<bool>| -> Option<Vec<Cell>> {
        let mut cells = Vec::with_capacity(k);
        let first = region[rng.random_range(0..region.len())];
        taken[first] = true;
        cells.push(first);
        while cells.len() < k {
            let last = *cells.last().expect("one cell");
            let near: Vec<Cell> = region
                .iter()
                .copied()
                .filter(|&c| !taken[c] && map.dist(c, last) <= pi)
                .collect();
            if near.is_empty() {
                return None;
            }
            let c = near[rng.random_range(0..near.len())];
            taken[c] = true;
            cells.push(c);
        }
        Some(cells)
    };
    for _ in 0..ATTEMPTS {
        let mut taken_starts = vec![false; map.cells()];
        let mut taken_goals = vec![false; map.cells()];
        let (Some(starts), Some(goals)) = (chain(&mut taken_starts), chain(&mut taken_goals)) else {
            continue;
        };
        return Ok(starts
            .into_iter()
            .zip(goals)
            .map(|(start, goal)| (Task { start, goal }, bfs_length(map, start, goal)))
            .collect());
    }
    Err(GenerateError::NoPlacement { k, pi })
}

/// The tasks as a MovingAI `.scen` file (`version 1`; bucket, map, width, height, start x,
/// start y, goal x, goal y, optimal length; tab-separated).
pub fn scen_text(map_name: &str, map: &GridMap, tasks: &[(Task, usize)]) -> String {
    let mut out = String::from("version 1\n");
    for (t, len) in tasks {
        let ((sx, sy), (gx, gy)) = (map.xy(t.start), map.xy(t.goal));
        out += &format!(
            "0\t{map_name}\t{}\t{}\t{sx}\t{sy}\t{gx}\t{gy}\t{len}\n",
            map.width, map.height
        );
    }
    out
}

/// The free cells 4-connected to each other in the largest group, in cell order.
fn largest_region(map: &GridMap) -> Vec<Cell> {
    let mut label = vec![usize::MAX; map.cells()];
    let mut best: Vec<Cell> = Vec::new();
    for c in 0..map.cells() {
        if !map.is_free(c) || label[c] != usize::MAX {
            continue;
        }
        let mut group = vec![c];
        label[c] = c;
        let mut i = 0;
        while i < group.len() {
            for n in neighbours(map, group[i]) {
                if label[n] == usize::MAX {
                    label[n] = c;
                    group.push(n);
                }
            }
            i += 1;
        }
        if group.len() > best.len() {
            best = group;
        }
    }
    best.sort_unstable();
    best
}

fn neighbours(map: &GridMap, c: Cell) -> impl Iterator<Item = Cell> + '_ {
    let (x, y) = map.xy(c);
    [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
        .into_iter()
        .filter_map(move |(dx, dy)| {
            let (nx, ny) = (x as i64 + dx, y as i64 + dy);
            map.in_bounds(nx, ny).then(|| map.cell(nx as usize, ny as usize))
        })
        .filter(|&n| map.is_free(n))
}

/// 4-connected shortest path length (breadth-first), the MovingAI optimal length of a
/// 4-connected instance.
fn bfs_length(map: &GridMap, from: Cell, to: Cell) -> usize {
    let mut dist = vec![usize::MAX; map.cells()];
    dist[from] = 0;
    let mut queue = std::collections::VecDeque::from([from]);
    while let Some(c) = queue.pop_front() {
        if c == to {
            return dist[c];
        }
        for n in neighbours(map, c) {
            if dist[n] == usize::MAX {
                dist[n] = dist[c] + 1;
                queue.push_back(n);
            }
        }
    }
    usize::MAX // unreachable: not within one region (never, by construction)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::{Pi, Problem, infeasible_pairs, parse_scen, search::Moves};

    #[test]
    fn generated_instances_keep_pi_at_both_ends_and_read_back() {
        let text = "type octile\nheight 6\nwidth 12\nmap\n............\n.@@@@@@@@@@.\n.@........@.\n.@..@@@@..@.\n.@........@.\n............\n";
        let map = GridMap::parse_map(std::path::Path::new("m.map"), text).unwrap();
        let tasks = generate(&map, 8, 2.0, 7).unwrap();
        assert_eq!(
            tasks,
            generate(&map, 8, 2.0, 7).unwrap(),
            "seeded: the same instance"
        );
        assert_ne!(tasks, generate(&map, 8, 2.0, 8).unwrap());
        for w in tasks.windows(2) {
            assert!(map.dist(w[0].0.start, w[1].0.start) <= 2.0);
            assert!(map.dist(w[0].0.goal, w[1].0.goal) <= 2.0);
        }
        let scen = scen_text("m.map", &map, &tasks);
        let read = parse_scen(std::path::Path::new("m.scen"), &scen, 8, &map).unwrap();
        assert_eq!(read, tasks.iter().map(|t| t.0).collect::<Vec<_>>());
        // The chain's pairs are all feasible: nothing to refuse before planning.
        let p = Problem {
            tasks: read,
            moves: Moves::MAPF,
            pi: Some(Pi::Cells(2.0)),
            contact: (0..7).map(|k| (k, k + 1)).collect(),
            connected: false,
            r_safe_cells: 0.0,
            max_iterations: 10,
            weight_step: 1.0,
            threads: 1,
        };
        assert!(infeasible_pairs(&map, &p).is_empty());
        // The inner ring is enclosed by walls except where it opens; lengths are BFS lengths.
        assert_eq!(bfs_length(&map, map.cell(0, 0), map.cell(11, 0)), 11);
    }
}
