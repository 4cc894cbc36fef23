//! PPO, split by concept (after CleanRL's `ppo.py`, whose single file is "not meant to be
//! imported"; this one is imported by the CLI, the evaluator and the facade): the hyperparameters
//! ([`config`]), one env's rollout (`rollout`), GAE ([`gae`]), the per-sample loss ([`loss`]),
//! energy budgets by PPO-Lagrangian ([`lagrangian`]), the optimiser ([`trainer`]) and the
//! statistics of an update with their CSV ([`stats`]).

pub mod config;
pub mod gae;
pub mod lagrangian;
pub mod loss;
mod rollout;
pub mod stats;
pub mod trainer;

pub use self::config::PpoConfig;
pub use self::gae::{gae, Trajectory};
pub use self::lagrangian::{BudgetConfig, Multiplier};
pub use self::loss::{explained_variance, sample_loss, SampleInput, SampleLoss};
pub use self::stats::UpdateStats;
pub use self::trainer::{Trainer, TrainerState};
