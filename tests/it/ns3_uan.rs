//! ns-3's own UAN tests (src/uan/test/uan-test.cc and uan-energy-model-test.cc), set up
//! with scenario keys alone: fixed node positions, a send schedule, ideal propagation and
//! ns-3's default modem, and the same figures asserted.

use super::{read, run, tempdir};
use shoal::acoustic::Cause;
use shoal::scenario;

/// A network-only scenario of `nodes` ([x, y, depth] each) sending as `sends` ((t, node)
/// pairs, 17-byte payloads: 160 bits on the air with ALOHA's 3-byte header), for `duration`
/// s, with `channel` lines added; returns its summary and sink.
fn uan(
    tag: &str,
    nodes: &str,
    sends: &[(f64, u32)],
    duration: f64,
    channel: &str,
    seed: u64,
) -> (shoal::metrics::Summary, shoal::metrics::MemorySink) {
    let dir = tempdir(tag);
    let mut csv = String::from("t_s,agent,bits\n");
    for (t, k) in sends {
        csv += &format!("{t},{k},160\n");
    }
    std::fs::write(dir.join("sends.csv"), csv).unwrap();
    let modems = super::repo().join("channel-models/modems");
    let text = format!(
        "name = \"{tag}\"\nseed = {seed}\nduration_s = {duration}\n\n[nodes]\npositions = {nodes}\n\n\
         [traffic]\nfile = \"sends.csv\"\n\n[output]\nsample_period_s = 1.0\n\n\
         [channel]\nmodem = \"{}/ns3-default.toml\"\npropagation = \"ideal\"\nloss = \"snr\"\n\
         receiver = \"threshold\"\nacquisition_db = 10.0\ndecoding_db = 8.0\nwind_mps = 1.0\n\
         shipping = 0.0\n{mac}half_duplex = true\nsound_speed_mps = 1500.0\n{channel}\n",
        modems.display(),
        mac = if channel.contains("mac =") {
            ""
        } else {
            "mac = \"aloha\"\n"
        },
    );
    let path = dir.join("scenario.toml");
    std::fs::write(&path, &text).unwrap();
    let sc = scenario::load(&path, &[]).unwrap_or_else(|e| panic!("{e}\n{}", read(&path)));
    assert_eq!(sc.beacon.bits, 136, "17 bytes of payload");
    assert_eq!(
        sc.channel.airtime(sc.beacon.bits).as_secs_f64(),
        2.0,
        "20 bytes at 80 bps"
    );
    run(&sc)
}

/// uan-energy-model-test.cc's set-up: a node 500 m below a gateway sends a 17-byte packet
/// every 10 s from t = 0 for 25 s, with `channel` lines added.
fn gateway_and_node(tag: &str, channel: &str) -> (shoal::metrics::Summary, shoal::metrics::MemorySink) {
    let nodes = "[[0.0, 0.0, 0.0], [0.0, 0.0, 500.0]]";
    uan(tag, nodes, &[(0.0, 1), (10.0, 1), (20.0, 1)], 25.0, channel, 1)
}

/// uan-test.cc's DoOnePhyTest: node 0 listens at x = 50 m, node 1 at x = 0 sends at t1,
/// node 2 at x = 100 m at t2 (FSK 80 bps at 10 kHz, 4 kHz band); the bytes node 0 receives.
fn bytes_received(t1: f64, t2: f64) -> usize {
    let nodes = "[[50.0, 50.0, 50.0], [0.0, 50.0, 50.0], [100.0, 50.0, 50.0]]";
    let tag = format!("ns3-phy-{}", (t2 * 1000.0) as u64);
    let (_, sink) = uan(&tag, nodes, &[(t1, 1), (t2, 2)], 20.0, "frequency_khz = 10.0", 1);
    17 * sink.deliveries.iter().filter(|d| d.to == 0).count()
}

#[test]
fn ns3_phy_two_disjoint_packets_are_both_received() {
    // "Should have received 34 bytes from 2 disjoint packets": 1.0333–3.0333 s, then 3.0343 s on.
    assert_eq!(bytes_received(1.0, 3.001), 34);
}

#[test]
fn ns3_phy_overlapping_packets_are_both_lost() {
    // "Expected collision resulting in loss of both packets": the second arrives at 3.0233 s.
    assert_eq!(bytes_received(1.0, 2.99), 0);
}

#[test]
fn ns3_energy_of_a_sender_and_a_gateway() {
    // AcousticModemEnergyTestCase: a node 500 m below a gateway sends a 17-byte packet every
    // 10 s from t = 0 for 25 s; both at the defaults (TxPowerW 50, Rx and Idle 0.158 W).
    // Gateway: 0.158 × 2 s × 3 + 0.158 × (25 − 6) s; node: 50 × 6 + 0.158 × 19 (ns-3's
    // computed1 and computed2, tolerance 1e-5).
    let (summary, sink) = gateway_and_node("ns3-energy", "");
    assert_eq!(sink.deliveries.iter().filter(|d| d.to == 0).count(), 3);
    let (gateway, node) = (&sink.energy[0], &sink.energy[1]);
    assert!(
        (gateway.energy_j - (0.158 * 2.0 * 3.0 + 0.158 * 19.0)).abs() < 1e-5,
        "{gateway:?}"
    );
    assert!(
        (node.energy_j - (50.0 * 2.0 * 3.0 + 0.158 * 19.0)).abs() < 1e-5,
        "{node:?}"
    );
    assert_eq!((gateway.rx_s, node.tx_s), (6.0, 6.0));
    assert!((summary.energy_total_j - gateway.energy_j - node.energy_j).abs() < 1e-9);
    // 3 payloads of 136 bits delivered.
    assert!((summary.energy_per_delivered_bit_j - summary.energy_total_j / 408.0).abs() < 1e-12);
}

#[test]
fn ns3_energy_an_empty_battery_is_depleted_at_once() {
    // AcousticModemEnergyDepletionTestCase: a 0 J source calls the depletion callback once;
    // nothing is sent.
    let nodes = "[[0.0, 0.0, 0.0], [0.0, 0.0, 500.0]]";
    let (summary, sink) = uan(
        "ns3-depleted",
        nodes,
        &[(0.0, 1), (10.0, 1)],
        25.0,
        "battery_j = 0.0",
        1,
    );
    for e in &sink.energy {
        assert_eq!((e.depleted_s, e.energy_j, e.tx_s), (0.0, 0.0, 0.0), "{e:?}");
    }
    assert_eq!(summary.packets_delivered, 0);
}

#[test]
fn a_battery_that_runs_out_stops_the_modem_and_the_run_goes_on() {
    // 120 J: the sender's first two packets (2 × 100 J at 50 W) cannot both be paid for; it
    // runs out 1.4 s into the second (100 J + 0.158 W × 8 s idle + 50 W × 1.37472 s), so only
    // the first reaches the gateway and the third is never sent.
    let (summary, sink) = gateway_and_node("ns3-battery", "battery_j = 120.0");
    let node = &sink.energy[1];
    let expect = 10.0 + (120.0 - 100.0 - 0.158 * 8.0) / 50.0;
    assert!(
        (node.depleted_s - expect).abs() < 1e-8,
        "{node:?}, expected {expect}"
    );
    assert!((node.energy_j - 120.0).abs() < 1e-6, "{node:?}");
    assert_eq!(sink.deliveries.iter().filter(|d| d.to == 0).count(), 1);
    // The second packet, cut off at depletion, is lost to it at the gateway (lost_depleted).
    assert_eq!(summary.lost[Cause::Depleted], 1);
    // The gateway lives on (0.158 W × 25 s < 120 J) and the run reaches its end.
    assert!(sink.energy[0].depleted_s.is_nan());
    assert_eq!(summary.status, shoal::metrics::RunStatus::Ok);
}

/// docs/network.md's tables, from the modem files and from runs.
#[test]
fn network_doc_is_current() {
    let path = super::repo().join("docs/network.md");
    let text = read(&path);
    let now = super::readme::with_block(&text, "modems", &modems_block());
    let now = super::readme::with_block(&now, "battery", &battery_block());
    let now = super::readme::with_block(&now, "ns3-tests", &ns3_block());
    let now = super::readme::with_block(&now, "umodem", &umodem_block());
    super::readme::bless_or_compare(&path, &text, &now);
}

/// One row per bundled modem: its figures as its file states them, and its `# Source:` line.
fn modems_block() -> String {
    let mut rows = vec![
        "| `modem` | bit rate | centre, band | source level | Tx / Rx / idle / sleep | preamble | source (the file's comment says more) |".to_string(),
        "|---|---|---|---|---|---|---|".to_string(),
    ];
    for (name, text) in shoal::scenario::modem::BUNDLED {
        let value = |key: &str| {
            text.lines()
                .find_map(|l| l.strip_prefix(&format!("{key} = ")))
                .map(|v| v.trim().trim_matches('"').to_string())
        };
        let num = |key: &str| {
            value(key)
                .map(|v| v.trim_end_matches(".0").to_string())
                .unwrap_or("—".into())
        };
        let source = text
            .lines()
            .find_map(|l| l.strip_prefix("# Source: "))
            .expect("a modem file names its source")
            .trim_end_matches('.');
        rows.push(format!(
            "| `{name}` | {} bps {} | {} kHz, {} kHz | {} | {} / {} / {} / {} W | {} s | {} |",
            num("bitrate_bps"),
            value("modulation").unwrap_or_default().to_uppercase(),
            num("frequency_khz"),
            num("bandwidth_khz"),
            value("source_level_db").map_or("—".into(), |_| format!("{} dB", num("source_level_db"))),
            num("tx_power_w"),
            num("rx_power_w"),
            num("idle_power_w"),
            num("sleep_power_w"),
            num("preamble_s"),
            source,
        ));
    }
    rows.join("\n") + "\n"
}

fn battery_block() -> String {
    let sc = super::scenario("battery-formation.toml", &[]);
    let (s, sink) = run(&sc);
    let depleted: Vec<f64> = sink.energy.iter().map(|e| e.depleted_s).collect();
    let lo = depleted.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = depleted.iter().cloned().fold(0.0, f64::max);
    let full = super::scenario("battery-formation.toml", &["channel.battery_j=1e9"]);
    let (f, _) = run(&full);
    format!(
        "| seed 1, 300 s | 400 J batteries | batteries that last |\n|---|---|---|\n\
         | modems run out at | {lo:.1}–{hi:.1} s | never |\n\
         | receptions delivered | {} | {} |\n\
         | lost to depletion (`lost_depleted`) | {} | {} |\n\
         | energy, all modems (`energy_total_j`) | {:.0} J | {:.0} J |\n\
         | formation error at the end | {:.2} m | {:.2} m |\n",
        s.packets_delivered,
        f.packets_delivered,
        s.lost[Cause::Depleted],
        f.lost[Cause::Depleted],
        s.energy_total_j,
        f.energy_total_j,
        s.formation_error_final_m,
        f.formation_error_final_m,
    )
}

fn ns3_block() -> String {
    let (_, sink) = gateway_and_node("ns3-doc-energy", "");
    let (gateway, node) = (sink.energy[0].energy_j, sink.energy[1].energy_j);
    format!(
        "| ns-3 test (file) | set-up | ns-3 asserts | shoal |\n|---|---|---|---|\n\
         | UanTest, no collision (uan-test.cc) | sends at 1.0 s (x = 0) and 3.001 s (x = 100 m), receiver at x = 50 m | 34 bytes | {} bytes |\n\
         | UanTest, collision (uan-test.cc) | sends at 1.0 s and 2.99 s | 0 bytes | {} bytes |\n\
         | AcousticModemEnergyTestCase (uan-energy-model-test.cc) | a node 500 m below a gateway sends 17 bytes every 10 s for 25 s | gateway 0.158 × 6 + 0.158 × 19 = 3.95 J; node 50 × 6 + 0.158 × 19 = 303.002 J | {gateway:.6} J; {node:.6} J |\n\
         | AcousticModemEnergyDepletionTestCase | a 0 J source | depletion callback once | `depleted_s` = 0, nothing sent |\n",
        bytes_received(1.0, 3.001),
        bytes_received(1.0, 2.99),
    )
}

/// Two nodes 45 m apart (30 ms) under UanMacCw's rules (`mac = "cw"`: CW 10, 20 ms slots)
/// sending 2 s packets due at `sends`: the summary, and each delivery's (sender, send time).
fn cw(tag: &str, sends: &[(f64, u32)], seed: u64) -> (shoal::metrics::Summary, Vec<(usize, f64)>) {
    let nodes = "[[0.0, 0.0, 10.0], [45.0, 0.0, 10.0]]";
    let (s, sink) = uan(
        tag,
        nodes,
        sends,
        20.0,
        "mac = \"cw\"\nfrequency_khz = 10.0",
        seed,
    );
    let mut sent: Vec<(usize, f64)> = sink.deliveries.iter().map(|d| (d.from, d.sent_s)).collect();
    sent.sort_by(|a, b| a.partial_cmp(b).unwrap());
    (s, sent)
}

#[test]
fn cw_sends_at_once_on_a_clear_channel_and_backs_off_whole_slots_of_clear_channel_on_a_busy_one() {
    let mut slots_seen = std::collections::BTreeSet::new();
    for seed in 1..=40 {
        // Node 0 sends at 0 s; node 1's packet is due at 1 s, while node 0's is in the air
        // at node 1 (0.03–2.03 s): it waits until 2.03 s, then k × 20 ms of clear channel.
        let (s, sent) = cw("cw-busy", &[(0.0, 0), (1.0, 1)], seed);
        assert_eq!(sent[0], (0, 0.0), "due on a clear channel: sent at once");
        let (from, t) = sent[1];
        assert_eq!(from, 1);
        let k = (t - 2.03) / 0.02;
        assert!(
            k > -1e-6 && (k - k.round()).abs() < 1e-6 && k.round() < 10.0,
            "seed {seed}: sent at {t}"
        );
        slots_seen.insert(k.round() as u32);
        assert_eq!(
            (s.packets_delivered, s.lost[Cause::Collision], s.mac_dropped),
            (2, 0, 0)
        );
    }
    assert!(
        slots_seen.len() >= 8,
        "the draws cover the window: {slots_seen:?}"
    );
}

#[test]
fn cw_drops_a_packet_due_while_another_waits() {
    // Node 1's packets are due at 1.0 s and 1.5 s, both while node 0's is in the air: the
    // second is refused (summary.csv's mac_dropped), as UanMacCw::Enqueue refuses it.
    let (s, sent) = cw("cw-drop", &[(0.0, 0), (1.0, 1), (1.5, 1)], 3);
    assert_eq!(s.mac_dropped, 1);
    assert_eq!(sent.iter().filter(|(f, _)| *f == 1).count(), 1);
}

/// The Micro-Modem PER as shoal computes it, beside ns-3's formula with its fixed 288.
fn umodem_block() -> String {
    use shoal::acoustic::propagation::{umodem_bit_error, umodem_per};
    let ns3 = |db: f64, n: i32| {
        let pb = umodem_bit_error(db);
        1.0 - (1.0 - pb).powi(n) - 288.0 * pb * (1.0 - pb).powi(n - 1)
    };
    let mut rows = vec![
        "| SINR | P_b | 160 bits: shoal / ns-3 | 280 bits | 1000 bits | 8000 bits |".to_string(),
        "|---|---|---|---|---|---|".to_string(),
    ];
    for db in [7.0, 8.0, 9.0, 9.5] {
        let cells: Vec<String> = [160, 280, 1000, 8000]
            .iter()
            .map(|&n| format!("{:.4} / {:.4}", umodem_per(db, n as u32), ns3(db, n).min(1.0)))
            .collect();
        rows.push(format!(
            "| {db} dB | {:.2e} | {} |",
            umodem_bit_error(db),
            cells.join(" | ")
        ));
    }
    rows.join("\n") + "\n"
}

#[test]
fn the_micro_modem_receiver_decodes_what_the_threshold_receiver_does_far_above_10_db() {
    // At the ideal channel's SINR the Micro-Modem's PER is 0: the same receptions as the
    // threshold receiver (and, acquiring at 10 dB, the same collision in the 2.99 s case).
    let threshold = run(&super::scenario("ns3-uan-test.toml", &[])).0;
    let umodem = run(&super::scenario(
        "ns3-uan-test.toml",
        &["channel.receiver=umodem"],
    ))
    .0;
    assert_eq!(umodem.packets_delivered, threshold.packets_delivered);
    assert_eq!(umodem.lost, threshold.lost);
}
