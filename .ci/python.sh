#!/usr/bin/env bash
# The Python package (docs/python.md): a fresh virtual environment, the package built in the root's
# CARGO_TARGET_DIR (the library itself is compiled again there, under the extension's features: see
# BENCHMARKS.md for what this step costs), and its tests, which compare it with target/release/unsatdem
# and execute the examples.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/py-venv
rm -rf "$venv"
python3 -m venv "$venv"
# maturin (the build backend, installed here so that the build reuses this environment) must be on PATH.
export PATH="$PWD/$venv/bin:$PATH"
"$venv/bin/pip" install -q --disable-pip-version-check maturin numpy pytest pandas matplotlib nbclient nbformat ipykernel
CARGO_TARGET_DIR="$PWD/target" "$venv/bin/pip" install -q --disable-pip-version-check --no-build-isolation ./python
cargo fmt --manifest-path python/Cargo.toml -- --check
"$venv/bin/pytest" -q python/tests
