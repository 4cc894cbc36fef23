//! PPO's hyperparameters: one struct, a doc line and a default per field (CleanRL's `Args`), the
//! paper's RLlib preset, and a `validate` that names the first impossible field.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::math::check_range;
use crate::rl::ppo::lagrangian::BudgetConfig;

/// Most samples one rollout may hold (num_envs x num_steps): sizes are checked before anything is
/// allocated.
pub const MAX_BATCH: usize = 1 << 20;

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
    /// An energy budget: maximise the return subject to a mean episode energy of at most the
    /// budget, by PPO-Lagrangian with a PID multiplier (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub budget: Option<BudgetConfig>,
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
            budget: None,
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
        if self.batch_size() > MAX_BATCH {
            return Err(Error::invalid(
                "num_steps",
                format!(
                    "num_envs x num_steps is {}, above the {MAX_BATCH} samples a batch may hold",
                    self.batch_size()
                ),
            ));
        }
        int("minibatch_size", self.minibatch_size, 1, self.batch_size())?;
        int("update_epochs", self.update_epochs, 1, 1000)?;
        int("threads", self.threads, 0, 1024)?;
        if self.total_steps == 0 || self.total_steps > 10_000_000_000 {
            return Err(Error::invalid("total_steps", "must be 1 to 1e10"));
        }
        let real = |f: &str, x: f32, lo: f32, hi: f32| check_range(f, x as f64, lo as f64, hi as f64);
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
        if let Some(b) = &self.budget {
            b.validate()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
