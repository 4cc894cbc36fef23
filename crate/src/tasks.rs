//! The two tasks of the paper as data: room, floor, boxes, starts, goal and reward rule. What
//! differs between variable-friction and variable-mass pushing is only this config; the env is
//! shared.

use serde::{Deserialize, Serialize};

use crate::cost::FixedBounds;
use crate::error::Error;
use crate::floor::{Floor, V2};
use crate::robot::RobotSpec;

/// A pose on the floor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (rad).
    #[serde(default)]
    pub angle: f64,
}

impl Pose {
    /// The position.
    pub fn pos(&self) -> V2 {
        V2::new(self.x, self.y)
    }
}

/// An axis-aligned rectangle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    /// Lower x (m).
    pub x_min: f64,
    /// Upper x (m).
    pub x_max: f64,
    /// Lower y (m).
    pub y_min: f64,
    /// Upper y (m).
    pub y_max: f64,
}

impl Rect {
    /// Is the point strictly inside?
    pub fn contains(&self, p: V2) -> bool {
        p.x > self.x_min && p.x < self.x_max && p.y > self.y_min && p.y < self.y_max
    }
}

/// A box to push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Footprint along the box's x axis (m).
    pub size_x: f64,
    /// Footprint along the box's y axis (m).
    pub size_y: f64,
    /// Start pose.
    pub start: Pose,
}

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

/// When an episode succeeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Goal {
    /// The centre of box 0 is inside the region.
    Region {
        /// The region.
        region: Rect,
    },
    /// Exactly one box centre is outside the circle about the robot's start.
    LeaveCircle {
        /// Radius (m).
        radius: f64,
    },
}

/// The reward rule: the paper's two equations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum RewardRule {
    /// Variable friction: R on success; r_n on a collision step; `push c(t)` on a step that
    /// pushes a box; r_e otherwise.
    StepCost {
        /// R (default: 10).
        success: f64,
        /// r_p, the weight of c(t) on a pushing step (default: -0.5).
        push: f64,
        /// r_e, any other step (default: -1).
        idle: f64,
    },
    /// Variable mass: `R (1 - c(tau))` on success; r_n on a collision step; 0 otherwise.
    EpisodeCost {
        /// R (default: 100).
        success: f64,
    },
}

/// How the starts are laid out at reset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Layout {
    /// The starts as given.
    Fixed,
    /// Configurations: the whole scene turned about the robot's start to each heading, each with
    /// boxes 0 and 1 swapped or not (`2 x headings.len()` configurations); a reset without a
    /// configuration draws one uniformly.
    Turned {
        /// Robot headings (rad).
        headings: Vec<f64>,
    },
    /// A seeded random heading in [-pi, pi) and a random swap at every reset.
    RandomTurn,
}

/// Everything that defines a task. Every field is validated by [`TaskConfig::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// Task name (free text, shown in the UI and policy files).
    pub name: String,
    /// The walled room.
    pub room: Rect,
    /// The friction field.
    pub floor: Floor,
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// Robot start.
    pub robot_start: Pose,
    /// The boxes.
    pub boxes: Vec<BoxSpec>,
    /// Static obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Start layout.
    pub layout: Layout,
    /// Success rule.
    pub goal: Goal,
    /// Reward rule.
    pub reward: RewardRule,
    /// Reward of a step in which the robot touches a wall or obstacle (default: -10).
    pub collision_reward: f64,
    /// The episode terminates after more than this many collision steps (default: 100).
    pub max_collisions: u32,
    /// Also count a box touching a wall, obstacle or other box as a collision step (default:
    /// true, as openvrooms did; otherwise a robot could pin a box against a wall, "pushing" at
    /// zero energy and so at zero cost, for ever).
    pub box_contacts_collide: bool,
    /// Actions per episode before truncation (default: 400).
    pub max_steps: u32,
    /// Duration of one action (s) (default: 0.1, 10 Hz).
    pub action_dt: f64,
    /// Physics substeps per action (default: 10; see the README for the convergence test).
    pub substeps: u32,
    /// Uniform start noise: each start is moved by up to this many metres in x and y and turned
    /// by up to this many radians, redrawn (up to 64 times) until nothing overlaps and everything
    /// is inside the room, else the plain starts are used (default: 0, the paper's fixed starts).
    pub start_noise: f64,
    /// Fixed bounds for the fixed-bounds cost variant.
    pub fixed_bounds: FixedBounds,
    /// Weight k of an optional potential-based shaping term `Phi(s') - Phi(s)` added to the reward,
    /// with `Phi = -k x` the distance (m) still to go: box 0 to the goal region, or the farthest box
    /// to the circle's edge. For the undiscounted return this is potential-based shaping, which
    /// leaves the optimal policies unchanged (Ng et al. 1999); under a discount gamma it differs from
    /// `gamma Phi(s') - Phi(s)` by `(1 - gamma) Phi(s')`, a small extra charge on the distance still
    /// to go (0.1 x the distance per step at k = 10, gamma = 0.99), the same for every cost variant
    /// (default: 0, the paper's reward exactly).
    #[serde(default)]
    pub shaping: f64,
    /// A step counts as the robot pushing a box (the reward's `push` case) only if the robot
    /// touches the box and the box's footprint travels at least this far (m), measured as the
    /// paper's energy measures it: `|dx| + |dtheta| I(X, Y)/(X Y)`. Otherwise a robot that rests
    /// against a box, or wiggles it by micrometres, "pushes" at E(t) ~ 0 and so at zero cost for ever,
    /// which beats finishing under running bounds (default: 0.005, a tenth of a full-speed step).
    #[serde(default = "default_min_push_travel")]
    pub min_push_travel: f64,
}

fn default_min_push_travel() -> f64 {
    0.005
}

/// The shaping weight k that the reproduce grid, the shipped policies and the lab's trainer use
/// (measured, README *Training recipe*): 10 for the friction task (success reward 10), 30 for the
/// mass task (success reward 100; with k = 10 two of ten configurations never learnt to finish).
pub fn training_shaping(task: &str) -> f64 {
    if task == "mass" {
        30.0
    } else {
        10.0
    }
}

/// The room of OpenRooms scene0420_01.
pub const ROOM: Rect = Rect { x_min: -3.418, x_max: 3.533, y_min: -2.803, y_max: 2.722 };

impl TaskConfig {
    /// Variable friction pushing, with every default of FACTS.
    pub fn friction() -> Self {
        Self {
            name: "friction".into(),
            room: ROOM,
            floor: Floor::two_band(),
            robot: RobotSpec::default(),
            robot_start: Pose { x: -1.8, y: -0.4, angle: 0.0 },
            boxes: vec![BoxSpec {
                mass: 10.0,
                size_x: 0.4529,
                size_y: 0.4529,
                start: Pose { x: -1.2, y: -0.4, angle: 0.0 },
            }],
            obstacles: vec![],
            layout: Layout::Fixed,
            goal: Goal::Region {
                region: Rect { x_min: 1.2, x_max: ROOM.x_max, y_min: 0.4, y_max: ROOM.y_max },
            },
            reward: RewardRule::StepCost { success: 10.0, push: -0.5, idle: -1.0 },
            collision_reward: -10.0,
            max_collisions: 100,
            box_contacts_collide: true,
            max_steps: 400,
            action_dt: 0.1,
            substeps: 10,
            start_noise: 0.0,
            fixed_bounds: FixedBounds::default(),
            shaping: 0.0,
            min_push_travel: default_min_push_travel(),
        }
    }

    /// Variable mass pushing, with every default of FACTS: the 8 configurations.
    pub fn mass() -> Self {
        let b =
            |mass, y| BoxSpec { mass, size_x: 0.453, size_y: 0.967, start: Pose { x: 0.7, y, angle: 0.0 } };
        Self {
            name: "mass".into(),
            floor: Floor::uniform(0.5),
            robot_start: Pose::default(),
            boxes: vec![b(10.0, 0.7), b(50.0, -0.7)],
            layout: Layout::Turned {
                headings: vec![
                    0.0,
                    -core::f64::consts::PI,
                    -core::f64::consts::FRAC_PI_2,
                    core::f64::consts::FRAC_PI_2,
                ],
            },
            goal: Goal::LeaveCircle { radius: 1.5 },
            reward: RewardRule::EpisodeCost { success: 100.0 },
            ..Self::friction()
        }
    }

    /// A task by name: `friction` or `mass`.
    pub fn named(name: &str) -> Result<Self, Error> {
        match name {
            "friction" => Ok(Self::friction()),
            "mass" => Ok(Self::mass()),
            _ => Err(Error::UnknownName { what: "task", name: name.to_string() }),
        }
    }

    /// Parses and validates a JSON config.
    pub fn from_json(text: &str) -> Result<Self, Error> {
        if text.len() > MAX_CONFIG_BYTES {
            return Err(Error::Parse {
                what: "task config",
                message: format!("{} bytes, above the limit of {MAX_CONFIG_BYTES}", text.len()),
            });
        }
        let cfg: TaskConfig = serde_json::from_str(text)
            .map_err(|e| Error::Parse { what: "task config", message: e.to_string() })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The number of start configurations (1 for a fixed layout, 0 for random ones).
    pub fn configuration_count(&self) -> usize {
        match &self.layout {
            Layout::Fixed => 1,
            Layout::Turned { headings } => 2 * headings.len(),
            Layout::RandomTurn => 0,
        }
    }

    /// The starts of a configuration: the scene turned by `heading` about the robot's start,
    /// boxes 0 and 1 swapped if `swap`.
    pub fn turned_starts(&self, heading: f64, swap: bool) -> (Pose, Vec<Pose>) {
        let mut starts: Vec<Pose> = self.boxes.iter().map(|b| b.start).collect();
        if swap && starts.len() >= 2 {
            let (p0, p1) = (starts[0], starts[1]);
            starts[0] = Pose { angle: p0.angle, ..p1 };
            starts[1] = Pose { angle: p1.angle, ..p0 };
        }
        let o = self.robot_start;
        let (s, c) = (libm::sin(heading), libm::cos(heading));
        let turn = |p: Pose| {
            let r = (p.pos() - o.pos()).rotated(c, s) + o.pos();
            Pose { x: r.x, y: r.y, angle: p.angle + heading }
        };
        (turn(o), starts.into_iter().map(turn).collect())
    }

    /// The starts of configuration `index` of a turned layout.
    pub fn configuration(&self, index: usize) -> Result<(Pose, Vec<Pose>), Error> {
        match &self.layout {
            Layout::Fixed if index == 0 => {
                Ok((self.robot_start, self.boxes.iter().map(|b| b.start).collect()))
            }
            Layout::Turned { headings } if index < 2 * headings.len() => {
                Ok(self.turned_starts(headings[index / 2], index % 2 == 1))
            }
            _ => Err(Error::invalid(
                "configuration",
                format!(
                    "{index} is out of range: the layout has {} configurations",
                    self.configuration_count()
                ),
            )),
        }
    }

    /// This task restricted to one start configuration, as a fixed layout. Beyond the layout's own
    /// configurations, index k gives a further turn of the scene (heading spaced by the golden
    /// ratio, boxes swapped on odd k), so that any number of configurations can be drawn.
    pub fn only_configuration(&self, k: usize) -> Result<TaskConfig, Error> {
        let beyond = match &self.layout {
            Layout::Turned { headings } => k >= 2 * headings.len(),
            Layout::RandomTurn => true,
            Layout::Fixed => false,
        };
        let (robot, boxes) = if beyond {
            let h = ((k as f64 * 0.618_033_988_749_895).fract() * 2.0 - 1.0) * core::f64::consts::PI;
            self.turned_starts(h, k % 2 == 1)
        } else {
            self.configuration(k)?
        };
        let mut cfg = self.clone();
        cfg.robot_start = robot;
        for (b, p) in cfg.boxes.iter_mut().zip(boxes) {
            b.start = p;
        }
        cfg.layout = Layout::Fixed;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field, naming the first one at fault.
    pub fn validate(&self) -> Result<(), Error> {
        let r = &self.room;
        for (f, x) in [
            ("room.x_min", r.x_min),
            ("room.x_max", r.x_max),
            ("room.y_min", r.y_min),
            ("room.y_max", r.y_max),
        ] {
            check_range(f, x, -50.0, 50.0)?;
        }
        if r.x_max - r.x_min < 1.0 || r.y_max - r.y_min < 1.0 {
            return Err(Error::invalid("room", "must be at least 1 m by 1 m"));
        }
        check_range("floor.mu_below", self.floor.mu_below, 0.0, 10.0)?;
        check_range("floor.mu_above", self.floor.mu_above, 0.0, 10.0)?;
        check_range("floor.split_y", self.floor.split_y, -100.0, 100.0)?;
        self.robot.validate()?;
        if self.boxes.is_empty() || self.boxes.len() > MAX_BOXES {
            return Err(Error::invalid(
                "boxes",
                format!("must hold 1 to {MAX_BOXES} boxes, not {}", self.boxes.len()),
            ));
        }
        for (i, b) in self.boxes.iter().enumerate() {
            check_range(&format!("boxes[{i}].mass"), b.mass, 0.1, 1000.0)?;
            check_range(&format!("boxes[{i}].size_x"), b.size_x, 0.05, 3.0)?;
            check_range(&format!("boxes[{i}].size_y"), b.size_y, 0.05, 3.0)?;
            check_pose(&format!("boxes[{i}].start"), &b.start)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_range(&format!("obstacles[{i}].size_x"), o.size_x, 0.01, 20.0)?;
            check_range(&format!("obstacles[{i}].size_y"), o.size_y, 0.01, 20.0)?;
            check_pose(&format!("obstacles[{i}].pose"), &o.pose)?;
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(Error::invalid("obstacles", format!("at most {MAX_OBSTACLES}")));
        }
        check_pose("robot_start", &self.robot_start)?;
        match &self.layout {
            Layout::Fixed | Layout::RandomTurn => {}
            Layout::Turned { headings } => {
                if headings.is_empty() || headings.len() > 64 {
                    return Err(Error::invalid("layout.headings", "must hold 1 to 64 headings"));
                }
                for (i, h) in headings.iter().enumerate() {
                    check_range(&format!("layout.headings[{i}]"), *h, -10.0, 10.0)?;
                }
            }
        }
        match self.goal {
            Goal::Region { region } => {
                for (f, x) in [
                    ("goal.region.x_min", region.x_min),
                    ("goal.region.x_max", region.x_max),
                    ("goal.region.y_min", region.y_min),
                    ("goal.region.y_max", region.y_max),
                ] {
                    check_range(f, x, -100.0, 100.0)?;
                }
                if region.x_min >= region.x_max || region.y_min >= region.y_max {
                    return Err(Error::invalid("goal.region", "must have x_min < x_max and y_min < y_max"));
                }
            }
            Goal::LeaveCircle { radius } => check_range("goal.radius", radius, 0.1, 50.0)?,
        }
        match self.reward {
            RewardRule::StepCost { success, push, idle } => {
                check_range("reward.success", success, -1e6, 1e6)?;
                check_range("reward.push", push, -1e6, 1e6)?;
                check_range("reward.idle", idle, -1e6, 1e6)?;
            }
            RewardRule::EpisodeCost { success } => check_range("reward.success", success, -1e6, 1e6)?,
        }
        check_range("collision_reward", self.collision_reward, -1e6, 1e6)?;
        if self.max_steps == 0 || self.max_steps > 100_000 {
            return Err(Error::invalid("max_steps", "must be 1 to 100000"));
        }
        check_range("action_dt", self.action_dt, 0.01, 1.0)?;
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(Error::invalid("substeps", "must be 1 to 1000"));
        }
        let dt = self.action_dt / self.substeps as f64;
        if !(1e-4..=0.05).contains(&dt) {
            return Err(Error::invalid(
                "substeps",
                format!("give a physics step of {dt} s; it must be within 1e-4 to 0.05 s"),
            ));
        }
        check_range("start_noise", self.start_noise, 0.0, 1.0)?;
        check_range("shaping", self.shaping, 0.0, 100.0)?;
        check_range("min_push_travel", self.min_push_travel, 0.0, 1.0)?;
        check_range("fixed_bounds.step", self.fixed_bounds.step, 1e-9, 1e9)?;
        check_range("fixed_bounds.episode", self.fixed_bounds.episode, 1e-9, 1e12)?;
        if self.fixed_bounds.step <= 0.0 || self.fixed_bounds.episode <= 0.0 {
            return Err(Error::invalid("fixed_bounds", "must be > 0"));
        }
        // Every start configuration must fit: inside the room, nothing overlapping.
        let n = self.configuration_count().max(1);
        for i in 0..n {
            let (robot, boxes) = match self.layout {
                Layout::RandomTurn => (self.robot_start, self.boxes.iter().map(|b| b.start).collect()),
                _ => self.configuration(i)?,
            };
            self.check_starts(&robot, &boxes, 0.0)?;
        }
        Ok(())
    }

    /// Checks that starts lie inside the room and overlap nothing (with `margin` to spare).
    pub fn check_starts(&self, robot: &Pose, boxes: &[Pose], margin: f64) -> Result<(), Error> {
        let room = &self.room;
        let rr = self.robot.radius + margin;
        let inside = |p: V2, m: f64| {
            p.x - m > room.x_min && p.x + m < room.x_max && p.y - m > room.y_min && p.y + m < room.y_max
        };
        if !inside(robot.pos(), rr) {
            return Err(Error::invalid("robot_start", "the robot must lie inside the room"));
        }
        let disc = crate::physics::Shape2::Disc { centre: robot.pos(), radius: rr };
        let rect = |b: &BoxSpec, p: &Pose| crate::physics::Shape2::Rect {
            pose: *p,
            half_x: b.size_x / 2.0 + margin,
            half_y: b.size_y / 2.0 + margin,
        };
        for (i, (b, p)) in self.boxes.iter().zip(boxes).enumerate() {
            let reach = 0.5 * libm::sqrt(b.size_x * b.size_x + b.size_y * b.size_y) + margin;
            if !inside(p.pos(), reach) {
                return Err(Error::invalid(format!("boxes[{i}].start"), "the box must lie inside the room"));
            }
            if crate::physics::overlaps(&disc, &rect(b, p)) {
                return Err(Error::invalid(format!("boxes[{i}].start"), "the box overlaps the robot"));
            }
            for (j, (b2, p2)) in self.boxes.iter().zip(boxes).enumerate().skip(i + 1) {
                if crate::physics::overlaps(&rect(b, p), &rect(b2, p2)) {
                    return Err(Error::invalid(
                        format!("boxes[{j}].start"),
                        format!("the box overlaps box {i}"),
                    ));
                }
            }
            for (k, o) in self.obstacles.iter().enumerate() {
                let obs = crate::physics::Shape2::Rect {
                    pose: o.pose,
                    half_x: o.size_x / 2.0,
                    half_y: o.size_y / 2.0,
                };
                if crate::physics::overlaps(&rect(b, p), &obs) {
                    return Err(Error::invalid(
                        format!("boxes[{i}].start"),
                        format!("the box overlaps obstacle {k}"),
                    ));
                }
            }
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            let obs =
                crate::physics::Shape2::Rect { pose: o.pose, half_x: o.size_x / 2.0, half_y: o.size_y / 2.0 };
            if crate::physics::overlaps(&disc, &obs) {
                return Err(Error::invalid("robot_start", format!("the robot overlaps obstacle {k}")));
            }
        }
        Ok(())
    }

    /// Physics substep (s).
    pub fn dt(&self) -> f64 {
        self.action_dt / self.substeps as f64
    }

    /// Observation slot of each box: boxes sorted by mass, lightest first (ties keep their order),
    /// so that in the mass task each box keeps its slot whichever side it starts on.
    pub fn observation_order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.boxes.len()).collect();
        order.sort_by(|&a, &b| self.boxes[a].mass.total_cmp(&self.boxes[b].mass));
        order
    }
}

/// Largest accepted config document (bytes).
pub const MAX_CONFIG_BYTES: usize = 1 << 20;
/// Most boxes in a task.
pub const MAX_BOXES: usize = 8;
/// Most obstacles in a task.
pub const MAX_OBSTACLES: usize = 64;

/// Checks that a value is finite and within [lo, hi].
pub fn check_range(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), Error> {
    if !x.is_finite() {
        return Err(Error::invalid(field, format!("must be a finite number, not {x}")));
    }
    if x < lo || x > hi {
        return Err(Error::invalid(field, format!("must be within [{lo}, {hi}], not {x}")));
    }
    Ok(())
}

fn check_pose(field: &str, p: &Pose) -> Result<(), Error> {
    check_range(&format!("{field}.x"), p.x, -100.0, 100.0)?;
    check_range(&format!("{field}.y"), p.y, -100.0, 100.0)?;
    check_range(&format!("{field}.angle"), p.angle, -100.0, 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_round_trip_through_json() {
        for cfg in [TaskConfig::friction(), TaskConfig::mass()] {
            cfg.validate().unwrap();
            let json = serde_json::to_string(&cfg).unwrap();
            assert_eq!(TaskConfig::from_json(&json).unwrap(), cfg);
        }
        assert_eq!(TaskConfig::mass().configuration_count(), 8);
        // A config written before `min_push_travel` existed loads with its default.
        let mut old: serde_json::Value = serde_json::to_value(TaskConfig::friction()).unwrap();
        old.as_object_mut().unwrap().remove("min_push_travel");
        assert_eq!(TaskConfig::from_json(&old.to_string()).unwrap().min_push_travel, 0.005);
        assert!(matches!(TaskConfig::named("stairs"), Err(Error::UnknownName { .. })));
    }

    #[test]
    fn bad_fields_are_named() {
        type Mutation = Box<dyn Fn(&mut TaskConfig)>;
        let cases: Vec<(Mutation, &str)> = vec![
            (Box::new(|c| c.boxes[0].mass = -10.0), "boxes[0].mass"),
            (Box::new(|c| c.boxes[0].mass = f64::NAN), "boxes[0].mass"),
            (Box::new(|c| c.floor.mu_above = 11.0), "floor.mu_above"),
            (Box::new(|c| c.floor.mu_below = -0.1), "floor.mu_below"),
            (Box::new(|c| c.boxes[0].size_x = 0.0), "boxes[0].size_x"),
            (Box::new(|c| c.boxes[0].size_y = 40.0), "boxes[0].size_y"),
            (Box::new(|c| c.robot_start.x = 9.0), "robot_start"),
            (Box::new(|c| c.boxes[0].start.x = -1.7), "boxes[0].start"),
            (Box::new(|c| c.boxes[0].start.x = 3.4), "boxes[0].start"),
            (Box::new(|c| c.boxes.clear()), "boxes"),
            (Box::new(|c| c.substeps = 0), "substeps"),
            (Box::new(|c| c.robot.mass = f64::INFINITY), "robot.mass"),
            (Box::new(|c| c.max_steps = 0), "max_steps"),
            (Box::new(|c| c.min_push_travel = f64::NAN), "min_push_travel"),
            (Box::new(|c| c.min_push_travel = -0.001), "min_push_travel"),
        ];
        for (mutate, field) in cases {
            let mut cfg = TaskConfig::friction();
            mutate(&mut cfg);
            match cfg.validate() {
                Err(Error::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let mut cfg = TaskConfig::mass();
        cfg.boxes[1].start = Pose { x: 0.7, y: 0.2, angle: 0.0 };
        assert!(
            matches!(cfg.validate(), Err(Error::InvalidConfig { field, .. }) if field == "boxes[1].start")
        );
    }

    #[test]
    fn only_configuration_fixes_the_layout() {
        let mass = TaskConfig::mass();
        let c3 = mass.only_configuration(3).unwrap();
        assert_eq!(c3.layout, Layout::Fixed);
        let (r, b) = mass.configuration(3).unwrap();
        assert_eq!((c3.robot_start, c3.boxes[0].start, c3.boxes[1].start), (r, b[0], b[1]));
        let c9 = mass.only_configuration(9).unwrap();
        assert!(c9.boxes[0].start != mass.boxes[1].start && c9.validate().is_ok());
        assert!(TaskConfig::friction().only_configuration(1).is_err());
    }

    #[test]
    fn mass_configurations_turn_and_swap_the_scene() {
        let cfg = TaskConfig::mass();
        let (r, b) = cfg.configuration(0).unwrap();
        assert_eq!((r.angle, b[0].y, b[1].y), (0.0, 0.7, -0.7));
        let (_, b) = cfg.configuration(1).unwrap();
        assert_eq!((b[0].y, b[1].y), (-0.7, 0.7), "swapped: the light box starts below");
        let (r, b) = cfg.configuration(6).unwrap();
        assert!((r.angle - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((b[0].x + 0.7).abs() < 1e-12 && (b[0].y - 0.7).abs() < 1e-12, "{b:?}");
        assert!(cfg.configuration(8).is_err());
        assert_eq!(cfg.observation_order(), vec![0, 1]);
    }
}
