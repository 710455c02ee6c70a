#!/usr/bin/env bash
# Runs one scenario once per row of overrides and prints a Markdown table of summary.csv
# columns: the tables in results/*/README.md are made with it.
#
#   bash results/table.sh SCENARIO "COLUMN..." < ROWS
#
# Each line of ROWS is a set of space-separated key=value overrides (--set) for one run; an
# empty line runs the scenario as it is. Run from the repository root.
set -euo pipefail
scenario="$1"
columns="$2"
cargo build --quiet --release ${SHOAL_FEATURES:+--features "$SHOAL_FEATURES"}
bin="${CARGO_TARGET_DIR:-target}/release/shoal"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
printf '| overrides |'; for c in $columns; do printf ' %s |' "$c"; done; printf '\n|---|'
for c in $columns; do printf -- '---|'; done; printf '\n'
while IFS= read -r line || [ -n "$line" ]; do
  args=()
  for kv in $line; do args+=(--set "$kv"); done
  "$bin" run "$scenario" --out "$out/r" "${args[@]}" >/dev/null
  awk -F, -v cols="$columns" -v label="${line:-(as bundled)}" '
    NR == 1 { for (i = 1; i <= NF; i++) idx[$i] = i; next }
    { n = split(cols, c, " "); printf "| %s |", label
      for (i = 1; i <= n; i++) { v = $idx[c[i]]; if (v ~ /^-?[0-9.]+$/ && v ~ /\./) v = sprintf("%.3f", v); printf " %s |", v }
      printf "\n" }' "$out/r/summary.csv"
done
