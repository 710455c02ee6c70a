//! Golden counts of the link layer: delivered receptions and losses by cause on the
//! bench-uan scenarios, for a few seeds, so that no change of the link layer passes
//! unnoticed. The values live in `tests/golden/bench-uan.csv`.
//!
//! After an intended change, re-bless them on purpose and say why in the commit:
//!
//! ```sh
//! SHOAL_BLESS=1 cargo test golden
//! git diff tests/golden/
//! ```

use crate::{repo, run, scenario};

const SCENARIOS: [&str; 2] = ["bench-uan-50.toml", "bench-uan-200.toml"];
const SEEDS: [u64; 3] = [1, 2, 3];
const HEADER: &str =
    "scenario,seed,packets_sent,packets_delivered,lost_range,lost_channel,lost_collision,lost_half_duplex";

fn counts() -> String {
    let mut text = format!("{HEADER}\n");
    for name in SCENARIOS {
        for seed in SEEDS {
            let (s, _) = run(&scenario(name, &[&format!("seed={seed}"), "output.links=false"]));
            assert_eq!(s.status, "ok", "{name} seed {seed}: {}", s.error);
            text += &format!(
                "{},{seed},{},{},{},{},{},{}\n",
                s.scenario, s.packets_sent, s.packets_delivered, s.lost[0], s.lost[1], s.lost[2], s.lost[3]
            );
        }
    }
    text
}

#[test]
fn golden_bench_uan_counts() {
    let path = repo().join("tests/golden/bench-uan.csv");
    let now = counts();
    if std::env::var_os("SHOAL_BLESS").is_some() {
        std::fs::write(&path, &now).expect("write golden file");
        return;
    }
    let pinned = std::fs::read_to_string(&path).expect("tests/golden/bench-uan.csv exists");
    assert_eq!(
        now, pinned,
        "bench-uan counts moved: if the change is intended, re-bless with \
         `SHOAL_BLESS=1 cargo test golden` and say why in the commit"
    );
}
