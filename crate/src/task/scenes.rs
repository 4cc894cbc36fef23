//! Scenes drawn from a distribution: where the boxes, the robot and the goal start, the floor's
//! two bands and the boxes' masses, drawn anew at every reset by a seeded generator, so that a
//! policy learns the physics rather than one scene. The paper's scenes are named members of the
//! distribution ([`named_scene`]), and [`SceneDistribution::check`] tells whether any fixed scene
//! (one a user made in the lab, say) lies inside it, naming the first thing that does not.
//!
//! What is drawn, uniformly within each range:
//! * the floor: one mu everywhere (a share of draws) or two bands, each mu drawn on its own, so
//!   either band may be the rough one; the band line horizontal or vertical, anywhere inside the
//!   room but `line_margin` from its walls;
//! * each box's mass; a box the robot could not push is redrawn (the lightest box, and in a goal
//!   region task every box, needs at most [`PUSHABLE_SHARE`] of the robot's wheel force to slide
//!   on the roughest mu under it);
//! * each box anywhere `wall_clearance` clear of the walls (so the robot fits behind it), at any
//!   angle, overlapping no other box;
//! * the goal: a region of drawn size anywhere in the room with a place for the box centre, at
//!   least `goal_distance` from the box; or a circle's centre within its ranges, the boxes inside
//!   the circle;
//! * the robot anywhere in the room (inside the circle of a circle task), `robot_clearance` clear
//!   of every box, at any heading.

use rand_xoshiro::rand_core::SeedableRng;

use crate::error::Error;
use crate::math::{check_range, uniform, DVec2, Range, SeededRng};
use crate::sim::{overlaps, Footprint, Pose, Rect, Shape2};
use crate::sim::{Floor, GRAVITY};
use crate::task::config::{Goal, GoalDraw, Layout, NamedPhysics, SceneDistribution, TaskConfig, DETOUR_GAIN};
use crate::task::to_go::{energy_to_go, least_mu_length, slippery_band_reaches_goal, straight_energy};

/// A box is pushable if sliding it on the roughest mu under it takes at most this share of the
/// robot's wheel force (so that it also accelerates: Fetch's 288.7 N at 70% is 202 N, a 20 kg box
/// on mu 1.0 or a 41 kg box on mu 0.5).
pub const PUSHABLE_SHARE: f64 = 0.7;

/// Draws before a distribution gives up on a scene (its checks make a failure unlikely).
const MAX_DRAWS: usize = 1000;

impl SceneDistribution {
    /// Variable friction over any floor: one 10 kg-class box, a goal region anywhere.
    pub fn friction() -> SceneDistribution {
        SceneDistribution {
            mu: Range::new(0.05, 1.0),
            uniform_share: 0.1,
            vertical_share: 0.5,
            line_margin: 0.8,
            mass: Range::new(5.0, 20.0),
            wall_clearance: 0.6,
            robot_clearance: 0.05,
            goal: GoalDraw::Region { size: Range::new(0.9, 2.4), distance: 1.0 },
            behind_share: 0.0,
            named: Vec::new(),
            named_share: 0.0,
            named_noise: 0.0,
            named_physics: NamedPhysics::Drawn,
            detour_share: 0.0,
            detour_gain: DETOUR_GAIN,
        }
    }

    /// Variable mass: two boxes of any masses anywhere in the circle, one floor mu.
    pub fn mass() -> SceneDistribution {
        SceneDistribution {
            mu: Range::new(0.3, 0.7),
            uniform_share: 1.0,
            vertical_share: 0.5,
            line_margin: 0.8,
            mass: Range::new(5.0, 100.0),
            wall_clearance: 0.6,
            robot_clearance: 0.05,
            goal: GoalDraw::Circle {
                radius: 1.5,
                centre_x: Range::new(-1.2, 1.3),
                centre_y: Range::new(-0.6, 0.5),
                reach: 1.2,
            },
            behind_share: 0.0,
            named: Vec::new(),
            named_share: 0.0,
            named_noise: 0.0,
            named_physics: NamedPhysics::Drawn,
            detour_share: 0.0,
            detour_gain: DETOUR_GAIN,
        }
    }

    /// The default distribution of a task: friction for a goal region, mass for a circle.
    pub fn for_task(task: &TaskConfig) -> SceneDistribution {
        match task.goal {
            Goal::Region { .. } => Self::friction(),
            Goal::LeaveCircle { .. } => Self::mass(),
        }
    }

    /// Checks every field against itself and against the task it draws scenes of, naming the
    /// first at fault (prefixed `scenes.`).
    pub fn validate(&self, task: &TaskConfig) -> Result<(), Error> {
        self.mu.validate("scenes.mu", 0.0, 10.0)?;
        check_range("scenes.uniform_share", self.uniform_share, 0.0, 1.0)?;
        check_range("scenes.vertical_share", self.vertical_share, 0.0, 1.0)?;
        check_range("scenes.line_margin", self.line_margin, 0.0, 10.0)?;
        self.mass.validate("scenes.mass", 0.1, 1000.0)?;
        check_range("scenes.wall_clearance", self.wall_clearance, 0.0, 5.0)?;
        check_range("scenes.robot_clearance", self.robot_clearance, 0.0, 5.0)?;
        check_range("scenes.behind_share", self.behind_share, 0.0, 1.0)?;
        check_range("scenes.named_share", self.named_share, 0.0, 1.0)?;
        check_range("scenes.named_noise", self.named_noise, 0.0, 1.0)?;
        check_range("scenes.detour_share", self.detour_share, 0.0, 1.0)?;
        check_range("scenes.detour_gain", self.detour_gain, 1.0, 10.0)?;
        if self.detour_share > 0.0 && !matches!(self.goal, GoalDraw::Region { .. }) {
            return Err(Error::invalid("scenes.detour_share", "needs a goal region (the friction task)"));
        }
        if self.named_share > 0.0 && self.named.is_empty() {
            return Err(Error::invalid("scenes.named", "is empty, but named_share asks for named scenes"));
        }
        for name in &self.named {
            let scene = named_scene(name)?;
            if scene.boxes.len() != task.boxes.len()
                || std::mem::discriminant(&scene.goal) != std::mem::discriminant(&task.goal)
            {
                return Err(Error::invalid(
                    "scenes.named",
                    format!("{name} is not a scene of this task (its boxes or its goal differ)"),
                ));
            }
        }
        let room = &task.room;
        let (w, h) = (room.x_max - room.x_min, room.y_max - room.y_min);
        if 2.0 * self.line_margin >= w.min(h) {
            return Err(Error::invalid(
                "scenes.line_margin",
                format!("{} m from both walls leaves no room for the band line", self.line_margin),
            ));
        }
        let force = task.robot.max_force();
        let lightest = self.mass.min * self.mu.min * GRAVITY;
        if lightest > PUSHABLE_SHARE * force {
            return Err(Error::invalid(
                "scenes.mass",
                format!(
                    "min {} kg on mu {} needs {lightest:.0} N to slide, more than {:.0}% of the robot's {force:.0} N",
                    self.mass.min,
                    self.mu.min,
                    100.0 * PUSHABLE_SHARE
                ),
            ));
        }
        match (self.goal, task.goal) {
            (GoalDraw::Region { size, distance }, Goal::Region { .. }) => {
                size.validate("scenes.goal.size", 0.1, w.max(h))?;
                check_range("scenes.goal.distance", distance, 0.0, 10.0)?;
                let heaviest = self.mass.max * self.mu.max * GRAVITY;
                if heaviest > PUSHABLE_SHARE * force {
                    return Err(Error::invalid(
                        "scenes.mass",
                        format!(
                            "max {} kg on mu {} needs {heaviest:.0} N to slide, more than {:.0}% of the robot's {force:.0} N",
                            self.mass.max,
                            self.mu.max,
                            100.0 * PUSHABLE_SHARE
                        ),
                    ));
                }
            }
            (GoalDraw::Circle { radius, centre_x, centre_y, reach }, Goal::LeaveCircle { .. }) => {
                check_range("scenes.goal.radius", radius, 0.1, 50.0)?;
                centre_x.validate("scenes.goal.centre_x", room.x_min, room.x_max)?;
                centre_y.validate("scenes.goal.centre_y", room.y_min, room.y_max)?;
                check_range("scenes.goal.reach", reach, 0.0, radius)?;
            }
            _ => {
                return Err(Error::invalid(
                    "scenes.goal",
                    "must be of the task's kind: a region for a goal region, a circle for leaving a circle",
                ))
            }
        }
        if task.boxes.len() > 2 {
            return Err(Error::invalid("boxes", "drawn scenes hold one or two boxes"));
        }
        Ok(())
    }

    /// A scene of `task` drawn with `rng`: the task with its floor, masses, starts and goal set
    /// and a fixed layout. Errors only if no scene fits after many draws (a distribution too
    /// tight for the room).
    pub fn draw(&self, task: &TaskConfig, rng: &mut SeededRng) -> Result<TaskConfig, Error> {
        // Draws nothing more when there are no named members, so that their addition left every
        // other distribution's scenes as they were.
        if self.named_share > 0.0 && uniform(rng) < self.named_share {
            let k = ((uniform(rng) * self.named.len() as f64) as usize).min(self.named.len() - 1);
            return self.named_member(task, &self.named[k], rng);
        }
        let mut cfg = task.clone();
        cfg.layout = Layout::Fixed;
        // As for named members: no draw more unless asked for.
        if self.detour_share > 0.0 && uniform(rng) < self.detour_share {
            return self.draw_detour(cfg, rng);
        }
        cfg.floor = self.draw_floor(&task.room, rng);
        for _ in 0..MAX_DRAWS {
            self.draw_bodies(&mut cfg, rng);
            if self.check(&cfg).is_ok() {
                return Ok(cfg);
            }
        }
        Err(Error::invalid("scenes", format!("no scene fits in {MAX_DRAWS} draws: widen the distribution")))
    }

    /// A scene where a detour along the slippery band pays ([`SceneDistribution::detour_share`]):
    /// floors and bodies drawn as any scene's, kept once the slippery band reaches the goal and a
    /// straight push costs at least `detour_gain` times the least energy. A floor is given a few
    /// body draws before the next floor (most floors of one band line can make such a scene).
    fn draw_detour(&self, mut cfg: TaskConfig, rng: &mut SeededRng) -> Result<TaskConfig, Error> {
        const BODIES_PER_FLOOR: usize = 20;
        for _ in 0..MAX_DRAWS {
            cfg.floor = self.draw_floor(&cfg.room, rng);
            if !cfg.floor.is_banded() {
                continue;
            }
            for _ in 0..BODIES_PER_FLOOR {
                self.draw_bodies(&mut cfg, rng);
                if self.check(&cfg).is_err() {
                    continue;
                }
                let fp = cfg.boxes[0].footprint();
                if slippery_band_reaches_goal(&cfg, &fp)
                    && straight_energy(&cfg, &fp) >= self.detour_gain * energy_to_go(&cfg, &[fp])
                {
                    return Ok(cfg);
                }
            }
        }
        Err(Error::invalid(
            "scenes.detour_gain",
            format!("no scene where a detour pays {}x in {MAX_DRAWS} floors: lower it", self.detour_gain),
        ))
    }

    /// The named scene `name` as a draw of `task`: its room, bodies, starts and goal, observed,
    /// rewarded and budgeted as `task` is, its starts jittered by `named_noise`; its floor and
    /// masses its own or drawn as any scene's are ([`NamedPhysics`]).
    fn named_member(&self, task: &TaskConfig, name: &str, rng: &mut SeededRng) -> Result<TaskConfig, Error> {
        let scene = named_scene(name)?;
        let mut cfg = task.clone();
        cfg.layout = Layout::Fixed;
        cfg.room = scene.room;
        cfg.floor = scene.floor;
        cfg.robot_start = scene.robot_start;
        cfg.boxes = scene.boxes;
        cfg.obstacles = scene.obstacles;
        cfg.goal = scene.goal;
        cfg.start_noise = self.named_noise;
        if self.named_physics == NamedPhysics::Own {
            return Ok(cfg);
        }
        for _ in 0..MAX_DRAWS {
            cfg.floor = self.draw_floor(&cfg.room, rng);
            for b in cfg.boxes.iter_mut() {
                b.mass = self.mass.draw(rng);
            }
            if self.check(&cfg).is_ok() {
                return Ok(cfg);
            }
        }
        Err(Error::invalid(
            "scenes",
            format!("no floor and masses fit the scene {name} in {MAX_DRAWS} draws"),
        ))
    }

    /// This distribution without its named members: the scenes drawn field by field.
    pub fn without_named(&self) -> SceneDistribution {
        SceneDistribution {
            named: Vec::new(),
            named_share: 0.0,
            named_noise: 0.0,
            named_physics: NamedPhysics::Drawn,
            ..self.clone()
        }
    }

    /// A scene drawn from a seed alone.
    pub fn draw_seeded(&self, task: &TaskConfig, seed: u64) -> Result<TaskConfig, Error> {
        self.draw(task, &mut SeededRng::seed_from_u64(seed))
    }

    fn draw_floor(&self, room: &Rect, rng: &mut SeededRng) -> Floor {
        let uniform_floor = uniform(rng) < self.uniform_share;
        let a = self.mu.draw(rng);
        let b = if uniform_floor { a } else { self.mu.draw(rng) };
        let vertical = uniform(rng) < self.vertical_share;
        let m = self.line_margin;
        let split = if vertical {
            Range::new(room.x_min + m, room.x_max - m).draw(rng)
        } else {
            Range::new(room.y_min + m, room.y_max - m).draw(rng)
        };
        if uniform_floor {
            return Floor::uniform(a);
        }
        Floor {
            mu_below: a,
            mu_above: b,
            split_y: if vertical { 0.0 } else { split },
            split_x: if vertical { Some(split) } else { None },
        }
    }

    /// Draws masses, goal and starts into `cfg` (the checks of [`SceneDistribution::check`] then
    /// tell whether they fit).
    fn draw_bodies(&self, cfg: &mut TaskConfig, rng: &mut SeededRng) {
        for b in cfg.boxes.iter_mut() {
            b.mass = self.mass.draw(rng);
        }
        let room = cfg.room;
        let turn = |rng: &mut SeededRng| (2.0 * uniform(rng) - 1.0) * core::f64::consts::PI;
        match self.goal {
            GoalDraw::Region { size, .. } => {
                let b = &mut cfg.boxes[0];
                let reach = 0.5 * libm::hypot(b.size_x, b.size_y) + self.wall_clearance;
                b.start = Pose {
                    x: Range::new(room.x_min + reach, room.x_max - reach).draw(rng),
                    y: Range::new(room.y_min + reach, room.y_max - reach).draw(rng),
                    angle: turn(rng),
                };
                let (w, h) = (size.draw(rng), size.draw(rng));
                let (w, h) = (w.min(room.x_max - room.x_min), h.min(room.y_max - room.y_min));
                let x = Range::new(room.x_min, room.x_max - w).draw(rng);
                let y = Range::new(room.y_min, room.y_max - h).draw(rng);
                cfg.goal = Goal::Region { region: Rect { x_min: x, x_max: x + w, y_min: y, y_max: y + h } };
                let r = cfg.robot.radius;
                cfg.robot_start = Pose {
                    x: Range::new(room.x_min + r, room.x_max - r).draw(rng),
                    y: Range::new(room.y_min + r, room.y_max - r).draw(rng),
                    angle: turn(rng),
                };
            }
            GoalDraw::Circle { radius, centre_x, centre_y, reach } => {
                let o = DVec2::new(centre_x.draw(rng), centre_y.draw(rng));
                cfg.goal = Goal::LeaveCircle { radius, centre: Some([o.x, o.y]) };
                let in_disc = |rng: &mut SeededRng, r: f64| {
                    let (rho, phi) = (r * libm::sqrt(uniform(rng)), turn(rng));
                    o + DVec2::new(libm::cos(phi), libm::sin(phi)) * rho
                };
                for b in cfg.boxes.iter_mut() {
                    let p = in_disc(rng, reach);
                    b.start = Pose { x: p.x, y: p.y, angle: turn(rng) };
                }
                let p = in_disc(rng, radius - cfg.robot.radius);
                cfg.robot_start = Pose { x: p.x, y: p.y, angle: turn(rng) };
            }
        }
        if uniform(rng) < self.behind_share {
            let i = ((uniform(rng) * cfg.boxes.len() as f64) as usize).min(cfg.boxes.len() - 1);
            let b = cfg.boxes[i];
            let p = b.start.pos();
            let towards = match cfg.goal {
                Goal::Region { region } => {
                    DVec2::new(p.x.clamp(region.x_min, region.x_max), p.y.clamp(region.y_min, region.y_max))
                        - p
                }
                Goal::LeaveCircle { .. } => p - cfg.circle_centre(),
            };
            let d = if towards.length() > 1e-9 {
                towards * (1.0 / towards.length())
            } else {
                DVec2::new(1.0, 0.0)
            };
            let gap =
                0.5 * libm::hypot(b.size_x, b.size_y) + cfg.robot.radius + Range::new(0.05, 0.4).draw(rng);
            let r = p - d * gap;
            let angle = libm::atan2(d.y, d.x) + Range::new(-0.3, 0.3).draw(rng);
            cfg.robot_start = Pose { x: r.x, y: r.y, angle };
        }
    }

    /// Whether a fixed scene lies inside this distribution: Ok, or the first thing that does not,
    /// named as a field of the scene with the reason (what the lab shows when it refuses an edit).
    pub fn check(&self, scene: &TaskConfig) -> Result<(), Error> {
        scene.validate()?;
        if scene.layout != Layout::Fixed {
            return Err(Error::invalid("layout", "a scene has fixed starts"));
        }
        let f = &scene.floor;
        let (lo, hi) = f.mu_range();
        if !self.mu.contains(f.mu_below) {
            return Err(out_of("floor.mu_below", f.mu_below, &self.mu, ""));
        }
        if !self.mu.contains(f.mu_above) {
            return Err(out_of("floor.mu_above", f.mu_above, &self.mu, ""));
        }
        if f.is_banded() && self.uniform_share >= 1.0 {
            return Err(Error::invalid(
                "floor",
                "has two bands, but this task's scenes have one mu everywhere: set both to the same mu",
            ));
        }
        if f.is_banded() {
            if f.split_x.is_some() && self.vertical_share <= 0.0 {
                return Err(Error::invalid(
                    "floor.split_x",
                    "a vertical band line is not among this task's scenes",
                ));
            }
            let room = &scene.room;
            let m = self.line_margin;
            let (name, at, a, b) = match f.split_x {
                Some(x) => ("floor.split_x", x, room.x_min + m, room.x_max - m),
                None => ("floor.split_y", f.split_y, room.y_min + m, room.y_max - m),
            };
            if !Range::new(a, b).contains(at) {
                return Err(out_of(name, at, &Range::new(a, b), " (the band line stays clear of the walls)"));
            }
        }
        let force = scene.robot.max_force();
        let mut pushable = 0;
        for (i, b) in scene.boxes.iter().enumerate() {
            if !self.mass.contains(b.mass) {
                return Err(out_of(&format!("boxes[{i}].mass"), b.mass, &self.mass, ""));
            }
            let need = b.mass * hi * GRAVITY;
            if need <= PUSHABLE_SHARE * force * (1.0 + 1e-9) {
                pushable += 1;
            } else if matches!(self.goal, GoalDraw::Region { .. }) {
                return Err(Error::invalid(
                    format!("boxes[{i}].mass"),
                    format!(
                        "{} kg on mu {hi} needs {need:.0} N to slide, more than the {:.0} N the robot can spare",
                        b.mass,
                        PUSHABLE_SHARE * force
                    ),
                ));
            }
        }
        if pushable == 0 {
            let light = scene.boxes.iter().map(|b| b.mass).fold(f64::INFINITY, f64::min);
            return Err(Error::invalid(
                "boxes",
                format!(
                    "no box can be pushed: the lightest, {light} kg on mu {lo}, needs more than the {:.0} N the robot can spare",
                    PUSHABLE_SHARE * force
                ),
            ));
        }
        self.check_places(scene)
    }

    /// The starts and the goal of a fixed scene against the distribution.
    fn check_places(&self, scene: &TaskConfig) -> Result<(), Error> {
        let room = &scene.room;
        for (i, b) in scene.boxes.iter().enumerate() {
            let fp = b.footprint();
            let corners = fp.corners_rel();
            let gap = corners
                .iter()
                .map(|c| {
                    let p = fp.centre + *c;
                    (p.x - room.x_min).min(room.x_max - p.x).min(p.y - room.y_min).min(room.y_max - p.y)
                })
                .fold(f64::INFINITY, f64::min);
            if gap < self.wall_clearance - 1e-9 {
                return Err(Error::invalid(
                    format!("boxes[{i}].start"),
                    format!(
                        "is {gap:.2} m from a wall; boxes start at least {} m clear, so that the robot fits behind them",
                        self.wall_clearance
                    ),
                ));
            }
        }
        let robot = scene.robot_start.pos();
        let r = scene.robot.radius + self.robot_clearance;
        for (i, b) in scene.boxes.iter().enumerate() {
            let fp = b.footprint();
            let disc = Shape2::Disc { centre: robot, radius: r };
            let rect = Shape2::Rect { pose: b.start, half_x: fp.half_x, half_y: fp.half_y };
            if overlaps(&disc, &rect) {
                return Err(Error::invalid(
                    "robot_start",
                    format!("is closer than {} m to box {i}", self.robot_clearance),
                ));
            }
        }
        match (self.goal, scene.goal) {
            (GoalDraw::Region { size, distance }, Goal::Region { region }) => {
                let (w, h) = (region.x_max - region.x_min, region.y_max - region.y_min);
                for (name, x) in [("width", w), ("height", h)] {
                    if !size.contains(x) {
                        return Err(out_of(&format!("goal.region {name}"), x, &size, ""));
                    }
                }
                if region.x_min < room.x_min - 1e-9
                    || region.x_max > room.x_max + 1e-9
                    || region.y_min < room.y_min - 1e-9
                    || region.y_max > room.y_max + 1e-9
                {
                    return Err(Error::invalid("goal.region", "must lie inside the room"));
                }
                let fp = scene.boxes[0].footprint();
                if least_mu_length(&scene.floor, room, &fp, &region).is_infinite() {
                    return Err(Error::invalid(
                        "goal.region",
                        "has no place for the box: move it off the wall",
                    ));
                }
                let p = fp.centre;
                let dx = (region.x_min - p.x).max(0.0).max(p.x - region.x_max);
                let dy = (region.y_min - p.y).max(0.0).max(p.y - region.y_max);
                let d = libm::hypot(dx, dy);
                if d < distance - 1e-9 {
                    return Err(Error::invalid(
                        "goal.region",
                        format!("is {d:.2} m from the box; scenes start at least {distance} m from the goal"),
                    ));
                }
            }
            (GoalDraw::Circle { radius, centre_x, centre_y, reach }, Goal::LeaveCircle { radius: r, .. }) => {
                if (r - radius).abs() > 1e-9 {
                    return Err(Error::invalid("goal.radius", format!("must be {radius} m")));
                }
                let o = scene.circle_centre();
                if !centre_x.contains(o.x) {
                    return Err(out_of(
                        "goal.centre[0]",
                        o.x,
                        &centre_x,
                        " (the circle stays clear of the walls)",
                    ));
                }
                if !centre_y.contains(o.y) {
                    return Err(out_of(
                        "goal.centre[1]",
                        o.y,
                        &centre_y,
                        " (the circle stays clear of the walls)",
                    ));
                }
                for (i, b) in scene.boxes.iter().enumerate() {
                    let d = (b.start.pos() - o).length();
                    if d > reach + 1e-9 {
                        return Err(Error::invalid(
                            format!("boxes[{i}].start"),
                            format!("is {d:.2} m from the circle's centre; boxes start within {reach} m"),
                        ));
                    }
                }
                if (robot - o).length() > radius - scene.robot.radius + 1e-9 {
                    return Err(Error::invalid("robot_start", "must lie inside the circle"));
                }
            }
            _ => return Err(Error::invalid("goal", "is not of this task's kind")),
        }
        Ok(())
    }
}

fn out_of(field: &str, x: f64, range: &Range, why: &str) -> Error {
    Error::invalid(field, format!("is {x}, outside this task's scenes: {} to {}{why}", range.min, range.max))
}

/// The named members of the distributions: the paper's scenes, exactly as the paper has them,
/// and the scenario beside them. `friction` is the paper's friction scene; `mass-k` (k = 0 to 7)
/// the paper's mass layout in configuration k; `mass-near-k` (k = 0 to 3) the heavy box ahead.
pub fn named_scene(name: &str) -> Result<TaskConfig, Error> {
    let numbered = |prefix: &str, base: TaskConfig| -> Option<Result<TaskConfig, Error>> {
        let k: usize = name.strip_prefix(prefix)?.parse().ok()?;
        let count = base.configuration_count();
        Some(if k < count {
            base.only_configuration(k)
        } else {
            Err(Error::invalid("scene", format!("{name}: {prefix}0 to {prefix}{}", count - 1)))
        })
    };
    if name == "friction" {
        return Ok(TaskConfig::friction());
    }
    if let Some(r) = numbered("mass-near-", TaskConfig::mass_near()) {
        return r;
    }
    if let Some(r) = numbered("mass-", TaskConfig::mass()) {
        return r;
    }
    Err(Error::UnknownName { what: "scene", name: name.to_string() })
}

/// The names [`named_scene`] knows.
pub fn scene_names() -> Vec<String> {
    let mut names = vec!["friction".to_string()];
    names.extend((0..TaskConfig::mass().configuration_count()).map(|k| format!("mass-{k}")));
    names.extend((0..TaskConfig::mass_near().configuration_count()).map(|k| format!("mass-near-{k}")));
    names
}

impl crate::task::config::BoxSpec {
    /// The box's footprint at its start.
    pub fn footprint(&self) -> Footprint {
        Footprint {
            centre: self.start.pos(),
            angle: self.start.angle,
            half_x: self.size_x / 2.0,
            half_y: self.size_y / 2.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_scenes_are_members() {
        let friction = SceneDistribution::friction();
        let mass = SceneDistribution::mass();
        for name in scene_names() {
            let scene = named_scene(&name).unwrap();
            let d = if name == "friction" { &friction } else { &mass };
            d.check(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert_eq!(named_scene("friction").unwrap(), TaskConfig::friction());
        assert_eq!(named_scene("mass-3").unwrap(), TaskConfig::mass().only_configuration(3).unwrap());
        assert!(named_scene("mass-8").is_err() && named_scene("stairs").is_err());
    }

    #[test]
    fn drawn_scenes_are_members_and_cover_the_ranges() {
        for (task, d) in [
            (TaskConfig::friction(), SceneDistribution::friction()),
            (TaskConfig::mass(), SceneDistribution::mass()),
        ] {
            d.validate(&task).unwrap();
            let mut rng = SeededRng::seed_from_u64(3);
            let (mut vertical, mut horizontal, mut uniform_floors, mut below_rough) = (0, 0, 0, 0);
            let mut masses = vec![];
            for _ in 0..300 {
                let s = d.draw(&task, &mut rng).unwrap();
                d.check(&s).unwrap();
                s.validate().unwrap();
                if !s.floor.is_banded() {
                    uniform_floors += 1;
                } else {
                    if s.floor.split_x.is_some() {
                        vertical += 1;
                    } else {
                        horizontal += 1;
                    }
                    below_rough += (s.floor.mu_below > s.floor.mu_above) as usize;
                }
                masses.extend(s.boxes.iter().map(|b| b.mass));
            }
            let (lo, hi) = masses.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &m| (a.min(m), b.max(m)));
            assert!(
                lo < d.mass.min + 0.1 * (d.mass.max - d.mass.min)
                    && hi > d.mass.max - 0.1 * (d.mass.max - d.mass.min)
            );
            if d.uniform_share < 1.0 {
                assert!(
                    vertical > 80 && horizontal > 80 && uniform_floors > 10,
                    "{vertical} {horizontal} {uniform_floors}"
                );
                assert!(
                    below_rough > 60 && below_rough < vertical + horizontal - 60,
                    "either band is the rough one"
                );
            } else {
                assert_eq!(uniform_floors, 300);
            }
        }
    }

    #[test]
    fn the_same_seed_draws_the_same_scene() {
        let (task, d) = (TaskConfig::friction(), SceneDistribution::friction());
        assert_eq!(d.draw_seeded(&task, 9).unwrap(), d.draw_seeded(&task, 9).unwrap());
        assert_ne!(d.draw_seeded(&task, 9).unwrap(), d.draw_seeded(&task, 10).unwrap());
    }

    #[test]
    fn named_members_are_drawn_in_their_share_and_leave_the_rest_alone() {
        let task = TaskConfig::friction();
        let plain = SceneDistribution::friction();
        let mut d = SceneDistribution { named: vec!["friction".into()], ..plain.clone() };
        // Named scenes listed but a share of 0 draw exactly what the plain distribution draws.
        d.validate(&task).unwrap();
        for seed in 0..20 {
            assert_eq!(d.draw_seeded(&task, seed).unwrap(), plain.draw_seeded(&task, seed).unwrap());
        }
        d.named_share = 0.3;
        d.named_noise = 0.2;
        d.validate(&task).unwrap();
        let paper = TaskConfig::friction();
        let starts =
            |c: &TaskConfig| (c.goal, c.robot_start, c.boxes.iter().map(|b| b.start).collect::<Vec<_>>());
        let (mut floors, mut masses) = (vec![], vec![]);
        for seed in 0..400 {
            let s = d.draw_seeded(&task, seed).unwrap();
            d.check(&s).unwrap();
            if starts(&s) == starts(&paper) {
                assert_eq!((s.layout.clone(), s.start_noise), (Layout::Fixed, 0.2));
                floors.push(s.floor);
                masses.push(s.boxes[0].mass);
            }
        }
        let named = floors.len();
        assert!((90..=150).contains(&named), "{named} of 400 draws named, for a share of 0.3");
        // The paper's layout with drawn physics: either band the rough one, masses over the range.
        let below = floors.iter().filter(|f| f.is_banded() && f.mu_below > f.mu_above).count();
        let above = floors.iter().filter(|f| f.is_banded() && f.mu_below < f.mu_above).count();
        assert!(below > 20 && above > 20, "{below} {above}");
        let (lo, hi) = masses.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &m| (a.min(m), b.max(m)));
        assert!(lo < 7.0 && hi > 18.0, "{lo} {hi}");
        // Or its own physics.
        let own = SceneDistribution { named_physics: NamedPhysics::Own, named_share: 1.0, ..d.clone() };
        let s = own.draw_seeded(&task, 3).unwrap();
        assert_eq!((s.floor, s.boxes.clone()), (paper.floor, paper.boxes.clone()));
        assert_eq!(d.without_named(), plain);
        type Mutation = Box<dyn Fn(&mut SceneDistribution)>;
        let cases: Vec<(Mutation, &str)> = vec![
            (Box::new(|d| d.named = vec!["stairs".into()]), "scene"),
            (Box::new(|d| d.named = vec!["mass-2".into()]), "scenes.named"),
            (Box::new(|d| d.named.clear()), "scenes.named"),
            (Box::new(|d| d.named_share = f64::NAN), "scenes.named_share"),
            (Box::new(|d| d.named_noise = 2.0), "scenes.named_noise"),
        ];
        for (mutate, field) in cases {
            let mut bad = d.clone();
            mutate(&mut bad);
            let e = bad.validate(&task).unwrap_err();
            assert!(e.to_string().contains(field), "{field}: {e}");
        }
        let mass =
            SceneDistribution { named: vec!["mass-3".into()], named_share: 1.0, ..SceneDistribution::mass() };
        let s = mass.draw_seeded(&TaskConfig::mass(), 5).unwrap();
        let three = TaskConfig::mass().only_configuration(3).unwrap();
        let at = |c: &TaskConfig| c.boxes.iter().map(|b| b.start).collect::<Vec<_>>();
        assert_eq!((at(&s), s.robot_start, s.goal), (at(&three), three.robot_start, three.goal));
        mass.check(&s).unwrap();
    }

    #[test]
    fn detour_draws_are_members_where_a_detour_pays_in_their_share_and_leave_the_rest_alone() {
        let task = TaskConfig::friction();
        let plain = SceneDistribution::friction();
        let pays = |s: &TaskConfig, gain: f64| {
            let fp = s.boxes[0].footprint();
            slippery_band_reaches_goal(s, &fp) && straight_energy(s, &fp) >= gain * energy_to_go(s, &[fp])
        };
        // A gain without a share draws exactly the plain scenes, and a plain distribution's JSON
        // (inside every physics-aware policy file) has no detour keys.
        let unused = SceneDistribution { detour_gain: 2.0, ..plain.clone() };
        for seed in 0..20 {
            assert_eq!(unused.draw_seeded(&task, seed).unwrap(), plain.draw_seeded(&task, seed).unwrap());
        }
        assert!(!serde_json::to_string(&plain).unwrap().contains("detour"));
        for gain in [1.2, 1.6] {
            let d = SceneDistribution { detour_share: 1.0, detour_gain: gain, ..plain.clone() };
            d.validate(&task).unwrap();
            let mut rng = SeededRng::seed_from_u64(8);
            let (mut vertical, mut below_rough) = (0, 0);
            for _ in 0..40 {
                let s = d.draw(&task, &mut rng).unwrap();
                d.check(&s).unwrap();
                assert!(pays(&s, gain), "a detour draw where no detour pays {gain}x: {:?}", s.floor);
                vertical += s.floor.split_x.is_some() as usize;
                below_rough += (s.floor.mu_below > s.floor.mu_above) as usize;
            }
            assert!(
                (8..=32).contains(&vertical) && (8..=32).contains(&below_rough),
                "{vertical} {below_rough}"
            );
        }
        // In their share: the plain draws pay that much in about 1 scene in 50.
        let half = SceneDistribution { detour_share: 0.5, ..plain.clone() };
        let n = (0..200).filter(|&seed| pays(&half.draw_seeded(&task, seed).unwrap(), DETOUR_GAIN)).count();
        let few =
            (0..200).filter(|&seed| pays(&plain.draw_seeded(&task, seed).unwrap(), DETOUR_GAIN)).count();
        assert!(
            (75..=130).contains(&n) && few < 15,
            "{n} of 200 detour draws at a share of 0.5, {few} plain"
        );
        for (bad, field) in [
            (SceneDistribution { detour_share: 1.5, ..plain.clone() }, "scenes.detour_share"),
            (SceneDistribution { detour_share: f64::NAN, ..plain.clone() }, "scenes.detour_share"),
            (SceneDistribution { detour_gain: 0.5, ..plain.clone() }, "scenes.detour_gain"),
        ] {
            let e = bad.validate(&task).unwrap_err().to_string();
            assert!(e.contains(field), "{field}: {e}");
        }
        let mass = SceneDistribution { detour_share: 0.2, ..SceneDistribution::mass() };
        let e = mass.validate(&TaskConfig::mass()).unwrap_err().to_string();
        assert!(e.contains("scenes.detour_share") && e.contains("goal region"), "{e}");
        // A gain no scene can reach is refused in words, not a hang.
        let never = SceneDistribution { detour_share: 1.0, detour_gain: 10.0, ..plain.clone() };
        let e = never.draw_seeded(&task, 1).unwrap_err().to_string();
        assert!(e.contains("scenes.detour_gain"), "{e}");
    }

    #[test]
    fn bad_distributions_and_scenes_are_named() {
        let task = TaskConfig::friction();
        type Mutation = Box<dyn Fn(&mut SceneDistribution)>;
        let cases: Vec<(Mutation, &str)> = vec![
            (Box::new(|d| d.mu = Range::new(0.8, 0.2)), "scenes.mu"),
            (Box::new(|d| d.mu.min = f64::NAN), "scenes.mu.min"),
            (Box::new(|d| d.mass.min = -5.0), "scenes.mass.min"),
            (Box::new(|d| d.mass.max = 80.0), "scenes.mass"),
            (Box::new(|d| d.line_margin = 3.0), "scenes.line_margin"),
            (Box::new(|d| d.uniform_share = 1.5), "scenes.uniform_share"),
            (Box::new(|d| d.goal = SceneDistribution::mass().goal), "scenes.goal"),
        ];
        for (mutate, field) in cases {
            let mut d = SceneDistribution::friction();
            mutate(&mut d);
            match d.validate(&task) {
                Err(Error::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let d = SceneDistribution::friction();
        let mut s = TaskConfig::friction();
        s.floor.mu_above = 2.0;
        assert!(d.check(&s).unwrap_err().to_string().contains("floor.mu_above"));
        let mut s = TaskConfig::friction();
        s.floor.split_y = 2.5;
        assert!(d.check(&s).unwrap_err().to_string().contains("floor.split_y"));
        let mut s = TaskConfig::friction();
        s.boxes[0].start.x = -2.8;
        assert!(d.check(&s).unwrap_err().to_string().contains("boxes[0].start"));
        let mass = SceneDistribution::mass();
        let mut s = TaskConfig::mass().only_configuration(0).unwrap();
        s.boxes[0].mass = 90.0;
        s.boxes[1].mass = 95.0;
        assert!(mass.check(&s).unwrap_err().to_string().contains("no box can be pushed"));
        let mut s = TaskConfig::mass().only_configuration(0).unwrap();
        s.floor = Floor { mu_below: 0.4, mu_above: 0.6, ..Floor::two_band() };
        assert!(mass.check(&s).unwrap_err().to_string().contains("one mu"));
    }
}
