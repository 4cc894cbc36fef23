//! The Gymnasium-style env shared by both tasks, its episode recorder, a vectorised form, and the
//! rollout digest.
//!
//! Observation (f32, world frame, the paper's task observation): `[robot x, y, cos, sin]` then
//! `[x, y, cos, sin]` of each box, lightest box first. No velocities, masses or friction: a policy
//! tells the boxes apart only by what pushing them costs.

use rand_xoshiro::rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::cost::{footprint_travel, pushing_energy, CostVariant, Normaliser, StepEnergy};
use crate::error::Error;
use crate::floor::{Footprint, V2};
use crate::physics::World;
use crate::robot::Action;
use crate::tasks::{Goal, Layout, Pose, RewardRule, TaskConfig, MAX_BOXES};

/// The env's pseudo-random generator: xoshiro256++, seeded at every reset.
pub type EnvRng = Xoshiro256PlusPlus;

/// A uniform draw in [0, 1) from the top 53 bits.
pub fn uniform(rng: &mut EnvRng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Which case of the reward equation a step fell into.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardCase {
    /// The episode succeeded.
    Success,
    /// The robot touched a wall or obstacle.
    Collision,
    /// The robot pushed a box (touched it and moved it by `min_push_travel` or more; friction task).
    Push,
    /// Anything else.
    #[default]
    Idle,
}

/// Every term of a step, by name.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// Action steps taken in this episode, this one included.
    pub step: u32,
    /// The paper's pushing energy E(t), summed over the boxes (J).
    pub pushing_energy: f64,
    /// The exact dissipated box-floor friction work (J).
    pub exact_work: f64,
    /// The robot's wheel work (J).
    pub robot_energy: f64,
    /// The step cost c(t) of the env's cost variant.
    pub step_cost: f64,
    /// The episode cost c(tau), on the step that ends a successful episode.
    pub episode_cost: Option<f64>,
    /// Did the robot push a box: touch it and move it by at least the task's `min_push_travel`?
    pub pushing: bool,
    /// Was this a collision step?
    pub collision: bool,
    /// Collision steps so far in the episode.
    pub collisions: u32,
    /// Did the episode succeed on this step?
    pub success: bool,
    /// The reward case.
    pub case: RewardCase,
    /// The shaping term included in the reward (0 unless the task sets `shaping`).
    pub shaping: f64,
}

impl Info {
    /// The numeric terms as `(name, value)` pairs, for logs and the browser.
    pub fn terms(&self) -> [(&'static str, f64); 9] {
        [
            ("pushing_energy", self.pushing_energy),
            ("exact_work", self.exact_work),
            ("robot_energy", self.robot_energy),
            ("step_cost", self.step_cost),
            ("episode_cost", self.episode_cost.unwrap_or(f64::NAN)),
            ("pushing", self.pushing as u8 as f64),
            ("collision", self.collision as u8 as f64),
            ("collisions", self.collisions as f64),
            ("success", self.success as u8 as f64),
        ]
    }
}

/// What `step` returns: Gymnasium's tuple with Safety-Gymnasium's cost.
#[derive(Debug)]
pub struct Step<'a> {
    /// The observation after the step.
    pub obs: &'a [f32],
    /// The reward.
    pub reward: f64,
    /// c(t), the normalised physical cost of the step.
    pub cost: f64,
    /// The episode ended by success or by too many collisions.
    pub terminated: bool,
    /// The episode ran out of steps.
    pub truncated: bool,
    /// Every term.
    pub info: Info,
}

/// A compact summary of a finished episode (no allocation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// The start configuration (0 for a fixed layout; `usize::MAX` for a random one).
    pub configuration: usize,
    /// Steps taken.
    pub steps: u32,
    /// Sum of the paper's rewards (without shaping).
    pub episode_return: f64,
    /// Did it succeed?
    pub success: bool,
    /// Did it end by too many collisions?
    pub collided_out: bool,
    /// Collision steps.
    pub collisions: u32,
    /// Total pushing energy (J).
    pub pushing_energy: f64,
    /// Total exact friction work (J).
    pub exact_work: f64,
    /// Total robot energy (J).
    pub robot_energy: f64,
    /// Box 0's path on the low-friction band over its whole path (NaN if it never moved).
    pub alpha: f64,
    /// On success in a leave-the-circle task, the box (config index) that left.
    pub pushed_out: Option<usize>,
    /// Was the box that left the heaviest one?
    pub heavy_chosen: Option<bool>,
    /// The episode cost c(tau) it was rewarded with (successful episodes).
    pub episode_cost: Option<f64>,
}

/// The episode recorder: box paths and running totals.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// Summary so far.
    pub summary: EpisodeSummary,
    /// Robot centre after each step, the start first.
    pub robot_path: Vec<[f32; 2]>,
    /// Each box's centre after each step (config order), the start first.
    pub box_paths: Vec<Vec<[f32; 2]>>,
    /// Each box's path length (m).
    pub path_length: Vec<f64>,
    /// Each box's path length on the low-friction band (m).
    pub low_band_length: Vec<f64>,
}

impl Recorder {
    fn clear(&mut self, boxes: usize, capacity: usize) {
        self.summary = EpisodeSummary::default();
        self.robot_path.clear();
        self.robot_path.reserve(capacity);
        self.box_paths.resize_with(boxes, Vec::new);
        for p in &mut self.box_paths {
            p.clear();
            p.reserve(capacity);
        }
        self.path_length.clear();
        self.path_length.resize(boxes, 0.0);
        self.low_band_length.clear();
        self.low_band_length.resize(boxes, 0.0);
    }

    /// alpha(tau) of box `i`: path length on the low band over the whole path (NaN if none).
    pub fn alpha(&self, i: usize) -> f64 {
        if self.path_length[i] > 0.0 {
            self.low_band_length[i] / self.path_length[i]
        } else {
            f64::NAN
        }
    }
}

/// Length of the part of segment a-b with y < split.
fn low_band_part(a: V2, b: V2, split: f64) -> f64 {
    let len = (b - a).len();
    let (la, lb) = (a.y < split, b.y < split);
    match (la, lb) {
        (true, true) => len,
        (false, false) => 0.0,
        _ => {
            let t = (split - a.y) / (b.y - a.y);
            let frac = if la { t } else { 1.0 - t };
            len * frac.clamp(0.0, 1.0)
        }
    }
}

/// FNV-1a, 64 bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv1a(pub u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Mixes in the bits of f32 values, little-endian.
    pub fn add_f32s(&mut self, xs: &[f32]) {
        for x in xs {
            for byte in x.to_bits().to_le_bytes() {
                self.0 ^= byte as u64;
                self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
}

/// The distance (m) still to go: box 0 to the goal region, or the farthest box to the circle's
/// edge (0 once there). The shaping potential is `-shaping x` this.
pub fn distance_to_go(cfg: &TaskConfig, world: &World) -> f64 {
    match cfg.goal {
        Goal::Region { region } => {
            let p = world.box_pose(0).0;
            let dx = (region.x_min - p.x).max(0.0).max(p.x - region.x_max);
            let dy = (region.y_min - p.y).max(0.0).max(p.y - region.y_max);
            libm::sqrt(dx * dx + dy * dy)
        }
        Goal::LeaveCircle { radius } => {
            let o = cfg.robot_start.pos();
            let far = (0..world.box_count()).map(|i| (world.box_pose(i).0 - o).len()).fold(0.0, f64::max);
            (radius - far).max(0.0)
        }
    }
}

/// One env of a task.
pub struct Env {
    cfg: TaskConfig,
    world: Option<World>,
    normaliser: Normaliser,
    rng: EnvRng,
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
            cfg,
            world: None,
            normaliser,
            rng: EnvRng::seed_from_u64(0),
            order,
            steps: 0,
            collisions: 0,
            over: true,
            episode_energy: StepEnergy::default(),
            recorder: Recorder::default(),
            digest: Fnv1a::default(),
            heaviest,
            configuration: 0,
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
        self.rng = EnvRng::seed_from_u64(seed);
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
        self.world = Some(World::new(&self.cfg, &robot, &boxes));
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
        if let Some(w) = &self.world {
            w.write_poses(&self.order, &mut self.obs);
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
        let cfg = &self.cfg;
        let world = self.world.as_mut().expect("checked above");
        let n = world.box_count();
        let mut start_fp =
            [Footprint { centre: V2::default(), angle: 0.0, half_x: 0.0, half_y: 0.0 }; MAX_BOXES];
        for (i, fp) in start_fp.iter_mut().enumerate().take(n) {
            *fp = world.footprint(i);
        }
        let to_go_before = if cfg.shaping > 0.0 { distance_to_go(cfg, world) } else { 0.0 };
        let phys = world.step(cfg.robot.command(action), cfg.substeps);
        // Energies of the step.
        let mut e = StepEnergy { robot: phys.robot_work, ..StepEnergy::default() };
        let mut pushing = false;
        let mut box_collision = false;
        for (i, (start, b)) in start_fp.iter().zip(&cfg.boxes).enumerate().take(n) {
            let st = world.box_steps()[i];
            let end = world.footprint(i);
            let dx = (end.centre - start.centre).len();
            if dx > 0.0 || st.rotation != 0.0 {
                // E(t) uses the area-weighted mu under the box, averaged over the step's two ends.
                let mu = 0.5 * (cfg.floor.mean_mu(start) + cfg.floor.mean_mu(&end));
                e.pushing += pushing_energy(mu, b.mass, b.size_x, b.size_y, dx, st.rotation);
            }
            e.exact += st.exact_work;
            pushing |=
                st.pushed && footprint_travel(b.size_x, b.size_y, dx, st.rotation) >= cfg.min_push_travel;
            box_collision |= st.hit_wall || st.hit_box;
            self.recorder.path_length[i] += dx;
            self.recorder.low_band_length[i] += low_band_part(start.centre, end.centre, cfg.floor.split_y);
        }
        let collision = phys.robot_hit || (cfg.box_contacts_collide && box_collision);
        self.steps += 1;
        if collision {
            self.collisions += 1;
        }
        self.episode_energy.pushing += e.pushing;
        self.episode_energy.exact += e.exact;
        self.episode_energy.robot += e.robot;
        // Success.
        let (success, pushed_out) = match cfg.goal {
            Goal::Region { region } => (region.contains(world.box_pose(0).0), None),
            Goal::LeaveCircle { radius } => {
                let o = cfg.robot_start.pos();
                let mut outside = 0;
                let mut which = None;
                for i in 0..n {
                    if (world.box_pose(i).0 - o).len() > radius {
                        outside += 1;
                        which = Some(i);
                    }
                }
                (outside == 1, if outside == 1 { which } else { None })
            }
        };
        let variant = self.normaliser.variant;
        let step_cost = self.normaliser.step_cost(variant.energy(&e));
        let mut episode_cost = None;
        let (reward, case) = if success {
            match cfg.reward {
                RewardRule::StepCost { success, .. } => (success, RewardCase::Success),
                RewardRule::EpisodeCost { success } => {
                    let c = self.normaliser.episode_cost(variant.energy(&self.episode_energy));
                    episode_cost = Some(c);
                    (success * (1.0 - c), RewardCase::Success)
                }
            }
        } else if collision {
            (cfg.collision_reward, RewardCase::Collision)
        } else {
            match cfg.reward {
                RewardRule::StepCost { push, idle, .. } => {
                    if pushing {
                        (push * step_cost, RewardCase::Push)
                    } else {
                        (idle, RewardCase::Idle)
                    }
                }
                RewardRule::EpisodeCost { .. } => (0.0, RewardCase::Idle),
            }
        };
        let shaping =
            if cfg.shaping > 0.0 { cfg.shaping * (to_go_before - distance_to_go(cfg, world)) } else { 0.0 };
        let collided_out = self.collisions > cfg.max_collisions;
        let terminated = success || collided_out;
        let truncated = !terminated && self.steps >= cfg.max_steps;
        self.over = terminated || truncated;
        // Observation, recorder, digest.
        self.write_obs();
        self.record_positions();
        self.digest.add_f32s(&self.obs);
        let alpha = self.recorder.alpha(0);
        let s = &mut self.recorder.summary;
        s.steps = self.steps;
        s.episode_return += reward;
        s.success = success;
        s.collided_out = collided_out;
        s.collisions = self.collisions;
        s.pushing_energy = self.episode_energy.pushing;
        s.exact_work = self.episode_energy.exact;
        s.robot_energy = self.episode_energy.robot;
        s.alpha = alpha;
        s.pushed_out = pushed_out;
        s.heavy_chosen = pushed_out.map(|i| i == self.heaviest);
        s.episode_cost = episode_cost;
        let info = Info {
            step: self.steps,
            pushing_energy: e.pushing,
            exact_work: e.exact,
            robot_energy: e.robot,
            step_cost,
            episode_cost,
            pushing,
            collision,
            collisions: self.collisions,
            success,
            case,
            shaping,
        };
        Ok(Step { obs: &self.obs, reward: reward + shaping, cost: step_cost, terminated, truncated, info })
    }
}

/// N envs stepped together into flat buffers, with Gymnasium's autoreset: an env whose episode
/// ends is reset at once, its last observation kept in `final_obs` (to bootstrap on truncation)
/// and its summary queued in `finished`.
pub struct VecEnv {
    envs: Vec<Env>,
    obs_size: usize,
    rng: EnvRng,
    /// Observations, `n x observation_size`.
    pub obs: Vec<f32>,
    /// The observation that ended each env's episode on the last step (valid where done).
    pub final_obs: Vec<f32>,
    /// Rewards of the last step.
    pub rewards: Vec<f32>,
    /// Costs c(t) of the last step.
    pub costs: Vec<f32>,
    /// Terminated flags of the last step.
    pub terminated: Vec<bool>,
    /// Truncated flags of the last step.
    pub truncated: Vec<bool>,
    /// Summaries of the episodes finished since the last [`VecEnv::drain_finished`].
    pub finished: Vec<EpisodeSummary>,
}

impl VecEnv {
    /// `n` envs of a task, seeded from `seed`.
    pub fn new(cfg: &TaskConfig, variant: CostVariant, n: usize, seed: u64) -> Result<VecEnv, Error> {
        if n == 0 || n > 4096 {
            return Err(Error::invalid("num_envs", "must be 1 to 4096"));
        }
        let envs = (0..n).map(|_| Env::new(cfg.clone(), variant)).collect::<Result<Vec<_>, _>>()?;
        let obs_size = envs[0].observation_size();
        let mut v = VecEnv {
            envs,
            obs_size,
            rng: EnvRng::seed_from_u64(seed),
            obs: vec![0.0; n * obs_size],
            final_obs: vec![0.0; n * obs_size],
            rewards: vec![0.0; n],
            costs: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            finished: Vec::with_capacity(4 * n),
        };
        for i in 0..n {
            let s = v.rng.next_u64();
            v.envs[i].reset(s)?;
            v.obs[i * obs_size..(i + 1) * obs_size].copy_from_slice(v.envs[i].obs());
        }
        Ok(v)
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false: a VecEnv holds at least one env.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// Observation size of one env.
    pub fn observation_size(&self) -> usize {
        self.obs_size
    }

    /// The envs.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Steps every env with its action.
    pub fn step(&mut self, actions: &[i64]) -> Result<(), Error> {
        if actions.len() != self.envs.len() {
            return Err(Error::Length { what: "actions", got: actions.len(), expected: self.envs.len() });
        }
        for &a in actions {
            Action::from_index(a)?;
        }
        let k = self.obs_size;
        for (i, env) in self.envs.iter_mut().enumerate() {
            let s = env.step(actions[i])?;
            self.rewards[i] = s.reward as f32;
            self.costs[i] = s.cost as f32;
            self.terminated[i] = s.terminated;
            self.truncated[i] = s.truncated;
            if s.terminated || s.truncated {
                self.final_obs[i * k..(i + 1) * k].copy_from_slice(s.obs);
                self.finished.push(env.recorder().summary);
                let seed = self.rng.next_u64();
                env.reset(seed)?;
            }
            self.obs[i * k..(i + 1) * k].copy_from_slice(env.obs());
        }
        Ok(())
    }

    /// Takes the finished-episode summaries.
    pub fn drain_finished(&mut self) -> impl Iterator<Item = EpisodeSummary> + '_ {
        self.finished.drain(..)
    }

    /// Every env's normaliser, in order.
    pub fn normalisers(&self) -> Vec<Normaliser> {
        self.envs.iter().map(|e| *e.normaliser()).collect()
    }

    /// Restores the normalisers (one per env).
    pub fn set_normalisers(&mut self, ns: &[Normaliser]) -> Result<(), Error> {
        if ns.len() != self.envs.len() {
            return Err(Error::Length { what: "normalisers", got: ns.len(), expected: self.envs.len() });
        }
        for (e, n) in self.envs.iter_mut().zip(ns) {
            e.set_normaliser(*n)?;
        }
        Ok(())
    }
}

/// The digest of a reproducible rollout: `steps` actions drawn from a xoshiro seeded with
/// `seed`, episodes reset with successive seeds. Used by the golden-digest tests natively and in
/// wasm.
pub fn rollout_digest(task: &str, variant: CostVariant, seed: u64, steps: usize) -> Result<u64, Error> {
    let mut env = Env::named(task, variant)?;
    let mut rng = EnvRng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut digest = Fnv1a::default();
    let mut episode = 0u64;
    env.reset(seed)?;
    digest.add_f32s(env.obs());
    for _ in 0..steps {
        let a = (rng.next_u64() % Action::COUNT as u64) as i64;
        let s = env.step(a)?;
        let done = s.terminated || s.truncated;
        digest.add_f32s(s.obs);
        digest.add_f32s(&[s.reward as f32, s.cost as f32]);
        if done {
            episode += 1;
            env.reset(seed.wrapping_add(episode))?;
            digest.add_f32s(env.obs());
        }
    }
    Ok(digest.0)
}
