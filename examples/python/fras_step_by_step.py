#!/usr/bin/python3
"""The FRAS plan executed step by step from Python.

The reasoner plans for the context situation awareness gives; each planned action is run by
env.step (motion control to completion, the force limit active); when an action fails, the
loop re-plans, as the FRAS loop of the paper's Fig. 2 does. Prints what the system believes,
what it plans and why, and what each action did.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/fras_step_by_step.py --seed 11
"""

import argparse

import fras


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default=None, help="YAML config (default: the built-in paper setup)")
    parser.add_argument("--scenario", default="standard", help="standard | ignore_aps | nolimit")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    args = parser.parse_args()

    with fras.RetractionEnv(config=args.config, overrides=args.set, scenario=args.scenario) as env:
        obs, info = env.reset(seed=args.seed)
        print(env)
        print(f"tissue top surface: {obs['tissue_points_mm'].shape[0]} points, ROI at "
              f"{tuple(round(c, 1) for c in info['context']['roi_mm'])} mm")
        total_reward = 0.0
        while True:
            plan = env.plan()
            print(f"\n== plan ({plan.trigger}): {plan.status}, {len(plan)} action(s), {plan.plan_ms:.1f} ms")
            for line in plan.explanation:
                print("   ", line)
            if plan.status != "found":
                break
            for action in plan:
                obs, reward, terminated, truncated, info = env.step(action)
                total_reward += reward
                forces = ", ".join(f"{f:.3f}" for f in obs["tool_force_N"])
                print(f"  {info['action']:<22} t = {info['t_s']:6.2f} s  visibility {obs['visibility']:4.0%}  "
                      f"tool forces [{forces}] N  reward {reward:+.3f}  -> {info['outcome']}")
                if info["failure"] or terminated or truncated:
                    break
            if terminated or truncated:
                print(f"\n== the episode ended: {info['end_reason']} (success: {info['success']})")
                break
        result = env.result()
        print(f"\nend: {result['end_reason']}; visibility {result['visibility']:.0%}, max tool force "
              f"{result['max_tool_force_N']:.3f} N, {result['ticks']} ticks, {result['episode_s']:.1f} s simulated, "
              f"{result['wall_s']:.1f} s wall; total reward {total_reward:+.3f}")


if __name__ == "__main__":
    main()
