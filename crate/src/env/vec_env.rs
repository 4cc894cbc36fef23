//! N envs stepped together into flat buffers, with Gymnasium's autoreset.

use rand_xoshiro::rand_core::{Rng, SeedableRng};

use crate::env::pushing::Env;
use crate::env::recorder::EpisodeSummary;
use crate::error::Error;
use crate::math::SeededRng;
use crate::sim::Action;
use crate::task::TaskConfig;
use crate::task::{CostVariant, Normaliser};

/// N envs stepped together into flat buffers, with Gymnasium's autoreset: an env whose episode
/// ends is reset at once, its last observation kept in `final_obs` (to bootstrap on truncation)
/// and its summary queued in `finished`.
pub struct VecEnv {
    envs: Vec<Env>,
    obs_size: usize,
    rng: SeededRng,
    /// Observations, `n x observation_size`.
    pub obs: Vec<f32>,
    /// The observation that ended each env's episode on the last step (valid where done).
    pub final_obs: Vec<f32>,
    /// Rewards of the last step.
    pub rewards: Vec<f32>,
    /// Costs c(t) of the last step.
    pub costs: Vec<f32>,
    /// Terminated flags of the last step.
    pub terminated: Vec<bool>,
    /// Truncated flags of the last step.
    pub truncated: Vec<bool>,
    /// Summaries of the episodes finished since the last [`VecEnv::drain_finished`].
    pub finished: Vec<EpisodeSummary>,
}

impl VecEnv {
    /// `n` envs of a task, seeded from `seed`.
    pub fn new(cfg: &TaskConfig, variant: CostVariant, n: usize, seed: u64) -> Result<VecEnv, Error> {
        if n == 0 || n > 4096 {
            return Err(Error::invalid("num_envs", "must be 1 to 4096"));
        }
        let envs = (0..n).map(|_| Env::new(cfg.clone(), variant)).collect::<Result<Vec<_>, _>>()?;
        let obs_size = envs[0].observation_size();
        let mut v = VecEnv {
            envs,
            obs_size,
            rng: SeededRng::seed_from_u64(seed),
            obs: vec![0.0; n * obs_size],
            final_obs: vec![0.0; n * obs_size],
            rewards: vec![0.0; n],
            costs: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            finished: Vec::with_capacity(4 * n),
        };
        for i in 0..n {
            let s = v.rng.next_u64();
            v.envs[i].reset(s)?;
            v.obs[i * obs_size..(i + 1) * obs_size].copy_from_slice(v.envs[i].obs());
        }
        Ok(v)
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false: a VecEnv holds at least one env.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Observation size of one env.
    pub fn observation_size(&self) -> usize {
        self.obs_size
    }

    /// The envs.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Steps every env with its action.
    pub fn step(&mut self, actions: &[i64]) -> Result<(), Error> {
        if actions.len() != self.envs.len() {
            return Err(Error::Length { what: "actions", got: actions.len(), expected: self.envs.len() });
        }
        for &a in actions {
            Action::from_index(a)?;
        }
        let k = self.obs_size;
        for (i, env) in self.envs.iter_mut().enumerate() {
            let s = env.step(actions[i])?;
            self.rewards[i] = s.reward as f32;
            self.costs[i] = s.cost as f32;
            self.terminated[i] = s.terminated;
            self.truncated[i] = s.truncated;
            if s.terminated || s.truncated {
                self.final_obs[i * k..(i + 1) * k].copy_from_slice(s.obs);
                self.finished.push(env.recorder().summary);
                let seed = self.rng.next_u64();
                env.reset(seed)?;
            }
            self.obs[i * k..(i + 1) * k].copy_from_slice(env.obs());
        }
        Ok(())
    }

    /// Takes the finished-episode summaries.
    pub fn drain_finished(&mut self) -> impl Iterator<Item = EpisodeSummary> + '_ {
        self.finished.drain(..)
    }

    /// Every env's normaliser, in order.
    pub fn normalisers(&self) -> Vec<Normaliser> {
        self.envs.iter().map(|e| *e.normaliser()).collect()
    }

    /// Restores the normalisers (one per env).
    pub fn set_normalisers(&mut self, ns: &[Normaliser]) -> Result<(), Error> {
        if ns.len() != self.envs.len() {
            return Err(Error::Length { what: "normalisers", got: ns.len(), expected: self.envs.len() });
        }
        for (e, n) in self.envs.iter_mut().zip(ns) {
            e.set_normaliser(*n)?;
        }
        Ok(())
    }
}
