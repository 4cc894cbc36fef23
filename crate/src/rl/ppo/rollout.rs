//! One env's rollout: the env, its own action-sampling generator, and everything the update reads
//! of its `num_steps` steps. The reward and, under an energy budget, the cost are the same kind of
//! [`Signal`] (per-step values, their critic's values, the bootstrap on truncation and the value
//! after the rollout), so GAE reads both alike.

use crate::env::{Environment, EpisodeSummary, Transition};
use crate::error::Error;
use crate::math::{uniform, SeededRng};
use crate::rl::nn::Mlp;
use crate::rl::policy::{sample_index, Policy, PolicyScratch};
use crate::rl::ppo::gae::Trajectory;
use crate::rl::ppo::lagrangian::BudgetConfig;

/// A signal of a rollout that a critic estimates: the reward, or the cost under a budget.
#[derive(Clone, Debug, Default)]
pub(crate) struct Signal {
    /// Each step's value of the signal (the reward scaled by the return std, or the cost).
    pub(crate) per_step: Vec<f32>,
    /// The critic's value of each step's observation.
    pub(crate) values: Vec<f32>,
    /// The critic's value of the final observation where a step truncated (0 elsewhere).
    pub(crate) bootstrap: Vec<f32>,
    /// The critic's value of the observation after the rollout's last step.
    pub(crate) last_value: f32,
}

impl Signal {
    fn new(t: usize) -> Self {
        Signal { per_step: vec![0.0; t], values: vec![0.0; t], bootstrap: vec![0.0; t], last_value: 0.0 }
    }
}

/// The cost side of a rollout under a budget: the cost critic and the budget.
#[derive(Clone, Copy)]
pub(crate) struct CostSide<'a> {
    pub(crate) critic: &'a Mlp,
    pub(crate) budget: &'a BudgetConfig,
}

/// Per-env rollout state and storage (env-major, so that envs roll out independently).
pub(crate) struct Rollout<E> {
    pub(crate) env: E,
    rng: SeededRng,
    episode_seed: u64,
    discounted: f64,
    /// Normalised observations (what the networks saw).
    pub(crate) obs: Vec<f32>,
    /// Raw observations (what the observation statistics learn from).
    pub(crate) raw_obs: Vec<f32>,
    pub(crate) actions: Vec<u32>,
    pub(crate) logp: Vec<f32>,
    pub(crate) probs: Vec<f32>,
    pub(crate) terminated: Vec<bool>,
    pub(crate) truncated: Vec<bool>,
    /// The discounted return so far at each step (what reward scaling learns from).
    pub(crate) returns_seen: Vec<f32>,
    /// The episodes that ended in this rollout.
    pub(crate) finished: Vec<EpisodeSummary>,
    /// The reward.
    pub(crate) reward: Signal,
    /// Under a budget, the cost: each step's energy over the budget.
    pub(crate) cost: Signal,
    scratch: PolicyScratch,
    xbuf: Vec<f32>,
    cost_bufs: [Vec<f32>; 2],
}

impl<E: Environment> Rollout<E> {
    /// The rollout storage of an env for `t` steps of `o` observations and `a` actions.
    pub(crate) fn new(env: E, rng: SeededRng, episode_seed: u64, t: usize, o: usize, a: usize) -> Self {
        Rollout {
            env,
            rng,
            episode_seed,
            discounted: 0.0,
            obs: vec![0.0; t * o],
            raw_obs: vec![0.0; t * o],
            actions: vec![0; t],
            logp: vec![0.0; t],
            probs: vec![0.0; t * a],
            terminated: vec![false; t],
            truncated: vec![false; t],
            returns_seen: vec![0.0; t],
            finished: Vec::new(),
            reward: Signal::new(t),
            cost: Signal::new(t),
            scratch: PolicyScratch::default(),
            xbuf: vec![0.0; o],
            cost_bufs: [Vec::new(), Vec::new()],
        }
    }

    /// The cost critic's value of the env's current observation (normalised as the policy
    /// normalises it).
    fn cost_value(&mut self, policy: &Policy, side: CostSide<'_>) -> f32 {
        policy.normalise(self.env.observation(), &mut self.xbuf);
        let mut v = [0.0f32];
        side.critic.forward_one(&self.xbuf, &mut v, &mut self.cost_bufs);
        v[0]
    }

    /// Steps the env `t` times with actions sampled from `policy`, recording everything the
    /// update needs; rewards are divided by `ret_std` (reward scaling).
    pub(crate) fn run(
        &mut self,
        policy: &Policy,
        cost: Option<CostSide<'_>>,
        t: usize,
        gamma: f64,
        ret_std: f64,
    ) -> Result<(), Error> {
        let (o, a) = (policy.observation_size(), policy.action_count());
        self.finished.clear();
        for step in 0..t {
            let raw = self.env.observation();
            self.raw_obs[step * o..(step + 1) * o].copy_from_slice(raw);
            policy.normalise(raw, &mut self.xbuf);
            self.obs[step * o..(step + 1) * o].copy_from_slice(&self.xbuf);
            let (value, _) = policy.evaluate(raw, &mut self.scratch);
            let probs = &self.scratch.probs;
            let action = sample_index(probs, uniform(&mut self.rng) as f32);
            self.probs[step * a..(step + 1) * a].copy_from_slice(probs);
            self.logp[step] = libm::logf(probs[action].max(1e-30));
            self.actions[step] = action as u32;
            self.reward.values[step] = value;
            if let Some(side) = cost {
                let mut v = [0.0f32];
                side.critic.forward_one(&self.obs[step * o..(step + 1) * o], &mut v, &mut self.cost_bufs);
                self.cost.values[step] = v[0];
            }
            let phi0 = match cost {
                Some(side) if side.budget.shape_cost => {
                    self.env.keep_energy_to_go();
                    self.env.energy_to_go()
                }
                _ => 0.0,
            };
            let Transition { reward: r, energy, terminated: term, truncated: trunc } =
                self.env.step_env(action)?;
            if let Some(side) = cost {
                let g = side.budget.cost_gamma.unwrap_or(gamma);
                let shaped = if side.budget.shape_cost { g * self.env.energy_to_go() - phi0 } else { 0.0 };
                self.cost.per_step[step] =
                    ((energy.of(side.budget.energy) + shaped) / side.budget.joules) as f32;
            }
            self.discounted = self.discounted * gamma + r;
            self.returns_seen[step] = self.discounted as f32;
            self.reward.per_step[step] = (r / ret_std) as f32;
            self.terminated[step] = term;
            self.truncated[step] = trunc;
            self.reward.bootstrap[step] = 0.0;
            self.cost.bootstrap[step] = 0.0;
            if term || trunc {
                if trunc {
                    let (v, _) = policy.evaluate(self.env.observation(), &mut self.scratch);
                    self.reward.bootstrap[step] = v;
                    if let Some(side) = cost {
                        self.cost.bootstrap[step] = self.cost_value(policy, side);
                    }
                }
                self.finished.push(self.env.summary());
                self.discounted = 0.0;
                self.episode_seed = self.episode_seed.wrapping_add(0x632b_e59b_d9b4_e019);
                self.env.reset_env(self.episode_seed)?;
            }
        }
        let (v, _) = policy.evaluate(self.env.observation(), &mut self.scratch);
        self.reward.last_value = v;
        if let Some(side) = cost {
            self.cost.last_value = self.cost_value(policy, side);
        }
        Ok(())
    }

    /// A signal's steps as GAE reads them.
    pub(crate) fn trajectory<'a>(&'a self, signal: &'a Signal) -> Trajectory<'a> {
        Trajectory {
            rewards: &signal.per_step,
            values: &signal.values,
            terminated: &self.terminated,
            truncated: &self.truncated,
            bootstrap: &signal.bootstrap,
            last_value: signal.last_value,
        }
    }
}
