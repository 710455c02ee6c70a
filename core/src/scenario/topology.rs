//! The `[topology]` table: the designed graph and the switching policy with its parameters.

pub use source::{Config, ConfigError, ErrorKind, Range};

use super::{MAX_AGENTS, source};
use crate::topology::policy::{self, Policy};
use crate::topology::{Design, Generator};

/// `topology.generator`: the edges listed in the file, or a family of graphs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, strum::EnumString, strum::IntoStaticStr, strum::VariantNames)]
#[strum(serialize_all = "kebab-case")]
enum Edges {
    Explicit,
    Ring,
    Star,
    Line,
    Complete,
}

impl Edges {
    fn generator(self) -> Option<Generator> {
        match self {
            Edges::Explicit => None,
            Edges::Ring => Some(Generator::Ring),
            Edges::Star => Some(Generator::Star),
            Edges::Line => Some(Generator::Line),
            Edges::Complete => Some(Generator::Complete),
        }
    }
}

pub(super) fn read_topology(
    cfg: &mut Config,
    agents: usize,
) -> Result<(String, Design, Policy), ConfigError> {
    let followers = agents - 1;
    let name = cfg.string("topology.name", Some("inline"))?;
    // Without a graph, everyone is designed to use everyone (complete follower graph).
    let default = if cfg.has("topology.edges") {
        Edges::Explicit
    } else {
        Edges::Complete
    };
    let edges = cfg.choice("topology.generator", Some(default))?;
    let all_to_all = edges == Edges::Complete;
    let edges = match edges.generator() {
        Some(Generator::Complete) => Vec::new(),
        Some(g) => {
            let mut e = g.edges(followers);
            e.sort_unstable();
            e
        }
        None => {
            if cfg.has("topology.followers") {
                let n = cfg.u64("topology.followers", None, MAX_AGENTS as u64)? as usize;
                if n != followers {
                    let counted = if cfg.has("swarm.followers") {
                        format!("`swarm.followers`, {}", cfg.place("swarm.followers"))
                    } else {
                        "its [[followers]] tables".to_string()
                    };
                    let reason = format!(
                        "topology `{name}` is for {n} followers but the scenario has {followers} ({counted})"
                    );
                    let with = if cfg.has("swarm.followers") {
                        "swarm.followers"
                    } else {
                        "followers"
                    };
                    let kind = ErrorKind::conflict("topology.followers", with, reason);
                    return Err(cfg.error("topology.followers", kind));
                }
            }
            let mut e = cfg.pairs("topology.edges", followers)?;
            e.sort_unstable();
            e.dedup();
            e
        }
    };
    let pinned = cfg.indices("topology.pinned", Some(vec![1]), followers)?;
    let policy_name = cfg.one_of("topology.policy", Some("fixed"), Policy::NAMES)?;
    // Every policy's parameters may sit beside the choice, so switching policies with
    // --set topology.policy=... needs no other edit; each is checked against its range.
    let mut values = policy::Values::default();
    for p in Policy::params() {
        let key = format!("topology.{}", p.key);
        let value = match p.kind {
            policy::ParamKind::Positive { max } => cfg.f64(&key, Some(p.default), Range::positive(max))?,
            policy::ParamKind::Count => cfg.u64(&key, Some(p.default as u64), MAX_AGENTS as u64)? as f64,
        };
        values.0.push((p.key, value));
    }
    let policy = Policy::build(&policy_name, &values)
        .map_err(|e| cfg.error(&format!("topology.{}", e.key), e.kind))?;
    Ok((
        name,
        Design {
            agents,
            edges,
            all_to_all,
            pinned,
        },
        policy,
    ))
}
