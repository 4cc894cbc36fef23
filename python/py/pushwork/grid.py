"""The paper's grid on Ray: every cell (task, cost variant or energy budget, seed or
configuration, budget of steps) is a Ray task that runs the Rust trainer and evaluation (the GIL
released); the driver writes each cell's policy and result files into OUT/runs as the cell ends,
skips cells already finished there, and at the end writes the same summary.csv, curves.csv,
figures and report.md as `pushwork reproduce`, with the frontier of the budget-conditioned
policies over drawn scenes (drawn_frontier.csv, Figure 7) from `--aware-policies` (default
web/policies, the repository's, from its root).

    python -m pushwork.grid --ray local --quick --out results-ray    # a local Ray cluster
    python -m pushwork.grid --ray auto --out results                  # an existing cluster
    python -m pushwork.grid --ray 10.0.0.5:6379 --out results         # `ray start --head` there
    python -m pushwork.grid --local --quick --out results             # no Ray: cells one by one

Training is deterministic, so a cell gives byte for byte the policy file that `pushwork
reproduce --out OUT` writes, wherever it runs, as long as OUT is given the same way (the file
records the command, with its path). A lost worker loses only its cell: rerun the same command
and only the missing cells run.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from typing import Callable, List, Optional

from . import _pushwork
from ._common import error


class GridIncomplete(RuntimeError):
    """Some cells failed (a lost worker, an error); the finished ones are on disk: rerun."""

    def __init__(self, failed):
        self.failed = failed
        names = ", ".join(name for name, _ in failed)
        super().__init__(f"{len(failed)} cells did not finish ({names}); the others are saved: rerun to resume")


@dataclass
class GridResult:
    report: str
    ran: List[str] = field(default_factory=list)
    skipped: List[str] = field(default_factory=list)
    seconds: float = 0.0


def budget_json(name: str) -> str:
    return _pushwork.grid_budget_json(name)


def cells(budget: str = "quick"):
    """`(name, cell JSON)` of every cell of a budget."""
    return _pushwork.grid_cells(budget_json(budget))


def _write_atomically(path: str, data: bytes) -> None:
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


@contextlib.contextmanager
def in_scratch(runs: str, prefix: str):
    """Works in a fresh scratch folder (the working folder while inside) and yields where `runs`
    is there: inside the scratch folder when `runs` is relative, so that a policy file written
    to `runs/...` records exactly the path the driver was given, and a worker without the
    driver's filesystem still writes; the driver gets the files back as bytes."""
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix=prefix) as scratch:
        os.chdir(scratch)
        try:
            where = runs if os.path.isabs(runs) else os.path.join(scratch, runs)
            try:
                os.makedirs(where, exist_ok=True)
            except OSError as e:
                raise RuntimeError(
                    f"this worker cannot create {where} ({e}): on a cluster without a shared filesystem give "
                    "--out as a relative path (workers then write in a scratch folder and send the files back)"
                ) from e
            yield where
        finally:
            os.chdir(cwd)


def _read(path: str) -> bytes:
    with open(path, "rb") as f:
        return f.read()


def run_cell_files(cell: str, budget: str, runs: str):
    """Runs one cell in a scratch folder ([`in_scratch`]) and returns `(name, policy bytes,
    result bytes)`."""
    with in_scratch(runs, "pushwork-cell-") as where:
        _pushwork.grid_run_cell(cell, budget, runs)
        stem = _stem(cell, budget)
        return stem, _read(os.path.join(where, stem + ".json")), _read(os.path.join(where, stem + ".result.json"))


def _stem(cell: str, budget: str) -> str:
    for name, c in _pushwork.grid_cells(budget):
        if c == cell:
            return name
    raise error("cell", f"the cell {cell} is not a cell of this budget")


def _save(runs: str, stem: str, policy: bytes, result: bytes) -> None:
    # The policy first, the result last: the result file's presence means the cell is done.
    _write_atomically(os.path.join(runs, stem + ".json"), policy)
    _write_atomically(os.path.join(runs, stem + ".result.json"), result)


def run(
    out: str,
    budget: str = "quick",
    ray_address: Optional[str] = "local",
    num_cpus: Optional[int] = None,
    max_retries: int = 1,
    log: Callable[[str], None] = print,
    aware_policies: str = "web/policies",
) -> GridResult:
    """Runs the grid into `out` (see the module's doc). `ray_address`: "local" starts a local Ray
    cluster of `num_cpus` CPUs (unless Ray is already initialised in this process), "auto" or
    "HOST:PORT" joins a cluster, None runs the cells here one by one without Ray.
    `aware_policies`: the folder of friction-aware.json and mass-aware.json (Figure 7), checked
    before any cell runs. Raises `GridIncomplete` when some cells failed; the finished ones stay
    saved."""
    started = time.perf_counter()
    bj = budget_json(budget)
    _pushwork.grid_check_aware(os.fspath(aware_policies))
    runs = os.path.join(out, "runs")
    os.makedirs(runs, exist_ok=True)
    all_cells = _pushwork.grid_cells(bj)
    todo, skipped = [], []
    for name, c in all_cells:
        (skipped if _pushwork.grid_finished(c, bj, runs) else todo).append((name, c))
    log(f"grid {budget}: {len(all_cells)} cells, {len(skipped)} already finished, {len(todo)} to run")
    failed, ran = [], []
    machine = f"{os.cpu_count()} cores, cells one by one without Ray"
    if todo and ray_address is None:
        for name, c in todo:
            try:
                stem, policy, result = run_cell_files(c, bj, runs)
                _save(runs, stem, policy, result)
                ran.append(stem)
                log(f"  done {stem} ({len(ran)}/{len(todo)})")
            except Exception as e:  # noqa: BLE001 - reported, the grid goes on
                failed.append((name, repr(e)))
    elif todo:
        ray = connect(ray_address, num_cpus)
        machine = f"a Ray cluster of {int(ray.cluster_resources().get('CPU', 0))} CPUs (--ray {ray_address})"

        def done(files):
            stem, policy, result = files
            _save(runs, stem, policy, result)
            ran.append(stem)
            log(f"  done {stem} ({len(ran) + len(failed)}/{len(todo)})")

        ray_map(pushwork_cell, [(name, (c, bj, runs)) for name, c in todo], ray_address, num_cpus, max_retries,
                done, failed, log)
    if failed:
        raise GridIncomplete(failed)
    secs = time.perf_counter() - started
    if hasattr(os, "getloadavg"):
        machine += f", load average {os.getloadavg()[0]:.1f} at the end"
    report = _pushwork.grid_finish(bj, out, secs, len(ran), machine, os.fspath(aware_policies))
    log(f"wrote {report} ({secs:.1f} s)")
    return GridResult(report=report, ran=ran, skipped=[n for n, _ in skipped], seconds=secs)


def connect(ray_address: str, num_cpus: Optional[int] = None):
    """Ray for a runner, initialised unless it already is in this process: "local" starts a
    local cluster of `num_cpus` CPUs, "auto" or "HOST:PORT" joins one. Returns the `ray` module."""
    import ray

    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    if not ray.is_initialized():
        if ray_address == "local":
            ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=ray_address, log_to_driver=False)
    return ray


def ray_map(fn, jobs, ray_address: str, num_cpus: Optional[int], max_retries: int,
            done: Callable, failed: list, log: Callable[[str], None]) -> None:
    """Runs `fn(*args)` for each `(name, args)` of `jobs` as a Ray task of one CPU (its process
    title `ray::<fn's name>`) and calls `done(result)` in the driver as each ends; a task that
    raises or whose worker is lost adds `(name, error type)` to `failed`, and the rest go on."""
    ray = connect(ray_address, num_cpus)
    task = ray.remote(num_cpus=1, max_retries=max_retries)(fn)
    pending = {task.remote(*args): name for name, args in jobs}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            name = pending.pop(ref)
            try:
                result = ray.get(ref)
            except Exception as e:  # noqa: BLE001 - a lost worker or an error: the runner goes on
                failed.append((name, type(e).__name__))
                log(f"  FAILED {name}: {type(e).__name__}")
                continue
            done(result)


def pushwork_cell(cell: str, budget: str, runs: str):
    """The Ray task of one cell (its process title is `ray::pushwork_cell`)."""
    return run_cell_files(cell, budget, runs)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pushwork.grid", description=__doc__.split("\n\n")[0])
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--ray", metavar="ADDRESS", help='"local" (start a local cluster), "auto", or HOST:PORT')
    where.add_argument("--local", action="store_true", help="no Ray: run the cells here, one by one")
    ap.add_argument("--quick", action="store_true", help="the CI-sized budget (as `reproduce --quick`)")
    ap.add_argument("--frontier-only", action="store_true", help="only the energy-budget cells and their references")
    ap.add_argument("--out", default="results", help="output folder (default: results)")
    ap.add_argument("--num-cpus", type=int, default=None, help="CPUs of a local Ray cluster (default: all)")
    ap.add_argument("--retries", type=int, default=1, help="Ray retries of a cell whose worker died (default: 1)")
    ap.add_argument("--aware-policies", default="web/policies",
                    help="folder of friction-aware.json and mass-aware.json, the policies of Figure 7 (default: web/policies)")
    args = ap.parse_args(argv)
    budget = ("frontier-quick" if args.quick else "frontier") if args.frontier_only else ("quick" if args.quick else "full")
    try:
        run(args.out, budget, None if args.local else args.ray, args.num_cpus, args.retries,
            aware_policies=args.aware_policies)
    except GridIncomplete as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
