//! Path planning (ARCHITECTURE.md §7): grid maps, time-expanded A*, and Distributed Path Consensus
//! with its baselines. Pure computation on grids; files are read by the caller.

pub mod dpc;
mod footprint;
pub mod grid;
pub mod instances;
mod others;
mod problem;
pub mod reservations;
mod responses;
pub mod search;
mod untangle;
mod violations;

pub use dpc::{
    PiGraph, Plan, PlannerKind, Problem, infeasible_pairs, makespan, plan, respond, spanning_tree,
    sum_of_costs, violations,
};
pub use grid::{Cell, GridMap, Task, parse_scen};
pub use reservations::Reservations;
pub use search::Searcher;
pub use search::{Connectivity, Moves};

/// The open grid around `points` with `margin_m` of water on every side: the world
/// coordinates of cell (0, 0) (whole metres) and the width and height in cells of `cell_m`,
/// as floats, so that a caller can refuse an absurd size before anything is allocated.
pub fn grid_around(points: &[[f64; 2]], margin_m: f64, cell_m: f64) -> ([f64; 2], [f64; 2]) {
    let min = |i: usize| points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min) - margin_m;
    let max = |i: usize| points.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max) + margin_m;
    let origin = [min(0).floor(), min(1).floor()];
    let size = |i: usize| ((max(i) - origin[i]) / cell_m).ceil() + 1.0;
    (origin, [size(0), size(1)])
}

/// A planning job: the grid, the problem, and how grid steps map to metres and seconds.
pub struct Job {
    pub map: GridMap,
    pub problem: Problem,
    /// World coordinates of cell (0, 0)'s centre; cells are `map.cell_m` wide.
    pub origin: [f64; 2],
    pub step_s: f64,
}
