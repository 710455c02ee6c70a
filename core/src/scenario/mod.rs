//! Scenario files (ARCHITECTURE.md §8): TOML, with included topology and channel files, validated into
//! a unit-carrying [`Scenario`]. Nothing downstream validates again.
//!
//! Owns reading and checking configuration; it builds no world and runs nothing.

mod agents;
pub mod budget;
mod channel;
mod controller;
mod grid;
pub mod keys;
pub mod modem;
pub mod ocean;
mod planner;
mod source;
mod spec;
mod topology;
pub mod traffic;

use std::path::{Path, PathBuf};

use agents::{check_distinct, read_formation, read_nodes, read_vehicle};
use channel::read_channel;
use controller::read_controller;
use planner::{check_obstacles, check_pi_feasible, check_planner_depth, check_planning_grid, read_planner};
pub use planner::{goals, plan_layers, planning_job};
pub use source::{
    Config, ConfigError, ErrorKind, KeyRead, Location, MAX_INPUT_BYTES, Range, SourceFile, error_at,
    is_plain_name, read_bounded, read_text,
};
pub use spec::{
    AgentSpec, Beacon, ControlInput, Controller, DepthSpec, Estimator, FiniteTimeSpec, LeaderSpec,
    MetricsSpec, ObserverSpec, OnArrival, PiKind, PlannerSpec, Scenario,
};
use topology::read_topology;

const COORD: Range = Range::closed(-1e7, 1e7);
const MAX_AGENTS: usize = 100_000;

/// Loads and validates a scenario file with `--set key=value` overrides.
pub fn load(path: &Path, overrides: &[String]) -> Result<Scenario, ConfigError> {
    load_source(SourceFile::load(path)?, overrides)
}

/// A bundled scenario (`scenarios/<name>`) with `key=value` overrides, for unit tests.
#[cfg(test)]
pub(crate) fn bundled(name: &str, overrides: &[&str]) -> Scenario {
    let path = crate::repo().join("scenarios").join(name);
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    load(&path, &overrides).expect("a bundled scenario")
}

/// Like [`load`] for scenario text that is not on disk; includes resolve against `path`'s
/// folder.
pub fn load_text(path: &Path, text: &str, overrides: &[String]) -> Result<Scenario, ConfigError> {
    load_source(SourceFile::parse(path, text.to_string())?, overrides)
}

fn load_source(main: SourceFile, overrides: &[String]) -> Result<Scenario, ConfigError> {
    read_all(&mut Config::new(main, overrides)?)
}

/// The reads that loading the scenario `main` makes: every key it asks for, with its type,
/// default and allowed values (the key reference, docs/keys.md, is made of these).
pub fn key_reads(main: SourceFile, overrides: &[String]) -> Result<Vec<KeyRead>, ConfigError> {
    let mut cfg = Config::new(main, overrides)?;
    cfg.record_reads();
    read_all(&mut cfg)?;
    Ok(cfg.reads().to_vec())
}

fn read_all(cfg: &mut Config) -> Result<Scenario, ConfigError> {
    for section in ["topology", "channel"] {
        let key = format!("{section}.file");
        if cfg.has(&key) {
            let rel = cfg.string(&key, None)?;
            let first = cfg.relative_path(&rel);
            include_chain(cfg, section, first)?;
        }
    }
    modem::include(cfg)?;
    let scenario = read(cfg)?;
    let max_events = cfg.f64(
        "limits.max_events",
        Some(budget::DEFAULT_MAX_EVENTS),
        Range::positive(1e18),
    )?;
    let max_memory_gb = cfg.f64(
        "limits.max_memory_gb",
        Some(budget::DEFAULT_MAX_MEMORY_GB),
        Range::positive(1e6),
    )?;
    cfg.finish()?;
    if scenario.duration.as_secs_f64() < scenario.physics_dt.as_secs_f64() {
        let reason = format!(
            "`duration_s` = {} is shorter than one physics step (`physics.dt_s` = {}, {}): a run lasts whole steps",
            scenario.duration.as_secs_f64(),
            scenario.physics_dt.as_secs_f64(),
            cfg.place("physics.dt_s")
        );
        return Err(cfg.error(
            "duration_s",
            ErrorKind::conflict("duration_s", "physics.dt_s", reason),
        ));
    }
    check_budget(cfg, &scenario, max_events, max_memory_gb)?;
    if let Some(ps) = &scenario.planner {
        check_planner_depth(cfg, &scenario, ps)?;
    }
    // The planning job is built once for both checks, and only when one has work to do.
    if let Some(ps) = scenario
        .planner
        .as_ref()
        .filter(|p| !p.obstacles.is_empty() || p.has_pi())
    {
        let job = planning_job(&scenario, ps);
        check_obstacles(cfg, &scenario, ps, &job)?;
        check_pi_feasible(cfg, &scenario, ps, &job)?;
    }
    Ok(scenario)
}

/// Includes `path` for `section` and, in turn, the file its own `file` key names (relative
/// to it), to any depth: each later file is a lower-priority source than the one that names
/// it. A file met twice is a cycle, refused at the `file` key that closes it, naming the chain.
fn include_chain(cfg: &mut Config, section: &str, mut path: PathBuf) -> Result<(), ConfigError> {
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let mut chain = vec![canonical(cfg.main_path())];
    let mut named_at: Option<(SourceFile, usize)> = None;
    loop {
        let here = canonical(&path);
        if let Some(i) = chain.iter().position(|c| *c == here) {
            let names: Vec<String> = chain[i..]
                .iter()
                .chain(std::iter::once(&here))
                .map(|p| p.display().to_string())
                .collect();
            let cycle = ErrorKind::IncludeCycle { chain: names };
            return Err(match named_at {
                Some((file, at)) => file.error(at, cycle),
                None => cfg.error(&format!("{section}.file"), cycle),
            });
        }
        chain.push(here);
        let file = SourceFile::load(&path)?;
        let next = file.top_string("file")?;
        match next {
            Some((rel, at)) => {
                let folder = path.parent().unwrap_or(Path::new(".")).to_path_buf();
                path = folder.join(rel);
                if let Some((prev, _)) = named_at.replace((file, at)) {
                    cfg.include(section, prev);
                }
            }
            None => {
                if let Some((prev, _)) = named_at.take() {
                    cfg.include(section, prev);
                }
                cfg.include(section, file);
                return Ok(());
            }
        }
    }
}

/// A run whose estimated events or memory ([`budget::estimate`]) exceed the budget is refused
/// before it starts, with the estimate and the key that raises the budget.
fn check_budget(cfg: &Config, sc: &Scenario, max_events: f64, max_memory_gb: f64) -> Result<(), ConfigError> {
    let e = budget::estimate(sc);
    let what = format!(
        "{} agents beaconing every {} s for {} s, each beacon heard by about {:.0}",
        sc.agents.len(),
        sc.beacon.period.as_secs_f64(),
        sc.duration.as_secs_f64(),
        e.neighbours
    );
    // Rays: the ocean's table is traced before the run starts.
    if let (Some(o), crate::acoustic::Loss::Snr(snr)) = (&sc.ocean, &sc.channel.loss) {
        use crate::acoustic::ocean::table;
        let bound = table::range_bound(snr, sc.channel.range_m);
        let steps = table::build_steps(o, bound);
        if steps > max_events {
            let key = "limits.max_events";
            let needs = format!(
                "tracing the ocean's table would take about {steps:.2e} ray steps (out to {bound:.0} m through {} m of water in {} layers)",
                o.depth_m,
                o.profile.z.len() - 1
            );
            let budget = format!("{max_events:.2e}");
            return Err(cfg.error(
                key,
                ErrorKind::OverBudget {
                    key: key.into(),
                    needs,
                    budget,
                },
            ));
        }
    }
    if e.events > max_events {
        let key = "limits.max_events";
        return Err(cfg.error(
            key,
            ErrorKind::OverBudget {
                key: key.into(),
                needs: format!("the run would take about {:.2e} events ({what})", e.events),
                budget: format!("{max_events:.2e}"),
            },
        ));
    }
    let gb = e.memory_bytes / 1e9;
    if gb > max_memory_gb {
        let key = "limits.max_memory_gb";
        return Err(cfg.error(
            key,
            ErrorKind::OverBudget {
                key: key.into(),
                needs: format!("the run would need about {gb:.1} GB of memory ({what})"),
                budget: max_memory_gb.to_string(),
            },
        ));
    }
    Ok(())
}

fn read(cfg: &mut Config) -> Result<Scenario, ConfigError> {
    let name = cfg.folder_name("name")?;
    let seed = cfg.u64("seed", Some(1), i64::MAX as u64)?;
    let duration = cfg.time("duration_s", None, Range::positive(1e7))?;
    let physics_dt = cfg.time("physics.dt_s", Some(0.05), Range::duration(1.0))?;
    let sample_period = cfg.time("output.sample_period_s", Some(1.0), Range::duration(1e6))?;
    let timeseries_agents = cfg.u64(
        "output.timeseries_agents",
        Some(MAX_AGENTS as u64),
        MAX_AGENTS as u64,
    )? as usize;
    let links_output = cfg.bool("output.links", true)?;
    let transmissions_output = cfg.bool("output.transmissions", false)?;
    let receptions_output = cfg.bool("output.receptions", false)?;
    let lambda2_max_agents = cfg.u64("output.lambda2_max_agents", Some(500), MAX_AGENTS as u64)? as usize;
    let (vehicle, depth) = read_vehicle(cfg)?;
    let network_only = cfg.has("nodes.count") || cfg.has("nodes.positions");
    let (agents, leader) = if network_only {
        if depth.is_some() {
            let reason =
                "nodes hold their positions and depths: `vehicle.heave` is for vehicles in a formation";
            return Err(cfg.error(
                "vehicle.heave",
                ErrorKind::conflict("vehicle.heave", "nodes", reason),
            ));
        }
        read_nodes(cfg, seed)?
    } else {
        read_formation(cfg, seed, depth.is_some())?
    };
    if let Some(d) = &depth {
        let end = duration.as_secs_f64();
        agents::check_depth_limits(cfg, &agents, &d.heave, &leader.reference, end)?;
    }
    let (topology_name, design, policy) = read_topology(cfg, agents.len())?;
    let (channel_name, channel, ocean) = read_channel(cfg, agents.len())?;
    if let Some(o) = &ocean
        && let Some(a) = agents.iter().find(|a| {
            let floor = o.floor_at(a.start[0], a.start[1]);
            !(a.depth_m > 0.0 && a.depth_m < floor)
        })
    {
        let floor = o.floor_at(a.start[0], a.start[1]);
        let under = if o.is_flat() {
            String::new()
        } else {
            format!(" (the seabed under its start ({}, {}))", a.start[0], a.start[1])
        };
        let reason = format!(
            "{} is at depth {} m: with `propagation = \"rays\"` every agent must be inside the water, 0 < depth < {floor} m{under} (set the agents' `depth_m`)",
            a.name, a.depth_m
        );
        let key = if o.is_flat() {
            "channel.ocean.depth_m"
        } else {
            "channel.ocean.bathymetry"
        };
        return Err(cfg.error(key, ErrorKind::conflict(key, &a.name, reason)));
    }
    if leader.altitude_m.is_some() && ocean.as_ref().is_none_or(|o| o.is_flat()) {
        let reason = "`leader.altitude_m` follows the sea floor: it needs a channel with `propagation = \"rays\"` over a bathymetry (`channel.ocean.bathymetry`); over a flat floor give the depth instead";
        return Err(cfg.error(
            "leader.altitude_m",
            ErrorKind::conflict("leader.altitude_m", "channel.ocean.bathymetry", reason),
        ));
    }
    if let (Some(o), Some(d)) = (&ocean, &depth)
        && d.heave.max_depth_m >= o.depth_m
    {
        let reason = format!(
            "`vehicle.max_depth_m` = {} reaches the sea floor of the channel's ocean ({} m at its deepest): vehicles that move in depth must stay in the water (set `vehicle.max_depth_m` shallower)",
            d.heave.max_depth_m, o.depth_m
        );
        return Err(cfg.error(
            "vehicle.max_depth_m",
            ErrorKind::conflict("vehicle.max_depth_m", "channel.ocean.depth_m", reason),
        ));
    }
    let mut beacon = Beacon {
        period: cfg.time("beacon.period_s", Some(1.0), Range::duration(3600.0))?,
        jitter: cfg.time("beacon.jitter_s", Some(0.0), Range::closed(0.0, 3600.0))?,
        bits: cfg.count("beacon.bits", Some(256), 1, 1 << 20)? as u32,
    };
    let (traffic, frame_bits) = traffic::read(cfg, agents.len(), duration.as_secs_f64())?;
    if let Some(frame) = frame_bits {
        // A schedule's bits are on the air (transmissions.csv's): the payload is what the
        // MAC header leaves, and an explicit `beacon.bits` must agree with it.
        let header = channel.mac_header_bits;
        let payload = frame.checked_sub(header).filter(|&p| p > 0).ok_or_else(|| {
            let reason = format!("the schedule's packets have {frame} bits on the air, no more than the MAC's {header}-bit header (`channel.mac_header_bits`)");
            cfg.error("traffic.file", ErrorKind::conflict("traffic.file", "channel.mac_header_bits", reason))
        })?;
        if cfg.is_set("beacon.bits") && beacon.bits != payload {
            let reason = format!(
                "`beacon.bits` = {} but the schedule `traffic.file` ({}) sends {frame} bits on the air, a {payload}-bit payload after the {header}-bit MAC header",
                beacon.bits,
                cfg.place("traffic.file")
            );
            return Err(cfg.error(
                "beacon.bits",
                ErrorKind::conflict("beacon.bits", "traffic.file", reason),
            ));
        }
        beacon.bits = payload;
    }
    // The shortest interval, period − jitter, must stay a period too.
    if beacon.jitter.as_secs_f64() > beacon.period.as_secs_f64() - source::RESOLUTION_S {
        let reason = format!(
            "`beacon.jitter_s` = {} must be below `beacon.period_s` = {} (set at {}) by at least {} s",
            beacon.jitter.as_secs_f64(),
            beacon.period.as_secs_f64(),
            cfg.place("beacon.period_s"),
            source::RESOLUTION_S
        );
        return Err(cfg.error(
            "beacon.jitter_s",
            ErrorKind::conflict("beacon.jitter_s", "beacon.period_s", reason),
        ));
    }
    let estimator = Estimator {
        gain: cfg.f64("estimator.gain", Some(0.2), Range::closed(0.0, 100.0))?,
        noise_m: cfg.f64("estimator.noise_m", Some(0.0), Range::closed(0.0, 1e4))?,
        initial_error_m: cfg.f64("estimator.initial_error_m", Some(0.0), Range::closed(0.0, 1e4))?,
        time_align: cfg.bool("estimator.time_align", true)?,
    };
    let controller = read_controller(cfg)?;
    let planner = read_planner(cfg, &controller, &leader.reference)?;
    if let Some(ps) = &planner {
        check_planning_grid(cfg, ps, &agents, &leader.reference)?;
    }
    let metrics = MetricsSpec {
        settle_threshold_m: cfg.f64("metrics.settle_threshold_m", Some(0.1), Range::positive(1e6))?,
        collision_distance_m: cfg.f64("metrics.collision_distance_m", Some(0.3), Range::closed(0.0, 1e3))?,
        cost_q: cfg.point("metrics.cost_q", Some([1.0, 1.0]), Range::closed(0.0, 1e9))?,
        cost_f: cfg.point("metrics.cost_f", Some([1.0, 1.0]), Range::closed(0.0, 1e9))?,
    };
    let finite_time = if cfg.bool("consensus.finite_time", false)? {
        Some(FiniteTimeSpec {
            start: cfg.time("consensus.start_s", Some(1.0), Range::closed(0.0, 1e7))?,
            round: cfg.time(
                "consensus.round_s",
                Some(2.0 * beacon.period.as_secs_f64()),
                Range::duration(1e6),
            )?,
        })
    } else {
        None
    };
    let observer = if cfg.bool("observer.enabled", false)? {
        let gamma = cfg.f64("observer.gamma", Some(1.5), Range::closed(1.000001, 10.0))?;
        let beta = cfg.point("observer.beta", Some([1.0, 1.0]), Range::closed(1e-9, 1e6))?;
        let u0 = cfg.f64(
            "observer.leader_accel_bound_mps2",
            Some(0.1),
            Range::closed(0.0, 1e4),
        )?;
        // Theorem 3's gains exist only for an invertible H = L + B: found here, so that a run
        // never drops the observer (or its use for control) without a word.
        let h = design.pinned_laplacian();
        let Some(gains) = crate::control::observer::fixed_time_gains(&h, 1.0, u0, beta, gamma) else {
            let reason = "the fixed-time observer needs H = L + B invertible with a positive definite \
                 P-weighted form (Theorem 3): every follower must be connected to a pinned one \
                 in the designed graph (`topology.pinned`, `topology.edges`)";
            return Err(cfg.error(
                "observer.enabled",
                ErrorKind::conflict("observer.enabled", "topology", reason),
            ));
        };
        Some(ObserverSpec {
            beta,
            gamma,
            leader_accel_bound_mps2: u0,
            tolerance_m: cfg.f64("observer.tolerance_m", Some(1e-3), Range::positive(1e6))?,
            use_for_control: cfg.bool("observer.use_for_control", false)?,
            initial_error_m: match cfg.choice("observer.start", Some(ObserverStart::Own))? {
                ObserverStart::Own => None,
                ObserverStart::Offset => {
                    Some(cfg.f64("observer.initial_error_m", Some(1.0), Range::closed(0.0, 1e7))?)
                }
            },
            gains,
        })
    } else {
        None
    };
    check_distinct(
        cfg,
        &agents,
        |a| [a.start[0], a.start[1], a.depth_m],
        "start",
        "start at the same point",
    )?;
    if planner.is_some() {
        // Goals are the leader's end plus each slot (the leader's is 0): two agents with one
        // goal make a plan no penalty can resolve.
        check_distinct(
            cfg,
            &agents,
            |a| [a.offset[0], a.offset[1], 0.0],
            "slot",
            "have the same slot",
        )?;
    }
    Ok(Scenario {
        name,
        seed,
        duration,
        timeseries_agents,
        links_output,
        transmissions_output,
        receptions_output,
        lambda2_max_agents,
        network_only,
        physics_dt,
        sample_period,
        vehicle,
        agents,
        leader,
        topology_name,
        design,
        policy,
        channel_name,
        channel,
        ocean,
        beacon,
        traffic,
        estimator,
        controller,
        metrics,
        planner,
        finite_time,
        observer,
        depth,
    })
}

/// `observer.start`: the observer starts from the follower's own position, or a given
/// distance from the leader.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum ObserverStart {
    Own,
    Offset,
}
