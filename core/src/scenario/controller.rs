//! The `[controller]` table: the formation and leader gains, avoidance, and when each
//! controller runs.

pub use source::{Config, ConfigError, ErrorKind, Range};

use super::{ControlInput, Controller, source};
use crate::control::{Avoidance, AvoidanceInput, FormationGains};
use crate::engine::SimTime;

pub(super) fn read_controller(cfg: &mut Config) -> Result<Controller, ConfigError> {
    let safe_m = cfg.f64("controller.safe_distance_m", Some(0.5), Range::positive(1e3))?;
    let detect_m = cfg.f64("controller.detection_radius_m", Some(1.2), Range::positive(1e4))?;
    if detect_m <= safe_m {
        let reason = format!(
            "`controller.detection_radius_m` = {detect_m} must exceed `controller.safe_distance_m` = {safe_m} (set at {})",
            cfg.place("controller.safe_distance_m")
        );
        let kind = ErrorKind::conflict(
            "controller.detection_radius_m",
            "controller.safe_distance_m",
            reason,
        );
        return Err(cfg.error("controller.detection_radius_m", kind));
    }
    let avoidance_input = cfg.choice("controller.avoidance_input", Some(AvoidanceInput::Estimate))?;
    Ok(Controller {
        gains: FormationGains {
            kp: cfg.f64("controller.kp", Some(0.1), Range::closed(0.0, 1e3))?,
            gamma: cfg.f64("controller.gamma", Some(2.0), Range::closed(0.0, 1e3))?,
            k_avoid: cfg.f64("controller.k_avoid", Some(1.0), Range::closed(0.0, 1e6))?,
        },
        avoidance: Avoidance { detect_m, safe_m },
        avoidance_input,
        period: controller_period(cfg)?,
        input: cfg.choice("controller.input", Some(ControlInput::Acceleration))?,
    })
}

/// `controller.period_s`: 0 (update on arrivals only) or a period of at least
/// [`source::RESOLUTION_S`].
pub(super) fn controller_period(cfg: &mut Config) -> Result<SimTime, ConfigError> {
    let key = "controller.period_s";
    let p = cfg.f64(key, Some(0.0), Range::closed(0.0, 3600.0))?;
    if p > 0.0 && p < source::RESOLUTION_S {
        let allowed = format!("0, or {} ≤ x ≤ 3600", source::RESOLUTION_S);
        return Err(cfg.error(
            key,
            ErrorKind::out_of_range(key, crate::error::number_text(p), allowed),
        ));
    }
    Ok(SimTime::from_secs_f64(p))
}
