//! The policy file: one versioned JSON format, written by `pushwork train` and read by Rust and
//! JS alike. It carries the task (and its full config), the cost variant, the architecture, the
//! observation layout, the weights, the cost normalisers and the command that trained it.
//!
//! Reading is defensive: a size limit before parsing, then shapes, finite values and consistency
//! are checked; nothing is allocated from a size the file merely claims.

use serde::{Deserialize, Serialize};

use crate::env::Env;
use crate::env::{observation_names as task_observation_names, observation_size};
use crate::error::Error;
use crate::rl::ppo::{PpoConfig, Trainer};
use crate::rl::Policy;
use crate::sim::Action;
use crate::task::{CostVariant, Normaliser};
use crate::task::{TaskConfig, OLDEST_SAME_PHYSICS, TASK_VERSION};

/// The `format` field of every policy file.
pub const FORMAT: &str = "pushwork-policy";
/// The current version: 2 adds `task_version`.
pub const VERSION: u32 = 2;
/// Largest policy file accepted (bytes).
pub const MAX_POLICY_BYTES: usize = 16 << 20;

/// The network's shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Architecture {
    /// Hidden widths of the actor and of the critic.
    pub hidden: Vec<usize>,
    /// Hidden activation (always "tanh").
    pub activation: String,
}

/// How the training went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Training {
    /// Seed of the run.
    pub seed: u64,
    /// Environment steps trained.
    pub steps: u64,
    /// Updates done.
    pub updates: u64,
    /// Hyperparameters.
    pub config: PpoConfig,
}

/// A policy file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyFile {
    /// Always "pushwork-policy".
    pub format: String,
    /// Format version (2).
    pub version: u32,
    /// The version of the task physics the policy was trained on ([`TASK_VERSION`]); a file
    /// without one predates it (0).
    #[serde(default)]
    pub task_version: u32,
    /// Task name: "friction", "mass", "mass-near", a custom config's name, or "cartpole".
    pub task: String,
    /// The cost variant trained with (none for CartPole).
    pub cost: Option<CostVariant>,
    /// The task's full config (none for CartPole).
    pub task_config: Option<TaskConfig>,
    /// Names of the observation components, in order.
    pub observation: Vec<String>,
    /// Names of the actions, in order.
    pub actions: Vec<String>,
    /// Network shape.
    pub architecture: Architecture,
    /// The weights and the observation normalisation.
    pub policy: Policy,
    /// The envs' cost normalisers at the end of training (to resume it).
    pub normalisers: Vec<Normaliser>,
    /// The command that made this file.
    pub command: String,
    /// Training details.
    pub training: Training,
}

/// Names of the robot's actions.
pub fn action_names() -> Vec<String> {
    Action::ALL.iter().map(|a| a.name().to_string()).collect()
}

impl PolicyFile {
    /// The file of a pushing-task training: its policy, the envs' normalisers and the command.
    pub fn from_trainer(
        trainer: &Trainer<Env>,
        task: &TaskConfig,
        cost: CostVariant,
        command: String,
    ) -> PolicyFile {
        let state = trainer.state();
        PolicyFile {
            format: FORMAT.into(),
            version: VERSION,
            task_version: TASK_VERSION,
            task: task.name.clone(),
            cost: Some(cost),
            task_config: Some(task.clone()),
            observation: task_observation_names(task),
            actions: action_names(),
            architecture: Architecture { hidden: state.config.hidden.clone(), activation: "tanh".into() },
            policy: state.policy.clone(),
            normalisers: trainer.envs().map(|e| *e.normaliser()).collect(),
            command,
            training: Training {
                seed: state.seed,
                steps: state.global_step,
                updates: state.updates,
                config: state.config.clone(),
            },
        }
    }

    /// Parses and validates a policy document.
    pub fn from_json(text: &str) -> Result<PolicyFile, Error> {
        if text.len() > MAX_POLICY_BYTES {
            return Err(Error::Parse {
                what: "policy",
                message: format!("{} bytes, above the limit of {MAX_POLICY_BYTES}", text.len()),
            });
        }
        let file: PolicyFile = serde_json::from_str(text)
            .map_err(|e| Error::Parse { what: "policy", message: e.to_string() })?;
        file.validate()?;
        Ok(file)
    }

    /// The compact JSON text (deterministic: the same policy gives the same bytes).
    pub fn to_json(&self) -> Result<String, Error> {
        serde_json::to_string(self).map_err(|e| Error::Parse { what: "policy", message: e.to_string() })
    }

    /// Checks the whole file for consistency: its format, its networks, and its task.
    pub fn validate(&self) -> Result<(), Error> {
        if self.format != FORMAT {
            return Err(Error::invalid("format", format!("must be \"{FORMAT}\", not \"{}\"", self.format)));
        }
        if self.version == 1 {
            return Err(Error::invalid(
                "version",
                format!(
                    "1: this policy was trained on the physics before box-floor friction joined the \
                     contact solve (task version 0; this build runs task version {TASK_VERSION}), and \
                     would push boxes it can no longer move; retrain it with its command: {}",
                    self.command
                ),
            ));
        }
        if self.version != VERSION {
            return Err(Error::invalid(
                "version",
                format!("{} is not supported (this build reads {VERSION})", self.version),
            ));
        }
        if !(OLDEST_SAME_PHYSICS..=TASK_VERSION).contains(&self.task_version) {
            return Err(Error::invalid(
                "task_version",
                format!(
                    "{} is not among this build's task versions {OLDEST_SAME_PHYSICS} to {TASK_VERSION}: \
                     the physics differ; retrain with: {}",
                    self.task_version, self.command
                ),
            ));
        }
        self.validate_networks()?;
        self.training.config.validate()?;
        match (&self.task_config, self.task.as_str()) {
            (None, "cartpole") => Ok(()),
            (Some(cfg), _) => self.validate_task(cfg),
            (None, task) => Err(Error::invalid(
                "task_config",
                format!("is missing: \"{task}\" is not a task without a config (only cartpole is)"),
            )),
        }
    }

    /// The networks, their declared architecture, and the observation and action names.
    fn validate_networks(&self) -> Result<(), Error> {
        self.policy.validate()?;
        if self.architecture.activation != "tanh" {
            return Err(Error::invalid("architecture.activation", "must be \"tanh\""));
        }
        let sizes = &self.policy.actor.sizes;
        if sizes[1..sizes.len() - 1] != self.architecture.hidden[..]
            || self.policy.critic.sizes[1..self.policy.critic.sizes.len() - 1] != self.architecture.hidden[..]
        {
            return Err(Error::invalid("architecture.hidden", "does not match the networks' widths"));
        }
        if self.observation.len() != self.policy.observation_size() {
            return Err(Error::Length {
                what: "observation names",
                got: self.observation.len(),
                expected: self.policy.observation_size(),
            });
        }
        if self.actions.len() != self.policy.action_count() {
            return Err(Error::Length {
                what: "action names",
                got: self.actions.len(),
                expected: self.policy.action_count(),
            });
        }
        Ok(())
    }

    /// A pushing task's config, and that the policy and the normalisers fit it.
    fn validate_task(&self, cfg: &TaskConfig) -> Result<(), Error> {
        cfg.validate()?;
        if cfg.name != self.task {
            return Err(Error::invalid(
                "task_config.name",
                format!("is \"{}\" but the file's task is \"{}\"", cfg.name, self.task),
            ));
        }
        let expected = observation_size(cfg);
        if self.policy.observation_size() != expected {
            return Err(Error::invalid(
                "policy",
                format!(
                    "takes {} observations, but the task gives {expected}",
                    self.policy.observation_size()
                ),
            ));
        }
        let names = task_observation_names(cfg);
        if self.observation != names {
            let at = self.observation.iter().zip(&names).position(|(a, b)| a != b).unwrap_or(0);
            return Err(Error::invalid(
                "observation",
                format!(
                    "component {at} is \"{}\", but the task's observation has \"{}\" there: the file was \
                     written for another observation layout",
                    self.observation.get(at).map_or("", |s| s.as_str()),
                    names.get(at).map_or("", |s| s.as_str())
                ),
            ));
        }
        if self.policy.action_count() != Action::COUNT {
            return Err(Error::invalid(
                "policy",
                format!("has {} actions, the robot {}", self.policy.action_count(), Action::COUNT),
            ));
        }
        let cost = self.cost.ok_or_else(|| Error::invalid("cost", "is required for a pushing task"))?;
        for (i, n) in self.normalisers.iter().enumerate() {
            n.validate()?;
            if n.variant != cost {
                return Err(Error::invalid(
                    format!("normalisers[{i}].variant"),
                    "differs from the file's cost",
                ));
            }
        }
        Ok(())
    }

    /// Checks that this policy fits a task by name (and, if given, a cost variant).
    pub fn check_task(&self, task: &str) -> Result<(), Error> {
        if self.task != task {
            return Err(Error::invalid(
                "task",
                format!("the policy was trained for \"{}\", not \"{task}\"", self.task),
            ));
        }
        Ok(())
    }

    /// Writes the file atomically: to a temporary file beside it, then renamed over it, so that a
    /// failure never leaves a half-written policy (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn write(&self, path: &std::path::Path) -> Result<(), Error> {
        crate::io::fs::write_atomically(path, self.to_json()?.as_bytes())
    }

    /// Reads and validates a policy file, refusing one above [`MAX_POLICY_BYTES`] before reading it
    /// (native only).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn read(path: &std::path::Path) -> Result<PolicyFile, Error> {
        PolicyFile::from_json(&crate::io::fs::read_text(path, MAX_POLICY_BYTES, "policy")?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::SeededRng;
    use rand_xoshiro::rand_core::SeedableRng;

    fn sample() -> PolicyFile {
        let cfg = TaskConfig::friction();
        let mut rng = SeededRng::seed_from_u64(5);
        let policy = Policy::new(8, 4, &[16, 16], &mut rng);
        PolicyFile {
            format: FORMAT.into(),
            version: VERSION,
            task_version: TASK_VERSION,
            task: "friction".into(),
            cost: Some(CostVariant::PushingRunning),
            task_config: Some(cfg.clone()),
            observation: task_observation_names(&cfg),
            actions: action_names(),
            architecture: Architecture { hidden: vec![16, 16], activation: "tanh".into() },
            policy,
            normalisers: vec![Normaliser::new(CostVariant::PushingRunning, cfg.fixed_bounds)],
            command: "pushwork train --task friction".into(),
            training: Training {
                seed: 5,
                steps: 0,
                updates: 0,
                config: PpoConfig { hidden: vec![16, 16], ..PpoConfig::default() },
            },
        }
    }

    #[test]
    fn round_trips_byte_for_byte() {
        let f = sample();
        let text = f.to_json().unwrap();
        let back = PolicyFile::from_json(&text).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.to_json().unwrap(), text);
        assert_eq!(f.actions, vec!["forward", "turn-left", "turn-right", "stop"]);
        assert_eq!(f.observation[4], "box0.x");
    }

    #[test]
    fn malformed_and_hostile_files_are_refused_with_a_reason() {
        let good = sample();
        let mut cases: Vec<(String, &str)> = vec![
            ("{".into(), "cannot parse"),
            ("[]".into(), "cannot parse"),
            (" ".repeat(MAX_POLICY_BYTES + 1), "above the limit"),
        ];
        let mut f = good.clone();
        f.format = "something".into();
        cases.push((f.to_json().unwrap(), "format"));
        let mut f = good.clone();
        f.version = 99;
        cases.push((f.to_json().unwrap(), "version"));
        let mut f = good.clone();
        f.version = 1;
        cases.push((f.to_json().unwrap(), "before box-floor friction joined the contact solve"));
        let mut f = good.clone();
        f.task_version = 0;
        cases.push((f.to_json().unwrap(), "task_version"));
        let mut f = good.clone();
        f.task_config = None;
        cases.push((f.to_json().unwrap(), "task_config"));
        let mut f = good.clone();
        f.policy.actor.params.truncate(10);
        cases.push((f.to_json().unwrap(), "network parameters"));
        let mut f = good.clone();
        f.policy.actor.sizes[1] = 1_000_000_000;
        cases.push((f.to_json().unwrap(), "widths"));
        let mut f = good.clone();
        f.task = "mass".into();
        cases.push((f.to_json().unwrap(), "task_config.name"));
        let mut f = good.clone();
        f.task = "mass".into();
        f.task_config = Some(TaskConfig::mass());
        cases.push((f.to_json().unwrap(), "observations"));
        let mut f = good.clone();
        f.policy.obs_std[0] = 0.0;
        cases.push((f.to_json().unwrap(), "std"));
        let mut f = good.clone();
        f.normalisers[0].variant = CostVariant::None;
        cases.push((f.to_json().unwrap(), "normalisers[0]"));
        // NaN cannot be written in JSON; a huge literal overflows to a parse error.
        let text = good.to_json().unwrap().replacen("\"params\":[", "\"params\":[1e999,", 1);
        cases.push((text, "cannot parse"));
        for (text, needle) in cases {
            let err = match PolicyFile::from_json(&text) {
                Ok(_) => panic!("accepted a file that should fail with `{needle}`"),
                Err(e) => e.to_string(),
            };
            assert!(err.contains(needle), "expected `{needle}` in `{err}`");
        }
        assert!(good.check_task("mass").is_err() && good.check_task("friction").is_ok());
    }

    #[test]
    #[cfg(not(target_arch = "wasm32"))]
    fn atomic_write_leaves_no_partial_file() {
        let dir = std::env::temp_dir().join(format!("pushwork-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.json");
        sample().write(&path).unwrap();
        assert!(PolicyFile::from_json(&std::fs::read_to_string(&path).unwrap()).is_ok());
        // Writing into a missing directory fails and creates nothing.
        let bad = dir.join("missing").join("p.json");
        match sample().write(&bad) {
            Err(Error::Io { path, .. }) => assert!(path.contains("missing"), "{path}"),
            other => panic!("expected an I/O error naming the path, got {other:?}"),
        }
        assert!(!bad.exists());
        // Reading a missing file names it too, as an I/O error rather than a parse error.
        let err = PolicyFile::read(&bad).unwrap_err();
        assert!(
            matches!(&err, Error::Io { action: "read", .. }) && err.to_string().contains("missing"),
            "{err}"
        );
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
