//! The environments: the pushing env shared by both tasks ([`pushing`]), what a step returns
//! ([`info`]), the episode recorder ([`recorder`]), N envs stepped together ([`vec_env`]), the
//! rollout digests that pin the simulation ([`digest`]), and CartPole, the learner's reference
//! problem ([`cartpole`]). [`Environment`] is what a learner needs of any of them.

pub mod cartpole;
pub mod digest;
pub mod info;
pub mod pushing;
pub mod recorder;
pub mod vec_env;

pub use self::cartpole::CartPole;
pub use self::digest::rollout_digest;
pub use self::info::{Info, RewardCase, Step};
pub use self::pushing::{distance_to_go, Env};
pub use self::recorder::{EpisodeSummary, Recorder};
pub use self::vec_env::VecEnv;

use crate::error::Error;

/// What a learner needs of an environment: sizes, reset, step, the observation and the summary of
/// the episode so far.
pub trait Environment: Send {
    /// Observation length.
    fn observation_size(&self) -> usize;
    /// Number of discrete actions.
    fn action_count(&self) -> usize;
    /// Starts an episode.
    fn reset_env(&mut self, seed: u64) -> Result<(), Error>;
    /// One step: `(reward, terminated, truncated)`.
    fn step_env(&mut self, action: usize) -> Result<(f64, bool, bool), Error>;
    /// The current observation.
    fn observation(&self) -> &[f32];
    /// The episode so far.
    fn summary(&self) -> EpisodeSummary;
}

impl Environment for Env {
    fn observation_size(&self) -> usize {
        Env::observation_size(self)
    }
    fn action_count(&self) -> usize {
        Env::action_count(self)
    }
    fn reset_env(&mut self, seed: u64) -> Result<(), Error> {
        self.reset(seed).map(|_| ())
    }
    fn step_env(&mut self, action: usize) -> Result<(f64, bool, bool), Error> {
        let s = self.step(action as i64)?;
        Ok((s.reward, s.terminated, s.truncated))
    }
    fn observation(&self) -> &[f32] {
        self.obs()
    }
    fn summary(&self) -> EpisodeSummary {
        self.recorder().summary
    }
}

impl Environment for CartPole {
    fn observation_size(&self) -> usize {
        4
    }
    fn action_count(&self) -> usize {
        2
    }
    fn reset_env(&mut self, seed: u64) -> Result<(), Error> {
        self.reset(seed);
        Ok(())
    }
    fn step_env(&mut self, action: usize) -> Result<(f64, bool, bool), Error> {
        self.step(action)
    }
    fn observation(&self) -> &[f32] {
        self.obs()
    }
    fn summary(&self) -> EpisodeSummary {
        CartPole::summary(self)
    }
}
