//! `hysteresis`: an edge switches on when the neighbour comes closer than π_on and off when it
//! goes beyond π_off (π_on < π_off) or falls silent past the timeout; in between it keeps its
//! state, so a neighbour sitting between the two thresholds does not chatter.

use serde::Serialize;

use super::{BuildError, Candidate, Param, ParamKind, SwitchingPolicy, TIMEOUT, Values, seconds};
use crate::engine::SimTime;
use crate::error::ErrorKind;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Hysteresis {
    pub timeout_s: f64,
    pub pi_on_m: f64,
    pub pi_off_m: f64,
}

const PI_ON: Param = Param {
    key: "pi_on_m",
    default: 40.0,
    kind: ParamKind::Positive { max: 1e7 },
};
const PI_OFF: Param = Param {
    key: "pi_off_m",
    default: 50.0,
    kind: ParamKind::Positive { max: 1e7 },
};

impl Hysteresis {
    pub const NAME: &'static str = "hysteresis";
    pub const PARAMS: &'static [Param] = &[TIMEOUT, PI_ON, PI_OFF];

    pub fn build(v: &Values) -> Result<Hysteresis, BuildError> {
        let (pi_on_m, pi_off_m) = (v.get(&PI_ON), v.get(&PI_OFF));
        if pi_on_m >= pi_off_m {
            let reason =
                format!("hysteresis needs `topology.pi_on_m` < `topology.pi_off_m`, found {pi_on_m} ≥ {pi_off_m}");
            return Err(BuildError {
                key: PI_ON.key,
                kind: ErrorKind::conflict("topology.pi_on_m", "topology.pi_off_m", reason),
            });
        }
        Ok(Hysteresis {
            timeout_s: v.get(&TIMEOUT),
            pi_on_m,
            pi_off_m,
        })
    }
}

impl SwitchingPolicy for Hysteresis {
    fn timeout(&self) -> SimTime {
        seconds(self.timeout_s)
    }
    fn select(&self, c: &mut [Candidate]) {
        for n in c.iter_mut() {
            n.used = if n.distance_m < self.pi_on_m {
                true
            } else if n.distance_m > self.pi_off_m {
                false
            } else {
                n.was_used
            };
        }
    }
    fn initial_radius(&self, reach_m: f64) -> Option<(f64, &'static str)> {
        Some((self.pi_on_m.min(reach_m), "pi_on"))
    }
}
