//! The `[planner]` table: DPC inside a run, its grid and constraints, and the checks made
//! before launch (obstacles, π at the starts and goals, the grid's size); and the planning
//! job a run's agents make of it.

pub use source::{Config, ConfigError, ErrorKind, Range};

use std::sync::Arc;

use super::{AgentSpec, Controller, OnArrival, PiKind, PlannerSpec, Scenario, source};
use crate::acoustic::mean_snr::{MeanSnr, NoSnr};
use crate::control::Reference;
use crate::planner::{Connectivity, GridMap, Job, Moves, Pi, PiGraph, PlannerKind, Problem, Reach};

/// No agent may start or end in an obstacle: refused at `planner.obstacles`, naming it.
pub(super) fn check_obstacles(
    cfg: &Config,
    sc: &Scenario,
    ps: &PlannerSpec,
    job: &Job,
) -> Result<(), ConfigError> {
    for (k, t) in job.problem.tasks.iter().enumerate() {
        for (what, c) in [("starts", t.start), ("ends", t.goal)] {
            if !job.map.is_free(c) {
                let (x, y) = job.map.xy(c);
                let reason = format!(
                    "{} {what} inside an obstacle (its cell is centred on ({:.1}, {:.1}) m)",
                    sc.agents[k].name,
                    job.origin[0] + x as f64 * ps.cell_m,
                    job.origin[1] + y as f64 * ps.cell_m
                );
                let kind = ErrorKind::conflict("planner.obstacles", &sc.agents[k].name, reason);
                return Err(cfg.error("planner.obstacles", kind));
            }
        }
    }
    Ok(())
}

/// With a communication constraint, the pairs it binds must be within π at their starts and
/// at their goals, or no plan can keep them: refused at `planner.pi_m`, naming the pairs.
pub(super) fn check_pi_feasible(
    cfg: &Config,
    sc: &Scenario,
    ps: &PlannerSpec,
    job: &Job,
) -> Result<(), ConfigError> {
    if !ps.has_pi() {
        return Ok(());
    }
    let broken = crate::planner::infeasible_pairs(&job.map, &job.problem);
    if broken.is_empty() {
        return Ok(());
    }
    let pairs: Vec<String> = broken
        .iter()
        .take(10)
        .map(|&(k, l, ds, dg)| {
            format!(
                "{} and {} ({:.1} m at the start, {:.1} m at the goal)",
                sc.agents[k].name,
                sc.agents[l].name,
                ds * ps.cell_m,
                dg * ps.cell_m
            )
        })
        .collect();
    let (key, pi) = match ps.pi {
        PiKind::Distance => (
            "planner.pi_m",
            format!("`planner.pi_m` = {}", ps.pi_m.unwrap_or(0.0)),
        ),
        PiKind::Channel => (
            "planner.pi_snr_db",
            format!("the channel's reach at `planner.pi_snr_db` = {} dB", ps.pi_snr_db),
        ),
    };
    let margin = match ps.pi {
        PiKind::Distance if ps.pi_margin_m > 0.0 => {
            format!(" less `planner.pi_margin_m` = {}", ps.pi_margin_m)
        }
        PiKind::Channel if ps.pi_margin_db > 0.0 => {
            format!(" plus `planner.pi_margin_db` = {}", ps.pi_margin_db)
        }
        _ => String::new(),
    };
    let reason = format!(
        "{pi}{margin} cannot be kept by {} pairs of the {:?} graph: {}",
        broken.len(),
        ps.pi_graph,
        pairs.join("; ")
    );
    Err(cfg.error(
        key,
        ErrorKind::conflict(key, "the agents' starts and goals", reason),
    ))
}

pub(super) fn read_planner(
    cfg: &mut Config,
    ctl: &Controller,
    reference: &Reference,
) -> Result<Option<PlannerSpec>, ConfigError> {
    if !cfg.has("planner.kind") {
        return Ok(None);
    }
    if !matches!(reference, Reference::Path { .. }) {
        let reason = "planning needs a `line` or `waypoints` leader reference: its end is the leader's goal";
        return Err(cfg.error(
            "planner.kind",
            ErrorKind::conflict("planner.kind", "leader.reference", reason),
        ));
    }
    let kind = cfg.choice::<PlannerKind>("planner.kind", None)?;
    let conn = cfg.u64("planner.connectivity", Some(8), 8)?;
    if conn != 4 && conn != 8 {
        let kind = ErrorKind::out_of_range("planner.connectivity", conn.to_string(), "4, 8");
        return Err(cfg.error("planner.connectivity", kind));
    }
    let pi = cfg.choice("planner.pi", Some(PiKind::Distance))?;
    if pi == PiKind::Channel && cfg.has("planner.pi_m") {
        let reason =
            "`planner.pi = \"channel\"` takes π from the channel: give `planner.pi_snr_db`, not a distance";
        return Err(cfg.error(
            "planner.pi_m",
            ErrorKind::conflict("planner.pi_m", "planner.pi", reason),
        ));
    }
    let pi_m = if cfg.has("planner.pi_m") {
        Some(cfg.f64("planner.pi_m", None, Range::positive(1e6))?)
    } else {
        None
    };
    let channel = pi == PiKind::Channel;
    let pi_margin_m = cfg.f64(
        "planner.pi_margin_m",
        Some(0.0),
        Range::closed(0.0, pi_m.map_or(0.0, |pi| pi * (1.0 - 1e-9))),
    )?;
    let round_period = cfg.time("planner.round_period_s", Some(5.0), Range::duration(1e6))?;
    Ok(Some(PlannerSpec {
        kind,
        cell_m: cfg.f64("planner.cell_m", Some(1.0), Range::positive(1e4))?,
        connectivity: if conn == 4 {
            Connectivity::Four
        } else {
            Connectivity::Eight
        },
        wait_cost: cfg.f64("planner.wait_cost", Some(0.5), Range::closed(0.0, 100.0))?,
        pi_margin_m,
        pi_m,
        pi,
        pi_snr_db: match channel {
            true => cfg.f64("planner.pi_snr_db", Some(10.0), Range::closed(-50.0, 100.0))?,
            false => 10.0,
        },
        pi_margin_db: match channel {
            true => cfg.f64("planner.pi_margin_db", Some(0.0), Range::closed(0.0, 60.0))?,
            false => 0.0,
        },
        depth_layers_m: cfg.increasing("planner.depth_layers_m", Range::closed(0.0, 12_000.0))?,
        pi_graph: cfg.choice("planner.pi_graph", Some(PiGraph::Designed))?,
        r_safe_m: cfg.f64(
            "planner.r_safe_m",
            Some(ctl.avoidance.safe_m),
            Range::closed(0.0, 1e4),
        )?,
        max_iterations: cfg.u64("planner.max_iterations", Some(200), 100_000)? as usize,
        weight_step: cfg.f64("planner.weight_step", Some(1.0), Range::positive(1e6))?,
        speed_mps: cfg.f64("planner.speed_mps", Some(0.3), Range::positive(100.0))?,
        round_period,
        plan_wait: cfg.time(
            "planner.plan_wait_s",
            Some(round_period.as_secs_f64() / 2.0),
            Range::closed(0.0, round_period.as_secs_f64() * (1.0 - 1e-9)),
        )?,
        horizon: cfg.time("planner.horizon_s", Some(120.0), Range::positive(1e7))?,
        margin_m: cfg.f64("planner.margin_m", Some(10.0), Range::closed(0.0, 1e6))?,
        obstacles: cfg.boxes("planner.obstacles", Range::closed(-1e6, 1e6))?,
        plan_timeout: cfg.time("planner.plan_timeout_s", Some(10.0), Range::duration(1e7))?,
        on_arrival: cfg.choice("planner.on_arrival", Some(OnArrival::Hold))?,
    }))
}

/// The agents' goals: the leader's reference long after its end (where a path reference
/// holds), plus each agent's slot.
pub fn goals(agents: &[AgentSpec], reference: &Reference) -> Vec<[f64; 2]> {
    let end = reference.at(1e12).pos;
    agents
        .iter()
        .map(|a| [end.x + a.offset[0], end.y + a.offset[1]])
        .collect()
}

/// The planning job for a scenario's agents: open water around starts and goals
/// ([`crate::planner::open_water`]), in depth layers where the plans use them
/// ([`plan_layers`]), its constraints from the `[planner]` table and the designed graph.
/// With π by the channel, the reach between every two layers at every distance of the grid
/// ([`channel_reach`]).
pub fn planning_job(sc: &Scenario, ps: &PlannerSpec) -> Job {
    let starts: Vec<[f64; 2]> = sc.agents.iter().map(|a| a.start).collect();
    let goals = goals(&sc.agents, &sc.leader.reference);
    // The size was checked at load (scenario::MAX_PLAN_CELLS).
    let (mut map, origin, mut tasks) =
        crate::planner::open_water(&starts, &goals, ps.margin_m, ps.cell_m, &ps.obstacles);
    let (layers, climb) = plan_layers(sc, ps);
    if !layers.is_empty() {
        map = map.with_layers(&layers, climb);
        let plane = map.plane();
        for (k, t) in tasks.iter_mut().enumerate() {
            let first = map.nearest_layer(sc.agents[k].depth_m);
            let last = if climb {
                map.nearest_layer(sc.desired_depth(k, 1e12))
            } else {
                first
            };
            t.start += first * plane;
            t.goal += last * plane;
        }
    }
    let d = &sc.design;
    let contact: Vec<(usize, usize)> = match ps.pi_graph {
        PiGraph::Designed => {
            let mut c = d.edge_list();
            c.extend(d.pinned.iter().map(|&k| (0, k)));
            c.sort_unstable();
            c
        }
        PiGraph::Chain => (1..sc.agents.len()).map(|k| (k - 1, k)).collect(),
        PiGraph::Connected => Vec::new(),
    };
    let pi = match ps.pi {
        PiKind::Distance => ps.pi_m.map(|pi| Pi::Cells((pi - ps.pi_margin_m) / ps.cell_m)),
        PiKind::Channel => Some(Pi::Channel(Arc::new(channel_reach(sc, ps, &map, &layers)))),
    };
    Job {
        problem: Problem {
            tasks,
            moves: Moves {
                connectivity: ps.connectivity,
                unit_cost: false,
                wait_cost: ps.wait_cost,
            },
            pi,
            contact,
            connected: ps.pi_graph == PiGraph::Connected,
            r_safe_cells: ps.r_safe_m / ps.cell_m,
            max_iterations: ps.max_iterations,
            weight_step: ps.weight_step,
            threads: 1,
        },
        map,
        origin,
        step_s: ps.step_s(),
    }
}

/// The depths the plans are made in, and whether vehicles may climb between them:
/// `planner.depth_layers_m`; or, with π by the channel and vehicles at fixed depths, each
/// vehicle's own depth (it keeps its layer); or none (the plane).
pub fn plan_layers(sc: &Scenario, ps: &PlannerSpec) -> (Vec<f64>, bool) {
    if !ps.depth_layers_m.is_empty() {
        return (ps.depth_layers_m.clone(), true);
    }
    if ps.pi != PiKind::Channel {
        return (Vec::new(), false);
    }
    let mut depths: Vec<f64> = sc.agents.iter().map(|a| a.depth_m).collect();
    depths.sort_by(f64::total_cmp);
    depths.dedup();
    (depths, false)
}

/// The channel's reach on the plan's grid: the mean SNR margin (SNR less `planner.pi_snr_db`
/// and `planner.pi_margin_db`) between every two layers at every whole squared distance
/// between cell centres, out to the channel's reach. The channel was checked at load.
fn channel_reach(sc: &Scenario, ps: &PlannerSpec, map: &GridMap, layers: &[f64]) -> Reach {
    let deepest = layers.iter().copied().fold(0.0, f64::max);
    let snr = MeanSnr::new(&sc.channel, sc.ocean.as_ref(), deepest).expect("planner.pi checked at load");
    let across = ((map.width - 1).pow(2) + (map.height - 1).pow(2)) as f64;
    let reach = (snr.reach_m() / map.cell_m).powi(2).ceil();
    let d2_max = across.min(reach) as usize;
    let need = ps.pi_snr_db + ps.pi_margin_db;
    Reach::new(layers.len(), d2_max, |la, lb, d2| {
        snr.snr_db((d2 as f64).sqrt() * map.cell_m, layers[la], layers[lb]) - need
    })
}

/// Planning in depth and on the channel's reach, checked before the job is built: π by the
/// channel needs an SNR channel over a flat seabed (refused at `planner.pi`, saying why) and
/// a designed or chain graph; depth layers need vehicles that move in depth and lie within
/// their depth limits and the water (refused at `planner.depth_layers_m`); vehicles that
/// move in depth with π by the channel plan in layers.
pub(super) fn check_planner_depth(cfg: &Config, sc: &Scenario, ps: &PlannerSpec) -> Result<(), ConfigError> {
    let conflict =
        |key: &str, other: &str, reason: String| Err(cfg.error(key, ErrorKind::conflict(key, other, reason)));
    let layers = &ps.depth_layers_m;
    if ps.pi == PiKind::Channel {
        match MeanSnr::new(
            &sc.channel,
            sc.ocean.as_ref(),
            layers.last().copied().unwrap_or(0.0),
        ) {
            Err(NoSnr::Erasure) => {
                let reason =
                    "π by the channel reads the link's mean SNR: it needs `channel.loss = \"snr\"`".into();
                return conflict("planner.pi", "channel.loss", reason);
            }
            Err(NoSnr::RangeDependent) => {
                let reason = "π by the channel is planned on one table of the water's reach: not yet over a seabed or water that changes in the plane (bathymetry, ocean.profiles)".into();
                return conflict("planner.pi", "ocean", reason);
            }
            Ok(_) => {}
        }
        if ps.pi_graph == PiGraph::Connected {
            let reason = "π by the channel binds the pairs of a `designed` or `chain` graph".into();
            return conflict("planner.pi_graph", "planner.pi", reason);
        }
        if sc.depth.is_some() && layers.is_empty() {
            let reason = "vehicles that move in depth (`vehicle.heave`) plan on the channel's reach in depth: give `planner.depth_layers_m`".into();
            return conflict("planner.pi", "vehicle.heave", reason);
        }
    }
    if layers.is_empty() {
        return Ok(());
    }
    let Some(depth) = &sc.depth else {
        let reason =
            "plans in depth are followed by vehicles that move in depth: set `vehicle.heave = true`".into();
        return conflict("planner.depth_layers_m", "vehicle.heave", reason);
    };
    let (lo, hi) = (depth.heave.min_depth_m, depth.heave.max_depth_m);
    let water = sc.ocean.as_ref().map_or(f64::INFINITY, |o| o.depth_m);
    if let Some(z) = layers.iter().find(|&&z| z < lo || z > hi || z >= water) {
        let allowed = format!(
            "within `vehicle.min_depth_m` .. `vehicle.max_depth_m` = {lo} .. {hi} m and above the seabed at {water} m"
        );
        return Err(cfg.error(
            "planner.depth_layers_m",
            ErrorKind::out_of_range("planner.depth_layers_m", crate::error::number_text(*z), allowed),
        ));
    }
    Ok(())
}

/// The planner's grid (`planner::grid_around` every start and goal, as the run builds it)
/// is refused beyond [`MAX_PLAN_CELLS`], which a tiny `planner.cell_m` or a huge margin
/// asks for.
pub(super) fn check_planning_grid(
    cfg: &Config,
    ps: &PlannerSpec,
    agents: &[AgentSpec],
    reference: &Reference,
) -> Result<(), ConfigError> {
    let pts: Vec<[f64; 2]> = agents
        .iter()
        .map(|a| a.start)
        .chain(goals(agents, reference))
        .collect();
    let (_, [w, h]) = crate::planner::grid_around(&pts, ps.margin_m, ps.cell_m);
    let cells = w * h;
    if cells.is_nan() || cells > MAX_PLAN_CELLS as f64 {
        let value = format!(
            "{} with `planner.margin_m` = {}, a {w:.0} × {h:.0} grid",
            ps.cell_m, ps.margin_m
        );
        let allowed = format!("at most {MAX_PLAN_CELLS} cells");
        return Err(cfg.error(
            "planner.cell_m",
            ErrorKind::out_of_range("planner.cell_m", value, allowed),
        ));
    }
    Ok(())
}

/// The largest planning grid a scenario may ask for (cells).
pub const MAX_PLAN_CELLS: u64 = crate::planner::grid::MAX_CELLS as u64;
