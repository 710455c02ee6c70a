//! Topology-switching policies (ARCHITECTURE.md §6): how agent k decides a_kl(t), which neighbours'
//! data it uses, from what it has heard. Data older than the policy's timeout is dropped
//! before any policy sees it.
//!
//! Each policy is one file in this folder: its parameters (read from `[topology]` beside
//! `topology.policy`), how it is built from them, and its [`SwitchingPolicy`] rules. To add
//! one, add its file and its line in the `policies!` list below; the scenario reader, the
//! simulation and `shoal check` find it through [`Policy`].

use serde::Serialize;

use crate::engine::SimTime;

/// One neighbour as agent k sees it when deciding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub from: usize,
    /// Age of the neighbour's data: now − its send time (always within the timeout).
    pub age: SimTime,
    /// k's estimate of the distance to the neighbour (the measured relative position).
    pub distance_m: f64,
    /// Whether the designed graph has the edge k ← from.
    pub designed: bool,
    /// The decision at the previous evaluation (policies with memory use it).
    pub was_used: bool,
    /// The decision: a_kl = 1.
    pub used: bool,
}

/// Which fresh neighbours a policy without memory or ranking uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Uses {
    /// Those the designed graph has.
    Designed,
    /// Every one.
    All,
}

/// What a switching policy decides.
pub trait SwitchingPolicy {
    /// Data older than this is dropped: the neighbour leaves the graph.
    fn timeout(&self) -> SimTime;
    /// Sets `used` on each fresh candidate of agent k.
    fn select(&self, candidates: &mut [Candidate]);
    /// For a policy that decides from freshness and the design alone (no memory, no
    /// ranking), which fresh neighbours it uses: the run then skips building candidates and
    /// sums the estimator's terms in place. `None`: every decision goes through `select`.
    fn memoryless(&self) -> Option<Uses> {
        None
    }
    /// For a policy that links agents by distance, the radius within which agents use each
    /// other, given the channel's reach, and what sets it (`shoal check` draws the graph the
    /// initial geometry gives). `None`: the policy does not go by distance.
    fn initial_radius(&self, _reach_m: f64) -> Option<(f64, &'static str)> {
        None
    }
}

/// A parameter of a policy, the key `topology.<key>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Param {
    pub key: &'static str,
    pub default: f64,
    pub kind: ParamKind,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ParamKind {
    /// 0 < x ≤ max.
    Positive { max: f64 },
    /// A whole number 0 ≤ x ≤ the scenario's agent limit.
    Count,
}

/// The data timeout every policy has: `topology.timeout_s`.
pub const TIMEOUT: Param = Param {
    key: "timeout_s",
    default: 3.0,
    kind: ParamKind::Positive { max: 1e6 },
};

/// The values read for the parameters, by key.
#[derive(Debug, Default)]
pub struct Values(pub Vec<(&'static str, f64)>);

impl Values {
    /// The value read for `p` (its default if it was never read).
    pub fn get(&self, p: &Param) -> f64 {
        self.0
            .iter()
            .find(|(k, _)| *k == p.key)
            .map_or(p.default, |&(_, v)| v)
    }
}

/// Parameters that cannot make the policy: the key to point at, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildError {
    pub key: &'static str,
    pub kind: crate::error::ErrorKind,
}

/// Builds the enum of the bundled policies from their files: each file `m` holds the type
/// `T` with `NAME`, `PARAMS`, `build(&Values)` and its [`SwitchingPolicy`] impl.
macro_rules! policies {
    ($($module:ident :: $ty:ident),* $(,)?) => {
        $(mod $module; pub use $module::$ty;)*

        /// The bundled policies, chosen by `topology.policy` (serialized as the policy's name
        /// beside its parameters).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize)]
        #[serde(tag = "policy", rename_all = "kebab-case")]
        pub enum Policy {
            $($ty($ty)),*
        }

        impl Policy {
            pub const NAMES: &'static [&'static str] = &[$($ty::NAME),*];

            /// Every policy's parameters, each key once (a scenario may set them all, so
            /// that switching policies by `--set topology.policy=...` needs no other edit).
            pub fn params() -> Vec<Param> {
                let mut out: Vec<Param> = Vec::new();
                for p in [$($ty::PARAMS),*].into_iter().flatten() {
                    if !out.iter().any(|q| q.key == p.key) {
                        out.push(*p);
                    }
                }
                out
            }

            /// The policy `name` (one of [`Policy::NAMES`]) with its parameters' values.
            pub fn build(name: &str, values: &Values) -> Result<Policy, BuildError> {
                $(if name == $ty::NAME {
                    return $ty::build(values).map(Policy::$ty);
                })*
                Err(BuildError {
                    key: "policy",
                    kind: crate::error::ErrorKind::NotAllowed {
                        key: "topology.policy".into(),
                        value: name.into(),
                        allowed: Policy::NAMES.iter().map(|n| n.to_string()).collect(),
                    },
                })
            }

            /// The policy's name, as `topology.policy` gives it.
            pub fn name(&self) -> &'static str {
                match self {
                    $(Policy::$ty(_) => $ty::NAME),*
                }
            }

            fn inner(&self) -> &dyn SwitchingPolicy {
                match self {
                    $(Policy::$ty(x) => x),*
                }
            }
        }
    };
}

policies!(fixed::Fixed, range::Range, hysteresis::Hysteresis, knn::Knn);

impl SwitchingPolicy for Policy {
    fn timeout(&self) -> SimTime {
        self.inner().timeout()
    }
    fn select(&self, candidates: &mut [Candidate]) {
        self.inner().select(candidates)
    }
    fn memoryless(&self) -> Option<Uses> {
        self.inner().memoryless()
    }
    fn initial_radius(&self, reach_m: f64) -> Option<(f64, &'static str)> {
        self.inner().initial_radius(reach_m)
    }
}

/// A timeout in seconds as the clock counts it.
fn seconds(s: f64) -> SimTime {
    SimTime::from_secs_f64(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cand(from: usize, distance_m: f64) -> Candidate {
        Candidate {
            from,
            age: SimTime::ZERO,
            distance_m,
            designed: false,
            was_used: false,
            used: false,
        }
    }

    #[test]
    fn hysteresis_does_not_chatter_between_the_thresholds() {
        let p = Hysteresis {
            timeout_s: 3.0,
            pi_on_m: 40.0,
            pi_off_m: 50.0,
        };
        // A neighbour approaching from far away, then wobbling between 42 and 48 m.
        let path = [60.0, 45.0, 39.0, 42.0, 48.0, 43.0, 47.0, 49.9, 50.1, 45.0, 41.0];
        let mut state = false;
        let mut decisions = Vec::new();
        for d in path {
            let mut c = [Candidate {
                was_used: state,
                ..cand(1, d)
            }];
            p.select(&mut c);
            state = c[0].used;
            decisions.push(state);
        }
        // Off until it comes within 40 m; on while it wobbles; off beyond 50; stays off
        // while back between the thresholds.
        let want = [
            false, false, true, true, true, true, true, true, false, false, false,
        ];
        assert_eq!(decisions, want);
        let switches = decisions.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(switches, 2);
    }

    #[test]
    fn knn_picks_the_k_nearest() {
        let p = Knn { timeout_s: 3.0, k: 2 };
        let mut c = [
            cand(1, 30.0),
            cand(2, 10.0),
            cand(3, 20.0),
            cand(4, 10.0),
            cand(5, 5.0),
        ];
        p.select(&mut c);
        let used: Vec<usize> = c.iter().filter(|n| n.used).map(|n| n.from).collect();
        assert_eq!(used, vec![2, 5], "5 m, then the tie at 10 m goes to the lower id");
        let mut few = [cand(1, 30.0)];
        p.select(&mut few);
        assert!(few[0].used, "fewer candidates than k: all are used");
    }

    #[test]
    fn a_policy_is_built_from_its_parameters_and_serialized_under_its_name() {
        let mut v = Values::default();
        assert_eq!(
            Policy::build("fixed", &v),
            Ok(Policy::Fixed(Fixed { timeout_s: 3.0 }))
        );
        v.0.push(("k", 2.0));
        assert_eq!(
            Policy::build("knn", &v),
            Ok(Policy::Knn(Knn { timeout_s: 3.0, k: 2 }))
        );
        // The resolved configuration (and so its hash in the manifest) reads as before
        // policies moved into files of their own.
        let json = serde_json::to_string(&Policy::build("hysteresis", &v).unwrap()).unwrap();
        assert_eq!(
            json,
            r#"{"policy":"hysteresis","timeout_s":3.0,"pi_on_m":40.0,"pi_off_m":50.0}"#
        );
        v.0.push(("pi_on_m", 60.0));
        assert_eq!(Policy::build("hysteresis", &v).unwrap_err().key, "pi_on_m");
        v.0.push(("k", 0.0));
        v.0.retain(|(k, x)| *k != "k" || *x == 0.0);
        assert_eq!(Policy::build("knn", &v).unwrap_err().key, "k");
        // Every name is a policy, and keys shared by several policies are read once.
        for name in Policy::NAMES {
            assert!(Policy::build(name, &Values::default()).is_ok(), "{name}");
        }
        let keys: Vec<&str> = Policy::params().iter().map(|p| p.key).collect();
        assert_eq!(keys, ["timeout_s", "pi_on_m", "pi_off_m", "k"]);
    }
}
