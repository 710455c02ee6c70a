//! What each key does (docs/keys.md, `shoal keys`): one line a key, in the order of the
//! reference.

/// What each key does, in a sentence or two. A key read by the code but missing here, or
/// listed here but read nowhere, fails `tests/it/keys.rs`.
#[rustfmt::skip]
pub const ABOUT: &[(&str, &str)] = &[
    // Top level
    ("name", "The scenario's name: written into the manifest and the default output folder."),
    ("seed", "The run's seed: every random draw (loss, noise, jitter, placement) comes from it; same scenario and seed, byte-identical outputs."),
    ("duration_s", "Simulated time the run lasts (whole physics steps)."),
    // [physics]
    ("physics.dt_s", "Step of the RK4 integration of every hull and of the estimator (Eq. 16)."),
    // [output]
    ("output.sample_period_s", "Interval between rows of timeseries.csv and topology.csv."),
    ("output.timeseries_agents", "Write timeseries.csv rows for the first this many agents only (large swarms)."),
    ("output.links", "Write links.csv (every link's deliveries and losses)."),
    ("output.transmissions", "Write transmissions.csv (one row per packet sent)."),
    ("output.receptions", "Write receptions.csv (one row per arrival at a receiver, with its SNR, outcome and delay spread)."),
    ("output.lambda2_max_agents", "Compute the algebraic connectivity λ₂ in topology.csv only up to this many agents (its cost grows as n³)."),
    // [vehicle]
    ("vehicle.model", "Hull of every vehicle: a 3-DOF model (BlueROV2, CyberShip II, REMUS 100; parameters in core/src/vehicle) or a double integrator."),
    ("vehicle.max_force_n", "Thrust saturation of a 3-DOF hull (default: the model's own)."),
    ("vehicle.max_accel_mps2", "Acceleration saturation of the double integrator."),
    ("vehicle.heading_hold", "A 3-DOF hull holds its heading instead of turning toward its commanded force."),
    ("vehicle.heave", "Depth is a state: each vehicle's depth autopilot follows the depth its controller commands (consensus depth of its neighbours; the leader's reference), and points, offsets and slots may carry a depth (`[x, y, depth]`). Off: every vehicle keeps its depth, as in the paper."),
    ("vehicle.heave_time_constant_s", "Time constant T of the first-order depth response, ż = clamp((z_c − z)/T, ±max_depth_rate_mps) (default: the model's own, core/src/vehicle/heave.rs)."),
    ("vehicle.max_depth_rate_mps", "Fastest climb or dive (default: the model's own)."),
    ("vehicle.min_depth_m", "Shallowest depth a vehicle is commanded to."),
    ("vehicle.max_depth_m", "Deepest depth a vehicle is commanded to (default: the model's rating); above the channel's sea floor."),
    // [leader]
    ("leader.name", "The leader's name in the outputs."),
    ("leader.start", "The leader's start position (x, y)."),
    ("leader.heading_rad", "The leader's initial heading."),
    ("leader.depth_m", "The leader's depth (constant; used by the ocean's rays)."),
    ("leader.reference", "The leader's reference: a straight `line` to `destination`, `waypoints`, a `sinusoid` (`velocity`, `amplitude_m`, `period_s`), or, for vehicles that move in depth, a `helix` (`centre`, `period_s`, `depth_rate_mps`)."),
    ("leader.destination", "End of the leader's line (with `reference = \"line\"`): the formation's goal."),
    ("leader.waypoints", "Points after the start the leader visits in order (with `reference = \"waypoints\"`)."),
    ("leader.speed_mps", "The leader's cruise speed along a line or waypoints."),
    ("leader.velocity", "Mean velocity of the sinusoid reference (with `reference = \"sinusoid\"`)."),
    ("leader.amplitude_m", "Amplitude of the sinusoid reference, across its velocity."),
    ("leader.period_s", "Period of the sinusoid reference, or one turn of the helix."),
    ("leader.centre", "Centre of a `helix` reference: the leader turns around it through `leader.start` (the radius is their distance)."),
    ("leader.depth_rate_mps", "A `helix` reference's dive rate from `leader.depth_m` (negative: it climbs)."),
    ("leader.altitude_m", "The leader follows the terrain at this height above the sea floor under its reference instead of the reference's depth (vehicles that move in depth, over a bathymetry)."),
    ("leader.kp", "Position gain of the leader's tracking of its reference."),
    ("leader.kd", "Velocity gain of the leader's tracking of its reference."),
    ("leader.control_period_s", "Interval between the leader's control updates."),
    ("leader.virtual", "The leader is a reference point only: no hull, no collisions."),
    // [[followers]]
    ("followers", "One table per follower, in order: AUV1 is the first."),
    ("followers[].name", "The follower's name in the outputs (default: AUV1, AUV2, … by position)."),
    ("followers[].start", "The follower's start position (x, y)."),
    ("followers[].slot", "Where the follower should be when the leader's reference ends (its offset is slot − destination)."),
    ("followers[].offset", "The follower's formation offset from the leader, d_k of Eq. 24 (instead of `slot`)."),
    ("followers[].heading_rad", "The follower's initial heading."),
    ("followers[].depth_m", "The follower's depth (constant; used by the ocean's rays)."),
    // [swarm]
    ("swarm.followers", "Instead of [[followers]]: this many followers on a square lattice around the leader, nearest first."),
    ("swarm.spacing_m", "Spacing of the swarm's lattice (start positions and formation offsets)."),
    ("swarm.jitter_m", "Uniform random displacement of each swarm start, up to this much in x and y (stream `swarm-placement`)."),
    ("placement.jitter_m", "Uniform random displacement of each `[[followers]]` start, up to this much in x and y, drawn from the run's seed (stream `placement-jitter`): seed studies that vary the starts; 0 keeps them as written."),
    ("swarm.depth_m", "Depths of the swarm's agents, uniform in [low, high] (stream `swarm-depth`)."),
    // [nodes]
    ("nodes.count", "A network-only run: this many static nodes, no vehicles or control (the ns-3 comparison's workloads)."),
    ("nodes.area_m", "Width and height of the rectangle the nodes are placed in, uniformly."),
    ("nodes.depth_m", "Depths of the nodes, uniform in [low, high]."),
    ("nodes.positions", "Fixed node positions instead of random placement: `[[x, y, depth], ...]`, one per node (`count` may be left out)."),
    // [traffic]
    ("traffic.pattern", "When agents send: `beacons` (every `beacon.period_s` ± `jitter_s`), `poisson` (exponential gaps of mean 1 / `rate_hz`) or `file` (the schedule `traffic.file`; the default when it is set)."),
    ("traffic.rate_hz", "Poisson traffic: each agent's mean sends per second."),
    ("traffic.file", "A send schedule, relative to the file naming it: a CSV with the columns `t_s`, `agent`, `bits` (transmissions.csv's, whose other columns are ignored; `bits` on the air, the same in every row), so a run replays another's traffic."),
    // [formation]
    ("formation.scale", "Multiplies every follower's formation offset."),
    // [topology]
    ("topology.file", "A topology file (topologies/) whose keys sit under [topology]; the scenario's own keys take precedence."),
    ("topology.name", "The topology's name in the manifest."),
    ("topology.generator", "The designed follower graph: `explicit` (`edges`), or a generated `ring`, `star`, `line` or `complete` graph (default: `explicit` when `edges` is given, else `complete`)."),
    ("topology.followers", "How many followers the topology file is written for; a scenario with another count is refused."),
    ("topology.edges", "The designed graph's undirected edges between followers, by number (with `generator = \"explicit\"`)."),
    ("topology.pinned", "Followers that hear the leader directly (b_k = 1 in H = L + B)."),
    ("topology.policy", "How the graph switches: `fixed` (designed edges, while data is fresh), `range` (any pair in reach), `hysteresis` (on within `pi_on_m`, off beyond `pi_off_m`) or `knn` (the `k` nearest)."),
    ("topology.timeout_s", "A neighbour's data older than this is not used (every policy)."),
    ("topology.pi_on_m", "Hysteresis policy: a link switches on within this distance (π_kl)."),
    ("topology.pi_off_m", "Hysteresis policy: a link switches off beyond this distance."),
    ("topology.k", "k-nearest policy: how many nearest neighbours each follower uses."),
    // [channel]
    ("channel.file", "A channel model file (channel-models/) whose keys sit under [channel]; the scenario's own keys take precedence."),
    ("channel.name", "The channel's name in the manifest."),
    ("channel.propagation", "`thorp`: straight paths with spherical/practical spreading and Thorp absorption; `rays`: Gaussian-beam rays through `[channel.ocean]` (needs `loss = \"snr\"`); `ideal`: no transmission loss at any distance, delay = distance / c (ns-3's UanPropModelIdeal, for its tests)."),
    ("channel.range_m", "Hard reach: no arrival beyond this distance (none: the power model decides)."),
    ("channel.modem", "A modem file: a name in channel-models/modems/ (compiled in) or a path ending .toml (relative to the file naming it); its keys (bitrate, band, source level, modulation, preamble, power by state) become the defaults of those `channel` keys."),
    ("channel.loss", "What loses packets: `none`, `bernoulli` (`p`), `gilbert-elliott` (two-state Markov chain per link) or `snr` (the power model: source level, spreading, absorption, noise)."),
    ("channel.p", "Bernoulli loss: probability that a packet is lost."),
    ("channel.p_gb", "Gilbert–Elliott: probability of going from the good to the bad state at a packet."),
    ("channel.p_bg", "Gilbert–Elliott: probability of going from the bad to the good state at a packet."),
    ("channel.loss_good", "Gilbert–Elliott: loss probability in the good state."),
    ("channel.loss_bad", "Gilbert–Elliott: loss probability in the bad state."),
    ("channel.receiver", "SNR loss: `threshold` (acquisition and decoding thresholds, as ns-3's UAN threshold PHY), `ber` (packet error from the modulation's bit error rate) or `umodem` (the WHOI Micro-Modem's coded FH-FSK after acquisition, ns-3's UanPhyPerUmodem with its single-error term corrected)."),
    ("channel.acquisition_db", "Threshold receiver: SNR a packet needs to be acquired."),
    ("channel.decoding_db", "Threshold receiver: SINR a packet needs throughout to be decoded."),
    ("channel.modulation", "The modulation, whose bit error rate the BER receiver applies (default: the modem's, else BFSK)."),
    ("channel.source_level_db", "Source level, dB re 1 µPa at 1 m (default: the modem's)."),
    ("channel.frequency_khz", "Carrier frequency: absorption and noise are taken there (default: the modem's)."),
    ("channel.bandwidth_khz", "Receiver bandwidth the noise is integrated over (default: the modem's)."),
    ("channel.spreading_k", "Spreading exponent k of 10·k·log₁₀ r: 1 cylindrical, 1.5 practical, 2 spherical (Thorp propagation)."),
    ("channel.wind_mps", "Wind speed of the ambient noise model (Wenz curves as in Stojanovic 2007)."),
    ("channel.shipping", "Shipping activity of the ambient noise model, 0 to 1."),
    ("channel.capture", "A packet being received survives a later, weaker one (capture); off: any overlap above the threshold destroys both."),
    ("channel.cull_snr_db", "Arrivals below this SNR are not simulated at all (they could neither be received nor interfere measurably)."),
    ("channel.culling", "Skip pairs beyond the largest distance at which an arrival could matter (cull_snr_db); off: every pair is simulated."),
    ("channel.fading", "Small-scale fading of each arrival's power: `none`, `rayleigh`, or `rician` (`rician_k`)."),
    ("channel.rician_k", "Rician K factor: power of the steady path over the scattered ones."),
    ("channel.mac", "Medium access: `none` (no framing, no half-duplex), `aloha` (send at once), `tdma` (each agent its slot) or `cw` (carrier sense with a contention window, as ns-3's UanMacCw)."),
    ("channel.tdma_slot_s", "TDMA: length of one slot."),
    ("channel.cw_slots", "CW: the contention window, in slots: a packet due on a busy channel waits a uniform whole number of slots in [0, cw) of clear channel (ns-3's CW)."),
    ("channel.cw_slot_s", "CW: the back-off slot (ns-3's SlotTime)."),
    ("channel.tdma_slots", "TDMA: slots in a frame (default: the number of agents)."),
    ("channel.half_duplex", "A modem cannot receive while it sends (default: true with a MAC)."),
    ("channel.sound_speed", "Sound speed of straight paths: `constant` (`sound_speed_mps`) or Mackenzie (1981) at the path's mean depth (`temperature_c`, `salinity_psu`)."),
    ("channel.sound_speed_mps", "The constant sound speed: a delay is distance / c."),
    ("channel.temperature_c", "Water temperature for the Mackenzie sound speed."),
    ("channel.salinity_psu", "Salinity for the Mackenzie sound speed."),
    ("channel.bitrate_bps", "Bit rate of every modem: a packet's airtime is its bits / bitrate (default: the modem's, else 1000)."),
    ("channel.preamble_s", "Airtime added to every packet before its bits."),
    ("channel.mac_header_bits", "Bits added to every packet by the MAC (default: 24, ns-3's UanHeaderCommon, with a MAC; 0 without)."),
    ("channel.tx_power_w", "Power the modem draws while transmitting (default: the modem's, else ns-3's 50 W)."),
    ("channel.rx_power_w", "Power while receiving a packet it is locked on (default: the modem's, else ns-3's 0.158 W)."),
    ("channel.idle_power_w", "Power while listening with nothing locked (default: the modem's, else ns-3's 0.158 W)."),
    ("channel.sleep_power_w", "Power while asleep (default: the modem's, else ns-3's 0.0058 W)."),
    ("channel.battery_j", "Every modem's battery: when a modem has used this much it stops (sends and hears nothing), the time goes to agents.csv's depleted_s, and the run goes on (default: none, never runs out)."),
    // [channel.ocean]
    ("channel.ocean.depth_m", "Water depth: the seabed is flat at this depth, or, under a `bathymetry`, its deepest point (the profile reaches down to it)."),
    ("channel.ocean.bathymetry", "The seabed where it is not flat at `depth_m`: a section `[[range_m, depth_m], ...]` (ranges increasing from 0, depth linear between points as Bellhop's 'L', flat beyond the last; `shoal tl` traces it from its source, a run lays it along the x axis from x = 0), or the name of a CSV grid with columns `x_m, y_m, depth_m` (regular, bilinear between nodes, its edge continuing beyond it; relative to the file that names it), over which a run traces each link in the vertical plane between its vehicles. Each bounce reflects about the local slope; every vehicle must start above the seabed under it."),
    ("channel.ocean.sound_speed", "The sound-speed profile, required unless `profiles` gives the water per range (default: none): `[[depth m, m/s], ...]`, `[[depth m, °C, psu], ...]` (Mackenzie 1981), or `\"munk\"` (the canonical Munk profile); from depth 0 to `depth_m`."),
    ("channel.ocean.profiles", "Water that changes with range, instead of `sound_speed`: one table per profile, in order of range, each a `sound_speed` and either a `range_m` (c linear in range between two profiles at every depth, as Bellhop's 'Q', the first's before it and the last's beyond; `shoal tl` traces it from its source, a run lays it along the x axis from x = 0, as a section bathymetry) or a point `x_m, y_m` in a run's plane (the water at a point is the profiles' inverse-distance blend, weights 1/d²; `shoal tl` needs --from and --bearing), all entries alike."),
    ("channel.ocean.profiles[].range_m", "The profile's range from the source (in a run, its x), increasing from one profile to the next."),
    ("channel.ocean.profiles[].x_m", "Where the profile was taken in a run's plane (x), instead of `range_m`."),
    ("channel.ocean.profiles[].y_m", "Where the profile was taken in a run's plane (y), with `x_m`; two profiles at one point are refused."),
    ("channel.ocean.profiles[].sound_speed", "The profile at that range, in any form `sound_speed` takes, from depth 0 to `depth_m`."),
    ("channel.ocean.surface", "The sea surface: a pressure-release (`vacuum`) boundary."),
    ("channel.ocean.bottom", "A seabed without fluid parameters: `rigid` or `vacuum`."),
    ("channel.ocean.bottom.sound_speed_mps", "Fluid seabed: its sound speed (Rayleigh reflection coefficient)."),
    ("channel.ocean.bottom.density_kg_m3", "Fluid seabed: its density."),
    ("channel.ocean.bottom.attenuation_db_per_wavelength", "Fluid seabed: its attenuation."),
    // [beacon]
    ("beacon.period_s", "Interval between an agent's beacons (its estimate and velocity)."),
    ("beacon.jitter_s", "Each interval is shortened by a uniform random amount up to this (below the period)."),
    ("beacon.bits", "Size of a beacon's payload."),
    // [estimator]
    ("estimator.gain", "The estimator's gain i0 of Eq. 16 (`shoal check` gives its stability bound)."),
    ("estimator.noise_m", "Standard deviation of the noise on each relative position measurement, per axis."),
    ("estimator.initial_error_m", "Every agent's initial estimate is off by this much, in a random direction."),
    ("estimator.time_align", "Move a neighbour's data forward by its velocity × its age before use."),
    ("estimator.depth_noise_m", "Standard deviation of each depth reading (a pressure sensor), where vehicles move in depth."),
    // [controller]
    ("controller.kp", "Formation gain of Eq. 27 on the position error."),
    ("controller.gamma", "Formation gain γ of Eq. 27 on the velocity error."),
    ("controller.k_avoid", "Gain of the collision-avoidance potential (Eq. 26)."),
    ("controller.detection_radius_m", "R of Eq. 25: the avoidance potential acts within this distance (above `safe_distance_m`)."),
    ("controller.safe_distance_m", "r of Eq. 25: the distance at which the potential becomes infinite."),
    ("controller.avoidance_input", "Distances the avoidance uses: the `estimate`s or the `measured` relative positions."),
    ("controller.input", "The controller's output: an `acceleration` command mapped to thrust, or a `force` (the paper's Eq. 27 as a force)."),
    ("controller.period_s", "0: control runs when a message arrives; otherwise also every this many seconds."),
    // [consensus]
    ("consensus.finite_time", "Run the finite-time consensus of the paper's §4 on the followers' estimates."),
    ("consensus.start_s", "When the finite-time consensus starts."),
    ("consensus.round_s", "Interval between its rounds (default: two beacon periods)."),
    // [observer]
    ("observer.enabled", "Run the fixed-time leader observer (Theorem 3)."),
    ("observer.gamma", "Exponent γ of the fixed-time observer."),
    ("observer.beta", "Gains β₁, β₂ of the fixed-time observer."),
    ("observer.leader_accel_bound_mps2", "Bound on the leader's acceleration the observer's gains are made for."),
    ("observer.start", "Where each follower's leader estimate starts: `own` (its own position, at rest) or `offset` (the leader's true start plus `observer.initial_error_m`, in a direction of the follower's own)."),
    ("observer.initial_error_m", "With `observer.start = \"offset\"`: how far each follower's first leader estimate is from the leader's true start (Theorem 3: its convergence time is bounded by T0 whatever this is)."),
    ("observer.tolerance_m", "The observer has converged once its error stays below this (summary's convergence time)."),
    ("observer.use_for_control", "Followers control toward the observer's leader estimate instead of the received one."),
    // [metrics]
    ("metrics.settle_threshold_m", "The formation has settled once every slot error stays below this."),
    ("metrics.collision_distance_m", "Two agents closer than this count as a contact."),
    ("metrics.cost_q", "Weights (x, y) of the position error in the control cost J."),
    ("metrics.cost_f", "Weights (x, y) of the control effort in the control cost J."),
    // [planner]
    ("planner.kind", "Plan the followers' paths: Distributed Path Consensus (`dpc`), `independent` A*, or `prioritized` planning."),
    ("planner.cell_m", "Side of a cell of the planning grid."),
    ("planner.connectivity", "Moves on the grid: 4 (axis) or 8 (with diagonals)."),
    ("planner.wait_cost", "Cost of waiting one step in place."),
    ("planner.pi_m", "Communication constraint π: planned pairs stay within this distance (Eq. 31)."),
    ("planner.pi_margin_m", "Plans keep pairs within π minus this, so that following a plan keeps π (below `pi_m`)."),
    ("planner.pi", "What π is: `distance` (`planner.pi_m`, the paper's) or `channel` (a bound pair keeps a link whose mean SNR, through the rays of a flat-bottomed ocean or on straight lines, is at least `planner.pi_snr_db` at the plan's positions and depths)."),
    ("planner.pi_snr_db", "With `planner.pi = \"channel\"`: the mean SNR a bound pair's link must keep, dB."),
    ("planner.pi_margin_db", "With `planner.pi = \"channel\"`: plans keep the SNR this far above `pi_snr_db`, dB (as `pi_margin_m` for a distance)."),
    ("planner.depth_layers_m", "Depths the plans may use (increasing, within the vehicle's depth limits; needs `vehicle.heave = true`): DPC plans in (x, y, depth) with a step up or down between neighbouring layers costing their depth difference, and vehicles follow their plans' depths. Empty: plans in the plane (with π by the channel, at each vehicle's fixed depth)."),
    ("planner.pi_graph", "The pairs π binds: a `chain` of followers, the `designed` graph, or `connected` (a spanning tree of it)."),
    ("planner.r_safe_m", "Planned agents stay at least this far apart (default: `controller.safe_distance_m`)."),
    ("planner.max_iterations", "DPC: rounds of penalty updates before it falls back to joint planning."),
    ("planner.weight_step", "DPC: increase of a violated constraint's penalty weight per round (Eq. 33)."),
    ("planner.speed_mps", "Speed a plan assumes: one grid step per cell / speed seconds."),
    ("planner.round_period_s", "Interval between planning rounds during a run."),
    ("planner.plan_wait_s", "How long an agent's DPC turn may wait for the newest plans of the agents it is bound to by π (those made at their turns before its own), so that it does not answer a plan already replaced (default: half the round period; 0: never wait)."),
    ("planner.horizon_s", "How far ahead a round plans."),
    ("planner.margin_m", "The grid extends this far beyond the start and goal positions."),
    ("planner.obstacles", "Axis-aligned boxes no plan enters."),
    ("planner.plan_timeout_s", "Wall-clock limit of one planning round; a round over it is recorded as failed."),
    ("planner.on_arrival", "At its goal a follower `hold`s its cell or returns to `formation` control."),
    // [limits]
    ("limits.max_events", "A run whose estimated events exceed this is refused before it starts."),
    ("limits.max_memory_gb", "A run whose estimated memory exceeds this is refused before it starts."),
    // sweep files
    ("sweep:name", "The sweep's name: its output folder and manifest."),
    ("sweep:scenario", "The base scenario, relative to the sweep file."),
    ("sweep:replications", "Runs per point of the grid, each with its own seed."),
    ("sweep:master_seed", "Seed from which every run's seed is derived."),
    ("sweep:paired", "Replication k of every point gets the same seed (common random numbers): settings are compared run by run (paired tests) rather than as independent samples."),
    ("sweep:set", "`key=value` overrides applied to every run."),
    ("sweep:keep", "Output files each run keeps in its folder (summary.csv, timeseries.csv, topology.csv, links.csv, manifest.json); the sweep's runs.csv always has every run."),
    ("sweep:time_limit_s", "Wall-clock limit of one run (0: none); a run over it is recorded as failed with its reason."),
    ("sweep:axes", "One table per swept dimension; the runs are the product of the axes."),
    ("sweep:axes[].key", "The scenario key this axis sets."),
    ("sweep:axes[].keys", "Several keys stepping together (`values` is then a list of lists)."),
    ("sweep:axes[].values", "The axis' values, in order."),
    ("sweep:axes[].start", "First value of a numeric range (with `stop`, `step`)."),
    ("sweep:axes[].stop", "Last value of a numeric range (included when a whole number of steps away)."),
    ("sweep:axes[].step", "Step of a numeric range."),
];

/// Keys read only under one choice of another, and that choice: a file that sets one without
/// it is told so (`ErrorKind::NotApplicable`), not that the key is unknown. A key of the
/// reference not listed here needs "another choice of the keys beside it".
#[rustfmt::skip]
pub const NEEDS: &[(&str, &str)] = &[
    ("channel.p", "`channel.loss = \"bernoulli\"`"),
    ("channel.p_gb", "`channel.loss = \"gilbert-elliott\"`"),
    ("channel.p_bg", "`channel.loss = \"gilbert-elliott\"`"),
    ("channel.loss_good", "`channel.loss = \"gilbert-elliott\"`"),
    ("channel.loss_bad", "`channel.loss = \"gilbert-elliott\"`"),
    ("channel.receiver", "`channel.loss = \"snr\"`"),
    ("channel.acquisition_db", "`channel.loss = \"snr\"`"),
    ("channel.decoding_db", "`channel.loss = \"snr\"`"),
    ("channel.source_level_db", "`channel.loss = \"snr\"`"),
    ("channel.frequency_khz", "`channel.loss = \"snr\"`"),
    ("channel.bandwidth_khz", "`channel.loss = \"snr\"`"),
    ("channel.spreading_k", "`channel.loss = \"snr\"`"),
    ("channel.wind_mps", "`channel.loss = \"snr\"`"),
    ("channel.shipping", "`channel.loss = \"snr\"`"),
    ("channel.capture", "`channel.loss = \"snr\"`"),
    ("channel.cull_snr_db", "`channel.loss = \"snr\"`"),
    ("channel.fading", "`channel.loss = \"snr\"`"),
    ("channel.rician_k", "`channel.fading = \"rician\"` (and `channel.loss = \"snr\"`)"),
    ("channel.tdma_slots", "`channel.mac = \"tdma\"`"),
    ("channel.cw_slots", "`channel.mac = \"cw\"`"),
    ("channel.cw_slot_s", "`channel.mac = \"cw\"`"),
    ("channel.temperature_c", "`channel.sound_speed = \"mackenzie\"`"),
    ("channel.salinity_psu", "`channel.sound_speed = \"mackenzie\"`"),
    ("channel.sound_speed_mps", "`channel.sound_speed = \"constant\"`"),
    ("traffic.rate_hz", "`traffic.pattern = \"poisson\"`"),
    ("traffic.file", "`traffic.pattern = \"file\"`"),
];

/// The reference's name of a dotted key: an array of tables' index written `[]`
/// (`followers.2.start` → `followers[].start`).
pub fn reference_name(key: &str) -> String {
    let mut out = String::new();
    for part in key.split('.') {
        if !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()) {
            out.push_str("[]");
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(part);
        }
    }
    out
}

/// What a key of the reference that a file sets but its choices do not read needs, or
/// `None` for a key the reference does not have (a typo).
pub fn needs(key: &str) -> Option<String> {
    let name = reference_name(key);
    ABOUT.iter().any(|(k, _)| *k == name).then(|| {
        NEEDS.iter().find(|(k, _)| *k == name).map_or_else(
            || "another choice of the keys beside it".to_string(),
            |(_, n)| n.to_string(),
        )
    })
}
