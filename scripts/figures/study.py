#!/usr/bin/env python3
"""Summarises the modelling study of scripts/study.sh against the paper's §IV-A figures.

Reads OUT/<row>-<scenario>.jsonl (one JSON object per episode, `fras campaign --out`) and
OUT/mesh-<element_mm>.json (`fras sim --json`); prints one Markdown table (a row per study row)
and the mesh-convergence table, and writes OUT/ap_stiffness.dat (AP spring stiffness N/m, lateral
re-plans %, re-grasps %, nolimit force mean N) for scripts/figures/tradeoff.gp.
Standard library only.
"""
import json
import pathlib
import re
import statistics
import sys

DELTA = 0.7  # δ of both profiles: visible above it (Alg. 1)
PAPER = "| **paper** (§IV-A) | – | 96.89 ± 6.37 | 36 | 46 | 1.25 ± 0.96 | 8.50 | 96.41 |"


def episodes(path: pathlib.Path) -> list:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def replanned(episode: dict, kind: str) -> bool:
    return any(r.get("kind") == kind for r in episode.get("replans", []))


def pct(part: int, whole: int) -> str:
    return f"{100.0 * part / whole:.0f}" if whole else "–"


def mean_std(values: list, scale: float = 1.0) -> str:
    if not values:
        return "–"
    std = statistics.pstdev(values) if len(values) > 1 else 0.0
    return f"{scale * statistics.fmean(values):.2f} ± {scale * std:.2f}"


def main(out: pathlib.Path) -> None:
    rows = sorted({re.sub(r"-(standard|ignore_aps|nolimit)\.jsonl$", "", p.name) for p in out.glob("*-*.jsonl")})
    print("| row | success % | visibility % (A, B, C) | lateral re-plans (B) % | re-grasps (C) % |"
          " nolimit max force N | nolimit peak N | visibility % when re-planned |")
    print("|---|---|---|---|---|---|---|---|")
    print(PAPER)
    stiffness = []
    for row in rows:
        got = {s: episodes(out / f"{row}-{s}.jsonl") for s in ("standard", "ignore_aps", "nolimit")
               if (out / f"{row}-{s}.jsonl").exists()}
        std, ign, nol = got.get("standard", []), got.get("ignore_aps", []), got.get("nolimit", [])
        limited = std + ign
        success = pct(sum(e["visibility"] > DELTA for e in limited), len(limited))
        visibility = mean_std([e["visibility"] for e in limited], 100)
        lateral = pct(sum(replanned(e, "lateral") for e in std), len(std))
        regrasp = pct(sum(replanned(e, "regrasp") for e in ign), len(ign))
        forces = [e["max_tool_force_N"] for e in nol]
        peak = f"{max(forces):.2f}" if forces else "–"
        again = [e["visibility"] for e in limited if e.get("replans")]
        again_mean = f"{100 * statistics.fmean(again):.2f}" if again else "–"
        n = max(len(std), len(ign), len(nol))
        print(f"| {row} ({n}) | {success} | {visibility} | {lateral} | {regrasp} | {mean_std(forces)} | {peak} |"
              f" {again_mean} |")
        m = re.fullmatch(r"stvk_ap_spring_(\d+)", row)
        if m and std and ign and nol:
            stiffness.append((int(m.group(1)), 100.0 * sum(replanned(e, "lateral") for e in std) / len(std),
                              100.0 * sum(replanned(e, "regrasp") for e in ign) / len(ign),
                              statistics.fmean(forces)))
    with open(out / "ap_stiffness.dat", "w") as dat:
        for k, b, c, f in sorted(stiffness):
            dat.write(f"{k} {b:.1f} {c:.1f} {f:.4f}\n")
    meshes = sorted(out.glob("mesh-*.json"), key=lambda p: -float(p.stem[5:]))
    if meshes:
        print("\n| element mm | nodes | tool force at 15 mm N | relative to the finest |")
        print("|---|---|---|---|")
        runs = [(float(p.stem[5:]), json.loads(p.read_text())) for p in meshes]
        finest = runs[-1][1]["tool_force_N"][-1]
        for element_mm, run in runs:
            force = run["tool_force_N"][-1]
            print(f"| {element_mm:g} | {run['nodes']} | {force:.4f} | {100 * (force / finest - 1):+.1f}% |")


if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/study"))
