//! PPO, split by concept (after CleanRL's `ppo.py`, whose single file is "not meant to be
//! imported"; this one is imported by the CLI, the evaluator and the facade): the hyperparameters
//! (`config`), one env's rollout (`rollout`), GAE ([`gae`]), the per-sample loss (`loss`),
//! energy budgets by PPO-Lagrangian (`lagrangian`), the optimiser (`trainer`), an update spread
//! over workers that share no memory (`spread`) and the statistics of an update with their CSV
//! (`stats`).

mod config;
mod gae;
mod lagrangian;
mod loss;
mod rollout;
mod spread;
mod stats;
mod trainer;

pub use self::config::{PpoConfig, MAX_BATCH};
pub use self::gae::{gae, Trajectory};
pub use self::lagrangian::{BudgetConfig, Multiplier};
pub use self::loss::{
    explained_variance, sample_loss, sample_loss_into, LossBuffers, SampleInput, SampleLoss,
};
pub use self::spread::{decode_chunks, encode_chunks};
pub use self::stats::UpdateStats;
pub use self::trainer::{ChunkResult, ConstraintState, Minibatch, Trainer, TrainerState, CHUNK};
