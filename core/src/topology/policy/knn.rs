//! `knn`: the k nearest fresh neighbours (ties broken by agent id).

use serde::Serialize;

use super::{BuildError, Candidate, Param, ParamKind, SwitchingPolicy, TIMEOUT, Values, seconds};
use crate::engine::SimTime;
use crate::error::ErrorKind;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Knn {
    pub timeout_s: f64,
    pub k: usize,
}

const K: Param = Param {
    key: "k",
    default: 3.0,
    kind: ParamKind::Count,
};

impl Knn {
    pub const NAME: &'static str = "knn";
    pub const PARAMS: &'static [Param] = &[TIMEOUT, K];

    pub fn build(v: &Values) -> Result<Knn, BuildError> {
        let k = v.get(&K) as usize;
        if k == 0 {
            return Err(BuildError {
                key: K.key,
                kind: ErrorKind::out_of_range("topology.k", "0", "k ≥ 1 with `policy = \"knn\"`"),
            });
        }
        Ok(Knn {
            timeout_s: v.get(&TIMEOUT),
            k,
        })
    }
}

impl SwitchingPolicy for Knn {
    fn timeout(&self) -> SimTime {
        seconds(self.timeout_s)
    }
    fn select(&self, c: &mut [Candidate]) {
        let mut order: Vec<usize> = (0..c.len()).collect();
        order.sort_by(|&a, &b| {
            c[a].distance_m
                .total_cmp(&c[b].distance_m)
                .then(c[a].from.cmp(&c[b].from))
        });
        for (rank, &i) in order.iter().enumerate() {
            c[i].used = rank < self.k;
        }
    }
}
