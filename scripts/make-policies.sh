#!/usr/bin/env bash
# Regenerates the policies the lab ships (web/policies/*.json) with the commands recorded in
# them. Training is deterministic (same command, same bytes, any thread count), so this
# reproduces the committed files exactly. About 25 minutes on 2 cores for all but the
# physics-aware ones (see below).
# Usage: scripts/make-policies.sh [name ...]   (default: every policy below)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --locked --bin pushwork >/dev/null
pw=target/release/pushwork
out=web/policies

declare -A args=(
  # The friction task (Section 5.1): no physical cost, the paper's cost-aware reward, and an
  # energy budget (PPO-Lagrangian) that makes the box keep to the slippery band.
  [friction-none]="--task friction --cost none --seed 1 --steps 1000000 --shaping 10"
  [friction-pushing-running]="--task friction --cost pushing-running --seed 1 --steps 1000000 --shaping 10"
  # (3M steps: within 1M no budget run kept its success; docs/results.md has the attempts.)
  [friction-budget-90]="--task friction --cost none --seed 1 --steps 3000000 --shaping 10 --budget 90 --budget-max 1.3"
  # The paper's mass task (Section 5.2), one policy over all eight configurations, observing in
  # the robot's frame.
  [mass-none]="--task mass --cost none --seed 1 --steps 1000000 --shaping 30 --observation robot"
  [mass-pushing-running]="--task mass --cost pushing-running --seed 1 --steps 1000000 --shaping 30 --observation robot"
  # mass-near: the heavy box nearer the robot than the light one.
  [mass-near-none]="--task mass-near --cost none --seed 1 --steps 1000000 --shaping 30 --observation robot"
  [mass-near-pushing-running]="--task mass-near --cost pushing-running --seed 1 --steps 1000000 --shaping 30 --observation robot"
  [mass-near-budget-60]="--task mass-near --cost none --seed 1 --steps 1000000 --shaping 30 --observation robot --budget 60"
  # The physics-aware policies (docs/training.md): any scene of the task's distribution, the
  # floor, the masses, the goal and the episode's energy budget observed; the budget is drawn per
  # episode (none in 30%, else 1.1 to 2.5 or 3 times the scene's least energy) after the first
  # quarter or 30% of training. mass-aware: three runs (below the table). friction-aware: four
  # runs, each fine-tuning the one before (--from): the base over drawn scenes (stage 1, 24M steps,
  # below the table), then 30% of the scenes the paper's own (stage 2, 10M, its own floor and box),
  # then 30% the paper's layout with drawn floors and masses (stage 3, 8M), then (8M) the
  # scene-descent observation (each box's cheapest way, docs/training.md) with 30% of the draws
  # scenes where a detour along the slippery band pays. About 36 minutes on both cores for the
  # first three and 18 for the last (docs/training.md).
  [friction-aware]="--task friction --cost none --seed 4 --steps 8000000 --shaping 10 --start-noise 0 --observation scene-descent --scenes random --budget-rule drawn:0.3:1.1-2.5 --approach-shaping 2 --behind-share 0.3 --named-share 0.3 --named-noise 0.3 --detour-share 0.3 --detour-gain 1.3 --energy-shaping 10 --from target/policy-stages/friction-aware-3.json --lr 0.0001 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
  [mass-aware]="--task mass --cost none --seed 6 --steps 6000000 --shaping 30 --start-noise 0 --observation scene --scenes random --budget-rule drawn:0.3:1.1-3 --over-budget-reward -600 --approach-shaping 5 --behind-share 0.3 --energy-shaping 10 --scene scripts/mass-aware-scene.json --from target/policy-stages/mass-aware-2.json --lr 0.0001 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
)

# The runs friction-aware and mass-aware fine-tune, in order (written to target/policy-stages/).
stages=target/policy-stages
friction_aware_stages=(
  "--task friction --cost none --seed 1 --steps 24000000 --shaping 10 --start-noise 0 --observation scene --scenes random --budget-rule drawn:0.3:1.1-2.5 --approach-shaping 2 --behind-share 0.3 --budget-after 0.25 --energy-shaping 10 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
  "--task friction --cost none --seed 2 --steps 10000000 --shaping 10 --start-noise 0 --observation scene --scenes random --budget-rule drawn:0.3:1.1-2.5 --approach-shaping 2 --behind-share 0.3 --named-share 0.3 --named-noise 0.3 --named-physics own --energy-shaping 10 --from $stages/friction-aware-1.json --lr 0.0001 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
  "--task friction --cost none --seed 3 --steps 8000000 --shaping 10 --start-noise 0 --observation scene --scenes random --budget-rule drawn:0.3:1.1-2.5 --approach-shaping 2 --behind-share 0.3 --named-share 0.3 --named-noise 0.3 --energy-shaping 10 --from $stages/friction-aware-2.json --lr 0.0001 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
)

# mass-aware: its recipe (`Recipe::aware`, the seed sweep's), then 6M steps with a reward of -3
# per step and +100 on success (scripts/mass-aware-scene.json: the mass task with that reward) and
# -600 for the step that spends more than the budget; the shipped file is 6M more of the same
# (docs/training.md). About 45 minutes on one core for the first, 11 each for the others.
mass_aware_stages=(
  "--task mass --cost none --seed 1 --steps 14000000 --shaping 30 --start-noise 0 --observation scene --scenes random --budget-rule drawn:0.3:1.1-3 --approach-shaping 5 --behind-share 0.3 --budget-after 0.3 --energy-shaping 10 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
  "--task mass --cost none --seed 5 --steps 6000000 --shaping 30 --start-noise 0 --observation scene --scenes random --budget-rule drawn:0.3:1.1-3 --over-budget-reward -600 --approach-shaping 5 --behind-share 0.3 --energy-shaping 10 --scene scripts/mass-aware-scene.json --from $stages/mass-aware-1.json --lr 0.0001 --num-envs 32 --minibatch 1024 --epochs 4 --hidden 128,128"
)

names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  names=(friction-none friction-pushing-running friction-budget-90 mass-none mass-pushing-running
         mass-near-none mass-near-pushing-running mass-near-budget-60 friction-aware mass-aware)
fi
for name in "${names[@]}"; do
  [ -n "${args[$name]:-}" ] || { echo "unknown policy: $name" >&2; exit 2; }
  echo "== $name"
  chain=()
  case "$name" in
    friction-aware) chain=("${friction_aware_stages[@]}") ;;
    mass-aware) chain=("${mass_aware_stages[@]}") ;;
  esac
  if [ ${#chain[@]} -gt 0 ]; then
    mkdir -p "$stages"
    for k in "${!chain[@]}"; do
      echo "== $name, stage $((k + 1)) of $((${#chain[@]} + 1))"
      # shellcheck disable=SC2086
      "$pw" train ${chain[$k]} --quiet --out "$stages/$name-$((k + 1)).json"
    done
  fi
  noise="--start-noise 0.05"
  case " ${args[$name]} " in *" --start-noise "*) noise="" ;; esac
  # shellcheck disable=SC2086
  "$pw" train ${args[$name]} $noise --quiet --out "$out/$name.json"
  rm -f "$out/$name.csv"
done
