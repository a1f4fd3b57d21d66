#!/usr/bin/python3
"""Two simple policies against the FRAS reasoner, over 20 seeds, in the same RetractionEnv.

- random: uniform over the legal actions (env.action_mask(), the knowledge base's executability
  rules in the current context), as an untrained agent explores;
- greedy: among the legal actions, continue what was started (pull, then a lateral move or a
  release where the recovery rules allow one, a grasp where the tool is), else reach the legal
  block nearest the ROI (a one-step look at the task, blind to the clearance from the APs);
- FRAS: the reasoner's plans, re-planned after every failure (the loop of fras_step_by_step.py).

Each episode ends as the environment ends it (terminated: the ROI exposed, a safe stop, no legal
action left; truncated: the step or time limit). Prints success, visibility, return, force and
steps per policy.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/policies_vs_fras.py
    # the ROI placed without clearance from the APs, where the nearest block may be a poor grasp:
    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/policies_vs_fras.py \\
        --set roi.attachment_clearance_mm=0
"""

import argparse
import math
import statistics

import numpy as np

import fras

ORDER = {"pull": 0, "move": 1, "grasp": 2, "release": 3, "reach": 4}


def random_policy(rng):
    def act(env, obs, info):
        return env.action_space.sample(rng, mask=env.action_mask())
    return act


def greedy_policy(env, obs, info):
    roi = obs["roi_mm"][:2]
    points = {tuple(b["block"]): b["point_mm"] for b in info["context"]["blocks"]}

    def score(atom):
        action = fras.parse_action(atom)
        distance = math.dist(points[action["block"]][:2], roi) if action["kind"] == "reach" else 0.0
        return ORDER[action["kind"]], distance

    return min(env.legal_actions(), key=score)


class FrasPolicy:
    """The FRAS loop as a policy: the next action of the current plan; a new plan at the start of
    an episode, after a failure, or when the plan is done."""

    def __init__(self):
        self.actions = []

    def __call__(self, env, obs, info):
        if info["ticks"] == 0 or info["failure"] or not self.actions:
            plan = env.plan()
            self.actions = list(plan) if plan.status == "found" else []
        return self.actions.pop(0) if self.actions else None


def run(env, seed, policy):
    obs, info = env.reset(seed=seed)
    episode_return, steps, forced = 0.0, 0, 0
    while True:
        action = policy(env, obs, info)
        if action is None:
            return env.result("no plan"), episode_return, steps, forced
        obs, reward, terminated, truncated, info = env.step(action)
        episode_return += reward
        steps += 1
        forced += info["caused_force_limit"]
        if terminated or truncated:
            return env.result(), episode_return, steps, forced


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--seed0", type=int, default=1)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    args = parser.parse_args()
    seeds = range(args.seed0, args.seed0 + args.seeds)
    with fras.RetractionEnv(overrides=args.set, max_steps=40) as env:
        for name, policy in (("random", random_policy(np.random.default_rng(0))), ("greedy", greedy_policy),
                             ("FRAS", FrasPolicy())):
            rows = [run(env, seed, policy) for seed in seeds]
            results = [r for r, *_ in rows]
            print(f"{name:<7} seeds {seeds.start}-{seeds.stop - 1}: "
                  f"success {sum(r['visible'] for r in results)}/{len(results)}, "
                  f"visibility {statistics.mean(r['visibility'] for r in results):.1%}, "
                  f"return {statistics.mean(g for _, g, _, _ in rows):+.3f}, "
                  f"max tool force {statistics.mean(r['max_tool_force_N'] for r in results):.3f} N "
                  f"(peak {max(r['max_tool_force_N'] for r in results):.3f} N), "
                  f"steps {statistics.mean(s for _, _, s, _ in rows):.1f}, "
                  f"steps that reached ε {sum(f for *_, f in rows)}, "
                  f"simulated {statistics.mean(r['episode_s'] for r in results):.1f} s per episode")


if __name__ == "__main__":
    main()
