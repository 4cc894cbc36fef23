//! The simulation: the floor's friction field and the exact Coulomb friction of a box footprint
//! ([`friction`]), the geometry it rests on ([`geometry`]), the robot's differential drive
//! ([`robot`]) and the rapier world that steps them together ([`world`]). This layer is the only
//! code that touches rapier; it knows nothing of tasks, rewards or learning.

pub mod friction;
pub mod geometry;
pub mod robot;
pub mod world;

pub use self::friction::{Floor, GRAVITY};
pub use self::geometry::{Footprint, Pose, Rect};
pub use self::robot::{Action, DriveModel, RobotSpec};
pub use self::world::{BoxShape, Obstacle, Scene, World, MAX_BOXES};
