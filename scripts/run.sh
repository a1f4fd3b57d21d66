#!/usr/bin/env bash
# The main job (README quick start): sets up, builds, and runs one episode of the paper's
# standard scenario, printing its interpretable trace. Extra arguments go to `fras run`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "${FRAS_JOBS:-$(nproc)}"
exec ./build/release/apps/fras/fras run --scenario standard --seed 1 "$@"
