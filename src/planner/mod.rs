//! Path planning (DESIGN §7): grid maps, time-expanded A*, and Distributed Path Consensus
//! with its baselines. Pure computation on grids; files are read by the caller.

pub mod dpc;
pub mod grid;
pub mod search;

pub use dpc::{Plan, PlannerKind, Problem, makespan, plan, respond, sum_of_costs, violations};
pub use grid::{Cell, GridMap, Task, parse_scen};
pub use search::Searcher;
pub use search::{Connectivity, Moves};
