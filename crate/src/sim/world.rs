//! The planar world in rapier2d: room walls, obstacles, the robot and the boxes, stepped with
//! box-floor friction and the robot's drive. Every call into rapier's dynamics lives in this
//! module (and the overlap test in [`crate::sim::geometry`]), so that an upgrade of rapier stays
//! local.
//!
//! One substep:
//! 1. the drive sets the robot's velocity from its command, within its motor limits;
//! 2. rapier steps (contacts: robot-box, box-box, box-wall, robot-wall; gravity is zero);
//! 3. for every box, floor friction is applied implicitly to the velocity rapier produced
//!    ([`crate::sim::friction::project_velocity`]), and the pose rapier integrated is moved by
//!    `(u_new - u_rapier) dt`, so that the box moves with its post-friction velocity, as a
//!    solver with the friction inside it would have moved it. A box whose contact impulse is
//!    within its static-friction limit therefore keeps its pose exactly (no creep, no jitter).

use rapier2d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::math::DVec2;
use crate::sim::friction::{self, Floor};
use crate::sim::geometry::{Footprint, Pose as Place, Rect};
use crate::sim::robot::{self, RobotSpec};

/// Most boxes a world holds.
pub const MAX_BOXES: usize = 8;

/// A static rectangular obstacle (furniture).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre and orientation.
    pub pose: Place,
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

struct BoxBody {
    handle: RigidBodyHandle,
    collider: ColliderHandle,
    mass: f64,
    inertia: f64,
    half_x: f64,
    half_y: f64,
}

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
            .position(Pose::new(Vector::new(o.pose.x as f32, o.pose.y as f32), o.pose.angle as f32))
            .friction(CONTACT_FRICTION)
            .user_data(Role::Obstacle.encode());
        world.colliders.insert(c);
    }
}

impl World {
    /// Builds the world of `scene` with the given starts (one pose per box). The scene must be
    /// valid (the task layer validates it).
    pub fn new(scene: &Scene, robot_start: &Place, box_starts: &[Place]) -> World {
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
        let rb = RigidBodyBuilder::dynamic()
            .translation(Vector::new(robot_start.x as f32, robot_start.y as f32))
            .rotation(robot_start.angle as f32)
            .can_sleep(false)
            .ccd_enabled(true)
            .build();
        let robot = world.bodies.insert(rb);
        let rc = ColliderBuilder::ball(spec.radius as f32)
            .mass(spec.mass as f32)
            .friction(CONTACT_FRICTION)
            .user_data(Role::Robot.encode());
        let robot_collider = world.colliders.insert_with_parent(rc, robot, &mut world.bodies);
        let mut boxes = Vec::with_capacity(scene.boxes.len());
        for (i, (b, p)) in scene.boxes.iter().zip(box_starts).enumerate() {
            let body = RigidBodyBuilder::dynamic()
                .translation(Vector::new(p.x as f32, p.y as f32))
                .rotation(p.angle as f32)
                .can_sleep(false)
                .ccd_enabled(true)
                .build();
            let handle = world.bodies.insert(body);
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
                half_x: 0.5 * b.size_x,
                half_y: 0.5 * b.size_y,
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
        let b = &mut self.world.bodies[self.boxes[i].handle];
        b.set_linvel(vecf(v), true);
        b.set_angvel(w as f32, true);
    }

    /// Applies a constant external force (N) at the centre of box `i` until changed.
    pub fn set_box_force(&mut self, i: usize, f: DVec2) {
        let b = &mut self.world.bodies[self.boxes[i].handle];
        b.reset_forces(true);
        b.add_force(vecf(f), true);
    }

    /// Places the robot (tests): pose and zero velocity.
    pub fn place_robot(&mut self, p: DVec2, heading: f64) {
        let b = &mut self.world.bodies[self.robot];
        b.set_position(Pose::new(vecf(p), heading as f32), true);
        b.set_linvel(Vector::ZERO, true);
        b.set_angvel(0.0, true);
    }

    /// Places box `i` (tests and demos): pose and zero velocity.
    pub fn place_box(&mut self, i: usize, p: DVec2, angle: f64) {
        let b = &mut self.world.bodies[self.boxes[i].handle];
        b.set_position(Pose::new(vecf(p), angle as f32), true);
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
        {
            let rb = &mut self.world.bodies[self.robot];
            let heading = rb.rotation().angle() as f64;
            let d =
                robot::drive(&self.robot_spec, heading, vec2(rb.linvel()), rb.angvel() as f64, command, dt);
            rb.set_linvel(vecf(d.v), true);
            rb.set_angvel(d.w as f32, true);
            out.robot_work += d.work;
        }
        let before: [Rotation; MAX_BOXES] = core::array::from_fn(|i| match self.boxes.get(i) {
            Some(b) => *self.world.bodies[b.handle].rotation(),
            None => Rotation::identity(),
        });
        let before_pos: [DVec2; MAX_BOXES] = core::array::from_fn(|i| match self.boxes.get(i) {
            Some(b) => vec2(self.world.bodies[b.handle].translation()),
            None => DVec2::ZERO,
        });
        self.world.step();
        for (i, bx) in self.boxes.iter().enumerate() {
            let body = &mut self.world.bodies[bx.handle];
            let (v0, w0) = (vec2(body.linvel()), body.angvel() as f64);
            let fp = Footprint {
                centre: vec2(body.translation()),
                angle: body.rotation().angle() as f64,
                half_x: bx.half_x,
                half_y: bx.half_y,
            };
            let p = friction::project_velocity(&self.floor, &fp, bx.mass, bx.inertia, v0, w0, dt);
            out.max_friction_iterations = out.max_friction_iterations.max(p.iterations);
            if p.v != v0 || p.w != w0 {
                let pos = *body.position();
                let shift = vecf((p.v - v0) * dt);
                let turn = Rotation::new(((p.w - w0) * dt) as f32);
                body.set_position(Pose::from_parts(pos.translation + shift, turn * pos.rotation), true);
                body.set_linvel(vecf(p.v), true);
                body.set_angvel(p.w as f32, true);
            }
            // The work of the substep is the friction power along the displacement the box
            // actually made (rapier's contact stabilisation included), so that the work follows the
            // box's path; D is homogeneous of degree 1, so D(displacement) is that work.
            let turned = (*body.rotation() * before[i].inverse()).angle() as f64;
            let moved = vec2(body.translation()) - before_pos[i];
            let work = if moved == DVec2::ZERO && turned == 0.0 {
                0.0
            } else {
                let mid = Footprint {
                    centre: before_pos[i] + moved * 0.5,
                    angle: before[i].angle() as f64 + 0.5 * turned,
                    ..fp
                };
                friction::friction_wrench(
                    &self.floor,
                    &mid,
                    bx.mass * friction::GRAVITY / mid.area(),
                    moved,
                    turned,
                )
                .power
            };
            let st = &mut self.box_steps[i];
            st.exact_work += work;
            st.rotation += turned;
        }
        // Contacts of this substep.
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
    pub fn new(scene: &Scene, robot_start: &Place, box_starts: &[Place]) -> BareWorld {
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
