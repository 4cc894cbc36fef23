//! The planar world in rapier2d: room walls, obstacles, the robot and the boxes, stepped with
//! box-floor friction and the robot's drive. Every call into rapier's dynamics lives in this
//! module (and the overlap test in [`crate::sim::geometry`]), so that an upgrade of rapier stays
//! local.
//!
//! Box-floor friction acts inside rapier's solve, so that the contacts feel it: a box the robot
//! cannot move does not move, and a box it can move resists with exactly its kinetic friction. Each
//! box's friction is in one of two states in a substep (an active-set method for Coulomb's law):
//! * **held** (at rest): the box is made [`HELD_MASS_FACTOR`] times heavier in the solve, so that
//!   every contact sees it as immovable, and the impulse it received is read off the tiny velocity
//!   it gained. If that impulse lies within the box's set of static friction impulses, the box stays
//!   exactly where it was; otherwise it breaks away;
//! * **sliding** in a direction: the kinetic friction wrench of that motion
//!   ([`friction::friction_wrench`]) acts as a force in the solve. If the velocity the solve ends
//!   with still moves in that direction (within [`DIRECTION_TOLERANCE`]) the substep stands; if it
//!   turned a little (up to [`TURN_LIMIT`]), the friction of the new direction is applied
//!   implicitly on top of the solve's contact impulses; if it turned more, the substep is solved
//!   with the friction of the new direction; if it reversed, the box stopped and is held.
//!
//! A box whose state does not agree with the outcome switches state and the substep is solved
//! again from the same start (at most [`MAX_SOLVES`] solves; under random actions 1.02 solves per
//! substep in the friction task and 1.07 in the mass task). A box that breaks away when held and
//! stops when sliding is at the edge of static friction: its friction is then applied implicitly
//! on top of the sliding solve's contact impulses. A sliding box that touches nothing is not
//! coupled to anything, so its substep is solved exactly instead: the implicit friction step
//! ([`friction::project_velocity`]) from the velocity it started with, and the
//! constant-deceleration kinematics of that step for its pose (it stops where a sliding box stops,
//! v^2 / (2 mu g), to rounding).
//!
//! One substep: (1) the drive sets the robot's velocity from its command, within its motor limits;
//! (2) rapier solves the contacts (robot-box, box-box, box-wall, robot-wall; gravity is zero) with
//! every box's friction as above, until every box agrees; (3) the energies and contact flags of the
//! accepted solve are recorded.

use rapier2d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::math::DVec2;
use crate::sim::friction::{self, Floor};
use crate::sim::geometry::{Footprint, Pose, Rect};
use crate::sim::robot::{self, DriveModel, RobotSpec, SERVO_MASS_FACTOR};

/// Most boxes a world holds.
pub const MAX_BOXES: usize = 8;

/// A static rectangular obstacle (furniture).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre and orientation.
    pub pose: Pose,
    /// Size along its x axis (m).
    pub size_x: f64,
    /// Size along its y axis (m).
    pub size_y: f64,
}

/// A box's body: mass and footprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxShape {
    /// Mass (kg).
    pub mass: f64,
    /// Footprint along the box's x axis (m).
    pub size_x: f64,
    /// Footprint along the box's y axis (m).
    pub size_y: f64,
}

/// What a world is made of, apart from where things start: the room, the floor, the robot, the
/// boxes' bodies, the obstacles and the physics step. The task layer fills it in from a task.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The walled room.
    pub room: Rect,
    /// The friction field.
    pub floor: Floor,
    /// The robot.
    pub robot: RobotSpec,
    /// The boxes (at most [`MAX_BOXES`]).
    pub boxes: Vec<BoxShape>,
    /// Static obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Physics substep (s).
    pub dt: f64,
}

/// What a collider is, stored in its user data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Wall,
    Obstacle,
    Robot,
    Box(usize),
}

impl Role {
    fn encode(self) -> u128 {
        match self {
            Role::Wall => 1,
            Role::Obstacle => 2,
            Role::Robot => 3,
            Role::Box(i) => 16 + i as u128,
        }
    }
    /// The role of a collider's user data; None for data this world did not write.
    fn decode(x: u128) -> Option<Role> {
        match x {
            1 => Some(Role::Wall),
            2 => Some(Role::Obstacle),
            3 => Some(Role::Robot),
            n if (16..16 + MAX_BOXES as u128).contains(&n) => Some(Role::Box((n - 16) as usize)),
            _ => None,
        }
    }
}

/// A contact closer than this (m) counts as touching.
const TOUCH_DISTANCE: f32 = 0.0;
/// Wall thickness (m): far more than anything moves in a substep.
const WALL_THICKNESS: f32 = 1.0;
/// PGS iterations of rapier's contact solver per physics step.
const SOLVER_ITERATIONS: usize = 4;
/// Coulomb friction of the contacts between bodies (robot-box, box-box, box-wall).
const CONTACT_FRICTION: f32 = 0.5;

/// How a box's floor friction enters rapier's solve in a substep.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Grip {
    /// At rest, held by static friction: heavy in the solve.
    Held,
    /// Sliding in the mass-scaled direction `[v_x sqrt(m), v_y sqrt(m), w sqrt(j)]` (unit): the
    /// kinetic friction of that motion acts as a force in the solve.
    Sliding([f64; 3]),
}

struct BoxBody {
    handle: RigidBodyHandle,
    collider: ColliderHandle,
    mass: f64,
    inertia: f64,
    /// Its constants in the friction step (square roots of mass and inertia, lever integral).
    props: friction::BoxInertia,
    half_x: f64,
    half_y: f64,
    grip: Grip,
    /// Is rapier's body currently the heavy one of [`Grip::Held`]?
    heavy: bool,
    /// A constant external force (tests and demos), N.
    user_force: DVec2,
    /// The friction force and torque acting in the current solve (sliding), N and N m.
    applied: (DVec2, f64),
}

impl BoxBody {
    /// Mass-scaled coordinates of a velocity.
    fn scaled(&self, v: DVec2, w: f64) -> [f64; 3] {
        let (sm, sj) = (self.props.sqrt_mass, self.props.sqrt_inertia);
        [v.x * sm, v.y * sm, w * sj]
    }

    /// The velocity of mass-scaled coordinates.
    fn unscaled(&self, z: [f64; 3]) -> (DVec2, f64) {
        let (sm, sj) = (self.props.sqrt_mass, self.props.sqrt_inertia);
        (DVec2::new(z[0] / sm, z[1] / sm), z[2] / sj)
    }

    /// The grip of a box moving with velocity `(v, w)`: held at rest, else sliding that way.
    fn grip_of(&self, v: DVec2, w: f64) -> Grip {
        let z = self.scaled(v, w);
        let n = norm3(z);
        if n == 0.0 {
            Grip::Held
        } else {
            Grip::Sliding([z[0] / n, z[1] / n, z[2] / n])
        }
    }

    fn kinetic_energy(&self, v: DVec2, w: f64) -> f64 {
        0.5 * self.mass * v.dot(v) + 0.5 * self.inertia * w * w
    }
}

fn norm3(z: [f64; 3]) -> f64 {
    // f64::sqrt: correctly rounded (IEEE 754), so the same bits natively and in wasm (see
    // geometry::norm).
    (z[0] * z[0] + z[1] * z[1] + z[2] * z[2]).sqrt()
}

/// What the drive did at the start of a substep: the robot's heading, its forward and turning
/// speed before, and the drive's output (velocities and wheel forces).
struct RobotDrive {
    fwd: DVec2,
    before: (f64, f64),
    output: robot::DriveOutput,
}

/// A body's pose and velocity at the start of a substep, to solve it again from there.
#[derive(Clone, Copy)]
struct Saved {
    pose: rapier2d::math::Pose,
    linvel: Vector,
    angvel: f32,
}

/// How the solve of a substep went for a box.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Outcome {
    /// Held at rest.
    Held,
    /// Sliding and touching nothing: solved exactly after the solve.
    Free,
    /// Sliding in contact: the solve stands.
    Contact,
    /// Sliding in contact at the edge of static friction: its friction applied implicitly on top
    /// of the solve's contact impulses.
    Split,
}

/// Held boxes are this many times heavier in rapier's solve: contacts see them as immovable to
/// 1e-6 of the robot's mass, and the impulse they received is their mass times the velocity they
/// gained (exact to f32 rounding; a held box is put back where it was).
pub const HELD_MASS_FACTOR: f64 = 1e6;
/// A sliding box whose velocity ends within this angle (rad, in mass-scaled coordinates) of the
/// direction whose friction acted keeps the solve; beyond it, that substep is solved again with
/// the friction of the new direction.
pub const DIRECTION_TOLERANCE: f64 = 0.02;
/// A sliding box in contact whose velocity turned by more than [`DIRECTION_TOLERANCE`] but less
/// than this (rad) keeps the solve, its friction corrected implicitly on top of the solve's
/// contacts; beyond it, the substep is solved again with the friction of the new direction.
pub const TURN_LIMIT: f64 = 0.3;
/// Most solves of one substep.
pub const MAX_SOLVES: u32 = 6;
/// A sliding box in contact whose velocity ends below this fraction of its substep's friction
/// velocity change has come to rest against what it touches.
const PINNED: f64 = 1e-3;

/// Per-box results of one action step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoxStep {
    /// Exact friction work dissipated (J).
    pub exact_work: f64,
    /// Net rotation over the step (rad), unwrapped.
    pub rotation: f64,
    /// Did the robot touch this box in any substep?
    pub pushed: bool,
    /// Did this box touch a wall or obstacle?
    pub hit_wall: bool,
    /// Did this box touch another box?
    pub hit_box: bool,
}

/// Results of one action step (several substeps).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepPhysics {
    /// Work of the robot's wheels (J).
    pub robot_work: f64,
    /// Did the robot touch a wall or obstacle?
    pub robot_hit: bool,
    /// Largest number of friction solver iterations in a substep (diagnostic).
    pub max_friction_iterations: u32,
    /// rapier solves over the step's substeps (diagnostic: one per substep unless a box changed
    /// between held and sliding).
    pub solves: u32,
}

/// The simulated world of one task.
pub struct World {
    world: PhysicsWorld,
    floor: Floor,
    robot_spec: RobotSpec,
    robot: RigidBodyHandle,
    robot_collider: ColliderHandle,
    boxes: Vec<BoxBody>,
    box_steps: Vec<BoxStep>,
    dt: f64,
}

/// rapier's f32 vector in the physics maths' f64 (exact).
fn vec2(v: Vector) -> DVec2 {
    v.as_dvec2()
}
/// The other way, rounded to f32.
fn vecf(v: DVec2) -> Vector {
    v.as_vec2()
}

fn add_walls(world: &mut PhysicsWorld, scene: &Scene) {
    let r = &scene.room;
    let (w, h) = ((r.x_max - r.x_min) as f32, (r.y_max - r.y_min) as f32);
    let (cx, cy) = (0.5 * (r.x_min + r.x_max) as f32, 0.5 * (r.y_min + r.y_max) as f32);
    let t = WALL_THICKNESS;
    let walls = [
        (cx, r.y_min as f32 - 0.5 * t, 0.5 * w + t, 0.5 * t),
        (cx, r.y_max as f32 + 0.5 * t, 0.5 * w + t, 0.5 * t),
        (r.x_min as f32 - 0.5 * t, cy, 0.5 * t, 0.5 * h + t),
        (r.x_max as f32 + 0.5 * t, cy, 0.5 * t, 0.5 * h + t),
    ];
    for (x, y, hx, hy) in walls {
        let c = ColliderBuilder::cuboid(hx, hy)
            .translation(Vector::new(x, y))
            .friction(CONTACT_FRICTION)
            .user_data(Role::Wall.encode());
        world.colliders.insert(c);
    }
    for o in &scene.obstacles {
        let c = ColliderBuilder::cuboid(0.5 * o.size_x as f32, 0.5 * o.size_y as f32)
            .position(rapier2d::math::Pose::new(
                Vector::new(o.pose.x as f32, o.pose.y as f32),
                o.pose.angle as f32,
            ))
            .friction(CONTACT_FRICTION)
            .user_data(Role::Obstacle.encode());
        world.colliders.insert(c);
    }
}

/// A dynamic body at `p` that never sleeps and has continuous collision detection on (the robot
/// and every box).
fn moving_body(p: &Pose) -> RigidBody {
    RigidBodyBuilder::dynamic()
        .translation(Vector::new(p.x as f32, p.y as f32))
        .rotation(p.angle as f32)
        .can_sleep(false)
        .ccd_enabled(true)
        .build()
}

impl World {
    /// Builds the world of `scene` with the given starts (one pose per box). The scene must be
    /// valid (the task layer validates it).
    pub fn new(scene: &Scene, robot_start: &Pose, box_starts: &[Pose]) -> World {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = scene.dt as f32;
        // One solver substep per physics step, so that rapier integrates a box's pose with the
        // velocity it ends the step with (plus contact stabilisation): the friction correction of
        // `substep` relies on it. Four PGS iterations inside keep the contacts as accurate.
        world.integration_parameters.num_solver_iterations = 1;
        world.integration_parameters.num_internal_pgs_iterations = SOLVER_ITERATIONS;
        add_walls(&mut world, scene);
        let spec = scene.robot;
        let robot = world.bodies.insert(moving_body(robot_start));
        let rc = ColliderBuilder::ball(spec.radius as f32)
            .mass(spec.mass as f32)
            .friction(CONTACT_FRICTION)
            .user_data(Role::Robot.encode());
        let robot_collider = world.colliders.insert_with_parent(rc, robot, &mut world.bodies);
        if spec.drive == DriveModel::Servo {
            let k = SERVO_MASS_FACTOR - 1.0;
            let extra =
                MassProperties::new(Vector::ZERO, (spec.mass * k) as f32, (spec.inertia() * k) as f32);
            world.bodies[robot].set_additional_mass_properties(extra, true);
        }
        let mut boxes = Vec::with_capacity(scene.boxes.len());
        for (i, (b, p)) in scene.boxes.iter().zip(box_starts).enumerate() {
            let handle = world.bodies.insert(moving_body(p));
            let c = ColliderBuilder::cuboid(0.5 * b.size_x as f32, 0.5 * b.size_y as f32)
                .mass(b.mass as f32)
                .friction(CONTACT_FRICTION)
                .user_data(Role::Box(i).encode());
            let collider = world.colliders.insert_with_parent(c, handle, &mut world.bodies);
            let inertia = world.bodies[handle].mass_properties().local_mprops.principal_inertia() as f64;
            boxes.push(BoxBody {
                handle,
                collider,
                mass: b.mass,
                inertia,
                props: friction::BoxInertia::new(b.mass, inertia, 0.5 * b.size_x, 0.5 * b.size_y),
                half_x: 0.5 * b.size_x,
                half_y: 0.5 * b.size_y,
                grip: Grip::Held,
                heavy: false,
                user_force: DVec2::ZERO,
                applied: (DVec2::ZERO, 0.0),
            });
        }
        let n = boxes.len();
        World {
            world,
            floor: scene.floor,
            robot_spec: spec,
            robot,
            robot_collider,
            boxes,
            box_steps: vec![BoxStep::default(); n],
            dt: scene.dt,
        }
    }

    /// Physics substep (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of boxes.
    pub fn box_count(&self) -> usize {
        self.boxes.len()
    }

    /// Robot pose `(centre, heading)`.
    pub fn robot_pose(&self) -> (DVec2, f64) {
        let b = &self.world.bodies[self.robot];
        (vec2(b.translation()), b.rotation().angle() as f64)
    }

    /// Robot velocity `(centre velocity, turn rate)`.
    pub fn robot_velocity(&self) -> (DVec2, f64) {
        let b = &self.world.bodies[self.robot];
        (vec2(b.linvel()), b.angvel() as f64)
    }

    /// Pose of box `i` `(centre, angle)`.
    pub fn box_pose(&self, i: usize) -> (DVec2, f64) {
        let b = &self.world.bodies[self.boxes[i].handle];
        (vec2(b.translation()), b.rotation().angle() as f64)
    }

    /// The poses as f32 `[x, y, cos, sin]`, robot first then the boxes in `order`, into `out`.
    pub fn write_poses(&self, order: &[usize], out: &mut [f32]) {
        let mut put = |k: usize, b: &RigidBody| {
            let t = b.translation();
            let r = b.rotation();
            out[4 * k..4 * k + 4].copy_from_slice(&[t.x, t.y, r.cos(), r.sin()]);
        };
        put(0, &self.world.bodies[self.robot]);
        for (k, &i) in order.iter().enumerate() {
            put(k + 1, &self.world.bodies[self.boxes[i].handle]);
        }
    }

    /// Velocity of box `i` `(centre velocity, angular velocity)`.
    pub fn box_velocity(&self, i: usize) -> (DVec2, f64) {
        let b = &self.world.bodies[self.boxes[i].handle];
        (vec2(b.linvel()), b.angvel() as f64)
    }

    /// Footprint of box `i` now.
    pub fn footprint(&self, i: usize) -> Footprint {
        let (centre, angle) = self.box_pose(i);
        Footprint { centre, angle, half_x: self.boxes[i].half_x, half_y: self.boxes[i].half_y }
    }

    /// Mass and moment of inertia of box `i` as rapier holds them.
    pub fn box_mass_properties(&self, i: usize) -> (f64, f64) {
        let b = &self.world.bodies[self.boxes[i].handle];
        (b.mass() as f64, self.boxes[i].inertia)
    }

    /// Sets the velocity of box `i` (tests and demos).
    pub fn set_box_velocity(&mut self, i: usize, v: DVec2, w: f64) {
        let bx = &mut self.boxes[i];
        bx.grip = bx.grip_of(v, w);
        let b = &mut self.world.bodies[bx.handle];
        b.set_linvel(vecf(v), true);
        b.set_angvel(w as f32, true);
    }

    /// Applies a constant external force (N) at the centre of box `i` until changed.
    pub fn set_box_force(&mut self, i: usize, f: DVec2) {
        self.boxes[i].user_force = f;
    }

    /// Places box `i` (tests and demos): pose and zero velocity.
    pub fn place_box(&mut self, i: usize, p: DVec2, angle: f64) {
        self.boxes[i].grip = Grip::Held;
        let b = &mut self.world.bodies[self.boxes[i].handle];
        b.set_position(rapier2d::math::Pose::new(vecf(p), angle as f32), true);
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(0.0, true);
    }

    /// Per-box results of the last [`World::step`].
    pub fn box_steps(&self) -> &[BoxStep] {
        &self.box_steps
    }

    /// Advances `substeps` substeps with the robot commanded to `(forward speed, turn rate)`.
    pub fn step(&mut self, command: (f64, f64), substeps: u32) -> StepPhysics {
        for s in self.box_steps.iter_mut() {
            *s = BoxStep::default();
        }
        let mut out = StepPhysics::default();
        for _ in 0..substeps {
            self.substep(command, &mut out);
        }
        out
    }

    fn substep(&mut self, command: (f64, f64), out: &mut StepPhysics) {
        let dt = self.dt;
        let drive = self.drive_robot(command);
        let (saved, outcomes) = self.solve_until_agreed(out);
        self.settle_boxes(&saved, &outcomes, out);
        out.robot_work += self.robot_work(&drive, dt);
        self.record_contacts(out);
    }

    /// Phase 1: the drive sets the robot's velocity within its wheel limits.
    fn drive_robot(&mut self, command: (f64, f64)) -> RobotDrive {
        let rb = &mut self.world.bodies[self.robot];
        let heading = rb.rotation().angle() as f64;
        let fwd = DVec2::new(libm::cos(heading), libm::sin(heading));
        let (v, w) = (vec2(rb.linvel()), rb.angvel() as f64);
        let d = robot::drive(&self.robot_spec, heading, v, w, command, self.dt);
        rb.set_linvel(vecf(d.v), true);
        rb.set_angvel(d.w as f32, true);
        RobotDrive { fwd, before: (v.dot(fwd), w), output: d }
    }

    /// Phase 2: solve until every box's friction state agrees with its outcome (the active set).
    /// Returns each box's state before the substep and its outcome.
    fn solve_until_agreed(
        &mut self,
        out: &mut StepPhysics,
    ) -> ([Option<Saved>; MAX_BOXES], [Outcome; MAX_BOXES]) {
        let dt = self.dt;
        let save = |b: &RigidBody| Saved { pose: *b.position(), linvel: b.linvel(), angvel: b.angvel() };
        let robot_saved = save(&self.world.bodies[self.robot]);
        let saved: [Option<Saved>; MAX_BOXES] =
            core::array::from_fn(|i| self.boxes.get(i).map(|b| save(&self.world.bodies[b.handle])));
        let mut outcomes = [Outcome::Held; MAX_BOXES];
        let mut tried_held = [false; MAX_BOXES];
        let warmstart = self.world.integration_parameters.warmstart_coefficient;
        for solve in 0..MAX_SOLVES {
            if solve > 0 {
                restore(&mut self.world.bodies[self.robot], &robot_saved);
                for (b, s) in self.boxes.iter().zip(&saved) {
                    restore(&mut self.world.bodies[b.handle], s.as_ref().expect("one per box"));
                }
                // A solve again starts cold: the contact impulses rapier kept for warm-starting
                // belong to the solve that failed (made for a held box, a million times heavier).
                self.world.integration_parameters.warmstart_coefficient = 0.0;
            }
            for i in 0..self.boxes.len() {
                self.apply_grip(i);
            }
            self.world.step();
            out.solves += 1;
            let last = solve + 1 == MAX_SOLVES;
            let mut agreed = true;
            for i in 0..self.boxes.len() {
                let (outcome, want, p) = self.check(i, dt);
                out.max_friction_iterations = out.max_friction_iterations.max(p);
                let grip = self.boxes[i].grip;
                tried_held[i] |= grip == Grip::Held;
                outcomes[i] = outcome;
                if want == grip {
                    continue;
                }
                match grip {
                    // Held, it broke away; sliding, it stops: the box is at the edge of static
                    // friction (the contact that moves it is about as strong as its friction).
                    // Its friction then acts on this solve's contact impulses, implicitly.
                    Grip::Sliding(_) if tried_held[i] || last => outcomes[i] = Outcome::Split,
                    // No solve left: it stays held for this substep and breaks away in the next.
                    Grip::Held if last => {}
                    _ => {
                        self.boxes[i].grip = want;
                        agreed = false;
                    }
                }
            }
            if agreed {
                break;
            }
        }
        self.world.integration_parameters.warmstart_coefficient = warmstart;
        (saved, outcomes)
    }

    /// Phase 3: settle each box's outcome; record its friction work and rotation.
    fn settle_boxes(
        &mut self,
        saved: &[Option<Saved>; MAX_BOXES],
        outcomes: &[Outcome; MAX_BOXES],
        out: &mut StepPhysics,
    ) {
        for (i, s) in saved.iter().enumerate().take(self.boxes.len()) {
            let s = s.as_ref().expect("one per box");
            let (work, p) = self.settle(i, outcomes[i], s, self.dt);
            out.max_friction_iterations = out.max_friction_iterations.max(p);
            let turned =
                (*self.world.bodies[self.boxes[i].handle].rotation() * s.pose.rotation.inverse()).angle();
            let st = &mut self.box_steps[i];
            st.exact_work += work;
            st.rotation += turned as f64;
        }
    }

    /// Phase 4: the wheels' work over the substep, after the contacts.
    fn robot_work(&self, drive: &RobotDrive, dt: f64) -> f64 {
        let (fwd, d) = (drive.fwd, &drive.output);
        let rb = &self.world.bodies[self.robot];
        let after = (vec2(rb.linvel()).dot(fwd), rb.angvel() as f64);
        let spec = &self.robot_spec;
        let forces = match spec.drive {
            DriveModel::Fetch => (d.force_left, d.force_right),
            DriveModel::Servo => {
                // The servo holds the speed: its wheels also deliver the impulse the contacts
                // took from the (heavy) body, along its heading and as a torque.
                let k = SERVO_MASS_FACTOR;
                let push = -(vec2(rb.linvel()) - d.v).dot(fwd) * spec.mass * k / dt;
                let twist = -(rb.angvel() as f64 - d.w) * spec.inertia() * k / dt;
                (
                    d.force_left + 0.5 * push - twist / spec.track,
                    d.force_right + 0.5 * push + twist / spec.track,
                )
            }
        };
        robot::wheel_work_with(spec, forces, drive.before, after, dt)
    }

    /// Sets box `i` up for a solve in its grip: heavy and at rest when held; its real mass and the
    /// kinetic friction of its direction as a force when sliding.
    fn apply_grip(&mut self, i: usize) {
        let bx = &mut self.boxes[i];
        let b = &mut self.world.bodies[bx.handle];
        let heavy = bx.grip == Grip::Held;
        if heavy != bx.heavy {
            let k = if heavy { HELD_MASS_FACTOR - 1.0 } else { 0.0 };
            let extra = MassProperties::new(Vector::ZERO, (bx.mass * k) as f32, (bx.inertia * k) as f32);
            b.set_additional_mass_properties(extra, true);
            bx.heavy = heavy;
        }
        b.reset_forces(true);
        b.reset_torques(true);
        if bx.user_force != DVec2::ZERO {
            b.add_force(vecf(bx.user_force), true);
        }
        match bx.grip {
            Grip::Held => {
                b.set_linvel(Vector::ZERO, true);
                b.set_angvel(0.0, true);
                bx.applied = (DVec2::ZERO, 0.0);
            }
            Grip::Sliding(z) => {
                let fp = footprint_of(b, bx);
                let (v, w) = bx.unscaled(z);
                let wr = friction::friction_wrench(
                    &self.floor,
                    &fp,
                    bx.mass * friction::GRAVITY / fp.area(),
                    v,
                    w,
                );
                b.add_force(vecf(wr.force), true);
                b.add_torque(wr.torque as f32, true);
                bx.applied = (wr.force, wr.torque);
            }
        }
    }

    /// Does the solve agree with box `i`'s grip? Returns the outcome, the grip the box should
    /// have, and the friction solver's effort.
    fn check(&self, i: usize, dt: f64) -> (Outcome, Grip, u32) {
        let bx = &self.boxes[i];
        let b = &self.world.bodies[bx.handle];
        let (v, w) = (vec2(b.linvel()), b.angvel() as f64);
        match bx.grip {
            Grip::Held => {
                if v == DVec2::ZERO && w == 0.0 {
                    return (Outcome::Held, Grip::Held, 0);
                }
                // The impulse the heavy box received, as the velocity it gives the real box.
                let k = HELD_MASS_FACTOR;
                let fp = footprint_of(b, bx);
                let p = friction::project_box_velocity(&self.floor, &fp, &bx.props, v * k, w * k, dt);
                let grip = if p.v == DVec2::ZERO && p.w == 0.0 { Grip::Held } else { bx.grip_of(p.v, p.w) };
                (Outcome::Held, grip, p.iterations)
            }
            Grip::Sliding(d) => {
                if !self.in_contact(bx.collider) {
                    return (Outcome::Free, bx.grip, 0);
                }
                let z = bx.scaled(v, w);
                let n = norm3(z);
                // The size of the friction's velocity change over the substep, mass-scaled.
                let (f, t) = bx.applied;
                let kick = norm3(bx.scaled(f * (dt / bx.mass), t * dt / bx.inertia));
                if n <= PINNED * kick {
                    return (Outcome::Contact, bx.grip, 0);
                }
                let cos = (z[0] * d[0] + z[1] * d[1] + z[2] * d[2]) / n;
                if cos <= 0.0 {
                    (Outcome::Contact, Grip::Held, 0)
                } else if cos >= libm::cos(DIRECTION_TOLERANCE) {
                    (Outcome::Contact, bx.grip, 0)
                } else if cos >= libm::cos(TURN_LIMIT) {
                    // It turned a little: the friction of the new direction, applied implicitly on
                    // top of this solve's contact impulses.
                    (Outcome::Split, bx.grip, 0)
                } else {
                    (Outcome::Contact, Grip::Sliding([z[0] / n, z[1] / n, z[2] / n]), 0)
                }
            }
        }
    }

    /// Settles box `i` after the accepted solve; returns the friction work of its substep (J) and
    /// the friction solver's effort.
    fn settle(&mut self, i: usize, outcome: Outcome, s: &Saved, dt: f64) -> (f64, u32) {
        let floor = self.floor;
        let bx = &mut self.boxes[i];
        let b = &mut self.world.bodies[bx.handle];
        match outcome {
            Outcome::Held => {
                // Static friction held it: exactly where it was, at rest.
                b.set_position(s.pose, true);
                b.set_linvel(Vector::ZERO, true);
                b.set_angvel(0.0, true);
                (0.0, 0)
            }
            Outcome::Free => settle_free(&floor, bx, b, s, dt),
            Outcome::Split => settle_split(&floor, bx, b, s, dt),
            Outcome::Contact => settle_contact(&floor, bx, b, s, dt),
        }
    }

    /// Did the collider exchange an impulse with anything in the last solve?
    fn in_contact(&self, collider: ColliderHandle) -> bool {
        self.world.narrow_phase.contact_pairs_with(collider).any(|p| p.total_impulse_magnitude() > 0.0)
    }

    /// The contact flags of the accepted solve.
    fn record_contacts(&mut self, out: &mut StepPhysics) {
        let np = &self.world.narrow_phase;
        for pair in np.contact_pairs_with(self.robot_collider) {
            if !touching(pair) {
                continue;
            }
            match Role::decode(self.other_role(pair, self.robot_collider)) {
                Some(Role::Wall | Role::Obstacle) => out.robot_hit = true,
                Some(Role::Box(i)) => self.box_steps[i].pushed = true,
                Some(Role::Robot) | None => {}
            }
        }
        for (i, bx) in self.boxes.iter().enumerate() {
            for pair in np.contact_pairs_with(bx.collider) {
                if !touching(pair) {
                    continue;
                }
                match Role::decode(self.other_role(pair, bx.collider)) {
                    Some(Role::Wall | Role::Obstacle) => self.box_steps[i].hit_wall = true,
                    Some(Role::Box(_)) => self.box_steps[i].hit_box = true,
                    Some(Role::Robot) | None => {}
                }
            }
        }
    }

    fn other_role(&self, pair: &ContactPair, me: ColliderHandle) -> u128 {
        let other = if pair.collider1 == me { pair.collider2 } else { pair.collider1 };
        self.world.colliders.get(other).map_or(0, |c| c.user_data)
    }
}

/// Settles a box that touched nothing in the solve.
fn settle_free(floor: &Floor, bx: &mut BoxBody, b: &mut RigidBody, s: &Saved, dt: f64) -> (f64, u32) {
    // Nothing touches it: the implicit friction step from its start velocity (and any
    // external force), and the kinematics of a constant friction force over the part
    // of the substep in which it slid.
    let (v0, w0) = (vec2(s.linvel), s.angvel as f64);
    let (vc, wc) = (v0 + bx.user_force * (dt / bx.mass), w0);
    let fp = footprint_at(&s.pose, bx);
    let p = friction::project_box_velocity(floor, &fp, &bx.props, vc, wc, dt);
    let (dv, dw) = (p.v - vc, p.w - wc);
    let slid = if p.v == DVec2::ZERO && p.w == 0.0 {
        // Stopped within the substep: after the fraction of it that the full kinetic
        // friction of its motion takes to remove its velocity.
        let pressure = bx.mass * friction::GRAVITY / fp.area();
        let wr = friction::friction_wrench(floor, &fp, pressure, vc, wc);
        let full = norm3(bx.scaled(wr.force * (dt / bx.mass), wr.torque * dt / bx.inertia));
        let used = norm3(bx.scaled(dv, dw));
        if full > 0.0 {
            (used / full).min(1.0) * dt
        } else {
            0.0
        }
    } else {
        dt
    };
    let shift = p.v * dt - dv * (0.5 * slid);
    let turn = p.w * dt - dw * 0.5 * slid;
    let pose = rapier2d::math::Pose::from_parts(
        s.pose.translation + vecf(shift),
        Rotation::new(turn as f32) * s.pose.rotation,
    );
    b.set_position(pose, true);
    b.set_linvel(vecf(p.v), true);
    b.set_angvel(p.w as f32, true);
    bx.grip = bx.grip_of(p.v, p.w);
    ((bx.kinetic_energy(vc, wc) - bx.kinetic_energy(p.v, p.w)).max(0.0), p.iterations)
}

/// Settles a box at the edge of static friction: friction acts on the solve's contact impulses.
fn settle_split(floor: &Floor, bx: &mut BoxBody, b: &mut RigidBody, s: &Saved, dt: f64) -> (f64, u32) {
    // The velocity the contacts gave it (the solve's, less the friction that acted in
    // it), then the implicit friction step on that.
    let (v, w) = (vec2(b.linvel()), b.angvel() as f64);
    let (f, t) = bx.applied;
    let (vc, wc) = (v - f * (dt / bx.mass), w - t * dt / bx.inertia);
    let fp = footprint_of(b, bx);
    let p = friction::project_box_velocity(floor, &fp, &bx.props, vc, wc, dt);
    if p.v == DVec2::ZERO && p.w == 0.0 && s.linvel == Vector::ZERO && s.angvel == 0.0 {
        // Held after all: where it was, at rest.
        b.set_position(s.pose, true);
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(0.0, true);
        bx.grip = Grip::Held;
        return (0.0, p.iterations);
    }
    let pose = rapier2d::math::Pose::from_parts(
        b.translation() + vecf((p.v - v) * dt),
        Rotation::new(((p.w - w) * dt) as f32) * *b.rotation(),
    );
    b.set_position(pose, true);
    b.set_linvel(vecf(p.v), true);
    b.set_angvel(p.w as f32, true);
    bx.grip = bx.grip_of(p.v, p.w);
    bx.applied = (DVec2::ZERO, 0.0);
    undo_overshoot(bx, b, s, dt);
    (path_work(floor, bx, b, s), p.iterations)
}

/// Settles a box that slid in contact with something.
fn settle_contact(floor: &Floor, bx: &mut BoxBody, b: &mut RigidBody, s: &Saved, dt: f64) -> (f64, u32) {
    let (v, w) = (vec2(b.linvel()), b.angvel() as f64);
    let z = bx.scaled(v, w);
    let (f, t) = bx.applied;
    let kick = norm3(bx.scaled(f * (dt / bx.mass), t * dt / bx.inertia));
    if norm3(z) <= PINNED * kick {
        // At rest against what it touches, its friction pointing the way it was going.
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(0.0, true);
    } else {
        // The next substep's friction direction: this one's end velocity, extrapolated
        // by its change over the substep.
        let (v0, w0) = (vec2(s.linvel), s.angvel as f64);
        let next = bx.grip_of(v * 2.0 - v0, 2.0 * w - w0);
        bx.grip = match next {
            Grip::Sliding(nd) if nd[0] * z[0] + nd[1] * z[1] + nd[2] * z[2] > 0.0 => next,
            _ => bx.grip_of(v, w),
        };
    }
    undo_overshoot(bx, b, s, dt);
    (path_work(floor, bx, b, s), 0)
}

/// Kinetic friction can stop a box but not carry it backwards. rapier integrates a pose under the
/// friction force before it resolves the contacts that close during the substep, so a box that
/// started the substep at rest or nearly (slower than its friction's velocity change over the
/// substep) can come out displaced against the way it was going by as much as its friction alone
/// would have moved it after stopping. That backward part (at most the friction's displacement
/// beyond the stop, mu g dt^2 for a box at rest) is removed; any further backward motion came from
/// a contact and stays. In mass-scaled coordinates; the way it was going is its start velocity, or
/// the direction of its friction for a box that started at rest.
fn undo_overshoot(bx: &BoxBody, b: &mut RigidBody, s: &Saved, dt: f64) {
    let Grip::Sliding(d) = bx.grip else { return };
    let z0 = bx.scaled(vec2(s.linvel), s.angvel as f64);
    let n0 = norm3(z0);
    let (f, t) = bx.applied;
    let kick = norm3(bx.scaled(f * (dt / bx.mass), t * dt / bx.inertia));
    let bound = (kick - n0).max(0.0) * dt;
    if bound == 0.0 {
        return;
    }
    let dir = if n0 > 0.0 { [z0[0] / n0, z0[1] / n0, z0[2] / n0] } else { d };
    let moved = vec2(b.translation()) - vec2(s.pose.translation);
    let turned = (*b.rotation() * s.pose.rotation.inverse()).angle() as f64;
    let dz = bx.scaled(moved, turned);
    let along = dz[0] * dir[0] + dz[1] * dir[1] + dz[2] * dir[2];
    if along >= 0.0 {
        return;
    }
    let undo = (-along).min(bound);
    let (dx, dth) = bx.unscaled([dir[0] * undo, dir[1] * undo, dir[2] * undo]);
    let pose = rapier2d::math::Pose::from_parts(
        b.translation() + vecf(dx),
        Rotation::new(dth as f32) * *b.rotation(),
    );
    b.set_position(pose, true);
}

/// The friction work of a box's substep in contact: the friction power along the displacement it
/// made (rapier's contact stabilisation included). D is homogeneous of degree 1, so D of the
/// displacement is the work; at the mid-pose of the substep.
fn path_work(floor: &Floor, bx: &BoxBody, b: &RigidBody, s: &Saved) -> f64 {
    let moved = vec2(b.translation()) - vec2(s.pose.translation);
    let turned = (*b.rotation() * s.pose.rotation.inverse()).angle() as f64;
    if moved == DVec2::ZERO && turned == 0.0 {
        return 0.0;
    }
    let start = footprint_at(&s.pose, bx);
    let mid = Footprint { centre: start.centre + moved * 0.5, angle: start.angle + 0.5 * turned, ..start };
    let pressure = bx.mass * friction::GRAVITY / mid.area();
    friction::friction_wrench(floor, &mid, pressure, moved, turned).power
}

/// Puts a body back at the start of the substep.
fn restore(b: &mut RigidBody, s: &Saved) {
    b.set_position(s.pose, true);
    b.set_linvel(s.linvel, true);
    b.set_angvel(s.angvel, true);
}

/// The footprint of a box body where it is now.
fn footprint_of(b: &RigidBody, bx: &BoxBody) -> Footprint {
    Footprint {
        centre: vec2(b.translation()),
        angle: b.rotation().angle() as f64,
        half_x: bx.half_x,
        half_y: bx.half_y,
    }
}

/// The footprint of a box at a saved pose.
fn footprint_at(pose: &rapier2d::math::Pose, bx: &BoxBody) -> Footprint {
    Footprint {
        centre: vec2(pose.translation),
        angle: pose.rotation.angle() as f64,
        half_x: bx.half_x,
        half_y: bx.half_y,
    }
}

/// Did the pair exchange a force in the last solve, or does it overlap? (The contact distance
/// alone is measured before the solve moves the bodies, so a push at speed can read as a gap.)
fn touching(pair: &ContactPair) -> bool {
    pair.total_impulse_magnitude() > 0.0
        || pair.find_deepest_contact().is_some_and(|(_, c)| c.dist <= TOUCH_DISTANCE)
}

/// The same bodies in a bare rapier world, with no friction, drive or cost code: the baseline
/// of the benchmark. The robot's velocity is set directly each substep.
pub struct BareWorld {
    world: PhysicsWorld,
    robot: RigidBodyHandle,
}

impl BareWorld {
    /// Builds the bare world of `scene` with the given starts.
    pub fn new(scene: &Scene, robot_start: &Pose, box_starts: &[Pose]) -> BareWorld {
        let w = World::new(scene, robot_start, box_starts);
        BareWorld { world: w.world, robot: w.robot }
    }

    /// One rapier step with the robot moving at `(forward speed, turn rate)`.
    pub fn substep(&mut self, command: (f64, f64)) {
        let rb = &mut self.world.bodies[self.robot];
        let h = rb.rotation().angle();
        rb.set_linvel(Vector::new(h.cos(), h.sin()) * command.0 as f32, true);
        rb.set_angvel(command.1 as f32, true);
        self.world.step();
    }

    /// The robot's x (m): reading it keeps the benchmark's work observable.
    pub fn robot_x(&self) -> f32 {
        self.world.bodies[self.robot].translation().x
    }
}
