//! The JavaScript facade (wasm32 only): thin wasm-bindgen classes over the core ([`env`],
//! [`policy`], [`trainer`], [`render`]) and a few functions. One casing crosses the boundary,
//! camelCase, in and out ([`convert`]); every argument is checked for type and range and every
//! call that can fail returns `Result<_, JsError>`, so bad input becomes a JS `Error` naming the
//! problem and the module keeps working; long calls have documented limits. The TypeScript
//! declarations of every options and result object are below (`TYPES`).

mod convert;
mod env;
mod policy;
mod render;
mod trainer;

pub use self::env::JsEnv;
pub use self::policy::JsPolicy;
pub use self::render::JsRenderer;
pub use self::trainer::JsTrainer;

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::env::observation_size;
use crate::env::Env;
use crate::eval::{evaluate, EnergyBudget, EvalOptions, EvalScenes};
use crate::io::MAX_POLICY_BYTES;
use crate::math::Range;
use crate::math::SeededRng;
use crate::sim::MAX_BOXES;
use crate::sim::{Action, DriveModel};
use crate::task::BudgetRule;
use crate::task::START_NOISE;
use crate::task::{named_scene, scene_names};
use crate::task::{CostVariant, EnergyKind};
use crate::task::{
    Layout, ObservationFrame, SceneDistribution, TaskConfig, MASS_LIMITS, MAX_CONFIG_BYTES, MU_LIMITS,
};
use crate::train::training_shaping;
use crate::train::MAX_CHECKPOINT_BYTES;
use crate::web::convert::{bad, from_js, integer, js, options, string, to_js, MAX_SAFE_INTEGER};
use crate::web::env::EnvOptions;

/// Most episodes one `evaluatePolicy` call may run.
pub const MAX_EVAL_EPISODES: usize = 1000;
/// Most physics substeps one `evaluatePolicy` call may run at worst (episodes x maxSteps x
/// substeps; the default, 30 episodes of 400 steps of 10 substeps, is 120,000): about a minute.
pub const MAX_EVAL_SUBSTEPS: f64 = 1e7;
/// Most env steps one `rolloutDigest` or `benchEnv` call may run.
pub const MAX_STEPS_PER_CALL: u32 = 1_000_000;

/// Turns panics into readable console errors (the facade should never panic; this is the net).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The options of `evaluatePolicy`.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct EvalJsOptions {
    /// Episodes (1 to 1000; default 30).
    episodes: usize,
    /// Seed of the first episode (default 0).
    seed: u64,
    /// Start noise (default 0.05).
    start_noise: f64,
    /// Report the share of episodes within this budget (J; default: a budget policy's own).
    budget: Option<f64>,
    /// The energy that budget counts (default: pushing).
    budget_energy: Option<EnergyKind>,
    /// Keep the paths (default false).
    trajectories: bool,
    /// Run every episode in this start configuration (default: episode i runs configuration i
    /// mod count).
    configuration: Option<usize>,
    /// Physics edits, as `new Env`'s options (mu, masses, drive, a whole config).
    env: EnvOptions,
    /// Scenes: "task" (default), "random" (drawn: episode i with `sceneSeed + i`), or a named
    /// scene of the paper's.
    scenes: Option<String>,
    /// The seed of the first drawn scene (default 0).
    scene_seed: u64,
    /// The budget each episode is given: "none" (default), "90J" or "1.3x".
    budget_rule: Option<String>,
    /// Time a scripted push of each box too (mass tasks; default false).
    scripted: bool,
    /// Draw each action from the policy's distribution instead of the most probable (default
    /// false: greedy), seeded by the episode's seed.
    sampled: bool,
    /// With drawn scenes of the friction task: only scenes where a detour along the slippery
    /// band pays this many times the least energy (default: every drawn scene).
    detour_gain: Option<f64>,
}

impl Default for EvalJsOptions {
    fn default() -> Self {
        let o = EvalOptions::default();
        EvalJsOptions {
            episodes: o.episodes,
            seed: o.seed,
            start_noise: o.start_noise,
            budget: None,
            budget_energy: None,
            trajectories: false,
            configuration: None,
            env: EnvOptions::default(),
            scenes: None,
            scene_seed: 0,
            budget_rule: None,
            scripted: false,
            sampled: false,
            detour_gain: None,
        }
    }
}

/// Runs greedy (or sampled) episodes of a policy on the task it was trained for (with the physics edits of
/// `options.env`): the evaluation report (success rate, energies, alpha per episode, heavy-box
/// counts per configuration, the share within a budget).
#[wasm_bindgen(js_name = evaluatePolicy, unchecked_return_type = "EvalReport")]
pub fn evaluate_policy(
    policy: &JsPolicy,
    #[wasm_bindgen(unchecked_optional_param_type = "EvalOptions")] options_: JsValue,
) -> Result<JsValue, JsError> {
    let o: EvalJsOptions = options(&options_, "evaluation options")?;
    if o.episodes == 0 || o.episodes > MAX_EVAL_EPISODES {
        return Err(bad(
            "evaluation options",
            format!("episodes: 1 to {MAX_EVAL_EPISODES}, not {}", o.episodes),
        ));
    }
    if o.seed as f64 > MAX_SAFE_INTEGER {
        return Err(bad("evaluation options", "seed: at most 2^53 - 1"));
    }
    if !(0.0..=1.0).contains(&o.start_noise) {
        return Err(bad("evaluation options", format!("startNoise: 0 to 1, not {}", o.start_noise)));
    }
    if o.budget.is_some_and(|j| !(j > 0.0 && j.is_finite())) {
        return Err(bad("evaluation options", "budget: a positive number of joules"));
    }
    let file = &policy.file;
    let base = file.task_config.clone().ok_or_else(|| bad("policy", "has no task config"))?;
    let task = o.env.apply(base).map_err(js)?;
    let work = o.episodes as f64 * task.max_steps as f64 * task.substeps as f64;
    if work > MAX_EVAL_SUBSTEPS {
        return Err(bad(
            "evaluation options",
            format!("{} episodes of up to {} steps of {} substeps exceed the {MAX_EVAL_SUBSTEPS:.0e} physics substeps one call may run", o.episodes, task.max_steps, task.substeps),
        ));
    }
    if o.scene_seed as f64 > MAX_SAFE_INTEGER {
        return Err(bad("evaluation options", "sceneSeed: at most 2^53 - 1"));
    }
    let budget_rule =
        o.budget_rule.as_deref().map(BudgetRule::parse).transpose().map_err(js)?.unwrap_or_default();
    let budget = match (o.budget, &file.training.config.budget) {
        (Some(j), _) => Some(EnergyBudget { joules: j, energy: o.budget_energy.unwrap_or_default() }),
        (None, Some(b)) if budget_rule.is_none() => Some(EnergyBudget { joules: b.joules, energy: b.energy }),
        _ => None,
    };
    let scenes = match o.scenes.as_deref() {
        None | Some("task") => EvalScenes::Task,
        Some("random") => EvalScenes::Random { seed: o.scene_seed },
        Some(name) => EvalScenes::Named { name: name.to_string() },
    };
    if let Some(g) = o.detour_gain {
        if !(1.0..=10.0).contains(&g) {
            return Err(bad("evaluation options", format!("detourGain: 1 to 10, not {g}")));
        }
        if !matches!(scenes, EvalScenes::Random { .. })
            || !matches!(task.goal, crate::task::Goal::Region { .. })
        {
            return Err(bad(
                "evaluation options",
                "detourGain: needs scenes: \"random\" in the friction task",
            ));
        }
    }
    if o.scripted && 3.0 * work > MAX_EVAL_SUBSTEPS {
        return Err(bad("evaluation options", "scripted pushes triple the work: ask for fewer episodes"));
    }
    let opts = EvalOptions {
        episodes: o.episodes,
        seed: o.seed,
        start_noise: o.start_noise,
        trajectories: o.trajectories,
        budget,
        budget_rule,
        edits: Default::default(),
        configuration: o.configuration,
        scenes,
        scripted: o.scripted,
        sampled: o.sampled,
        detour_gain: o.detour_gain,
    };
    let report = evaluate(&file.policy, &task, file.cost.unwrap_or(CostVariant::None), &opts).map_err(js)?;
    to_js(&report)
}

/// The golden-digest rollout of the core (`crate::env::rollout_digest`), as 16 hex digits.
#[wasm_bindgen(js_name = rolloutDigest)]
pub fn rollout_digest(
    #[wasm_bindgen(unchecked_param_type = "string")] task: JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] cost: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number")] seed: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number")] steps: JsValue,
) -> Result<String, JsError> {
    let (task, cost) = (string(&task, "task")?, CostVariant::parse(&string(&cost, "cost")?).map_err(js)?);
    let seed = integer(&seed, "seed", MAX_SAFE_INTEGER)?;
    let steps = integer(&steps, "steps", MAX_STEPS_PER_CALL as f64)?;
    let d = crate::env::rollout_digest(&task, cost, seed, steps as usize).map_err(js)?;
    Ok(format!("{d:016x}"))
}

/// Runs `steps` env steps of a task under seeded random actions, with resets, entirely in wasm
/// (at most 1,000,000); returns the episodes finished. The caller times it (benchmarks).
#[wasm_bindgen(js_name = benchEnv)]
pub fn bench_env(
    #[wasm_bindgen(unchecked_param_type = "string")] task: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number")] steps: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number")] seed: JsValue,
) -> Result<u32, JsError> {
    use rand_xoshiro::rand_core::{Rng, SeedableRng};
    let task = string(&task, "task")?;
    let steps = integer(&steps, "steps", MAX_STEPS_PER_CALL as f64)?;
    let seed = integer(&seed, "seed", MAX_SAFE_INTEGER)?;
    let mut env = Env::named(&task, CostVariant::PushingRunning).map_err(js)?;
    let mut rng = SeededRng::seed_from_u64(seed);
    env.reset(seed).map_err(js)?;
    let mut episodes = 0u32;
    for _ in 0..steps {
        let s = env.step((rng.next_u64() % 4) as i64).map_err(js)?;
        if s.terminated || s.truncated {
            episodes += 1;
            env.reset(seed.wrapping_add(episodes as u64)).map_err(js)?;
        }
    }
    Ok(episodes)
}

/// The ranges `TaskConfig::validate` accepts for the physics edits a page offers: mu of a band
/// and a box's mass (tests/lab.test.mjs checks each end against the engine). A task's scenes
/// draw from narrower ranges: `tasks[].scenes`.
const MU_RANGE: Range = MU_LIMITS;
const MASS_RANGE: Range = MASS_LIMITS;

/// The edits a page offers, as `constants()` describes them.
#[derive(Serialize)]
struct EditRanges {
    mu: Range,
    mass: Range,
    /// Most boxes a scene may hold.
    boxes: usize,
}

/// A task as `constants()` describes it.
#[derive(Serialize)]
struct TaskInfo {
    name: &'static str,
    boxes: usize,
    configurations: usize,
    observation_size: usize,
    /// The length of its scene observation.
    scene_observation_size: usize,
    training_shaping: f64,
    /// The distribution of its scenes: what the lab lets a user make.
    scenes: SceneDistribution,
}

/// What JS needs to know of the engine, so that it copies nothing.
#[derive(Serialize)]
struct Constants {
    version: &'static str,
    tasks: Vec<TaskInfo>,
    cost_variants: Vec<&'static str>,
    energy_kinds: Vec<&'static str>,
    drives: Vec<&'static str>,
    observation_frames: Vec<&'static str>,
    actions: Vec<&'static str>,
    stop_action: usize,
    start_noise: f64,
    edit_ranges: EditRanges,
    max_policy_bytes: usize,
    max_config_bytes: usize,
    max_checkpoint_bytes: usize,
    max_eval_episodes: usize,
    max_eval_substeps: f64,
    max_page_batch: usize,
    max_update_work: f64,
    max_updates_per_run: u32,
    max_train_steps: u64,
    max_steps_per_call: u32,
    max_seed: f64,
}

/// The engine's constants: tasks (boxes, configurations, observation sizes), the names of the
/// cost variants, energies, drives, observation frames and actions, the ranges of the physics
/// edits, and every limit.
#[wasm_bindgen(unchecked_return_type = "Constants")]
pub fn constants() -> Result<JsValue, JsError> {
    let tasks = TaskConfig::NAMES
        .into_iter()
        .map(|name| {
            let cfg = TaskConfig::named(name).map_err(js)?;
            Ok(TaskInfo {
                name,
                boxes: cfg.boxes.len(),
                configurations: cfg.configuration_count(),
                observation_size: observation_size(&cfg),
                scene_observation_size: observation_size(&TaskConfig {
                    observation: ObservationFrame::Scene,
                    ..cfg.clone()
                }),
                training_shaping: training_shaping(name),
                scenes: SceneDistribution::for_task(&cfg),
            })
        })
        .collect::<Result<Vec<_>, JsError>>()?;
    to_js(&Constants {
        version: env!("CARGO_PKG_VERSION"),
        tasks,
        cost_variants: CostVariant::ALL.iter().map(|v| v.name()).collect(),
        energy_kinds: EnergyKind::ALL.iter().map(|k| k.name()).collect(),
        drives: DriveModel::ALL.iter().map(|d| d.name()).collect(),
        observation_frames: ObservationFrame::ALL.iter().map(|o| o.name()).collect(),
        actions: Action::ALL.iter().map(|a| a.name()).collect(),
        stop_action: Action::Stop as usize,
        start_noise: START_NOISE,
        edit_ranges: EditRanges { mu: MU_RANGE, mass: MASS_RANGE, boxes: MAX_BOXES },
        max_policy_bytes: MAX_POLICY_BYTES,
        max_config_bytes: MAX_CONFIG_BYTES,
        max_checkpoint_bytes: MAX_CHECKPOINT_BYTES,
        max_eval_episodes: MAX_EVAL_EPISODES,
        max_eval_substeps: MAX_EVAL_SUBSTEPS,
        max_page_batch: trainer::MAX_PAGE_BATCH,
        max_update_work: trainer::MAX_UPDATE_WORK,
        max_updates_per_run: trainer::MAX_UPDATES_PER_RUN,
        max_train_steps: trainer::MAX_TRAIN_STEPS,
        max_steps_per_call: MAX_STEPS_PER_CALL,
        max_seed: MAX_SAFE_INTEGER,
    })
}

/// A scene of a task drawn from its distribution with `seed` (the task's config with the drawn
/// floor, masses, starts and goal).
#[wasm_bindgen(js_name = drawScene, unchecked_return_type = "TaskConfig")]
pub fn draw_scene(
    #[wasm_bindgen(unchecked_param_type = "string")] task: JsValue,
    #[wasm_bindgen(unchecked_param_type = "number")] seed: JsValue,
) -> Result<JsValue, JsError> {
    let cfg = TaskConfig::named(&string(&task, "task")?).map_err(js)?;
    let seed = integer(&seed, "seed", MAX_SAFE_INTEGER)?;
    to_js(&SceneDistribution::for_task(&cfg).draw_seeded(&cfg, seed).map_err(js)?)
}

/// Checks that a scene (a task config with fixed starts, as a page built it) lies inside the
/// distribution of the task's scenes, which the physics-aware policies were trained on. Throws an
/// error naming the first thing outside and why; returns nothing if the scene is inside.
#[wasm_bindgen(js_name = checkScene)]
pub fn check_scene(
    #[wasm_bindgen(unchecked_param_type = "string")] task: JsValue,
    #[wasm_bindgen(unchecked_param_type = "TaskConfig")] config: JsValue,
) -> Result<(), JsError> {
    let base = TaskConfig::named(&string(&task, "task")?).map_err(js)?;
    let scene: TaskConfig = from_js(&config, "scene")?;
    let scene = TaskConfig { layout: Layout::Fixed, ..scene };
    SceneDistribution::for_task(&base).check(&scene).map_err(js)
}

/// The names of the paper's scenes (`friction`, `mass-0` to `mass-7`, `mass-near-0` to
/// `mass-near-3`), each a member of its task's distribution.
#[wasm_bindgen(js_name = sceneNames)]
pub fn scene_names_js() -> Vec<String> {
    scene_names()
}

/// A named scene of the paper's, as a task config with fixed starts.
#[wasm_bindgen(js_name = namedScene, unchecked_return_type = "TaskConfig")]
pub fn named_scene_js(
    #[wasm_bindgen(unchecked_param_type = "string")] name: JsValue,
) -> Result<JsValue, JsError> {
    to_js(&named_scene(&string(&name, "scene")?).map_err(js)?)
}

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &'static str = include_str!("types.d.ts");
