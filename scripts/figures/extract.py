#!/usr/bin/env python3
"""Turns the JSON of scripts/reproduce.sh into whitespace-separated tables for gnuplot.

Reads OUT/episodes_<scenario>.jsonl (one JSON object per episode, with force_curve) and the last
line of OUT/plan_bench_<encoding>.txt (the plan-bench JSON); writes OUT/force_<scenario>.dat
(lift mm, tool force N; a blank line between episodes), OUT/visibility_<scenario>.dat (one
visibility % per line) and OUT/plan_<encoding>.dat (N, mean ms, std ms, f %).
Standard library only.
"""
import json
import pathlib
import sys


def main(out: pathlib.Path) -> None:
    for scenario in ("standard", "ignore_aps", "nolimit"):
        episodes = out / f"episodes_{scenario}.jsonl"
        if not episodes.exists():
            continue
        with open(out / f"force_{scenario}.dat", "w") as force, open(out / f"visibility_{scenario}.dat", "w") as vis:
            for line in episodes.read_text().splitlines():
                episode = json.loads(line)
                vis.write(f"{100 * episode['visibility']:.3f}\n")
                for lift, newton in episode.get("force_curve", []):
                    force.write(f"{lift:.3f} {newton:.5f}\n")
                force.write("\n")
    for encoding in ("fras", "paper"):
        bench = out / f"plan_bench_{encoding}.txt"
        if not bench.exists():
            continue
        rows = json.loads(bench.read_text().strip().splitlines()[-1])["rows"]
        with open(out / f"plan_{encoding}.dat", "w") as table:
            for row in rows:
                table.write(f"{row['grid']} {row['plan_ms_mean']:.6f} {row['plan_ms_std']:.6f} {row['aps']}\n")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1]))
