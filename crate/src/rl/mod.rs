//! Learning: the hand-written MLP and Adam (`nn`), the policy (`policy`), running statistics
//! (`stats`) and PPO ([`ppo`]). Generic over any [`crate::env::Environment`].

mod nn;
mod parallel;
mod policy;
pub mod ppo;
mod stats;

pub use self::nn::{axpy, dot, tanh, Adam, Mlp, Tape};
pub use self::policy::{sample_index, softmax, Policy, PolicyScratch};
pub use self::stats::RunningMeanStd;
