//! Learning: the hand-written MLP and Adam ([`nn`]), the policy ([`policy`]), running statistics
//! ([`stats`]) and PPO ([`ppo`]). Generic over any [`crate::env::Environment`].

pub mod nn;
mod parallel;
pub mod policy;
pub mod ppo;
pub mod stats;

pub use self::policy::{softmax, Policy, PolicyScratch};
pub use self::ppo::{PpoConfig, Trainer, TrainerState, UpdateStats};
pub use self::stats::RunningMeanStd;
