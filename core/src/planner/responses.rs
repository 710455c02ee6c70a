//! One Gauss–Seidel sweep of best responses (Eq. 33): the agents answer in order, each
//! against the others' latest paths. With more threads, each thread takes the next agent in
//! the order as soon as it is free and answers against the paths as far as they are settled
//! then; answers are accepted in order, and one computed ahead is kept only if it could not
//! have come out otherwise: its search looked up no cell whose occupancy a later-accepted
//! answer changed, no changed path counted by distance, and the others settle at the same
//! time. Otherwise it is computed again. The plans are those of one thread for any thread
//! count (speculation with in-order validation, as thread-level speculation runs loops).

use std::sync::{Arc, Condvar, Mutex};

use super::footprint::Footprint;
use super::grid::{Cell, GridMap};
use super::others::{ByAgent, Depends, Imposed};
use super::problem::Problem;
use super::reservations::Reservations;
use super::search::{Searcher, at};

/// Each agent of `order` in turn answers the others' latest paths; the answers replace its
/// path in `paths` and `table`. Uses one thread per searcher (the first is this one).
pub(super) fn sweep(
    map: &GridMap,
    p: &Problem,
    searchers: &mut [Searcher],
    table: &mut Reservations,
    paths: &mut Vec<Vec<Cell>>,
    order: &[usize],
    weights: &ByAgent,
) {
    let (mine, helpers) = searchers.split_first_mut().expect("one searcher at least");
    let ask = Ask { map, p, weights };
    if helpers.is_empty() || !ask.independent() {
        for &i in order {
            if let Some(path) = ask.answer(mine, (table, paths), i, false).path {
                table.refile(paths, i, path);
            }
        }
        return;
    }
    let board = Mutex::new(Board::new(order, paths, helpers.len() + 1, map.cells()));
    let wake = Condvar::new();
    let (ask, board, wake) = (&ask, &board, &wake);
    std::thread::scope(|scope| {
        for s in helpers.iter_mut() {
            let (mut table, mut paths) = (table.clone(), paths.clone());
            scope.spawn(move || ask.work(order, board, wake, s, (&mut table, &mut paths)));
        }
        ask.work(order, board, wake, mine, (table, paths));
    });
}

/// What every answer of a sweep shares.
struct Ask<'a> {
    map: &'a GridMap,
    p: &'a Problem,
    weights: &'a ByAgent,
}

/// An agent's answer (its new path, if it has one) and what it depended on.
struct Answer {
    path: Option<Vec<Cell>>,
    depends: Depends,
}

/// An accepted answer, in the order: the agent, its new path if it changed, and the states
/// whose occupancy that changed.
struct Accepted {
    agent: usize,
    path: Option<Vec<Cell>>,
    changed: Footprint,
}

/// How many places past the last accepted answer may be started, per thread (on two
/// threads, 2 · AHEAD places). Deeper, more answers are refused: random-32-32-10 at K = 200
/// on two threads refused 295 of 2415 answers at 1 per thread, 685 of 2805 at 2, 1027 of
/// 3147 at 4 (counted in one-off runs); shallower, the threads wait more for each other.
const AHEAD: usize = 2;

/// The sweep's shared state.
struct Board<'o> {
    order: &'o [usize],
    /// The answers accepted so far: `accepted[n]` is `order[n]`'s.
    accepted: Vec<Arc<Accepted>>,
    /// Answers waiting for their turn, by place in the order: how many answers were accepted
    /// when it started, and the answer.
    waiting: Vec<Option<(usize, Answer)>>,
    /// Places handed out so far (in order), and a place refused, to be answered again.
    handed: usize,
    again: Option<usize>,
    /// Every agent's path with the accepted answers.
    paths: Vec<Vec<Cell>>,
    /// How far ahead of the accepted answers a thread may start one.
    ahead: usize,
    /// The map's cells.
    cells: usize,
}

impl<'o> Board<'o> {
    fn new(order: &'o [usize], paths: &[Vec<Cell>], threads: usize, cells: usize) -> Self {
        Board {
            order,
            accepted: Vec::with_capacity(order.len()),
            waiting: order.iter().map(|_| None).collect(),
            handed: 0,
            again: None,
            paths: paths.to_vec(),
            ahead: AHEAD * threads,
            cells,
        }
    }

    /// The next place to answer, if any may start now.
    fn next(&mut self) -> Option<usize> {
        if let Some(n) = self.again.take() {
            return Some(n);
        }
        (self.handed < self.order.len() && self.handed < self.accepted.len() + self.ahead).then(|| {
            self.handed += 1;
            self.handed - 1
        })
    }

    /// Accepts the waiting answers in order while each still holds.
    fn accept(&mut self) {
        while let Some((read, a)) = self.waiting.get_mut(self.accepted.len()).and_then(Option::take) {
            let n = self.accepted.len();
            let i = self.order[n];
            if !self.holds(&a.depends, read, i) {
                self.again = Some(n);
                return;
            }
            let path = a.path.filter(|q| *q != self.paths[i]);
            let changed = match &path {
                Some(q) => changes(&self.paths[i], q, self.cells),
                None => Footprint::default(),
            };
            if let Some(q) = &path {
                self.paths[i] = q.clone();
            }
            self.accepted.push(Arc::new(Accepted {
                agent: i,
                path,
                changed,
            }));
        }
    }

    /// Whether an answer for agent `i` that started with `read` answers accepted is what
    /// it would be now.
    fn holds(&self, d: &Depends, read: usize, i: usize) -> bool {
        let since = &self.accepted[read..];
        let settle = (self.paths.iter().enumerate())
            .filter(|&(l, _)| l != i)
            .map(|(_, q)| q.len() - 1)
            .max()
            .unwrap_or(0);
        d.settle == settle
            && since.iter().all(|x| {
                x.path.is_none() || (!d.distance.contains(&x.agent) && !d.looked_up.meets(&x.changed))
            })
    }
}

impl Ask<'_> {
    /// Agent `i`'s best response to everyone's `paths` (filed in `table`).
    /// `ahead`: it may be checked later (what it looked up is kept).
    fn answer(
        &self,
        s: &mut Searcher,
        (table, paths): (&Reservations, &[Vec<Cell>]),
        i: usize,
        ahead: bool,
    ) -> Answer {
        let (map, p) = (self.map, self.p);
        let mut c = Imposed::new(map, p, i, paths, table, self.weights.row(i, usize::MAX));
        if ahead {
            c = c.keeping_track();
        }
        let path = c.answer(s, &p.tasks[i]).map(|x| x.path);
        Answer {
            path,
            depends: c.depends_on(),
        }
    }

    /// Whether answers computed ahead can hold: not if every agent's cost counts its distance
    /// to every other (a safety radius; π over a connected team's tree of weighed pairs).
    fn independent(&self) -> bool {
        self.p.r_safe_cells == 0.0 && !(self.p.pi.is_some() && self.p.connected)
    }

    /// One thread's part of a sweep: answers places of the order against its own copy of
    /// the paths (`table`, `paths`), brought up to the accepted answers before each, until
    /// every answer is accepted; the copy then holds them all.
    fn work(
        &self,
        order: &[usize],
        board: &Mutex<Board>,
        wake: &Condvar,
        s: &mut Searcher,
        (table, paths): (&mut Reservations, &mut Vec<Vec<Cell>>),
    ) {
        let mut read = 0;
        let mut done: Option<(usize, Answer)> = None;
        loop {
            let (n, news) = {
                let mut b = board.lock().expect("no thread panicked");
                if let Some((n, a)) = done.take() {
                    b.waiting[n] = Some((read, a));
                    b.accept();
                    wake.notify_all();
                }
                let n = loop {
                    if b.accepted.len() == b.order.len() {
                        break None;
                    }
                    if let Some(n) = b.next() {
                        break Some(n);
                    }
                    b = wake.wait(b).expect("no thread panicked");
                };
                (n, b.accepted[read..].to_vec())
            };
            read += news.len();
            for x in news {
                if let Some(q) = &x.path {
                    table.refile(paths, x.agent, q.clone());
                }
            }
            let Some(n) = n else { return };
            done = Some((n, self.answer(s, (table, paths), order[n], true)));
        }
    }
}

/// The states whose occupancy differs between an agent's `old` and `new` paths: where it
/// is, or whether it is moving or resting there (a table lists the moving first).
fn changes(old: &[Cell], new: &[Cell], cells: usize) -> Footprint {
    let mut f = Footprint::new(cells);
    let end = old.len().max(new.len());
    for t in 0..end {
        let (a, b) = (at(old, t), at(new, t));
        if a != b || (t < old.len()) != (t < new.len()) {
            f.mark(a, t);
            f.mark(b, t);
        }
    }
    let (a, b) = (at(old, end), at(new, end));
    if a != b {
        f.mark_from(a, end);
        f.mark_from(b, end);
    }
    f
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};

    use super::*;
    use crate::planner::Pi;
    use crate::planner::dpc::{PlannerKind, plan};
    use crate::planner::grid::Task;
    use crate::planner::instances::generate;
    use crate::planner::search::Moves;

    /// Crowded 10 × 10 maps with a tenth of the cells blocked and 20 to 25 agents, with and without
    /// a π chain: answers computed ahead are refused often, and every plan must still be the
    /// one thread's, iteration count and weights included.
    #[test]
    fn plans_are_the_same_on_one_two_and_four_threads() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..24 {
            let mut map = GridMap::open(10, 10, 1.0);
            for _ in 0..10 {
                map.block(rng.random_range(0..100));
            }
            let pi = case % 3 == 2;
            let tasks: Vec<Task> = if pi {
                // π-keeping chains (the bundled instances' generator).
                let made = generate(&map, 25, 4.0, case);
                made.expect("a chain fits").into_iter().map(|x| x.0).collect()
            } else {
                let mut free: Vec<Cell> = (0..100).filter(|&c| map.is_free(c)).collect();
                let mut pick = |free: &mut Vec<Cell>| free.swap_remove(rng.random_range(0..free.len()));
                let starts: Vec<Cell> = (0..20).map(|_| pick(&mut free)).collect();
                let mut free: Vec<Cell> = (0..100).filter(|&c| map.is_free(c)).collect();
                (starts.iter())
                    .map(|&start| Task {
                        start,
                        goal: pick(&mut free),
                    })
                    .collect()
            };
            let p = Problem {
                contact: if pi {
                    (1..tasks.len()).map(|k| (k - 1, k)).collect()
                } else {
                    vec![]
                },
                pi: pi.then_some(Pi::Cells(4.0)),
                tasks,
                moves: Moves::MAPF,
                connected: false,
                r_safe_cells: 0.0,
                max_iterations: 20,
                weight_step: 1.0,
                threads: 1,
            };
            let one = plan(&map, &p, PlannerKind::Dpc);
            for threads in [2, 4] {
                let many = plan(&map, &Problem { threads, ..p.clone() }, PlannerKind::Dpc);
                assert_eq!(many.paths, one.paths, "case {case}, {threads} threads");
                assert_eq!(many.iterations, one.iterations, "case {case}, {threads} threads");
                assert_eq!(many.weights, one.weights, "case {case}, {threads} threads");
            }
        }
    }

    #[test]
    fn a_change_of_moving_to_resting_at_a_cell_is_a_change() {
        // Same cells until t = 2, but the new path ends at cell 3 at t = 1 and rests there.
        let f = changes(&[1, 3, 3], &[1, 3], 10);
        let mut at_2 = Footprint::new(10);
        at_2.mark(3, 2);
        assert!(f.meets(&at_2));
        let mut at_0 = Footprint::new(10);
        at_0.mark(1, 0);
        assert!(!f.meets(&at_0), "t = 0 is unchanged");
    }
}
