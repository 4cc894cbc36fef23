"""The grid on a local Ray cluster: byte for byte the files of the local Rust run
(`pushwork reproduce --quick`), and a killed worker loses only its cell (a rerun finishes the
grid with the same output)."""

import glob
import json
import os
import signal
import subprocess
import threading
import time

import pytest

import pushwork.grid as grid

# Compared files: every policy and result file, and the tables (report.md states wall times).
COMPARED = ("runs/*.json", "summary.csv", "curves.csv", "drawn_frontier.csv")
# The budget-conditioned policies of Figure 7, from the repository (the tests run elsewhere).
AWARE = os.path.join(os.path.dirname(__file__), "..", "..", "web", "policies")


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
    res = grid.run("grid", "quick", ray_address="local", log=lambda s: None, aware_policies=AWARE)
    print(f"ray quick grid: {res.seconds:.1f} s")
    assert len(res.ran) == len(grid.cells("quick")) and not res.skipped
    got = outputs(tmp_path / "grid")
    assert got.keys() == local_grid.keys()
    for k in got:
        assert got[k] == local_grid[k], k
    for fig in ("fig2_friction.svg", "fig3_mass.svg", "fig4_alpha.svg", "fig5_heavy.svg", "fig7_drawn_frontier.svg",
                "report.md"):
        assert (tmp_path / "grid" / fig).exists(), fig
    # A rerun skips every finished cell.
    again = grid.run("grid", "quick", ray_address="local", log=lambda s: None, aware_policies=AWARE)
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
            outcome["result"] = grid.run(out, "quick", ray_address="local", max_retries=0, log=lambda s: None,
                                         aware_policies=AWARE)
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
    res = grid.run("grid", "quick", ray_address="local", log=lambda s: None, aware_policies=AWARE)
    assert sorted(res.ran) == sorted(failed) and len(res.skipped) == saved
    got = outputs(where / "grid")
    assert got.keys() == local_grid.keys()
    for k in got:
        assert got[k] == local_grid[k], k


def test_local_runner_without_ray_matches_too(local_grid, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    grid.run("grid", "quick", ray_address=None, log=lambda s: None, aware_policies=AWARE)
    assert outputs(tmp_path / "grid") == local_grid


def test_cli_entry_point(tmp_path):
    r = subprocess.run([os.sys.executable, "-m", "pushwork.grid", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--ray" in r.stdout and "--quick" in r.stdout
    r = subprocess.run([os.sys.executable, "-m", "pushwork.grid", "--quick"], capture_output=True, text=True)
    assert r.returncode != 0 and "--ray" in r.stderr


def _read_csv(path):
    with open(path) as f:
        head, *lines = f.read().splitlines()
    return [dict(zip(head.split(","), line.split(","))) for line in lines]


def test_seed_sweep_on_ray_is_the_local_run_and_each_seed_its_own_policy(ray_cluster, tmp_path, monkeypatch):
    import pushwork
    import pushwork.sweep as sweep

    opts = dict(steps=8192, budgets=["none", "2x"], scenes=4, log=lambda s: None)
    (tmp_path / "ray").mkdir()
    (tmp_path / "local").mkdir()
    monkeypatch.chdir(tmp_path / "ray")
    md = sweep.run("sw", "mass-aware", [1, 2], ray_address="local", **opts)
    assert md == os.path.join("sw", "sweep.md")
    monkeypatch.chdir(tmp_path / "local")
    sweep.run("sw", "mass-aware", "1-2", ray_address=None, **opts)
    for name in ("sweep.csv", "sweep.md", "runs/mass-aware-seed1.json", "runs/mass-aware-seed2.json",
                 "runs/mass-aware-seed2.csv"):
        assert (tmp_path / "ray" / "sw" / name).read_bytes() == (tmp_path / "local" / "sw" / name).read_bytes(), name
    runs = tmp_path / "ray" / "sw" / "runs"
    one, two = (runs / "mass-aware-seed1.json").read_bytes(), (runs / "mass-aware-seed2.json").read_bytes()
    assert one != two, "two seeds gave the same policy"
    p = pushwork.Policy(str(runs / "mass-aware-seed2.json"))
    assert "--seed 2 --steps 8192" in json.loads(two)["command"] and "--scenes random" in json.loads(two)["command"]
    rows = _read_csv(tmp_path / "ray" / "sw" / "sweep.csv")
    assert [(r["seed"], r["budget"]) for r in rows] == [("1", "none"), ("1", "2x"), ("2", "none"), ("2", "2x")]
    rep = p.evaluate(episodes=4, scenes="random", scene_seed=sweep.SCENE_SEED, start_noise=0.0, budget="2x")
    assert float(rows[3]["success_rate"]) == rep["success_rate"]
    assert float(rows[3]["within_budget"]) == rep["within_budget"]
    text = (tmp_path / "ray" / "sw" / "sweep.md").read_text()
    assert "| 2x |" in text and "2 seeds (1, 2), 8192 steps each" in text, text
    # A rerun finds every seed finished and trains none.
    monkeypatch.chdir(tmp_path / "ray")
    logs = []
    sweep.run("sw", "mass-aware", [1, 2], ray_address="local", **{**opts, "log": logs.append})
    assert "2 already finished, 0 to run" in logs[0], logs


@pytest.mark.parametrize("kwargs, field", [
    ({"recipe": "mass-none"}, "mass-none"),
    ({"seeds": "x"}, "seeds"),
    ({"seeds": "3-1"}, "seeds"),
    ({"steps": 0}, "steps"),
    ({"scenes": 0}, "scenes"),
    ({"budgets": ["2"]}, "2"),
])
def test_seed_sweep_refuses_bad_options_by_name(kwargs, field, tmp_path):
    import pushwork.sweep as sweep

    args = {"recipe": "mass-aware", "seeds": "1", **kwargs}
    with pytest.raises(Exception) as e:
        sweep.run(str(tmp_path / "sw"), args.pop("recipe"), args.pop("seeds"), ray_address=None, log=lambda s: None,
                  **args)
    assert field in str(e.value)
    assert not (tmp_path / "sw" / "runs").exists() or not os.listdir(tmp_path / "sw" / "runs")
