//! The tasks: what a task is made of (`config`: room, floor, boxes, goal, reward rule, with
//! validation), what a user changes (`edits`: mu, masses, drive), where things start (`layout`: configurations and start checks), what the robot
//! pays (`cost`: the paper's pushing energy and the normalisers of c(t) and c(tau)), and what is
//! still to do (`to_go`: the distance and the least energy to the goal).

mod budget;
mod config;
mod cost;
mod edits;
mod layout;
mod scenes;
mod to_go;

pub use self::budget::{BudgetRule, MAX_FACTOR};
pub use self::config::{
    BoxSpec, Goal, GoalDraw, Layout, NamedPhysics, ObservationFrame, RewardRule, SceneDistribution,
    TaskConfig, DETOUR_GAIN, MASS_LIMITS, MAX_CONFIG_BYTES, MAX_OBSTACLES, MU_LIMITS, OLDEST_SAME_PHYSICS,
    ROOM, START_NOISE, TASK_VERSION,
};
pub use self::cost::{
    footprint_travel, pushing_energy, CostVariant, EnergyKind, FixedBounds, Normaliser, RunningBounds,
    StepEnergy,
};
pub use self::edits::Edits;
pub use self::scenes::{named_scene, scene_names, PUSHABLE_SHARE};
pub use self::to_go::{
    box_energy_to_go, boxes_within, distance_to_go, distance_to_work, energy_to_go, least_mu_descent,
    least_mu_length, region_to_go_and_descent, slippery_band_reaches_goal, straight_energy,
};
