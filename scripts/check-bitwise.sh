#!/usr/bin/env bash
# Runs the demo (and, with --quick, the quick campaign) with the release build and compares every output
# file with the manifests in tests/data/bitwise/ (scripts/bitwise.py says what counts). Exits 1 if a file
# differs: a change that alters results on purpose regenerates the manifests and says why in its commit.
#   scripts/check-bitwise.sh            # the demo, about a minute on 2 cores
#   scripts/check-bitwise.sh --quick    # and the quick campaign, about 5 more minutes
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
# BITWISE_OUT=DIR keeps the outputs in DIR (CI renders the demo's reports from it); else a temporary folder.
if [ -n "${BITWISE_OUT:-}" ]; then
  out=$BITWISE_OUT
  rm -rf "$out"
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi
run() {
  local name=$1
  shift
  if ! ./target/release/unsatdem "$@" --out "$out/$name" >"$out/$name.log" 2>&1; then
    cat "$out/$name.log"
    exit 1
  fi
  echo "bitwise: $name"
  python3 scripts/bitwise.py compare "tests/data/bitwise/$name.sha256" "$out/$name"
}
run demo demo
if [ "${1:-}" = "--quick" ]; then
  run quick campaign campaigns/quick.toml
fi
