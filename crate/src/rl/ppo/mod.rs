//! PPO, split by concept (after CleanRL's `ppo.py`, whose single file is "not meant to be
//! imported"; this one is imported by the CLI, the evaluator and the facade): the hyperparameters
//! ([`config`]), GAE ([`gae`]), the per-sample loss ([`loss`]) and the trainer ([`trainer`]).

pub mod config;
pub mod gae;
pub mod lagrangian;
pub mod loss;
pub mod trainer;

pub use self::config::PpoConfig;
pub use self::gae::{gae, Trajectory};
pub use self::lagrangian::{BudgetConfig, Multiplier};
pub use self::loss::{explained_variance, sample_loss, SampleInput, SampleLoss};
pub use self::trainer::{Trainer, TrainerState, UpdateStats};
