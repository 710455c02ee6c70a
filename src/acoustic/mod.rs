//! The acoustic channel between agents (DESIGN §5): who can hear whom, and when a packet
//! arrives. Files live in `channel-models/`.
//!
//! Owns link physics only: distances in, delays and verdicts out. It never sees the
//! scheduler, the agents' controllers or any file.

use serde::Serialize;

use crate::engine::SimTime;

/// Which links carry a packet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "model", rename_all = "kebab-case")]
pub enum LinkModel {
    /// Every packet reaches every other agent.
    Ideal,
    /// Nothing is heard beyond π_kl = `range_m` (paper Eq. 6's distance constraint).
    RangeDisk { range_m: f64 },
}

impl LinkModel {
    pub const NAMES: [&'static str; 2] = ["ideal", "range-disk"];
}

/// A channel: link model, sound speed and modem timing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Channel {
    pub link: LinkModel,
    /// Constant sound speed c, m/s (1500 m/s is the usual nominal value for sea water).
    pub sound_speed_mps: f64,
    pub bitrate_bps: f64,
    pub preamble_s: f64,
}

impl Channel {
    /// Largest distance at which anything is heard (∞ for an ideal channel).
    pub fn range_m(&self) -> f64 {
        match self.link {
            LinkModel::Ideal => f64::INFINITY,
            LinkModel::RangeDisk { range_m } => range_m,
        }
    }

    /// Whether a packet sent over `distance_m` can be heard at all.
    pub fn in_range(&self, distance_m: f64) -> bool {
        distance_m <= self.range_m()
    }

    /// Airtime = bits / bitrate + preamble.
    pub fn airtime(&self, bits: u32) -> SimTime {
        SimTime::from_secs_f64(bits as f64 / self.bitrate_bps + self.preamble_s)
    }

    /// Propagation delay distance / c.
    pub fn propagation(&self, distance_m: f64) -> SimTime {
        SimTime::from_secs_f64(distance_m / self.sound_speed_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_is_distance_over_c_plus_airtime() {
        let c = Channel {
            link: LinkModel::RangeDisk { range_m: 100.0 },
            sound_speed_mps: 1500.0,
            bitrate_bps: 1000.0,
            preamble_s: 0.01,
        };
        assert_eq!(c.propagation(1500.0), SimTime::from_secs_f64(1.0));
        assert_eq!(c.airtime(256), SimTime::from_secs_f64(0.266));
        assert!(c.in_range(100.0) && !c.in_range(100.0001));
    }
}
