#!/usr/bin/python3
"""Timings of the Python path (BENCHMARKS.md, "Python module").

  env_bench.py episode --mode env|cpp --seed S   one whole episode: the FRAS loop driven from
                                                 Python through RetractionEnv (env) or fras's C++
                                                 loop (cpp, fras.run_episode); for farm-bench --vs
  env_bench.py compare --seeds 11,12,13 --rounds 3
                                                 both in one process, alternated, per seed: the
                                                 episodes' own wall_s (C++ clock, from the
                                                 episode's construction to its end) and the
                                                 Python overhead (env - cpp) / cpp
  env_bench.py random --steps 200 --seed 1       a random-action loop: steps per second

Options after the mode: --set key=value (config overrides, as fras --set).
"""

import argparse
import random
import statistics
import time

import numpy  # noqa: F401  (imported in both modes: the env's observations need it, the C++ loop not)

import fras


def episode_loop(env, seed, max_replans=5):
    """run()'s loop from Python: plan, run the plan until an action fails, re-plan."""
    env.reset(seed=seed)
    for replans in range(max_replans + 2):
        plan = env.plan()
        if plan.status != "found" or replans > max_replans:
            break
        for action in plan:
            _, _, _, truncated, info = env.step(action)
            if info["failure"] or truncated:
                break
        if truncated:
            break
    return env.result()


def episode(args):
    t0 = time.perf_counter()
    if args.mode == "env":
        with fras.RetractionEnv(overrides=args.set) as env:
            result = episode_loop(env, args.seed)
    else:
        result = fras.run_episode(seed=args.seed, overrides=args.set)
    print(f"{args.mode} seed {args.seed}: {result['ticks']} ticks, wall_s {result['wall_s']:.3f}, "
          f"call {time.perf_counter() - t0:.3f} s")


def compare(args):
    seeds = [int(s) for s in args.seeds.split(",")]
    env = fras.RetractionEnv(overrides=args.set)
    ratios, cpu_ratios = [], []
    for seed in seeds:
        walls = {"env": [], "cpp": []}
        cpus = {"env": [], "cpp": []}
        for _ in range(args.rounds):
            for mode in ("cpp", "env"):
                t0, c0 = time.perf_counter(), time.process_time()
                if mode == "env":
                    result = episode_loop(env, seed)
                    env.close()  # as run_episode's return: the episode freed, its reasoner's threads joined
                else:
                    result = fras.run_episode(seed=seed, overrides=args.set)
                walls[mode].append(time.perf_counter() - t0)
                cpus[mode].append(time.process_time() - c0)  # CPU s of all the process's threads
                ticks = result["ticks"]
        env_s, cpp_s = statistics.median(walls["env"]), statistics.median(walls["cpp"])
        env_cpu, cpp_cpu = statistics.median(cpus["env"]), statistics.median(cpus["cpp"])
        ratios.append(env_s / cpp_s - 1)
        cpu_ratios.append(env_cpu / cpp_cpu - 1)
        print(f"seed {seed}: {ticks} ticks; wall: C++ loop {cpp_s:.3f} s, Python loop {env_s:.3f} s, "
              f"{100 * ratios[-1]:+.1f}%; CPU: {cpp_cpu:.3f} s, {env_cpu:.3f} s, {100 * cpu_ratios[-1]:+.1f}% "
              f"(medians of {args.rounds})")
    print(f"median overhead: wall {100 * statistics.median(ratios):+.1f}%, CPU {100 * statistics.median(cpu_ratios):+.1f}%")


def random_actions(args):
    rng = random.Random(args.seed)
    env = fras.RetractionEnv(overrides=args.set, max_steps=20)
    env.reset(seed=args.seed)
    kinds = ["reach", "grasp", "pull", "move", "release"]
    steps = refused = resets = ticks = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while steps < args.steps:
        kind = rng.choice(kinds)
        action = {"kind": kind, "arm": rng.choice(["psm1", "psm2"])}
        if kind != "release":
            action["block"] = (rng.randint(1, env.grid), rng.randint(1, env.grid))
        try:
            _, _, terminated, truncated, info = env.step(action)
        except ValueError:
            refused += 1  # e.g. a grasp with the gripper closed: nothing moved
            continue
        steps += 1
        ticks += info["step_ticks"]
        if terminated or truncated:
            env.reset()
            resets += 1
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"{steps} random steps ({refused} refused as invalid, {resets} resets) in {wall:.1f} s wall, "
          f"{cpu:.1f} s CPU: {steps / wall:.1f} steps/s ({steps / cpu:.1f} per CPU s), "
          f"{ticks / steps:.1f} control ticks per step, {ticks / wall:.0f} ticks/s")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=["episode", "compare", "random"])
    parser.add_argument("--mode", choices=["env", "cpp"], default="env")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--seeds", default="11,12,13")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args()
    {"episode": episode, "compare": compare, "random": random_actions}[args.what](args)


if __name__ == "__main__":
    main()
