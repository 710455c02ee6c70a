//! The ocean between the agents (issue 27): a flat seabed at `depth_m`, a depth-dependent
//! sound-speed profile, a pressure-release surface and a seabed half-space; the rays traced
//! through it ([`rays`]) and the transmission loss and arrivals they give.
//!
//! A channel file describes it in an `[ocean]` table beside `propagation = "rays"`
//! (`channel-models/ocean-*.toml`, read by `scenario::ocean`); `shoal tl` draws what it does
//! to sound.

pub mod boundary;
pub mod profile;
pub mod rays;
pub mod table;

use serde::Serialize;

pub use boundary::Bottom;
pub use profile::Profile;
pub use rays::{Arrival, Fan, arrivals, tl_coherent, tl_incoherent};

/// A range-independent ocean.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ocean {
    /// Water depth (a flat seabed), m.
    pub depth_m: f64,
    pub profile: Profile,
    pub bottom: Bottom,
}
