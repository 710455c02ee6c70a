//! A reservation table: for every (cell, t) the agents whose paths are there, and for every
//! cell the agents whose paths end there and rest there from then on. DPC keeps one table for
//! the whole iteration and changes only the paths that change, so that a best response does
//! not rebuild the others' occupancy (Silver, "Cooperative Pathfinding", AIIDE 2005, keeps
//! such a table for prioritized planning). Dense over cells × time, like the search's own
//! buffers: a lookup is an index, not a hash.

use super::grid::Cell;

const NONE: u32 = u32::MAX;

/// Who is where when. Every list runs in the table's agent order, so that a sum over the
/// agents at a (cell, t) adds up in the same order however the table was filled.
#[derive(Default, Clone)]
pub struct Reservations {
    cells: usize,
    /// t · cells + c → the first entry of the agents at (c, t), or `NONE`.
    moving: Vec<u32>,
    /// c → the first entry of the agents whose paths end at c.
    resting: Vec<u32>,
    /// Agent → the time its path ends (it rests at its last cell after it).
    since: Vec<usize>,
    /// (agent, the next entry of the same list or `NONE`): one arena for every list.
    entries: Vec<(u32, u32)>,
    /// Entries unlinked by `remove`, reused by `add`.
    free: Vec<u32>,
    /// Each agent's place in the order (`usize::MAX` for an agent not in it).
    rank: Vec<usize>,
}

impl Reservations {
    /// An empty table for a map of `cells` cells whose lists run in the order of `order`.
    pub fn new(cells: usize, order: impl IntoIterator<Item = usize>) -> Self {
        let mut r = Reservations::default();
        r.reset(cells, order);
        r
    }

    /// A table holding every path of `paths` (agent l's is `paths[l]`), in index order.
    pub fn of(cells: usize, paths: &[Vec<Cell>]) -> Self {
        let mut r = Reservations::new(cells, 0..paths.len());
        for (l, q) in paths.iter().enumerate() {
            r.add(l, q);
        }
        r
    }

    /// Empties the table (every path removed) for a map of `cells` cells and a new order;
    /// its buffers are kept.
    pub fn reset(&mut self, cells: usize, order: impl IntoIterator<Item = usize>) {
        if cells != self.cells {
            *self = Reservations {
                cells,
                resting: vec![NONE; cells],
                ..Reservations::default()
            };
        }
        debug_assert_eq!(self.free.len(), self.entries.len(), "every path removed first");
        self.rank.iter_mut().for_each(|r| *r = usize::MAX);
        for (r, agent) in order.into_iter().enumerate() {
            if self.rank.len() <= agent {
                self.rank.resize(agent + 1, usize::MAX);
                self.since.resize(agent + 1, 0);
            }
            self.rank[agent] = r;
        }
    }

    /// Files `agent` (one of the table's order) along `path` (non-empty).
    pub fn add(&mut self, agent: usize, path: &[Cell]) {
        if self.moving.len() < path.len() * self.cells {
            self.moving.resize(path.len() * self.cells, NONE);
        }
        for (t, &c) in path.iter().enumerate() {
            self.link(t * self.cells + c, true, agent);
        }
        let last = *path.last().expect("non-empty");
        self.since[agent] = path.len() - 1;
        self.link(last, false, agent);
    }

    /// Takes `agent` off the table along `path`, the path it was added with.
    pub fn remove(&mut self, agent: usize, path: &[Cell]) {
        for (t, &c) in path.iter().enumerate() {
            self.unlink(t * self.cells + c, true, agent);
        }
        self.unlink(*path.last().expect("non-empty"), false, agent);
    }

    /// Gives `agent` the new path `path`, in `paths` (whose paths the table holds) and here.
    pub fn refile(&mut self, paths: &mut [Vec<Cell>], agent: usize, path: Vec<Cell>) {
        self.remove(agent, &paths[agent]);
        self.add(agent, &path);
        paths[agent] = path;
    }

    /// The agents at `c` at time `t`: those whose paths pass there at t, then those resting
    /// there since before t, each in the table's order.
    #[inline]
    pub fn at(&self, c: Cell, t: usize, mut f: impl FnMut(usize)) {
        let mut i = self.moving.get(t * self.cells + c).copied().unwrap_or(NONE);
        while i != NONE {
            let (l, next) = self.entries[i as usize];
            f(l as usize);
            i = next;
        }
        let mut i = self.resting[c];
        while i != NONE {
            let (l, next) = self.entries[i as usize];
            if t > self.since[l as usize] {
                f(l as usize);
            }
            i = next;
        }
    }

    /// The list heads: by (cell, t) for the moving, by cell for the resting.
    fn heads(&mut self, moving: bool) -> &mut [u32] {
        if moving {
            &mut self.moving
        } else {
            &mut self.resting
        }
    }

    /// Puts `agent` into the list at `heads[key]`, at its place in the order.
    fn link(&mut self, key: usize, moving: bool, agent: usize) {
        let e = self.free.pop().unwrap_or_else(|| {
            self.entries.push((0, NONE));
            (self.entries.len() - 1) as u32
        });
        let r = self.rank[agent];
        let (entries, rank) = (&self.entries, &self.rank);
        let after = |i: u32| i == NONE || rank[entries[i as usize].0 as usize] > r;
        let mut head = if moving {
            self.moving[key]
        } else {
            self.resting[key]
        };
        if after(head) {
            self.entries[e as usize] = (agent as u32, head);
            self.heads(moving)[key] = e;
            return;
        }
        while !after(entries[head as usize].1) {
            head = entries[head as usize].1;
        }
        self.entries[e as usize] = (agent as u32, self.entries[head as usize].1);
        self.entries[head as usize].1 = e;
    }

    /// Takes `agent` out of the list at `heads[key]`.
    fn unlink(&mut self, key: usize, moving: bool, agent: usize) {
        let a = agent as u32;
        let head = self.heads(moving)[key];
        assert_ne!(head, NONE, "the path was added");
        let e = if self.entries[head as usize].0 == a {
            self.heads(moving)[key] = self.entries[head as usize].1;
            head
        } else {
            let mut i = head;
            loop {
                let next = self.entries[i as usize].1;
                assert_ne!(next, NONE, "the path was added");
                if self.entries[next as usize].0 == a {
                    self.entries[i as usize].1 = self.entries[next as usize].1;
                    break next;
                }
                i = next;
            }
        };
        self.free.push(e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agents_at(r: &Reservations, c: Cell, t: usize) -> Vec<usize> {
        let mut v = Vec::new();
        r.at(c, t, |l| v.push(l));
        v
    }

    #[test]
    fn lists_keep_the_tables_order_through_adds_and_removes() {
        // Order 2, 0, 1: agent 2 comes first wherever it is.
        let mut r = Reservations::new(10, [2, 0, 1]);
        r.add(1, &[5, 6, 7]);
        r.add(0, &[5, 6]);
        r.add(2, &[4, 6, 6]);
        assert_eq!(agents_at(&r, 5, 0), [0, 1]);
        assert_eq!(agents_at(&r, 6, 1), [2, 0, 1]);
        // Resting after its last step: agent 0 at 6 from t = 2 on, agent 2 from t = 3 on.
        assert_eq!(agents_at(&r, 6, 2), [2, 0]);
        assert_eq!(agents_at(&r, 6, 9), [2, 0]);
        assert_eq!(agents_at(&r, 7, 2), [1]);
        assert_eq!(agents_at(&r, 7, 3), [1]);
        r.remove(0, &[5, 6]);
        assert_eq!(agents_at(&r, 6, 1), [2, 1]);
        assert_eq!(agents_at(&r, 6, 9), [2]);
        r.add(0, &[6, 6, 7, 8, 9]);
        assert_eq!(agents_at(&r, 6, 1), [2, 0, 1]);
        assert_eq!(agents_at(&r, 7, 2), [0, 1]);
        assert_eq!(agents_at(&r, 9, 5), [0]);
        r.remove(2, &[4, 6, 6]);
        r.remove(1, &[5, 6, 7]);
        r.remove(0, &[6, 6, 7, 8, 9]);
        assert!((0..10).all(|c| (0..6).all(|t| agents_at(&r, c, t).is_empty())));
        // Emptied, the table takes a new order.
        r.reset(10, [1, 0]);
        r.add(0, &[3]);
        r.add(1, &[3]);
        assert_eq!(agents_at(&r, 3, 0), [1, 0]);
    }
}
