"""Env steps per second from Python: the vector env (N = 16 by default) through Gymnasium's
`step` with numpy actions, on one core and on both, against pushwork's native env speed
(`pushwork bench`) and Gymnasium's own SyncVectorEnv over the single envs.

    python python/bench.py [--task friction|mass] [--num-envs 16] [--steps 3000] [--json]

One core: the process is pinned to CPU 0 and the vector env steps in the calling thread (GIL
released). Both cores: pinned to CPUs 0 and 1, `threads=2` (a Rust pool steps half the envs
each). The native figure runs `pushwork bench` pinned to CPU 0 (target/release/pushwork, or
$PUSHWORK_BIN).

The peer, gym-pusht (the PushT task of Diffusion Policy on pymunk, `pip install gym-pusht`), is
measured in the same run on one core when it is installed (`gym_pusht/PushT-v0`, state
observations, random actions). When it is not, the figure printed beside ours is
GYM_PUSHT_REFERENCE, a dated measurement of this script on another run, and it says so.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

import pushwork

ROOT = pathlib.Path(__file__).resolve().parents[1]

# gym-pusht's env steps per second when it is not installed here: this script with gym-pusht 0.1.8
# (pymunk 6.11) installed, one core of a 2-core x86-64 machine (docs/python.md, "Speed").
GYM_PUSHT_REFERENCE = {
    "steps_per_second": 782.0,
    "measured": "2026-12-16 22:28 UTC, load average 7.5, gym-pusht 0.1.8, one core of a 2-core x86-64 machine",
}


def pin(cpus):
    try:
        os.sched_setaffinity(0, cpus)
        return True
    except (AttributeError, OSError):
        return False


def gym_api(task, n, threads, steps, seed=0):
    """Steps per second through `PushVectorEnv.step` (numpy actions, infos built), best of 3."""
    v = pushwork.PushVectorEnv(n, task=task, threads=threads)
    v.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 4, size=(steps, n))
    for a in actions[:100]:  # warm up
        v.step(a)
    best = 0.0
    for _ in range(3):
        t = time.perf_counter()
        for a in actions:
            v.step(a)
        best = max(best, steps * n / (time.perf_counter() - t))
    return best


def raw(task, n, threads, steps, seed=0):
    """Steps per second of `step_random` (actions drawn in Rust, nothing built in Python), best of 3."""
    v = pushwork.PushVectorEnv(n, task=task, threads=threads)
    v.reset(seed=seed)
    v.step_random(100, seed)
    best = 0.0
    for r in range(3):
        t = time.perf_counter()
        v.step_random(steps, seed + r)
        best = max(best, steps * n / (time.perf_counter() - t))
    return best


def sync_vector(task, n, steps, seed=0):
    """Gymnasium's SyncVectorEnv over N single pushwork envs (a Python loop per env)."""
    import gymnasium as gym

    env_id = pushwork.ENV_IDS[task]
    v = gym.make_vec(env_id, num_envs=n, vectorization_mode="sync")
    v.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 4, size=(steps, n))
    t = time.perf_counter()
    for a in actions:
        v.step(a)
    return steps * n / (time.perf_counter() - t)


def gym_pusht(steps, seed=0):
    """gym-pusht's env steps per second (one env, random actions, best of 3), None if not installed."""
    try:
        import gym_pusht  # noqa: F401 - registers gym_pusht/PushT-v0
        import gymnasium as gym
    except ImportError:
        return None
    env = gym.make("gym_pusht/PushT-v0", obs_type="state")
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    best = 0.0
    for _ in range(3):
        t = time.perf_counter()
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        best = max(best, steps / (time.perf_counter() - t))
    env.close()
    return best


def native(task, steps):
    exe = os.environ.get("PUSHWORK_BIN") or str(ROOT / "target" / "release" / "pushwork")
    if not os.path.exists(exe):
        return None
    cmd = ["taskset", "-c", "0", exe, "bench", "--task", task, "--steps", str(steps), "--soak-steps", "1000",
           "--skip-ppo", "--json"]
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError):
        out = subprocess.run(cmd[3:], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["tasks"][task]["env_steps_per_second"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--task", default="friction", choices=["friction", "mass"])
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--steps", type=int, default=3000, help="vector steps per timing round")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    n, steps, task = args.num_envs, args.steps, args.task
    cpus = os.cpu_count() or 1
    r = {"task": task, "num_envs": n, "cpus": cpus, "load_average": os.getloadavg()[0]}
    pin({0})
    r["gym_pusht"] = gym_pusht(max(steps // 3, 300))
    r["one_core_gym_api"] = gym_api(task, n, 1, steps)
    r["one_core_raw"] = raw(task, n, 1, steps)
    r["sync_vector_env_one_core"] = sync_vector(task, n, max(steps // 10, 50))
    if cpus >= 2:
        pin({0, 1})
        r["two_cores_gym_api"] = gym_api(task, n, 2, steps)
        r["two_cores_raw"] = raw(task, n, 2, steps)
    r["native_one_core"] = native(task, max(steps * n // 2, 20000))
    if r["native_one_core"]:
        r["ratio_gym_api_to_native"] = r["one_core_gym_api"] / r["native_one_core"]
        r["ratio_raw_to_native"] = r["one_core_raw"] / r["native_one_core"]
    if r["gym_pusht"] is None:
        r["gym_pusht_reference"] = GYM_PUSHT_REFERENCE
    if args.json:
        print(json.dumps(r))
        return
    print(f"pushwork {task}, N = {n}, {cpus} CPUs, load average {r['load_average']:.1f}")
    print(f"  one core,  Gymnasium step:      {r['one_core_gym_api']:>9,.0f} env steps/s")
    print(f"  one core,  step_random (Rust):  {r['one_core_raw']:>9,.0f} env steps/s")
    print(f"  one core,  SyncVectorEnv:       {r['sync_vector_env_one_core']:>9,.0f} env steps/s")
    if "two_cores_gym_api" in r:
        print(f"  two cores, Gymnasium step:      {r['two_cores_gym_api']:>9,.0f} env steps/s")
        print(f"  two cores, step_random (Rust):  {r['two_cores_raw']:>9,.0f} env steps/s")
    if r["native_one_core"]:
        print(f"  native env (pushwork bench):    {r['native_one_core']:>9,.0f} env steps/s")
        print(f"  Python / native, one core:      {r['ratio_gym_api_to_native']:.2f} (Gymnasium step), "
              f"{r['ratio_raw_to_native']:.2f} (step_random)")
    if r["gym_pusht"] is not None:
        peer, label = r["gym_pusht"], "this run"
    else:
        peer = GYM_PUSHT_REFERENCE["steps_per_second"]
        label = f"not installed: a reference, {GYM_PUSHT_REFERENCE['measured']}"
    print(f"  gym-pusht, one core:            {peer:>9,.0f} env steps/s ({label})")
    print(f"  x gym-pusht:                    {r['one_core_gym_api'] / peer:.1f} one core"
          + (f", {r['two_cores_gym_api'] / peer:.1f} two cores" if "two_cores_gym_api" in r else ""))


if __name__ == "__main__":
    sys.exit(main())
