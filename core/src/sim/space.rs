//! Where the agents are: their positions as of the last physics step (what a beacon's
//! ranges, a delivery's measurement and the separation check read), the range-culling grid
//! they are filed in, and the separation check's own thread in large swarms.

use super::separation::{Separation, SeparationThread};
use crate::acoustic::grid::Grid;
use crate::control::V2;
use crate::scenario::Scenario;

/// How far, as a fraction of the reach, agents may move before the culling grid is refiled
/// (when only beacons read it): a beacon then asks for everyone within reach plus the
/// drift of the filed positions, and the exact distance decides as before. The cells are
/// that much wider, and a hair more, so that rounding never puts a drifted neighbour two
/// cells away.
const REFILE_MARGIN: f64 = 0.125;

/// Swarms at least this large use the culling grid when the channel's reach is finite.
const GRID_MIN_AGENTS: usize = 32;

pub(super) struct Space {
    /// Every agent's position, side by side.
    pub(super) positions: Vec<V2>,
    /// Range culling, when the channel's reach is finite and the swarm is large.
    grid: Option<Grid>,
    /// Whether the grid is refiled lazily (else after every step), and how far any agent
    /// has moved since it was filed, at most `REFILE_MARGIN` of the reach.
    lazy: bool,
    pub(super) drift_m: f64,
    /// The separation check on a thread of its own, in swarms with a culling grid.
    beside: Option<SeparationThread>,
}

impl Space {
    /// The space of `sc`'s agents for a channel that reaches `reach_m`.
    pub(super) fn new(sc: &Scenario, reach_m: f64) -> Space {
        let n = sc.agents.len();
        let culled = sc.channel.culling && reach_m.is_finite() && n >= GRID_MIN_AGENTS;
        // The check beside needs a grid of its own; without one it is cheap in place.
        let beside = (culled && !sc.network_only)
            .then(|| {
                SeparationThread::start(
                    sc.metrics.collision_distance_m,
                    sc.controller.avoidance.safe_m,
                    reach_m,
                    n,
                    sc.leader.is_virtual as usize,
                )
            })
            .flatten();
        // Refiled lazily when only beacons read it (links.csv books every agent a beacon's
        // cells hold, and a separation check in place reads the cells).
        let lazy = beside.is_some() && !sc.links_output;
        let grid = culled.then(|| {
            Grid::new(if lazy {
                reach_m * (1.0 + REFILE_MARGIN + 1e-6)
            } else {
                reach_m
            })
        });
        Space {
            positions: Vec::new(),
            grid,
            lazy,
            drift_m: 0.0,
            beside,
        }
    }

    pub(super) fn grid(&self) -> Option<&Grid> {
        self.grid.as_ref()
    }

    /// Takes the agents' new positions and refiles the grid (lazily: only once someone has
    /// drifted more than `REFILE_MARGIN` of `reach_m`).
    pub(super) fn refresh(&mut self, positions: impl Iterator<Item = V2>, reach_m: f64) {
        self.positions.clear();
        self.positions.extend(positions);
        let Some(g) = &mut self.grid else {
            return;
        };
        if self.lazy {
            let drift = g.drift(&self.positions);
            if drift <= REFILE_MARGIN * reach_m {
                self.drift_m = drift;
                return;
            }
            self.drift_m = 0.0;
        }
        g.rebuild(self.positions.iter().copied());
    }

    /// Separations of the agents from `first` on (the virtual leader takes no part): on the
    /// thread beside, or in place into `separation`.
    pub(super) fn check_separation(&mut self, separation: &mut Separation, first: usize) {
        match &mut self.beside {
            Some(b) => b.check(&self.positions),
            None => separation.check(self.grid.as_ref(), &self.positions, first),
        }
    }

    /// The thread beside's tracker, at the end of the run (None if checked in place).
    pub(super) fn finish_separation(&mut self) -> Option<Separation> {
        self.beside.take().map(SeparationThread::finish)
    }
}
