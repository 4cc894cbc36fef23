"""The grid on a local Ray cluster: byte for byte the files of the local Rust run
(`pushwork reproduce --quick`), and a killed worker loses only its cell (a rerun finishes the
grid with the same output)."""

import glob
import os
import signal
import subprocess
import threading
import time

import pytest

import pushwork.grid as grid

# Compared files: every policy and result file, and the tables (report.md states wall times).
COMPARED = ("runs/*.json", "summary.csv", "curves.csv")


def outputs(d):
    files = {}
    for pattern in COMPARED:
        for p in sorted(glob.glob(os.path.join(d, pattern))):
            with open(p, "rb") as f:
                files[os.path.relpath(p, d)] = f.read()
    return files


@pytest.fixture(scope="module")
def ray_cluster(ray):
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def local_grid(tmp_path_factory, cli):
    """The local Rust run of the quick grid, `--out grid` from a folder of its own."""
    where = tmp_path_factory.mktemp("local")
    t = time.perf_counter()
    subprocess.run([cli, "reproduce", "--quick", "--quiet", "--out", "grid"], cwd=where, check=True,
                   capture_output=True)
    print(f"local quick grid: {time.perf_counter() - t:.1f} s")
    out = outputs(where / "grid")
    assert len([k for k in out if k.endswith(".result.json")]) == len(grid.cells("quick"))
    return out


def test_ray_grid_is_byte_identical_to_the_local_run(ray_cluster, local_grid, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = grid.run("grid", "quick", ray_address="local", log=lambda s: None)
    print(f"ray quick grid: {res.seconds:.1f} s")
    assert len(res.ran) == len(grid.cells("quick")) and not res.skipped
    got = outputs(tmp_path / "grid")
    assert got.keys() == local_grid.keys()
    for k in got:
        assert got[k] == local_grid[k], k
    for fig in ("fig2_friction.svg", "fig3_mass.svg", "fig4_alpha.svg", "fig5_heavy.svg", "report.md"):
        assert (tmp_path / "grid" / fig).exists(), fig
    # A rerun skips every finished cell.
    again = grid.run("grid", "quick", ray_address="local", log=lambda s: None)
    assert again.ran == [] and len(again.skipped) == len(grid.cells("quick"))


def _cell_workers():
    pids = []
    for p in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            with open(p, "rb") as f:
                cmd = f.read()
        except OSError:
            continue
        if cmd.startswith(b"ray::pushwork_cell"):
            pids.append(int(p.split("/")[2]))
    return pids


def _grid_with_a_killed_worker(out):
    """Runs the quick grid into `out` on Ray without retries and SIGKILLs a worker running a cell
    once a few cells are saved. Returns (pids killed, the GridIncomplete raised or None)."""
    outcome = {}

    def run_grid():
        try:
            outcome["result"] = grid.run(out, "quick", ray_address="local", max_retries=0, log=lambda s: None)
        except grid.GridIncomplete as e:
            outcome["incomplete"] = e

    t = threading.Thread(target=run_grid)
    t.start()
    runs = os.path.join(out, "runs")
    killed = []
    deadline = time.time() + 300
    while t.is_alive() and not killed and time.time() < deadline:
        if len(glob.glob(os.path.join(runs, "*.result.json"))) >= 3:
            for pid in _cell_workers():
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
                break
        time.sleep(0.05)
    t.join(timeout=600)
    return killed, outcome.get("incomplete")


def test_killed_worker_loses_only_its_cell(ray_cluster, local_grid, tmp_path, monkeypatch):
    # A kill can land just as a worker finishes its cell; then try again in a fresh folder.
    for attempt in range(3):
        where = tmp_path / f"attempt{attempt}"
        where.mkdir()
        monkeypatch.chdir(where)
        killed, incomplete = _grid_with_a_killed_worker("grid")
        if killed and incomplete is not None:
            break
    assert killed, "no worker was killed"
    assert incomplete is not None, "killing a worker mid-cell must fail that cell (max_retries=0)"
    failed = [name for name, _ in incomplete.failed]
    runs = where / "grid" / "runs"
    saved = len(glob.glob(str(runs / "*.result.json")))
    assert saved == len(grid.cells("quick")) - len(failed)
    # The rerun runs only the lost cells, and the output is the local run's (the same `--out`).
    res = grid.run("grid", "quick", ray_address="local", log=lambda s: None)
    assert sorted(res.ran) == sorted(failed) and len(res.skipped) == saved
    got = outputs(where / "grid")
    assert got.keys() == local_grid.keys()
    for k in got:
        assert got[k] == local_grid[k], k


def test_local_runner_without_ray_matches_too(local_grid, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    grid.run("grid", "quick", ray_address=None, log=lambda s: None)
    assert outputs(tmp_path / "grid") == local_grid


def test_cli_entry_point(tmp_path):
    r = subprocess.run([os.sys.executable, "-m", "pushwork.grid", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--ray" in r.stdout and "--quick" in r.stdout
    r = subprocess.run([os.sys.executable, "-m", "pushwork.grid", "--quick"], capture_output=True, text=True)
    assert r.returncode != 0 and "--ray" in r.stderr
