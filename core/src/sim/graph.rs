//! The graph the agents actually use (ARCHITECTURE.md §6), sampled: its edges, how many
//! switched since the last sample, its components and its algebraic connectivity λ2.

use crate::engine::SimTime;
use crate::metrics::{GraphStats, TopologySample};
use crate::topology;

#[derive(Debug, Default)]
pub(super) struct EffectiveGraph {
    /// The directed edges (k uses l) at the last sample.
    prev_edges: Vec<(usize, usize)>,
    /// The last connected graph whose λ2 was solved for, and that λ2.
    last_lambda2: Option<(Vec<(usize, usize)>, f64)>,
    pub stats: GraphStats,
}

impl EffectiveGraph {
    /// Records the sample at `now` of `n` agents whose directed edges (k uses l) are
    /// `directed`. λ2 is 0 for a disconnected graph; beyond `lambda2_max_agents` a dense
    /// eigensolve would dominate large runs, so it is left out (NaN); an unchanged graph is
    /// not solved again.
    pub fn record(
        &mut self,
        now: SimTime,
        n: usize,
        directed: Vec<(usize, usize)>,
        lambda2_max_agents: usize,
    ) -> TopologySample {
        let switches = symmetric_difference(&self.prev_edges, &directed);
        let mut undirected: Vec<(usize, usize)> =
            directed.iter().map(|&(k, l)| (k.min(l), k.max(l))).collect();
        undirected.sort_unstable();
        undirected.dedup();
        self.prev_edges = directed;
        let components = topology::components(n, &undirected);
        let lambda2 = if components > 1 {
            0.0
        } else if n > lambda2_max_agents {
            f64::NAN
        } else if let Some((edges, l2)) = &self.last_lambda2
            && *edges == undirected
        {
            *l2
        } else {
            let l2 = topology::lambda2(n, &undirected);
            self.last_lambda2 = Some((undirected.clone(), l2));
            l2
        };
        let g = TopologySample {
            t_s: now.as_secs_f64(),
            edges: undirected.len(),
            components,
            lambda2,
            switches,
        };
        self.stats.record(&g);
        g
    }
}

/// Size of the symmetric difference of two edge lists.
fn symmetric_difference(a: &[(usize, usize)], b: &[(usize, usize)]) -> usize {
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    a.sort_unstable();
    b.sort_unstable();
    let (mut i, mut j, mut diff) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => {
                diff += 1;
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                diff += 1;
                j += 1;
            }
            std::cmp::Ordering::Equal => {
                i += 1;
                j += 1;
            }
        }
    }
    diff + (a.len() - i) + (b.len() - j)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_components_and_lambda2_of_sampled_graphs() {
        let mut g = EffectiveGraph::default();
        let t = SimTime::ZERO;
        // A path 0 – 1 – 2 used both ways: λ2 of P3 is 1.
        let path = vec![(0, 1), (1, 0), (1, 2), (2, 1)];
        let s = g.record(t, 3, path.clone(), 500);
        assert_eq!((s.edges, s.components, s.switches), (2, 1, 4));
        assert!((s.lambda2 - 1.0).abs() < 1e-9, "{}", s.lambda2);
        // Unchanged: no switch.
        assert_eq!(g.record(t, 3, path, 500).switches, 0);
        // 1 stops using 2 (one switch); 2 → 1 keeps the undirected edge.
        let s = g.record(t, 3, vec![(0, 1), (1, 0), (2, 1)], 500);
        assert_eq!((s.switches, s.edges, s.components), (1, 2, 1));
        // Agent 2 falls silent: disconnected, λ2 = 0.
        let s = g.record(t, 3, vec![(0, 1), (1, 0)], 500);
        assert_eq!((s.components, s.lambda2), (2, 0.0));
        // Above the size limit λ2 is not solved.
        assert!(g.record(t, 3, vec![(0, 1), (1, 2)], 2).lambda2.is_nan());
        assert_eq!(g.stats.switches, 4 + 1 + 1 + 2);
    }
}
