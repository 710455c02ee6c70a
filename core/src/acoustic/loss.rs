//! Packet-erasure models that need no power budget (ARCHITECTURE.md §5.2), and the counter-based
//! random draws that keep every link's losses independent of every other's.

use serde::Serialize;

/// A uniform draw in [0, 1) that depends only on its arguments: (seed, purpose, from, to,
/// counter) → SplitMix64 chain. No generator state per link, so links are independent and a
/// change elsewhere in the scenario reshuffles nothing here.
pub fn uniform(seed: u64, purpose: u64, from: u64, to: u64, counter: u64) -> f64 {
    let mut z = seed;
    for x in [purpose, from, to, counter] {
        z = splitmix(z ^ x.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    }
    (z >> 11) as f64 / (1u64 << 53) as f64
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Purposes for [`uniform`].
pub const DRAW_LOSS: u64 = 1;
pub const DRAW_STATE: u64 = 2;
pub const DRAW_PER: u64 = 3;
pub const DRAW_FADE_AMPLITUDE: u64 = 4;
pub const DRAW_FADE_PHASE: u64 = 5;

/// Erasure models applied to each arrival that reaches a receiver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "loss", rename_all = "kebab-case")]
pub enum Erasure {
    None,
    /// Each packet lost independently with probability p.
    Bernoulli {
        p: f64,
    },
    /// Two-state Markov chain per directed link, stepped once per packet on that link:
    /// good → bad with p_gb, bad → good with p_bg; loss probability loss_good / loss_bad.
    GilbertElliott {
        p_gb: f64,
        p_bg: f64,
        loss_good: f64,
        loss_bad: f64,
    },
}

impl Erasure {
    /// Long-run loss probability. Gilbert–Elliott: π_bad = p_gb/(p_gb + p_bg),
    /// loss = (1 − π_bad)·loss_good + π_bad·loss_bad.
    pub fn stationary_loss(&self) -> f64 {
        match *self {
            Erasure::None => 0.0,
            Erasure::Bernoulli { p } => p,
            Erasure::GilbertElliott {
                p_gb,
                p_bg,
                loss_good,
                loss_bad,
            } => {
                let bad = p_gb / (p_gb + p_bg);
                (1.0 - bad) * loss_good + bad * loss_bad
            }
        }
    }

    /// Decides whether packet number `counter` on link (from → to) is erased, stepping the
    /// link's Gilbert–Elliott state `bad` first.
    pub fn erased(&self, seed: u64, from: u64, to: u64, counter: u64, bad: &mut bool) -> bool {
        let u = || uniform(seed, DRAW_LOSS, from, to, counter);
        match *self {
            Erasure::None => false,
            Erasure::Bernoulli { p } => u() < p,
            Erasure::GilbertElliott {
                p_gb,
                p_bg,
                loss_good,
                loss_bad,
            } => {
                let s = uniform(seed, DRAW_STATE, from, to, counter);
                *bad = if *bad { s >= p_bg } else { s < p_gb };
                u() < if *bad { loss_bad } else { loss_good }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_draws_are_uniform_and_independent_per_link() {
        let n = 100_000;
        let mean: f64 = (0..n).map(|i| uniform(7, DRAW_LOSS, 1, 2, i)).sum::<f64>() / n as f64;
        // The mean of n U(0,1) draws has standard deviation 1/sqrt(12 n) ≈ 0.0009.
        assert!((mean - 0.5).abs() < 0.005, "{mean}");
        assert_ne!(uniform(7, DRAW_LOSS, 1, 2, 0), uniform(7, DRAW_LOSS, 2, 1, 0));
        assert_eq!(uniform(7, DRAW_LOSS, 1, 2, 5), uniform(7, DRAW_LOSS, 1, 2, 5));
    }

    #[test]
    fn gilbert_elliott_long_run_loss_matches_its_stationary_formula() {
        let ge = Erasure::GilbertElliott {
            p_gb: 0.05,
            p_bg: 0.25,
            loss_good: 0.02,
            loss_bad: 0.8,
        };
        // π_bad = 0.05/0.30 = 1/6; loss = 5/6·0.02 + 1/6·0.8 = 0.15.
        assert!((ge.stationary_loss() - 0.15).abs() < 1e-12);
        let n = 200_000u64;
        let mut bad = false;
        let lost = (0..n).filter(|&i| ge.erased(3, 1, 2, i, &mut bad)).count() as f64 / n as f64;
        // Bursts correlate successive draws; the chain's mixing time is 1/(p_gb + p_bg) ≈ 3.3
        // packets, so the standard error is a few times the binomial 0.0008: allow 0.01.
        assert!((lost - 0.15).abs() < 0.01, "{lost}");
    }
}
