//! docs/planning.md's block on planning on the channel's reach in depth
//! (scenarios/dpc-channel-depth.toml), written by `SHOAL_BLESS=1 cargo test --release readme`.

use crate::readme::{plan_and_run, sig2};
use crate::scenario;

/// Layer sets of the table, by their label.
const LAYERS: [(&str, &str); 4] = [
    ("10, 90", "[10.0, 90.0]"),
    ("10, 50, 90", "[10.0, 50.0, 90.0]"),
    ("10, 30, …, 90 (5)", "[10.0, 30.0, 50.0, 70.0, 90.0]"),
    (
        "10, 20, …, 90 (9)",
        "[10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]",
    ),
];

/// Each planner's plan before launch and its run, and DPC's with more depth layers: what the
/// plan costs and how many of DPC's iterations it takes, and whether the run keeps π.
pub fn dpc_channel_block() -> String {
    use shoal::planner;
    let base = scenario("dpc-channel-depth.toml", &[]);
    let ps = base.planner.as_ref().expect("a planner");
    let mut text = format!(
        "| planner | depth layers, m | plan: sum of costs | makespan (steps) | DPC iterations | π violations (pair-steps) | run: π broken | slot error at {} s |\n\
         |---|---|---|---|---|---|---|---|\n",
        base.duration.as_secs_f64()
    );
    let rows = [("independent", LAYERS[1])]
        .into_iter()
        .chain(LAYERS.iter().map(|&l| ("dpc", l)));
    for (kind, (label, layers)) in rows {
        let set = [
            format!("planner.kind=\"{kind}\""),
            format!("planner.depth_layers_m={layers}"),
        ];
        let (job, p, v, s) = plan_and_run(&scenario(
            "dpc-channel-depth.toml",
            &[set[0].as_str(), set[1].as_str()],
        ));
        text += &format!(
            "| {kind} | {label} | {} m | {} | {} | {} | {} s | {} m |\n",
            sig2(planner::sum_of_costs(&job.map, &job.problem.moves, &p.paths) * job.map.cell_m),
            planner::makespan(&p.paths),
            p.iterations,
            v.values().map(|x| x.comm).sum::<u32>(),
            sig2(s.feature("pi_broken_s").unwrap()),
            sig2(s.formation_error_final_m),
        );
    }
    text + &format!(
        "\nπ: a mean SNR of {} dB on the designed graph's pairs; `cargo run --release -- plan\n\
         scenarios/dpc-channel-depth.toml --set planner.depth_layers_m='[…]'` makes the plan, `run` the\n\
         run. The time per plan against the number of layers is in the bench-planner table above\n\
         (`dpc_layers`).\n",
        ps.pi_snr_db
    )
}
