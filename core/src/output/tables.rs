//! The run's tables in memory, column by column, with the CSV files' column names (the
//! headers above): for programs that want the data without files, such as the Python
//! package. Numbers are kept at full precision (the CSV files print 6 decimals).

use crate::metrics::{AgentEnergy, AgentSample, Histogram, LinkRow, PlanPoint, Sink, TopologySample};

use super::{AGENTS_HEADER, DEPTH_COLUMNS, LINKS_HEADER, PLAN_HEADER, TIMESERIES_HEADER, TOPOLOGY_HEADER};

/// One column of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    F64(Vec<f64>),
    I64(Vec<i64>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::I64(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A table as named columns of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub columns: Vec<(&'static str, Column)>,
}

impl Table {
    /// An empty table with the columns of `header`, those in `int_columns` whole numbers.
    fn new(header: &'static str, int_columns: &[&str]) -> Table {
        Table {
            columns: header
                .split(',')
                .map(|name| {
                    let col = if int_columns.contains(&name) {
                        Column::I64(Vec::new())
                    } else {
                        Column::F64(Vec::new())
                    };
                    (name, col)
                })
                .collect(),
        }
    }

    /// Appends one row, in column order.
    fn push(&mut self, row: &[f64]) {
        debug_assert_eq!(row.len(), self.columns.len());
        for ((_, col), &v) in self.columns.iter_mut().zip(row) {
            match col {
                Column::F64(c) => c.push(v),
                Column::I64(c) => c.push(v as i64),
            }
        }
    }

    pub fn rows(&self) -> usize {
        self.columns.first().map(|c| c.1.len()).unwrap_or(0)
    }
}

/// A sink that keeps `timeseries`, `topology`, `links`, `latency`, `plan` and `agents` as
/// tables.
#[derive(Debug, Clone)]
pub struct TableSink {
    pub timeseries: Table,
    pub topology: Table,
    pub links: Table,
    pub latency: Table,
    pub plan: Table,
    pub agents: Table,
}

impl Default for TableSink {
    fn default() -> TableSink {
        TableSink {
            timeseries: Table::new(TIMESERIES_HEADER, &["agent"]),
            topology: Table::new(TOPOLOGY_HEADER, &["edges", "components", "switches"]),
            links: Table::new(
                LINKS_HEADER,
                &[
                    "from",
                    "to",
                    "sent",
                    "delivered",
                    "lost_range",
                    "lost_channel",
                    "lost_collision",
                    "lost_half_duplex",
                    "lost_depleted",
                    "in_flight",
                ],
            ),
            latency: Table::new("latency_s,count", &["count"]),
            plan: Table::new(PLAN_HEADER, &["agent", "step"]),
            agents: Table::new(AGENTS_HEADER, &["agent"]),
        }
    }
}

impl Sink for TableSink {
    fn agent_sample(&mut self, s: &AgentSample) {
        let depth = s.depth.map(|(z, want)| [z, want]);
        if depth.is_some()
            && self.timeseries.rows() == 0
            && !self.timeseries.columns.iter().any(|c| c.0 == DEPTH_COLUMNS[0])
        {
            let new = DEPTH_COLUMNS.map(|name| (name, Column::F64(Vec::new())));
            self.timeseries.columns.extend(new);
        }
        let row = [
            s.t_s,
            s.agent as f64,
            s.x_m,
            s.y_m,
            s.psi_rad,
            s.u_mps,
            s.v_mps,
            s.r_radps,
            s.xhat_m,
            s.yhat_m,
            s.ref_x_m,
            s.ref_y_m,
            s.x_m - s.ref_x_m,
            s.y_m - s.ref_y_m,
        ];
        match depth {
            Some(d) => self.timeseries.push(&[&row[..], &d[..]].concat()),
            None => self.timeseries.push(&row),
        }
    }

    fn topology_sample(&mut self, s: &TopologySample) {
        self.topology.push(&[
            s.t_s,
            s.edges as f64,
            s.components as f64,
            s.lambda2,
            s.switches as f64,
        ]);
    }

    fn energy(&mut self, e: &AgentEnergy) {
        self.agents.push(&[
            e.agent as f64,
            e.energy_j,
            e.tx_s,
            e.rx_s,
            e.idle_s,
            e.sleep_s,
            e.depleted_s,
        ]);
    }

    fn link(&mut self, l: &LinkRow) {
        let mut row = vec![l.from as f64, l.to as f64, l.sent as f64, l.delivered as f64];
        row.extend(l.lost.0.iter().map(|&x| x as f64));
        row.extend([l.in_flight as f64, l.latency_p50_s, l.latency_p99_s]);
        self.links.push(&row);
    }

    fn latency(&mut self, h: &Histogram) {
        for (v, c) in h.recorded() {
            self.latency.push(&[v, c as f64]);
        }
    }

    fn plan_point(&mut self, p: &PlanPoint) {
        if p.depth_m.is_some() && self.plan.rows() == 0 {
            self.plan.columns.push(("depth_m", Column::F64(Vec::new())));
        }
        let row = [p.round_t_s, p.agent as f64, p.step as f64, p.t_s, p.x_m, p.y_m];
        match p.depth_m {
            Some(z) => self.plan.push(&[&row[..], &[z]].concat()),
            None => self.plan.push(&row),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_into_tables_has_the_csv_columns_and_rows() {
        let path = crate::repo().join("scenarios/paper-formation.toml");
        let sc = crate::scenario::load(&path, &["duration_s=20".to_string()]).expect("bundled");
        let mut t = TableSink::default();
        crate::sim::run(&sc, &mut t);
        let names: Vec<&str> = t.timeseries.columns.iter().map(|c| c.0).collect();
        assert_eq!(names.join(","), TIMESERIES_HEADER);
        // One row per agent per sample, a topology row per sample, from 0 s to 20 s.
        let samples = (20.0 / sc.sample_period.as_secs_f64()) as usize + 1;
        assert_eq!(t.topology.rows(), samples);
        assert_eq!(t.timeseries.rows(), sc.agents.len() * samples);
        assert!(t.links.rows() > 0 && t.latency.rows() > 0);
        for table in [&t.timeseries, &t.topology, &t.links, &t.latency] {
            assert!(table.columns.iter().all(|c| c.1.len() == table.rows()));
        }
    }
}
