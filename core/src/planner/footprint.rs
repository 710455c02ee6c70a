//! A set of states (cell, t), kept coarsely: one bit per cell and span of `SPAN` steps, so
//! that two sets meet wherever they hold the same cell in the same span. What a search
//! looked up in the reservation table, or where an answer changed the occupancy
//! (responses.rs).

use super::grid::Cell;

/// Steps per span: a search's lookups at one cell fall in few spans, and the check of two
/// sets stays a few hundred word ANDs on a 32 × 32 map.
const SPAN: usize = 8;

#[derive(Debug, Clone, Default)]
pub(super) struct Footprint {
    /// Words per span (cells / 64, rounded up).
    words: usize,
    /// Span-major bits: span s, cell c at `s · words + c / 64`.
    bits: Vec<u64>,
    /// Cells held at every time from span `from` on.
    forever: Option<(usize, Vec<u64>)>,
}

impl Footprint {
    pub(super) fn new(cells: usize) -> Self {
        Footprint {
            words: cells.div_ceil(64),
            ..Footprint::default()
        }
    }

    /// Adds (c, t).
    #[inline]
    pub(super) fn mark(&mut self, c: Cell, t: usize) {
        let i = t / SPAN * self.words + c / 64;
        if i >= self.bits.len() {
            self.bits.resize((t / SPAN + 1) * self.words, 0);
        }
        self.bits[i] |= 1 << (c % 64);
    }

    /// Adds (c, t') for every t' ≥ t.
    pub(super) fn mark_from(&mut self, c: Cell, t: usize) {
        let words = self.words;
        let (from, cells) = self.forever.get_or_insert_with(|| (t / SPAN, vec![0; words]));
        *from = (*from).min(t / SPAN);
        cells[c / 64] |= 1 << (c % 64);
    }

    fn spans(&self) -> std::slice::Chunks<'_, u64> {
        self.bits.chunks(self.words.max(1))
    }

    /// Whether the two sets share a cell in a span.
    pub(super) fn meets(&self, other: &Footprint) -> bool {
        let both = self.spans().zip(other.spans()).any(|(a, b)| overlap(a, b));
        let ever = |f: &Footprint, g: &Footprint| {
            f.forever.as_ref().is_some_and(|(from, cells)| {
                g.spans().skip(*from).any(|b| overlap(cells, b))
                    || g.forever.as_ref().is_some_and(|x| overlap(cells, &x.1))
            })
        };
        both || ever(self, other) || ever(other, self)
    }
}

fn overlap(a: &[u64], b: &[u64]) -> bool {
    a.iter().zip(b).any(|(x, y)| x & y != 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sets_meet_at_a_shared_cell_in_a_shared_span() {
        let mut a = Footprint::new(100);
        a.mark(70, 3);
        let mut b = Footprint::new(100);
        b.mark(70, 40);
        b.mark(5, 3);
        assert!(
            !a.meets(&b) && !b.meets(&a),
            "same cell, other span; same span, other cell"
        );
        b.mark(70, SPAN - 1);
        assert!(a.meets(&b) && b.meets(&a));
        // For ever from t = 20: meets a lookup at t = 40 at that cell, not one at t = 3.
        let mut c = Footprint::new(100);
        c.mark_from(70, 20);
        assert!(!c.meets(&a) && c.meets(&b) && b.meets(&c));
        assert!(c.meets(&c) && !c.meets(&Footprint::new(100)));
    }
}
