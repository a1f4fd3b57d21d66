#!/usr/bin/python3
"""A parameter sweep plotted with matplotlib: the force limit ε against success and force.

For each ε, a campaign of the standard scenario (fras.campaign, the same as `fras campaign`);
plots the success rate, the mean ROI visibility and the mean maximum tool force against ε and
saves the figure.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/sweep_force_limit.py --out sweep.png
"""

import argparse

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import fras  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limits", default="0.05,0.1,0.15,0.2,0.3,0.5", help="values of force.limit_n, N")
    parser.add_argument("--episodes", type=int, default=10, help="episodes per value")
    parser.add_argument("--seed0", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="config override")
    parser.add_argument("--out", default="sweep_force_limit.png", help="figure file")
    args = parser.parse_args()
    limits = [float(v) for v in args.limits.split(",")]
    rows = []
    for limit in limits:
        overrides = [*args.set, f"force.limit_n={limit}"]
        (s,) = fras.campaign(scenario="standard", episodes=args.episodes, seed0=args.seed0, jobs=args.jobs,
                             overrides=overrides)["scenarios"]
        rows.append(s)
        print(f"ε = {limit:4.2f} N: success {s['success_rate']:.0%}, visibility {s['visibility_mean']:.1%} "
              f"± {s['visibility_std']:.1%}, max tool force {s['max_force_mean_N']:.3f} ± {s['max_force_std_N']:.3f} N, "
              f"lateral re-plans {s['replans_lateral']}, re-grasps {s['replans_regrasp']}, {s['wall_s']:.1f} s")
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    left.plot(limits, [100 * s["success_rate"] for s in rows], "o-", label="success")
    left.plot(limits, [100 * s["visibility_mean"] for s in rows], "s--", label="mean visibility")
    left.set_xlabel("force limit ε [N]")
    left.set_ylabel("%")
    left.set_ylim(0, 105)
    left.legend()
    right.errorbar(limits, [s["max_force_mean_N"] for s in rows], yerr=[s["max_force_std_N"] for s in rows],
                   fmt="o-", capsize=3, label="max tool force (mean ± std)")
    right.plot(limits, limits, ":", color="gray", label="ε")
    right.set_xlabel("force limit ε [N]")
    right.set_ylabel("force [N]")
    right.legend()
    fig.suptitle(f"fras standard scenario, {args.episodes} episodes per ε (seeds {args.seed0}–{args.seed0 + args.episodes - 1})")
    fig.savefig(args.out, dpi=120)
    print(f"figure: {args.out}")


if __name__ == "__main__":
    main()
