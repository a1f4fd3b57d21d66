#!/usr/bin/env python3
"""The strategies table of EXPERIMENTS.md from the campaign and oracle outputs of reproduce.sh.

Usage: strategies_table.py OUT_DIR
Reads OUT_DIR/strategies/{paper,robust,predictive,predictive_most_visible}_env{0,10}.jsonl (one episode per line, `fras
campaign --out`) and OUT_DIR/strategies/oracle_env{0,10}.json (`fras oracle --episodes K --json`,
last line, or the single-environment lines of `fras oracle --seed S --json`) where present, and prints one markdown table: per strategy and environment set, success,
visibility mean ± std, episodes with a lateral re-plan (B) and a re-grasp (C), max tool force (mean,
peak), decision time (the plan's median, the look-ahead's median and max), the prediction's error (mean absolute,
visibility points and N), and the oracle's limits on the seeds it ran.
"""
import json
import statistics
import sys
from pathlib import Path

ENVS = {0: "paper's environments (ROI anywhere)", 10: "robust environments (ROI 10 mm clear)"}


def episodes(path):
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def mean_std(values):
    if not values:
        return float("nan"), float("nan")
    return statistics.mean(values), statistics.stdev(values) if len(values) > 1 else 0.0


def strategy_row(name, env, rows):
    vis = [100 * r["visibility"] for r in rows]
    m, s = mean_std(vis)
    b = sum(any(p["kind"] == "lateral" for p in r["replans"]) for r in rows)
    c = sum(any(p["kind"] == "regrasp" for p in r["replans"]) for r in rows)
    replans = sum(len(r["replans"]) for r in rows)
    forces = [r["max_tool_force_N"] for r in rows]
    plans = [ms for r in rows for ms in r["plan_ms"]]
    looks = [ms for r in rows for ms in r.get("lookahead_ms", [])]
    decision = f"plan {statistics.median(plans):.1f} ms"
    if looks:
        decision += f"; look-ahead {statistics.median(looks):.0f} / {max(looks):.0f} ms"
    checks = [c for r in rows for c in r.get("prediction_checks", [])]
    if checks:
        vis_err = statistics.mean(abs(c["predicted_visibility"] - c["executed_visibility"]) * 100 for c in checks)
        f_err = statistics.mean(abs(c["predicted_force_N"] - c["executed_force_N"]) for c in checks)
        err = f"{vis_err:.1f} pts / {f_err:.3f} N (n = {len(checks)})"
    else:
        err = "–"
    success = 100 * sum(r["visible"] for r in rows) / len(rows)
    return (f"| {name} | {ENVS[env]} | {len(rows)} | {success:.0f} % | {m:.1f} % ± {s:.1f} % | {b} / {c} ({replans}) | "
            f"{statistics.mean(forces):.2f} / {max(forces):.2f} N | "
            f"{decision} | {err} |")


def oracle_environments(path):
    """The per-environment results of an oracle output: the campaign form's JSON (its last line,
    with per_environment), or one single-environment JSON line per seed (`fras oracle --seed S
    --json`, concatenated), in seed order."""
    lines = [json.loads(line) for line in path.read_text().splitlines() if line.startswith("{")]
    if lines and "per_environment" in lines[-1]:
        return lines[-1]["per_environment"]
    return sorted(lines, key=lambda e: e["seed"])


def oracle_row(env, path):
    per = oracle_environments(path)
    under = [100 * e["best_under_limit"] for e in per]
    anyf = [100 * e["best_any"] for e in per if e["best_any"] is not None]  # null: --under-limit-only
    mu, su = mean_std(under)
    ma, sa = mean_std(anyf)
    at_any = f"{ma:.1f} % ± {sa:.1f} %" if anyf else "not run"
    exposable = 100 * sum(e["exposable_under_limit"] for e in per) / len(per)
    seeds = f"{per[0]['seed']}–{per[-1]['seed']}"
    wall = statistics.mean(e["wall_s"] for e in per)
    row = (f"| oracle, under ε (at any force) | {ENVS[env]} | {len(per)} (seeds {seeds}) | {exposable:.0f} % exposable | "
           f"{mu:.1f} % ± {su:.1f} % ({at_any}) | – | – | "
           f"{wall:.0f} s per environment | – |")
    paired = [e for e in per if e.get("pairs")]
    if paired:
        both = [100 * max(e["best_under_limit"], e["best_both_arms"]) for e in paired]
        raised = sum(e["both_arms_raise_the_limit"] for e in paired)
        exposable_both = 100 * sum(b > 100 * e["threshold"] for b, e in zip(both, paired)) / len(paired)
        mb, sb = mean_std(both)
        row += (f"\n| oracle, one arm or both together ({paired[0]['pairs']} pairs of each arm's best blocks) | {ENVS[env]} | "
                f"{len(paired)} | {exposable_both:.0f} % exposable | {mb:.1f} % ± {sb:.1f} % | – | – | "
                f"two arms raise the limit in {raised} of {len(paired)} | – |")
    return row


def oracle_seeds_rows(env, path, strategies):
    """Each strategy on the oracle's seeds only, against the oracle: mean visibility, and success on
    the environments the oracle can expose under ε."""
    per = {e["seed"]: e for e in oracle_environments(path)}
    lines = []
    for name, rows in strategies:
        same = [r for r in rows if r["seed"] in per]
        if not same:
            continue
        exposable = [r for r in same if per[r["seed"]]["exposable_under_limit"]]
        vis = statistics.mean(100 * r["visibility"] for r in same)
        limit = statistics.mean(100 * per[r["seed"]]["best_under_limit"] for r in same)
        won = sum(r["visible"] for r in exposable)
        above = sum(r["visibility"] > per[r["seed"]]["best_under_limit"] + 1e-9 for r in same)
        lines.append(f"| {name} on the oracle's {len(same)} seeds | {ENVS[env]} | visibility {vis:.1f} % against the "
                     f"oracle's {limit:.1f} % under ε | success on the {len(exposable)} exposable: {won} | "
                     f"above the oracle: {above} |")
    return lines


LABELS = {
    "paper": "`configs/paper.yaml`",
    "robust": "`configs/robust.yaml`",
    "predictive": "`configs/predictive.yaml`",
    "predictive_most_visible": "`configs/predictive.yaml`, `lookahead_widen=true`, `prediction_choice=most_visible`",
}


def main():
    out = Path(sys.argv[1]) / "strategies"
    print("| strategy | environments | episodes | success | visibility mean ± std | re-plans B / C (all) | "
          "max tool force mean / peak | decision (median; look-ahead median / max) | prediction error (visibility, force) |")
    print("|---|---|---|---|---|---|---|---|---|")
    same_seeds = []
    for env in ENVS:
        strategies = []
        for name, label in LABELS.items():
            path = out / f"{name}_env{env}.jsonl"
            if path.exists():
                strategies.append((label, episodes(path)))
                print(strategy_row(strategies[-1][0], env, strategies[-1][1]))
        oracle = out / f"oracle_env{env}.json"
        if oracle.exists():
            print(oracle_row(env, oracle))
            same_seeds += oracle_seeds_rows(env, oracle, strategies)
    if same_seeds:
        print()
        print("| strategy | environments | visibility against the oracle | success where the oracle exposes | "
              "episodes above the oracle |")
        print("|---|---|---|---|---|")
        print("\n".join(same_seeds))


if __name__ == "__main__":
    main()
