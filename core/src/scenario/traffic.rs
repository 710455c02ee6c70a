//! `[traffic]`: when agents send. Periodic beacons (`beacon.*`, the default), a Poisson
//! source per agent, or a schedule replayed from a CSV file with `transmissions.csv`'s
//! columns `t_s`, `agent` and `bits` (others are ignored), so that a run replays another's
//! traffic exactly.

use std::path::Path;

use serde::Serialize;

use super::source::{
    Config, ConfigError, ErrorKind, Range, csv_columns, csv_rows, error_at, field_at, read_text,
};
use crate::engine::SimTime;

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "pattern", rename_all = "kebab-case")]
pub enum Traffic {
    /// Every `beacon.period_s` ± `beacon.jitter_s`, the first uniform in one period.
    Beacons,
    /// Exponential intervals of mean 1 / `rate_hz`, from the agent's beacon stream.
    Poisson { rate_hz: f64 },
    /// Each agent's send instants, in time order, from `file` (`rows` in all).
    File {
        file: String,
        rows: usize,
        #[serde(skip)]
        sends: Vec<Vec<SimTime>>,
    },
}

impl Traffic {
    /// Sends per agent per second, on average over a run of `duration_s` (for the budget).
    pub fn rate_hz(&self, beacon_period_s: f64, agents: usize, duration_s: f64) -> f64 {
        match self {
            Traffic::Beacons => 1.0 / beacon_period_s,
            Traffic::Poisson { rate_hz } => *rate_hz,
            Traffic::File { rows, .. } => *rows as f64 / agents as f64 / duration_s.max(1e-9),
        }
    }
}

/// `traffic.pattern`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum Pattern {
    Beacons,
    Poisson,
    File,
}

/// Reads `[traffic]` for `agents` agents. A file's rows must all have the same `bits` (every
/// packet of a run has one size): that size is returned, on the air (payload and MAC header).
pub(super) fn read(
    cfg: &mut Config,
    agents: usize,
    duration_s: f64,
) -> Result<(Traffic, Option<u32>), ConfigError> {
    let default = if cfg.is_set("traffic.file") {
        Pattern::File
    } else {
        Pattern::Beacons
    };
    Ok(match cfg.choice("traffic.pattern", Some(default))? {
        Pattern::Beacons => (Traffic::Beacons, None),
        Pattern::Poisson => (
            Traffic::Poisson {
                rate_hz: cfg.f64("traffic.rate_hz", None, Range::positive(1e3))?,
            },
            None,
        ),
        Pattern::File => {
            let name = cfg.string("traffic.file", None)?;
            let path = cfg.folder_of("traffic.file").join(&name);
            let (sends, rows, bits) = schedule(&path, agents, duration_s)?;
            (
                Traffic::File {
                    file: name,
                    rows,
                    sends,
                },
                Some(bits),
            )
        }
    })
}

/// Each agent's send instants from a schedule file, its row count, and the packets' bits.
fn schedule(
    path: &Path,
    agents: usize,
    duration_s: f64,
) -> Result<(Vec<Vec<SimTime>>, usize, u32), ConfigError> {
    let text = read_text(path)?;
    let at = |offset: usize, kind: ErrorKind| error_at(path, &text, offset, kind);
    let expected = "a header with the columns t_s, agent and bits (transmissions.csv's)";
    let [ct, ca, cb] = csv_columns(path, &text, ["t_s", "agent", "bits"], expected)?;
    let mut sends = vec![Vec::new(); agents];
    let mut bits: Option<u32> = None;
    let mut rows = 0;
    for (start, fields) in csv_rows(&text) {
        // The byte offset of field i, for the message's column.
        let field_at = |i: usize| field_at(start, &fields, i);
        let get = |i: usize, what: &str| {
            fields.get(i).map(|f| f.trim()).ok_or_else(|| {
                let expected = format!("column {} of the row", i + 1);
                at(
                    start,
                    ErrorKind::Missing {
                        key: what.into(),
                        expected,
                    },
                )
            })
        };
        let refused = |i: usize, key: &str, allowed: String| {
            at(
                field_at(i),
                ErrorKind::out_of_range(key, fields[i].trim(), allowed),
            )
        };
        let t: f64 = get(ct, "t_s")?
            .parse()
            .ok()
            .filter(|t: &f64| (0.0..=duration_s).contains(t))
            .ok_or_else(|| {
                refused(
                    ct,
                    "t_s",
                    format!("a time 0 ≤ t ≤ {duration_s}, the run's duration_s"),
                )
            })?;
        let agent: usize = get(ca, "agent")?
            .parse()
            .ok()
            .filter(|a| *a < agents)
            .ok_or_else(|| refused(ca, "agent", format!("a whole number 0 ≤ agent ≤ {}", agents - 1)))?;
        let b: u32 = get(cb, "bits")?
            .parse()
            .ok()
            .filter(|b| (1..=1 << 20).contains(b))
            .ok_or_else(|| refused(cb, "bits", "a whole number 1 ≤ bits ≤ 1048576".into()))?;
        match bits {
            Some(first) if first != b => {
                let reason = format!(
                    "`bits` = {b}, but the first row has {first}: every packet of a run has one size"
                );
                return Err(at(
                    field_at(cb),
                    ErrorKind::conflict("bits", "the first row's bits", reason),
                ));
            }
            _ => bits = Some(b),
        }
        sends[agent].push(SimTime::from_secs_f64(t));
        rows += 1;
    }
    let Some(bits) = bits else {
        let expected = "a row after the header (the schedule has none)".into();
        return Err(at(text.len(), ErrorKind::Truncated { expected }));
    };
    for s in &mut sends {
        s.sort_unstable();
    }
    Ok((sends, rows, bits))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A schedule file of its own for each call (tests run in parallel), removed when
    /// dropped.
    fn write(text: &str) -> tempfile::TempPath {
        let file = tempfile::Builder::new().suffix(".csv").tempfile().unwrap();
        std::fs::write(file.path(), text).unwrap();
        file.into_temp_path()
    }

    #[test]
    fn a_schedule_is_read_by_column_name_and_sorted_per_agent() {
        // transmissions.csv's own columns, rows out of order.
        let p = write(
            "t_s,agent,x_m,y_m,depth_m,bits\n3.001,1,100,0,50,160\n1,0,0,0,50,160\n0.5,1,100,0,50,160\n",
        );
        let (sends, rows, bits) = schedule(&p, 2, 20.0).unwrap();
        assert_eq!((rows, bits), (3, 160));
        assert_eq!(sends[0], vec![SimTime::from_secs_f64(1.0)]);
        assert_eq!(
            sends[1],
            vec![SimTime::from_secs_f64(0.5), SimTime::from_secs_f64(3.001)]
        );
    }

    #[test]
    fn a_bad_row_is_refused_at_its_line_and_column() {
        let p = write("t_s,agent,bits\n1.0,0,160\n2.0,7,160\n");
        let e = schedule(&p, 2, 20.0).unwrap_err().to_string();
        assert!(e.contains(":3:5"), "{e}");
        assert!(e.contains("0 ≤ agent ≤ 1"), "{e}");
        let p = write("t_s,agent,bits\n1.0,0,160\n2.0,1,80\n");
        let e = schedule(&p, 2, 20.0).unwrap_err().to_string();
        assert!(e.contains(":3:7") && e.contains("one size"), "{e}");
        let p = write("time,agent,bits\n1.0,0,160\n");
        assert!(
            schedule(&p, 2, 20.0)
                .unwrap_err()
                .to_string()
                .contains("t_s, agent and bits")
        );
        let p = write("t_s,agent,bits\n30,0,160\n");
        assert!(
            schedule(&p, 2, 20.0)
                .unwrap_err()
                .to_string()
                .contains("0 ≤ t ≤ 20")
        );
    }
}
