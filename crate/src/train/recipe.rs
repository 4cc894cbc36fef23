//! The one training recipe: what `pushwork train` takes, what `reproduce` runs for every cell of
//! the grid, and what the browser's trainer uses, with the project's measured defaults in one
//! place. A recipe turns into the task config and PPO config it trains with, the trainer, and the
//! `pushwork train ...` command that reproduces it.

use serde::{Deserialize, Serialize};

use crate::env::Env;
use crate::error::Error;
use crate::io::PolicyFile;
use crate::math::check_range;
use crate::rl::ppo::{BudgetConfig, PpoConfig, Trainer, UpdateStats};
use crate::sim::DriveModel;
use crate::task::BudgetRule;
use crate::task::SceneDistribution;
use crate::task::{CostVariant, EnergyKind};
use crate::task::{Layout, NamedPhysics, ObservationFrame, TaskConfig, DETOUR_GAIN, START_NOISE};

/// The mass task's default entropy coefficient. Its reward is sparse (0 until success): a 0.01
/// bonus kept the policy near uniform (entropy 1.19 of 1.39 after 300k steps, greedy success
/// 0.23), 0.001 lets it converge (entropy 0.08, greedy success 1.00).
pub const MASS_ENT_COEF: f32 = 0.001;

/// The shaping weight k of a task's training (measured, docs/training.md): 10 for the friction
/// task (success reward 10), 30 for the mass task (success reward 100; with k = 10 two of ten
/// configurations never learnt to finish).
pub fn training_shaping(task: &str) -> f64 {
    if is_episode_cost(task) {
        30.0
    } else {
        10.0
    }
}

/// Whether the named task is a mass task (its cost paid once per episode).
fn is_episode_cost(task: &str) -> bool {
    TaskConfig::named(task).is_ok_and(|c| c.is_episode_cost())
}

/// The named scenes of the paper's that are the task's own: `friction` for the friction task,
/// each start configuration of a mass layout (`mass-0` ...) for it.
pub fn paper_scene_names(task: &str) -> Vec<String> {
    let prefix = format!("{task}-");
    crate::task::scene_names()
        .into_iter()
        .filter(|n| n == task || n.strip_prefix(&prefix).is_some_and(|k| k.parse::<usize>().is_ok()))
        .collect()
}

/// PPO settings that a recipe may override (unset ones keep the preset's value, or the task's
/// default where the recipe has one).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoOverrides {
    /// Adam's learning rate.
    pub learning_rate: Option<f32>,
    /// Parallel envs.
    pub num_envs: Option<usize>,
    /// Steps per env per rollout.
    pub num_steps: Option<usize>,
    /// Minibatch size.
    pub minibatch_size: Option<usize>,
    /// Epochs per update.
    pub update_epochs: Option<usize>,
    /// Entropy coefficient (default: the preset's, [`MASS_ENT_COEF`] for the mass task).
    pub ent_coef: Option<f32>,
    /// Discount.
    pub gamma: Option<f32>,
    /// GAE lambda.
    pub gae_lambda: Option<f32>,
    /// Surrogate clip coefficient.
    pub clip_coef: Option<f32>,
    /// Hidden layer widths.
    pub hidden: Option<Vec<usize>>,
    /// Anneal the learning rate to 0 over training.
    pub anneal_lr: Option<bool>,
}

/// Everything a training run is made of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Recipe {
    /// Task name: `friction` or `mass` (default: friction).
    pub task: String,
    /// Cost variant (default: pushing-running, the paper's).
    pub cost: CostVariant,
    /// Seed of the trainer (default: 1).
    pub seed: u64,
    /// Environment steps (default: 1,000,000).
    pub steps: u64,
    /// Hyperparameter preset: `default` or `paper` (default: default).
    pub preset: String,
    /// Train on one start configuration only (mass task: 0 to 7 are the eight of the layout,
    /// higher ones further turns of the scene) (default: none, every configuration).
    pub configuration: Option<usize>,
    /// Start noise of the training episodes, m and rad (default: [`START_NOISE`]).
    pub start_noise: f64,
    /// Weight of the potential-based shaping term (default: [`training_shaping`] of the task;
    /// 0 gives the paper's reward exactly).
    pub shaping: Option<f64>,
    /// The observation frame (default: the task's, world for both of the paper's tasks).
    pub observation: Option<ObservationFrame>,
    /// The robot's drive (default: the task's, Fetch's wheels).
    pub drive: Option<DriveModel>,
    /// PPO overrides.
    pub ppo: PpoOverrides,
    /// An energy budget: train the no-cost reward subject to a mean episode energy of at most the
    /// budget (PPO-Lagrangian); the cost variant must then be `none` (default: no budget).
    pub budget: Option<BudgetConfig>,
    /// Draw every episode's scene from the task's distribution ([`SceneDistribution::for_task`])
    /// in place of its own starts (default: false).
    pub drawn_scenes: bool,
    /// The energy budget of each episode, as a condition the policy sees (with the scene
    /// observation) and a hard limit (default: none; [`BudgetRule::TRAINING`] draws one per
    /// episode).
    pub budget_rule: BudgetRule,
    /// The reward of the step that spends more than the budget (default: the task's, -100).
    pub over_budget_reward: Option<f64>,
    /// The weight of the approach shaping (the robot's distance to the box it must push; default:
    /// 0).
    pub approach_shaping: f64,
    /// With drawn scenes, the share whose robot starts behind a box (default: 0).
    pub behind_share: f64,
    /// With drawn scenes, the share of draws that are the task's own named scenes (the paper's,
    /// [`paper_scene_names`]) (default: 0).
    pub named_share: f64,
    /// The start noise of those named draws, m and rad (default: 0).
    pub named_noise: f64,
    /// The floor and masses of those named draws (default: drawn).
    pub named_physics: NamedPhysics,
    /// With drawn scenes of the friction task, the share redrawn until a detour along the
    /// slippery band pays (`SceneDistribution::detour_share`; default: 0).
    pub detour_share: f64,
    /// How much that detour must pay: a straight push at least this many times the least energy
    /// (default: [`DETOUR_GAIN`]).
    pub detour_gain: f64,
    /// Episodes have no budget until this fraction of training, then the budget rule (default: 0).
    pub budget_after: f64,
    /// The weight of the energy shaping of episodes with a budget (default: 0).
    pub energy_shaping: f64,
    /// Train on this scene (a task config of the task, e.g. the one a page shows after its edits
    /// and drags) in place of the named task's own (default: none).
    pub scene: Option<TaskConfig>,
    /// The policy this training fine-tunes (a file name or label, recorded; the trainer starts
    /// from its weights: [`Recipe::trainer_from`]) (default: none, a fresh policy).
    pub from: Option<String>,
    /// Threads for rollouts and gradients, 0 for all cores (default: 0; results do not depend on it).
    #[serde(skip)]
    pub threads: usize,
}

impl Default for Recipe {
    fn default() -> Self {
        Recipe {
            task: "friction".into(),
            cost: CostVariant::PushingRunning,
            seed: 1,
            steps: 1_000_000,
            preset: "default".into(),
            configuration: None,
            start_noise: START_NOISE,
            shaping: None,
            observation: None,
            drive: None,
            ppo: PpoOverrides::default(),
            budget: None,
            drawn_scenes: false,
            budget_rule: BudgetRule::None,
            over_budget_reward: None,
            approach_shaping: 0.0,
            behind_share: 0.0,
            named_share: 0.0,
            named_noise: 0.0,
            named_physics: NamedPhysics::Drawn,
            detour_share: 0.0,
            detour_gain: DETOUR_GAIN,
            budget_after: 0.0,
            energy_shaping: 0.0,
            scene: None,
            from: None,
            threads: 0,
        }
    }
}

/// What a finished training gives.
#[derive(Clone, Debug)]
pub struct Trained {
    /// The policy file (policy, task, normalisers, the command).
    pub file: PolicyFile,
    /// Statistics of every update.
    pub history: Vec<UpdateStats>,
}

impl Recipe {
    /// The recipe of a task and cost variant, every other field at its default.
    pub fn new(task: &str, cost: CostVariant) -> Recipe {
        Recipe { task: task.into(), cost, ..Recipe::default() }
    }

    /// The recipe of a physics-aware policy trained from scratch, as `scripts/make-policies.sh`
    /// runs it: the first stage of `mass-aware` (which the shipped file fine-tunes twice, with a
    /// reward for time) and of `friction-aware` (fine-tuned three times). The seed sweep
    /// (`python -m pushwork.sweep`) trains these with other seeds.
    pub fn aware(name: &str) -> Result<Recipe, Error> {
        let (task, shaping, budget_rule, approach, budget_after, steps) = match name {
            "friction-aware" => ("friction", 10.0, "drawn:0.3:1.1-2.5", 2.0, 0.25, 24_000_000),
            "mass-aware" => ("mass", 30.0, "drawn:0.3:1.1-3", 5.0, 0.3, 14_000_000),
            _ => return Err(Error::UnknownName { what: "physics-aware recipe", name: name.to_string() }),
        };
        Ok(Recipe {
            task: task.into(),
            cost: CostVariant::None,
            steps,
            shaping: Some(shaping),
            start_noise: 0.0,
            observation: Some(ObservationFrame::Scene),
            drawn_scenes: true,
            budget_rule: BudgetRule::parse(budget_rule)?,
            approach_shaping: approach,
            behind_share: 0.3,
            budget_after,
            energy_shaping: 10.0,
            ppo: PpoOverrides {
                num_envs: Some(32),
                minibatch_size: Some(1024),
                update_epochs: Some(4),
                hidden: Some(vec![128, 128]),
                ..PpoOverrides::default()
            },
            ..Recipe::default()
        })
    }

    /// The shaping weight this recipe trains with.
    pub fn shaping(&self) -> f64 {
        self.shaping.unwrap_or_else(|| training_shaping(&self.task))
    }

    /// The task config it trains on (validated).
    pub fn task_config(&self) -> Result<TaskConfig, Error> {
        let mut task = TaskConfig::named(&self.task)?;
        if let Some(scene) = &self.scene {
            scene.validate()?;
            if scene.boxes.len() != task.boxes.len()
                || std::mem::discriminant(&scene.goal) != std::mem::discriminant(&task.goal)
            {
                return Err(Error::invalid(
                    "scene",
                    format!("is not a scene of the {} task (its boxes or its goal differ)", self.task),
                ));
            }
            task = scene.clone();
        }
        if let Some(k) = self.configuration {
            task = task.only_configuration(k)?;
        }
        if self.drawn_scenes {
            let mut scenes = SceneDistribution::for_task(&task);
            scenes.behind_share = self.behind_share;
            scenes.detour_share = self.detour_share;
            scenes.detour_gain = self.detour_gain;
            if self.named_share > 0.0 {
                scenes.named = paper_scene_names(&self.task);
                scenes.named_share = self.named_share;
                scenes.named_noise = self.named_noise;
                scenes.named_physics = self.named_physics;
            }
            task.layout = Layout::Drawn { scenes };
        }
        task.approach_shaping = self.approach_shaping;
        task.energy_shaping = self.energy_shaping;
        task.budget = self.budget_rule;
        if let Some(r) = self.over_budget_reward {
            task.over_budget_reward = r;
        }
        task.start_noise = self.start_noise;
        task.shaping = self.shaping();
        if let Some(o) = self.observation {
            task.observation = o;
        }
        if let Some(d) = self.drive {
            task.robot.drive = d;
        }
        task.validate()?;
        Ok(task)
    }

    /// The PPO config it trains with (validated).
    pub fn ppo_config(&self) -> Result<PpoConfig, Error> {
        let mut c = PpoConfig::preset(&self.preset)?;
        c.total_steps = self.steps;
        c.threads = self.threads;
        if is_episode_cost(&self.task) && self.preset == "default" {
            c.ent_coef = MASS_ENT_COEF;
        }
        let o = &self.ppo;
        macro_rules! set {
            ($($field:ident),*) => {
                $(if let Some(v) = o.$field.clone() {
                    c.$field = v;
                })*
            };
        }
        set!(
            learning_rate,
            num_envs,
            num_steps,
            minibatch_size,
            update_epochs,
            ent_coef,
            gamma,
            gae_lambda,
            clip_coef,
            hidden,
            anneal_lr
        );
        c.budget = self.budget.clone();
        c.validate()?;
        Ok(c)
    }

    /// Checks the whole recipe: the task, the cost and the PPO settings.
    pub fn validate(&self) -> Result<(), Error> {
        check_range("budget_after", self.budget_after, 0.0, 1.0)?;
        check_range("behind_share", self.behind_share, 0.0, 1.0)?;
        if self.behind_share > 0.0 && !self.drawn_scenes {
            return Err(Error::invalid("behind_share", "needs drawn scenes"));
        }
        check_range("detour_share", self.detour_share, 0.0, 1.0)?;
        check_range("detour_gain", self.detour_gain, 1.0, 10.0)?;
        if self.detour_share > 0.0 && !self.drawn_scenes {
            return Err(Error::invalid("detour_share", "needs drawn scenes"));
        }
        check_range("named_share", self.named_share, 0.0, 1.0)?;
        check_range("named_noise", self.named_noise, 0.0, 1.0)?;
        if !self.drawn_scenes {
            if self.named_share > 0.0 {
                return Err(Error::invalid("named_share", "needs drawn scenes"));
            }
            if self.named_noise > 0.0 {
                return Err(Error::invalid("named_noise", "needs drawn scenes"));
            }
        }
        self.task_config()?;
        self.ppo_config()?;
        if self.budget.is_some() && self.cost != CostVariant::None {
            return Err(Error::invalid(
                "cost",
                format!(
                    "is {}, but a budget takes the place of the physical cost in the reward: use none",
                    self.cost.name()
                ),
            ));
        }
        Ok(())
    }

    /// The `pushwork train ...` command line that runs this recipe (`out` is the policy file).
    pub fn command(&self, out: &str) -> String {
        let mut c = format!(
            "pushwork train --task {} --cost {} --seed {} --steps {} --shaping {} --start-noise {}",
            self.task,
            self.cost.name(),
            self.seed,
            self.steps,
            self.shaping(),
            self.start_noise
        );
        if let Some(k) = self.configuration {
            c += &format!(" --configuration {k}");
        }
        if self.preset != "default" {
            c += &format!(" --preset {}", self.preset);
        }
        if let Some(o) = self.observation {
            c += &format!(" --observation {}", o.name());
        }
        if let Some(d) = self.drive {
            c += &format!(" --drive {}", d.name());
        }
        if self.drawn_scenes {
            c += " --scenes random";
        }
        if self.budget_rule.is_some() {
            c += &format!(" --budget-rule {}", self.budget_rule.label());
        }
        if let Some(r) = self.over_budget_reward {
            c += &format!(" --over-budget-reward {r}");
        }
        if self.approach_shaping != 0.0 {
            c += &format!(" --approach-shaping {}", self.approach_shaping);
        }
        if self.behind_share != 0.0 {
            c += &format!(" --behind-share {}", self.behind_share);
        }
        if self.detour_share != 0.0 {
            c += &format!(" --detour-share {}", self.detour_share);
        }
        if self.detour_gain != DETOUR_GAIN {
            c += &format!(" --detour-gain {}", self.detour_gain);
        }
        if self.named_share != 0.0 {
            c += &format!(" --named-share {}", self.named_share);
        }
        if self.named_noise != 0.0 {
            c += &format!(" --named-noise {}", self.named_noise);
        }
        if self.named_physics != NamedPhysics::Drawn {
            c += &format!(" --named-physics {}", self.named_physics.name());
        }
        if self.budget_after != 0.0 {
            c += &format!(" --budget-after {}", self.budget_after);
        }
        if self.energy_shaping != 0.0 {
            c += &format!(" --energy-shaping {}", self.energy_shaping);
        }
        if self.scene.is_some() {
            // The scene itself is in the policy file, as training.recipe.scene.
            c += " --scene scene.json";
        }
        if let Some(f) = &self.from {
            c += &format!(" --from {f}");
        }
        if let Some(b) = &self.budget {
            c += &format!(" --budget {}", b.joules);
            if b.energy != EnergyKind::Pushing {
                c += &format!(" --budget-cost {}", b.energy.name());
            }
            let d = BudgetConfig::new(b.joules, b.energy);
            if (b.kp, b.ki, b.kd) != (d.kp, d.ki, d.kd) {
                c += &format!(" --budget-gains {},{},{}", b.kp, b.ki, b.kd);
            }
            if let Some(s) = b.start_joules {
                c += &format!(" --budget-from {s} --budget-anneal {}", b.anneal_fraction);
            }
            if b.shape_cost {
                c += " --budget-shape";
            }
            if b.max_multiplier != d.max_multiplier {
                c += &format!(" --budget-max {}", b.max_multiplier);
            }
        }
        let o = &self.ppo;
        if o.anneal_lr == Some(false) {
            c += " --no-anneal-lr";
        }
        let mut flag = |name: &str, v: Option<String>| {
            if let Some(v) = v {
                c += &format!(" --{name} {v}");
            }
        };
        flag("lr", o.learning_rate.map(|x| x.to_string()));
        flag("num-envs", o.num_envs.map(|x| x.to_string()));
        flag("num-steps", o.num_steps.map(|x| x.to_string()));
        flag("minibatch", o.minibatch_size.map(|x| x.to_string()));
        flag("epochs", o.update_epochs.map(|x| x.to_string()));
        flag("ent-coef", o.ent_coef.map(|x| x.to_string()));
        flag("gamma", o.gamma.map(|x| x.to_string()));
        flag("gae-lambda", o.gae_lambda.map(|x| x.to_string()));
        flag("clip", o.clip_coef.map(|x| x.to_string()));
        flag(
            "hidden",
            o.hidden.as_ref().map(|h| h.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",")),
        );
        c + &format!(" --out {out}")
    }

    /// A trainer of this recipe, over fresh envs.
    pub fn trainer(&self) -> Result<Trainer<Env>, Error> {
        self.validate()?;
        let (task, ppo) = (self.task_config()?, self.ppo_config()?);
        let envs =
            (0..ppo.num_envs).map(|_| Env::new(task.clone(), self.cost)).collect::<Result<Vec<_>, _>>()?;
        Trainer::new(envs, ppo, self.seed)
    }

    /// A trainer of this recipe that starts from `start`'s policy (fine-tuning), which must have
    /// its architecture and observe what this recipe's task gives, or a part of it (the scene
    /// observation for `scene-descent`: the inputs it lacks start at zero weight,
    /// [`crate::rl::Policy::widened`]; natively, not in wasm).
    pub fn trainer_from(&self, start: &PolicyFile) -> Result<Trainer<Env>, Error> {
        let mut trainer = self.trainer()?;
        let names = trainer.envs().next().map(|e| e.observation_names()).unwrap_or_default();
        if start.observation == names {
            trainer.start_from(&start.policy)?;
        } else if start.observation.iter().all(|n| names.contains(n)) {
            // Native only: in wasm the widening cost 3,108 bytes and took the module over 1.5 MB.
            if cfg!(target_arch = "wasm32") {
                return Err(Error::invalid(
                    "from",
                    "the policy observes a part of this training's observation; widening it is for `pushwork train --from`, not the browser",
                ));
            }
            trainer.start_from(&start.policy.widened(&start.observation, &names)?)?;
        } else {
            return Err(Error::invalid(
                "from",
                "the policy observes other things than this training's task gives (train with its observation frame and task)",
            ));
        }
        Ok(trainer)
    }

    /// The policy file of a trainer of this recipe, recording `command`.
    pub fn policy_file(&self, trainer: &Trainer<Env>, command: String) -> Result<PolicyFile, Error> {
        Ok(PolicyFile::from_trainer(trainer, &self.task_config()?, self.cost, command))
    }

    /// Trains to the end, calling `progress` after every update; the policy file records
    /// `command`.
    pub fn train(&self, command: String, progress: impl FnMut(&UpdateStats)) -> Result<Trained, Error> {
        self.run(self.trainer()?, command, progress)
    }

    /// Trains `trainer` (of this recipe: [`Recipe::trainer`] or [`Recipe::trainer_from`]) to the
    /// end, calling `progress` after every update; the policy file records `command`.
    pub fn run(
        &self,
        mut trainer: Trainer<Env>,
        command: String,
        mut progress: impl FnMut(&UpdateStats),
    ) -> Result<Trained, Error> {
        let mut history = Vec::new();
        while !trainer.done() {
            self.stage(&mut trainer)?;
            let s = trainer.update()?;
            progress(&s);
            history.push(s);
        }
        Ok(Trained { file: self.policy_file(&trainer, command)?, history })
    }

    /// Sets the envs' budget rule for the next update: none before `budget_after` of training,
    /// the recipe's rule from then on.
    pub fn stage(&self, trainer: &mut Trainer<Env>) -> Result<(), Error> {
        if self.budget_after <= 0.0 || self.budget_rule.is_none() {
            return Ok(());
        }
        let state = trainer.state();
        let progress = state.global_step as f64 / state.config.total_steps as f64;
        let rule = if progress < self.budget_after { BudgetRule::None } else { self.budget_rule };
        for env in trainer.envs_mut() {
            if env.task().budget != rule {
                env.set_budget(rule)?;
            }
        }
        Ok(())
    }
}

/// Progress over a run of updates: the episodes that ended in them, their success rate and the
/// mean pushing energy of their successes (weighted by episodes, from each update's statistics).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Progress {
    /// Episodes that ended.
    pub episodes: usize,
    /// Their success rate (NaN if none).
    pub success_rate: f64,
    /// Mean pushing energy of the successful ones (NaN if none).
    pub success_energy: f64,
}

impl Progress {
    /// Combines the statistics of consecutive updates.
    pub fn of(updates: &[UpdateStats]) -> Progress {
        let (mut eps, mut succ, mut energy) = (0usize, 0.0f64, 0.0f64);
        for u in updates.iter().filter(|u| u.episodes > 0) {
            eps += u.episodes;
            let s = u.success_rate * u.episodes as f64;
            succ += s;
            if s > 0.0 {
                energy += u.success_energy * s;
            }
        }
        Progress {
            episodes: eps,
            success_rate: if eps > 0 { succ / eps as f64 } else { f64::NAN },
            success_energy: if succ > 0.0 { energy / succ } else { f64::NAN },
        }
    }
}
