//! Channel behaviour inside runs: invariants on stationary nodes (where distances are known
//! exactly), loss statistics with real bounds, and the bundled network benchmarks.

use proptest::prelude::*;
use shoal::acoustic::Cause;
use shoal::metrics::RunStatus;

use shoal::metrics::Summary;

use crate::{run, scenario, scenario_text};

/// Nodes that hold position: double integrators with all gains 0, a leader whose line
/// reference ends where it starts. `channel` is the body of the `[channel]` table.
fn stationary(positions: &[(f64, f64)], channel: &str, duration_s: f64) -> String {
    let mut s = format!(
        r#"
name = "stationary"
duration_s = {duration_s}
[vehicle]
model = "double-integrator"
[leader]
start = [{x}, {y}]
destination = [{x}, {y}]
kp = 0.0
kd = 0.0
[topology]
generator = "complete"
policy = "range"
[channel]
{channel}
[controller]
kp = 0.0
gamma = 0.0
k_avoid = 0.0
[beacon]
period_s = 1.0
jitter_s = 0.2
"#,
        x = positions[0].0,
        y = positions[0].1,
    );
    for p in &positions[1..] {
        s += &format!("[[followers]]\nstart = [{}, {}]\noffset = [0, 0]\n", p.0, p.1);
    }
    s
}

/// Every attempt has exactly one outcome.
fn assert_conserved(s: &Summary) {
    assert_eq!(
        s.packets_sent,
        s.packets_delivered + s.lost.iter().sum::<u64>(),
        "{s:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn nothing_is_heard_beyond_range_or_before_propagation_and_airtime(
        positions in proptest::collection::vec((-300.0..300.0f64, -300.0..300.0f64), 2..7),
        range_m in 50.0..400.0f64,
        aloha in any::<bool>(),
    ) {
        let mac = if aloha { "aloha" } else { "none" };
        let sc = scenario_text(&stationary(&positions, &format!("loss = \"none\"\nmac = \"{mac}\"\nrange_m = {range_m}"), 20.0));
        let (s, sink) = run(&sc);
        prop_assert_eq!(s.status, RunStatus::Ok);
        assert_conserved(&s);
        let airtime = sc.channel.airtime(sc.beacon.bits).as_secs_f64();
        let c = sc.channel.sound_speed(0.0, 0.0);
        let mut in_range_pairs = 0;
        for k in 0..positions.len() {
            for l in 0..positions.len() {
                let d = (positions[k].0 - positions[l].0).hypot(positions[k].1 - positions[l].1);
                if k != l && d <= range_m { in_range_pairs += 1; }
            }
        }
        for d in &sink.deliveries {
            let (a, b) = (positions[d.from], positions[d.to]);
            let dist = (a.0 - b.0).hypot(a.1 - b.1);
            prop_assert!(dist <= range_m, "heard at {dist} m > {range_m} m");
            prop_assert!(d.arrived_s - d.sent_s >= dist / c + airtime - 1e-9);
        }
        if !aloha {
            // Without a MAC every in-range pair hears every beacon (about 20 in 20 s).
            prop_assert!(sink.deliveries.len() >= in_range_pairs * 15);
        }
    }
}

/// Six nodes 10–50 m apart: every pair in range of every channel used here.
const CLUSTER: [(f64, f64); 6] = [
    (0.0, 0.0),
    (10.0, 0.0),
    (0.0, 20.0),
    (30.0, 5.0),
    (15.0, 40.0),
    (50.0, 10.0),
];

#[test]
fn bernoulli_delivery_ratio_is_inside_the_binomial_interval() {
    let sc = scenario_text(&stationary(
        &CLUSTER,
        "loss = \"bernoulli\"\np = 0.3\nmac = \"none\"",
        400.0,
    ));
    let (s, _) = run(&sc);
    assert_conserved(&s);
    let n = s.packets_sent as f64;
    assert!(n > 10_000.0);
    // 99.9 % two-sided normal interval of a binomial proportion: z = 3.29.
    let half = 3.29 * (0.7 * 0.3 / n).sqrt();
    assert!(
        (s.pdr() - 0.7).abs() < half,
        "pdr {} outside 0.7 ± {half}",
        s.pdr()
    );
    assert_eq!(
        s.lost[Cause::Channel],
        s.packets_sent - s.packets_delivered,
        "all losses are channel losses"
    );
}

#[test]
fn gilbert_elliott_long_run_loss_matches_the_stationary_formula() {
    let ch = "loss = \"gilbert-elliott\"\np_gb = 0.05\np_bg = 0.25\nloss_good = 0.02\nloss_bad = 0.8\nmac = \"none\"";
    let sc = scenario_text(&stationary(&CLUSTER, ch, 2000.0));
    let (s, _) = run(&sc);
    let loss = 1.0 - s.pdr();
    // Stationary loss 0.15; 30 links × 2000 packets with bursts of ~4: allow ±0.01.
    assert!((loss - 0.15).abs() < 0.01, "long-run loss {loss}");
}

#[test]
fn aloha_overlaps_collide_and_transmitters_hear_nothing() {
    // Beacons of 2.56 s airtime every 1 s: every reception overlaps another, so under ALOHA
    // without a power model nothing gets through, and half-duplex losses appear.
    let ch = "loss = \"none\"\nmac = \"aloha\"\nbitrate_bps = 100.0";
    let sc = scenario_text(&stationary(&CLUSTER, ch, 60.0));
    let (s, _) = run(&sc);
    assert_conserved(&s);
    assert!(
        s.lost[Cause::Collision] > 0 && s.lost[Cause::HalfDuplex] > 0,
        "{s:?}"
    );
    assert!(s.pdr() < 0.05, "{}", s.pdr());
}

#[test]
fn snr_channel_loses_distant_packets_to_the_channel() {
    // The snr-ber model's cliff: nodes 1 km apart are far below decoding.
    let pts = [(0.0, 0.0), (5.0, 0.0), (1000.0, 0.0)];
    let ch = "file = \"../channel-models/snr-ber.toml\"\nmac = \"none\"";
    let sc = scenario_text(&stationary(&pts, ch, 50.0));
    let (s, sink) = run(&sc);
    assert_conserved(&s);
    assert!(s.lost[Cause::Range] + s.lost[Cause::Channel] > 0);
    for d in &sink.deliveries {
        assert!(d.from != 2 && d.to != 2, "1 km is beyond this modem: {d:?}");
    }
    assert!(sink.deliveries.iter().any(|d| d.from == 0 && d.to == 1));
}

#[test]
fn bench_uan_200_reports_sent_delivered_and_losses_by_cause() {
    let sc = scenario("bench-uan-200.toml", &[]);
    assert!(sc.network_only && sc.agents.len() == 200);
    let (s, sink) = run(&sc);
    assert_eq!(s.status, RunStatus::Ok);
    assert_conserved(&s);
    // 200 nodes × ~30 beacons × 199 receivers.
    assert!(s.packets_sent > 1_000_000);
    assert!(
        s.lost[Cause::Collision] > 0 && s.lost[Cause::HalfDuplex] > 0,
        "ALOHA at this load collides: {s:?}"
    );
    // Half-duplex: each node transmits 0.28 s (256 bits and ALOHA's 24-bit header at
    // 1000 bps) in every 10 s, so ~2.8 % of receptions.
    let hd = s.lost[Cause::HalfDuplex] as f64 / s.packets_sent as f64;
    assert!((hd - 0.028).abs() < 0.005, "{hd}");
    assert_links_add_up(&s, &sink.links, 200 * 199);
}

/// links.csv accounts for the same attempts as the summary: on every row, sent = delivered
/// + every loss cause, and receptions still in the air at the end are `in_flight` only.
fn assert_links_add_up(s: &shoal::metrics::Summary, links: &[shoal::metrics::LinkRow], rows: usize) {
    assert_eq!(links.len(), rows);
    for l in links {
        assert_eq!(l.sent, l.delivered + l.lost.iter().sum::<u64>(), "{l:?}");
    }
    assert_eq!(links.iter().map(|l| l.sent).sum::<u64>(), s.packets_sent);
    assert_eq!(
        links.iter().map(|l| l.delivered).sum::<u64>(),
        s.packets_delivered
    );
    for &c in &Cause::ALL[..4] {
        assert_eq!(links.iter().map(|l| l.lost[c]).sum::<u64>(), s.lost[c]);
    }
    assert!(
        links.iter().any(|l| l.in_flight > 0),
        "some receptions are in the air at the end"
    );
}

#[test]
fn links_add_up_on_bench_uan_50() {
    let (s, sink) = run(&scenario("bench-uan-50.toml", &[]));
    assert_links_add_up(&s, &sink.links, 50 * 49);
}

#[test]
fn paper_formation_still_runs_under_bernoulli_and_snr() {
    for file in ["bernoulli.toml", "snr-threshold.toml", "gilbert-elliott.toml"] {
        let sc = scenario(
            "paper-formation.toml",
            &[&format!("channel.file=../channel-models/{file}")],
        );
        let (s, _) = run(&sc);
        assert_eq!(s.status, RunStatus::Ok, "{file}: {}", s.error);
        assert_conserved(&s);
        assert!(s.pdr() < 1.0, "{file} loses something");
    }
}

#[test]
fn range_culling_changes_nothing_but_the_work() {
    // 60 nodes in 2 km with a 400 m range: the grid visits a fraction of them.
    let base = ["nodes.count=60", "duration_s=120", "channel.range_m=400"];
    let with = scenario("bench-uan-50.toml", &base);
    let without = scenario(
        "bench-uan-50.toml",
        &[&base[..], &["channel.culling=false"]].concat(),
    );
    let (a, sa) = run(&with);
    let (b, sb) = run(&without);
    assert_eq!(
        (a.packets_sent, a.packets_delivered, a.lost),
        (b.packets_sent, b.packets_delivered, b.lost)
    );
    assert_eq!(sa.deliveries, sb.deliveries);
    assert!(
        a.lost[Cause::Range] > a.packets_sent / 2,
        "most pairs are out of range: {a:?}"
    );
    // Without culling links.csv lists every pair; with it, only pairs the grid visited.
    assert_eq!(sb.links.len(), 60 * 59);
    assert!(sa.links.len() < sb.links.len());
    // Without links.csv the grid also drops what is beyond reach in (x, y) before any
    // record is read: still the same counts and deliveries.
    let no_links = scenario(
        "bench-uan-50.toml",
        &[&base[..], &["output.links=false"]].concat(),
    );
    let (c, sc) = run(&no_links);
    assert_eq!(
        (c.packets_sent, c.packets_delivered, c.lost),
        (b.packets_sent, b.packets_delivered, b.lost)
    );
    assert_eq!(sc.deliveries, sb.deliveries);
    assert!(sc.links.is_empty());
}

#[test]
fn a_moving_swarm_hears_the_same_whether_its_grid_is_refiled_lazily_or_at_every_step() {
    // scale-100 closes up from a jittered lattice: without links.csv its grid is refiled only
    // once someone has moved an eighth of the reach, and a beacon asks for the reach plus
    // that drift; links.csv (which books what the cells hold) and no grid at all refile it
    // every step or not at all. Every count, delivery and separation must agree.
    let base = ["duration_s=120", "output.timeseries_agents=0"];
    let runs: Vec<_> = [
        vec!["output.links=false"],
        vec!["output.links=true"],
        vec!["output.links=false", "channel.culling=false"],
    ]
    .into_iter()
    .map(|extra| run(&scenario("scale-100.toml", &[&base[..], &extra].concat())))
    .collect();
    let (lazy, lazy_sink) = &runs[0];
    for (s, sink) in &runs[1..] {
        assert_eq!(
            (s.packets_sent, s.packets_delivered, s.lost, s.collisions),
            (
                lazy.packets_sent,
                lazy.packets_delivered,
                lazy.lost,
                lazy.collisions
            )
        );
        assert_eq!(s.min_separation_m.to_bits(), lazy.min_separation_m.to_bits());
        assert_eq!(
            s.formation_error_rms_m.to_bits(),
            lazy.formation_error_rms_m.to_bits()
        );
        assert_eq!(sink.deliveries, lazy_sink.deliveries);
    }
    assert!(lazy.packets_delivered > 10_000, "{lazy:?}");
}

#[test]
fn tdma_slots_that_fit_the_airtime_never_collide() {
    let sc = scenario(
        "paper-formation.toml",
        &["channel.file=../channel-models/snr-tdma.toml", "duration_s=60"],
    );
    let (s, _) = run(&sc);
    assert_conserved(&s);
    assert_eq!(s.lost[Cause::Collision], 0, "collisions under TDMA: {s:?}");
    assert_eq!(
        s.lost[Cause::HalfDuplex],
        0,
        "a node never receives during its own slot's neighbours' slots"
    );
    assert!(s.pdr() > 0.99);
}

#[test]
fn without_a_mac_deliveries_are_handed_over_in_arrival_order_and_all_counted() {
    // They wait outside the event queue and are completed before the next event: in time
    // order, interleaved with the physics ticks, every one an event of the summary's count.
    let sc = scenario("policy-lossy.toml", &["duration_s=60"]);
    let (s, sink) = run(&sc);
    assert_conserved(&s);
    let arrived: Vec<f64> = sink.deliveries.iter().map(|d| d.arrived_s).collect();
    assert!(arrived.is_sorted(), "deliveries out of order");
    assert_eq!(s.packets_delivered, sink.deliveries.len() as u64);
    assert!(arrived.last().is_some_and(|&t| t <= 60.0));
    let ticks = (60.0 / sc.physics_dt.as_secs_f64()) as u64;
    assert!(s.events > ticks + s.packets_delivered, "{} events", s.events);
}
