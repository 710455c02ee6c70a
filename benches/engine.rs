//! The classic hold model: keep N events pending; pop the earliest, schedule one a random
//! increment later. Runs a bare `BinaryHeap<Reverse<(u64, u64)>>` and shoal's `Scheduler` on
//! the same workload, so the ratio is the engine's overhead (ARCHITECTURE.md §2).
//!
//! cargo bench --bench engine

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use shoal::engine::{Scheduler, SimTime};

const HOLDS: u64 = 100_000;

/// xorshift64*: the same increments for both queues, no RNG crate in the timed loop.
struct Incr(u64);
impl Incr {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 44) + 1 // up to ~1 ms in ns
    }
}

fn bare(pending: usize) -> u64 {
    let mut inc = Incr(0x9e37_79b9_7f4a_7c15);
    let mut heap = BinaryHeap::with_capacity(pending + 1);
    let mut seq = 0u64;
    for _ in 0..pending {
        heap.push(Reverse((inc.next(), seq)));
        seq += 1;
    }
    let mut acc = 0u64;
    for _ in 0..HOLDS {
        let Reverse((t, s)) = heap.pop().unwrap();
        acc = acc.wrapping_add(s);
        heap.push(Reverse((t + inc.next(), seq)));
        seq += 1;
    }
    acc
}

#[derive(Clone, Copy)]
enum Ev {
    Hold(u32),
}

fn scheduler(pending: usize) -> u64 {
    let mut inc = Incr(0x9e37_79b9_7f4a_7c15);
    let mut s = Scheduler::with_capacity(pending + 1);
    for i in 0..pending {
        s.schedule(SimTime(inc.next()), Ev::Hold(i as u32));
    }
    let mut acc = 0u64;
    for _ in 0..HOLDS {
        let (t, Ev::Hold(i)) = s.pop().unwrap();
        acc = acc.wrapping_add(i as u64);
        s.schedule(SimTime(t.0 + inc.next()), Ev::Hold(i));
    }
    acc
}

fn hold(c: &mut Criterion) {
    let mut g = c.benchmark_group("hold");
    g.throughput(Throughput::Elements(HOLDS));
    for pending in [1_000usize, 10_000] {
        g.bench_with_input(BenchmarkId::new("bare_heap", pending), &pending, |b, &n| {
            b.iter(|| black_box(bare(n)))
        });
        g.bench_with_input(BenchmarkId::new("shoal_scheduler", pending), &pending, |b, &n| {
            b.iter(|| black_box(scheduler(n)))
        });
    }
    g.finish();
}

criterion_group!(benches, hold);
criterion_main!(benches);
