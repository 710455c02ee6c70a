//! The link table of `links.csv`: a row of counters per directed link that saw an attempt,
//! every delivery's latency, and the row's quantiles at the end; and the summary's count of
//! losses by cause.

use rustc_hash::FxHashMap;

use crate::acoustic::{ByCause, Cause};
use crate::metrics::{LinkRow, Sink};

use super::World;

pub(super) const NO_LINK: u32 = u32::MAX;

/// Counters of one directed link (`links.csv`); kept only when that file is asked for. An
/// attempt is counted where it ends (delivered, a loss or in flight), so `sent` is their sum
/// and a beacon touches no row.
#[derive(Debug, Clone, Copy)]
pub(super) struct LinkCounters {
    pub(super) from: u32,
    pub(super) to: u32,
    pub(super) delivered: u32,
    pub(super) lost: ByCause<u32>,
    /// Receptions still in the air at the end (set by [`World::in_flight`]).
    pub(super) in_flight: u32,
}

/// The link table: a row per directed link that saw an attempt, and every delivery's
/// latency tagged with its row, so memory grows with links and deliveries, never with a
/// per-link list. Small swarms index rows directly by (to, from): the receptions a receiver
/// resolves then land in one contiguous stretch of rows.
#[derive(Debug, Default)]
pub(super) struct Links {
    /// `Some(n)`: row to·n + from, all n² rows allocated up front.
    pub(super) dense: Option<usize>,
    pub(super) row: FxHashMap<(u32, u32), u32>,
    pub(super) rows: Vec<LinkCounters>,
    /// (row << 32) | latency in µs, one per delivery.
    pub(super) latencies: Vec<u64>,
    /// Outcomes not yet added to their rows, as (row << 3) | outcome (0: delivered, 1 + the
    /// loss cause). A row is rarely in cache when its reception ends, so outcomes are added
    /// in batches, where the processor overlaps the misses, instead of one at a time.
    pub(super) outcomes: Vec<u64>,
}

/// Outcomes held before they are added to the rows.
pub(super) const OUTCOME_BATCH: usize = 1 << 16;

/// Swarms up to this size get the direct n² link table (32 MB at 1,000 nodes).
pub(super) const DENSE_LINKS_MAX_AGENTS: usize = 1024;

pub(super) fn counters(from: u32, to: u32) -> LinkCounters {
    LinkCounters {
        from,
        to,
        delivered: 0,
        lost: ByCause::default(),
        in_flight: 0,
    }
}

impl Links {
    pub(super) fn new(n: usize, wanted: bool) -> Links {
        if !wanted || n > DENSE_LINKS_MAX_AGENTS {
            return Links::default();
        }
        let n32 = n as u32;
        Links {
            dense: Some(n),
            rows: (0..n32)
                .flat_map(|t| (0..n32).map(move |f| counters(f, t)))
                .collect(),
            ..Links::default()
        }
    }

    /// Books one outcome of link `row`: `None` delivered, else lost to the cause.
    pub(super) fn count(&mut self, row: u32, lost: Option<Cause>) {
        let code = lost.map_or(0, |c| 1 + c.index() as u64);
        self.outcomes.push(((row as u64) << 3) | code);
        if self.outcomes.len() >= OUTCOME_BATCH {
            self.flush();
        }
    }

    /// Adds the held outcomes to their rows.
    pub(super) fn flush(&mut self) {
        for &x in &self.outcomes {
            let row = &mut self.rows[(x >> 3) as usize];
            match x & 7 {
                0 => row.delivered += 1,
                c => row.lost[Cause::ALL[c as usize - 1]] += 1,
            }
        }
        self.outcomes.clear();
    }

    /// The row of link (from → to), made on its first attempt.
    pub(super) fn row(&mut self, from: u32, to: u32) -> u32 {
        match self.dense {
            Some(n) => to * n as u32 + from,
            None => {
                let rows = &mut self.rows;
                *self.row.entry((from, to)).or_insert_with(|| {
                    rows.push(counters(from, to));
                    (rows.len() - 1) as u32
                })
            }
        }
    }
}

/// Nearest-rank quantile of one link's sorted tagged latencies (low 32 bits: µs), in
/// seconds (NaN when empty).
pub(super) fn nearest_rank(sorted: &[u64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((q * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    (sorted[rank - 1] & 0xffff_ffff) as f64 / 1e6
}

impl World<'_> {
    pub(super) fn count_loss(&mut self, link: u32, cause: Cause) {
        self.link.book_loss(&mut self.rec, link, cause);
    }

    /// Receptions still in flight at the end: neither delivered nor lost, so left out of the
    /// links' `sent` (as `summary.csv` leaves them out of `packets_sent`) and counted in
    /// their own column. Returns how many there are.
    pub(super) fn in_flight(&mut self) -> u64 {
        let waiting = self.link.receptions.iter().map(|(_, r)| r.link);
        for link in waiting.chain(self.link.due.iter().map(|d| d.link)) {
            if link != NO_LINK {
                self.link.links.rows[link as usize].in_flight += 1;
            }
        }
        (self.link.receptions.len() + self.link.due.len()) as u64
    }

    /// Sends every link's counters to the sink, in (from, to) order.
    pub(super) fn report_links(&mut self, sink: &mut impl Sink) {
        if !self.sc.links_output {
            return;
        }
        let links = &mut self.link.links;
        links.flush();
        links.latencies.sort_unstable();
        // Each row's latencies are one sorted run of `latencies`.
        let mut runs = vec![(0usize, 0usize); links.rows.len()];
        let mut i = 0;
        while i < links.latencies.len() {
            let row = (links.latencies[i] >> 32) as usize;
            let j = i + links.latencies[i..].partition_point(|&x| (x >> 32) as usize == row);
            runs[row] = (i, j);
            i = j;
        }
        let sent = |c: &LinkCounters| c.delivered + c.lost.0.iter().sum::<u32>();
        let mut order: Vec<usize> = match links.dense {
            Some(n) => (0..n).flat_map(|f| (0..n).map(move |t| t * n + f)).collect(),
            None => (0..links.rows.len()).collect(),
        };
        if links.dense.is_none() {
            order.sort_unstable_by_key(|&r| (links.rows[r].from, links.rows[r].to));
        }
        // Rows of links that saw no attempt (direct table) are not reported.
        order.retain(|&r| sent(&links.rows[r]) + links.rows[r].in_flight > 0);
        for r in order {
            let c = &links.rows[r];
            let (a, b) = runs[r];
            let lat = &links.latencies[a..b];
            sink.link(&LinkRow {
                from: c.from as usize,
                to: c.to as usize,
                sent: sent(c) as u64,
                delivered: c.delivered as u64,
                lost: c.lost.map(u64::from),
                in_flight: c.in_flight as u64,
                latency_p50_s: nearest_rank(lat, 0.5),
                latency_p99_s: nearest_rank(lat, 0.99),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_link_tables_book_the_same_outcomes() {
        // 5 agents: the direct table (row to·n + from) and the hashed one (rows on first use).
        let mut dense = Links::new(5, true);
        let mut sparse = Links {
            dense: None,
            ..Links::default()
        };
        assert_eq!(dense.rows.len(), 25);
        for t in [&mut dense, &mut sparse] {
            let a = t.row(1, 3);
            let b = t.row(4, 0);
            assert_eq!(t.row(1, 3), a, "one row per link");
            t.count(a, None);
            t.count(a, Some(Cause::Collision));
            t.count(b, Some(Cause::Range));
            t.flush();
            assert!(t.outcomes.is_empty());
            let (ra, rb) = (t.rows[a as usize], t.rows[b as usize]);
            assert_eq!((ra.from, ra.to, ra.delivered), (1, 3, 1));
            assert_eq!(ra.lost[Cause::Collision], 1);
            assert_eq!((rb.from, rb.to, rb.lost[Cause::Range]), (4, 0, 1));
        }
        assert_eq!(dense.row(1, 3), 3 * 5 + 1);
        assert_eq!(sparse.rows.len(), 2);
        // Without links.csv nothing is kept per link.
        assert!(Links::new(5, false).rows.is_empty());
    }

    #[test]
    fn a_links_latency_quantiles_are_nearest_rank() {
        // Row 7's latencies 1, 2, 3, 4 ms: p50 is the 2nd, p99 the 4th (rank ⌈q·n⌉).
        let tagged: Vec<u64> = [1000u64, 2000, 3000, 4000]
            .iter()
            .map(|us| (7 << 32) | us)
            .collect();
        assert_eq!(nearest_rank(&tagged, 0.5), 0.002);
        assert_eq!(nearest_rank(&tagged, 0.99), 0.004);
        assert!(nearest_rank(&[], 0.5).is_nan());
    }
}
