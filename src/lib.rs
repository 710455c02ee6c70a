//! # shoal
//!
//! A discrete-event simulator for swarms of AUVs that coordinate over acoustic links.
//!
//! The pipeline (ARCHITECTURE.md §1): a scenario file is read and validated by [`scenario`] into a
//! [`scenario::Scenario`]; [`sim::World`] turns it into agents and events on the
//! [`engine::Scheduler`]; handlers emit records into a [`metrics::Sink`]; [`output`] writes
//! those as CSV and a manifest. All of that is the `shoal-core` crate (core/), re-exported
//! here; this crate adds the sweep runner on tokio ([`runner`]), figures (`plot`), the replay
//! viewer and the command line.
//!
//! ## One event, from a beacon to a controller update
//!
//! 1. `Event::Beacon { agent: l }` fires. Agent l's estimate η̂_l and velocity v_l go into a
//!    packet in a slab; every other agent k within the channel's reach
//!    ([`acoustic::Budget`]) is handed an arrival starting after distance / c and ending
//!    one airtime later. With a MAC, k's [`acoustic::Receiver`] resolves its arrivals in
//!    time order (lock, interference, half-duplex) when it is settled, and an `RxEnd { rx }`
//!    event acts on the outcome. Without one the outcome is already known: the reception
//!    waits in a list ordered by the key its `RxEnd` would have had and is completed just
//!    before the first event after it.
//! 2. At its end, k measures the relative position η_lk (plus noise) and stores the data.
//! 3. k's controller runs: it time-aligns every fresh neighbour's data by velocity × age,
//!    asks the topology [`topology::Policy`] which neighbours it may use (a_kl), and evaluates
//!    the formation law of Eq. 27 with the avoidance gradient of Eq. 26
//!    ([`control::follower_accel`]). The vehicle model maps the commanded acceleration to a
//!    saturated thrust ([`vehicle::Model::actuation_for`]), held until the next update.
//! 4. Every `PhysicsTick` integrates each hull with RK4 under its held thrust and each
//!    estimate with Eq. 16 ([`control::estimator_correction`]).
//!
//! ```
//! use shoal::{metrics::NullSink, scenario, sim};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/paper-formation.toml");
//! let sc = scenario::load(&path, &["duration_s=20".to_string()]).unwrap();
//! let summary = sim::run(&sc, &mut NullSink).summary;
//! assert!(summary.status.is_ok());
//! ```

// The simulation core (core/), under the names it has always had here.
pub use shoal_core::{
    acoustic, check, control, engine, error, metrics, output, plan, planner, scenario, seed, sim, stats,
    sweep, table, tl, topology, vehicle,
};

#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "plot")]
pub mod plot;
#[cfg(feature = "runner")]
pub mod runner;
#[cfg(feature = "plot")]
pub mod view;
