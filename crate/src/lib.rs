//! pushwork: a planar rapier2d reduction of Song et al., "Learning to Rearrange with
//! Physics-Inspired Risk Awareness": a two-wheeled robot pushes boxes across a floor with a
//! friction field and pays for the physical work it spends.
//!
//! The modules, one concept each:
//! * [`floor`]: the friction field and the exact Coulomb friction of a box footprint;
//! * [`robot`]: differential drive, actions, wheel limits;
//! * [`physics`]: the rapier world (every rapier call lives there);
//! * [`cost`]: the paper's pushing energy and the normalisers of c(t) and c(tau);
//! * [`tasks`]: the two tasks as validated data;
//! * [`env`]: the Gymnasium-style env, episode recorder, vectorised env and rollout digest;
//! * [`nn`]: the hand-written MLP and Adam; [`ppo`]: PPO in one file; [`cartpole`]: its reference
//!   problem; [`policy_file`]: the versioned policy JSON shared by Rust and JS.
//!
//! ```
//! use pushwork::{CostVariant, Env};
//!
//! let mut env = Env::named("friction", CostVariant::PushingRunning)?;
//! assert_eq!((env.observation_size(), env.action_count()), (8, 4));
//! env.reset(42)?;
//! let step = env.step(0)?; // forward
//! assert!((0.0..=1.0).contains(&step.cost) && step.info.robot_energy > 0.0);
//! assert!(env.step(4).is_err()); // actions are 0..4
//! # Ok::<(), pushwork::Error>(())
//! ```

pub mod cartpole;
pub mod cost;
pub mod env;
pub mod error;
pub mod eval;
pub mod floor;
pub mod nn;
pub mod physics;
pub mod policy_file;
pub mod ppo;
pub mod robot;
pub mod tasks;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use cost::{CostVariant, Normaliser};
pub use env::{Env, EpisodeSummary, Info, Step, VecEnv};
pub use error::Error;
pub use robot::Action;
pub use tasks::TaskConfig;
