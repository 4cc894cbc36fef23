//! The tasks: what a task is made of ([`config`]: room, floor, boxes, goal, reward rule, with
//! validation), where things start ([`layout`]: configurations and start checks), and what the
//! robot pays ([`cost`]: the paper's pushing energy and the normalisers of c(t) and c(tau)).

pub mod config;
pub mod cost;
pub mod layout;

pub use self::config::{BoxSpec, Goal, Layout, RewardRule, TaskConfig, MAX_CONFIG_BYTES, ROOM};
pub use self::cost::{CostVariant, FixedBounds, Normaliser, StepEnergy};
pub use crate::sim::geometry::{Pose, Rect};
pub use crate::sim::world::{Obstacle, MAX_BOXES};
