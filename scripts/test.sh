#!/usr/bin/env bash
# The test command (README quick start, and .ci/run): sets up, builds, and runs the whole
# suite: format check, clang-tidy on the library (scripts/tidy.sh), the Release build's tests
# (unit, end-to-end, install/consumer), the unit tests again under AddressSanitizer +
# UndefinedBehaviorSanitizer, and a bounded run of every libFuzzer target (scripts/fuzz.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="${FRAS_JOBS:-$(nproc)}"
start=$(date +%s)
# Each phase's header carries the seconds since the start, so that a log gives the breakdown
# (BENCHMARKS.md, "CI time").
phase() { echo "== $1 (at $(($(date +%s) - start)) s)"; }

bash scripts/setup.sh
bash scripts/check-format.sh

phase "release build"
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
# clang-tidy costs about 2 CPU minutes on the unity files (BENCHMARKS.md, "CI time"); FRAS_TIDY=0 skips it.
if [[ "${FRAS_TIDY:-1}" != 0 ]]; then
  phase "clang-tidy"
  bash scripts/tidy.sh build/release
fi
phase "release tests"
ctest --preset release -j "$jobs"

phase "asan+ubsan build"
# The asan preset builds the unit tests only (target fras_unit_tests, line tables -g1): the fras
# executable, cli_test, benches and the Python module are built and run by the Release pass alone.
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
phase "asan+ubsan unit tests"
# Heavy physics suites (names ending in Slow) run in the Release pass only.
ctest --preset asan -j "$jobs" -E 'Slow\.'

# FRAS_FUZZ=0 skips the bounded fuzzing run.
if [[ "${FRAS_FUZZ:-1}" != 0 ]]; then
  phase "fuzz: each libFuzzer target ${FRAS_FUZZ_SECONDS:-30} s on its seed corpus (scripts/fuzz.sh)"
  FRAS_JOBS="$jobs" bash scripts/fuzz.sh
fi

echo "== all tests passed in $(( $(date +%s) - start )) s"
