"""Policy files: load the shipped policies, act, evaluate (Rust and Python agree)."""

import json
import math

import numpy as np
import pytest

import pushwork
from pushwork import PushworkError

from conftest import shipped_policies

# The observation frames of the physics-aware policies (they see the floor, masses and budget).
SCENE_FRAMES = ("scene", "scene-descent")


def loadable():
    out = []
    for p in shipped_policies():
        try:
            out.append((p, pushwork.Policy(p)))
        except PushworkError:
            pass  # being regenerated for another task version
    return out


def test_some_shipped_policy_loads():
    assert loadable(), f"no loadable policy among {shipped_policies()}"


def test_act_and_probabilities():
    for path, pol in loadable():
        env = pol.make_env()
        obs, _ = env.reset(seed=0)
        a = pol.act(obs)
        assert 0 <= a < 4 and a == pol(obs)
        probs, value = pol.probabilities(obs)
        assert probs.shape == (4,) and abs(float(probs.sum()) - 1) < 1e-5 and int(np.argmax(probs)) == a
        assert math.isfinite(value)
        batch = pol.act_batch(np.stack([obs, obs]))
        assert list(batch) == [a, a]
        assert pol.observation_size == env.observation_space.shape[0]
        assert pol.to_json() == path.read_text().strip() or json.loads(pol.to_json()) == json.loads(path.read_text())


def same(a, b):
    return (a is None and (b is None or math.isnan(b))) or a == b or (math.isnan(a) and math.isnan(b))


KEYS = ("episodes", "success_rate", "mean_energy", "mean_exact_work", "mean_return", "mean_steps",
        "mean_energy_all", "energy_p90", "median_alpha", "mean_least_energy", "over_budget_rate", "mean_rough_path")


@pytest.mark.parametrize("aware", [False, True])
def test_evaluate_matches_the_rust_evaluation(aware):
    # A physics-aware policy trains with a budget drawn per episode: both evaluations give every
    # episode the budget asked for (none by default), not the training's drawn one.
    every = loadable()
    mine = [(p, pol) for p, pol in every if (pol.task_config or {}).get("observation") in SCENE_FRAMES]
    others = [(p, pol) for p, pol in every if (pol.task_config or {}).get("observation") not in SCENE_FRAMES]
    chosen = mine if aware else others[:1]
    assert chosen, "no shipped policy of this kind"
    for path, pol in chosen:
        for budget in ([None, "1.5x", "90J"] if aware else [None]):
            rust = pol.evaluate(episodes=6, budget=budget)
            py = pushwork.evaluate(pol.act, config=pol.task_config, cost=pol.cost or "none", episodes=6,
                                   budget=budget)
            for k in KEYS + (("within_budget",) if budget else ()):
                assert same(rust[k], py[k]), (path.name, budget, k, rust[k], py[k])
            if budget is None:
                assert rust["over_budget_rate"] == 0 and all(r["summary"]["budget"] is None for r in rust["runs"])


def test_evaluate_budget_refusals():
    _, pol = loadable()[0]
    for bad, match in [("0.5x", "factor"), ("lots", "not a budget"), ("-3J", "joules")]:
        with pytest.raises(PushworkError, match=match):
            pol.evaluate(episodes=1, budget=bad)
        with pytest.raises(PushworkError, match=match):
            pushwork.evaluate(pol.act, config=pol.task_config, cost=pol.cost or "none", episodes=1, budget=bad)
    with pytest.raises(TypeError, match="budget"):
        pol.evaluate(episodes=1, budget=1.5)


def test_bad_policy_input():
    _, pol = loadable()[0]
    n = pol.observation_size
    with pytest.raises(PushworkError, match="length"):
        pol.act(np.zeros(n + 1, dtype=np.float32))
    with pytest.raises(PushworkError, match="finite"):
        pol.act(np.full(n, np.nan, dtype=np.float32))
    with pytest.raises(TypeError):
        pol.act(["a"] * n)
    with pytest.raises(PushworkError, match="parse"):
        pushwork.Policy.from_json('{"format": "pushwork-policy"}')
    with pytest.raises(PushworkError, match="read"):
        pushwork.Policy("/nonexistent/policy.json")


def test_evaluate_takes_drawn_and_named_scenes_as_the_cli_does(cli, root):
    import subprocess

    path = root / "web" / "policies" / "mass-aware.json"
    pol = pushwork.Policy(str(path))
    for scenes, extra in [("random", ["--scene-seed", "4242"]), ("mass-near-1", [])]:
        rep = pol.evaluate(episodes=5, seed=17, start_noise=0.0, scenes=scenes, scene_seed=4242, budget="2x",
                           scripted=scenes == "random")
        out = subprocess.run([cli, "eval", "--policy", str(path), "--episodes", "5", "--seed", "17", "--start-noise",
                              "0", "--scenes", scenes, "--budget-rule", "2x", "--json"]
                             + extra + (["--scripted"] if scenes == "random" else []),
                             check=True, capture_output=True, text=True).stdout
        want = json.loads(out)
        for k in ("success_rate", "mean_energy_all", "within_budget", "lighter_rate", "quicker_rate", "mean_steps"):
            assert rep[k] == want[k], (scenes, k)
    # Drawn scenes differ from the task's own (the paper's eight configurations).
    own = pol.evaluate(episodes=5, seed=17, start_noise=0.0)
    drawn = pol.evaluate(episodes=5, seed=17, start_noise=0.0, scenes="random", scene_seed=4242)
    assert own["mean_least_energy"] != drawn["mean_least_energy"]
    for bad in (3, ["random"]):
        with pytest.raises(TypeError):
            pol.evaluate(episodes=1, scenes=bad)
    with pytest.raises(PushworkError) as e:
        pol.evaluate(episodes=1, scenes="stairs")
    assert "stairs" in str(e.value)


def test_a_sampled_evaluation_is_the_clis_and_records_its_actions(cli, root):
    import subprocess

    path = root / "web" / "policies" / "mass-aware.json"
    pol = pushwork.Policy(str(path))
    kw = dict(episodes=4, seed=23, start_noise=0.0, scenes="random", scene_seed=606, trajectories=True)
    sampled = pol.evaluate(sampled=True, **kw)
    out = subprocess.run([cli, "eval", "--policy", str(path), "--episodes", "4", "--seed", "23", "--start-noise", "0",
                          "--scenes", "random", "--scene-seed", "606", "--sampled", "--json", "--trajectories"],
                         check=True, capture_output=True, text=True).stdout
    want = json.loads(out)
    assert [r["actions"] for r in sampled["runs"]] == [r["actions"] for r in want["runs"]]
    assert sampled["success_rate"] == want["success_rate"]
    for r in sampled["runs"]:
        assert len(r["actions"]) == r["summary"]["steps"]
    greedy = pol.evaluate(**kw)
    assert [r["actions"] for r in greedy["runs"]] != [r["actions"] for r in sampled["runs"]]
    with pytest.raises(PushworkError, match="sampled"):
        pol.evaluate(episodes=1, sampled="yes")


def test_detour_gain_evaluates_where_a_detour_pays_as_the_cli_does(cli, root):
    import subprocess

    path = root / "web" / "policies" / "friction-aware.json"
    pol = pushwork.Policy(str(path))
    rep = pol.evaluate(episodes=3, seed=5, start_noise=0.0, scenes="random", scene_seed=808, detour_gain=1.3)
    out = subprocess.run([cli, "eval", "--policy", str(path), "--episodes", "3", "--seed", "5", "--start-noise", "0",
                          "--scenes", "random", "--scene-seed", "808", "--detour-gain", "1.3", "--json"],
                         check=True, capture_output=True, text=True).stdout
    want = json.loads(out)
    for k in ("success_rate", "mean_energy_all", "mean_least_energy"):
        assert rep[k] == want[k], k
    for r in rep["runs"]:
        assert r["slippery_reaches_goal"] and r["straight_energy"] >= 1.3 * r["summary"]["least_energy"]
    with pytest.raises(PushworkError, match="detour_gain"):
        pol.evaluate(episodes=1, detour_gain=1.3)
