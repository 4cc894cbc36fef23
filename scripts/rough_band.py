#!/usr/bin/env python3
"""The box's mean path length on the rough band per episode, for policies of the friction task, and
its ratio to the first policy's: how differently the lab's default pair routes the box.

    scripts/rough_band.py [--episodes 20] [--seed 31337] POLICY.json POLICY.json...

Runs `pushwork eval --trajectories --json` (target/release/pushwork, or $PUSHWORK_BIN) on each
policy and measures each segment of the box path whose midpoint lies on the rougher band of the
policy's own floor (`task_config.floor`), as crate/tests/shipped.rs does.
"""
import argparse
import json
import math
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def rough_path(policy, episodes, seed):
    exe = os.environ.get("PUSHWORK_BIN") or str(ROOT / "target" / "release" / "pushwork")
    out = subprocess.run([exe, "eval", "--policy", policy, "--episodes", str(episodes), "--seed", str(seed),
                          "--trajectories", "--json"], check=True, capture_output=True, text=True).stdout
    report = json.loads(out)
    with open(policy) as f:
        floor = json.load(f)["task_config"]["floor"]
    rough = max(floor["mu_below"], floor["mu_above"])

    def mu(y):
        return floor["mu_below"] if y < floor["split_y"] else floor["mu_above"]

    total = 0.0
    for episode in report["runs"]:
        path = episode["box_paths"][0]
        total += sum(math.dist(a, b) for a, b in zip(path, path[1:]) if mu((a[1] + b[1]) / 2) == rough)
    return total / len(report["runs"]), report


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=31337)
    ap.add_argument("policies", nargs="+")
    args = ap.parse_args(argv)
    first = None
    for p in args.policies:
        m, r = rough_path(p, args.episodes, args.seed)
        first = first or m
        print(f"{p}: rough-band box path {m:.2f} m per episode (x{m / first:.2f}), success {r['success_rate']:.2f}, "
              f"{r['mean_energy']:.1f} J, {args.episodes} episodes from seed {args.seed}")


if __name__ == "__main__":
    sys.exit(main())
