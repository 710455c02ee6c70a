//! `range`: every neighbour heard within the timeout is used, so the graph is the one the
//! channel's reach gives.

use serde::Serialize;

use super::{BuildError, Candidate, Param, SwitchingPolicy, TIMEOUT, Uses, Values, seconds};
use crate::engine::SimTime;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    pub timeout_s: f64,
}

impl Range {
    pub const NAME: &'static str = "range";
    pub const PARAMS: &'static [Param] = &[TIMEOUT];

    pub fn build(v: &Values) -> Result<Range, BuildError> {
        Ok(Range {
            timeout_s: v.get(&TIMEOUT),
        })
    }
}

impl SwitchingPolicy for Range {
    fn timeout(&self) -> SimTime {
        seconds(self.timeout_s)
    }
    fn select(&self, c: &mut [Candidate]) {
        c.iter_mut().for_each(|n| n.used = true);
    }
    fn memoryless(&self) -> Option<Uses> {
        Some(Uses::All)
    }
    fn initial_radius(&self, reach_m: f64) -> Option<(f64, &'static str)> {
        Some((reach_m, "channel reach"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::policy::Fixed;

    #[test]
    fn fixed_uses_designed_edges_and_range_uses_all() {
        let cand = |from, designed| Candidate {
            from,
            age: SimTime::ZERO,
            distance_m: 5.0,
            designed,
            was_used: false,
            used: false,
        };
        let mut c = [cand(1, true), cand(2, false)];
        Fixed { timeout_s: 1.0 }.select(&mut c);
        assert_eq!((c[0].used, c[1].used), (true, false));
        Range { timeout_s: 1.0 }.select(&mut c);
        assert_eq!((c[0].used, c[1].used), (true, true));
    }
}
