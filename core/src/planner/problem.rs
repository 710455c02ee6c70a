//! A planning problem: the agents' tasks, how they move, and the pairwise constraints.

use std::sync::Arc;

use super::grid::{Cell, GridMap, Task};
use super::reach::Reach;
use super::search::Moves;

/// The communication constraint π_kl (paper Eq. 6).
#[derive(Debug, Clone, PartialEq)]
pub enum Pi {
    /// A distance, in cells (the paper's π).
    Cells(f64),
    /// The channel's reach at the cells' depths (`planner.pi = "channel"`): a dB of SNR
    /// short weighs as a cell beyond π.
    Channel(Arc<Reach>),
}

/// A planning problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub tasks: Vec<Task>,
    pub moves: Moves,
    /// π for the pairs in `contact` (None: no communication constraint).
    pub pi: Option<Pi>,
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

impl Problem {
    /// How far cells `a` and `b`, `d` cells apart, fall short of π: cells beyond a distance
    /// π, or dB below the channel's; 0 where π holds or there is none.
    #[inline]
    pub fn shortfall(&self, map: &GridMap, a: Cell, b: Cell, d: f64) -> f64 {
        match &self.pi {
            Some(Pi::Cells(pi)) if d > *pi => d - pi,
            Some(Pi::Channel(reach)) => reach.shortfall_db(map, a, b),
            _ => 0.0,
        }
    }

    /// π as a distance in cells, if it is one.
    pub fn pi_cells(&self) -> Option<f64> {
        match self.pi {
            Some(Pi::Cells(pi)) => Some(pi),
            _ => None,
        }
    }
}
