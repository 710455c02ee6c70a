//! shoal's native module for Python: loading, runs, sweeps and plans, with tables handed
//! over as column buffers (the Python half, `shoal/__init__.py`, makes them DataFrames).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use pyo3::exceptions::{PyKeyboardInterrupt, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use shoal::error::{ErrorKind, Location};
use shoal::output::tables::{Column, Table, TableSink};

pyo3::create_exception!(
    shoal,
    ConfigError,
    PyValueError,
    "A file or value was refused; `file`, `line`, `column`, `key` and `allowed` say where and what (None where they do not apply)."
);

fn refused(py: Python<'_>, e: &shoal::error::ConfigError) -> PyErr {
    // An override came from Python's `set=`, not the command line's `--set`.
    let message = match e.location() {
        Location::Override { expr } => format!("set={{{expr}}}: {}", e.kind()),
        _ => e.to_string(),
    };
    let err = ConfigError::new_err(message);
    let v = err.value(py);
    let (file, line, column) = match e.location() {
        Location::At {
            file, line, column, ..
        } => (Some(file.clone()), Some(*line), Some(*column)),
        Location::File { file } => (Some(file.clone()), None, None),
        Location::Override { .. } => (None, None, None),
    };
    let key = e.kind().key().map(str::to_string);
    let allowed = match e.kind() {
        ErrorKind::OutOfRange { allowed, .. } => Some(allowed.clone()),
        ErrorKind::NotAllowed { allowed, .. } => Some(allowed.join(", ")),
        ErrorKind::Missing { expected, .. }
        | ErrorKind::WrongType { expected, .. }
        | ErrorKind::Shape { expected, .. } => Some(expected.clone()),
        _ => None,
    };
    for (name, value) in [("file", file), ("key", key), ("allowed", allowed)] {
        let _ = v.setattr(name, value);
    }
    let _ = v.setattr("line", line);
    let _ = v.setattr("column", column);
    err
}

/// A validated scenario.
#[pyclass(name = "Scenario", module = "shoal", frozen)]
struct Scenario {
    sc: shoal::scenario::Scenario,
    path: PathBuf,
}

#[pymethods]
impl Scenario {
    #[getter]
    fn name(&self) -> String {
        self.sc.name.clone()
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.sc.seed
    }
    #[getter]
    fn duration_s(&self) -> f64 {
        self.sc.duration.as_secs_f64()
    }
    #[getter]
    fn agents(&self) -> usize {
        self.sc.agents.len()
    }
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }
    /// What `shoal check` prints: agents, graph spectrum, gain and delay bounds.
    fn check(&self) -> String {
        shoal::check::report(&self.sc)
    }
    fn __repr__(&self) -> String {
        format!(
            "<shoal.Scenario {} ({} agents, {} s, seed {})>",
            self.sc.name,
            self.sc.agents.len(),
            self.sc.duration.as_secs_f64(),
            self.sc.seed
        )
    }
}

/// Loads and validates a scenario; `set` holds `key=value` overrides, as `--set`.
#[pyfunction]
#[pyo3(signature = (path, set = Vec::new()))]
fn load(py: Python<'_>, path: PathBuf, set: Vec<String>) -> PyResult<Scenario> {
    match shoal::scenario::load(&path, &set) {
        Ok(sc) => Ok(Scenario { sc, path }),
        Err(e) => Err(refused(py, &e)),
    }
}

/// A table as a list of (name, "f8" or "i8", little-endian bytes).
fn columns<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for (name, col) in &t.columns {
        let (kind, bytes): (&str, Vec<u8>) = match col {
            Column::F64(v) => ("f8", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
            Column::I64(v) => ("i8", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        };
        list.append((*name, kind, PyBytes::new(py, &bytes)))?;
    }
    Ok(list)
}

/// Runs `f` on another thread with the GIL released, looking every 50 ms for Ctrl-C (which
/// sets `stop`) and printing `progress()` if given once a second has passed; returns what `f`
/// returned and whether Ctrl-C came.
fn watched<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    progress: Option<&(dyn Fn() -> String + Sync)>,
    f: impl FnOnce() -> T + Send,
) -> (T, bool) {
    let started = Instant::now();
    let mut interrupted = false;
    let shown = || progress.filter(|_| started.elapsed() > Duration::from_secs(1));
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let run = s.spawn(f);
            while !run.is_finished() {
                std::thread::sleep(Duration::from_millis(50));
                if !interrupted && Python::attach(|py| py.check_signals()).is_err() {
                    interrupted = true;
                    stop.store(true, Ordering::Relaxed);
                }
                if let Some(p) = shown() {
                    eprint!("\r{}   ", p());
                }
            }
            run.join().expect("the run thread does not panic")
        })
    });
    if shown().is_some() {
        eprintln!();
    }
    (out, interrupted)
}

/// [`watched`] for one run: Ctrl-C raises KeyboardInterrupt once the run has stopped.
fn watched_run<T: Send>(
    py: Python<'_>,
    watch: &shoal::sim::Watch,
    duration_s: f64,
    progress: bool,
    f: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    let started = Instant::now();
    let line = || {
        let t = watch.sim_time_ns.load(Ordering::Relaxed) as f64 / 1e9;
        let rate = watch.events.load(Ordering::Relaxed) as f64 / started.elapsed().as_secs_f64();
        format!("{t:.0} of {duration_s} s simulated, {:.2} M events/s", rate / 1e6)
    };
    match watched(py, &watch.stop, progress.then_some(&line as _), f) {
        (_, true) => Err(PyKeyboardInterrupt::new_err("the run was stopped")),
        (out, false) => Ok(out),
    }
}

/// Runs a scenario. Without `out` nothing is written: the tables come back as columns;
/// with `out` the run's files are written there (the Python side reads them).
#[pyfunction]
#[pyo3(signature = (scenario, out = None, progress = false))]
fn run<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    out: Option<PathBuf>,
    progress: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = &scenario.sc;
    let watch = shoal::sim::Watch::default();
    let result = PyDict::new(py);
    let summary = match &out {
        Some(dir) => {
            let done = watched_run(py, &watch, sc.duration.as_secs_f64(), progress, || {
                shoal::output::run_to_dir(&scenario.path, sc, dir, Some(&watch))
            })?;
            done.map_err(|e| PyOSError::new_err(format!("writing {}: {e}", dir.display())))?
        }
        None => {
            let (summary, tables) = watched_run(py, &watch, sc.duration.as_secs_f64(), progress, || {
                let mut tables = TableSink::default();
                let s = shoal::sim::World::new(sc).run_until_stopped(&mut tables, Some(&watch));
                (s.summary, tables)
            })?;
            let t = PyDict::new(py);
            for (name, table) in [
                ("timeseries", &tables.timeseries),
                ("topology", &tables.topology),
                ("links", &tables.links),
                ("latency", &tables.latency),
                ("plan", &tables.plan),
                ("agents", &tables.agents),
            ] {
                t.set_item(name, columns(py, table)?)?;
            }
            result.set_item("tables", t)?;
            summary
        }
    };
    result.set_item("summary", summary.columns())?;
    Ok(result)
}

/// Runs a sweep, or shard (I, N) of it, into `out` (as `shoal sweep [--shard I/N]`); returns
/// (planned, skipped, ran, failed).
#[pyfunction]
#[pyo3(signature = (path, out, jobs = None, resume = false, shard = None))]
fn sweep(
    py: Python<'_>,
    path: PathBuf,
    out: PathBuf,
    jobs: Option<usize>,
    resume: bool,
    shard: Option<(usize, usize)>,
) -> PyResult<(usize, usize, usize, usize)> {
    if jobs == Some(0) {
        return Err(PyValueError::new_err("jobs = 0: at least 1 is needed"));
    }
    let shard = shard
        .map(|(i, n)| {
            shoal::sweep::Shard::parse(&format!("{i}/{n}")).map_err(|e| PyValueError::new_err(e.to_string()))
        })
        .transpose()?;
    let spec = shoal::sweep::load(&path).map_err(|e| refused(py, &e))?;
    let opts = shoal::sweep::Options {
        out,
        jobs: jobs.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)),
        shard,
        resume,
    };
    let threads = shoal::sweep::Threads::default();
    let (r, _) = watched(py, &threads.stop, None, || {
        shoal::sweep::run(&spec, &opts, &threads)
    });
    let r = r.map_err(|e| match e {
        shoal::sweep::SweepError::Config(c) => Python::attach(|py| refused(py, &c)),
        other => PyOSError::new_err(other.to_string()),
    })?;
    if r.interrupted {
        return Err(PyKeyboardInterrupt::new_err(
            "the sweep was interrupted: finish with resume=True",
        ));
    }
    Ok((r.planned, r.skipped, r.ran, r.failed))
}

/// Joins the shard folders `dirs` of one sweep into `out` (as `shoal merge`); returns the rows.
/// Planned runs that no folder holds raise ValueError naming them, unless `partial`.
#[pyfunction]
#[pyo3(signature = (dirs, out, partial = false))]
fn merge(dirs: Vec<PathBuf>, out: PathBuf, partial: bool) -> PyResult<usize> {
    let m = shoal::sweep::merge(&dirs, &out).map_err(|e| PyOSError::new_err(e.to_string()))?;
    if !m.missing.is_empty() && !partial {
        return Err(PyValueError::new_err(format!(
            "{} of {} planned runs missing ({}): the merge is incomplete (partial=True accepts it)",
            m.missing.len(),
            m.planned,
            m.missing.join(", ")
        )));
    }
    Ok(m.runs)
}

/// A summary as (column, value) pairs.
type Pairs = Vec<(&'static str, String)>;

/// Plans a MovingAI instance: (summary pairs, plan columns).
#[pyfunction]
#[pyo3(signature = (map, scen, agents, planner = "dpc", pi = None, pi_graph = "chain", connectivity = 4))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    map: PathBuf,
    scen: PathBuf,
    agents: usize,
    planner: &str,
    pi: Option<f64>,
    pi_graph: &str,
    connectivity: u8,
) -> PyResult<(Pairs, Bound<'py, PyList>)> {
    use shoal::planner::{PiGraph, PlannerKind};
    let kind = planner.parse::<PlannerKind>().map_err(|_| {
        PyValueError::new_err(format!(
            "planner {planner:?}: allowed {}",
            PlannerKind::NAMES.join(", ")
        ))
    })?;
    let graph = pi_graph
        .parse::<PiGraph>()
        .ok()
        .filter(|g| *g != PiGraph::Designed)
        .ok_or_else(|| PyValueError::new_err(format!("pi_graph {pi_graph:?}: allowed chain, connected")))?;
    if connectivity != 4 && connectivity != 8 {
        return Err(PyValueError::new_err("connectivity: allowed 4 or 8"));
    }
    let job =
        shoal::plan::mapf_job(&map, &scen, agents, connectivity, pi, graph).map_err(|e| refused(py, &e))?;
    let solved = py.detach(|| shoal::plan::solve(&job, kind));
    let mut sink = TableSink::default();
    for p in &solved.points {
        shoal::metrics::Sink::plan_point(&mut sink, p);
    }
    Ok((solved.summary, columns(py, &sink.plan)?))
}

/// Transmission loss and arrivals through a channel file's ocean, written into `out` as
/// `shoal tl` writes them (tl.csv and arrivals.csv; the figures are the command line's).
#[pyfunction]
#[pyo3(signature = (channel, source_depth, receiver_depths, ranges, out, frequency_hz = None))]
fn tl(
    py: Python<'_>,
    channel: PathBuf,
    source_depth: f64,
    receiver_depths: Vec<f64>,
    ranges: &str,
    out: PathBuf,
    frequency_hz: Option<f64>,
) -> PyResult<()> {
    let ranges_m = shoal::tl::parse_ranges(ranges).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let req = shoal::tl::Request {
        source_depth_m: source_depth,
        receiver_depths_m: receiver_depths,
        ranges_m,
        frequency_hz,
        mode: shoal::tl::Mode::Incoherent,
        max_ray_steps: shoal::tl::DEFAULT_MAX_RAY_STEPS,
        max_memory_gb: shoal::tl::DEFAULT_MAX_MEMORY_GB,
        plane: None,
    };
    py.detach(|| shoal::tl::compute(&channel, &req).and_then(|t| t.write(&out)))
        .map_err(|e| match e {
            shoal::tl::TlError::Channel(c) => Python::attach(|py| refused(py, &c)),
            e if e.is_input() => PyValueError::new_err(e.to_string()),
            e => PyOSError::new_err(e.to_string()),
        })?;
    Ok(())
}

/// `shoal table DIR --by KEY [--against V] ... [--metrics ...] --format F`: the table's text
/// (`by` and `against` one entry per comparison).
#[pyfunction]
#[pyo3(signature = (dir, by, against = Vec::new(), metrics = Vec::new(), format = "csv"))]
fn table(
    dir: PathBuf,
    by: Vec<String>,
    against: Vec<String>,
    metrics: Vec<String>,
    format: &str,
) -> PyResult<String> {
    let format = format.parse().map_err(|_| {
        PyValueError::new_err(format!(
            "format={format:?}: one of {}",
            shoal::table::Format::NAMES.join(", ")
        ))
    })?;
    let o = shoal::table::Options {
        by,
        against,
        metrics,
        format,
    };
    shoal::table::table(&dir, &o, None)
        .map(|(text, _)| text)
        .map_err(|e| match e.is_input() {
            true => PyValueError::new_err(e.to_string()),
            false => PyOSError::new_err(e.to_string()),
        })
}

#[pymodule]
fn _shoal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ConfigError", m.py().get_type::<ConfigError>())?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(tl, m)?)?;
    m.add_function(wrap_pyfunction!(table, m)?)?;
    Ok(())
}
