//! The mean SNR of a link as the link layer computes its power (without fading): through the
//! ocean's table where the channel traces rays over a flat seabed, else on straight lines
//! (Thorp). What planning on the channel's reach (issue 49, `planner.pi = "channel"`) reads.

use std::sync::Arc;

use super::ocean::Ocean;
use super::ocean::paths::{Paths, for_channel};
use super::ocean::table::Table;
use super::propagation::to_db;
use super::{Budget, Channel, Loss};

/// A channel's mean link SNR between two points.
#[derive(Debug, Clone)]
pub struct MeanSnr {
    budget: Budget,
    table: Option<Arc<Table>>,
}

/// Why a channel has no mean SNR to plan on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoSnr {
    /// An erasure channel has no power budget.
    Erasure,
    /// The seabed or the water changes in the plane: the SNR depends on where a link is, not
    /// only on its range and depths.
    RangeDependent,
}

impl MeanSnr {
    /// The mean SNR of `channel` (through `ocean` if it has one), for vehicles down to
    /// `max_depth_m`.
    pub fn new(channel: &Channel, ocean: Option<&Ocean>, max_depth_m: f64) -> Result<MeanSnr, NoSnr> {
        let Loss::Snr(snr) = &channel.loss else {
            return Err(NoSnr::Erasure);
        };
        let mut budget = channel.budget(0);
        let table = match ocean {
            None => None,
            Some(o) if !o.is_uniform() => return Err(NoSnr::RangeDependent),
            Some(o) => {
                let (paths, reach) = for_channel(o, snr, channel.range_m, &[max_depth_m], false);
                budget.reach_m = reach;
                match paths {
                    Paths::Flat(t) => Some(t),
                    Paths::Sectors(_) => return Err(NoSnr::RangeDependent),
                }
            }
        };
        Ok(MeanSnr { budget, table })
    }

    /// The farthest slant range at which a link may hold, m.
    pub fn reach_m(&self) -> f64 {
        self.budget.reach_m
    }

    /// The mean SNR from depth `za` to depth `zb` at horizontal range `r_m`, dB (−∞ beyond
    /// reach or where no ray arrives).
    pub fn snr_db(&self, r_m: f64, za: f64, zb: f64) -> f64 {
        let d = (r_m * r_m + (za - zb).powi(2)).sqrt();
        if d > self.budget.reach_m {
            return f64::NEG_INFINITY;
        }
        let power = match &self.table {
            None => self.budget.rx_power(d),
            Some(t) => match t.path(za, zb, r_m) {
                Some(p) => self.budget.rx_power_tl(p.tl_db),
                None => return f64::NEG_INFINITY,
            },
        };
        to_db(power / self.budget.noise)
    }
}
