#!/usr/bin/env bash
# Builds EECBS (Li, Ruml & Koenig, "EECBS: A Bounded-Suboptimal Search for Multi-Agent Path
# Finding", AAAI 2021), the MAPF solver results/planner compares DPC against, from a copy of
# its public source into ~/.cache/shoal-eecbs, and prints the binary's path. EECBS is run as
# an external program; nothing of it enters shoal (its licence is its own: license.md there).
#
#   git clone https://github.com/Jiaoyang-Li/EECBS ~/src/EECBS      # once, any copy will do
#   bin="$(bash scripts/eecbs/build.sh ~/src/EECBS)"
#   cargo build --profile dist && python3 scripts/planner-bench.py --eecbs "$bin"
#
# Needs cmake, a C++ compiler and Boost's program_options, filesystem and system libraries
# (Debian: cmake g++ libboost-program-options-dev libboost-filesystem-dev
# libboost-system-dev, installed with apt-get when missing and this runs as root).
set -euo pipefail
src="${1:?usage: scripts/eecbs/build.sh EECBS_SOURCE_DIR}"
[ -f "$src/CMakeLists.txt" ] || { echo "$src: no CMakeLists.txt (a copy of EECBS's repository?)" >&2; exit 2; }
cache="$HOME/.cache/shoal-eecbs"
if ! command -v cmake >/dev/null || [ ! -e /usr/include/boost/program_options.hpp ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    apt-get install -y -q --no-install-recommends cmake g++ libboost-program-options-dev \
      libboost-filesystem-dev libboost-system-dev >&2
  else
    echo "install cmake and Boost (program_options, filesystem, system) first" >&2
    exit 1
  fi
fi
rm -rf "$cache/build"
mkdir -p "$cache/build"
cmake -S "$src" -B "$cache/build" -DCMAKE_BUILD_TYPE=RELEASE >&2
cmake --build "$cache/build" -j "$(nproc)" >&2
cp "$cache/build/eecbs" "$cache/eecbs"
# Which EECBS (its commit when the copy is a git checkout), beside the binary for the tables.
git -C "$src" log -1 --format='commit %h of %cs' > "$cache/eecbs.source" 2>/dev/null \
  || echo "an unversioned copy" > "$cache/eecbs.source"
echo "EECBS: $(cat "$cache/eecbs.source")" >&2
echo "$cache/eecbs"
