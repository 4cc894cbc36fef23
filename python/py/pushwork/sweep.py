"""A seed sweep of a physics-aware recipe on Ray: each seed is a Ray task that trains the recipe
the shipped policy was made with (`mass-aware`, or `friction-aware`'s first stage, the one
trained from scratch: `Recipe::aware` in Rust, the flags `scripts/make-policies.sh` runs) with
that seed, then evaluates it greedily over the same drawn scenes at each budget. The driver
saves each seed's policy, training CSV and result into OUT/runs as the seed ends, skips seeds
already finished there, and writes OUT/sweep.csv (a row per seed and budget) and OUT/sweep.md
(the mean, the worst and the best seed per budget).

    python -m pushwork.sweep --ray local --recipe mass-aware --seeds 1-4 --out sweep
    python -m pushwork.sweep --ray auto --recipe friction-aware --seeds 1,2,3 --steps 4000000 --out sweep
    python -m pushwork.sweep --local --recipe mass-aware --seeds 2 --steps 200000 --out sweep

Training is deterministic, so a seed gives the same policy bytes wherever it runs (with the same
--out, given the same way: the file records the command, with its path).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import Callable, List, Optional, Sequence

from . import _pushwork
from ._common import budget_rule, invalid
from .grid import GridIncomplete, _read, _write_atomically, in_scratch, ray_map
from .policy import Policy

#: The seed of the first drawn scene of the evaluation (as `pushwork reproduce`'s Figure 7 and
#: the drawn-scene tables of docs/training.md).
SCENE_SEED = 1000
#: The budgets each seed is evaluated at: none, then factors of each scene's least energy.
DEFAULT_BUDGETS = ("none", "2x", "1.5x", "1.3x")
#: The columns of sweep.csv after recipe, seed, steps and budget.
METRICS = ("success_rate", "within_budget", "mean_energy_ratio", "mean_energy", "mean_steps", "median_alpha",
           "lighter_rate")


def parse_seeds(text: str) -> List[int]:
    """"1,2,5" or "1-4" (or both: "1-3,7") as a sorted list of distinct seeds."""
    seeds = set()
    for part in str(text).split(","):
        part = part.strip()
        lo, _, hi = part.partition("-")
        try:
            a, b = int(lo), int(hi) if hi else int(lo)
        except ValueError:
            raise invalid("seeds", f"has `{part}`, not a seed or a range of seeds (e.g. 1,2,5 or 1-4)") from None
        if a < 0 or b < a or b - a >= 1000:
            raise invalid("seeds", f"has `{part}`: seeds are 0 or more, a range low-high with at most 1000 seeds")
        seeds.update(range(a, b + 1))
    if not seeds:
        raise invalid("seeds", "has no seed")
    return sorted(seeds)


def _stem(recipe: str, seed: int) -> str:
    return f"{recipe}-seed{seed}"


def seed_files(recipe: str, seed: int, steps: Optional[int], budgets: Sequence[str], scenes: int, runs: str):
    """Trains and evaluates one seed in a scratch folder; returns `(stem, policy, csv, result)`
    as bytes. The policy file records `runs/<stem>.json` as given (relative paths resolve in the
    scratch folder, so a worker without the driver's filesystem still writes)."""
    fields = json.loads(_pushwork.aware_recipe_json(recipe))
    fields["seed"] = seed
    if steps is not None:
        fields["steps"] = steps
    stem = _stem(recipe, seed)
    with in_scratch(runs, "pushwork-seed-") as where:
        text = _pushwork.train(json.dumps(fields), os.path.join(runs, stem + ".json"), None, 1)
        policy, csv = _read(os.path.join(where, stem + ".json")), _read(os.path.join(where, stem + ".csv"))
    p = Policy.from_json(text)
    rows = []
    for b in budgets:
        rep = p.evaluate(episodes=scenes, scenes="random", scene_seed=SCENE_SEED, start_noise=0.0, budget=b)
        rows.append({"budget": b, **{k: rep.get(k, math.nan) for k in METRICS}})
    result = {"recipe": recipe, "seed": seed, "steps": fields["steps"], "scenes": scenes, "rows": rows}
    return stem, policy, csv, json.dumps(result, allow_nan=True).encode()


def sweep_seed(recipe, seed, steps, budgets, scenes, runs):
    """The Ray task of one seed (its process title is `ray::sweep_seed`)."""
    return seed_files(recipe, seed, steps, budgets, scenes, runs)


def _fmt(x, digits=2):
    return f"{x:.{digits}f}" if isinstance(x, (int, float)) and math.isfinite(x) else "-"


def tables(results: List[dict]) -> tuple:
    """sweep.csv and sweep.md of the finished seeds' results."""
    results = sorted(results, key=lambda r: r["seed"])
    lines = ["recipe,seed,steps,scenes,budget," + ",".join(METRICS)]
    for r in results:
        for row in r["rows"]:
            vals = ",".join(repr(float(row[k])) if row[k] is not None else "nan" for k in METRICS)
            lines.append(f"{r['recipe']},{r['seed']},{r['steps']},{r['scenes']},{row['budget']},{vals}")
    csv = "\n".join(lines) + "\n"
    first = results[0]
    md = [f"# Seed sweep of {first['recipe']}\n",
          f"{len(results)} seeds ({', '.join(str(r['seed']) for r in results)}), {first['steps']} steps each; greedy over "
          f"the same {first['scenes']} drawn scenes (scene seeds {SCENE_SEED} on, starts as drawn). Success and "
          "within budget per seed: the mean, the worst and the best seed.\n",
          "| budget | success: mean | worst | best | within budget: mean | worst | energy / least energy: mean |",
          "|---|---|---|---|---|---|---|"]
    for i, row in enumerate(first["rows"]):
        per = [r["rows"][i] for r in results]

        def col(k):
            v = [float(x[k]) for x in per if x[k] is not None and math.isfinite(float(x[k]))]
            return (sum(v) / len(v), min(v), max(v)) if v else (math.nan,) * 3

        s, w, e = col("success_rate"), col("within_budget"), col("mean_energy_ratio")
        md.append(f"| {row['budget']} | {_fmt(s[0])} | {_fmt(s[1])} | {_fmt(s[2])} | {_fmt(w[0])} | {_fmt(w[1])} | "
                  f"{_fmt(e[0])} |")
    return csv, "\n".join(md) + "\n"


def _finished(runs: str, stem: str, steps, budgets, scenes) -> Optional[dict]:
    path = os.path.join(runs, stem + ".result.json")
    if not (os.path.exists(path) and os.path.exists(os.path.join(runs, stem + ".json"))):
        return None
    with open(path) as f:
        r = json.load(f)
    same = ((steps is None or r["steps"] == steps) and r["scenes"] == scenes
            and [x["budget"] for x in r["rows"]] == list(budgets))
    return r if same else None


def run(
    out: str,
    recipe: str,
    seeds: Sequence[int],
    steps: Optional[int] = None,
    budgets: Sequence[str] = DEFAULT_BUDGETS,
    scenes: int = 200,
    ray_address: Optional[str] = "local",
    num_cpus: Optional[int] = None,
    max_retries: int = 1,
    log: Callable[[str], None] = print,
) -> str:
    """Runs the sweep into `out` (see the module's doc); returns the path of sweep.md.
    `ray_address` as `pushwork.grid.run`'s ("local", "auto", "HOST:PORT", or None for no Ray).
    Raises `GridIncomplete` when some seeds failed; the finished ones stay saved."""
    _pushwork.aware_recipe_json(recipe)  # an unknown recipe fails here, before anything runs
    seeds = parse_seeds(seeds if isinstance(seeds, str) else ",".join(map(str, seeds)))
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, int) or steps < 1):
        raise invalid("steps", f"must be a positive number of steps, not {steps!r}")
    if isinstance(scenes, bool) or not isinstance(scenes, int) or not 1 <= scenes <= 10_000:
        raise invalid("scenes", f"must be 1 to 10000, not {scenes!r}")
    budgets = [str(b) for b in budgets]
    for b in budgets:
        budget_rule(b)  # "none", "90J" or "1.3x", else an error naming it
    if not budgets:
        raise invalid("budgets", "has no budget (\"none\" evaluates without one)")
    started = time.perf_counter()
    runs = os.path.join(out, "runs")
    os.makedirs(runs, exist_ok=True)
    done, todo = {}, []
    for s in seeds:
        r = _finished(runs, _stem(recipe, s), steps, budgets, scenes)
        if r is None:
            todo.append(s)
        else:
            done[s] = r
    log(f"sweep {recipe}: {len(seeds)} seeds, {len(done)} already finished, {len(todo)} to run")
    failed = []

    def save(stem, policy, csv, result):
        # The policy and CSV first, the result last: its presence means the seed is done.
        _write_atomically(os.path.join(runs, stem + ".json"), policy)
        _write_atomically(os.path.join(runs, stem + ".csv"), csv)
        _write_atomically(os.path.join(runs, stem + ".result.json"), result)
        r = json.loads(result)
        done[r["seed"]] = r
        log(f"  done {stem} ({len(done)}/{len(seeds)})")

    if todo and ray_address is None:
        for s in todo:
            try:
                save(*seed_files(recipe, s, steps, budgets, scenes, runs))
            except Exception as e:  # noqa: BLE001 - reported, the sweep goes on
                failed.append((_stem(recipe, s), repr(e)))
    elif todo:
        jobs = [(_stem(recipe, s), (recipe, s, steps, budgets, scenes, runs)) for s in todo]
        ray_map(sweep_seed, jobs, ray_address, num_cpus, max_retries, lambda files: save(*files), failed, log)
    if failed:
        raise GridIncomplete(failed)
    csv, md = tables([done[s] for s in seeds])
    _write_atomically(os.path.join(out, "sweep.csv"), csv.encode())
    path = os.path.join(out, "sweep.md")
    _write_atomically(path, md.encode())
    log(f"wrote {path} ({time.perf_counter() - started:.1f} s)")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pushwork.sweep", description=__doc__.split("\n\n")[0])
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--ray", metavar="ADDRESS", help='"local" (start a local cluster), "auto", or HOST:PORT')
    where.add_argument("--local", action="store_true", help="no Ray: run the seeds here, one by one")
    ap.add_argument("--recipe", required=True, help="friction-aware or mass-aware")
    ap.add_argument("--seeds", required=True, help="seeds: 1,2,5 or 1-4")
    ap.add_argument("--steps", type=int, default=None, help="steps per seed (default: the recipe's own)")
    ap.add_argument("--budgets", default=",".join(DEFAULT_BUDGETS),
                    help=f"budgets to evaluate at, comma-separated (default: {','.join(DEFAULT_BUDGETS)})")
    ap.add_argument("--scenes", type=int, default=200, help="drawn scenes of the evaluation (default: 200)")
    ap.add_argument("--out", default="sweep", help="output folder (default: sweep)")
    ap.add_argument("--num-cpus", type=int, default=None, help="CPUs of a local Ray cluster (default: all)")
    ap.add_argument("--retries", type=int, default=1, help="Ray retries of a seed whose worker died (default: 1)")
    args = ap.parse_args(argv)
    try:
        run(args.out, args.recipe, args.seeds, args.steps, args.budgets.split(","), args.scenes,
            None if args.local else args.ray, args.num_cpus, args.retries)
    except GridIncomplete as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except Exception as e:  # noqa: BLE001 - a bad option: its message, not a traceback
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
