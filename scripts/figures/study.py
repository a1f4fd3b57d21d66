#!/usr/bin/env python3
"""Summarises the modelling study of scripts/study.sh against the paper's §IV-A figures.

Reads OUT/<row>-<scenario>.jsonl (one JSON object per episode, `fras campaign --out`) and
OUT/mesh-<element_mm>-ap<x>,<y>.json (`fras sim --json`); prints one Markdown table (a row per study row)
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
    mesh_table(out)


def mesh_table(out: pathlib.Path) -> None:
    """Tool force 15 mm up per element size (rows) and AP place (columns), relative to the finest."""
    runs = {}
    for p in out.glob("mesh-*-ap*.json"):
        m = re.fullmatch(r"mesh-([0-9.]+)-ap(.+)", p.stem)
        runs.setdefault(float(m.group(1)), {})[m.group(2)] = json.loads(p.read_text())
    if not runs:
        return
    sizes = sorted(runs, reverse=True)
    places = sorted(runs[sizes[-1]])
    finest = {ap: runs[sizes[-1]][ap]["tool_force_N"][-1] for ap in places}
    print("\n| element mm | nodes | " + " | ".join(f"AP at ({ap})" for ap in places) + " | largest deviation |")
    print("|---|---|" + "---|" * (len(places) + 1))
    for size in sizes:
        forces = [runs[size][ap]["tool_force_N"][-1] for ap in places]
        deviations = [100 * (f / finest[ap] - 1) for f, ap in zip(forces, places)]
        cells = " | ".join(f"{f:.4f} N ({d:+.1f} %)" if size != sizes[-1] else f"{f:.4f} N"
                           for f, d in zip(forces, deviations))
        largest = "–" if size == sizes[-1] else f"{max(abs(d) for d in deviations):.1f} %"
        print(f"| {size:g} | {runs[size][places[0]]['nodes']} | {cells} | {largest} |")

if __name__ == "__main__":
    main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/study"))
