#!/usr/bin/env python3
"""The box's mean path length on the rough band per episode, for policies of the friction task, and
its ratio to the first policy's: how differently two policies route the box (docs/results.md
uses it on friction-budget-90 and friction-none).

    scripts/rough_band.py [--episodes 20] [--seed 31337] POLICY.json POLICY.json...

Runs `pushwork eval --json` (target/release/pushwork, or $PUSHWORK_BIN) on each policy and takes
the engine's own measure, the report's `mean_rough_path` (box 0's path on the rougher band, by the
share of its footprint there, for any band line), as crate/tests/shipped.rs does.
"""
import argparse
import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def rough_path(policy, episodes, seed):
    exe = os.environ.get("PUSHWORK_BIN") or str(ROOT / "target" / "release" / "pushwork")
    out = subprocess.run([exe, "eval", "--policy", policy, "--episodes", str(episodes), "--seed", str(seed),
                          "--json"], check=True, capture_output=True, text=True).stdout
    report = json.loads(out)
    return report["mean_rough_path"], report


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
