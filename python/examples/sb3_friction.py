"""Stable-Baselines3 PPO on `pushwork/Friction-v1`, evaluated with `pushwork eval`'s metrics.

Optional dependency, not run in CI (it pulls PyTorch, about 700 MB):

    python/.venv/bin/pip install "stable-baselines3>=2.3"
    python/.venv/bin/python python/examples/sb3_friction.py --steps 300000 [--cost none]

It trains SB3's PPO on 8 envs (DummyVecEnv over the Gymnasium env), then runs the greedy
evaluation that `pushwork eval` runs (30 episodes, seeds 0..29, start noise 0.05, no shaping)
through `pushwork.evaluate`, and, when a shipped policy of the same cost variant exists, the same
evaluation of it for comparison. The friction task's reward is sparse for PPO without shaping;
`--shaping 10` trains with the shaping pushwork's own trainer uses (docs/training.md).
"""

import argparse
import math
import pathlib

import gymnasium as gym

import pushwork

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=300_000)
    ap.add_argument("--cost", default="pushing-running", choices=pushwork.COST_VARIANTS)
    ap.add_argument("--shaping", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--episodes", type=int, default=30)
    args = ap.parse_args()

    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.env_util import make_vec_env
    except ImportError:
        raise SystemExit("needs stable-baselines3: pip install 'stable-baselines3>=2.3'")

    cfg = pushwork.task_config("friction")
    cfg["shaping"] = args.shaping
    cfg["start_noise"] = 0.05

    def make():
        return gym.make("pushwork/Friction-v1", cost=args.cost, config=cfg)

    venv = make_vec_env(make, n_envs=8, seed=args.seed)
    model = PPO("MlpPolicy", venv, n_steps=512, batch_size=512, gamma=0.99, gae_lambda=0.95, ent_coef=0.01,
                learning_rate=3e-4, seed=args.seed, verbose=1)
    model.learn(total_timesteps=args.steps)

    def act(obs):
        action, _ = model.predict(obs, deterministic=True)
        return int(action)

    def show(name, r):
        alpha = r["median_alpha"]
        print(f"{name}: success {r['success_rate']:.2f}, energy of successes {r['mean_energy']:.1f} J, "
              f"median alpha {alpha if math.isnan(alpha) else round(alpha, 3)}, mean steps {r['mean_steps']:.1f}")

    show("SB3 PPO", pushwork.evaluate(act, task="friction", cost=args.cost, episodes=args.episodes))
    shipped = ROOT / "web" / "policies" / f"friction-{args.cost}.json"
    if shipped.exists():
        try:
            show(f"shipped {shipped.name}", pushwork.Policy(shipped).evaluate(episodes=args.episodes))
        except pushwork.PushworkError as e:
            print(f"shipped {shipped.name}: {e}")


if __name__ == "__main__":
    main()
