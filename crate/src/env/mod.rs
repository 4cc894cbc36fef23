//! The environments: the pushing env shared by both tasks (`pushing`), what a step returns
//! (`info`), the episode recorder (`recorder`), N envs stepped together (`vec_env`), the
//! rollout digests that pin the simulation (`digest`), and CartPole, the learner's reference
//! problem (`cartpole`). [`Environment`] is what a learner needs of any of them.

mod cartpole;
mod digest;
mod info;
mod pushing;
mod recorder;
mod vec_env;

pub use self::cartpole::{CartPole, MAX_STEPS};
pub use self::digest::rollout_digest;
pub use self::info::{Info, RewardCase, Step};
pub use self::pushing::{observation_names, observation_size, Env, BUDGET_RATIO_CAP, NO_MASS_FRAMES};
pub use self::recorder::{EpisodeSummary, Recorder};
pub use self::vec_env::VecEnv;

use crate::error::Error;
use crate::task::StepEnergy;

/// What one step of an environment gives a learner.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transition {
    /// The reward.
    pub reward: f64,
    /// The physical energies of the step (J; zero for an env without them), which an energy
    /// budget constrains.
    pub energy: StepEnergy,
    /// The episode ended (success, failure).
    pub terminated: bool,
    /// The episode ran out of time.
    pub truncated: bool,
}

/// What a learner needs of an environment: sizes, reset, step, the observation and the summary of
/// the episode so far.
pub trait Environment: Send {
    /// Observation length.
    fn observation_size(&self) -> usize;
    /// Number of discrete actions.
    fn action_count(&self) -> usize;
    /// Starts an episode.
    fn reset_env(&mut self, seed: u64) -> Result<(), Error>;
    /// One step.
    fn step_env(&mut self, action: usize) -> Result<Transition, Error>;
    /// The current observation.
    fn observation(&self) -> &[f32];
    /// The episode so far.
    fn summary(&self) -> EpisodeSummary;
    /// The least energy still needed to finish from here (J; the potential of an energy budget's
    /// cost shaping; 0 for an env without one).
    fn energy_to_go(&self) -> f64 {
        0.0
    }
    /// Asks the env to keep [`Environment::energy_to_go`] solved after every step (a learner that
    /// reads it every step: the cost shaping), rather than on demand.
    fn keep_energy_to_go(&mut self) {}
    /// What the env carries from episode to episode that its trainer saves (the pushing env's
    /// cost normaliser), as JSON text: a training spread over workers sends it from the worker
    /// that steps the env to the one that saves it. Empty for an env that carries nothing.
    fn carried(&self) -> String {
        String::new()
    }
    /// Takes what [`Environment::carried`] gave.
    fn set_carried(&mut self, text: &str) -> Result<(), Error> {
        if text.is_empty() {
            Ok(())
        } else {
            Err(Error::invalid("carried", "this env carries nothing from episode to episode"))
        }
    }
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
    fn step_env(&mut self, action: usize) -> Result<Transition, Error> {
        let s = self.step(action as i64)?;
        let i = &s.info;
        let energy = StepEnergy { pushing: i.pushing_energy, exact: i.exact_work, robot: i.robot_energy };
        Ok(Transition { reward: s.reward, energy, terminated: s.terminated, truncated: s.truncated })
    }
    fn observation(&self) -> &[f32] {
        self.obs()
    }
    fn summary(&self) -> EpisodeSummary {
        self.recorder().summary
    }
    fn energy_to_go(&self) -> f64 {
        Env::energy_to_go(self)
    }
    fn keep_energy_to_go(&mut self) {
        Env::keep_energy_to_go(self)
    }
    fn carried(&self) -> String {
        serde_json::to_string(self.normaliser()).expect("a normaliser serialises")
    }
    fn set_carried(&mut self, text: &str) -> Result<(), Error> {
        let n = serde_json::from_str(text)
            .map_err(|e| Error::invalid("normaliser", format!("is not a cost normaliser: {e}")))?;
        self.set_normaliser(n)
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
    fn step_env(&mut self, action: usize) -> Result<Transition, Error> {
        let (reward, terminated, truncated) = self.step(action)?;
        Ok(Transition { reward, energy: StepEnergy::default(), terminated, truncated })
    }
    fn observation(&self) -> &[f32] {
        self.obs()
    }
    fn summary(&self) -> EpisodeSummary {
        CartPole::summary(self)
    }
}
