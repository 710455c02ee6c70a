//! `shoal plan`: plans on a MovingAI map and scenario, or for a scenario's agents, and writes
//! `plan.csv` and `plan_summary.csv`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::metrics::PlanPoint;
use crate::output::{plan_csv, write_atomic};
use crate::planner::{self, Connectivity, GridMap, Job, Moves, PiGraph, PlannerKind, Problem};
use crate::scenario::{ConfigError, ErrorKind, Scenario, read_text};

/// The MovingAI job of `shoal plan --map --scen --agents`. An instance with a pair that
/// breaks π already at its start or goal is refused (no plan can keep it), naming the pairs
/// (scenarios get the same check at load).
pub fn mapf_job(
    map_path: &Path,
    scen_path: &Path,
    agents: usize,
    connectivity: u8,
    pi: Option<f64>,
    pi_graph: PiGraph,
) -> Result<Job, ConfigError> {
    if agents == 0 {
        let kind = ErrorKind::out_of_range("agents", "0", "at least 1");
        return Err(ConfigError::file(scen_path.display().to_string(), kind));
    }
    if let Some(pi) = pi.filter(|p| !(p.is_finite() && *p >= 1.0)) {
        let kind = ErrorKind::out_of_range("pi", pi.to_string(), "a number of cells, 1 ≤ x < ∞");
        return Err(ConfigError::file(scen_path.display().to_string(), kind));
    }
    let map = GridMap::parse_map(map_path, &read_text(map_path)?)?;
    let tasks = planner::parse_scen(scen_path, &read_text(scen_path)?, agents, &map)?;
    let moves = if connectivity == 4 {
        Moves::MAPF
    } else {
        Moves {
            connectivity: Connectivity::Eight,
            unit_cost: false,
            wait_cost: 1.0,
        }
    };
    // A MovingAI instance has no designed graph: π binds consecutive agents (k, k + 1), the
    // sparsest graph that keeps the team connected, or the whole team's range graph.
    let contact = if pi.is_some() && pi_graph == PiGraph::Chain {
        (0..agents.saturating_sub(1)).map(|k| (k, k + 1)).collect()
    } else {
        vec![]
    };
    let job = Job {
        map,
        problem: Problem {
            tasks,
            moves,
            pi: pi.map(planner::Pi::Cells),
            contact,
            connected: pi_graph == PiGraph::Connected,
            r_safe_cells: 0.0,
            max_iterations: 200,
            weight_step: 1.0,
            threads: 1,
        },
        origin: [0.0, 0.0],
        step_s: 1.0,
    };
    let broken = planner::infeasible_pairs(&job.map, &job.problem);
    if broken.is_empty() {
        return Ok(job);
    }
    let mut message = format!(
        "{} pairs are farther apart than pi = {} cells at their start or goal, so no plan keeps them in contact:",
        broken.len(),
        pi.unwrap_or(0.0)
    );
    for (k, l, ds, dg) in broken.iter().take(20) {
        message += &format!("\n  agents {k} and {l}: {ds:.2} cells apart at the start, {dg:.2} at the goal");
    }
    if broken.len() > 20 {
        message += &format!("\n  ... and {} more", broken.len() - 20);
    }
    let kind = ErrorKind::conflict("pi", "the instance's starts and goals", message);
    Err(ConfigError::file(scen_path.display().to_string(), kind))
}

/// The job for a scenario's agents: open water around their starts and slots, the
/// scenario's planner settings, contact pairs from its designed graph.
pub fn scenario_job(sc: &Scenario) -> Result<Job, ConfigError> {
    let ps = sc.planner.as_ref().ok_or_else(|| {
        let kind = ErrorKind::Missing {
            key: "planner.kind".into(),
            expected: "a [planner] section".into(),
        };
        ConfigError::file(sc.name.clone(), kind)
    })?;
    Ok(crate::scenario::planning_job(sc, ps))
}

/// A plan and its `plan_summary.csv` columns.
pub struct Solved {
    /// One plan, made at t = 0, in the schema of a planning run's `plan.csv`.
    pub points: Vec<PlanPoint>,
    /// (column, value) in `plan_summary.csv`'s order.
    pub summary: Vec<(&'static str, String)>,
    /// Why the plan is not solved, one line per cause (empty when it is).
    pub failures: Vec<String>,
}

/// Plans `job` with `kind` and measures the plan.
pub fn solve(job: &Job, kind: PlannerKind) -> Solved {
    let t0 = Instant::now();
    let plan = planner::plan(&job.map, &job.problem, kind);
    let runtime = t0.elapsed().as_secs_f64();
    let v = planner::violations(&job.map, &job.problem, &plan.paths);
    let collisions: u32 = v.values().map(|x| x.collisions + x.too_close).sum();
    let comm: u32 = v.values().map(|x| x.comm).sum();
    let soc = planner::sum_of_costs(&job.map, &job.problem.moves, &plan.paths) * job.map.cell_m;
    let mut points = Vec::new();
    for (agent, path) in plan.paths.iter().enumerate() {
        for (step, &c) in path.iter().enumerate() {
            let (x, y) = job.map.xy(c);
            points.push(PlanPoint {
                round_t_s: 0.0,
                agent,
                step,
                t_s: step as f64 * job.step_s,
                x_m: job.origin[0] + x as f64 * job.map.cell_m,
                y_m: job.origin[1] + y as f64 * job.map.cell_m,
                depth_m: job.depth_m(c),
            });
        }
    }
    let solved = plan.solved && v.is_empty();
    let mut failures: Vec<String> = plan
        .unreached
        .iter()
        .map(|&k| {
            let t = &job.problem.tasks[k];
            let at = |c| {
                let (x, y) = job.map.xy(c);
                format!("({x}, {y})")
            };
            let why = if job.problem.moves.reachable(&job.map, t.start, t.goal) {
                "no path reaches it within the search horizon"
            } else {
                "it is walled in: no free path leads there from its start"
            };
            format!(
                "agent {k} does not reach its goal {} from {}: {why}",
                at(t.goal),
                at(t.start)
            )
        })
        .collect();
    if collisions + comm > 0 {
        failures.push(format!(
            "{collisions} collision or safety violations and {comm} communication violations (pair-steps) remain"
        ));
    } else if !plan.solved && plan.unreached.is_empty() {
        failures.push(format!("no plan found in {} iterations", plan.iterations));
    }
    let summary = vec![
        ("planner", kind.name().to_string()),
        ("agents", plan.paths.len().to_string()),
        ("sum_of_costs", crate::metrics::num(soc)),
        ("makespan", planner::makespan(&plan.paths).to_string()),
        ("iterations", plan.iterations.to_string()),
        ("collisions", collisions.to_string()),
        ("comm_violations", comm.to_string()),
        ("runtime_s", runtime.to_string()),
        ("solved", solved.to_string()),
    ];
    Solved {
        points,
        summary,
        failures,
    }
}

/// Plans `job` and writes `plan.csv` and `plan_summary.csv` into `out`; returns why the
/// plan is not solved (empty when it is).
pub fn run(job: &Job, kind: PlannerKind, out: &Path) -> std::io::Result<Vec<String>> {
    std::fs::create_dir_all(out)?;
    let solved = solve(job, kind);
    write_atomic(out.join("plan.csv"), plan_csv(&solved.points))?;
    let (names, values): (Vec<&str>, Vec<String>) = solved.summary.into_iter().unzip();
    let summary = format!("{}\n{}\n", names.join(","), values.join(","));
    write_atomic(out.join("plan_summary.csv"), &summary)?;
    print!("{summary}");
    println!("wrote {}", out.display());
    Ok(solved.failures)
}

/// Default output folder for a plan.
pub fn default_out(name: &str) -> PathBuf {
    PathBuf::from("results").join(name).join("plan")
}
