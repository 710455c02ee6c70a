#!/usr/bin/env bash
# `shoal view` tested: the viewer script's own tests (node --test viewer/tests), then its pages
# in a real browser, Debian's chromium driven by Playwright for Python (scripts/viewer/
# browser_test.py, pinned in scripts/viewer/requirements.txt; Playwright never downloads a
# browser here). Installs nodejs and chromium with apt-get when missing (as root, as on a CI
# machine). `.ci/run` calls it; the screenshots land in SCREENSHOTS.
#
#   SHOAL_BIN=target/release/shoal PYTHON=venv/bin/python bash scripts/viewer/browser-ci.sh SCREENSHOTS [--write]
set -euo pipefail
cd "$(dirname "$0")/../.."
shots="${1:?a folder for the screenshots}"
shift
bin="$(realpath "${SHOAL_BIN:-${CARGO_TARGET_DIR:-target}/release/shoal}")"
py="${PYTHON:-python3}"

need() {
  local cmd=$1 package=$2
  command -v "$cmd" >/dev/null && return
  [ "$(id -u)" = 0 ] || { echo "needs $package (apt-get install $package)" >&2; exit 1; }
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q --no-install-recommends "$package" >/dev/null 2>&1 \
    || { apt-get update -q >/dev/null && apt-get install -y -q --no-install-recommends "$package" >/dev/null; }
}
need node nodejs
need chromium chromium

node --test viewer/tests
"$py" -m pip install -q --disable-pip-version-check -r scripts/viewer/requirements.txt
"$py" scripts/viewer/browser_test.py --bin "$bin" --chromium "$(command -v chromium)" "$shots" "$@"
