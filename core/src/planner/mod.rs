//! Path planning (ARCHITECTURE.md §7): grid maps, time-expanded A*, and Distributed Path Consensus
//! with its baselines. Pure computation on grids; files are read by the caller.

pub mod dpc;
mod footprint;
pub mod grid;
pub mod instances;
mod others;
mod problem;
pub mod reach;
pub mod reservations;
mod responses;
pub mod search;
mod untangle;
mod violations;
mod water;

pub use dpc::PairViolation;
pub use dpc::{
    PiGraph, Plan, PlannerKind, Problem, infeasible_pairs, makespan, plan, respond, spanning_tree,
    sum_of_costs, violations, weight_step,
};
pub use grid::{Cell, GridMap, Task, parse_scen};
pub use problem::Pi;
pub use reach::Reach;
pub use reservations::Reservations;
pub use search::Searcher;
pub use search::{Connectivity, Moves};
pub use water::{grid_around, open_water};

/// A planning job: the grid, the problem, and how grid steps map to metres and seconds.
pub struct Job {
    pub map: GridMap,
    pub problem: Problem,
    /// World coordinates of cell (0, 0)'s centre; cells are `map.cell_m` wide.
    pub origin: [f64; 2],
    pub step_s: f64,
}

impl Job {
    /// A cell's depth, m, on a grid with depth layers (`None` in the plane).
    pub fn depth_m(&self, c: Cell) -> Option<f64> {
        (self.map.layers() > 1 || self.map.climb).then(|| self.map.z(c) * self.map.cell_m)
    }
}
