//! A training saved mid-run: the recipe, the trainer's whole state (networks, optimiser,
//! statistics) and the envs' cost normalisers. Resuming it continues bit for bit (the envs
//! restart their episodes).

use serde::{Deserialize, Serialize};

use crate::env::Env;
use crate::error::Error;
use crate::io::MAX_POLICY_BYTES;
use crate::rl::ppo::{Trainer, TrainerState};
use crate::task::Normaliser;
use crate::train::recipe::Recipe;

/// Largest checkpoint accepted (bytes): four policies' worth (networks and optimiser moments).
pub const MAX_CHECKPOINT_BYTES: usize = 4 * MAX_POLICY_BYTES;

/// A saved training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// What is being trained.
    pub recipe: Recipe,
    /// The trainer's state.
    pub state: TrainerState,
    /// The envs' cost normalisers, in env order.
    pub normalisers: Vec<Normaliser>,
}

impl Checkpoint {
    /// The checkpoint of a running trainer of `recipe`.
    pub fn of(recipe: &Recipe, trainer: &Trainer<Env>) -> Checkpoint {
        Checkpoint {
            recipe: recipe.clone(),
            state: trainer.state().clone(),
            normalisers: trainer.envs().map(|e| *e.normaliser()).collect(),
        }
    }

    /// The JSON text.
    pub fn to_json(&self) -> Result<String, Error> {
        serde_json::to_string(self).map_err(|e| Error::Parse { what: "checkpoint", message: e.to_string() })
    }

    /// Parses a checkpoint (size-limited).
    pub fn from_json(text: &str) -> Result<Checkpoint, Error> {
        if text.len() > MAX_CHECKPOINT_BYTES {
            return Err(Error::Parse {
                what: "checkpoint",
                message: format!("{} bytes, above the limit of {MAX_CHECKPOINT_BYTES}", text.len()),
            });
        }
        serde_json::from_str(text).map_err(|e| Error::Parse { what: "checkpoint", message: e.to_string() })
    }

    /// The trainer again, over fresh envs with their normalisers restored; `threads` as in
    /// [`Recipe::threads`].
    pub fn resume(self, threads: usize) -> Result<Trainer<Env>, Error> {
        self.recipe.validate()?;
        let task = self.recipe.task_config()?;
        let mut state = self.state;
        state.config.threads = threads;
        let n = state.config.num_envs;
        if self.normalisers.len() != n {
            return Err(Error::Length { what: "normalisers", got: self.normalisers.len(), expected: n });
        }
        let envs = (0..n).map(|_| Env::new(task.clone(), self.recipe.cost)).collect::<Result<Vec<_>, _>>()?;
        let mut trainer = Trainer::from_state(envs, state)?;
        for (e, nm) in trainer.envs_mut().zip(self.normalisers) {
            e.set_normaliser(nm)?;
        }
        Ok(trainer)
    }
}
