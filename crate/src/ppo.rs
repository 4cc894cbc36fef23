//! PPO, the whole algorithm in one file (after CleanRL's `ppo.py`): vectorised rollouts, GAE with
//! the bootstrap on truncation (never on termination), the clipped surrogate, the (optionally
//! clipped) value loss, the entropy bonus and an optional KL penalty (the paper's RLlib setting),
//! per-minibatch advantage normalisation, gradient-norm clipping, learning-rate annealing,
//! minibatch epochs, KL early stop, and CleanRL's diagnostics.
//!
//! Determinism: every env has its own action-sampling generator and the rollout of each env is
//! independent; gradients are summed over fixed chunks of a minibatch in a fixed order. So a given
//! seed gives bit-identical training whatever the number of threads.

use rand_xoshiro::rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::cartpole::CartPole;
use crate::env::{uniform, Env, EnvRng, EpisodeSummary};
use crate::error::Error;
use crate::nn::{Adam, Mlp, Tape};

/// What PPO needs of an environment.
pub trait Environment: Send {
    /// Observation length.
    fn observation_size(&self) -> usize;
    /// Number of discrete actions.
    fn action_count(&self) -> usize;
    /// Starts an episode.
    fn reset_env(&mut self, seed: u64) -> Result<(), Error>;
    /// One step: `(reward, terminated, truncated)`.
    fn step_env(&mut self, action: usize) -> Result<(f64, bool, bool), Error>;
    /// The current observation.
    fn observation(&self) -> &[f32];
    /// The episode so far.
    fn summary(&self) -> EpisodeSummary;
}

impl Environment for Env {
    fn observation_size(&self) -> usize {
        Env::observation_size(self)
    }
    fn action_count(&self) -> usize {
        Env::action_count(self)
    }
    fn reset_env(&mut self, seed: u64) -> Result<(), Error> {
        self.reset(seed).map(|_| ())
    }
    fn step_env(&mut self, action: usize) -> Result<(f64, bool, bool), Error> {
        let s = self.step(action as i64)?;
        Ok((s.reward, s.terminated, s.truncated))
    }
    fn observation(&self) -> &[f32] {
        self.obs()
    }
    fn summary(&self) -> EpisodeSummary {
        self.recorder().summary
    }
}

impl Environment for CartPole {
    fn observation_size(&self) -> usize {
        4
    }
    fn action_count(&self) -> usize {
        2
    }
    fn reset_env(&mut self, seed: u64) -> Result<(), Error> {
        self.reset(seed);
        Ok(())
    }
    fn step_env(&mut self, action: usize) -> Result<(f64, bool, bool), Error> {
        self.step(action)
    }
    fn observation(&self) -> &[f32] {
        self.obs()
    }
    fn summary(&self) -> EpisodeSummary {
        CartPole::summary(self)
    }
}

/// PPO's hyperparameters. `validate` derives nothing silently: impossible combinations are errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Parallel environments (default: 16).
    pub num_envs: usize,
    /// Steps per environment per rollout (default: 256; a batch of 4096).
    pub num_steps: usize,
    /// Environment steps to train for (default: 1,000,000).
    pub total_steps: u64,
    /// Adam's learning rate (default: 3e-4).
    pub learning_rate: f32,
    /// Anneal the learning rate linearly to 0 over training (default: true).
    pub anneal_lr: bool,
    /// Discount (default: 0.99).
    pub gamma: f32,
    /// GAE lambda (default: 0.95).
    pub gae_lambda: f32,
    /// Minibatch size (default: 512); the batch is shuffled each epoch, a remainder is left out.
    pub minibatch_size: usize,
    /// Epochs over each batch (default: 10).
    pub update_epochs: usize,
    /// Normalise advantages per minibatch (default: true).
    pub norm_adv: bool,
    /// Surrogate clipping coefficient (default: 0.2).
    pub clip_coef: f32,
    /// Clip the value loss around the old values with `clip_coef` (default: true).
    pub clip_vloss: bool,
    /// Entropy bonus coefficient (default: 0.01).
    pub ent_coef: f32,
    /// Value loss coefficient (default: 0.5).
    pub vf_coef: f32,
    /// Gradient norm clip (default: 0.5).
    pub max_grad_norm: f32,
    /// Stop an update's epochs once the approximate KL exceeds this (default: none).
    pub target_kl: Option<f32>,
    /// Initial coefficient of a KL(old || new) penalty, adapted as RLlib does towards
    /// `kl_target` (default: 0, no penalty).
    pub kl_coef: f32,
    /// Target KL of the adaptive penalty (default: 0.01).
    pub kl_target: f32,
    /// Hidden layer widths of the actor and of the critic, tanh (default: [64, 64]).
    pub hidden: Vec<usize>,
    /// Normalise observations by running mean and variance (default: true).
    pub normalize_obs: bool,
    /// Scale rewards by the running std of discounted returns, as CleanRL's wrapper (default: true).
    pub normalize_rewards: bool,
    /// Threads for rollouts and gradients, 0 for all cores (default: 0; native only). Results do
    /// not depend on it, so it is not saved.
    #[serde(skip)]
    pub threads: usize,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            num_envs: 16,
            num_steps: 256,
            total_steps: 1_000_000,
            learning_rate: 3e-4,
            anneal_lr: true,
            gamma: 0.99,
            gae_lambda: 0.95,
            minibatch_size: 512,
            update_epochs: 10,
            norm_adv: true,
            clip_coef: 0.2,
            clip_vloss: true,
            ent_coef: 0.01,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: None,
            kl_coef: 0.0,
            kl_target: 0.01,
            hidden: vec![64, 64],
            normalize_obs: true,
            normalize_rewards: true,
            threads: 0,
        }
    }
}

impl PpoConfig {
    /// The paper's RLlib settings: lr 1e-4, batch 4000 (10 workers x 400 steps), minibatch 512,
    /// GAE lambda 0.98, clip 0.35, no entropy bonus, KL penalty 0.2 with target 0.01, 2M steps;
    /// RLlib's defaults for the rest (gamma 0.99, 30 epochs, two hidden layers of 256, tanh).
    pub fn paper() -> Self {
        PpoConfig {
            num_envs: 10,
            num_steps: 400,
            total_steps: 2_000_000,
            learning_rate: 1e-4,
            anneal_lr: false,
            gae_lambda: 0.98,
            update_epochs: 30,
            clip_coef: 0.35,
            ent_coef: 0.0,
            vf_coef: 1.0,
            kl_coef: 0.2,
            kl_target: 0.01,
            hidden: vec![256, 256],
            normalize_obs: false,
            normalize_rewards: false,
            ..PpoConfig::default()
        }
    }

    /// A preset by name: `default` or `paper`.
    pub fn preset(name: &str) -> Result<Self, Error> {
        match name {
            "default" => Ok(Self::default()),
            "paper" => Ok(Self::paper()),
            _ => Err(Error::UnknownName { what: "PPO preset", name: name.to_string() }),
        }
    }

    /// Steps per rollout (num_envs x num_steps).
    pub fn batch_size(&self) -> usize {
        self.num_envs * self.num_steps
    }

    /// Number of rollout-and-update iterations of a full training run.
    pub fn num_updates(&self) -> u64 {
        self.total_steps.div_ceil(self.batch_size() as u64)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        let int = |f: &str, x: usize, lo: usize, hi: usize| {
            if x < lo || x > hi {
                Err(Error::invalid(f, format!("must be within [{lo}, {hi}], not {x}")))
            } else {
                Ok(())
            }
        };
        int("num_envs", self.num_envs, 1, 1024)?;
        int("num_steps", self.num_steps, 1, 100_000)?;
        int("minibatch_size", self.minibatch_size, 1, self.batch_size())?;
        int("update_epochs", self.update_epochs, 1, 1000)?;
        int("threads", self.threads, 0, 1024)?;
        if self.total_steps == 0 || self.total_steps > 10_000_000_000 {
            return Err(Error::invalid("total_steps", "must be 1 to 1e10"));
        }
        let real =
            |f: &str, x: f32, lo: f32, hi: f32| crate::tasks::check_range(f, x as f64, lo as f64, hi as f64);
        real("learning_rate", self.learning_rate, 0.0, 1.0)?;
        real("gamma", self.gamma, 0.0, 1.0)?;
        real("gae_lambda", self.gae_lambda, 0.0, 1.0)?;
        real("clip_coef", self.clip_coef, 0.0, 10.0)?;
        real("ent_coef", self.ent_coef, 0.0, 10.0)?;
        real("vf_coef", self.vf_coef, 0.0, 100.0)?;
        real("max_grad_norm", self.max_grad_norm, 0.0, 1e6)?;
        real("kl_coef", self.kl_coef, 0.0, 100.0)?;
        real("kl_target", self.kl_target, 1e-6, 10.0)?;
        if let Some(k) = self.target_kl {
            real("target_kl", k, 1e-6, 10.0)?;
        }
        if self.hidden.is_empty() || self.hidden.len() > 8 || self.hidden.iter().any(|&h| h == 0 || h > 1024)
        {
            return Err(Error::invalid("hidden", "must list 1 to 8 widths of 1 to 1024"));
        }
        Ok(())
    }
}

/// Running mean and variance (Welford/Chan, in f64), for observation and return normalisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningMeanStd {
    /// Mean per component.
    pub mean: Vec<f64>,
    /// Variance per component.
    pub var: Vec<f64>,
    /// Samples seen (starts at 1e-4, as in Gymnasium).
    pub count: f64,
}

impl RunningMeanStd {
    /// Unit statistics for `n` components.
    pub fn new(n: usize) -> Self {
        RunningMeanStd { mean: vec![0.0; n], var: vec![1.0; n], count: 1e-4 }
    }

    /// Adds a batch of `rows` rows.
    pub fn update(&mut self, xs: &[f32], rows: usize) {
        let n = self.mean.len();
        if rows == 0 {
            return;
        }
        let mut bm = vec![0.0f64; n];
        let mut bv = vec![0.0f64; n];
        for r in 0..rows {
            for k in 0..n {
                bm[k] += xs[r * n + k] as f64;
            }
        }
        bm.iter_mut().for_each(|m| *m /= rows as f64);
        for r in 0..rows {
            for k in 0..n {
                let d = xs[r * n + k] as f64 - bm[k];
                bv[k] += d * d;
            }
        }
        bv.iter_mut().for_each(|v| *v /= rows as f64);
        let (ca, cb) = (self.count, rows as f64);
        let tot = ca + cb;
        for k in 0..n {
            let delta = bm[k] - self.mean[k];
            self.mean[k] += delta * cb / tot;
            let m2 = self.var[k] * ca + bv[k] * cb + delta * delta * ca * cb / tot;
            self.var[k] = m2 / tot;
        }
        self.count = tot;
    }
}

/// A trained policy: actor and critic networks and the observation normalisation they expect.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Policy {
    /// Observation to action logits.
    pub actor: Mlp,
    /// Observation to value.
    pub critic: Mlp,
    /// Mean subtracted from each observation component.
    pub obs_mean: Vec<f32>,
    /// Each component is divided by this (sqrt(var + 1e-8)).
    pub obs_std: Vec<f32>,
}

/// Observations are clipped to this many standard deviations after normalising.
const OBS_CLIP: f32 = 10.0;

impl Policy {
    /// A fresh policy with orthogonal init.
    pub fn new(obs: usize, actions: usize, hidden: &[usize], rng: &mut EnvRng) -> Policy {
        let mut a = vec![obs];
        a.extend_from_slice(hidden);
        let mut c = a.clone();
        a.push(actions);
        c.push(1);
        Policy {
            actor: Mlp::orthogonal(&a, 0.01, rng),
            critic: Mlp::orthogonal(&c, 1.0, rng),
            obs_mean: vec![0.0; obs],
            obs_std: vec![1.0; obs],
        }
    }

    /// Observation length.
    pub fn observation_size(&self) -> usize {
        self.actor.inputs()
    }

    /// Number of actions.
    pub fn action_count(&self) -> usize {
        self.actor.outputs()
    }

    /// Normalises an observation into `out`.
    pub fn normalise(&self, obs: &[f32], out: &mut [f32]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = ((obs[k] - self.obs_mean[k]) / self.obs_std[k]).clamp(-OBS_CLIP, OBS_CLIP);
        }
    }

    /// Checks shapes and values.
    pub fn validate(&self) -> Result<(), Error> {
        self.actor.validate("actor")?;
        self.critic.validate("critic")?;
        let n = self.actor.inputs();
        if self.critic.inputs() != n || self.critic.outputs() != 1 {
            return Err(Error::invalid("critic.sizes", "must take the actor's input and give one value"));
        }
        if self.obs_mean.len() != n || self.obs_std.len() != n {
            return Err(Error::Length {
                what: "observation normalisation",
                got: self.obs_mean.len(),
                expected: n,
            });
        }
        if self.obs_mean.iter().any(|x| !x.is_finite())
            || self.obs_std.iter().any(|x| !(x.is_finite() && *x > 0.0))
        {
            return Err(Error::invalid("obs_std", "normalisation must be finite with std > 0"));
        }
        Ok(())
    }

    /// Action probabilities and value of one observation.
    pub fn evaluate(&self, obs: &[f32], scratch: &mut PolicyScratch) -> (f32, usize) {
        scratch.ensure(self);
        self.normalise(obs, &mut scratch.x);
        self.actor.forward_one(&scratch.x, &mut scratch.logits, &mut scratch.bufs);
        softmax(&scratch.logits, &mut scratch.probs);
        let mut v = [0.0f32];
        self.critic.forward_one(&scratch.x, &mut v, &mut scratch.bufs);
        let greedy = argmax(&scratch.logits);
        (v[0], greedy)
    }

    /// The most probable action.
    pub fn act_greedy(&self, obs: &[f32], scratch: &mut PolicyScratch) -> usize {
        scratch.ensure(self);
        self.normalise(obs, &mut scratch.x);
        self.actor.forward_one(&scratch.x, &mut scratch.logits, &mut scratch.bufs);
        argmax(&scratch.logits)
    }
}

/// Buffers for single-observation inference (no allocation after the first call).
#[derive(Clone, Debug, Default)]
pub struct PolicyScratch {
    /// Normalised observation.
    pub x: Vec<f32>,
    /// Logits of the last call.
    pub logits: Vec<f32>,
    /// Probabilities of the last [`Policy::evaluate`].
    pub probs: Vec<f32>,
    bufs: [Vec<f32>; 2],
}

impl PolicyScratch {
    fn ensure(&mut self, p: &Policy) {
        self.x.resize(p.observation_size(), 0.0);
        self.logits.resize(p.action_count(), 0.0);
        self.probs.resize(p.action_count(), 0.0);
    }
}

fn argmax(xs: &[f32]) -> usize {
    let mut best = 0;
    for (i, x) in xs.iter().enumerate() {
        if *x > xs[best] {
            best = i;
        }
    }
    best
}

/// Softmax of `logits` into `out` (max-shifted).
pub fn softmax(logits: &[f32], out: &mut [f32]) {
    let m = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut s = 0.0;
    for (o, l) in out.iter_mut().zip(logits) {
        *o = libm::expf(l - m);
        s += *o;
    }
    out.iter_mut().for_each(|o| *o /= s);
}

/// GAE over one env's trajectory (CleanRL's reverse loop, with truncation handled):
/// `delta_t = r_t + gamma * next_value - v_t`, where the next value is 0 after a termination,
/// `bootstrap_t` (the value of the final observation) after a truncation, `values[t + 1]` inside an
/// episode and `last_value` after the rollout's last step; the advantage carries over only within an
/// episode. Returns the advantages into `adv`.
#[allow(clippy::too_many_arguments)]
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    terminated: &[bool],
    truncated: &[bool],
    bootstrap: &[f32],
    last_value: f32,
    gamma: f32,
    lambda: f32,
    adv: &mut [f32],
) {
    let t_len = rewards.len();
    let mut carry = 0.0f32;
    for t in (0..t_len).rev() {
        let next_value = if terminated[t] {
            0.0
        } else if truncated[t] {
            bootstrap[t]
        } else if t + 1 < t_len {
            values[t + 1]
        } else {
            last_value
        };
        let done = terminated[t] || truncated[t];
        let delta = rewards[t] + gamma * next_value - values[t];
        carry = delta + if done { 0.0 } else { gamma * lambda * carry };
        adv[t] = carry;
    }
}

/// Minibatch statistics of one update, CleanRL's diagnostics among them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Update index (from 1).
    pub update: u64,
    /// Environment steps so far.
    pub global_step: u64,
    /// Learning rate used.
    pub learning_rate: f32,
    /// Policy (surrogate) loss, mean over minibatches.
    pub pg_loss: f32,
    /// Value loss.
    pub v_loss: f32,
    /// Mean entropy of the policy.
    pub entropy: f32,
    /// Approximate KL(old || new), CleanRL's `((ratio - 1) - log ratio).mean()`.
    pub approx_kl: f32,
    /// Fraction of samples whose ratio left the clip range.
    pub clipfrac: f32,
    /// Explained variance of the values on the batch's returns.
    pub explained_variance: f32,
    /// KL penalty coefficient after adaptation.
    pub kl_coef: f32,
    /// Epochs run (fewer than configured after a KL early stop).
    pub epochs: usize,
    /// Episodes that ended in this rollout.
    pub episodes: usize,
    /// Their mean return (NaN if none).
    pub mean_return: f64,
    /// Their success rate (NaN if none).
    pub success_rate: f64,
    /// Mean pushing energy of the successful ones (NaN if none).
    pub success_energy: f64,
    /// Mean exact friction work of the successful ones (NaN if none).
    pub success_exact_work: f64,
}

/// Per-env rollout state and storage (env-major, so that envs roll out independently).
struct Worker<E> {
    env: E,
    rng: EnvRng,
    episode_seed: u64,
    discounted: f64,
    obs: Vec<f32>,
    actions: Vec<u32>,
    logp: Vec<f32>,
    probs: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    bootstrap: Vec<f32>,
    raw_obs: Vec<f32>,
    returns_seen: Vec<f32>,
    finished: Vec<EpisodeSummary>,
    last_value: f32,
    scratch: PolicyScratch,
    xbuf: Vec<f32>,
}

/// Everything a running training owns; it can be saved and resumed bit for bit (envs restart their
/// episodes on resume).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainerState {
    /// Hyperparameters.
    pub config: PpoConfig,
    /// Current policy.
    pub policy: Policy,
    /// Adam state of the actor.
    pub adam_actor: Adam,
    /// Adam state of the critic.
    pub adam_critic: Adam,
    /// Observation statistics.
    pub obs_rms: RunningMeanStd,
    /// Discounted-return statistics (reward scaling).
    pub ret_rms: RunningMeanStd,
    /// Current KL penalty coefficient.
    pub kl_coef: f32,
    /// Updates done.
    pub updates: u64,
    /// Environment steps done.
    pub global_step: u64,
    /// Seed of the trainer's own generator, advanced per update.
    pub seed: u64,
}

/// The PPO trainer over N environments of type E.
pub struct Trainer<E: Environment> {
    state: TrainerState,
    workers: Vec<Worker<E>>,
    rng: EnvRng,
    batch: Batch,
    collected: bool,
}

#[derive(Default)]
struct Batch {
    obs: Vec<f32>,
    actions: Vec<u32>,
    logp: Vec<f32>,
    probs: Vec<f32>,
    values: Vec<f32>,
    adv: Vec<f32>,
    returns: Vec<f32>,
    order: Vec<usize>,
}

/// Samples of a minibatch processed together (the unit of gradient summation).
const CHUNK: usize = 128;

impl<E: Environment> Trainer<E> {
    /// A trainer over `envs` (one per `num_envs`), seeded.
    pub fn new(envs: Vec<E>, config: PpoConfig, seed: u64) -> Result<Self, Error> {
        config.validate()?;
        if envs.len() != config.num_envs {
            return Err(Error::Length { what: "envs", got: envs.len(), expected: config.num_envs });
        }
        let obs = envs[0].observation_size();
        let actions = envs[0].action_count();
        let mut rng = EnvRng::seed_from_u64(seed);
        let policy = Policy::new(obs, actions, &config.hidden, &mut rng);
        let state = TrainerState {
            adam_actor: Adam::new(policy.actor.params.len()),
            adam_critic: Adam::new(policy.critic.params.len()),
            obs_rms: RunningMeanStd::new(obs),
            ret_rms: RunningMeanStd::new(1),
            kl_coef: config.kl_coef,
            policy,
            config,
            updates: 0,
            global_step: 0,
            seed,
        };
        Self::from_state(envs, state)
    }

    /// Resumes a saved training over fresh envs.
    pub fn from_state(envs: Vec<E>, state: TrainerState) -> Result<Self, Error> {
        state.config.validate()?;
        state.policy.validate()?;
        let cfg = &state.config;
        if envs.len() != cfg.num_envs {
            return Err(Error::Length { what: "envs", got: envs.len(), expected: cfg.num_envs });
        }
        if envs.iter().any(|e| {
            e.observation_size() != state.policy.observation_size()
                || e.action_count() != state.policy.action_count()
        }) {
            return Err(Error::invalid("envs", "do not match the policy's observation or action sizes"));
        }
        let mut rng = EnvRng::seed_from_u64(state.seed ^ state.updates.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let t = cfg.num_steps;
        let (o, a) = (state.policy.observation_size(), state.policy.action_count());
        let mut workers = Vec::with_capacity(envs.len());
        for mut env in envs {
            let episode_seed = rng.next_u64();
            env.reset_env(episode_seed)?;
            workers.push(Worker {
                env,
                rng: EnvRng::seed_from_u64(rng.next_u64()),
                episode_seed,
                discounted: 0.0,
                obs: vec![0.0; t * o],
                actions: vec![0; t],
                logp: vec![0.0; t],
                probs: vec![0.0; t * a],
                values: vec![0.0; t],
                rewards: vec![0.0; t],
                terminated: vec![false; t],
                truncated: vec![false; t],
                bootstrap: vec![0.0; t],
                raw_obs: vec![0.0; t * o],
                returns_seen: vec![0.0; t],
                finished: Vec::new(),
                last_value: 0.0,
                scratch: PolicyScratch::default(),
                xbuf: vec![0.0; o],
            });
        }
        Ok(Trainer { state, workers, rng, batch: Batch::default(), collected: false })
    }

    /// The training state (to save).
    pub fn state(&self) -> &TrainerState {
        &self.state
    }

    /// The current policy.
    pub fn policy(&self) -> &Policy {
        &self.state.policy
    }

    /// The envs (for their normalisers).
    pub fn envs(&self) -> impl Iterator<Item = &E> {
        self.workers.iter().map(|w| &w.env)
    }

    /// The envs, mutably (to restore their normalisers).
    pub fn envs_mut(&mut self) -> impl Iterator<Item = &mut E> {
        self.workers.iter_mut().map(|w| &mut w.env)
    }

    /// The episodes that ended in the last rollout, env by env.
    pub fn finished_episodes(&self) -> impl Iterator<Item = &EpisodeSummary> {
        self.workers.iter().flat_map(|w| w.finished.iter())
    }

    /// Is training complete?
    pub fn done(&self) -> bool {
        self.state.updates >= self.state.config.num_updates()
    }

    /// One rollout and one update. Returns its statistics.
    pub fn update(&mut self) -> Result<UpdateStats, Error> {
        self.collect()?;
        self.learn()
    }

    /// The rollout half of [`Trainer::update`]: steps every env `num_steps` times and builds the
    /// batch (advantages and returns included).
    pub fn collect(&mut self) -> Result<(), Error> {
        let cfg = self.state.config.clone();
        let (o, a, t) =
            (self.state.policy.observation_size(), self.state.policy.action_count(), cfg.num_steps);
        // Frozen statistics for the rollout.
        let policy = &mut self.state.policy;
        if cfg.normalize_obs {
            for k in 0..o {
                policy.obs_mean[k] = self.state.obs_rms.mean[k] as f32;
                policy.obs_std[k] = libm::sqrt(self.state.obs_rms.var[k] + 1e-8) as f32;
            }
        }
        let ret_std = if cfg.normalize_rewards { libm::sqrt(self.state.ret_rms.var[0] + 1e-8) } else { 1.0 };
        let policy = &self.state.policy;
        let gamma = cfg.gamma as f64;
        let rollout = |w: &mut Worker<E>| -> Result<(), Error> {
            w.finished.clear();
            for step in 0..t {
                let raw = w.env.observation();
                w.raw_obs[step * o..(step + 1) * o].copy_from_slice(raw);
                policy.normalise(raw, &mut w.xbuf);
                w.obs[step * o..(step + 1) * o].copy_from_slice(&w.xbuf);
                let (value, _) = policy.evaluate(raw, &mut w.scratch);
                let probs = &w.scratch.probs;
                let u = uniform(&mut w.rng) as f32;
                let mut action = a - 1;
                let mut acc = 0.0;
                for (k, p) in probs.iter().enumerate() {
                    acc += p;
                    if u < acc {
                        action = k;
                        break;
                    }
                }
                w.probs[step * a..(step + 1) * a].copy_from_slice(probs);
                w.logp[step] = libm::logf(probs[action].max(1e-30));
                w.actions[step] = action as u32;
                w.values[step] = value;
                let (r, term, trunc) = w.env.step_env(action)?;
                w.discounted = w.discounted * gamma + r;
                w.returns_seen[step] = w.discounted as f32;
                w.rewards[step] = (r / ret_std) as f32;
                w.terminated[step] = term;
                w.truncated[step] = trunc;
                w.bootstrap[step] = 0.0;
                if term || trunc {
                    if trunc {
                        let (v, _) = policy.evaluate(w.env.observation(), &mut w.scratch);
                        w.bootstrap[step] = v;
                    }
                    w.finished.push(w.env.summary());
                    w.discounted = 0.0;
                    w.episode_seed = w.episode_seed.wrapping_add(0x632b_e59b_d9b4_e019);
                    w.env.reset_env(w.episode_seed)?;
                }
            }
            let (v, _) = policy.evaluate(w.env.observation(), &mut w.scratch);
            w.last_value = v;
            Ok(())
        };
        run_each(&mut self.workers, cfg.threads, rollout)?;
        // Statistics after the rollout, in env order.
        if cfg.normalize_obs {
            for w in &self.workers {
                self.state.obs_rms.update(&w.raw_obs, t);
            }
        }
        if cfg.normalize_rewards {
            for w in &self.workers {
                self.state.ret_rms.update(&w.returns_seen, t);
            }
        }
        // The batch, env-major.
        let n = cfg.num_envs * t;
        let b = &mut self.batch;
        b.obs.clear();
        b.actions.clear();
        b.logp.clear();
        b.probs.clear();
        b.values.clear();
        b.adv.resize(n, 0.0);
        b.returns.resize(n, 0.0);
        for (i, w) in self.workers.iter().enumerate() {
            b.obs.extend_from_slice(&w.obs);
            b.actions.extend_from_slice(&w.actions);
            b.logp.extend_from_slice(&w.logp);
            b.probs.extend_from_slice(&w.probs);
            b.values.extend_from_slice(&w.values);
            let adv = &mut b.adv[i * t..(i + 1) * t];
            gae(
                &w.rewards,
                &w.values,
                &w.terminated,
                &w.truncated,
                &w.bootstrap,
                w.last_value,
                cfg.gamma,
                cfg.gae_lambda,
                adv,
            );
            for (k, (a, v)) in adv.iter().zip(&w.values).enumerate() {
                b.returns[i * t + k] = a + v;
            }
        }
        self.collected = true;
        Ok(())
    }

    /// The learning half of [`Trainer::update`]: the epochs over the batch of the last
    /// [`Trainer::collect`], then the statistics.
    pub fn learn(&mut self) -> Result<UpdateStats, Error> {
        if !self.collected {
            return Err(Error::invalid("learn", "needs a batch: call collect first"));
        }
        self.collected = false;
        let cfg = self.state.config.clone();
        let (o, a, t) =
            (self.state.policy.observation_size(), self.state.policy.action_count(), cfg.num_steps);
        let n = cfg.num_envs * t;
        let mut stats = self.optimise(&cfg, o, a)?;
        self.state.updates += 1;
        self.state.global_step += n as u64;
        stats.update = self.state.updates;
        stats.global_step = self.state.global_step;
        let finished: Vec<EpisodeSummary> =
            self.workers.iter().flat_map(|w| w.finished.iter().copied()).collect();
        stats.episodes = finished.len();
        let mean = |xs: &mut dyn Iterator<Item = f64>| {
            let (s, c) = xs.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
            if c == 0 {
                f64::NAN
            } else {
                s / c as f64
            }
        };
        stats.mean_return = mean(&mut finished.iter().map(|e| e.episode_return));
        stats.success_rate = mean(&mut finished.iter().map(|e| e.success as u8 as f64));
        stats.success_energy = mean(&mut finished.iter().filter(|e| e.success).map(|e| e.pushing_energy));
        stats.success_exact_work = mean(&mut finished.iter().filter(|e| e.success).map(|e| e.exact_work));
        Ok(stats)
    }

    /// The update epochs over the current batch.
    fn optimise(&mut self, cfg: &PpoConfig, o: usize, a: usize) -> Result<UpdateStats, Error> {
        let n = cfg.batch_size();
        let frac =
            if cfg.anneal_lr { 1.0 - self.state.updates as f32 / cfg.num_updates() as f32 } else { 1.0 };
        let lr = cfg.learning_rate * frac.max(0.0);
        let b = &mut self.batch;
        b.order.clear();
        b.order.extend(0..n);
        let mb = cfg.minibatch_size;
        let minibatches = n / mb;
        let mut stats = UpdateStats { learning_rate: lr, ..UpdateStats::default() };
        let (mut sum_pg, mut sum_v, mut sum_ent, mut sum_kl, mut sum_clip, mut count) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0usize);
        let policy = &mut self.state.policy;
        let mut grad_actor = vec![0.0f32; policy.actor.params.len()];
        let mut grad_critic = vec![0.0f32; policy.critic.params.len()];
        let mut epochs = 0;
        let mut epoch_kl = 0.0f64;
        for _ in 0..cfg.update_epochs {
            epochs += 1;
            // Fisher-Yates with the trainer's generator.
            for i in (1..n).rev() {
                let j = (self.rng.next_u64() % (i as u64 + 1)) as usize;
                b.order.swap(i, j);
            }
            let (mut kl_epoch_sum, mut kl_epoch_n) = (0.0f64, 0usize);
            for m in 0..minibatches {
                let idx = &b.order[m * mb..(m + 1) * mb];
                // Advantage normalisation over the minibatch.
                let (mut am, mut av) = (0.0f64, 0.0f64);
                for &i in idx {
                    am += b.adv[i] as f64;
                }
                am /= mb as f64;
                for &i in idx {
                    av += (b.adv[i] as f64 - am).powi(2);
                }
                let astd = libm::sqrt(av / (mb as f64 - 1.0).max(1.0)) + 1e-8;
                let norm = |x: f32| if cfg.norm_adv { ((x as f64 - am) / astd) as f32 } else { x };
                grad_actor.iter_mut().for_each(|g| *g = 0.0);
                grad_critic.iter_mut().for_each(|g| *g = 0.0);
                let chunks: Vec<&[usize]> = idx.chunks(CHUNK).collect();
                let kl_coef = self.state.kl_coef;
                let results = map_chunks(&chunks, cfg.threads, |chunk| {
                    chunk_gradients(policy, b, chunk, &norm, cfg, kl_coef, mb, o, a)
                });
                for r in results {
                    for (g, x) in grad_actor.iter_mut().zip(&r.grad_actor) {
                        *g += x;
                    }
                    for (g, x) in grad_critic.iter_mut().zip(&r.grad_critic) {
                        *g += x;
                    }
                    sum_pg += r.pg_loss;
                    sum_v += r.v_loss;
                    sum_ent += r.entropy;
                    sum_kl += r.approx_kl;
                    sum_clip += r.clipfrac;
                    kl_epoch_sum += r.kl;
                    kl_epoch_n += r.samples;
                    count += r.samples;
                }
                // Global gradient-norm clipping over both networks.
                let sq: f64 = grad_actor.iter().chain(&grad_critic).map(|g| (*g as f64) * (*g as f64)).sum();
                let norm_g = libm::sqrt(sq) as f32;
                if norm_g > cfg.max_grad_norm && norm_g > 0.0 {
                    let k = cfg.max_grad_norm / (norm_g + 1e-6);
                    grad_actor.iter_mut().chain(grad_critic.iter_mut()).for_each(|g| *g *= k);
                }
                self.state.adam_actor.step(&mut policy.actor.params, &grad_actor, lr);
                self.state.adam_critic.step(&mut policy.critic.params, &grad_critic, lr);
            }
            epoch_kl = kl_epoch_sum / kl_epoch_n.max(1) as f64;
            if let Some(target) = cfg.target_kl {
                if epoch_kl > target as f64 {
                    break;
                }
            }
        }
        // RLlib's adaptive KL coefficient.
        if cfg.kl_coef > 0.0 {
            if epoch_kl > 2.0 * cfg.kl_target as f64 {
                self.state.kl_coef *= 1.5;
            } else if epoch_kl < 0.5 * cfg.kl_target as f64 {
                self.state.kl_coef *= 0.5;
            }
        }
        let c = count.max(1) as f64;
        stats.pg_loss = (sum_pg / c) as f32;
        stats.v_loss = (sum_v / c) as f32;
        stats.entropy = (sum_ent / c) as f32;
        stats.approx_kl = (sum_kl / c) as f32;
        stats.clipfrac = (sum_clip / c) as f32;
        stats.kl_coef = self.state.kl_coef;
        stats.epochs = epochs;
        stats.explained_variance = explained_variance(&b.values, &b.returns);
        if !(stats.pg_loss.is_finite() && stats.v_loss.is_finite()) {
            return Err(Error::invalid("training", "the losses diverged to a non-finite value"));
        }
        Ok(stats)
    }
}

/// `1 - var(returns - values) / var(returns)`.
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let n = values.len().max(1) as f64;
    let mean = |xs: &mut dyn Iterator<Item = f64>| xs.sum::<f64>() / n;
    let mr = mean(&mut returns.iter().map(|x| *x as f64));
    let vr = mean(&mut returns.iter().map(|x| (*x as f64 - mr).powi(2)));
    let md = mean(&mut returns.iter().zip(values).map(|(r, v)| (*r - *v) as f64));
    let vd = mean(&mut returns.iter().zip(values).map(|(r, v)| ((*r - *v) as f64 - md).powi(2)));
    if vr == 0.0 {
        f32::NAN
    } else {
        (1.0 - vd / vr) as f32
    }
}

struct ChunkResult {
    grad_actor: Vec<f32>,
    grad_critic: Vec<f32>,
    pg_loss: f64,
    v_loss: f64,
    entropy: f64,
    approx_kl: f64,
    clipfrac: f64,
    kl: f64,
    samples: usize,
}

/// The loss terms of one sample and the gradients of the total loss with respect to its logits
/// and value (the total loss of a minibatch of `mb` samples is the mean of these).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SampleLoss {
    /// Clipped surrogate term `max(-A r, -A clip(r, 1 - c, 1 + c))`.
    pub pg: f32,
    /// Value term `1/2 max((v - R)^2, (v_old + clip(v - v_old, -c, c) - R)^2)` (or unclipped).
    pub v: f32,
    /// Entropy of the new policy.
    pub entropy: f32,
    /// KL(old || new).
    pub kl: f32,
    /// CleanRL's approx_kl term `(r - 1) - log r`.
    pub approx_kl: f32,
    /// Did the ratio leave the clip range?
    pub clipped: bool,
    /// d loss / d logits (for this sample, before dividing by the minibatch size).
    pub d_logits: Vec<f32>,
    /// d loss / d value.
    pub d_value: f32,
}

/// The PPO loss of one sample: `pg - ent_coef H + vf_coef v + kl_coef KL`.
#[allow(clippy::too_many_arguments)]
pub fn sample_loss(
    logits: &[f32],
    value: f32,
    action: usize,
    old_logp: f32,
    old_probs: &[f32],
    old_value: f32,
    advantage: f32,
    ret: f32,
    cfg: &PpoConfig,
    kl_coef: f32,
) -> SampleLoss {
    let a = logits.len();
    let (mut p, mut logp, mut d_logits) = (vec![0.0f32; a], vec![0.0f32; a], vec![0.0f32; a]);
    let mut s = sample_loss_into(
        logits,
        value,
        action,
        old_logp,
        old_probs,
        old_value,
        advantage,
        ret,
        cfg,
        kl_coef,
        &mut p,
        &mut logp,
        &mut d_logits,
    );
    s.d_logits = d_logits;
    s
}

/// [`sample_loss`] with the caller's buffers (`p`, `logp` and the output `d_logits`, one slot per
/// action), so that the update loop allocates nothing per sample; `d_logits` of the result is empty.
#[allow(clippy::too_many_arguments)]
fn sample_loss_into(
    logits: &[f32],
    value: f32,
    action: usize,
    old_logp: f32,
    old_probs: &[f32],
    old_value: f32,
    advantage: f32,
    ret: f32,
    cfg: &PpoConfig,
    kl_coef: f32,
    p: &mut [f32],
    logp: &mut [f32],
    d_logits: &mut [f32],
) -> SampleLoss {
    softmax(logits, p);
    for (l, x) in logp.iter_mut().zip(p.iter()) {
        *l = libm::logf(x.max(1e-30));
    }
    let logratio = logp[action] - old_logp;
    let ratio = libm::expf(logratio);
    let c = cfg.clip_coef;
    let clipped_ratio = ratio.clamp(1.0 - c, 1.0 + c);
    let (u, k) = (-advantage * ratio, -advantage * clipped_ratio);
    let pg = u.max(k);
    // d pg / d logp_a: the unclipped branch, unless the clipped one is the max and binds.
    let binds = k > u && (ratio < 1.0 - c || ratio > 1.0 + c);
    let d_logp = if binds { 0.0 } else { -advantage * ratio };
    let entropy: f32 = -p.iter().zip(logp.iter()).map(|(p, l)| p * l).sum::<f32>();
    let kl: f32 = old_probs
        .iter()
        .zip(logp.iter())
        .map(|(q, l)| if *q > 0.0 { q * (libm::logf(*q) - l) } else { 0.0 })
        .sum();
    for (j, d) in d_logits.iter_mut().enumerate() {
        let onehot = if j == action { 1.0 } else { 0.0 };
        *d = d_logp * (onehot - p[j])
            + cfg.ent_coef * p[j] * (logp[j] + entropy)
            + kl_coef * (p[j] - old_probs[j]);
    }
    // Value loss.
    let unclipped = (value - ret) * (value - ret);
    let (v, d_v) = if cfg.clip_vloss {
        let vc = old_value + (value - old_value).clamp(-c, c);
        let clipped = (vc - ret) * (vc - ret);
        if clipped > unclipped {
            let inside = (value - old_value).abs() < c;
            (0.5 * clipped, if inside { vc - ret } else { 0.0 })
        } else {
            (0.5 * unclipped, value - ret)
        }
    } else {
        (0.5 * unclipped, value - ret)
    };
    SampleLoss {
        pg,
        v,
        entropy,
        kl,
        approx_kl: (ratio - 1.0) - logratio,
        clipped: (ratio - 1.0).abs() > c,
        d_logits: Vec::new(),
        d_value: cfg.vf_coef * d_v,
    }
}

#[allow(clippy::too_many_arguments)]
fn chunk_gradients(
    policy: &Policy,
    b: &Batch,
    chunk: &[usize],
    norm: &(dyn Fn(f32) -> f32 + Sync),
    cfg: &PpoConfig,
    kl_coef: f32,
    mb: usize,
    o: usize,
    a: usize,
) -> ChunkResult {
    let k = chunk.len();
    let mut x = Vec::with_capacity(k * o);
    for &i in chunk {
        x.extend_from_slice(&b.obs[i * o..(i + 1) * o]);
    }
    let mut tape_a = Tape::default();
    let mut tape_c = Tape::default();
    let logits = policy.actor.forward(&x, k, &mut tape_a).to_vec();
    let values = policy.critic.forward(&x, k, &mut tape_c).to_vec();
    let mut d_logits = vec![0.0f32; k * a];
    let mut d_values = vec![0.0f32; k];
    let mut r = ChunkResult {
        grad_actor: vec![0.0; policy.actor.params.len()],
        grad_critic: vec![0.0; policy.critic.params.len()],
        pg_loss: 0.0,
        v_loss: 0.0,
        entropy: 0.0,
        approx_kl: 0.0,
        clipfrac: 0.0,
        kl: 0.0,
        samples: k,
    };
    let inv = 1.0 / mb as f32;
    let (mut p, mut logp) = (vec![0.0f32; a], vec![0.0f32; a]);
    for (j, &i) in chunk.iter().enumerate() {
        let d = &mut d_logits[j * a..(j + 1) * a];
        let s = sample_loss_into(
            &logits[j * a..(j + 1) * a],
            values[j],
            b.actions[i] as usize,
            b.logp[i],
            &b.probs[i * a..(i + 1) * a],
            b.values[i],
            norm(b.adv[i]),
            b.returns[i],
            cfg,
            kl_coef,
            &mut p,
            &mut logp,
            d,
        );
        d.iter_mut().for_each(|x| *x *= inv);
        d_values[j] = s.d_value * inv;
        r.pg_loss += s.pg as f64;
        r.v_loss += s.v as f64;
        r.entropy += s.entropy as f64;
        r.approx_kl += s.approx_kl as f64;
        r.clipfrac += s.clipped as u8 as f64;
        r.kl += s.kl as f64;
    }
    policy.actor.backward(&mut tape_a, &d_logits, &mut r.grad_actor);
    policy.critic.backward(&mut tape_c, &d_values, &mut r.grad_critic);
    r
}

/// Runs `f` on every worker, in parallel where the `parallel` feature is on (native only).
fn run_each<W: Send>(
    workers: &mut [W],
    threads: usize,
    f: impl Fn(&mut W) -> Result<(), Error> + Sync + Send,
) -> Result<(), Error> {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        use rayon::prelude::*;
        if threads != 1 {
            return with_pool(threads, || workers.par_iter_mut().map(&f).collect::<Result<(), Error>>());
        }
    }
    let _ = threads;
    workers.iter_mut().try_for_each(f)
}

/// Maps chunks in parallel (native) or in order; results come back in chunk order.
fn map_chunks<R: Send>(
    chunks: &[&[usize]],
    threads: usize,
    f: impl Fn(&[usize]) -> R + Sync + Send,
) -> Vec<R> {
    #[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
    {
        use rayon::prelude::*;
        if threads != 1 {
            return with_pool(threads, || chunks.par_iter().map(|c| f(c)).collect());
        }
    }
    let _ = threads;
    chunks.iter().map(|c| f(c)).collect()
}

#[cfg(all(feature = "parallel", not(target_arch = "wasm32")))]
fn with_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    use std::sync::OnceLock;
    type Pools = std::sync::Mutex<Vec<(usize, std::sync::Arc<rayon::ThreadPool>)>>;
    static POOLS: OnceLock<Pools> = OnceLock::new();
    if threads == 0 {
        return f();
    }
    let pools = POOLS.get_or_init(|| std::sync::Mutex::new(Vec::new()));
    let pool = {
        let mut list = pools.lock().unwrap_or_else(|e| e.into_inner());
        match list.iter().find(|(n, _)| *n == threads) {
            Some((_, p)) => p.clone(),
            None => match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
                Ok(p) => {
                    let p = std::sync::Arc::new(p);
                    list.push((threads, p.clone()));
                    p
                }
                Err(_) => return f(),
            },
        }
    };
    pool.install(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plain GAE: advantages as sums of discounted TD errors up to the episode's end.
    #[allow(clippy::too_many_arguments)]
    fn reference_gae(
        r: &[f32],
        v: &[f32],
        term: &[bool],
        trunc: &[bool],
        boot: &[f32],
        last: f32,
        g: f32,
        l: f32,
    ) -> Vec<f32> {
        let n = r.len();
        let next_v = |t: usize| {
            if term[t] {
                0.0
            } else if trunc[t] {
                boot[t]
            } else if t + 1 < n {
                v[t + 1]
            } else {
                last
            }
        };
        (0..n)
            .map(|t| {
                let mut s = 0.0f64;
                let mut w = 1.0f64;
                let mut k = t;
                loop {
                    let delta = r[k] as f64 + g as f64 * next_v(k) as f64 - v[k] as f64;
                    s += w * delta;
                    if term[k] || trunc[k] || k + 1 == n {
                        break;
                    }
                    w *= (g * l) as f64;
                    k += 1;
                }
                s as f32
            })
            .collect()
    }

    #[test]
    fn gae_matches_a_plain_reference_with_termination_and_truncation() {
        let r = [1.0, 0.5, -1.0, 2.0, 0.0, 1.0, 3.0, -0.5];
        let v = [0.2, 0.4, -0.1, 0.9, 0.3, 0.0, 1.5, 0.7];
        let term = [false, false, true, false, false, false, false, false];
        let trunc = [false, false, false, false, true, false, false, false];
        let boot = [0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0];
        let mut adv = [0.0; 8];
        gae(&r, &v, &term, &trunc, &boot, 2.0, 0.9, 0.8, &mut adv);
        let expect = reference_gae(&r, &v, &term, &trunc, &boot, 2.0, 0.9, 0.8);
        for (a, e) in adv.iter().zip(&expect) {
            assert!((a - e).abs() < 1e-5, "{adv:?} vs {expect:?}");
        }
        // By hand: step 2 terminates, so its advantage is r - v; step 4 truncates and bootstraps
        // from the final observation's value 5.
        assert!((adv[2] - (-1.0 - -0.1)).abs() < 1e-6);
        assert!((adv[4] - (0.0 + 0.9 * 5.0 - 0.3)).abs() < 1e-6);
        // The last step bootstraps from the value after the rollout.
        assert!((adv[7] - (-0.5 + 0.9 * 2.0 - 0.7)).abs() < 1e-6);
    }

    #[test]
    fn losses_match_hand_computed_examples() {
        let cfg = PpoConfig { clip_coef: 0.2, ent_coef: 0.0, vf_coef: 0.5, ..PpoConfig::default() };
        // Two actions, equal logits: p = 0.5 each. Old log-prob of action 0 was ln 0.4, so the
        // ratio is 1.25, above 1.2.
        let logits = [0.0f32, 0.0];
        let old = [0.4f32, 0.6];
        let s = sample_loss(&logits, 1.0, 0, libm::logf(0.4), &old, 1.0, 2.0, 1.5, &cfg, 0.0);
        // A = 2 > 0: max(-2 * 1.25, -2 * 1.2) = -2.4, the clipped branch binds: no gradient.
        assert!((s.pg - -2.4).abs() < 1e-6, "{s:?}");
        assert_eq!(s.d_logits, vec![0.0, 0.0]);
        assert!(s.clipped);
        // With A = -2 the unclipped branch is the max: pg = 2.5, d pg / d logp = 2 * 1.25.
        let s = sample_loss(&logits, 1.0, 0, libm::logf(0.4), &old, 1.0, -2.0, 1.5, &cfg, 0.0);
        assert!((s.pg - 2.5).abs() < 1e-6);
        assert!((s.d_logits[0] - 2.5 * 0.5).abs() < 1e-6 && (s.d_logits[1] + 2.5 * 0.5).abs() < 1e-6);
        // Value: v = 1, R = 1.5, old value 1: unclipped 0.5 * 0.25; gradient vf_coef (v - R).
        assert!((s.v - 0.125).abs() < 1e-6 && (s.d_value - 0.5 * -0.5).abs() < 1e-6);
        // Value clipping: v moved 0.5 from the old 0.0, clipped to 0.2; R = 1: the clipped error
        // 0.8^2 exceeds 0.5^2, so it counts and has no gradient.
        let s = sample_loss(&logits, 0.5, 0, libm::logf(0.5), &[0.5, 0.5], 0.0, 0.0, 1.0, &cfg, 0.0);
        assert!((s.v - 0.5 * 0.64).abs() < 1e-6 && s.d_value == 0.0, "{s:?}");
        // Entropy of a uniform pair is ln 2; its gradient vanishes there.
        assert!((s.entropy - core::f32::consts::LN_2).abs() < 1e-6);
        // KL(old || new) of identical distributions is 0; otherwise sum q ln(q/p).
        assert!(s.kl.abs() < 1e-7);
        let s = sample_loss(&logits, 0.0, 1, libm::logf(0.6), &old, 0.0, 0.0, 0.0, &cfg, 1.0);
        let kl = 0.4 * (0.4f32 / 0.5).ln() + 0.6 * (0.6f32 / 0.5).ln();
        assert!((s.kl - kl).abs() < 1e-6);
        // Its gradient is p - q.
        assert!((s.d_logits[0] - (0.5 - 0.4)).abs() < 1e-6);
    }

    #[test]
    fn loss_gradients_match_finite_differences() {
        let cfg = PpoConfig { clip_coef: 0.3, ent_coef: 0.05, vf_coef: 0.7, ..PpoConfig::default() };
        let old = [0.1f32, 0.2, 0.3, 0.4];
        let total = |l: &[f32], v: f32| {
            let s = sample_loss(l, v, 2, libm::logf(0.3), &old, 0.1, -1.3, 0.8, &cfg, 0.4);
            s.pg - cfg.ent_coef * s.entropy + cfg.vf_coef * s.v + 0.4 * s.kl
        };
        let logits = [0.3f32, -0.2, 0.25, 0.1];
        let s = sample_loss(&logits, 0.2, 2, libm::logf(0.3), &old, 0.1, -1.3, 0.8, &cfg, 0.4);
        for j in 0..4 {
            let h = 1e-3;
            let mut p = logits;
            p[j] += h;
            let mut m = logits;
            m[j] -= h;
            let fd = (total(&p, 0.2) - total(&m, 0.2)) / (2.0 * h);
            assert!((fd - s.d_logits[j]).abs() < 2e-3, "logit {j}: fd {fd} vs {}", s.d_logits[j]);
        }
        let fd = (total(&logits, 0.2 + 1e-3) - total(&logits, 0.2 - 1e-3)) / 2e-3;
        assert!((fd - s.d_value).abs() < 2e-3, "value: fd {fd} vs {}", s.d_value);
    }

    #[test]
    fn running_mean_std_matches_the_batch_statistics() {
        let mut r = RunningMeanStd::new(2);
        let xs: Vec<f32> = (0..200).map(|i| ((i * 7919) % 101) as f32 / 10.0).collect();
        r.update(&xs[..100], 50);
        r.update(&xs[100..], 50);
        let col = |k: usize| xs.iter().skip(k).step_by(2).map(|x| *x as f64).collect::<Vec<_>>();
        for k in 0..2 {
            let c = col(k);
            let m = c.iter().sum::<f64>() / 100.0;
            let v = c.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 100.0;
            assert!((r.mean[k] - m).abs() < 1e-3 && (r.var[k] - v).abs() / v < 1e-3);
        }
    }

    #[test]
    fn config_validation_names_the_field() {
        let bad = PpoConfig { minibatch_size: 100_000, ..PpoConfig::default() };
        assert!(
            matches!(bad.validate(), Err(Error::InvalidConfig { field, .. }) if field == "minibatch_size")
        );
        let bad = PpoConfig { learning_rate: f32::NAN, ..PpoConfig::default() };
        assert!(
            matches!(bad.validate(), Err(Error::InvalidConfig { field, .. }) if field == "learning_rate")
        );
        assert!(PpoConfig::paper().validate().is_ok());
        assert!(PpoConfig::preset("fast").is_err());
    }
}
