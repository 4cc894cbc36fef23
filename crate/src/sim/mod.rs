//! The simulation: the floor's friction field and the exact Coulomb friction of a box footprint
//! (`friction`), the geometry it rests on (`geometry`), the robot's differential drive
//! (`robot`) and the rapier world that steps them together (`world`). This layer is the only
//! code that touches rapier; it knows nothing of tasks, rewards or learning.

mod friction;
mod geometry;
mod robot;
mod world;

pub use self::friction::{
    friction_wrench, project_box_velocity, project_velocity, BoxInertia, Floor, Pieces, Projected, Wrench,
    GRAVITY,
};
pub use self::geometry::{
    lever_integral, norm, overlaps, Footprint, FrameMoments, Polygon, Pose, Rect, Shape2,
};
pub use self::robot::{
    drive, wheel_work, wheel_work_with, Action, DriveModel, DriveOutput, RobotSpec, SERVO_MASS_FACTOR,
};
pub use self::world::{
    BareWorld, BoxShape, BoxStep, Obstacle, Scene, StepPhysics, World, DIRECTION_TOLERANCE, HELD_MASS_FACTOR,
    MAX_BOXES, MAX_SOLVES, TURN_LIMIT,
};
