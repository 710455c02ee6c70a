//! True separations between vehicles after every physics step: the least distance of the
//! run; collisions, a collision being a pair that comes closer than the collision distance
//! after being apart (a pair that stays in contact is one collision); and, counted the same
//! way, pairs that come within the design distance r (the avoidance law's
//! `controller.safe_distance_m`, Eq. 25), which a safe run never does.
//!
//! In a large swarm the check is a pass over every pair of agents in adjacent grid cells
//! after every physics step (a tenth of scale-1000's run time), and nothing in the run
//! reads its result before the summary; so [`SeparationThread`] runs it on a thread of its own, from
//! a copy of the positions, step by step in order: the same pairs, the same figures.

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use crate::acoustic::grid::Grid;
use crate::control::V2;

/// Pairs closer than a distance: those now, and how many times a pair came that close.
#[derive(Debug)]
struct Band {
    limit_m: f64,
    /// A little above limit², so that the exact test `d < limit` decides at the edge.
    limit2: f64,
    entries: u64,
    /// Pairs inside now (sorted), and scratch for the next step.
    inside: Vec<(u32, u32)>,
    next: Vec<(u32, u32)>,
}

impl Band {
    fn new(limit_m: f64) -> Band {
        Band {
            limit_m,
            limit2: limit_m * limit_m * (1.0 + 1e-9),
            entries: 0,
            inside: Vec::new(),
            next: Vec::new(),
        }
    }

    fn see(&mut self, k: u32, l: u32, d2: f64) {
        if d2 < self.limit2 && d2.sqrt() < self.limit_m {
            self.next.push((k, l));
        }
    }

    /// Ends a step: pairs inside that were not before count as entries.
    fn close_step(&mut self) {
        self.next.sort_unstable();
        self.entries += self
            .next
            .iter()
            .filter(|p| self.inside.binary_search(p).is_err())
            .count() as u64;
        std::mem::swap(&mut self.inside, &mut self.next);
        self.next.clear();
    }
}

#[derive(Debug)]
pub(super) struct Separation {
    /// The least distance seen so far (exact whenever it is below the culling grid's reach).
    pub min_m: f64,
    contact: Band,
    design: Band,
}

impl Separation {
    pub fn new(collision_distance_m: f64, design_m: f64) -> Separation {
        Separation {
            min_m: f64::INFINITY,
            contact: Band::new(collision_distance_m),
            design: Band::new(design_m),
        }
    }

    /// Pairs that came closer than the collision distance.
    pub fn collisions(&self) -> u64 {
        self.contact.entries
    }

    /// Pairs that came within the design distance r.
    pub fn within_r(&self) -> u64 {
        self.design.entries
    }

    /// Looks at every pair of agents `first..`: with a culling grid, the pairs in adjacent
    /// cells at the positions filed in it; otherwise every pair at `positions`.
    pub fn check(&mut self, grid: Option<&Grid>, positions: &[V2], first: usize) {
        let mut min_d2 = f64::INFINITY;
        let (contact, design) = (&mut self.contact, &mut self.design);
        // Squared distances: √ is monotone, so the minimum's root is the least distance.
        let mut visit = |k: u32, l: u32, d2: f64| {
            if (k as usize) < first {
                return;
            }
            if d2 < min_d2 {
                min_d2 = d2;
            }
            contact.see(k, l, d2);
            design.see(k, l, d2);
        };
        match grid {
            Some(g) => g.for_each_pair(visit),
            None => {
                for (k, pk) in positions.iter().enumerate().skip(first) {
                    for (l, pl) in positions.iter().enumerate().skip(k + 1) {
                        visit(k as u32, l as u32, (pl - pk).norm_squared());
                    }
                }
            }
        }
        self.min_m = self.min_m.min(min_d2.sqrt());
        self.contact.close_step();
        self.design.close_step();
    }
}

/// Steps handed over at a time (a wake-up of the thread costs more than a step's copy).
const BATCH_STEPS: usize = 16;

/// Batches the thread may lag behind the run before the run waits for it.
const LAG_BATCHES: usize = 4;

/// A [`Separation`] kept by a thread beside the run: every step's positions go to it, in
/// batches, and it files them in a grid of its own, as the run does, and checks them.
pub(super) struct SeparationThread {
    steps: Option<SyncSender<Vec<V2>>>,
    /// The steps not handed over yet, one after the other.
    batch: Vec<V2>,
    batched: usize,
    /// Batch buffers the thread is done with, to be filled again.
    spent: Receiver<Vec<V2>>,
    thread: JoinHandle<Separation>,
}

impl SeparationThread {
    /// Starts the thread for a check of `agents` agents from `first` on, with a culling grid
    /// of cells `cell_m` wide; `None` if no thread can be started (the run then checks in
    /// place).
    pub fn start(
        collision_distance_m: f64,
        design_m: f64,
        cell_m: f64,
        agents: usize,
        first: usize,
    ) -> Option<SeparationThread> {
        let (steps, incoming) = sync_channel::<Vec<V2>>(LAG_BATCHES);
        let (give_back, spent) = sync_channel::<Vec<V2>>(LAG_BATCHES + 1);
        let thread = std::thread::Builder::new()
            .name("shoal-separation".into())
            .spawn(move || {
                let (mut sep, mut grid) =
                    (Separation::new(collision_distance_m, design_m), Grid::new(cell_m));
                for batch in incoming {
                    for positions in batch.chunks_exact(agents) {
                        grid.rebuild(positions.iter().copied());
                        sep.check(Some(&grid), positions, first);
                    }
                    let _ = give_back.try_send(batch);
                }
                sep
            })
            .ok()?;
        Some(SeparationThread {
            steps: Some(steps),
            batch: Vec::with_capacity(BATCH_STEPS * agents),
            batched: 0,
            spent,
            thread,
        })
    }

    /// Takes the positions after a step.
    pub fn check(&mut self, positions: &[V2]) {
        self.batch.extend_from_slice(positions);
        self.batched += 1;
        if self.batched == BATCH_STEPS {
            self.hand_over();
        }
    }

    fn hand_over(&mut self) {
        let next = self.spent.try_recv().map_or_else(
            |_| Vec::with_capacity(self.batch.capacity()),
            |mut b| {
                b.clear();
                b
            },
        );
        let batch = std::mem::replace(&mut self.batch, next);
        self.batched = 0;
        if let Some(steps) = &self.steps {
            // The thread stops taking batches only when this sender is dropped, or by a
            // panic, which `finish` passes on.
            let _ = steps.send(batch);
        }
    }

    /// Waits for the checks of every step so far and returns the record.
    pub fn finish(mut self) -> Separation {
        if self.batched > 0 {
            self.hand_over();
        }
        self.steps = None;
        match self.thread.join() {
            Ok(sep) => sep,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_entering_contact_is_one_collision_until_it_parts() {
        // Collision distance 1 m, design distance 2.5 m.
        let mut s = Separation::new(1.0, 2.5);
        let at = |d: f64| [V2::new(0.0, 0.0), V2::new(d, 0.0), V2::new(50.0, 0.0)];
        for (d, collisions, within_r) in [
            (3.0, 0, 0),
            (0.9, 1, 1),
            (0.5, 1, 1),
            (2.0, 1, 1),
            (0.99, 2, 1),
            (2.6, 2, 1),
            (2.4, 2, 2),
        ] {
            s.check(None, &at(d), 0);
            assert_eq!((s.collisions(), s.within_r()), (collisions, within_r), "at {d} m");
        }
        assert_eq!(s.min_m, 0.5);
        // Exactly the collision distance is not contact.
        let mut edge = Separation::new(1.0, 1.0);
        edge.check(None, &at(1.0), 0);
        assert_eq!((edge.collisions(), edge.within_r(), edge.min_m), (0, 0, 1.0));
    }

    #[test]
    fn the_grid_finds_what_the_full_scan_finds() {
        // Scattered over 40 m × 40 m by a linear congruential sequence: some pairs touch.
        let mut x: u64 = 7;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 * 40.0
        };
        let pts: Vec<V2> = (0..400).map(|_| V2::new(next(), next())).collect();
        let mut grid = Grid::new(5.0);
        grid.rebuild(pts.iter().copied());
        let (mut a, mut b) = (Separation::new(0.8, 1.5), Separation::new(0.8, 1.5));
        a.check(Some(&grid), &pts, 1);
        b.check(None, &pts, 1);
        let seen = |s: &Separation| (s.collisions(), s.within_r(), s.min_m);
        assert_eq!(seen(&a), seen(&b));
        assert!(a.collisions() > 0 && a.within_r() > a.collisions());
        // And a thread beside, step after step, finds the same as a check in place.
        let (mut here, mut beside) = (
            Separation::new(0.8, 1.5),
            SeparationThread::start(0.8, 1.5, 5.0, pts.len(), 1).unwrap(),
        );
        for step in 0..(BATCH_STEPS + 3) {
            let moved: Vec<V2> = pts.iter().map(|p| p * (1.0 - 0.02 * step as f64)).collect();
            grid.rebuild(moved.iter().copied());
            here.check(Some(&grid), &moved, 1);
            beside.check(&moved);
        }
        let beside = beside.finish();
        assert_eq!(seen(&beside), seen(&here));
    }
}
