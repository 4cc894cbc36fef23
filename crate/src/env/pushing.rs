//! The Gymnasium-style env shared by both tasks. Observation (f32, world frame, the paper's task
//! observation): `[robot x, y, cos, sin]` then `[x, y, cos, sin]` of each box, lightest box first.
//! No velocities, masses or friction: a policy tells the boxes apart only by what pushing them
//! costs.
//!
//! A step runs in the phases of Gymnasium's `step`: the physics and what it measured
//! ([`Env::measure`]), success, the reward of the paper's equations ([`Env::reward`]), then the
//! observation, the recorder and the digest ([`Env::record`]).

use rand_xoshiro::rand_core::{Rng, SeedableRng};

use crate::env::info::{Info, RewardCase, Step};
use crate::env::recorder::{low_band_part, Recorder};
use crate::error::Error;
use crate::math::{uniform, DVec2, Fnv1a, SeededRng};
use crate::sim::geometry::{Footprint, Pose};
use crate::sim::robot::Action;
use crate::sim::world::{Scene, World, MAX_BOXES};
use crate::task::config::{Goal, Layout, ObservationFrame, RewardRule, TaskConfig};
use crate::task::cost::{footprint_travel, pushing_energy, CostVariant, Normaliser, StepEnergy};
use crate::task::to_go::{distance_to_go, energy_to_go};

/// One env of a task.
pub struct Env {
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
}

impl Env {
    /// An env of a validated task with a cost variant.
    pub fn new(cfg: TaskConfig, variant: CostVariant) -> Result<Env, Error> {
        cfg.validate()?;
        let order = cfg.observation_order();
        let heaviest = *order.last().unwrap_or(&0);
        let n = cfg.boxes.len();
        let normaliser = Normaliser::new(variant, cfg.fixed_bounds);
        Ok(Env {
            obs: vec![0.0; 4 * (1 + n)],
            scene: cfg.scene(),
            cfg,
            world: None,
            normaliser,
            rng: SeededRng::seed_from_u64(0),
            order,
            steps: 0,
            collisions: 0,
            over: true,
            episode_energy: StepEnergy::default(),
            recorder: Recorder::default(),
            digest: Fnv1a::default(),
            heaviest,
            configuration: 0,
            start_heading: 0.0,
        })
    }

    /// An env of a task by name (`friction`, `mass`) with its defaults.
    pub fn named(task: &str, variant: CostVariant) -> Result<Env, Error> {
        Env::new(TaskConfig::named(task)?, variant)
    }

    /// The task.
    pub fn config(&self) -> &TaskConfig {
        &self.cfg
    }

    /// Length of the observation vector.
    pub fn observation_size(&self) -> usize {
        self.obs.len()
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
    /// before the first reset): see [`crate::task::to_go::energy_to_go`].
    pub fn energy_to_go(&self) -> f64 {
        match &self.world {
            Some(w) => {
                let (fps, n) = footprints(w);
                energy_to_go(&self.cfg, &fps[..n])
            }
            None => 0.0,
        }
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

    /// Starts an episode: a random configuration of the layout (or the fixed starts).
    pub fn reset(&mut self, seed: u64) -> Result<&[f32], Error> {
        self.reset_with(seed, None)
    }

    /// Starts an episode in a given configuration of a turned layout (`None`: drawn at random).
    pub fn reset_with(&mut self, seed: u64, configuration: Option<usize>) -> Result<&[f32], Error> {
        self.rng = SeededRng::seed_from_u64(seed);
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
        self.world = Some(World::new(&self.scene, &robot, &boxes));
        self.configuration = index;
        self.steps = 0;
        self.collisions = 0;
        self.over = false;
        self.episode_energy = StepEnergy::default();
        let n = self.cfg.boxes.len();
        self.recorder.clear(n, self.cfg.max_steps as usize + 1);
        self.recorder.summary.configuration = index;
        self.recorder.summary.alpha = f64::NAN;
        self.write_obs();
        self.record_positions();
        self.digest = Fnv1a::default();
        self.digest.add_f32s(&self.obs);
        Ok(&self.obs)
    }

    fn write_obs(&mut self) {
        let Some(w) = &self.world else { return };
        w.write_poses(&self.order, &mut self.obs);
        if self.cfg.observation == ObservationFrame::Robot {
            // From world poses to the robot's frame (f32 throughout, as the world poses are).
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
        let m = self.measure(action);
        self.steps += 1;
        if m.collision {
            self.collisions += 1;
        }
        self.episode_energy.pushing += m.energy.pushing;
        self.episode_energy.exact += m.energy.exact;
        self.episode_energy.robot += m.energy.robot;
        let (success, pushed_out) = self.success();
        let r = self.reward(&m, success);
        let world = self.world.as_ref().expect("checked above");
        let shaping = if self.cfg.shaping > 0.0 {
            let (fps, n) = footprints(world);
            self.cfg.shaping * (m.to_go_before - distance_to_go(&self.cfg, &fps[..n]))
        } else {
            0.0
        };
        let collided_out = self.collisions > self.cfg.max_collisions;
        let terminated = success || collided_out;
        let truncated = !terminated && self.steps >= self.cfg.max_steps;
        self.over = terminated || truncated;
        self.record(&r, success, collided_out, pushed_out);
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
    /// box, whether it was a collision step, and the box paths.
    fn measure(&mut self, action: Action) -> Measured {
        let cfg = &self.cfg;
        let world = self.world.as_mut().expect("stepped after reset");
        let n = world.box_count();
        let mut start_fp =
            [Footprint { centre: DVec2::ZERO, angle: 0.0, half_x: 0.0, half_y: 0.0 }; MAX_BOXES];
        for (i, fp) in start_fp.iter_mut().enumerate().take(n) {
            *fp = world.footprint(i);
        }
        let to_go_before = if cfg.shaping > 0.0 { distance_to_go(cfg, &start_fp[..n]) } else { 0.0 };
        let phys = world.step(cfg.robot.command(action), cfg.substeps);
        let mut energy = StepEnergy { robot: phys.robot_work, ..StepEnergy::default() };
        let mut pushing = false;
        let mut box_collision = false;
        for (i, (start, b)) in start_fp.iter().zip(&cfg.boxes).enumerate().take(n) {
            let st = world.box_steps()[i];
            let end = world.footprint(i);
            let dx = (end.centre - start.centre).length();
            if dx > 0.0 || st.rotation != 0.0 {
                // E(t) uses the area-weighted mu under the box, averaged over the step's two ends.
                let mu = 0.5 * (cfg.floor.mean_mu(start) + cfg.floor.mean_mu(&end));
                energy.pushing += pushing_energy(mu, b.mass, b.size_x, b.size_y, dx, st.rotation);
            }
            energy.exact += st.exact_work;
            pushing |=
                st.pushed && footprint_travel(b.size_x, b.size_y, dx, st.rotation) >= cfg.min_push_travel;
            box_collision |= st.hit_wall || st.hit_box;
            self.recorder.path_length[i] += dx;
            self.recorder.low_band_length[i] += low_band_part(start.centre, end.centre, cfg.floor.split_y);
        }
        let collision = phys.robot_hit || (cfg.box_contacts_collide && box_collision);
        Measured { energy, pushing, collision, to_go_before }
    }

    /// Phase 2: has the episode succeeded, and which box left the circle (leave-the-circle tasks)?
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

    /// Phase 3: the reward of the paper's equations, and the costs c(t) and (on success) c(tau).
    /// Every step's energy enters the running bounds, whatever its case.
    fn reward(&mut self, m: &Measured, success: bool) -> Rewarded {
        let variant = self.normaliser.variant;
        let step_cost = self.normaliser.step_cost(variant.energy(&m.energy));
        let mut episode_cost = None;
        let (reward, case) = if success {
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
        self.write_obs();
        self.record_positions();
        self.digest.add_f32s(&self.obs);
        let alpha = self.recorder.alpha(0);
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
        s.pushed_out = pushed_out;
        s.heavy_chosen = pushed_out.map(|i| i == self.heaviest);
        s.episode_cost = r.episode_cost;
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
    collision: bool,
    to_go_before: f64,
}

/// What the reward phase of a step gave.
struct Rewarded {
    reward: f64,
    case: RewardCase,
    step_cost: f64,
    episode_cost: Option<f64>,
}
