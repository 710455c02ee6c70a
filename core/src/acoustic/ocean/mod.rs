//! The ocean between the agents (issue 27): a seabed at `depth_m`, flat or sloping along the
//! path ([`bathymetry`], issue 48) or in the plane under a swarm ([`terrain`]), a depth-dependent sound-speed profile, a pressure-release
//! surface and a seabed half-space; the rays traced through it ([`rays`]) and the
//! transmission loss and arrivals they give.
//!
//! A channel file describes it in an `[ocean]` table beside `propagation = "rays"`
//! (`channel-models/ocean-*.toml`, read by `scenario::ocean`); `shoal tl` draws what it does
//! to sound.

pub mod bathymetry;
pub mod boundary;
mod eigenrays;
pub mod paths;
pub mod profile;
pub mod rays;
pub mod sectors;
pub mod table;
pub mod terrain;

use serde::Serialize;

pub use bathymetry::Bathymetry;
pub use boundary::Bottom;
pub use profile::{Profile, Profiles};
pub use rays::{Arrival, Fan, arrivals, tl_coherent, tl_incoherent, tl_semicoherent};
pub use terrain::{Grid, Placed};

/// An ocean: a sound-speed profile over a seabed, flat or sloping along the path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ocean {
    /// Water depth, m: the seabed's where it is flat, its deepest point under a bathymetry
    /// (the profile reaches down to it).
    pub depth_m: f64,
    /// The sound speed at the source (at range 0); the whole water where `profiles` is none.
    pub profile: Profile,
    /// Sound speed that changes with range along the path ([`Profiles`]), where it does.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profiles: Option<Profiles>,
    /// Profiles placed in a run's plane ([`terrain::Placed`]), where they are: each link's
    /// plane takes its `profiles` from them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub placed: Option<terrain::Placed>,
    pub bottom: Bottom,
    /// The seabed along the path, where it is not flat at `depth_m`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bathymetry: Option<Bathymetry>,
    /// The sea floor under a run's plane, where it is given as a grid ([`terrain`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid: Option<Grid>,
}

impl Ocean {
    /// The seabed's depth at range `r` from the source, m.
    pub fn seabed(&self, r: f64) -> f64 {
        self.bathymetry.as_ref().map_or(self.depth_m, |b| b.depth(r))
    }

    /// Whether the ocean is the same at every range and bearing: a flat floor under one
    /// profile (one table serves every link).
    pub fn is_uniform(&self) -> bool {
        self.is_flat() && self.water_is_uniform()
    }

    /// Whether the water is one profile everywhere (under any floor).
    pub fn water_is_uniform(&self) -> bool {
        self.profiles.is_none() && self.placed.is_none()
    }

    /// Every profile the water is made of (one where it is uniform).
    pub fn waters(&self) -> &[Profile] {
        match (&self.placed, &self.profiles) {
            (Some(p), _) => &p.profiles,
            (None, Some(p)) => &p.profiles,
            (None, None) => std::slice::from_ref(&self.profile),
        }
    }

    /// The shallowest water along the path, or anywhere on a grid, m.
    pub fn shallowest(&self) -> f64 {
        match (&self.grid, &self.bathymetry) {
            (Some(g), _) => g.shallowest(),
            (None, Some(b)) => b.shallowest(),
            (None, None) => self.depth_m,
        }
    }
}

/// The bundled summer ocean (channel-models/ocean-summer.toml: 200 m, 1520 m/s at the surface
/// slowing to 1490 m/s at 50 m, over sand), flat, for tests.
#[cfg(test)]
pub(crate) fn summer() -> Ocean {
    Ocean {
        depth_m: 200.0,
        profile: Profile {
            z: vec![0.0, 50.0, 200.0],
            c: vec![1520.0, 1490.0, 1490.0],
        },
        bottom: Bottom::Fluid {
            sound_speed_mps: 1600.0,
            density_kg_m3: 1600.0,
            attenuation_db_per_wavelength: 0.5,
        },
        bathymetry: None,
        grid: None,
        profiles: None,
        placed: None,
    }
}
