//! Evaluation of a policy: greedy (or sampled) episodes and the paper's metrics (success rate, energy of
//! successful episodes, alpha(tau) on the friction task, which box is pushed per configuration on
//! the mass task), in the task's own scenes, one named scene of the paper, or scenes drawn from the
//! task's distribution, with or without an energy budget. [`evaluate`] runs the episodes
//! ([`run_episodes`]) and then builds the report ([`EvalReport::of`]).

mod scripted;

pub use self::scripted::scripted_push_steps;

use rand_xoshiro::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::env::{Env, EpisodeSummary};
use crate::error::Error;
use crate::io::PolicyFile;
use crate::math::SeededRng;
use crate::rl::{Policy, PolicyScratch};
use crate::task::named_scene;
use crate::task::BudgetRule;
use crate::task::Edits;
use crate::task::SceneDistribution;
use crate::task::START_NOISE;
use crate::task::{slippery_band_reaches_goal, straight_energy};
use crate::task::{CostVariant, EnergyKind};
use crate::task::{Goal, Layout, TaskConfig};

/// An energy budget to report against: joules of one kind of energy.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergyBudget {
    /// The budget (J).
    pub joules: f64,
    /// The energy it counts.
    pub energy: EnergyKind,
}

/// Where the evaluation's episodes happen.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", try_from = "RawEvalScenes")]
pub enum EvalScenes {
    /// The task's own scenes: its starts or configurations (default).
    #[default]
    Task,
    /// Scenes drawn from the task's distribution (its own if it draws scenes, without its named
    /// members and its share of detour draws, else the default of its kind,
    /// [`SceneDistribution::for_task`]): episode i draws with `seed + i`.
    Random {
        /// The seed of the first episode's scene.
        seed: u64,
    },
    /// One named scene of the paper's ([`named_scene`]), every episode.
    Named {
        /// Its name.
        name: String,
    },
}

/// [`EvalScenes`] as read ([`crate::math::tagged`]): its kind and every variant's fields.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvalScenes {
    kind: EvalScenesKind,
    seed: Option<u64>,
    name: Option<String>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum EvalScenesKind {
    Task,
    Random,
    Named,
}

impl TryFrom<RawEvalScenes> for EvalScenes {
    type Error = String;
    fn try_from(r: RawEvalScenes) -> Result<Self, String> {
        use crate::math::tagged::kind;
        let given = [("seed", r.seed.is_some()), ("name", r.name.is_some())];
        Ok(match r.kind {
            EvalScenesKind::Task => {
                kind("task", &given, &[])?;
                EvalScenes::Task
            }
            EvalScenesKind::Random => {
                let k = kind("random", &given, &["seed"])?;
                EvalScenes::Random { seed: k.need("seed", r.seed)? }
            }
            EvalScenesKind::Named => {
                let k = kind("named", &given, &["name"])?;
                EvalScenes::Named { name: k.need("name", r.name)? }
            }
        })
    }
}

/// How to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvalOptions {
    /// Episodes (default: 30, the paper's).
    pub episodes: usize,
    /// Seed of the first episode; episode i uses seed + i (default: 0).
    pub seed: u64,
    /// Start noise of the evaluation episodes (m and rad). With a fixed start and a greedy policy
    /// every episode would be the same one, so evaluation jitters the starts (default:
    /// [`START_NOISE`]).
    pub start_noise: f64,
    /// Keep the robot's and boxes' paths, and each drawn scene (default: false).
    pub trajectories: bool,
    /// The energy budget to report the share of episodes within, for policies that do not see a
    /// budget (default: each episode's own budget; [`evaluate_file`] takes a Lagrangian budget
    /// policy's own when the episodes have none).
    pub budget: Option<EnergyBudget>,
    /// The energy budget each episode is given, seen by a policy of the scene observation and
    /// ending an episode that spends more (default: none).
    pub budget_rule: BudgetRule,
    /// Physics edits applied to the task before the episodes (mu, masses, drive; default none;
    /// not with drawn scenes).
    pub edits: Edits,
    /// Run every episode in this start configuration of a turned layout (default: none, episode
    /// i runs configuration i mod count).
    pub configuration: Option<usize>,
    /// The scenes (default: the task's own).
    pub scenes: EvalScenes,
    /// In a mass task, also time a scripted push of each box ([`scripted::scripted_push_steps`]),
    /// to tell which box is the quicker (default: false).
    pub scripted: bool,
    /// Draw each action from the policy's distribution, as training does, instead of taking the
    /// most probable one (default: false, greedy). The draws are seeded by the episode's seed, in
    /// a stream of their own, so a sampled evaluation is as repeatable as a greedy one.
    pub sampled: bool,
    /// With drawn scenes of the friction task: draw only scenes where a detour along the
    /// slippery band pays, a straight push costing at least this many times the scene's least
    /// energy (`SceneDistribution::detour_gain`; default: none, every drawn scene).
    pub detour_gain: Option<f64>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            episodes: 30,
            seed: 0,
            start_noise: START_NOISE,
            trajectories: false,
            budget: None,
            budget_rule: BudgetRule::None,
            edits: Edits::default(),
            configuration: None,
            scenes: EvalScenes::Task,
            scripted: false,
            sampled: false,
            detour_gain: None,
        }
    }
}

/// One evaluation episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalEpisode {
    /// The summary of the episode.
    pub summary: EpisodeSummary,
    /// Robot path (when asked for).
    pub robot_path: Vec<[f32; 2]>,
    /// Box paths (when asked for).
    pub box_paths: Vec<Vec<[f32; 2]>>,
    /// The scene it ran in (drawn or named scenes, when trajectories are asked for).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<TaskConfig>,
    /// Each box's least energy at the start (J, config order).
    #[serde(default)]
    pub box_least: Vec<f64>,
    /// Each box's mass (kg, config order).
    #[serde(default)]
    pub masses: Vec<f64>,
    /// The energy of pushing box 0 straight to the goal region (J; NaN in a circle task).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub straight_energy: f64,
    /// Whether the goal region has a place for box 0 wholly on the lower-mu band.
    #[serde(default)]
    pub slippery_reaches_goal: bool,
    /// The steps of a scripted push of each box out of the circle (mass tasks, when asked for;
    /// none where the script fails).
    #[serde(default)]
    pub scripted_steps: Vec<Option<u32>>,
    /// The action of every step, by index (when trajectories are asked for).
    #[serde(default)]
    pub actions: Vec<u8>,
}

impl EvalEpisode {
    /// The lightest box (config index; the first of equals).
    pub fn lighter(&self) -> usize {
        (0..self.masses.len()).fold(0, |a, i| if self.masses[i] < self.masses[a] { i } else { a })
    }

    /// The box a scripted push takes out at least 10% sooner than every other, if there is one.
    pub fn quicker(&self) -> Option<usize> {
        let steps: Vec<u32> = self.scripted_steps.iter().map(|s| s.unwrap_or(u32::MAX)).collect();
        let best = (0..steps.len()).min_by_key(|&i| steps[i])?;
        let clear =
            steps.iter().enumerate().all(|(i, &s)| i == best || (s as f64) >= 1.1 * steps[best] as f64);
        (clear && steps[best] != u32::MAX).then_some(best)
    }

    /// The episode's budget to measure against: its own, else the report's.
    fn budget(&self, report: Option<EnergyBudget>) -> Option<EnergyBudget> {
        self.summary.budget.map(|joules| EnergyBudget { joules, energy: EnergyKind::Pushing }).or(report)
    }
}

/// Per-configuration counts of the mass task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ConfigurationCounts {
    /// Configuration index.
    pub configuration: usize,
    /// Episodes run in it.
    pub episodes: usize,
    /// Successful ones.
    pub successes: usize,
    /// Successful ones that pushed the heavy box out.
    pub heavy: usize,
}

/// The metrics of an evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Task name.
    pub task: String,
    /// Episodes run.
    pub episodes: usize,
    /// Fraction that succeeded (reached the goal within any budget they had).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub success_rate: f64,
    /// Mean pushing energy E(tau) of the successful episodes (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_energy: f64,
    /// Mean exact friction work of the successful episodes (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_exact_work: f64,
    /// Mean robot energy of the successful episodes (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_robot_energy: f64,
    /// Mean return (the paper's reward).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_return: f64,
    /// alpha(tau) of each successful episode (friction task; episodes on a floor of one mu, where
    /// it is undefined, left out).
    pub alpha: Vec<f64>,
    /// Median of `alpha` (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub median_alpha: f64,
    /// Mean path of box 0 on the rougher band over the successful episodes (m; NaN if none on a
    /// two-band floor).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub mean_rough_path: f64,
    /// Fraction of successful episodes that pushed the heavy box (mass task; NaN otherwise).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub heavy_rate: f64,
    /// Per configuration (mass task).
    pub configurations: Vec<ConfigurationCounts>,
    /// Mean steps per episode.
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_steps: f64,
    /// Mean pushing energy over every episode, failures included (J).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub mean_energy_all: f64,
    /// The 90th percentile of the pushing energy over every episode (J).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub energy_p90: f64,
    /// Mean least energy of the scenes at the start (J).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub mean_least_energy: f64,
    /// Mean of each successful episode's energy over its scene's least energy (NaN if none).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub mean_energy_ratio: f64,
    /// The budget the report measured against, where the episodes had none of their own (J; NaN
    /// without one).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub budget: f64,
    /// The energy the budget counts (none without a budget).
    pub budget_energy: Option<EnergyKind>,
    /// Fraction of episodes, failures included, that spent at most their budget: each episode's
    /// own, else the report's (NaN without either).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub within_budget: f64,
    /// Fraction of episodes that ended by spending more than their budget.
    #[serde(default, deserialize_with = "crate::math::nan_or_f64")]
    pub over_budget_rate: f64,
    /// Fraction of successful episodes that pushed the lightest box out (mass task; NaN
    /// otherwise).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub lighter_rate: f64,
    /// Over the successful episodes whose scene has a quicker box (scripted pushes asked for): the
    /// fraction that pushed it (NaN if none).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub quicker_rate: f64,
    /// Every episode.
    pub runs: Vec<EvalEpisode>,
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = xs.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// The median of finite values (NaN if none).
pub fn median(xs: &[f64]) -> f64 {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The `q` quantile of finite values (nearest rank; NaN if none): 0.9 gives the value that 90% of
/// them do not exceed.
pub fn percentile(xs: &[f64], q: f64) -> f64 {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let rank = (q * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

/// The most episodes one evaluation runs.
pub const MAX_EPISODES: usize = 100_000;

/// The scene of episode `i`: the task's own (with the options' edits and configuration), a named
/// one, or one drawn from the task's distribution; with the options' start noise and budget.
fn episode_scene(task: &TaskConfig, opts: &EvalOptions, i: usize) -> Result<TaskConfig, Error> {
    let mut cfg = match &opts.scenes {
        EvalScenes::Task => {
            let mut cfg = opts.edits.apply(task.clone())?;
            if let Some(k) = opts.configuration {
                cfg = cfg.only_configuration(k)?;
            }
            cfg
        }
        EvalScenes::Named { name } => {
            let mut cfg = opts.edits.apply(with_frame(named_scene(name)?, task))?;
            if let Some(k) = opts.configuration {
                cfg = cfg.only_configuration(k)?;
            }
            cfg
        }
        EvalScenes::Random { seed } => {
            if !opts.edits.is_empty() || opts.configuration.is_some() {
                return Err(Error::invalid(
                    "scenes",
                    "drawn scenes take no edits or configuration: the distribution draws them",
                ));
            }
            let mut scenes = match &task.layout {
                Layout::Drawn { scenes } => scenes.without_named(),
                _ => SceneDistribution::for_task(task),
            };
            if let Some(gain) = opts.detour_gain {
                scenes.detour_share = 1.0;
                scenes.detour_gain = gain;
            } else {
                scenes.detour_share = 0.0;
            }
            scenes.draw_seeded(task, seed.wrapping_add(i as u64))?
        }
    };
    cfg.start_noise = opts.start_noise;
    cfg.shaping = 0.0;
    cfg.budget = opts.budget_rule;
    cfg.validate()?;
    Ok(cfg)
}

/// A named scene observed and rewarded as the policy's task is.
fn with_frame(mut scene: TaskConfig, task: &TaskConfig) -> TaskConfig {
    scene.observation = task.observation;
    scene.robot = task.robot;
    scene.min_push_travel = task.min_push_travel;
    scene.over_budget_reward = task.over_budget_reward;
    scene
}

/// Mixed into an episode's seed to seed its sampled actions apart from its env's draws.
const SAMPLED_STREAM: u64 = 0x5a3d_1e0b_77c4_92f1;

/// Runs the greedy (or sampled) episodes of `policy` on `task` that `opts` asks for. On a turned layout
/// episode i runs configuration `i mod count`, so that every configuration is visited alike.
pub fn run_episodes(
    policy: &Policy,
    task: &TaskConfig,
    variant: CostVariant,
    opts: &EvalOptions,
) -> Result<Vec<EvalEpisode>, Error> {
    if opts.episodes == 0 || opts.episodes > MAX_EPISODES {
        return Err(Error::invalid("episodes", format!("must be 1 to {MAX_EPISODES}")));
    }
    opts.budget_rule.validate()?;
    if let Some(gain) = opts.detour_gain {
        if !matches!(opts.scenes, EvalScenes::Random { .. }) || !matches!(task.goal, Goal::Region { .. }) {
            return Err(Error::invalid(
                "detour_gain",
                "needs drawn scenes of the friction task (scenes random)",
            ));
        }
        crate::math::check_range("detour_gain", gain, 1.0, 10.0)?;
    }
    let mut scratch = PolicyScratch::default();
    let mut runs = Vec::with_capacity(opts.episodes);
    let mut env: Option<Env> = None;
    for i in 0..opts.episodes {
        let seed = opts.seed.wrapping_add(i as u64);
        let cfg = episode_scene(task, opts, i)?;
        // One env for the task's own scenes (its normaliser carries over, as in training); a fresh
        // one per drawn or named scene.
        if env.is_none() || opts.scenes != EvalScenes::Task {
            env = Some(Env::new(cfg.clone(), variant)?);
        }
        let env = env.as_mut().expect("made above");
        if policy.observation_size() != env.observation_size() || policy.action_count() != env.action_count()
        {
            return Err(Error::invalid("policy", "does not fit the task's observation or actions"));
        }
        match cfg.layout {
            Layout::Turned { .. } => env.reset_with(seed, Some(i % cfg.configuration_count()))?,
            _ => env.reset(seed)?,
        };
        let start = env.config().clone();
        let fp0 = env.world().expect("reset").footprint(0);
        let mut draws = SeededRng::seed_from_u64(seed ^ SAMPLED_STREAM);
        let mut actions = vec![];
        loop {
            let a = if opts.sampled {
                policy.act_sampled(env.obs(), &mut scratch, &mut draws)
            } else {
                policy.act_greedy(env.obs(), &mut scratch)
            };
            if opts.trajectories {
                actions.push(a as u8);
            }
            let s = env.step(a as i64)?;
            if s.terminated || s.truncated {
                break;
            }
        }
        let rec = env.recorder();
        let scripted_steps = if opts.scripted && matches!(start.goal, Goal::LeaveCircle { .. }) {
            let mut fixed = start.clone();
            if let Layout::Turned { .. } = fixed.layout {
                fixed = fixed.only_configuration(rec.summary.configuration)?;
            }
            (0..fixed.boxes.len())
                .map(|b| scripted::scripted_push_steps(&fixed, b, seed))
                .collect::<Result<Vec<_>, _>>()?
        } else {
            vec![]
        };
        runs.push(EvalEpisode {
            summary: rec.summary,
            robot_path: if opts.trajectories { rec.robot_path.clone() } else { vec![] },
            box_paths: if opts.trajectories { rec.box_paths.clone() } else { vec![] },
            scene: (opts.trajectories && opts.scenes != EvalScenes::Task).then(|| start.clone()),
            box_least: env.box_least_energies().to_vec(),
            masses: start.boxes.iter().map(|b| b.mass).collect(),
            straight_energy: straight_energy(&start, &fp0),
            slippery_reaches_goal: slippery_band_reaches_goal(&start, &fp0),
            scripted_steps,
            actions,
        });
    }
    Ok(runs)
}

impl EvalReport {
    /// Over the successes whose scene has a quicker box that is not the lightest, where time and
    /// energy disagree (scripted pushes asked for): the fraction that pushed the quicker box, and
    /// how many such successes there are (NaN and 0 without any). `quicker_rate` mixes these with
    /// the scenes where the light box is also the quick one.
    pub fn quicker_where_heavier(&self) -> (f64, usize) {
        let split: Vec<(&EvalEpisode, usize)> = self.heavier_quicker().collect();
        (mean(split.iter().map(|(r, q)| (r.summary.pushed_out == Some(*q)) as u8 as f64)), split.len())
    }

    /// Over the same successes as [`EvalReport::quicker_where_heavier`]: how many pushed another
    /// box out in more steps than the script took with the quicker one. The script's steps bound
    /// that box's least time from above, so each of these is a choice proven slower, and
    /// `(n - slower) / n` bounds from above the share that went to the quicker box, however much
    /// quicker the policy pushes than the script. Returns `(slower, n)`.
    pub fn proven_slower_where_heavier(&self) -> (usize, usize) {
        let (mut slower, mut n) = (0, 0);
        for (r, q) in self.heavier_quicker() {
            n += 1;
            let script = r.scripted_steps[q].unwrap_or(u32::MAX);
            slower += (r.summary.pushed_out != Some(q) && r.summary.steps > script) as usize;
        }
        (slower, n)
    }

    /// The successes whose scene has a quicker box that is not the lightest, with that box.
    fn heavier_quicker(&self) -> impl Iterator<Item = (&EvalEpisode, usize)> {
        self.runs
            .iter()
            .filter(|r| r.summary.success)
            .filter_map(|r| r.quicker().filter(|&q| q != r.lighter()).map(|q| (r, q)))
    }

    /// The report of a task's evaluation episodes (`budget`: the one to measure against where an
    /// episode has none of its own).
    pub fn of(task: &TaskConfig, runs: Vec<EvalEpisode>, budget: Option<EnergyBudget>) -> EvalReport {
        let is_mass = matches!(task.goal, Goal::LeaveCircle { .. });
        let ok = || runs.iter().filter(|r| r.summary.success);
        let alpha: Vec<f64> =
            if is_mass { vec![] } else { ok().map(|r| r.summary.alpha).filter(|a| a.is_finite()).collect() };
        let count = task.configuration_count();
        let mut configs: Vec<ConfigurationCounts> =
            (0..count).map(|c| ConfigurationCounts { configuration: c, ..Default::default() }).collect();
        for r in &runs {
            if let Some(c) = configs.get_mut(r.summary.configuration) {
                c.episodes += 1;
                c.successes += r.summary.success as usize;
                c.heavy += (r.summary.heavy_chosen == Some(true)) as usize;
            }
        }
        let budgets: Vec<(f64, f64)> = runs
            .iter()
            .filter_map(|r| r.budget(budget).map(|b| (r.summary.energy(b.energy), b.joules)))
            .collect();
        let quick: Vec<&EvalEpisode> = ok().filter(|r| r.quicker().is_some()).collect();
        EvalReport {
            task: task.name.clone(),
            episodes: runs.len(),
            success_rate: mean(runs.iter().map(|r| r.summary.success as u8 as f64)),
            mean_energy: mean(ok().map(|r| r.summary.pushing_energy)),
            mean_exact_work: mean(ok().map(|r| r.summary.exact_work)),
            mean_robot_energy: mean(ok().map(|r| r.summary.robot_energy)),
            mean_return: mean(runs.iter().map(|r| r.summary.episode_return)),
            median_alpha: median(&alpha),
            alpha,
            mean_rough_path: mean(ok().map(|r| r.summary.rough_path).filter(|x| x.is_finite())),
            heavy_rate: if is_mass {
                mean(ok().map(|r| (r.summary.heavy_chosen == Some(true)) as u8 as f64))
            } else {
                f64::NAN
            },
            configurations: if is_mass { configs } else { vec![] },
            mean_steps: mean(runs.iter().map(|r| r.summary.steps as f64)),
            mean_energy_all: mean(runs.iter().map(|r| r.summary.pushing_energy)),
            energy_p90: percentile(&runs.iter().map(|r| r.summary.pushing_energy).collect::<Vec<_>>(), 0.9),
            mean_least_energy: mean(runs.iter().map(|r| r.summary.least_energy).filter(|x| x.is_finite())),
            mean_energy_ratio: mean(
                ok().filter(|r| r.summary.least_energy > 0.0)
                    .map(|r| r.summary.pushing_energy / r.summary.least_energy),
            ),
            budget: budget.map_or(f64::NAN, |b| b.joules),
            budget_energy: budget.map(|b| b.energy),
            within_budget: if budgets.is_empty() {
                f64::NAN
            } else {
                mean(budgets.iter().map(|(e, b)| (e <= b) as u8 as f64))
            },
            over_budget_rate: mean(runs.iter().map(|r| r.summary.over_budget as u8 as f64)),
            lighter_rate: if is_mass {
                mean(ok().map(|r| (r.summary.pushed_out == Some(r.lighter())) as u8 as f64))
            } else {
                f64::NAN
            },
            quicker_rate: mean(quick.iter().map(|r| (r.summary.pushed_out == r.quicker()) as u8 as f64)),
            runs,
        }
    }
}

/// Runs greedy episodes of `policy` on `task` and reports them ([`run_episodes`], then
/// [`EvalReport::of`]).
pub fn evaluate(
    policy: &Policy,
    task: &TaskConfig,
    variant: CostVariant,
    opts: &EvalOptions,
) -> Result<EvalReport, Error> {
    let runs = run_episodes(policy, task, variant, opts)?;
    let cfg = opts.edits.apply(task.clone())?;
    Ok(EvalReport::of(&cfg, runs, opts.budget))
}

/// Evaluates a policy file on the task it was trained on, with the cost variant it was trained
/// with (the one evaluation the CLI, `reproduce` and the browser all use).
pub fn evaluate_file(file: &PolicyFile, opts: &EvalOptions) -> Result<EvalReport, Error> {
    let task = file
        .task_config
        .as_ref()
        .ok_or_else(|| Error::invalid("task_config", "is missing: not a pushing-task policy"))?;
    let mut opts = opts.clone();
    if opts.budget.is_none() && opts.budget_rule.is_none() {
        opts.budget =
            file.training.config.budget.as_ref().map(|b| EnergyBudget { joules: b.joules, energy: b.energy });
    }
    evaluate(&file.policy, task, file.cost.unwrap_or(CostVariant::None), &opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A successful mass episode: two boxes of `masses`, box `out` pushed out in `steps`, the
    /// script's steps per box.
    fn episode(masses: [f64; 2], out: usize, steps: u32, script: [Option<u32>; 2]) -> EvalEpisode {
        EvalEpisode {
            summary: EpisodeSummary { success: true, steps, pushed_out: Some(out), ..Default::default() },
            robot_path: vec![],
            box_paths: vec![],
            scene: None,
            box_least: vec![],
            masses: masses.to_vec(),
            straight_energy: f64::NAN,
            slippery_reaches_goal: false,
            scripted_steps: script.to_vec(),
            actions: vec![],
        }
    }

    #[test]
    fn a_choice_is_proven_slower_only_when_the_script_beats_it_with_the_quicker_box() {
        let task = TaskConfig::mass();
        let runs = vec![
            // The heavy box (1) is the quicker by the script (20 against 50 steps).
            episode([10.0, 30.0], 0, 35, [Some(50), Some(20)]), // light, slower than the script's 20
            episode([10.0, 30.0], 0, 18, [Some(50), Some(20)]), // light, quicker than the script's 20
            episode([10.0, 30.0], 1, 25, [Some(50), Some(20)]), // the quicker box: never slower
            episode([30.0, 10.0], 1, 40, [Some(12), Some(60)]), // order swapped: box 0 the quicker
            // The light box is also the quicker: not counted.
            episode([10.0, 30.0], 1, 90, [Some(20), Some(50)]),
            // No clear quicker box (within 10%): not counted.
            episode([10.0, 30.0], 0, 90, [Some(50), Some(47)]),
        ];
        let mut failed = episode([10.0, 30.0], 0, 400, [Some(50), Some(20)]);
        failed.summary.success = false;
        let report = EvalReport::of(&task, [runs, vec![failed]].concat(), None);
        assert_eq!(report.proven_slower_where_heavier(), (2, 4));
        assert_eq!(report.quicker_where_heavier(), (0.25, 4));
    }
}
