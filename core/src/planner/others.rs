//! What the other agents' paths impose on one agent's search: DPC's weighted penalties
//! (Eq. 32) or prioritized planning's hard constraints.

use std::cell::RefCell;

use rustc_hash::FxHashMap as HashMap;

use super::footprint::Footprint;
use super::grid::{Cell, GridMap, Task};
use super::problem::Problem;
use super::reservations::Reservations;
use super::search::{Constraints, Planned, Searcher, at, horizon};

/// What the other agents impose on agent `me`: weighted penalties (DPC) or hard
/// constraints (prioritized planning).
pub(super) struct Imposed<'a> {
    map: &'a GridMap,
    problem: &'a Problem,
    paths: &'a [Vec<Cell>],
    /// Where the others are: a table that may hold more agents than count (`me` among them).
    table: &'a Reservations,
    /// The agents that count: those given a weight.
    counts: Vec<bool>,
    contact: Vec<bool>,
    /// w_me,l by agent: ∞ for a hard constraint, 0 for an agent that does not count.
    weight_of: Vec<f64>,
    /// The agents whose distance can cost something (all with a safety radius, else the
    /// contact pairs), with their weights, in `weights` order.
    distance_terms: Vec<(usize, f64)>,
    /// π as a distance in cells on a planar map: the distance terms' fast path (else
    /// [`Imposed::distance_cost`] weighs depth and the channel's reach).
    planar_pi: Option<f64>,
    planar: bool,
    pub(super) settle: usize,
    /// The agents that count at (a, t + 1), each with its cell at t, for the last (a, t) a
    /// cost was asked from: the swap test of every move out of one state, looked up once.
    entering: RefCell<Entering>,
    /// The states the search has looked up in the table, if asked to keep them.
    looked_up: Option<RefCell<Footprint>>,
}

/// A state (a, t) and the agents entering a at t + 1, each with its cell at t.
type Entering = ((Cell, usize), Vec<(usize, Cell)>);

impl<'a> Imposed<'a> {
    /// `paths[l]` is filed in `table` for every `l` in `weights`, whose lists run in
    /// `weights` order.
    pub(super) fn new(
        map: &'a GridMap,
        problem: &'a Problem,
        me: usize,
        paths: &'a [Vec<Cell>],
        table: &'a Reservations,
        weights: Vec<(usize, f64)>,
    ) -> Self {
        let n = problem.tasks.len().max(paths.len());
        let mut counts = vec![false; n];
        let mut weight_of = vec![0.0; n];
        let mut settle = 0;
        for &(l, w) in &weights {
            counts[l] = true;
            weight_of[l] = w;
            settle = settle.max(paths[l].len() - 1);
        }
        let mut contact = vec![false; n];
        if problem.connected {
            // A connected team: every pair DPC has weighed (a tree edge that was too long) is
            // pulled back within π.
            for &(l, w) in &weights {
                contact[l] |= w > 0.0 && w.is_finite();
            }
        }
        for &(k, l) in &problem.contact {
            if k == me {
                contact[l] = true;
            } else if l == me {
                contact[k] = true;
            }
        }
        let distance_terms = weights
            .iter()
            .copied()
            .filter(|&(l, _)| problem.r_safe_cells > 0.0 || (problem.pi.is_some() && contact[l]))
            .collect();
        Imposed {
            map,
            problem,
            paths,
            table,
            counts,
            contact,
            weight_of,
            distance_terms,
            planar_pi: problem.pi_cells(),
            planar: map.layers() == 1 && !matches!(problem.pi, Some(crate::planner::Pi::Channel(_))),
            settle,
            entering: RefCell::new(((usize::MAX, 0), Vec::new())),
            looked_up: None,
        }
    }

    /// Keeps the states the search looks up, for [`Imposed::depends_on`].
    pub(super) fn keeping_track(mut self) -> Self {
        self.looked_up = Some(RefCell::new(Footprint::new(self.map.cells())));
        self
    }

    /// What the answer depended on besides the weights: the states looked up in the table,
    /// the agents whose distance counted, and the time the others settle.
    pub(super) fn depends_on(self) -> Depends {
        Depends {
            looked_up: self.looked_up.map(RefCell::into_inner).unwrap_or_default(),
            distance: self.distance_terms.iter().map(|d| d.0).collect(),
            settle: self.settle,
        }
    }

    /// The cheapest path for `task` against these constraints: its best response.
    pub(super) fn answer(&self, s: &mut Searcher, task: &Task) -> Option<Planned> {
        let horizon = horizon(self.map, self.settle);
        s.plan(
            self.map,
            task.start,
            task.goal,
            &self.problem.moves,
            horizon,
            self,
        )
    }

    fn weight(&self, l: usize) -> f64 {
        self.weight_of[l]
    }

    /// The agents that count at `c` at time `t` (moving or resting).
    fn at(&self, c: Cell, t: usize, mut f: impl FnMut(usize)) {
        if let Some(f) = &self.looked_up {
            f.borrow_mut().mark(c, t);
        }
        self.table.at(c, t, |l| {
            if self.counts[l] {
                f(l)
            }
        });
    }
}

/// What a search against [`Imposed`] read: it comes out the same against any paths that put
/// the same agents (moving or resting) on these states, keep these agents' paths and settle
/// at the same time.
pub(super) struct Depends {
    pub looked_up: Footprint,
    pub distance: Vec<usize>,
    pub settle: usize,
}

/// A weighted violation: ∞ when the weight is (hard constraint), else w · amount.
fn weighted(w: f64, amount: f64) -> f64 {
    if w.is_infinite() {
        f64::INFINITY
    } else {
        w * amount
    }
}

impl Imposed<'_> {
    /// The distance terms of a move to `b` at t + 1 where depth or the channel's reach count:
    /// closer than r_safe through depth, and how far each contact pair falls short of π.
    #[inline(never)]
    fn distance_cost(&self, b: Cell, t: usize) -> f64 {
        let p = self.problem;
        let here = self.map.centre(b);
        let mut c = 0.0;
        for &(l, w) in &self.distance_terms {
            let other = at(&self.paths[l], t + 1);
            let d = self.map.dist_to(here, other);
            if d > 0.0 && d < p.r_safe_cells {
                c += weighted(w, p.r_safe_cells - d);
            }
            if self.contact[l] {
                let short = p.shortfall(self.map, b, other, d);
                if short > 0.0 {
                    c += weighted(w, short);
                }
            }
        }
        c
    }
}

impl Constraints for Imposed<'_> {
    fn cost(&self, a: Cell, b: Cell, t: usize) -> f64 {
        let mut c = 0.0;
        // Vertex conflicts at t + 1, and swaps over (t, t + 1).
        self.at(b, t + 1, |l| c += weighted(self.weight(l), 1.0));
        if a != b {
            let mut entering = self.entering.borrow_mut();
            let (from, agents) = &mut *entering;
            if *from != (a, t) {
                *from = (a, t);
                agents.clear();
                self.at(a, t + 1, |l| agents.push((l, at(&self.paths[l], t))));
                // Where each was at t is a lookup too: the swap test depends on it.
                if let Some(f) = &self.looked_up {
                    agents.iter().for_each(|&(_, c)| f.borrow_mut().mark(c, t));
                }
            }
            for &(l, before) in agents.iter() {
                if before == b {
                    c += weighted(self.weight(l), 1.0);
                }
            }
        }
        let p = self.problem;
        if !self.planar {
            c += self.distance_cost(b, t);
        } else if p.r_safe_cells > 0.0 || self.planar_pi.is_some() {
            for &(l, w) in &self.distance_terms {
                let d = self.map.planar_dist(b, at(&self.paths[l], t + 1));
                if d > 0.0 && d < p.r_safe_cells {
                    c += weighted(w, p.r_safe_cells - d);
                }
                if let Some(pi) = self.planar_pi
                    && self.contact[l]
                    && d > pi
                {
                    c += weighted(w, d - pi);
                }
            }
        }
        // Eq. 32: the penalty enters the edge cost twice (w_kl = w_lk, both sides' terms).
        2.0 * c
    }

    fn settle(&self) -> usize {
        self.settle
    }

    fn whole(&self) -> bool {
        self.distance_terms.is_empty()
    }
}

/// The pair weights w_k,l by agent: for each agent the others it has a weight with. Built
/// once an iteration, so that each best response reads its row without a hash lookup per
/// agent.
pub(super) struct ByAgent(Vec<Vec<(usize, f64)>>);

impl ByAgent {
    pub(super) fn new(k: usize, weights: &HashMap<(usize, usize), f64>) -> Self {
        let mut rows = vec![Vec::new(); k];
        for (&(a, b), &w) in weights {
            rows[a].push((b, w));
            rows[b].push((a, w));
        }
        ByAgent(rows)
    }

    /// w_i,l for every agent l but `i` and `except`, in order: 0 where none.
    pub(super) fn row(&self, i: usize, except: usize) -> Vec<(usize, f64)> {
        let k = self.0.len();
        let mut row: Vec<(usize, f64)> = (0..k)
            .filter(|&l| l != i && l != except)
            .map(|l| (l, 0.0))
            .collect();
        for &(l, w) in &self.0[i] {
            if l != except {
                row[l - usize::from(l > i) - usize::from(l > except)].1 = w;
            }
        }
        row
    }
}
