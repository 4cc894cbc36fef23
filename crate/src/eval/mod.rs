//! Evaluation of a policy: greedy episodes and the paper's metrics (success rate, energy of
//! successful episodes, alpha(tau) on the friction task, which box is pushed per configuration on
//! the mass task).

use serde::{Deserialize, Serialize};

use crate::env::{Env, EpisodeSummary};
use crate::error::Error;
use crate::io::policy_file::PolicyFile;
use crate::rl::policy::{Policy, PolicyScratch};
use crate::task::config::{Goal, Layout, TaskConfig};
use crate::task::cost::{CostVariant, EnergyKind};
use crate::task::edits::Edits;

/// How to evaluate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvalOptions {
    /// Episodes (default: 30, the paper's).
    pub episodes: usize,
    /// Seed of the first episode; episode i uses seed + i (default: 0).
    pub seed: u64,
    /// Start noise of the evaluation episodes (m and rad). With a fixed start and a greedy policy
    /// every episode would be the same one, so evaluation jitters the starts (default: 0.05).
    pub start_noise: f64,
    /// Keep the robot's and boxes' paths (default: false).
    pub trajectories: bool,
    /// The energy budget to report the share of episodes within (J, and the energy it counts);
    /// [`evaluate_file`] takes a budget policy's own when this is none (default: none).
    pub budget: Option<(f64, EnergyKind)>,
    /// Physics edits applied to the task before the episodes (mu, masses, drive; default none).
    pub edits: Edits,
    /// Run every episode in this start configuration of a turned layout (default: none, episode
    /// i runs configuration i mod count).
    pub configuration: Option<usize>,
}

impl Default for EvalOptions {
    fn default() -> Self {
        EvalOptions {
            episodes: 30,
            seed: 0,
            start_noise: 0.05,
            trajectories: false,
            budget: None,
            edits: Edits::default(),
            configuration: None,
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
    /// Fraction that succeeded.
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
    /// alpha(tau) of each successful episode (friction task).
    pub alpha: Vec<f64>,
    /// Median of `alpha` (NaN if none).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub median_alpha: f64,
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
    /// The budget the report measured against (J; NaN without one).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub budget: f64,
    /// The energy the budget counts (none without a budget).
    pub budget_energy: Option<EnergyKind>,
    /// Fraction of episodes, failures included, that spent at most the budget (NaN without one).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub within_budget: f64,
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

/// Runs greedy episodes of `policy` on `task`. On a turned layout episode i runs configuration
/// `i mod count`, so that every configuration is visited alike.
pub fn evaluate(
    policy: &Policy,
    task: &TaskConfig,
    variant: CostVariant,
    opts: &EvalOptions,
) -> Result<EvalReport, Error> {
    if opts.episodes == 0 || opts.episodes > 100_000 {
        return Err(Error::invalid("episodes", "must be 1 to 100000"));
    }
    let mut cfg = opts.edits.apply(task.clone())?;
    if let Some(k) = opts.configuration {
        cfg = cfg.only_configuration(k)?;
    }
    cfg.start_noise = opts.start_noise;
    cfg.shaping = 0.0;
    let mut env = Env::new(cfg.clone(), variant)?;
    if policy.observation_size() != env.observation_size() || policy.action_count() != env.action_count() {
        return Err(Error::invalid("policy", "does not fit the task's observation or actions"));
    }
    let count = cfg.configuration_count();
    let mut scratch = PolicyScratch::default();
    let mut runs = Vec::with_capacity(opts.episodes);
    let mut configs: Vec<ConfigurationCounts> =
        (0..count).map(|c| ConfigurationCounts { configuration: c, ..Default::default() }).collect();
    for i in 0..opts.episodes {
        let seed = opts.seed.wrapping_add(i as u64);
        match cfg.layout {
            Layout::Turned { .. } => env.reset_with(seed, Some(i % count))?,
            _ => env.reset(seed)?,
        };
        loop {
            let a = policy.act_greedy(env.obs(), &mut scratch);
            let s = env.step(a as i64)?;
            if s.terminated || s.truncated {
                break;
            }
        }
        let rec = env.recorder();
        let summary = rec.summary;
        if let Some(c) = configs.get_mut(summary.configuration) {
            c.episodes += 1;
            c.successes += summary.success as usize;
            c.heavy += (summary.heavy_chosen == Some(true)) as usize;
        }
        runs.push(EvalEpisode {
            summary,
            robot_path: if opts.trajectories { rec.robot_path.clone() } else { vec![] },
            box_paths: if opts.trajectories { rec.box_paths.clone() } else { vec![] },
        });
    }
    let ok = || runs.iter().filter(|r| r.summary.success);
    let alpha: Vec<f64> = if matches!(cfg.goal, Goal::Region { .. }) {
        ok().map(|r| r.summary.alpha).collect()
    } else {
        vec![]
    };
    let is_mass = matches!(cfg.goal, Goal::LeaveCircle { .. });
    Ok(EvalReport {
        task: cfg.name.clone(),
        episodes: runs.len(),
        success_rate: mean(runs.iter().map(|r| r.summary.success as u8 as f64)),
        mean_energy: mean(ok().map(|r| r.summary.pushing_energy)),
        mean_exact_work: mean(ok().map(|r| r.summary.exact_work)),
        mean_robot_energy: mean(ok().map(|r| r.summary.robot_energy)),
        mean_return: mean(runs.iter().map(|r| r.summary.episode_return)),
        median_alpha: median(&alpha),
        alpha,
        heavy_rate: if is_mass {
            mean(ok().map(|r| (r.summary.heavy_chosen == Some(true)) as u8 as f64))
        } else {
            f64::NAN
        },
        configurations: if is_mass { configs } else { vec![] },
        mean_steps: mean(runs.iter().map(|r| r.summary.steps as f64)),
        mean_energy_all: mean(runs.iter().map(|r| r.summary.pushing_energy)),
        energy_p90: percentile(&runs.iter().map(|r| r.summary.pushing_energy).collect::<Vec<_>>(), 0.9),
        budget: opts.budget.map_or(f64::NAN, |b| b.0),
        budget_energy: opts.budget.map(|b| b.1),
        within_budget: match opts.budget {
            Some((joules, kind)) => {
                mean(runs.iter().map(|r| (r.summary.energy(kind) <= joules) as u8 as f64))
            }
            None => f64::NAN,
        },
        runs,
    })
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

/// Evaluates a policy file on the task it was trained on, with the cost variant it was trained
/// with (the one evaluation the CLI, `reproduce` and the browser all use).
pub fn evaluate_file(file: &PolicyFile, opts: &EvalOptions) -> Result<EvalReport, Error> {
    let task = file
        .task_config
        .as_ref()
        .ok_or_else(|| Error::invalid("task_config", "is missing: not a pushing-task policy"))?;
    let mut opts = opts.clone();
    if opts.budget.is_none() {
        opts.budget = file.training.config.budget.as_ref().map(|b| (b.joules, b.energy));
    }
    evaluate(&file.policy, task, file.cost.unwrap_or(CostVariant::None), &opts)
}
