//! `shoal plan` and `shoal scen`: a plan on a MovingAI map or for a scenario's agents, and
//! π-keeping MovingAI instances.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{Exit, bad_input, refuse_non_folder};
use crate::plan;
use crate::scenario;

pub(super) fn scen_cmd(map_path: &Path, agents: usize, pi: f64, seed: u64, out: Option<&Path>) -> ExitCode {
    let map =
        match scenario::read_text(map_path).and_then(|t| crate::planner::GridMap::parse_map(map_path, &t)) {
            Ok(m) => m,
            Err(e) => return bad_input(e),
        };
    let tasks = match crate::planner::instances::generate(&map, agents, pi, seed) {
        Ok(t) => t,
        Err(m) => {
            eprintln!("error: {}: {m}", map_path.display());
            return Exit::BadInput.into();
        }
    };
    let name = map_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let scen = crate::planner::instances::scen_text(&name, &map, &tasks);
    match out {
        None => {
            print!("{scen}");
            Exit::Ok.into()
        }
        Some(path) => match crate::output::write_atomic(path.to_path_buf(), &scen) {
            Ok(()) => Exit::Ok.into(),
            Err(e) => {
                eprintln!("error: writing {}: {e}", path.display());
                Exit::RunFailed.into()
            }
        },
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn plan_cmd(
    scenario: Option<PathBuf>,
    map: Option<PathBuf>,
    scen: Option<PathBuf>,
    agents: Option<usize>,
    planner: Option<String>,
    connectivity: Option<String>,
    (pi, pi_graph): (Option<f64>, Option<String>),
    threads: Option<usize>,
    out: Option<PathBuf>,
    set: Vec<String>,
) -> ExitCode {
    use crate::planner::{PiGraph, PlannerKind};
    let usage = |m: String| {
        eprintln!("error: {m}");
        Exit::BadInput.into()
    };
    // A scenario's planner settings come from its keys; the MovingAI options do not apply.
    if scenario.is_some() {
        let given = [
            (connectivity.is_some(), "--connectivity", "planner.connectivity=4"),
            (pi.is_some(), "--pi", "planner.pi_m=METRES"),
            (pi_graph.is_some(), "--pi-graph", "planner.pi_graph='\"chain\"'"),
        ];
        if let Some((_, option, key)) = given.iter().find(|g| g.0) {
            return usage(format!(
                "{option} applies to --map plans; with a scenario, set its key instead: --set {key}"
            ));
        }
    }
    let connectivity: u8 = connectivity
        .as_deref()
        .map_or(4, |c| if c == "8" { 8 } else { 4 });
    let parse_kind = |s: &str| {
        s.parse::<PlannerKind>()
            .map_err(|_| format!("--planner {s}: allowed {}", PlannerKind::NAMES.join(", ")))
    };
    let (job, kind, name) = match (scenario, map, scen, agents) {
        (Some(path), ..) => {
            let sc = match scenario::load(&path, &set) {
                Ok(sc) => sc,
                Err(e) => return bad_input(e),
            };
            let job = match plan::scenario_job(&sc) {
                Ok(j) => j,
                Err(e) => return bad_input(e),
            };
            let kind = match planner.as_deref().map(parse_kind).transpose() {
                Ok(k) => k
                    .or(sc.planner.as_ref().map(|p| p.kind))
                    .unwrap_or(PlannerKind::Dpc),
                Err(m) => return usage(m),
            };
            (job, kind, sc.name.clone())
        }
        (None, Some(map), Some(scen), Some(k)) => {
            let graph = pi_graph
                .as_deref()
                .and_then(|g| g.parse().ok()) // clap allows chain and connected only
                .unwrap_or(PiGraph::Chain);
            let job = match plan::mapf_job(&map, &scen, k, connectivity, pi, graph) {
                Ok(j) => j,
                Err(e) => return bad_input(e),
            };
            let kind = match parse_kind(planner.as_deref().unwrap_or("dpc")) {
                Ok(k) => k,
                Err(m) => return usage(m),
            };
            let stem = map
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            (job, kind, format!("{stem}-{k}"))
        }
        _ => return usage("give a SCENARIO, or --map, --scen and --agents".into()),
    };
    let mut job = job;
    job.problem.threads = threads.unwrap_or(1);
    let out = out.unwrap_or_else(|| plan::default_out(&name).join(kind.name()));
    if let Some(code) = refuse_non_folder(&out) {
        return code;
    }
    match plan::run(&job, kind, &out) {
        Ok(failures) if failures.is_empty() => Exit::Ok.into(),
        Ok(failures) => {
            for f in failures {
                eprintln!("error: not solved: {f}");
            }
            Exit::RunFailed.into()
        }
        Err(e) => {
            eprintln!("error: writing {}: {e}", out.display());
            Exit::RunFailed.into()
        }
    }
}
