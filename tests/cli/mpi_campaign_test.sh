#!/usr/bin/env bash
# A campaign under mpirun with 2 ranks gives the same episodes as one process.
set -euo pipefail
fras="$1" src="$2" work="$3"
mkdir -p "$work"
cd "$src"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
args=(campaign --scenario standard --episodes 3 --seed0 11 --jobs 1 --json --set awareness.grid=5)
"$fras" "${args[@]}" --out "$work/single.jsonl" >"$work/single.txt"
mpirun -np 2 "$fras" "${args[@]}" --out "$work/mpi.jsonl" >"$work/mpi.txt"
grep -q "on each of 2 MPI ranks" "$work/mpi.txt" || { echo "campaign did not run on 2 ranks"; cat "$work/mpi.txt"; exit 1; }
python3 "$(dirname "$0")/compare_episodes.py" "$work/single.jsonl" "$work/mpi.jsonl"
