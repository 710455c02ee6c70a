//! Path planning (DESIGN §7): grid maps, time-expanded A*, and Distributed Path Consensus
//! with its baselines. Pure computation on grids; files are read by the caller.

pub mod dpc;
pub mod grid;
pub mod search;

pub use dpc::{Plan, PlannerKind, Problem, makespan, plan, respond, sum_of_costs, violations};
pub use grid::{Cell, GridMap, Task, parse_scen};
pub use search::Searcher;
pub use search::{Connectivity, Moves};

/// A planning job: the grid, the problem, and how grid steps map to metres and seconds.
pub struct Job {
    pub map: GridMap,
    pub problem: Problem,
    /// World coordinates of cell (0, 0)'s centre; cells are `map.cell_m` wide.
    pub origin: [f64; 2],
    pub step_s: f64,
}
