//! The tasks: what a task is made of ([`config`]: room, floor, boxes, goal, reward rule, with
//! validation), what a user changes ([`edits`]: mu, masses, drive), where things start ([`layout`]: configurations and start checks), what the robot
//! pays ([`cost`]: the paper's pushing energy and the normalisers of c(t) and c(tau)), and what is
//! still to do ([`to_go`]: the distance and the least energy to the goal).

pub mod budget;
pub mod config;
pub mod cost;
pub mod edits;
pub mod layout;
pub mod scenes;
pub mod to_go;

pub use self::budget::BudgetRule;
pub use self::config::{
    BoxSpec, Goal, GoalDraw, Layout, ObservationFrame, RewardRule, SceneDistribution, TaskConfig,
    MASS_LIMITS, MAX_CONFIG_BYTES, MU_LIMITS, ROOM, START_NOISE, TASK_VERSION,
};
pub use self::cost::{CostVariant, EnergyKind, FixedBounds, Normaliser, StepEnergy};
pub use self::edits::Edits;
pub use self::scenes::{named_scene, scene_names, PUSHABLE_SHARE};
pub use crate::sim::geometry::{Pose, Rect};
pub use crate::sim::world::{Obstacle, MAX_BOXES};
