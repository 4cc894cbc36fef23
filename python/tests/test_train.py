"""`pushwork.train`: the Rust PPO from Python writes the same files as `pushwork train`."""

import subprocess

import pytest

import pushwork
from pushwork import PushworkError

SMALL = {"num_envs": 4, "num_steps": 64, "minibatch_size": 64, "update_epochs": 2}


def test_train_writes_the_cli_files_byte_for_byte(tmp_path, cli):
    out = tmp_path / "p.json"
    cmd = [cli, "train", "--task", "friction", "--cost", "pushing-running", "--seed", "3", "--steps", "768",
           "--num-envs", "4", "--num-steps", "64", "--minibatch", "64", "--epochs", "2", "--out", str(out)]
    subprocess.run(cmd, check=True, capture_output=True)
    cli_policy, cli_csv = out.read_bytes(), out.with_suffix(".csv").read_bytes()
    out.unlink()
    seen = []
    trained = pushwork.train(task="friction", cost="pushing-running", seed=3, steps=768, ppo=SMALL,
                             out=out, progress=seen.append, threads=1)
    assert out.read_bytes() == cli_policy
    assert out.with_suffix(".csv").read_bytes() == cli_csv
    assert [s["update"] for s in seen] == [1, 2, 3] and seen[-1]["global_step"] == 768
    assert trained.history == seen
    assert trained.policy.command == pushwork.training.command(str(out), task="friction", seed=3, steps=768,
                                                               ppo=SMALL)
    assert trained.policy.command.startswith("pushwork train --task friction")
    # The policy acts.
    env = trained.policy.make_env()
    obs, _ = env.reset(seed=0)
    assert 0 <= trained.policy.act(obs) < 4


def test_threads_do_not_change_training():
    a = pushwork.train(steps=512, ppo=SMALL, seed=5, threads=1).policy.to_json()
    b = pushwork.train(steps=512, ppo=SMALL, seed=5, threads=2).policy.to_json()
    assert a == b


def test_progress_exception_stops_training():
    calls = []

    def boom(stats):
        calls.append(stats)
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        pushwork.train(steps=2048, ppo=SMALL, progress=boom)
    assert len(calls) == 1


def test_bad_recipes():
    with pytest.raises(PushworkError, match="unknown recipe field `learning_rate`"):
        pushwork.train(steps=512, learning_rate=0.1)
    with pytest.raises(PushworkError, match="unknown field"):
        pushwork.train(steps=512, ppo={"lr": 0.1})
    with pytest.raises(PushworkError, match="learning_rate"):
        pushwork.train(steps=512, ppo={"learning_rate": float("nan")})
    with pytest.raises(PushworkError, match="cost variant"):
        pushwork.train(steps=512, cost="cheap")
    # Inside a tagged option (a budget rule's kind and its fields), as at the top.
    with pytest.raises(PushworkError, match="unknown field `factor` for kind `joules`"):
        pushwork.train(steps=512, drawn_scenes=True, observation="scene", budget_rule={"kind": "joules", "joules": 90, "factor": 2})
    with pytest.raises(PushworkError, match="missing field `joules`"):
        pushwork.train(steps=512, drawn_scenes=True, observation="scene", budget_rule={"kind": "joules"})
    with pytest.raises(TypeError):
        pushwork.train(steps=512, progress=3)


def test_training_releases_the_gil():
    import threading

    counter = [0]
    done = threading.Event()

    def spin():
        while not done.is_set():
            counter[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    before = counter[0]
    pushwork.train(steps=1024, ppo=SMALL, threads=1)
    during = counter[0] - before
    done.set()
    t.join()
    assert during > 1000, during
