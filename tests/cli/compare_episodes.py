#!/usr/bin/env python3
"""Exits 0 when two campaign --out files hold the same episodes (same seeds, same outcomes),
ignoring the timing fields (wall_s, plan_ms, sim_ms_per_tick), which differ run to run."""
import json
import sys

TIMING = {"wall_s", "plan_ms", "sim_ms_per_tick", "safety_ms_per_tick"}


def load(path):
    with open(path) as f:
        return [{k: v for k, v in json.loads(line).items() if k not in TIMING} for line in f if line.strip()]


a, b = load(sys.argv[1]), load(sys.argv[2])
if not a:
    sys.exit(f"{sys.argv[1]}: no episodes")
if a != b:
    for x, y in zip(a, b):
        if x != y:
            sys.exit(f"episodes differ:\n{x}\n{y}")
    sys.exit(f"episode counts differ: {len(a)} vs {len(b)}")
print(f"{len(a)} episodes identical")
