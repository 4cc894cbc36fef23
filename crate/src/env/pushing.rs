//! The Gymnasium-style env shared by both tasks (after Gymnasium's `cartpole.py` docstring).
//!
//! [`Env`]'s documentation gives its spaces, rewards, start and end, as Gymnasium's envs do.
//!
//! A step runs in the phases of Gymnasium's `step`: the physics and what it measured
//! ([`Env::measure`]), success, the reward ([`Env::reward`]), then the observation, the recorder and
//! the digest ([`Env::record`]).

use rand_xoshiro::rand_core::{Rng, SeedableRng};

use crate::env::info::{Info, RewardCase, Step};
use crate::env::recorder::Recorder;
use crate::error::Error;
use crate::math::{uniform, DVec2, Fnv1a, SeededRng};
use crate::sim::Action;
use crate::sim::{Footprint, Pose};
use crate::sim::{Scene, World, MAX_BOXES};
use crate::task::BudgetRule;
use crate::task::{
    box_energy_to_go, boxes_within, distance_to_go, distance_to_work, energy_to_go, region_to_go_and_descent,
};
use crate::task::{footprint_travel, pushing_energy, CostVariant, Normaliser, StepEnergy};
use crate::task::{Goal, Layout, ObservationFrame, RewardRule, TaskConfig};

/// The components of the scene observation, part by part (see the module docs).
const ROBOT_PART: [&str; 6] = ["x", "y", "cos", "sin", "speed", "turn_rate"];
const REGION_PART: [&str; 4] = ["x", "y", "half_width", "half_height"];
const CIRCLE_PART: [&str; 3] = ["x", "y", "radius"];
const FLOOR_PART: [&str; 5] = ["normal_x", "normal_y", "robot_side", "mu_slippery", "mu_rough"];
const BUDGET_PART: [&str; 3] = ["on", "factor", "slack"];
const BOX_REGION_PART: [&str; 10] = ["x", "y", "cos", "sin", "mass", "side", "mu", "goal_x", "goal_y", "fit"];
const BOX_CIRCLE_PART: [&str; 9] = ["x", "y", "cos", "sin", "mass", "side", "mu", "to_edge", "fit"];
const DESCENT_PART: [&str; 2] = ["descent_x", "descent_y"];
/// The budget and the box components of `scene-no-mass`: those of `scene` less each one that
/// tells a mass (the mass itself, and what is over a least energy still needed, which the masses
/// set), and what the robot felt: the energy spent so far (kJ) and the last step's (J). The
/// budget left is not among them: a budget drawn as a factor of the scene's least energy puts
/// the masses into its joules.
const NO_MASS_BUDGET_PART: [&str; 4] = ["on", "factor", "spent_kj", "step_energy"];
const NO_MASS_BOX_REGION_PART: [&str; 8] = ["x", "y", "cos", "sin", "side", "mu", "goal_x", "goal_y"];
const NO_MASS_BOX_CIRCLE_PART: [&str; 7] = ["x", "y", "cos", "sin", "side", "mu", "to_edge"];

/// The frames of a `scene-no-mass` observation: this step's and the three before it (0.4 s of
/// the robot's motion and of the energy each step cost, from which a box's mass shows).
pub const NO_MASS_FRAMES: usize = 4;

/// The step (m) of the finite differences that give a box's direction of steepest descent.
const DESCENT_STEP: f64 = 1e-3;

/// The most components one frame of a scene observation has (`scene-descent` with a goal region
/// and [`MAX_BOXES`] boxes).
const SCENE_OBS_MAX: usize = 18 + 12 * MAX_BOXES;

/// Budget ratios in the observation are clipped to [0, this] (and are this without a budget).
pub const BUDGET_RATIO_CAP: f64 = 4.0;

/// One env of a task: Gymnasium's `reset` and `step` over a planar rapier world.
///
/// ## Action Space
/// Discrete(4), the paper's: 0 forward (both wheels at half their limit, about 0.53 m/s), 1 turn
/// left and 2 turn right in place (about 1.42 rad/s), 3 stop. One action lasts `action_dt` (0.1 s)
/// of `substeps` physics steps.
///
/// ## Observation Space
/// f32, by the task's [`ObservationFrame`] ([`Env::observation_names`] names every component):
/// * `world` (the paper's, 4 + 4n): `[robot x, y, cos, sin]` then `[x, y, cos, sin]` of each box,
///   lightest first. No velocities, masses or friction.
/// * `robot` (4 + 4n): the goal circle's centre in the robot's frame and the robot's heading from
///   its start heading, then each box's centre and angle in the robot's frame.
/// * `scene` (drawn scenes; 18 + 10 for one box in a goal region, 17 + 9n for a circle):
///   - `robot`: x, y, cos, sin in the world (the room is fixed, so this places the walls), forward
///     speed (m/s) and turn rate (rad/s) as wheel odometry gives them;
///   - `goal`: a region's centre in the robot's frame and its half width and height; or a
///     circle's centre in the robot's frame and its radius;
///   - `floor`: the band line's normal pointing from the slippery band to the rough one (robot's
///     frame; zero on a floor of one mu), the robot's signed distance from the line along it, the
///     slippery and the rough mu;
///   - `budget`: 1 with an energy budget (else 0), the budget over the scene's least energy at the
///     start, and the budget left over the least energy still needed from here (both clipped to
///     [0, 4]; 4 without a budget);
///   - per box, lightest first: its centre (robot's frame), the cos and sin of its angle from the
///     robot's heading, its mass (kg), its signed distance from the band line (as the robot's), the
///     mean mu under its footprint, then for a region the vector from its centre to the region's
///     nearest point (robot's frame), for a circle its distance to the circle's edge, and the budget
///     left over its own least energy still needed (clipped to [0, 4]).
/// * `scene-descent` (18 + 12 for one box in a goal region, 17 + 11n for a circle): `scene`, and
///   after each box's components the unit vector (robot's frame) of steepest descent of its least
///   energy still needed (zero once it needs none): the way to push it that costs least from where
///   it is, which across friction bands is not the way to the goal.
/// * `scene-no-mass` (4 frames of 19 + 8 for one box in a goal region, 18 + 7n for a circle): the
///   masses withheld. A frame is `scene` without each box's mass and budget ratio, the budget
///   part being 1 with a budget (else 0), the budget over the scene's least energy at the start
///   (as `scene`'s: the factor a budget rule of factors draws, which no mass sets; a budget in
///   joules is over a least energy the masses set), the pushing energy spent so far (kJ) and
///   that of the last step (J); boxes come in the scene's order, not lightest first. The frame
///   of this step comes first, then those of the [`NO_MASS_FRAMES`] - 1 steps before (copies of
///   the first at the start), so that the mass of a pushed box shows in how the robot slows and
///   what each step costs.
///
/// ## Rewards
/// The paper's equations ([`RewardRule`]), the terms by name in [`Info`]: friction, R = 10 on
/// success, -10 on a collision step, `push c(t)` on a step that pushes the box, -1 otherwise; mass,
/// `R (1 - c(tau))` on success, -10 on a collision step, 0 otherwise. Plus the optional shaping
/// terms `k (distance to go before - after)` and `k_r (robot's distance to its work before -
/// after)` (`task::distance_to_work`: box 0, or the nearest box whose least energy fits the budget);
/// with a budget, the energy shaping (the energy a step wastes, priced by the budget's
/// tightness: `TaskConfig::energy_shaping`) and `over_budget_reward` on the step that spends more
/// than the budget.
///
/// ## Starting State
/// The task's layout: fixed starts, turned configurations, or a scene drawn from a distribution
/// ([`crate::task`]); then each start moved by up to `start_noise`.
///
/// ## Episode End
/// Terminated on success (box 0's centre in the region; exactly one box centre out of the
/// circle), after more than `max_collisions` collision steps, or on spending more than the energy
/// budget; truncated after `max_steps` actions.
///
pub struct Env {
    /// The task as given (a drawn layout draws `cfg` from it at every reset).
    task: TaskConfig,
    /// The scene of the current episode.
    cfg: TaskConfig,
    scene: Scene,
    world: Option<World>,
    normaliser: Normaliser,
    rng: SeededRng,
    order: Vec<usize>,
    obs: Vec<f32>,
    steps: u32,
    collisions: u32,
    over: bool,
    episode_energy: StepEnergy,
    recorder: Recorder,
    digest: Fnv1a,
    heaviest: usize,
    configuration: usize,
    /// The heading of the robot's start (before start noise), for the robot-frame observation.
    start_heading: f64,
    /// The episode's energy budget (J).
    budget: Option<f64>,
    /// The scene's least energy at the start (J), and each box's.
    least: f64,
    box_least: [f64; MAX_BOXES],
    /// The least energy still needed from where the boxes are now (J), and each box's: kept up to
    /// date after every step that moves a box while an episode has a budget (its observation and
    /// shaping read them) or a caller asked to keep them (`keep_energy_to_go`), else marked stale
    /// and solved only when asked for (`energy_to_go`).
    /// Solving them every step was a fifth of a grid cell's training (`perf record`).
    to_go: f64,
    box_to_go: [f64; MAX_BOXES],
    to_go_stale: bool,
    /// Solve them after every such step whatever the budget (`keep_energy_to_go`, or the
    /// `scene-descent` observation, which reads each box's direction of steepest descent).
    keep_to_go: bool,
    /// Each box's direction of steepest descent of its least energy still needed (world frame,
    /// unit or zero), solved with it in the `scene-descent` observation.
    box_descent: [DVec2; MAX_BOXES],
    /// The pushing energy of the last step (J; 0 at the start), which `scene-no-mass` observes.
    last_pushing: f64,
}

impl Env {
    /// An env of a validated task with a cost variant.
    pub fn new(task: TaskConfig, variant: CostVariant) -> Result<Env, Error> {
        task.validate()?;
        let cfg = match &task.layout {
            Layout::Drawn { scenes } => scenes.draw_seeded(&task, 0)?,
            _ => task.clone(),
        };
        let normaliser = Normaliser::new(variant, task.fixed_bounds);
        let mut env = Env {
            obs: vec![0.0; observation_size(&cfg)],
            scene: cfg.scene(),
            order: cfg.observation_order(),
            heaviest: 0,
            cfg,
            task,
            world: None,
            normaliser,
            rng: SeededRng::seed_from_u64(0),
            steps: 0,
            collisions: 0,
            over: true,
            episode_energy: StepEnergy::default(),
            recorder: Recorder::default(),
            digest: Fnv1a::default(),
            configuration: 0,
            start_heading: 0.0,
            budget: None,
            least: f64::NAN,
            box_least: [f64::NAN; MAX_BOXES],
            to_go: f64::NAN,
            box_to_go: [f64::NAN; MAX_BOXES],
            to_go_stale: false,
            keep_to_go: false,
            box_descent: [DVec2::ZERO; MAX_BOXES],
            last_pushing: 0.0,
        };
        env.keep_to_go = env.cfg.observation == ObservationFrame::SceneDescent;
        env.heaviest = *env.order.last().unwrap_or(&0);
        Ok(env)
    }

    /// An env of a task by name (`friction`, `mass`, `mass-near`) with its defaults.
    pub fn named(task: &str, variant: CostVariant) -> Result<Env, Error> {
        Env::new(TaskConfig::named(task)?, variant)
    }

    /// The scene of the current episode (of a drawn layout: the scene drawn at the last reset).
    pub fn config(&self) -> &TaskConfig {
        &self.cfg
    }

    /// The task as given (with its drawn layout, if it has one).
    pub fn task(&self) -> &TaskConfig {
        &self.task
    }

    /// Length of the observation vector.
    pub fn observation_size(&self) -> usize {
        self.obs.len()
    }

    /// The names of the observation's components, in order (what a policy file records).
    pub fn observation_names(&self) -> Vec<String> {
        observation_names(&self.cfg)
    }

    /// Number of discrete actions.
    pub fn action_count(&self) -> usize {
        Action::COUNT
    }

    /// The cost normaliser (the trainer saves it).
    pub fn normaliser(&self) -> &Normaliser {
        &self.normaliser
    }

    /// Restores a saved normaliser; it must be valid and of this env's cost variant.
    pub fn set_normaliser(&mut self, n: Normaliser) -> Result<(), Error> {
        n.validate()?;
        if n.variant != self.normaliser.variant {
            return Err(Error::invalid(
                "normaliser.variant",
                format!("is {} but the env uses {}", n.variant.name(), self.normaliser.variant.name()),
            ));
        }
        self.normaliser = n;
        Ok(())
    }

    /// Sets the energy budget rule, for this episode (a factor counts the least energy at its
    /// start) and the next ones. Invalid rules are refused, naming the field.
    pub fn set_budget(&mut self, rule: BudgetRule) -> Result<(), Error> {
        rule.validate()?;
        self.task.budget = rule;
        self.cfg.budget = rule;
        if self.world.is_some() {
            self.budget = rule.joules(self.least, &mut self.rng);
            self.recorder.summary.budget = self.budget;
            // An episode without a budget lets the energy to go go stale; one with a budget reads
            // it in its observation and shaping from this step on.
            if self.budget.is_some() && self.to_go_stale {
                self.update_to_go();
            }
            self.write_obs();
            if self.steps == 0 {
                self.fill_history();
            }
        }
        Ok(())
    }

    /// The energy budget of the current episode (J), if it has one.
    pub fn budget(&self) -> Option<f64> {
        self.budget
    }

    /// The scene's least pushing energy at the start of the episode (J; NaN before a reset).
    pub fn least_energy(&self) -> f64 {
        self.least
    }

    /// Each box's least energy at the start of the episode (J, config order; see
    /// [`box_energy_to_go`]).
    pub fn box_least_energies(&self) -> &[f64] {
        &self.box_least[..self.cfg.boxes.len()]
    }

    /// The world (after the first reset).
    pub fn world(&self) -> Option<&World> {
        self.world.as_ref()
    }

    /// The world, mutably (tests and demos that poke it).
    pub fn world_mut(&mut self) -> Option<&mut World> {
        self.world.as_mut()
    }

    /// The current observation.
    pub fn obs(&self) -> &[f32] {
        &self.obs
    }

    /// The least pushing energy still needed to reach the goal from where the boxes are (J; 0
    /// before the first reset): see [`crate::task::energy_to_go`].
    pub fn energy_to_go(&self) -> f64 {
        match &self.world {
            Some(w) if self.to_go_stale => scene_to_go(&self.cfg, w, None).0,
            Some(_) => self.to_go,
            None => 0.0,
        }
    }

    /// Keeps [`Env::energy_to_go`] solved after every step that moves a box, for a caller that
    /// reads it every step (without it, an episode without a budget solves it when asked, each
    /// time it is asked).
    pub fn keep_energy_to_go(&mut self) {
        self.keep_to_go = true;
        if self.to_go_stale {
            self.update_to_go();
        }
    }

    /// Recomputes the least energies still needed from where the boxes are.
    fn update_to_go(&mut self) {
        let Some(w) = &self.world else { return };
        let descent =
            (self.cfg.observation == ObservationFrame::SceneDescent).then_some(&mut self.box_descent);
        (self.to_go, self.box_to_go) = scene_to_go(&self.cfg, w, descent);
        self.to_go_stale = false;
    }

    /// The episode so far.
    pub fn recorder(&self) -> &Recorder {
        &self.recorder
    }

    /// FNV-1a digest of every observation since the last reset (the reset one included).
    pub fn digest(&self) -> u64 {
        self.digest.0
    }

    /// Is the episode over (or not started)?
    pub fn is_over(&self) -> bool {
        self.over
    }

    /// Starts an episode: a random configuration of the layout (or the fixed starts, or a drawn
    /// scene).
    pub fn reset(&mut self, seed: u64) -> Result<&[f32], Error> {
        self.reset_with(seed, None)
    }

    /// Starts an episode in a given configuration of a turned layout (`None`: drawn at random).
    pub fn reset_with(&mut self, seed: u64, configuration: Option<usize>) -> Result<&[f32], Error> {
        self.rng = SeededRng::seed_from_u64(seed);
        if let Layout::Drawn { scenes } = &self.task.layout {
            if let Some(i) = configuration {
                return Err(Error::invalid(
                    "configuration",
                    format!("{i} given, but a drawn layout has no numbered configurations"),
                ));
            }
            self.cfg = scenes.draw(&self.task, &mut self.rng)?;
            self.scene = self.cfg.scene();
            self.order = self.cfg.observation_order();
            self.heaviest = *self.order.last().unwrap_or(&0);
        }
        let count = self.cfg.configuration_count();
        let (index, (robot, mut boxes)) = match (&self.cfg.layout, configuration) {
            (Layout::RandomTurn, None) => {
                let heading = (uniform(&mut self.rng) * 2.0 - 1.0) * core::f64::consts::PI;
                let swap = self.rng.next_u64() & 1 == 1;
                (usize::MAX, self.cfg.turned_starts(heading, swap))
            }
            (Layout::RandomTurn, Some(i)) => {
                return Err(Error::invalid(
                    "configuration",
                    format!("{i} given, but a random layout has no numbered configurations"),
                ))
            }
            (_, Some(i)) => (i, self.cfg.configuration(i)?),
            (_, None) => {
                let i = (uniform(&mut self.rng) * count as f64) as usize;
                let i = i.min(count - 1);
                (i, self.cfg.configuration(i)?)
            }
        };
        let index = if matches!(self.task.layout, Layout::Drawn { .. }) { usize::MAX } else { index };
        self.start_heading = robot.angle;
        let mut robot = robot;
        let noise = self.cfg.start_noise;
        if noise > 0.0 {
            for _ in 0..64 {
                let mut jitter = |p: &Pose| Pose {
                    x: p.x + noise * (2.0 * uniform(&mut self.rng) - 1.0),
                    y: p.y + noise * (2.0 * uniform(&mut self.rng) - 1.0),
                    angle: p.angle + noise * (2.0 * uniform(&mut self.rng) - 1.0),
                };
                let r = jitter(&robot);
                let b: Vec<Pose> = boxes.iter().map(&mut jitter).collect();
                if self.cfg.check_starts(&r, &b, 0.0).is_ok() {
                    robot = r;
                    boxes = b;
                    break;
                }
            }
        }
        let n = boxes.len();
        self.world = Some(World::new(&self.scene, &robot, &boxes));
        self.update_to_go();
        self.least = self.to_go;
        self.box_least = self.box_to_go;
        self.budget = self.cfg.budget.joules(self.least, &mut self.rng);
        self.configuration = index;
        self.steps = 0;
        self.collisions = 0;
        self.over = false;
        self.episode_energy = StepEnergy::default();
        self.recorder.clear(n, self.cfg.max_steps as usize + 1);
        let s = &mut self.recorder.summary;
        s.configuration = index;
        s.alpha = f64::NAN;
        s.rough_path = if self.cfg.floor.is_banded() { 0.0 } else { f64::NAN };
        s.least_energy = self.least;
        s.budget = self.budget;
        self.last_pushing = 0.0;
        self.write_obs();
        self.fill_history();
        self.record_positions();
        self.digest = Fnv1a::default();
        self.digest.add_f32s(&self.obs);
        Ok(&self.obs)
    }

    /// `scene-no-mass`'s frames of the steps before the start: copies of its own.
    fn fill_history(&mut self) {
        if self.cfg.observation == ObservationFrame::SceneNoMass {
            let frame = self.obs.len() / NO_MASS_FRAMES;
            for k in 1..NO_MASS_FRAMES {
                self.obs.copy_within(..frame, k * frame);
            }
        }
    }

    /// `scene-no-mass`'s frames, each one step older (the oldest drops out), before a step
    /// writes its own.
    fn age_history(&mut self) {
        if self.cfg.observation == ObservationFrame::SceneNoMass {
            let frame = self.obs.len() / NO_MASS_FRAMES;
            self.obs.copy_within(..(NO_MASS_FRAMES - 1) * frame, frame);
        }
    }

    fn write_obs(&mut self) {
        let Some(w) = &self.world else { return };
        match self.cfg.observation {
            ObservationFrame::World => w.write_poses(&self.order, &mut self.obs),
            ObservationFrame::Robot => {
                w.write_poses(&self.order, &mut self.obs);
                self.turn_into_robot_frame();
            }
            ObservationFrame::Scene | ObservationFrame::SceneDescent | ObservationFrame::SceneNoMass => {
                self.write_scene_obs()
            }
        }
    }

    /// The world poses of the observation turned into the robot frame (f32 throughout, as the
    /// world poses are).
    fn turn_into_robot_frame(&mut self) {
        let (rx, ry, c, s) = (self.obs[0], self.obs[1], self.obs[2], self.obs[3]);
        let local = |x: f32, y: f32| {
            let (dx, dy) = (x - rx, y - ry);
            (c * dx + s * dy, -s * dx + c * dy)
        };
        let (c0, s0) = (libm::cos(self.start_heading) as f32, libm::sin(self.start_heading) as f32);
        // The reference point: the goal circle's centre (the robot's start unless moved).
        let centre = self.cfg.circle_centre();
        let (sx, sy) = local(centre.x as f32, centre.y as f32);
        self.obs[..4].copy_from_slice(&[sx, sy, c * c0 + s * s0, s * c0 - c * s0]);
        for k in 1..self.obs.len() / 4 {
            let b = &mut self.obs[4 * k..4 * k + 4];
            let (x, y) = local(b[0], b[1]);
            let (bc, bs) = (b[2], b[3]);
            b.copy_from_slice(&[x, y, bc * c + bs * s, bs * c - bc * s]);
        }
    }

    /// The scene observation (the module docs list it).
    fn write_scene_obs(&mut self) {
        let Some(w) = &self.world else { return };
        let cfg = &self.cfg;
        let (rp, heading) = w.robot_pose();
        let (c, s) = (libm::cos(heading), libm::sin(heading));
        let turn = |v: DVec2| DVec2::new(c * v.x + s * v.y, -s * v.x + c * v.y);
        let local = |p: DVec2| turn(p - rp);
        let (vel, omega) = w.robot_velocity();
        let mut out = [0.0f64; SCENE_OBS_MAX];
        let mut k = 0;
        let mut put = |x: f64| {
            out[k] = x;
            k += 1;
        };
        for x in [rp.x, rp.y, c, s, vel.dot(DVec2::new(c, s)), omega] {
            put(x);
        }
        match cfg.goal {
            Goal::Region { region } => {
                let centre =
                    DVec2::new(0.5 * (region.x_min + region.x_max), 0.5 * (region.y_min + region.y_max));
                let g = local(centre);
                for x in [g.x, g.y, 0.5 * (region.x_max - region.x_min), 0.5 * (region.y_max - region.y_min)]
                {
                    put(x);
                }
            }
            Goal::LeaveCircle { radius, .. } => {
                let g = local(cfg.circle_centre());
                for x in [g.x, g.y, radius] {
                    put(x);
                }
            }
        }
        let floor = &cfg.floor;
        let (n, _) = floor.line();
        let (lo, hi) = floor.mu_range();
        // The normal from the slippery band to the rough one, and distances along it.
        let sign = if !floor.is_banded() {
            0.0
        } else if floor.mu_below <= floor.mu_above {
            1.0
        } else {
            -1.0
        };
        let nl = turn(n * sign);
        for x in [nl.x, nl.y, sign * floor.side(rp), lo, hi] {
            put(x);
        }
        let cap = BUDGET_RATIO_CAP;
        let ratio = |joules: f64, of: f64| if of > 1e-9 { (joules / of).clamp(0.0, cap) } else { cap };
        let left = self.budget.map(|b| b - self.episode_energy.pushing);
        let no_mass = cfg.observation == ObservationFrame::SceneNoMass;
        match (self.budget, left) {
            _ if no_mass => {
                let (on, factor) = self.budget.map_or((0.0, cap), |b| (1.0, ratio(b, self.least)));
                for x in [on, factor, 1e-3 * self.episode_energy.pushing, self.last_pushing] {
                    put(x);
                }
            }
            (Some(b), Some(l)) => {
                for x in [1.0, ratio(b, self.least), ratio(l, self.to_go)] {
                    put(x);
                }
            }
            _ => {
                for x in [0.0, cap, cap] {
                    put(x);
                }
            }
        }
        let scene_order: [usize; MAX_BOXES] = core::array::from_fn(|i| i);
        let order = if no_mass { &scene_order[..cfg.boxes.len()] } else { &self.order[..] };
        for &i in order {
            let (p, a) = w.box_pose(i);
            let fp = w.footprint(i);
            let q = local(p);
            let rel = a - heading;
            for x in [q.x, q.y, libm::cos(rel), libm::sin(rel)] {
                put(x);
            }
            if !no_mass {
                put(cfg.boxes[i].mass);
            }
            put(sign * floor.side(p));
            put(floor.mean_mu(&fp));
            match cfg.goal {
                Goal::Region { region } => {
                    let near = DVec2::new(
                        p.x.clamp(region.x_min, region.x_max),
                        p.y.clamp(region.y_min, region.y_max),
                    );
                    let g = turn(near - p);
                    put(g.x);
                    put(g.y);
                }
                Goal::LeaveCircle { radius, .. } => put(radius - (p - cfg.circle_centre()).length()),
            }
            if !no_mass {
                put(left.map_or(cap, |l| ratio(l, self.box_to_go[i])));
            }
            if cfg.observation == ObservationFrame::SceneDescent {
                let d = turn(self.box_descent[i]);
                put(d.x);
                put(d.y);
            }
        }
        for (o, x) in self.obs.iter_mut().zip(&out[..k]) {
            *o = *x as f32;
        }
    }

    /// The boxes the approach shaping leads to: those whose least energy at the start fits the
    /// episode's budget (all without one), so that where the budget fits only the lighter box's,
    /// the heavy box standing nearer does not draw the robot to it.
    fn work_boxes(&self) -> u32 {
        boxes_within(&self.box_least[..self.cfg.boxes.len()], self.budget)
    }

    fn record_positions(&mut self) {
        let Some(w) = &self.world else { return };
        let (r, _) = w.robot_pose();
        self.recorder.robot_path.push([r.x as f32, r.y as f32]);
        for i in 0..w.box_count() {
            let (p, _) = w.box_pose(i);
            self.recorder.box_paths[i].push([p.x as f32, p.y as f32]);
        }
    }

    /// Takes one action (an index of [`Action`]).
    pub fn step(&mut self, action: i64) -> Result<Step<'_>, Error> {
        let action = Action::from_index(action)?;
        if self.world.is_none() {
            return Err(Error::NotReset);
        }
        if self.over {
            return Err(Error::EpisodeOver);
        }
        let candidates = self.work_boxes();
        let m = self.measure(action, candidates);
        // The energy to go before the step, read only by the budget's shaping, so never stale
        // when read.
        let to_go_before = self.to_go;
        if m.moved {
            if self.budget.is_some() || self.keep_to_go {
                self.update_to_go();
            } else {
                self.to_go_stale = true;
            }
        }
        self.steps += 1;
        if m.collision {
            self.collisions += 1;
        }
        self.episode_energy.pushing += m.energy.pushing;
        self.episode_energy.exact += m.energy.exact;
        self.episode_energy.robot += m.energy.robot;
        let over_budget = self.budget.is_some_and(|b| self.episode_energy.pushing > b);
        let (reached, pushed_out) = self.success();
        let success = reached && !over_budget;
        let r = self.reward(&m, success, over_budget);
        let world = self.world.as_ref().expect("checked above");
        let (fps, n) = footprints(world);
        let mut shaping = 0.0;
        if self.cfg.shaping > 0.0 {
            shaping += self.cfg.shaping * (m.to_go_before - distance_to_go(&self.cfg, &fps[..n]));
        }
        if self.cfg.approach_shaping > 0.0 {
            let robot = world.robot_pose().0;
            let after = distance_to_work(&self.cfg, robot, &fps[..n], candidates);
            shaping += self.cfg.approach_shaping * (m.work_before - after);
        }
        if let (Some(b), true) = (self.budget, self.cfg.energy_shaping > 0.0 && self.least > 1e-9) {
            let w = self.cfg.energy_shaping / (b / self.least - 0.9).max(0.1);
            let waste = m.energy.pushing + self.to_go.min(1e6) - to_go_before.min(1e6);
            // Bounded by the over-budget reward: where the least energy is tiny (a box at the
            // region's edge) the waste over it is not, and one step's -8e6 (measured in a
            // training) swamped PPO's reward scale for the rest of the run.
            let bound = self.cfg.over_budget_reward.abs();
            shaping -= (w * waste / self.least).clamp(-bound, bound);
        }
        let collided_out = self.collisions > self.cfg.max_collisions;
        let terminated = success || collided_out || over_budget;
        let truncated = !terminated && self.steps >= self.cfg.max_steps;
        self.over = terminated || truncated;
        self.last_pushing = m.energy.pushing;
        self.record(&r, success, collided_out, if success { pushed_out } else { None });
        self.recorder.summary.over_budget = over_budget;
        let info = Info {
            step: self.steps,
            pushing_energy: m.energy.pushing,
            exact_work: m.energy.exact,
            robot_energy: m.energy.robot,
            step_cost: r.step_cost,
            episode_cost: r.episode_cost,
            pushing: m.pushing,
            collision: m.collision,
            collisions: self.collisions,
            success,
            over_budget,
            case: r.case,
            shaping,
        };
        Ok(Step {
            obs: &self.obs,
            reward: r.reward + shaping,
            cost: r.step_cost,
            terminated,
            truncated,
            info,
        })
    }

    /// Phase 1: steps the physics and measures the step: the energies, whether the robot pushed a
    /// box, whether it was a collision step, and the box paths (on the slippery band by the share
    /// of the footprint there, averaged over the step's two ends).
    fn measure(&mut self, action: Action, candidates: u32) -> Measured {
        let cfg = &self.cfg;
        let world = self.world.as_mut().expect("stepped after reset");
        let n = world.box_count();
        let mut start_fp =
            [Footprint { centre: DVec2::ZERO, angle: 0.0, half_x: 0.0, half_y: 0.0 }; MAX_BOXES];
        for (i, fp) in start_fp.iter_mut().enumerate().take(n) {
            *fp = world.footprint(i);
        }
        let to_go_before = if cfg.shaping > 0.0 { distance_to_go(cfg, &start_fp[..n]) } else { 0.0 };
        let work_before = if cfg.approach_shaping > 0.0 {
            distance_to_work(cfg, world.robot_pose().0, &start_fp[..n], candidates)
        } else {
            0.0
        };
        let phys = world.step(cfg.robot.command(action), cfg.substeps);
        let mut energy = StepEnergy { robot: phys.robot_work, ..StepEnergy::default() };
        let mut pushing = false;
        let mut moved = false;
        let mut box_collision = false;
        for (i, (start, b)) in start_fp.iter().zip(&cfg.boxes).enumerate().take(n) {
            let st = world.box_steps()[i];
            let end = world.footprint(i);
            let dx = (end.centre - start.centre).length();
            if dx > 0.0 || st.rotation != 0.0 {
                moved = true;
                // E(t) uses the area-weighted mu under the box, averaged over the step's two ends.
                let mu = 0.5 * (cfg.floor.mean_mu(start) + cfg.floor.mean_mu(&end));
                energy.pushing += pushing_energy(mu, b.mass, b.size_x, b.size_y, dx, st.rotation);
                let share = 0.5 * (cfg.floor.slippery_share(start) + cfg.floor.slippery_share(&end));
                self.recorder.slippery_length[i] += dx * share;
            }
            energy.exact += st.exact_work;
            pushing |=
                st.pushed && footprint_travel(b.size_x, b.size_y, dx, st.rotation) >= cfg.min_push_travel;
            box_collision |= st.hit_wall || st.hit_box;
            self.recorder.path_length[i] += dx;
        }
        let collision = phys.robot_hit || (cfg.box_contacts_collide && box_collision);
        Measured { energy, pushing, moved, collision, to_go_before, work_before }
    }

    /// Phase 2: has the goal been reached, and which box left the circle (leave-the-circle
    /// tasks)?
    fn success(&self) -> (bool, Option<usize>) {
        let world = self.world.as_ref().expect("stepped after reset");
        match self.cfg.goal {
            Goal::Region { region } => (region.contains(world.box_pose(0).0), None),
            Goal::LeaveCircle { radius, .. } => {
                let o = self.cfg.circle_centre();
                let mut outside = 0;
                let mut which = None;
                for i in 0..world.box_count() {
                    if (world.box_pose(i).0 - o).length() > radius {
                        outside += 1;
                        which = Some(i);
                    }
                }
                (outside == 1, if outside == 1 { which } else { None })
            }
        }
    }

    /// Phase 3: the reward of the paper's equations (or of spending more than the budget), and
    /// the costs c(t) and (on success) c(tau). Every step's energy enters the running bounds,
    /// whatever its case.
    fn reward(&mut self, m: &Measured, success: bool, over_budget: bool) -> Rewarded {
        let variant = self.normaliser.variant;
        let step_cost = self.normaliser.step_cost(variant.energy(&m.energy));
        let mut episode_cost = None;
        let (reward, case) = if over_budget {
            (self.cfg.over_budget_reward, RewardCase::OverBudget)
        } else if success {
            match self.cfg.reward {
                RewardRule::StepCost { success, .. } => (success, RewardCase::Success),
                RewardRule::EpisodeCost { success } => {
                    let c = self.normaliser.episode_cost(variant.energy(&self.episode_energy));
                    episode_cost = Some(c);
                    (success * (1.0 - c), RewardCase::Success)
                }
            }
        } else if m.collision {
            (self.cfg.collision_reward, RewardCase::Collision)
        } else {
            match self.cfg.reward {
                RewardRule::StepCost { push, idle, .. } => {
                    if m.pushing {
                        (push * step_cost, RewardCase::Push)
                    } else {
                        (idle, RewardCase::Idle)
                    }
                }
                RewardRule::EpisodeCost { .. } => (0.0, RewardCase::Idle),
            }
        };
        Rewarded { reward, case, step_cost, episode_cost }
    }

    /// Phase 4: the observation, the recorder's paths and summary, and the digest.
    fn record(&mut self, r: &Rewarded, success: bool, collided_out: bool, pushed_out: Option<usize>) {
        self.age_history();
        self.write_obs();
        self.record_positions();
        self.digest.add_f32s(&self.obs);
        let alpha = self.recorder.alpha(0);
        let rough = self.recorder.rough_length(0);
        let s = &mut self.recorder.summary;
        s.steps = self.steps;
        s.episode_return += r.reward;
        s.success = success;
        s.collided_out = collided_out;
        s.collisions = self.collisions;
        s.pushing_energy = self.episode_energy.pushing;
        s.exact_work = self.episode_energy.exact;
        s.robot_energy = self.episode_energy.robot;
        s.alpha = alpha;
        s.rough_path = rough;
        s.pushed_out = pushed_out;
        s.heavy_chosen = pushed_out.map(|i| i == self.heaviest);
        s.episode_cost = r.episode_cost;
    }
}

/// The length of a task's observation.
pub fn observation_size(cfg: &TaskConfig) -> usize {
    let n = cfg.boxes.len();
    match cfg.observation {
        ObservationFrame::World | ObservationFrame::Robot => 4 * (1 + n),
        ObservationFrame::Scene | ObservationFrame::SceneDescent => {
            let (goal, per_box) = match cfg.goal {
                Goal::Region { .. } => (REGION_PART.len(), BOX_REGION_PART.len()),
                Goal::LeaveCircle { .. } => (CIRCLE_PART.len(), BOX_CIRCLE_PART.len()),
            };
            let descent =
                if cfg.observation == ObservationFrame::SceneDescent { DESCENT_PART.len() } else { 0 };
            ROBOT_PART.len() + goal + FLOOR_PART.len() + BUDGET_PART.len() + n * (per_box + descent)
        }
        ObservationFrame::SceneNoMass => {
            let (goal, per_box) = match cfg.goal {
                Goal::Region { .. } => (REGION_PART.len(), NO_MASS_BOX_REGION_PART.len()),
                Goal::LeaveCircle { .. } => (CIRCLE_PART.len(), NO_MASS_BOX_CIRCLE_PART.len()),
            };
            NO_MASS_FRAMES
                * (ROBOT_PART.len() + goal + FLOOR_PART.len() + NO_MASS_BUDGET_PART.len() + n * per_box)
        }
    }
}

/// The names of a task's observation components, in order: `part.component`, boxes numbered by
/// observation slot (lightest first; in `scene-no-mass` the scene's order, each earlier frame's
/// names prefixed `t-k.`).
pub fn observation_names(cfg: &TaskConfig) -> Vec<String> {
    let n = cfg.boxes.len();
    let mut names = vec![];
    let mut part = |p: &str, cs: &[&str]| names.extend(cs.iter().map(|c| format!("{p}.{c}")));
    match cfg.observation {
        ObservationFrame::World | ObservationFrame::Robot => {
            part("robot", &["x", "y", "cos", "sin"]);
            for i in 0..n {
                part(&format!("box{i}"), &["x", "y", "cos", "sin"]);
            }
        }
        ObservationFrame::Scene | ObservationFrame::SceneDescent => {
            part("robot", &ROBOT_PART);
            let region = matches!(cfg.goal, Goal::Region { .. });
            part("goal", if region { &REGION_PART } else { &CIRCLE_PART });
            part("floor", &FLOOR_PART);
            part("budget", &BUDGET_PART);
            for i in 0..n {
                part(&format!("box{i}"), if region { &BOX_REGION_PART } else { &BOX_CIRCLE_PART });
                if cfg.observation == ObservationFrame::SceneDescent {
                    part(&format!("box{i}"), &DESCENT_PART);
                }
            }
        }
        ObservationFrame::SceneNoMass => {
            let region = matches!(cfg.goal, Goal::Region { .. });
            part("robot", &ROBOT_PART);
            part("goal", if region { &REGION_PART } else { &CIRCLE_PART });
            part("floor", &FLOOR_PART);
            part("budget", &NO_MASS_BUDGET_PART);
            for i in 0..n {
                part(
                    &format!("box{i}"),
                    if region { &NO_MASS_BOX_REGION_PART } else { &NO_MASS_BOX_CIRCLE_PART },
                );
            }
            // The frames of the steps before: `t-1.robot.x` and so on.
            let frame = names.len();
            for k in 1..NO_MASS_FRAMES {
                for j in 0..frame {
                    let name = format!("t-{k}.{}", names[j]);
                    names.push(name);
                }
            }
        }
    }
    names
}

/// The least energy still needed from where the boxes of `world` are (J), and each box's; with
/// `descent`, each box's direction of steepest descent of its own into it.
fn scene_to_go(
    cfg: &TaskConfig,
    world: &World,
    mut descent: Option<&mut [DVec2; MAX_BOXES]>,
) -> (f64, [f64; MAX_BOXES]) {
    let (fps, n) = footprints(world);
    let mut each = [f64::NAN; MAX_BOXES];
    for (i, e) in each.iter_mut().enumerate().take(n) {
        *e = match (cfg.goal, descent.as_deref_mut()) {
            // Box 0's energy to go and its descent from one search for the cheapest path.
            (Goal::Region { region }, Some(d)) if i == 0 => {
                let (e, v) = region_to_go_and_descent(cfg, &fps[0], &region, DESCENT_STEP);
                d[0] = v;
                e
            }
            (_, Some(d)) => {
                let e = box_energy_to_go(cfg, &fps[..n], i);
                d[i] = box_descent(cfg, &fps[..n], i, e);
                e
            }
            (_, None) => box_energy_to_go(cfg, &fps[..n], i),
        };
    }
    // A goal region's energy to go is box 0's (the same solve: computed once, it halved the time
    // the scene observation costs a friction training, `perf record`).
    let all = match cfg.goal {
        Goal::Region { .. } if n > 0 => each[0],
        _ => energy_to_go(cfg, &fps[..n]),
    };
    (all, each)
}

/// The unit vector (world frame) of steepest descent of box `i`'s least energy still needed,
/// `to_go` (J) from where the boxes are, zero where it needs none (a goal region's box 0 has
/// [`region_to_go_and_descent`]'s): minus the gradient by forward differences of [`DESCENT_STEP`].
fn box_descent(cfg: &TaskConfig, fps: &[Footprint], i: usize, to_go: f64) -> DVec2 {
    if !(to_go.is_finite() && to_go > 0.0) {
        return DVec2::ZERO;
    }
    let mut moved = [Footprint { centre: DVec2::ZERO, angle: 0.0, half_x: 0.0, half_y: 0.0 }; MAX_BOXES];
    moved[..fps.len()].copy_from_slice(fps);
    let mut slope = |d: DVec2| {
        moved[i].centre = fps[i].centre + d * DESCENT_STEP;
        let e = box_energy_to_go(cfg, &moved[..fps.len()], i);
        if e.is_finite() {
            (e - to_go) / DESCENT_STEP
        } else {
            0.0
        }
    };
    let g = DVec2::new(slope(DVec2::new(1.0, 0.0)), slope(DVec2::new(0.0, 1.0)));
    let len = g.length();
    if len > 1e-9 {
        -g / len
    } else {
        DVec2::ZERO
    }
}

/// The footprints of a world's boxes (the first `n` of the array), without allocating.
fn footprints(world: &World) -> ([Footprint; MAX_BOXES], usize) {
    let mut fps = [Footprint { centre: DVec2::ZERO, angle: 0.0, half_x: 0.0, half_y: 0.0 }; MAX_BOXES];
    let n = world.box_count();
    for (i, fp) in fps.iter_mut().enumerate().take(n) {
        *fp = world.footprint(i);
    }
    (fps, n)
}

/// What the physics phase of a step measured.
struct Measured {
    energy: StepEnergy,
    pushing: bool,
    moved: bool,
    collision: bool,
    to_go_before: f64,
    work_before: f64,
}

/// What the reward phase of a step gave.
struct Rewarded {
    reward: f64,
    case: RewardCase,
    step_cost: f64,
    episode_cost: Option<f64>,
}
