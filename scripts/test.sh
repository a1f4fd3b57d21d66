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

bash scripts/setup.sh
bash scripts/check-format.sh

echo "== release build"
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
# clang-tidy costs about 4.5 CPU minutes (BENCHMARKS.md, "Build layering"); FRAS_TIDY=0 skips it.
if [[ "${FRAS_TIDY:-1}" != 0 ]]; then
  echo "== clang-tidy"
  bash scripts/tidy.sh build/release
fi
echo "== release tests"
ctest --preset release -j "$jobs"

echo "== asan+ubsan build"
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
echo "== asan+ubsan unit tests"
# Heavy physics suites (names ending in Slow) run in the Release pass only.
ctest --preset asan -j "$jobs" -E 'Slow\.'

# FRAS_FUZZ=0 skips the bounded fuzzing run.
if [[ "${FRAS_FUZZ:-1}" != 0 ]]; then
  echo "== fuzz: each libFuzzer target ${FRAS_FUZZ_SECONDS:-30} s on its seed corpus (scripts/fuzz.sh)"
  FRAS_JOBS="$jobs" bash scripts/fuzz.sh
fi

echo "== all tests passed in $(( $(date +%s) - start )) s"
