//! Topology-switching policies (ARCHITECTURE.md §6): how agent k decides a_kl(t), which neighbours'
//! data it uses, from what it has heard. Data older than the policy's timeout is dropped
//! before any policy sees it.

use serde::Serialize;

use crate::engine::SimTime;

/// One neighbour as agent k sees it when deciding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub from: usize,
    /// Age of the neighbour's data: now − its send time (always within the timeout).
    pub age: SimTime,
    /// k's estimate of the distance to the neighbour (the measured relative position).
    pub distance_m: f64,
    /// Whether the designed graph has the edge k ← from.
    pub designed: bool,
    /// The decision at the previous evaluation (policies with memory use it).
    pub was_used: bool,
    /// The decision: a_kl = 1.
    pub used: bool,
}

/// Which fresh neighbours a policy without memory or ranking uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Uses {
    /// Those the designed graph has.
    Designed,
    /// Every one.
    All,
}

/// A switching policy. To add one, implement this trait (or add a variant to [`Policy`]).
pub trait SwitchingPolicy {
    /// Data older than this is dropped: the neighbour leaves the graph.
    fn timeout(&self) -> SimTime;
    /// Sets `used` on each fresh candidate of agent k.
    fn select(&self, candidates: &mut [Candidate]);
    /// For a policy that decides from freshness and the design alone (no memory, no
    /// ranking), which fresh neighbours it uses: the run then skips building candidates and
    /// sums the estimator's terms in place. `None`: every decision goes through `select`.
    fn memoryless(&self) -> Option<Uses> {
        None
    }
}

/// The bundled policies, chosen by `topology.policy`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "policy", rename_all = "kebab-case")]
pub enum Policy {
    /// A designed edge is used while data from that neighbour is fresh.
    Fixed { timeout_s: f64 },
    /// Every neighbour heard within the timeout is used.
    Range { timeout_s: f64 },
    /// An edge switches on when the neighbour comes closer than π_on and off when it goes
    /// beyond π_off (π_on < π_off) or falls silent past the timeout; in between it keeps its
    /// state, so a neighbour sitting between the two thresholds does not chatter.
    Hysteresis {
        timeout_s: f64,
        pi_on_m: f64,
        pi_off_m: f64,
    },
    /// The k nearest fresh neighbours (ties broken by agent id).
    Knn { timeout_s: f64, k: usize },
}

impl Policy {
    pub const NAMES: [&'static str; 4] = ["fixed", "range", "hysteresis", "knn"];
}

impl SwitchingPolicy for Policy {
    fn timeout(&self) -> SimTime {
        match *self {
            Policy::Fixed { timeout_s }
            | Policy::Range { timeout_s }
            | Policy::Hysteresis { timeout_s, .. }
            | Policy::Knn { timeout_s, .. } => SimTime::from_secs_f64(timeout_s),
        }
    }

    fn memoryless(&self) -> Option<Uses> {
        match self {
            Policy::Fixed { .. } => Some(Uses::Designed),
            Policy::Range { .. } => Some(Uses::All),
            Policy::Hysteresis { .. } | Policy::Knn { .. } => None,
        }
    }

    fn select(&self, c: &mut [Candidate]) {
        match *self {
            Policy::Fixed { .. } => c.iter_mut().for_each(|n| n.used = n.designed),
            Policy::Range { .. } => c.iter_mut().for_each(|n| n.used = true),
            Policy::Hysteresis {
                pi_on_m, pi_off_m, ..
            } => {
                for n in c.iter_mut() {
                    n.used = if n.distance_m < pi_on_m {
                        true
                    } else if n.distance_m > pi_off_m {
                        false
                    } else {
                        n.was_used
                    };
                }
            }
            Policy::Knn { k, .. } => {
                let mut order: Vec<usize> = (0..c.len()).collect();
                order.sort_by(|&a, &b| {
                    c[a].distance_m
                        .total_cmp(&c[b].distance_m)
                        .then(c[a].from.cmp(&c[b].from))
                });
                for (rank, &i) in order.iter().enumerate() {
                    c[i].used = rank < k;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cand(from: usize, distance_m: f64) -> Candidate {
        Candidate {
            from,
            age: SimTime::ZERO,
            distance_m,
            designed: false,
            was_used: false,
            used: false,
        }
    }

    #[test]
    fn hysteresis_does_not_chatter_between_the_thresholds() {
        let p = Policy::Hysteresis {
            timeout_s: 3.0,
            pi_on_m: 40.0,
            pi_off_m: 50.0,
        };
        // A neighbour approaching from far away, then wobbling between 42 and 48 m.
        let path = [60.0, 45.0, 39.0, 42.0, 48.0, 43.0, 47.0, 49.9, 50.1, 45.0, 41.0];
        let mut state = false;
        let mut decisions = Vec::new();
        for d in path {
            let mut c = [Candidate {
                was_used: state,
                ..cand(1, d)
            }];
            p.select(&mut c);
            state = c[0].used;
            decisions.push(state);
        }
        // Off until it comes within 40 m; on while it wobbles; off beyond 50; stays off
        // while back between the thresholds.
        let want = [
            false, false, true, true, true, true, true, true, false, false, false,
        ];
        assert_eq!(decisions, want);
        let switches = decisions.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(switches, 2);
    }

    #[test]
    fn knn_picks_the_k_nearest() {
        let p = Policy::Knn { timeout_s: 3.0, k: 2 };
        let mut c = [
            cand(1, 30.0),
            cand(2, 10.0),
            cand(3, 20.0),
            cand(4, 10.0),
            cand(5, 5.0),
        ];
        p.select(&mut c);
        let used: Vec<usize> = c.iter().filter(|n| n.used).map(|n| n.from).collect();
        assert_eq!(used, vec![2, 5], "5 m, then the tie at 10 m goes to the lower id");
        let mut few = [cand(1, 30.0)];
        p.select(&mut few);
        assert!(few[0].used, "fewer candidates than k: all are used");
    }

    #[test]
    fn fixed_uses_designed_edges_and_range_uses_all() {
        let mut c = [
            Candidate {
                designed: true,
                ..cand(1, 5.0)
            },
            cand(2, 5.0),
        ];
        Policy::Fixed { timeout_s: 1.0 }.select(&mut c);
        assert_eq!((c[0].used, c[1].used), (true, false));
        Policy::Range { timeout_s: 1.0 }.select(&mut c);
        assert_eq!((c[0].used, c[1].used), (true, true));
    }
}
