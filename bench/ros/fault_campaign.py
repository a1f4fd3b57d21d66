#!/usr/bin/env python3
"""The link fault campaign over ROS (EXPERIMENTS.md, robot link): a roscore on a free port with its
own ROS_HOME, two `fras psm` nodes, then `fras run --robot ros --json` for each link fault class
and seed; prints one Markdown row per class (episodes, success, safe stops by hazard, safety
violations, worst true and tool force) and, with --out, every episode's JSON as a line.
Everything it starts is stopped at exit.

  python3 bench/ros/fault_campaign.py [--build build/release] [--seeds 10] [--seed0 1] [--out F]
"""

import argparse
import collections
import json
import os
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "ros"))
from private_master import free_port, stop, wait_for_master  # noqa: E402

# (class, the --set that injects it): drops, delays below and above robot.stale_s, a frozen link.
CLASSES = [
    ("none", None),
    ("link_drop=0.1", "faults.link_drop=0.1"),
    ("link_drop=0.5", "faults.link_drop=0.5"),
    ("link_delay_s=0.05", "faults.link_delay_s=0.05"),
    ("link_delay_s=0.3", "faults.link_delay_s=0.3"),
    ("link_freeze=0.05", "faults.link_freeze=0.05"),
]


def row(name, episodes):
    hazards = collections.Counter(e["safety_hazard"] for e in episodes if e["safe_stop"])
    stops = ", ".join(f"{h} ×{n}" for h, n in sorted(hazards.items())) or "–"
    success = sum(e["visible"] for e in episodes)
    return (f"| {name} | {len(episodes)} | {success} | {sum(e['safe_stop'] for e in episodes)} ({stops}) | "
            f"{sum(e['safety_violations'] for e in episodes)} | "
            f"{max(e['max_true_force_N'] for e in episodes):.3f} | {max(e['max_tool_force_N'] for e in episodes):.3f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default=str(ROOT / "build" / "release"))
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--seed0", type=int, default=1)
    parser.add_argument("--out", help="every episode's JSON, one line each")
    args = parser.parse_args()
    fras = pathlib.Path(args.build) / "apps" / "fras" / "fras"
    if not fras.exists():
        sys.exit(f"fault_campaign: {fras} not found (build first: cmake --build --preset release)")
    home = tempfile.mkdtemp(prefix="fras_ros_home_")
    port = free_port()
    env = dict(os.environ, ROS_HOME=home, ROS_LOG_DIR=f"{home}/log", ROS_MASTER_URI=f"http://127.0.0.1:{port}",
               ROS_IP="127.0.0.1")
    started = []
    out = open(args.out, "w") if args.out else None
    try:
        started.append(subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, start_new_session=True))
        wait_for_master(env["ROS_MASTER_URI"])
        for ns in ("/PSM1", "/PSM2"):
            started.append(subprocess.Popen([str(fras), "psm", "--namespace", ns], env=env, stdout=subprocess.DEVNULL,
                                            stderr=subprocess.DEVNULL, start_new_session=True))
        print("| link fault | episodes | ROI exposed | safe stops (by hazard) | safety violations | "
              "worst true force [N] | worst tool force [N] |")
        print("|---|---|---|---|---|---|---|")
        for name, setting in CLASSES:
            episodes = []
            for seed in range(args.seed0, args.seed0 + args.seeds):
                command = [str(fras), "run", "--robot", "ros", "--seed", str(seed), "--quiet", "--json"]
                if setting:
                    command += ["--set", setting]
                done = subprocess.run(command, env=env, cwd=ROOT, capture_output=True, text=True, timeout=600)
                if done.returncode not in (0, 3) or not done.stdout.strip():
                    sys.exit(f"fault_campaign: {name} seed {seed}: exit {done.returncode}: {done.stderr.strip()}")
                episode = json.loads(done.stdout.splitlines()[-1])
                episode["link_fault"] = name
                episodes.append(episode)
                if out:
                    out.write(json.dumps(episode) + "\n")
            print(row(name, episodes), flush=True)
    finally:
        for process in reversed(started):
            stop(process)
        if out:
            out.close()
        subprocess.run(["rm", "-rf", home], check=False)


if __name__ == "__main__":
    main()
