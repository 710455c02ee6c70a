#!/usr/bin/env bash
# Regenerates the table in results/channel/README.md: the paper's formation
# (scenarios/paper-formation.toml, seed 1) under each bundled channel model.
# Usage: bash results/channel/table.sh   (from the repository root)
set -euo pipefail
shoal() { cargo run --quiet --release -- "$@"; }
out="$(mktemp -d)"
printf '| channel | extra | pdr | formation error at 300 s (m) | settle time (s) | closest approach (m) | collisions | losses: range / channel / collision / half-duplex |\n'
printf '|---|---|---|---|---|---|---|---|\n'
row() {
  local ch="$1"; shift
  shoal run scenarios/paper-formation.toml --out "$out/r" --set "channel.file=../channel-models/$ch.toml" "$@" >/dev/null
  awk -F, -v ch="$ch" -v extra="${*:-}" 'NR==1 {for (i=1;i<=NF;i++) c[$i]=i; next}
    {printf "| %s | %s | %.3f | %.3f | %s | %.2f | %s | %s / %s / %s / %s |\n", ch, extra, $c["pdr"],
      $c["formation_error_final_m"], $c["settle_time_s"], $c["min_separation_m"], $c["collisions"],
      $c["lost_range"], $c["lost_channel"], $c["lost_collision"], $c["lost_half_duplex"]}' "$out/r/summary.csv"
}
row ideal
row bernoulli
row bernoulli --set controller.period_s=0.1
row bernoulli --set controller.avoidance_input=measured
row gilbert-elliott
row snr-threshold
row snr-tdma
row snr-ber
rm -rf "$out"
