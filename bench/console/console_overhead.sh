#!/usr/bin/env bash
# What the console costs the loop (BENCHMARKS.md, "Console overhead"; needs jq and curl, installed by
# scripts/setup.sh): the same episode at --pace 0 without a
# console, with a console nobody watches, and with one page following the stream (curl reading
# /api/events to the end), alternated RUNS times; prints each run's wall_s (the episode's own
# timer) and, for the watched runs, the bytes streamed per tick.
# Usage: bash bench/console/console_overhead.sh [FRAS] [RUNS] [extra fras run arguments...]
set -euo pipefail
fras="${1:-build/release/apps/fras/fras}"
runs="${2:-5}"
shift $(( $# > 2 ? 2 : $# ))
args=(run --scenario standard --seed 1 --quiet --json "$@")
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

wall() { tail -n1 "$1" | jq -r .wall_s; }
printf '%-4s %12s %12s %12s %10s %14s\n' run plain_s console_s watched_s ticks bytes_per_tick
for ((k = 1; k <= runs; ++k)); do
  "$fras" "${args[@]}" >"$work/plain.txt" || true
  "$fras" "${args[@]}" --monitor 0 --pace 0 >"$work/console.txt" || true
  # Watched: the page connects as soon as the monitor line is printed.
  "$fras" "${args[@]}" --monitor 0 --pace 0 >"$work/watched.txt" &
  pid=$!
  until grep -q '^monitor: ' "$work/watched.txt" 2>/dev/null; do sleep 0.01; done
  url="$(sed -n 's/^monitor: \(http:[^ ]*\)\/?token=.*/\1/p' "$work/watched.txt")"
  curl -sN "$url/api/events" >"$work/stream.txt" || true
  wait "$pid" || true
  ticks="$(tail -n1 "$work/watched.txt" | jq -r .ticks)"
  bytes="$(wc -c <"$work/stream.txt")"
  printf '%-4s %12s %12s %12s %10s %14s\n' "$k" "$(wall "$work/plain.txt")" "$(wall "$work/console.txt")" \
    "$(wall "$work/watched.txt")" "$ticks" "$(( bytes / ticks ))"
done
echo "stream of the last watched run: $(grep -c '"type":"tick"' "$work/stream.txt") tick events, $(grep -c '"type":"surface"' "$work/stream.txt") surface frames, $(wc -c <"$work/stream.txt") bytes"
