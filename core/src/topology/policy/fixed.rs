//! `fixed`: a designed edge is used while data from that neighbour is fresh.

use serde::Serialize;

use super::{BuildError, Candidate, Param, SwitchingPolicy, TIMEOUT, Uses, Values, seconds};
use crate::engine::SimTime;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fixed {
    pub timeout_s: f64,
}

impl Fixed {
    pub const NAME: &'static str = "fixed";
    pub const PARAMS: &'static [Param] = &[TIMEOUT];

    pub fn build(v: &Values) -> Result<Fixed, BuildError> {
        Ok(Fixed {
            timeout_s: v.get(&TIMEOUT),
        })
    }
}

impl SwitchingPolicy for Fixed {
    fn timeout(&self) -> SimTime {
        seconds(self.timeout_s)
    }
    fn select(&self, c: &mut [Candidate]) {
        c.iter_mut().for_each(|n| n.used = n.designed);
    }
    fn memoryless(&self) -> Option<Uses> {
        Some(Uses::Designed)
    }
}
