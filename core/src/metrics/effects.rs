//! What a comparison of runs may call a difference (issue 53): each summary metric's smallest
//! effect worth reporting (a smaller difference of medians is no finding, however small its
//! p; `shoal table` tests for equivalence within it instead), and the metrics that time
//! something that may never happen (NaN in summary.csv: censored at the run's end).

/// The smallest difference of a metric worth reporting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SmallestEffect {
    /// In the metric's unit.
    Absolute(f64),
    /// A fraction of the baseline's median.
    Relative(f64),
}

impl SmallestEffect {
    /// δ against a baseline whose median is `baseline` (0 where a relative δ has no scale).
    pub fn against(self, baseline: f64) -> f64 {
        match self {
            SmallestEffect::Absolute(d) => d,
            SmallestEffect::Relative(f) => match (f * baseline).abs() {
                d if d.is_finite() => d,
                _ => 0.0,
            },
        }
    }
}

/// The smallest effect of a summary column: 1 cm for distances and errors, one percentage
/// point for shares (delivery, time connected), 1 s for times of the formation and its
/// observer, 10 ms for latencies and ages, one event for counts of contacts and violations;
/// 1 % of the baseline's median for every other column (energies, packet counts,
/// connectivity, costs, and columns shoal does not know).
pub fn smallest_effect(column: &str) -> SmallestEffect {
    use SmallestEffect::*;
    match column {
        "pdr" | "connected_fraction" => Absolute(0.01),
        "settle_time_s" | "observer_settle_s" | "observer_t0_s" | "pi_broken_s" => Absolute(1.0),
        c if c.starts_with("latency_") || c.starts_with("aoi_") => Absolute(0.01),
        "collisions" | "within_r" | "seabed_contacts" | "safety_violations" | "ftc_stale" => Absolute(1.0),
        c if c.ends_with("_m") => Absolute(0.01),
        _ => Relative(0.01),
    }
}

/// Whether a NaN in `column` means "it never happened before the run ended" (the formation
/// never settled, the observer's error never stayed below its tolerance), so that a comparison
/// counts the run as censored at its end rather than leaving it out.
pub fn censored_at_end(column: &str) -> bool {
    matches!(column, "settle_time_s" | "observer_settle_s")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_metric_has_its_smallest_effect() {
        assert_eq!(smallest_effect("formation_error_final_m").against(5.0), 0.01);
        assert_eq!(smallest_effect("pdr").against(0.5), 0.01);
        assert_eq!(smallest_effect("collisions").against(0.0), 1.0);
        assert_eq!(smallest_effect("latency_p50_s").against(1.0), 0.01);
        // Relative: 1 % of the baseline's median, nothing where the median is not finite.
        assert_eq!(smallest_effect("energy_total_j").against(-200.0), 2.0);
        assert_eq!(smallest_effect("packets_delivered").against(f64::NAN), 0.0);
        assert!(censored_at_end("settle_time_s") && !censored_at_end("pdr"));
    }
}
