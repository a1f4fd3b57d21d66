#!/usr/bin/python3
"""A simple baseline policy against the FRAS reasoner, over 20 seeds.

Baseline: grasp the reachable block nearest the ROI (in x-y), pull it up; if the pull does not
expose the ROI, release and try the next nearest block, up to three grasps. It knows nothing of
the attachment points. FRAS: the reasoner's plans, re-planned after every failure (the loop of
fras_step_by_step.py). Both run in the same RetractionEnv on the same seeds.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/baseline_vs_fras.py
    # the ROI placed without clearance from the APs, where the block nearest the ROI may be one:
    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/baseline_vs_fras.py \
        --set roi.attachment_clearance_mm=0
"""

import argparse
import math
import statistics

import fras


def run_baseline(env, seed, attempts=3):
    obs, info = env.reset(seed=seed)
    context = info["context"]
    roi = context["roi_mm"]
    candidates = sorted(
        (b for b in context["blocks"] if b["reachable_by"]),
        key=lambda b: math.dist(b["point_mm"][:2], roi[:2]),
    )
    trips = 0
    for block in candidates[:attempts]:
        arm, ij = block["reachable_by"], block["block"]
        for kind in ("reach", "grasp", "pull"):
            obs, _, terminated, truncated, info = env.step({"kind": kind, "arm": arm, "block": ij})
            trips += info["step_max_force_N"] >= env.force_limit_N > 0
            if terminated or truncated:
                return env.result(), trips
            if info["failure"] and kind != "pull":
                break  # could not grasp here: next block
        env.step({"kind": "release", "arm": arm})
    return env.result("baseline gave up"), trips


def run_fras(env, seed, max_replans=5):
    """The FRAS loop: plan, run the plan until an action fails, re-plan (at most max_replans
    times, reasoner.max_replans of configs/robust.yaml, as `fras run` stops)."""
    env.reset(seed=seed)
    trips = 0
    for replans in range(max_replans + 2):
        plan = env.plan()
        if plan.status != "found":
            return env.result(), trips
        if replans > max_replans:
            break
        for action in plan:
            _, _, _, truncated, info = env.step(action)
            trips += info["step_max_force_N"] >= env.force_limit_N > 0
            if truncated:
                return env.result(), trips
            if info["failure"]:
                break
    return env.result(f"re-plan limit ({max_replans}) reached"), trips


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--seed0", type=int, default=1)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    args = parser.parse_args()
    seeds = range(args.seed0, args.seed0 + args.seeds)
    rows = {}
    with fras.RetractionEnv(overrides=args.set, max_steps=40) as env:
        for name, policy in (("baseline", run_baseline), ("FRAS", run_fras)):
            results = [policy(env, seed) for seed in seeds]
            rows[name] = results
            visible = [r["visible"] for r, _ in results]
            print(f"{name:<9} seeds {seeds.start}-{seeds.stop - 1}: success {sum(visible)}/{len(visible)}, "
                  f"visibility {statistics.mean(r['visibility'] for r, _ in results):.1%}, "
                  f"max tool force {statistics.mean(r['max_tool_force_N'] for r, _ in results):.3f} N "
                  f"(peak {max(r['max_tool_force_N'] for r, _ in results):.3f} N), "
                  f"steps at the force limit {sum(t for _, t in results)}, "
                  f"simulated {statistics.mean(r['episode_s'] for r, _ in results):.1f} s per episode")
    wins = sum(f["visible"] and not b["visible"] for (b, _), (f, _) in zip(rows["baseline"], rows["FRAS"]))
    losses = sum(b["visible"] and not f["visible"] for (b, _), (f, _) in zip(rows["baseline"], rows["FRAS"]))
    print(f"FRAS exposed the ROI where the baseline did not on {wins} seed(s), the reverse on {losses}")


if __name__ == "__main__":
    main()
