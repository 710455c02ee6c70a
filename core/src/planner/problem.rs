//! A planning problem: the agents' tasks, how they move, and the pairwise constraints.

use super::grid::Task;
use super::search::Moves;

/// A planning problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub tasks: Vec<Task>,
    pub moves: Moves,
    /// π in cells for the pairs in `contact` (None: no communication constraint).
    pub pi_cells: Option<f64>,
    /// Pairs (k, l), k < l, that must stay within π.
    pub contact: Vec<(usize, usize)>,
    /// The range graph of the whole team (edges within π) must stay connected at every step
    /// (connected MAPF); its spanning tree's edges longer than π are the violations.
    pub connected: bool,
    /// Pairs closer than this (cells) violate safety; 0: only collisions count.
    pub r_safe_cells: f64,
    /// DPC gives up after this many iterations (the plan is then not solved).
    pub max_iterations: usize,
    /// How much a violated pair's weight grows per iteration (Eq. 31).
    pub weight_step: f64,
    /// Threads DPC's best responses may use (1: the caller's alone). The plan is the same
    /// for any count (responses.rs).
    pub threads: usize,
}
