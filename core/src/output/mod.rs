//! Output sinks (ARCHITECTURE.md §8): CSV files and the run manifest.
//!
//! Owns every file the simulator writes. Files are written under a temporary name and renamed
//! into place when complete, so a reader never sees a partial file as a finished one.

mod folder;
mod reading;
pub mod tables;

pub use reading::{CsvRecord, CsvTable, csv_records};

pub use folder::run_to_dir;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::metrics::{
    AgentEnergy, AgentSample, LinkRow, PlanPoint, ReceptionRecord, Sink, Summary, TopologySample,
    Transmission, num,
};

/// The columns `timeseries.csv` gains where vehicles move in depth (issue 49).
pub const DEPTH_COLUMNS: [&str; 2] = ["depth_m", "depth_desired_m"];
pub const TIMESERIES_HEADER: &str =
    "t_s,agent,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,xhat_m,yhat_m,ref_x_m,ref_y_m,err_x_m,err_y_m";
pub const TOPOLOGY_HEADER: &str = "t_s,edges,components,lambda2,switches";
pub const LINKS_HEADER: &str = "from,to,sent,delivered,lost_range,lost_channel,lost_collision,lost_half_duplex,lost_depleted,in_flight,latency_p50_s,latency_p99_s";
pub const AGENTS_HEADER: &str = "agent,energy_j,tx_s,rx_s,idle_s,sleep_s,depleted_s";
pub const TRANSMISSIONS_HEADER: &str = "t_s,agent,x_m,y_m,depth_m,bits";
pub const RECEPTIONS_HEADER: &str = "from,to,sent_s,start_s,end_s,outcome,delay_spread_s";

/// A file being written under `NAME.tmp`, renamed to `NAME` by [`AtomicFile::commit`]. One
/// dropped uncommitted (an error, an interrupted run) removes its temporary file.
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<BufWriter<File>>,
}

/// The temporary files being written, so that a signal can remove them before the process
/// exits ([`remove_temporaries`]): a file is created and renamed with this lock held.
static TEMPORARIES: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    TEMPORARIES.lock().unwrap_or_else(|e| e.into_inner())
}

fn forget(list: &mut Vec<PathBuf>, tmp: &Path) {
    if let Some(i) = list.iter().position(|p| p == tmp) {
        list.swap_remove(i);
    }
}

/// Removes every temporary file still being written and returns the lock, which the caller
/// holds until it exits, so that none is created or renamed into place afterwards.
pub fn remove_temporaries() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    let mut list = temporaries();
    for tmp in list.drain(..) {
        let _ = std::fs::remove_file(tmp);
    }
    list
}

impl AtomicFile {
    pub fn create(path: PathBuf) -> io::Result<AtomicFile> {
        let mut tmp = path.clone().into_os_string();
        tmp.push(".tmp");
        let tmp = PathBuf::from(tmp);
        let mut list = temporaries();
        let file = File::create(&tmp)?;
        list.push(tmp.clone());
        let out = Some(BufWriter::with_capacity(1 << 16, file));
        Ok(AtomicFile { path, tmp, out })
    }

    pub fn commit(mut self) -> io::Result<()> {
        let out = self.out.as_mut().expect("an uncommitted file has its writer");
        out.flush()?;
        out.get_ref().sync_all()?;
        let mut list = temporaries();
        forget(&mut list, &self.tmp);
        drop(self.out.take());
        std::fs::rename(&self.tmp, &self.path).inspect_err(|_| {
            let _ = std::fs::remove_file(&self.tmp);
        })
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            let mut list = temporaries();
            forget(&mut list, &self.tmp);
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out
            .as_mut()
            .expect("an uncommitted file has its writer")
            .write(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.out
            .as_mut()
            .expect("an uncommitted file has its writer")
            .flush()
    }
}

/// The largest file of a run or sweep folder read back (`shoal plot`, `view`, `check --run`,
/// merge, resume): 4 GiB, four times the time series of scale-10000's 600 s (about 1 GB).
pub const MAX_OUTPUT_BYTES: u64 = 4 << 30;

/// The text of a file of a run or sweep folder, read as input: a file that is not a regular
/// file (a folder, a pipe, a device) or is larger than [`MAX_OUTPUT_BYTES`] is refused before
/// it is read (`InvalidData`, saying why).
pub fn read_output(path: &Path) -> io::Result<String> {
    crate::scenario::read_bounded(path, MAX_OUTPUT_BYTES, "a run's file")
}

/// Writes a whole small file atomically.
pub fn write_atomic(path: PathBuf, contents: impl AsRef<[u8]>) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(contents.as_ref())?;
    f.commit()
}

/// A CSV row built in place, numbers written without allocating (`timeseries.csv` has a
/// row per agent per sample).
#[derive(Default)]
struct Row(Vec<u8>);

impl Row {
    /// Six decimals, with −0 folded to 0: exactly what `format!("{x:.6}")` prints, from an
    /// integer when x·10⁶ is clearly not a tie.
    fn fixed(&mut self, x: f64) -> &mut Row {
        let m = (x * 1e6).round();
        // x·10⁶ − m with one rounding: when it is clearly inside ±½, m is the exact decimal
        // rounding of x's binary value; near a tie (or for huge values) core::fmt decides.
        if m.abs() < 1e15 && x.mul_add(1e6, -m).abs() < 0.499 {
            let m = m as i64;
            if m < 0 {
                self.0.push(b'-');
            }
            let u = m.unsigned_abs();
            self.uint(u / 1_000_000);
            self.0.push(b'.');
            let frac = u % 1_000_000;
            for p in [100_000, 10_000, 1_000, 100, 10, 1] {
                self.0.push(b'0' + (frac / p % 10) as u8);
            }
        } else {
            let s = format!("{x:.6}");
            self.0.extend_from_slice(if s == "-0.000000" {
                b"0.000000"
            } else {
                s.as_bytes()
            });
        }
        self.0.push(b',');
        self
    }

    fn text(&mut self, t: &str) -> &mut Row {
        self.0.extend_from_slice(t.as_bytes());
        self.0.push(b',');
        self
    }

    fn int(&mut self, v: usize) -> &mut Row {
        self.uint(v as u64);
        self.0.push(b',');
        self
    }

    fn uint(&mut self, mut v: u64) {
        let mut digits = [0u8; 20];
        let mut i = digits.len();
        loop {
            i -= 1;
            digits[i] = b'0' + (v % 10) as u8;
            v /= 10;
            if v == 0 {
                break;
            }
        }
        self.0.extend_from_slice(&digits[i..]);
    }

    /// Ends the row (the last comma becomes a newline), writes it and starts afresh.
    fn write_to(&mut self, out: &mut impl Write) -> io::Result<()> {
        if let Some(last) = self.0.last_mut() {
            *last = b'\n';
        }
        let r = out.write_all(&self.0);
        self.0.clear();
        r
    }
}

/// `timeseries.csv`, `topology.csv` and `links.csv` of one run.
pub struct CsvSink {
    dir: PathBuf,
    timeseries: AtomicFile,
    /// Whether `timeseries.csv`'s header is written (at its first row, which says whether
    /// the run moves in depth; at the end if it has none).
    timeseries_header: bool,
    topology: AtomicFile,
    links: AtomicFile,
    /// `plan.csv`, opened at the first plan (planning runs only).
    plan: Option<AtomicFile>,
    row: Row,
    /// `transmissions.csv` and `receptions.csv`, opened at their first row.
    transmissions: Option<AtomicFile>,
    receptions: Option<AtomicFile>,
    agents: Option<AtomicFile>,
    /// `latency.csv` (the histogram `shoal plot` draws), handed over at the end of the run.
    latency: Option<crate::metrics::Histogram>,
    error: Option<io::Error>,
}

pub const PLAN_HEADER: &str = "round_t_s,agent,step,t_s,x_m,y_m";

/// `plan.csv`'s header: [`PLAN_HEADER`], and `depth_m` for plans in depth (as `p` is).
fn plan_header(p: Option<&PlanPoint>) -> String {
    match p.and_then(|p| p.depth_m) {
        Some(_) => format!("{PLAN_HEADER},depth_m"),
        None => PLAN_HEADER.into(),
    }
}

/// One `plan.csv` row, in [`plan_header`]'s columns.
fn plan_row<'r>(row: &'r mut Row, p: &PlanPoint) -> &'r mut Row {
    let row = row
        .fixed(p.round_t_s)
        .int(p.agent)
        .int(p.step)
        .fixed(p.t_s)
        .fixed(p.x_m)
        .fixed(p.y_m);
    match p.depth_m {
        Some(z) => row.fixed(z),
        None => row,
    }
}

/// `plan.csv` text of `points` (the schema a planning run's sink writes).
pub fn plan_csv(points: &[PlanPoint]) -> String {
    let mut out = format!("{}\n", plan_header(points.first())).into_bytes();
    let mut row = Row::default();
    for p in points {
        plan_row(&mut row, p)
            .write_to(&mut out)
            .expect("writing to memory");
    }
    String::from_utf8(out).expect("CSV is UTF-8")
}

impl CsvSink {
    pub fn create(dir: &Path) -> io::Result<CsvSink> {
        let timeseries = AtomicFile::create(dir.join("timeseries.csv"))?;
        let mut topology = AtomicFile::create(dir.join("topology.csv"))?;
        writeln!(topology, "{TOPOLOGY_HEADER}")?;
        let mut links = AtomicFile::create(dir.join("links.csv"))?;
        writeln!(links, "{LINKS_HEADER}")?;
        Ok(CsvSink {
            dir: dir.to_path_buf(),
            timeseries,
            timeseries_header: false,
            topology,
            links,
            plan: None,
            row: Row::default(),
            transmissions: None,
            receptions: None,
            agents: None,
            latency: None,
            error: None,
        })
    }

    fn keep(&mut self, r: io::Result<()>) {
        if let Err(e) = r {
            self.error.get_or_insert(e);
        }
    }

    /// Commits every file, or reports the first write error.
    pub fn finish(mut self) -> io::Result<()> {
        if let Some(e) = self.error {
            return Err(e);
        }
        if !self.timeseries_header {
            writeln!(self.timeseries, "{TIMESERIES_HEADER}")?;
        }
        self.timeseries.commit()?;
        self.topology.commit()?;
        let mut text = String::from("latency_s,count\n");
        for (v, c) in self.latency.map(|h| h.recorded()).unwrap_or_default() {
            text += &format!("{},{c}\n", num(v));
        }
        write_atomic(self.dir.join("latency.csv"), &text)?;
        for f in [self.plan, self.transmissions, self.receptions, self.agents]
            .into_iter()
            .flatten()
        {
            f.commit()?;
        }
        self.links.commit()
    }
}

impl Sink for CsvSink {
    fn agent_sample(&mut self, s: &AgentSample) {
        if !self.timeseries_header {
            self.timeseries_header = true;
            let depth = s
                .depth
                .map(|_| format!(",{}", DEPTH_COLUMNS.join(",")))
                .unwrap_or_default();
            let r = writeln!(self.timeseries, "{TIMESERIES_HEADER}{depth}");
            self.keep(r);
        }
        self.row
            .fixed(s.t_s)
            .int(s.agent)
            .fixed(s.x_m)
            .fixed(s.y_m)
            .fixed(s.psi_rad)
            .fixed(s.u_mps)
            .fixed(s.v_mps)
            .fixed(s.r_radps)
            .fixed(s.xhat_m)
            .fixed(s.yhat_m)
            .fixed(s.ref_x_m)
            .fixed(s.ref_y_m)
            .fixed(s.x_m - s.ref_x_m)
            .fixed(s.y_m - s.ref_y_m);
        if let Some((z, want)) = s.depth {
            self.row.fixed(z).fixed(want);
        }
        let r = self.row.write_to(&mut self.timeseries);
        self.keep(r);
    }

    fn topology_sample(&mut self, s: &TopologySample) {
        self.row
            .fixed(s.t_s)
            .int(s.edges)
            .int(s.components)
            .fixed(s.lambda2)
            .int(s.switches);
        let r = self.row.write_to(&mut self.topology);
        self.keep(r);
    }

    fn failed(&self) -> bool {
        self.error.is_some()
    }

    fn latency(&mut self, h: &crate::metrics::Histogram) {
        self.latency = Some(h.clone());
    }

    fn plan_point(&mut self, p: &PlanPoint) {
        let Some(file) = opened(
            &mut self.plan,
            &self.dir,
            "plan.csv",
            &plan_header(Some(p)),
            &mut self.error,
        ) else {
            return;
        };
        let r = plan_row(&mut self.row, p).write_to(file);
        self.keep(r);
    }

    fn transmission(&mut self, t: &Transmission) {
        let Some(file) = opened(
            &mut self.transmissions,
            &self.dir,
            "transmissions.csv",
            TRANSMISSIONS_HEADER,
            &mut self.error,
        ) else {
            return;
        };
        // Shortest round-trip forms: a replay sees exactly the same instants and positions.
        let r = writeln!(
            file,
            "{},{},{},{},{},{}",
            t.t_s, t.agent, t.x_m, t.y_m, t.depth_m, t.bits
        );
        self.keep(r);
    }

    fn reception(&mut self, x: &ReceptionRecord) {
        let Some(file) = opened(
            &mut self.receptions,
            &self.dir,
            "receptions.csv",
            RECEPTIONS_HEADER,
            &mut self.error,
        ) else {
            return;
        };
        let outcome = match x.outcome {
            None => "delivered",
            Some(c) => c.name(),
        };
        let r = writeln!(
            file,
            "{},{},{},{},{},{outcome},{}",
            x.from,
            x.to,
            nanosecond_digits(x.sent_s),
            nanosecond_digits(x.start_s),
            nanosecond_digits(x.end_s),
            nanosecond_digits(x.delay_spread_s)
        );
        self.keep(r);
    }

    fn energy(&mut self, e: &AgentEnergy) {
        let Some(file) = opened(
            &mut self.agents,
            &self.dir,
            "agents.csv",
            AGENTS_HEADER,
            &mut self.error,
        ) else {
            return;
        };
        let r = self
            .row
            .int(e.agent)
            .text(&num(e.energy_j))
            .text(&num(e.tx_s))
            .text(&num(e.rx_s))
            .text(&num(e.idle_s))
            .text(&num(e.sleep_s))
            .text(&num(e.depleted_s))
            .write_to(file);
        self.keep(r);
    }

    fn link(&mut self, l: &LinkRow) {
        self.row
            .int(l.from)
            .int(l.to)
            .int(l.sent as usize)
            .int(l.delivered as usize);
        for lost in l.lost.0 {
            self.row.int(lost as usize);
        }
        self.row.int(l.in_flight as usize);
        for q in [l.latency_p50_s, l.latency_p99_s] {
            self.row.text(&num(q));
        }
        let r = self.row.write_to(&mut self.links);
        self.keep(r);
    }
}

/// An optional file, opened with its header at its first row; a failure to open is kept
/// as the sink's error.
fn opened<'f>(
    slot: &'f mut Option<AtomicFile>,
    dir: &Path,
    name: &str,
    header: &str,
    error: &mut Option<io::Error>,
) -> Option<&'f mut AtomicFile> {
    if slot.is_none() {
        match AtomicFile::create(dir.join(name)).and_then(|mut f| writeln!(f, "{header}").map(|_| f)) {
            Ok(f) => *slot = Some(f),
            Err(e) => {
                error.get_or_insert(e);
                return None;
            }
        }
    }
    slot.as_mut()
}

/// Nanosecond precision for event instants.
fn nanosecond_digits(x: f64) -> String {
    format!("{x:.9}")
}

/// CSV text of header and one row for `summary.csv`.
pub fn summary_csv(summary: &Summary) -> String {
    let cols = summary.columns();
    let header: Vec<&str> = cols.iter().map(|(k, _)| *k).collect();
    let row: Vec<&str> = cols.iter().map(|(_, v)| v.as_str()).collect();
    csv_line(&header) + &csv_line(&row)
}

/// One CSV line (with its newline) of `fields`, quoted where needed (the `csv` crate: a
/// field holding a comma, quote or line break).
pub fn csv_line<S: AsRef<str>>(fields: &[S]) -> String {
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing into memory cannot fail.
    let _ = w.write_record(fields.iter().map(|f| f.as_ref()));
    let bytes = w.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// Build-time provenance for manifests.
pub fn git_commit() -> Option<&'static str> {
    Some(env!("SHOAL_GIT_COMMIT")).filter(|s| !s.is_empty())
}

pub fn git_dirty() -> Option<bool> {
    match env!("SHOAL_GIT_DIRTY") {
        "true" => Some(true),
        "false" => Some(false),
        _ => None,
    }
}

/// ISO 8601 (RFC 3339) UTC time of a Unix timestamp, to the second (humantime).
pub fn iso8601(unix_s: u64) -> String {
    let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(unix_s);
    humantime::format_rfc3339_seconds(t).to_string()
}

pub fn now_unix() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0)
}

/// `manifest.json` text: what every manifest says (tool, version, commit, command line, start,
/// end and wall time) together with the `specific` fields of a run or a sweep.
pub fn manifest(specific: serde_json::Value, started_unix: u64, wall_s: f64) -> String {
    let mut m = serde_json::json!({
        "tool": "shoal",
        "version": env!("CARGO_PKG_VERSION"),
        "git_commit": git_commit(),
        "git_dirty": git_dirty(),
        "command_line": std::env::args().collect::<Vec<_>>(),
        "started_at": iso8601(started_unix),
        "finished_at": iso8601(now_unix()),
        "wall_s": wall_s,
    });
    if let (Some(m), serde_json::Value::Object(extra)) = (m.as_object_mut(), specific) {
        m.extend(extra);
    }
    serde_json::to_string_pretty(&m).expect("json values serialize") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_records_read_quotes_and_line_breaks_and_round_trip() {
        let text = "h1,h2\na,\"b,c\"\n\"d \"\"e\"\"\",\"two\nlines\"\ncut,sho";
        let r = csv_records(text);
        assert_eq!(r.len(), 4);
        assert_eq!(r[1].fields, ["a", "b,c"]);
        assert_eq!(r[2].fields, ["d \"e\"", "two\nlines"]);
        assert_eq!((r[2].line, r[2].raw), (3, "\"d \"\"e\"\"\",\"two\nlines\"\n"));
        assert_eq!(
            (r[3].line, r[3].raw),
            (5, "cut,sho"),
            "a last line cut short has no line end"
        );
        let fields = ["plain", "a,b", "say \"hi\"", "", "line\nbreak"];
        let line = csv_line(&fields);
        assert_eq!(csv_records(&line)[0].fields, fields);
        assert_eq!(csv_records(&line)[0].raw, line);
    }

    #[test]
    fn iso8601_known_dates() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00Z");
        // 2000-03-01 is day 11017 after the epoch (a leap-year boundary).
        assert_eq!(iso8601(11_017 * 86_400 + 3661), "2000-03-01T01:01:01Z");
    }

    #[test]
    fn fixed_prints_what_core_fmt_prints() {
        let mut z = 99u64;
        let mut xs = vec![
            0.0, -0.0, -1e-7, 4e-7, 0.5e-6, 1.5e-6, 2.5e-6, 123.4565, -7.0000005, 1e14, 3e20,
        ];
        for _ in 0..100_000 {
            z = z
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (z >> 11) as f64 / (1u64 << 53) as f64;
            xs.push((u - 0.5) * 10f64.powi((z % 14) as i32 - 4));
        }
        let mut row = Row::default();
        for x in xs {
            let reference = format!("{x:.6}");
            let reference = if reference == "-0.000000" {
                "0.000000".to_string()
            } else {
                reference
            };
            let mut out = Vec::new();
            row.fixed(x).write_to(&mut out).unwrap();
            assert_eq!(String::from_utf8(out).unwrap(), reference + "\n", "{x:e}");
        }
    }

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(
            csv_line(&["a,b", "say \"x\"", "plain", ""]),
            "\"a,b\",\"say \"\"x\"\"\",plain,\n"
        );
    }
}
