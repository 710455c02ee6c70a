//! Seed derivation, in one place (ARCHITECTURE.md §8). A sweep run's seed hashes the master
//! seed, the run's parameter values and its replication, never its position in the sweep;
//! inside a run every purpose and entity (an agent's beacon jitter, its measurement noise,
//! placement, ...) draws from a stream of its own, so changing one parameter does not
//! reshuffle unrelated draws. Changing anything here changes every result: the golden values
//! below guard it.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};

/// The stream for one (purpose, entity) of a run with seed `seed`.
pub fn stream(seed: u64, purpose: &str, entity: u64) -> ChaCha8Rng {
    // FNV-1a of the purpose, then SplitMix64 finalisation of the combination.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in purpose.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    let mut z = seed ^ h.rotate_left(17) ^ entity.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    ChaCha8Rng::seed_from_u64(z ^ (z >> 31))
}

/// A sweep point's id: the first 6 bytes of SHA-256 of its canonical parameters (sorted
/// `key=value` lines), in hex.
pub fn point_id(canonical_params: &str) -> String {
    hex(&Sha256::digest(canonical_params.as_bytes())[..6])
}

/// A sweep run's seed from the master seed, its point's canonical parameters and its
/// replication: 63 bits, so that it is a TOML integer (i64) when a run is reproduced by hand.
pub fn run_seed(master_seed: u64, canonical_params: &str, rep: u64) -> u64 {
    let digest = Sha256::digest(format!("{master_seed}\n{canonical_params}\nrep={rep}").as_bytes());
    u64::from_le_bytes(digest[..8].try_into().expect("8 bytes")) >> 1
}

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn no_seed_changes() {
        // Golden values: if one moves, every bundled result and every published sweep moves.
        let first = |seed, purpose, entity| stream(seed, purpose, entity).next_u64();
        assert_eq!(first(1, "beacon", 0), 5681345007758946653);
        assert_eq!(first(1, "measurement-noise", 3), 13355346232522401777);
        assert_eq!(first(42, "placement", 0), 4114460763910659799);
        assert_eq!(point_id("channel.loss=\"none\""), "968b6152d2c8");
        assert_eq!(run_seed(1, "channel.loss=\"none\"", 2), 8341609915828347261);
    }
}
