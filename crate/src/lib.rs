//! pushwork: a planar rapier2d reduction of Song et al., "Learning to Rearrange with
//! Physics-Inspired Risk Awareness": a two-wheeled robot pushes boxes across a floor with a
//! friction field and pays for the physical work it spends.
//!
//! The crate is layered, lowest first: each layer imports only from itself and the layers listed
//! before it (a test, `tests/layers.rs`, fails on an import that breaks the order or closes a
//! circle):
//! * [`Error`]: the one error type (module `error`);
//! * [`math`]: the vector type, the seeded generator, range checks;
//! * [`palette`]: the scene's colours, shared by every renderer;
//! * [`sim`]: the friction field, the robot's drive and the rapier world (the only code that
//!   touches rapier);
//! * [`task`]: the two tasks as validated data, their layouts, and the physical cost;
//! * [`mod@env`]: the Gymnasium-style env, its recorder, the vectorised env, digests, CartPole;
//! * [`rl`]: the MLP, the policy and PPO;
//! * [`io`]: the policy file; [`eval`]: greedy evaluation and the paper's metrics;
//! * [`train`]: the one training recipe and checkpoints; `grid` (native only): the paper's grid
//!   of runs, its tables, figures and report;
//! * `web` (wasm32 only): the JavaScript facade.
//!
//! ```
//! use pushwork::env::Env;
//! use pushwork::task::CostVariant;
//!
//! let mut env = Env::named("friction", CostVariant::PushingRunning)?;
//! assert_eq!((env.observation_size(), env.action_count()), (8, 4));
//! env.reset(42)?;
//! let step = env.step(0)?; // forward
//! assert!((0.0..=1.0).contains(&step.cost) && step.info.robot_energy > 0.0);
//! assert!(env.step(4).is_err()); // actions are 0..4
//! # Ok::<(), pushwork::Error>(())
//! ```
#![warn(missing_docs)]

pub mod env;
mod error;
pub mod eval;
#[cfg(not(target_arch = "wasm32"))]
pub mod grid;
pub mod io;
pub mod math;
pub mod palette;
pub mod rl;
pub mod sim;
pub mod task;
pub mod train;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use error::Error;

/// The README's Rust example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;
