#!/usr/bin/env bash
# Runs the libFuzzer targets of fuzz/ on their seed corpora in fuzz/corpus/, two at a
# time: FRAS_FUZZ_SECONDS per target (default 30), or FRAS_FUZZ_RUNS inputs per target when set
# (the long runs of BENCHMARKS.md). New inputs go to build/fuzz/work/, never into the repository;
# a crash, leak or hang (an input over 10 s) fails the run and leaves the input as
# build/fuzz/crash-<target>-*. Usage: bash scripts/fuzz.sh [target ...] (default: all).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
seconds="${FRAS_FUZZ_SECONDS:-30}"
runs="${FRAS_FUZZ_RUNS:-}"
parallel="${FRAS_FUZZ_PARALLEL:-2}"

cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "${FRAS_JOBS:-2}"

targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(config mesh_msh mesh_vtk mesh_vtu context episode_json console record)
fi
mkdir -p build/fuzz/work build/fuzz/log
limit=(-max_total_time="$seconds")
[[ -n "$runs" ]] && limit=(-runs="$runs")

run_one() {
  local t="$1"
  mkdir -p "build/fuzz/work/$t"
  if build/fuzz/fuzz/"fuzz_$t" "${limit[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="build/fuzz/crash-$t-" "build/fuzz/work/$t" "fuzz/corpus/$t" \
      >"build/fuzz/log/$t.log" 2>&1; then
    echo "fuzz: $t ok ($(grep -h 'stat::number_of_executed_units' "build/fuzz/log/$t.log" | awk '{print $2}') inputs)"
  else
    echo "fuzz: $t FAILED (build/fuzz/log/$t.log):" >&2
    grep -E 'ERROR|SUMMARY|Test unit written' "build/fuzz/log/$t.log" >&2 || tail -5 "build/fuzz/log/$t.log" >&2
    return 1
  fi
}

status=0
pids=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  if ((${#pids[@]} >= parallel)); then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit "$status"
