//! Golden values, so that no change passes unnoticed:
//! - the link layer's counts (delivered receptions and losses by cause) on the bench-uan
//!   scenarios for a few seeds, in `tests/golden/bench-uan.csv`; docs/cross-checks.md's bench-uan
//!   paragraph is written from them (between its `begin:bench-uan` and `end:bench-uan`
//!   markers), so neither can go stale;
//! - the whole `summary.csv` row of every bundled run scenario (the two largest shortened),
//!   in `tests/golden/summaries.csv`: refactors and optimisations must leave them
//!   byte-identical.
//!
//! After an intended change, re-bless on purpose and say why in the commit:
//!
//! ```sh
//! SHOAL_BLESS=1 cargo test --release golden
//! git diff tests/golden/ docs/cross-checks.md
//! ```

use crate::{repo, run, scenario};
use shoal::acoustic::Cause;
use shoal::metrics::RunStatus;

const SCENARIOS: [&str; 2] = ["bench-uan-50.toml", "bench-uan-200.toml"];
const SEEDS: [u64; 3] = [1, 2, 3];
const HEADER: &str =
    "scenario,seed,packets_sent,packets_delivered,lost_range,lost_channel,lost_collision,lost_half_duplex";
const BEGIN: &str = "<!-- begin:bench-uan";
const END: &str = "<!-- end:bench-uan -->";

fn counts() -> String {
    let mut text = format!("{HEADER}\n");
    for name in SCENARIOS {
        for seed in SEEDS {
            let (s, _) = run(&scenario(name, &[&format!("seed={seed}"), "output.links=false"]));
            assert_eq!(s.status, RunStatus::Ok, "{name} seed {seed}: {}", s.error);
            text += &format!(
                "{},{seed},{},{},{},{},{},{}\n",
                s.scenario,
                s.packets_sent,
                s.packets_delivered,
                s.lost[Cause::Range],
                s.lost[Cause::Channel],
                s.lost[Cause::Collision],
                s.lost[Cause::HalfDuplex]
            );
        }
    }
    text
}

/// 1234567 → "1,234,567".
pub fn grouped(x: u64) -> String {
    let s = x.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// docs/cross-checks.md's bench-uan paragraph, from the seed-1 rows of the golden counts and the pure
/// ALOHA offered load of each scenario.
fn readme_block(golden: &str) -> String {
    let mut text = format!(
        "{BEGIN} (written by `SHOAL_BLESS=1 cargo test --release golden` from tests/golden/bench-uan.csv) -->\n"
    );
    for name in SCENARIOS.iter().rev() {
        let sc = scenario(name, &[]);
        let row: Vec<u64> = golden
            .lines()
            .find(|l| l.starts_with(&format!("{},1,", sc.name)))
            .expect("a seed-1 row per scenario")
            .split(',')
            .skip(2)
            .map(|v| v.parse().expect("counts"))
            .collect();
        let (sent, delivered, lost) = (row[0], row[1], &row[2..]);
        let n = sc.agents.len();
        let airtime = sc.channel.airtime(sc.beacon.bits).as_secs_f64();
        // Pure ALOHA: G = (N − 1)·airtime/period packets overlapping a reception; success e^(−2G).
        let g = (n - 1) as f64 * airtime / sc.beacon.period.as_secs_f64();
        text += &format!(
            "- `{}` ({n} nodes, {} s; {} payload bits and a {}-bit MAC header, {airtime:.2} s on the \
             air every {} s): {} attempts, **{} delivered** (pdr {:.4}), {} lost to collision, {} to \
             half-duplex, {} to range and {} to the channel. Pure ALOHA's offered load is \
             G = {g:.2} per receiver and its success e^(−2G) = {:.2e}; the threshold receiver's \
             capture lets more through.\n",
            sc.name,
            sc.duration.as_secs_f64(),
            sc.beacon.bits,
            sc.channel.mac_header_bits,
            sc.beacon.period.as_secs_f64(),
            grouped(sent),
            grouped(delivered),
            delivered as f64 / sent as f64,
            grouped(lost[2]),
            grouped(lost[3]),
            grouped(lost[0]),
            grouped(lost[1]),
            (-2.0 * g).exp(),
        );
    }
    text + END
}

fn replace_block(readme: &str, block: &str) -> String {
    let a = readme
        .find(BEGIN)
        .expect("docs/cross-checks.md has a begin:bench-uan marker");
    let b = readme
        .find(END)
        .expect("docs/cross-checks.md has an end:bench-uan marker")
        + END.len();
    format!("{}{block}{}", &readme[..a], &readme[b..])
}

#[test]
fn golden_bench_uan_counts() {
    let path = repo().join("tests/golden/bench-uan.csv");
    let readme_path = repo().join("docs/cross-checks.md");
    let now = counts();
    let readme = std::fs::read_to_string(&readme_path).expect("docs/cross-checks.md");
    if std::env::var_os("SHOAL_BLESS").is_some() {
        std::fs::write(&path, &now).expect("write golden file");
        std::fs::write(&readme_path, replace_block(&readme, &readme_block(&now)))
            .expect("write docs/cross-checks.md");
        return;
    }
    let pinned = std::fs::read_to_string(&path).expect("tests/golden/bench-uan.csv exists");
    assert_eq!(
        now, pinned,
        "bench-uan counts moved: if the change is intended, re-bless with \
         `SHOAL_BLESS=1 cargo test --release golden` and say why in the commit"
    );
    assert_eq!(
        replace_block(&readme, &readme_block(&pinned)),
        readme,
        "docs/cross-checks.md's bench-uan paragraph is stale: `SHOAL_BLESS=1 cargo test --release golden` rewrites it"
    );
}

/// Bundled run scenarios too long for a test run their first seconds only.
const SHORTENED: [(&str, f64); 2] = [("scale-1000.toml", 60.0), ("scale-10000.toml", 5.0)];

/// `summary.csv` of every bundled run scenario (sweep files excluded), one row each.
fn summaries() -> String {
    let mut names: Vec<String> = std::fs::read_dir(repo().join("scenarios"))
        .expect("scenarios/")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    let mut text = String::new();
    for name in names {
        let body = std::fs::read_to_string(repo().join("scenarios").join(&name)).expect("read");
        if crate::is_sweep(&body) {
            continue; // a sweep over another scenario
        }
        let cap = SHORTENED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, d)| format!("duration_s={d}"));
        let (s, _) = run(&scenario(
            &name,
            &cap.iter().map(String::as_str).collect::<Vec<_>>(),
        ));
        let csv = shoal::output::summary_csv(&s);
        let (header, row) = csv.trim_end().split_once('\n').expect("header and row");
        if text.is_empty() {
            text = format!("{header}\n");
        }
        text += row;
        text.push('\n');
    }
    text
}

/// Behaviour unchanged, proven: every bundled scenario's summary is pinned, so a refactor or
/// an optimisation that moves any figure of any of them fails here until re-blessed.
#[test]
fn golden_summaries_of_every_bundled_scenario() {
    let path = repo().join("tests/golden/summaries.csv");
    let now = summaries();
    if std::env::var_os("SHOAL_BLESS").is_some() {
        std::fs::write(&path, &now).expect("write golden file");
        return;
    }
    let pinned = std::fs::read_to_string(&path).expect("tests/golden/summaries.csv exists");
    for (a, b) in now.lines().zip(pinned.lines()) {
        assert_eq!(
            a, b,
            "a bundled scenario's summary moved: if the change is intended, re-bless with \
             `SHOAL_BLESS=1 cargo test --release golden` and say why in the commit"
        );
    }
    assert_eq!(
        now.lines().count(),
        pinned.lines().count(),
        "bundled scenarios added or removed"
    );
}
