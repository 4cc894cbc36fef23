//! The PPO trainer: vectorised rollouts ([`Trainer::collect`]), then minibatch epochs over the
//! batch ([`Trainer::learn`]), with observation and reward normalisation, gradient-norm clipping,
//! learning-rate annealing, a KL early stop and RLlib's adaptive KL penalty.
//!
//! Determinism: every env has its own action-sampling generator and the rollout of each env is
//! independent; gradients are summed over fixed chunks of a minibatch in a fixed order. So a given
//! seed gives bit-identical training whatever the number of threads.

use rand_xoshiro::rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::env::{Environment, EpisodeSummary};
use crate::error::Error;
use crate::math::SeededRng;
use crate::rl::nn::{Adam, Mlp, Tape};
use crate::rl::parallel::{map_chunks, run_each};
use crate::rl::policy::Policy;
use crate::rl::ppo::config::PpoConfig;
use crate::rl::ppo::gae::gae;
use crate::rl::ppo::lagrangian::Multiplier;
use crate::rl::ppo::loss::{explained_variance, sample_loss_into, LossBuffers, SampleInput};
use crate::rl::ppo::rollout::{CostSide, Rollout};
use crate::rl::ppo::stats::UpdateStats;
use crate::rl::stats::RunningMeanStd;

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
    /// Under an energy budget: the cost critic, its Adam state, and the multiplier.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constraint: Option<ConstraintState>,
}

/// What a trainer under an energy budget keeps beyond PPO's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConstraintState {
    /// Observation to discounted cost (energy over the budget).
    pub cost_critic: Mlp,
    /// Adam state of the cost critic.
    pub adam_cost: Adam,
    /// The Lagrange multiplier and its PID controller.
    pub multiplier: Multiplier,
}

/// The PPO trainer over N environments of type E.
pub struct Trainer<E: Environment> {
    state: TrainerState,
    workers: Vec<Rollout<E>>,
    rng: SeededRng,
    batch: Batch,
    collected: bool,
    epochs: Option<Epochs>,
    /// The reward scale of the current rollout.
    ret_std: f64,
    /// Which envs have rolled out since the rollout began.
    fresh: Vec<bool>,
}

/// The rollout of every env, flattened env-major, with advantages and returns.
#[derive(Default)]
pub(super) struct Batch {
    pub(super) obs: Vec<f32>,
    pub(super) actions: Vec<u32>,
    pub(super) logp: Vec<f32>,
    pub(super) probs: Vec<f32>,
    pub(super) values: Vec<f32>,
    pub(super) adv: Vec<f32>,
    pub(super) returns: Vec<f32>,
    pub(super) cost_values: Vec<f32>,
    pub(super) cost_adv: Vec<f32>,
    pub(super) cost_returns: Vec<f32>,
    order: Vec<usize>,
}

/// Samples of a minibatch processed together (the unit of gradient summation).
pub const CHUNK: usize = 128;

/// Where the epochs of an update being learnt are.
struct Epochs {
    lr: f32,
    sums: LossSums,
    grads: Gradients,
    /// Epochs started.
    started: usize,
    /// The next minibatch of the current epoch (None between epochs).
    next: Option<usize>,
    kl_sum: f64,
    kl_n: usize,
    epoch_kl: f64,
    /// The KL early stop ended the epochs.
    stopped: bool,
    episode_energy: f64,
}

/// One minibatch of an update's epochs: its samples (indices into the batch, in the order their
/// chunks' gradients are summed), the moments its advantages are normalised with, and the KL
/// penalty coefficient.
#[derive(Clone, Debug, PartialEq)]
pub struct Minibatch {
    /// The samples, chunk after chunk ([`CHUNK`] each).
    pub idx: Vec<usize>,
    /// Mean and standard deviation of the reward advantages over the samples.
    pub adv: (f64, f64),
    /// The same of the cost advantages, under a budget.
    pub cost: Option<(f64, f64)>,
    /// The KL penalty coefficient.
    pub kl_coef: f32,
}

impl Minibatch {
    /// How many chunks its gradient is summed over.
    pub fn chunks(&self) -> usize {
        self.idx.len().div_ceil(CHUNK)
    }
}

impl<E: Environment> Trainer<E> {
    /// A trainer over `envs` (one per `num_envs`), seeded.
    pub fn new(envs: Vec<E>, config: PpoConfig, seed: u64) -> Result<Self, Error> {
        config.validate()?;
        if envs.len() != config.num_envs {
            return Err(Error::Length { what: "envs", got: envs.len(), expected: config.num_envs });
        }
        let obs = envs[0].observation_size();
        let actions = envs[0].action_count();
        let mut rng = SeededRng::seed_from_u64(seed);
        let policy = Policy::new(obs, actions, &config.hidden, &mut rng);
        let constraint = config.budget.as_ref().map(|_| {
            let mut sizes = vec![obs];
            sizes.extend_from_slice(&config.hidden);
            sizes.push(1);
            let cost_critic = Mlp::orthogonal(&sizes, 1.0, &mut rng);
            ConstraintState {
                adam_cost: Adam::new(cost_critic.params.len()),
                cost_critic,
                multiplier: Multiplier::default(),
            }
        });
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
            constraint,
        };
        Self::from_state(envs, state)
    }

    /// Starts this (fresh) training from `policy`'s weights and observation statistics instead of
    /// a random policy: fine-tuning. The optimiser's moments and the return statistics start
    /// afresh; the observation statistics carry the policy's with the weight of a long training
    /// (1e6 samples), so that the normalisation the weights were trained under drifts only slowly.
    /// Refused after the first update, or for a policy of another architecture.
    pub fn start_from(&mut self, policy: &Policy) -> Result<(), Error> {
        policy.validate()?;
        if self.state.updates > 0 {
            return Err(Error::invalid(
                "start_from",
                "only a training that has not updated yet can start from a policy",
            ));
        }
        let own = &self.state.policy;
        if own.actor.sizes != policy.actor.sizes || own.critic.sizes != policy.critic.sizes {
            return Err(Error::invalid(
                "start_from",
                format!(
                    "the policy's layers are {:?}, the training's {:?}: train with the policy's hidden widths",
                    policy.actor.sizes, own.actor.sizes
                ),
            ));
        }
        self.state.policy = policy.clone();
        self.state.obs_rms = RunningMeanStd {
            mean: policy.obs_mean.iter().map(|&m| f64::from(m)).collect(),
            var: policy.obs_std.iter().map(|&s| (f64::from(s) * f64::from(s) - 1e-8).max(0.0)).collect(),
            count: 1e6,
        };
        Ok(())
    }

    /// Resumes a saved training over fresh envs.
    pub fn from_state(envs: Vec<E>, state: TrainerState) -> Result<Self, Error> {
        state.config.validate()?;
        state.policy.validate()?;
        state.adam_actor.validate("adam_actor", state.policy.actor.params.len())?;
        state.adam_critic.validate("adam_critic", state.policy.critic.params.len())?;
        match (&state.config.budget, &state.constraint) {
            (None, None) => {}
            (Some(_), Some(c)) => {
                c.cost_critic.validate("cost_critic")?;
                if c.cost_critic.inputs() != state.policy.observation_size() || c.cost_critic.outputs() != 1 {
                    return Err(Error::invalid(
                        "cost_critic",
                        "must take the policy's input and give one value",
                    ));
                }
                c.adam_cost.validate("adam_cost", c.cost_critic.params.len())?;
                c.multiplier.validate()?;
            }
            _ => {
                return Err(Error::invalid(
                    "constraint",
                    "a budget needs its cost critic and multiplier, and only then",
                ))
            }
        }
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
        let mut rng =
            SeededRng::seed_from_u64(state.seed ^ state.updates.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let t = cfg.num_steps;
        let (o, a) = (state.policy.observation_size(), state.policy.action_count());
        let mut workers = Vec::with_capacity(envs.len());
        for mut env in envs {
            let episode_seed = rng.next_u64();
            env.reset_env(episode_seed)?;
            let worker_rng = SeededRng::seed_from_u64(rng.next_u64());
            workers.push(Rollout::new(env, worker_rng, episode_seed, t, o, a));
        }
        let fresh = vec![false; workers.len()];
        Ok(Trainer {
            state,
            workers,
            rng,
            batch: Batch::default(),
            collected: false,
            epochs: None,
            ret_std: 1.0,
            fresh,
        })
    }

    /// The training state (to save).
    pub fn state(&self) -> &TrainerState {
        &self.state
    }

    /// The current policy.
    pub fn policy(&self) -> &Policy {
        &self.state.policy
    }

    pub(super) fn state_mut(&mut self) -> &mut TrainerState {
        &mut self.state
    }

    pub(super) fn ret_std(&self) -> f64 {
        self.ret_std
    }

    pub(super) fn rollouts(&self) -> &[Rollout<E>] {
        &self.workers
    }

    pub(super) fn rollouts_mut(&mut self) -> &mut [Rollout<E>] {
        &mut self.workers
    }

    pub(super) fn batch(&self) -> &Batch {
        &self.batch
    }

    pub(super) fn batch_mut(&mut self) -> &mut Batch {
        &mut self.batch
    }

    pub(super) fn mark_fresh(&mut self, range: std::ops::Range<usize>) {
        self.fresh[range].iter_mut().for_each(|f| *f = true);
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
    /// batch (advantages and returns included). The same steps as a rollout spread over workers
    /// takes ([`Trainer::begin_rollout`], [`Trainer::roll_out`] of each env's range,
    /// [`Trainer::end_rollout`]), here over threads where the `parallel` feature is on.
    pub fn collect(&mut self) -> Result<(), Error> {
        self.begin_rollout();
        self.roll_out(0..self.workers.len())?;
        self.end_rollout()
    }

    /// Starts a rollout: the running observation statistics frozen into the policy and the
    /// reward scale (the std of discounted returns) fixed for it.
    pub fn begin_rollout(&mut self) {
        let ret_std = self.freeze_normalisation();
        self.begin_rollout_at(ret_std);
    }

    /// Starts a rollout with the given reward scale (a worker's, given by the coordinator).
    pub(super) fn begin_rollout_at(&mut self, ret_std: f64) {
        self.ret_std = ret_std;
        self.fresh.iter_mut().for_each(|f| *f = false);
    }

    /// Steps the envs of `range` (env indices) `num_steps` times with the current policy.
    pub fn roll_out(&mut self, range: std::ops::Range<usize>) -> Result<(), Error> {
        self.check_range(&range)?;
        let cfg = &self.state.config;
        let policy = &self.state.policy;
        let cost = match (&cfg.budget, &self.state.constraint) {
            (Some(budget), Some(c)) => Some(CostSide { critic: &c.cost_critic, budget }),
            _ => None,
        };
        let (t, gamma, ret_std) = (cfg.num_steps, cfg.gamma as f64, self.ret_std);
        run_each(&mut self.workers[range.clone()], cfg.threads, |w| w.run(policy, cost, t, gamma, ret_std))?;
        self.mark_fresh(range);
        Ok(())
    }

    /// Refuses an env range that is empty or beyond the envs.
    pub(super) fn check_range(&self, range: &std::ops::Range<usize>) -> Result<(), Error> {
        if range.start >= range.end || range.end > self.workers.len() {
            return Err(Error::invalid(
                "envs",
                format!(
                    "the range {}..{} is not a non-empty range of the {} envs",
                    range.start,
                    range.end,
                    self.workers.len()
                ),
            ));
        }
        Ok(())
    }

    /// Ends a rollout once every env has rolled out: the statistics in env order, then the batch.
    pub fn end_rollout(&mut self) -> Result<(), Error> {
        if let Some(i) = self.fresh.iter().position(|f| !f) {
            return Err(Error::invalid(
                "rollout",
                format!("env {i} has not rolled out since the rollout began"),
            ));
        }
        let cfg = self.state.config.clone();
        let t = cfg.num_steps;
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
        self.build_batch(&cfg);
        self.collected = true;
        Ok(())
    }

    /// Copies the running observation statistics into the policy for the rollout; returns the
    /// reward scale (the std of discounted returns, or 1 without reward normalisation).
    fn freeze_normalisation(&mut self) -> f64 {
        let cfg = &self.state.config;
        let policy = &mut self.state.policy;
        if cfg.normalize_obs {
            for k in 0..policy.observation_size() {
                policy.obs_mean[k] = self.state.obs_rms.mean[k] as f32;
                policy.obs_std[k] = libm::sqrt(self.state.obs_rms.var[k] + 1e-8) as f32;
            }
        }
        if cfg.normalize_rewards {
            libm::sqrt(self.state.ret_rms.var[0] + 1e-8)
        } else {
            1.0
        }
    }

    /// The batch, env-major, with each env's advantages (GAE) and returns.
    fn build_batch(&mut self, cfg: &PpoConfig) {
        let t = cfg.num_steps;
        let n = cfg.num_envs * t;
        let b = &mut self.batch;
        b.obs.clear();
        b.actions.clear();
        b.logp.clear();
        b.probs.clear();
        b.values.clear();
        b.cost_values.clear();
        b.adv.resize(n, 0.0);
        b.returns.resize(n, 0.0);
        let budget = cfg.budget.is_some();
        if budget {
            b.cost_adv.resize(n, 0.0);
            b.cost_returns.resize(n, 0.0);
        }
        for (i, w) in self.workers.iter().enumerate() {
            b.obs.extend_from_slice(&w.obs);
            b.actions.extend_from_slice(&w.actions);
            b.logp.extend_from_slice(&w.logp);
            b.probs.extend_from_slice(&w.probs);
            b.values.extend_from_slice(&w.reward.values);
            let adv = &mut b.adv[i * t..(i + 1) * t];
            gae(&w.trajectory(&w.reward), cfg.gamma, cfg.gae_lambda, adv);
            for (k, (a, v)) in adv.iter().zip(&w.reward.values).enumerate() {
                b.returns[i * t + k] = a + v;
            }
            if let Some(bc) = &cfg.budget {
                b.cost_values.extend_from_slice(&w.cost.values);
                let adv = &mut b.cost_adv[i * t..(i + 1) * t];
                gae(
                    &w.trajectory(&w.cost),
                    bc.cost_gamma.unwrap_or(cfg.gamma as f64) as f32,
                    cfg.gae_lambda,
                    adv,
                );
                for (k, (a, v)) in adv.iter().zip(&w.cost.values).enumerate() {
                    b.cost_returns[i * t + k] = a + v;
                }
            }
        }
    }

    /// The learning half of [`Trainer::update`]: the epochs over the batch of the last
    /// [`Trainer::collect`], then the statistics. The same steps as an update spread over
    /// workers takes ([`Trainer::begin_learning`], [`Trainer::next_minibatch`],
    /// [`Trainer::apply_minibatch`], [`Trainer::end_learning`]), here with every chunk's gradient
    /// computed in place (over threads where the `parallel` feature is on).
    pub fn learn(&mut self) -> Result<UpdateStats, Error> {
        self.begin_learning()?;
        while let Some(job) = self.next_minibatch() {
            let threads = self.state.config.threads;
            let ctx = self.chunk_context(&job);
            let chunks: Vec<&[usize]> = job.idx.chunks(CHUNK).collect();
            let results = map_chunks(&chunks, threads, |chunk| ctx.gradients(chunk));
            self.apply_minibatch(results)?;
        }
        self.end_learning()
    }

    /// Starts the learning half of an update over the collected batch: the multiplier first
    /// (OmniSafe's order), from the episodes that ended in the rollout, then the epochs' state.
    pub fn begin_learning(&mut self) -> Result<(), Error> {
        if !self.collected {
            return Err(Error::invalid("learn", "needs a batch: call collect first"));
        }
        self.collected = false;
        let cfg = &self.state.config;
        let mut episode_energy = f64::NAN;
        if let (Some(budget), Some(c)) = (&cfg.budget, &mut self.state.constraint) {
            episode_energy =
                mean(self.workers.iter().flat_map(|w| w.finished.iter()).map(|e| e.energy(budget.energy)));
            if episode_energy.is_finite() {
                let progress = self.state.global_step as f64 / cfg.total_steps as f64;
                c.multiplier.update(budget, episode_energy / budget.joules_at(progress));
            }
        }
        let frac =
            if cfg.anneal_lr { 1.0 - self.state.updates as f32 / cfg.num_updates() as f32 } else { 1.0 };
        let b = &mut self.batch;
        b.order.clear();
        b.order.extend(0..cfg.batch_size());
        self.epochs = Some(Epochs {
            lr: cfg.learning_rate * frac.max(0.0),
            sums: LossSums::default(),
            grads: Gradients::new(&self.state),
            started: 0,
            next: None,
            kl_sum: 0.0,
            kl_n: 0,
            epoch_kl: 0.0,
            stopped: false,
            episode_energy,
        });
        Ok(())
    }

    /// The next minibatch of the epochs (shuffled at each epoch's start with the trainer's
    /// generator), or None once the epochs are over (all of them, or the KL early stop).
    pub fn next_minibatch(&mut self) -> Option<Minibatch> {
        let cfg = &self.state.config;
        let e = self.epochs.as_mut()?;
        let (n, mb) = (cfg.batch_size(), cfg.minibatch_size);
        loop {
            match e.next {
                None => {
                    if e.stopped || e.started == cfg.update_epochs {
                        return None;
                    }
                    e.started += 1;
                    // Fisher-Yates with the trainer's generator.
                    let order = &mut self.batch.order;
                    for i in (1..n).rev() {
                        let j = (self.rng.next_u64() % (i as u64 + 1)) as usize;
                        order.swap(i, j);
                    }
                    e.kl_sum = 0.0;
                    e.kl_n = 0;
                    e.next = Some(0);
                }
                Some(m) if m < n / mb => {
                    let idx = self.batch.order[m * mb..(m + 1) * mb].to_vec();
                    // Advantage normalisation over the minibatch, of the cost advantage too:
                    // reward and energy have unrelated scales (rewards are also divided by the
                    // std of returns), so the multiplier weighs standardised advantages against
                    // each other (lambda = 1: equal weight).
                    let adv = moments(&self.batch.adv, &idx);
                    let cost = self.state.constraint.as_ref().map(|_| moments(&self.batch.cost_adv, &idx));
                    return Some(Minibatch { idx, adv, cost, kl_coef: self.state.kl_coef });
                }
                Some(_) => {
                    e.epoch_kl = e.kl_sum / e.kl_n.max(1) as f64;
                    e.next = None;
                    if let Some(target) = cfg.target_kl {
                        e.stopped = e.epoch_kl > target as f64;
                    }
                }
            }
        }
    }

    /// What the gradient of a chunk of `job` reads: the current networks and the batch.
    pub(super) fn chunk_context<'a>(&'a self, job: &'a Minibatch) -> ChunkContext<'a> {
        let state = &self.state;
        let cost = match (&state.constraint, job.cost) {
            (Some(c), Some((mean, std))) => Some(CostTerm {
                critic: &c.cost_critic,
                multiplier: &c.multiplier,
                adv_mean: mean,
                adv_std: std + 1e-8,
            }),
            _ => None,
        };
        ChunkContext {
            policy: &state.policy,
            batch: &self.batch,
            cfg: &state.config,
            kl_coef: job.kl_coef,
            adv_mean: job.adv.0,
            adv_std: job.adv.1 + 1e-8,
            minibatch: job.idx.len(),
            cost,
        }
    }

    /// The chunks' gradients of the minibatch [`Trainer::next_minibatch`] gave, in chunk order:
    /// summed in that order, the global gradient norm clipped, an Adam step on every network.
    pub fn apply_minibatch(&mut self, results: impl IntoIterator<Item = ChunkResult>) -> Result<(), Error> {
        let results: Vec<ChunkResult> = results.into_iter().collect();
        let e =
            self.epochs.as_mut().ok_or_else(|| Error::invalid("apply_minibatch", "no update is learning"))?;
        let m = e.next.ok_or_else(|| Error::invalid("apply_minibatch", "no minibatch was given out"))?;
        let grads = &mut e.grads;
        // Checked whole before anything is summed: a refused minibatch changes nothing.
        if results.iter().any(|r| {
            r.grad_actor.len() != grads.actor.len()
                || r.grad_critic.len() != grads.critic.len()
                || r.grad_cost.len() != grads.cost.len()
        }) {
            return Err(Error::invalid("apply_minibatch", "a chunk's gradients do not fit the networks"));
        }
        let samples: usize = results.iter().map(|r| r.samples).sum();
        if samples != self.state.config.minibatch_size {
            return Err(Error::invalid(
                "apply_minibatch",
                format!(
                    "the chunks cover {samples} samples, not the minibatch's {}",
                    self.state.config.minibatch_size
                ),
            ));
        }
        grads.actor.iter_mut().for_each(|g| *g = 0.0);
        grads.critic.iter_mut().for_each(|g| *g = 0.0);
        grads.cost.iter_mut().for_each(|g| *g = 0.0);
        let mut kl = 0.0;
        let sums = &mut e.sums;
        for r in &results {
            for (g, x) in grads.actor.iter_mut().zip(&r.grad_actor) {
                *g += x;
            }
            for (g, x) in grads.critic.iter_mut().zip(&r.grad_critic) {
                *g += x;
            }
            for (g, x) in grads.cost.iter_mut().zip(&r.grad_cost) {
                *g += x;
            }
            sums.cost_v += r.cost_v_loss;
            sums.pg += r.pg_loss;
            sums.v += r.v_loss;
            sums.entropy += r.entropy;
            sums.approx_kl += r.approx_kl;
            sums.clipfrac += r.clipfrac;
            sums.count += r.samples;
            kl += r.kl;
        }
        let state = &mut self.state;
        let cfg = &state.config;
        // Global gradient-norm clipping over both networks.
        let sq: f64 = grads.actor.iter().chain(&grads.critic).map(|g| (*g as f64) * (*g as f64)).sum();
        let norm_g = libm::sqrt(sq) as f32;
        if norm_g > cfg.max_grad_norm && norm_g > 0.0 {
            let k = cfg.max_grad_norm / (norm_g + 1e-6);
            grads.actor.iter_mut().chain(grads.critic.iter_mut()).for_each(|g| *g *= k);
        }
        state.adam_actor.step(&mut state.policy.actor.params, &grads.actor, e.lr);
        state.adam_critic.step(&mut state.policy.critic.params, &grads.critic, e.lr);
        if let Some(c) = &mut state.constraint {
            // The cost critic is a network of its own: its gradient is clipped on its own.
            let sq: f64 = grads.cost.iter().map(|g| (*g as f64) * (*g as f64)).sum();
            let norm_c = libm::sqrt(sq) as f32;
            if norm_c > cfg.max_grad_norm && norm_c > 0.0 {
                let k = cfg.max_grad_norm / (norm_c + 1e-6);
                grads.cost.iter_mut().for_each(|g| *g *= k);
            }
            c.adam_cost.step(&mut c.cost_critic.params, &grads.cost, e.lr);
        }
        e.kl_sum += kl;
        e.kl_n += samples;
        e.next = Some(m + 1);
        Ok(())
    }

    /// Ends the learning half once [`Trainer::next_minibatch`] gave None: the adaptive KL
    /// coefficient, the counters, and the update's statistics.
    pub fn end_learning(&mut self) -> Result<UpdateStats, Error> {
        match &self.epochs {
            Some(e) if e.next.is_none() && (e.stopped || e.started == self.state.config.update_epochs) => {}
            _ => return Err(Error::invalid("end_learning", "the update's epochs are not over")),
        }
        let e = self.epochs.take().expect("checked above");
        let cfg = &self.state.config;
        // RLlib's adaptive KL coefficient.
        if cfg.kl_coef > 0.0 {
            if e.epoch_kl > 2.0 * cfg.kl_target as f64 {
                self.state.kl_coef *= 1.5;
            } else if e.epoch_kl < 0.5 * cfg.kl_target as f64 {
                self.state.kl_coef *= 0.5;
            }
        }
        let (sums, b) = (&e.sums, &self.batch);
        let c = sums.count.max(1) as f64;
        let mut stats = UpdateStats {
            learning_rate: e.lr,
            pg_loss: (sums.pg / c) as f32,
            v_loss: (sums.v / c) as f32,
            entropy: (sums.entropy / c) as f32,
            approx_kl: (sums.approx_kl / c) as f32,
            clipfrac: (sums.clipfrac / c) as f32,
            kl_coef: self.state.kl_coef,
            epochs: e.started,
            explained_variance: explained_variance(&b.values, &b.returns),
            cost_v_loss: (sums.cost_v / c) as f32,
            ..UpdateStats::default()
        };
        if !(stats.pg_loss.is_finite() && stats.v_loss.is_finite()) {
            return Err(Error::invalid("training", "the losses diverged to a non-finite value"));
        }
        stats.episode_energy = e.episode_energy;
        stats.lagrange_multiplier = self.state.constraint.as_ref().map_or(0.0, |c| c.multiplier.lambda);
        self.state.updates += 1;
        self.state.global_step += cfg.batch_size() as u64;
        stats.update = self.state.updates;
        stats.global_step = self.state.global_step;
        let finished: Vec<EpisodeSummary> =
            self.workers.iter().flat_map(|w| w.finished.iter().copied()).collect();
        stats.episodes = finished.len();
        stats.mean_return = mean(finished.iter().map(|e| e.episode_return));
        stats.success_rate = mean(finished.iter().map(|e| e.success as u8 as f64));
        stats.success_energy = mean(finished.iter().filter(|e| e.success).map(|e| e.pushing_energy));
        stats.success_exact_work = mean(finished.iter().filter(|e| e.success).map(|e| e.exact_work));
        Ok(stats)
    }
}

/// The mean of `xs` (NaN if empty).
fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, c) = xs.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
    if c == 0 {
        f64::NAN
    } else {
        s / c as f64
    }
}

/// Loss terms summed over the samples of an update.
#[derive(Default)]
struct LossSums {
    pg: f64,
    v: f64,
    entropy: f64,
    approx_kl: f64,
    clipfrac: f64,
    cost_v: f64,
    count: usize,
}

/// Gradient buffers of the networks, allocated once per update.
struct Gradients {
    actor: Vec<f32>,
    critic: Vec<f32>,
    cost: Vec<f32>,
}

impl Gradients {
    fn new(state: &TrainerState) -> Self {
        Gradients {
            actor: vec![0.0; state.policy.actor.params.len()],
            critic: vec![0.0; state.policy.critic.params.len()],
            cost: vec![0.0; state.constraint.as_ref().map_or(0, |c| c.cost_critic.params.len())],
        }
    }
}

/// The mean and the standard deviation (n - 1) of `xs` over `idx`, in f64.
fn moments(xs: &[f32], idx: &[usize]) -> (f64, f64) {
    let n = idx.len() as f64;
    let mean = idx.iter().map(|&i| xs[i] as f64).sum::<f64>() / n;
    let var = idx.iter().map(|&i| (xs[i] as f64 - mean).powi(2)).sum::<f64>();
    (mean, libm::sqrt(var / (n - 1.0).max(1.0)))
}

/// The cost side of a minibatch under a budget.
struct CostTerm<'a> {
    critic: &'a Mlp,
    multiplier: &'a Multiplier,
    adv_mean: f64,
    adv_std: f64,
}

/// What the gradient of a chunk of a minibatch reads.
pub(super) struct ChunkContext<'a> {
    policy: &'a Policy,
    batch: &'a Batch,
    cfg: &'a PpoConfig,
    kl_coef: f32,
    adv_mean: f64,
    adv_std: f64,
    minibatch: usize,
    cost: Option<CostTerm<'a>>,
}

/// The gradients and loss terms of one chunk of a minibatch (the actor's, the critic's and,
/// under a budget, the cost critic's gradients; the loss terms summed over its samples).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChunkResult {
    pub(super) grad_actor: Vec<f32>,
    pub(super) grad_critic: Vec<f32>,
    pub(super) grad_cost: Vec<f32>,
    pub(super) cost_v_loss: f64,
    pub(super) pg_loss: f64,
    pub(super) v_loss: f64,
    pub(super) entropy: f64,
    pub(super) approx_kl: f64,
    pub(super) clipfrac: f64,
    pub(super) kl: f64,
    pub(super) samples: usize,
}

impl ChunkContext<'_> {
    /// The advantage the policy loss of sample `i` uses: the reward's (normalised), or under a
    /// budget the constrained problem's `(A_r - lambda A_c) / (1 + lambda)`.
    fn advantage(&self, i: usize) -> f32 {
        let x = self.batch.adv[i];
        let a_r = if self.cfg.norm_adv { ((x as f64 - self.adv_mean) / self.adv_std) as f32 } else { x };
        match &self.cost {
            Some(c) => {
                let a_c = (self.batch.cost_adv[i] as f64 - c.adv_mean) / c.adv_std;
                c.multiplier.advantage(a_r, a_c as f32)
            }
            None => a_r,
        }
    }

    /// Forward both networks over the chunk, the loss of each sample, backward.
    pub(super) fn gradients(&self, chunk: &[usize]) -> ChunkResult {
        let (policy, b) = (self.policy, self.batch);
        let (o, a) = (policy.observation_size(), policy.action_count());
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
            grad_cost: vec![],
            cost_v_loss: 0.0,
            pg_loss: 0.0,
            v_loss: 0.0,
            entropy: 0.0,
            approx_kl: 0.0,
            clipfrac: 0.0,
            kl: 0.0,
            samples: k,
        };
        let inv = 1.0 / self.minibatch as f32;
        let mut buffers = LossBuffers::new(a);
        for (j, &i) in chunk.iter().enumerate() {
            let d = &mut d_logits[j * a..(j + 1) * a];
            let input = SampleInput {
                logits: &logits[j * a..(j + 1) * a],
                value: values[j],
                action: b.actions[i] as usize,
                old_logp: b.logp[i],
                old_probs: &b.probs[i * a..(i + 1) * a],
                old_value: b.values[i],
                advantage: self.advantage(i),
                ret: b.returns[i],
            };
            let s = sample_loss_into(&input, self.cfg, self.kl_coef, &mut buffers, d);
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
        if let Some(c) = &self.cost {
            // The cost critic regresses the cost returns (half squared error, vf_coef).
            let mut tape = Tape::default();
            let values = c.critic.forward(&x, k, &mut tape).to_vec();
            let mut d = vec![0.0f32; k];
            for (j, &i) in chunk.iter().enumerate() {
                let err = values[j] - b.cost_returns[i];
                r.cost_v_loss += 0.5 * (err * err) as f64;
                d[j] = self.cfg.vf_coef * err * inv;
            }
            r.grad_cost = vec![0.0; c.critic.params.len()];
            c.critic.backward(&mut tape, &d, &mut r.grad_cost);
        }
        r
    }
}
