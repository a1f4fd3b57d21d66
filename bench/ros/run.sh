#!/usr/bin/env bash
# The robot link benchmark (BENCHMARKS.md): a roscore on a free port with its own ROS_HOME, two
# fras psm nodes, then ros_link_bench for each seed given (default 3). Everything it starts is
# stopped at exit.  Usage: bash bench/ros/run.sh [build/release] [seed ...]  (FRAS_BENCH_TOP=K also
# prints the K slowest intervals)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-${root}/build/release}"
shift || true
seeds=("${@:-3}")
ROS_HOME="$(mktemp -d)"
export ROS_HOME
port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:${port}"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$ROS_HOME"
}
trap cleanup EXIT
roscore -p "$port" >"$ROS_HOME/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
"${build}/apps/fras/fras" psm --namespace /PSM1 &
pids+=($!)
"${build}/apps/fras/fras" psm --namespace /PSM2 &
pids+=($!)
for seed in "${seeds[@]}"; do "${build}/bench/ros/ros_link_bench" --seed "$seed" --top "${FRAS_BENCH_TOP:-0}"; done
