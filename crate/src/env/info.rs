//! What a step returns: the reward case, every term by name, and Gymnasium's tuple with
//! Safety-Gymnasium's cost.

use serde::{Deserialize, Serialize};

/// Which case of the reward equation a step fell into.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardCase {
    /// The episode succeeded.
    Success,
    /// The robot touched a wall or obstacle.
    Collision,
    /// The robot pushed a box (touched it and moved it by `min_push_travel` or more; friction task).
    Push,
    /// Anything else.
    #[default]
    Idle,
    /// The step took the episode's pushing energy above its budget (which ends it).
    OverBudget,
}

impl RewardCase {
    /// The name of the case, as files and the Python package write it.
    pub fn name(self) -> &'static str {
        match self {
            RewardCase::Success => "success",
            RewardCase::Collision => "collision",
            RewardCase::Push => "push",
            RewardCase::Idle => "idle",
            RewardCase::OverBudget => "over-budget",
        }
    }
}

/// Every term of a step, by name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// Action steps taken in this episode, this one included.
    pub step: u32,
    /// The paper's pushing energy E(t), summed over the boxes (J).
    pub pushing_energy: f64,
    /// The exact dissipated box-floor friction work (J).
    pub exact_work: f64,
    /// The robot's wheel work (J).
    pub robot_energy: f64,
    /// The step cost c(t) of the env's cost variant.
    pub step_cost: f64,
    /// The episode cost c(tau), on the step that ends a successful episode.
    pub episode_cost: Option<f64>,
    /// Did the robot push a box: touch it and move it by at least the task's `min_push_travel`?
    pub pushing: bool,
    /// Was this a collision step?
    pub collision: bool,
    /// Collision steps so far in the episode.
    pub collisions: u32,
    /// Did the episode succeed on this step?
    pub success: bool,
    /// Did this step take the episode over its energy budget (ending it)?
    pub over_budget: bool,
    /// The reward case.
    pub case: RewardCase,
    /// The shaping term included in the reward (0 unless the task sets `shaping`).
    pub shaping: f64,
}

impl Info {
    /// The numeric terms as `(name, value)` pairs, for logs and the browser.
    pub fn terms(&self) -> [(&'static str, f64); 9] {
        [
            ("pushing_energy", self.pushing_energy),
            ("exact_work", self.exact_work),
            ("robot_energy", self.robot_energy),
            ("step_cost", self.step_cost),
            ("episode_cost", self.episode_cost.unwrap_or(f64::NAN)),
            ("pushing", self.pushing as u8 as f64),
            ("collision", self.collision as u8 as f64),
            ("collisions", self.collisions as f64),
            ("success", self.success as u8 as f64),
        ]
    }
}

/// What `step` returns: Gymnasium's tuple with Safety-Gymnasium's cost.
#[derive(Debug)]
pub struct Step<'a> {
    /// The observation after the step.
    pub obs: &'a [f32],
    /// The reward.
    pub reward: f64,
    /// c(t), the normalised physical cost of the step.
    pub cost: f64,
    /// The episode ended by success or by too many collisions.
    pub terminated: bool,
    /// The episode ran out of steps.
    pub truncated: bool,
    /// Every term.
    pub info: Info,
}
