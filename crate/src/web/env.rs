//! `Env` in JS: the env of a task, reset and stepped from the page.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::env::{Env, EpisodeSummary, Info};
use crate::error::Error;
use crate::sim::DriveModel;
use crate::sim::Pose;
use crate::task::BudgetRule;
use crate::task::Edits;
use crate::task::{CostVariant, Normaliser};
use crate::task::{Goal, Layout, ObservationFrame, SceneDistribution, TaskConfig};
use crate::web::convert::{
    bad, from_js, integer, js, optional_integer, options, string, to_js, MAX_SAFE_INTEGER,
};
use crate::web::policy::JsPolicy;

/// The options of `new Env(task, options)` (every field optional).
#[derive(Default, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct EnvOptions {
    /// Cost variant (default: pushing-running).
    cost: Option<CostVariant>,
    /// A whole task config, in place of the named task's.
    config: Option<TaskConfig>,
    /// mu below the band line.
    mu_below: Option<f64>,
    /// mu above it.
    mu_above: Option<f64>,
    /// Box masses, in config order.
    masses: Option<Vec<f64>>,
    /// Start noise (m and rad).
    start_noise: Option<f64>,
    /// The robot's drive.
    drive: Option<DriveModel>,
    /// The observation frame.
    observation: Option<ObservationFrame>,
    /// Scenes: "task" (the task's own starts) or "random" (drawn from its distribution at every
    /// reset).
    scenes: Option<String>,
    /// The energy budget of each episode: "none", "90J", "1.3x" (of the scene's least energy).
    budget: Option<String>,
}

impl EnvOptions {
    /// The task these options describe, starting from `base`.
    pub(crate) fn apply(&self, base: TaskConfig) -> Result<TaskConfig, Error> {
        let edits = Edits {
            mu_below: self.mu_below,
            mu_above: self.mu_above,
            masses: self.masses.clone(),
            start_noise: self.start_noise,
            drive: self.drive,
            observation: self.observation,
        };
        let mut cfg = edits.apply(self.config.clone().unwrap_or(base))?;
        match self.scenes.as_deref() {
            None => {}
            Some("task") => {
                if let Layout::Drawn { .. } = cfg.layout {
                    return Err(Error::invalid(
                        "scenes",
                        "\"task\" needs a task with starts of its own: give a config",
                    ));
                }
            }
            Some("random") if !matches!(cfg.layout, Layout::Drawn { .. }) => {
                cfg.layout = Layout::Drawn { scenes: SceneDistribution::for_task(&cfg) };
            }
            Some("random") => {}
            Some(other) => {
                return Err(Error::UnknownName { what: "scenes (task or random)", name: other.to_string() })
            }
        }
        if let Some(b) = &self.budget {
            cfg.budget = BudgetRule::parse(b)?;
        }
        cfg.validate()?;
        Ok(cfg)
    }
}

/// What `Env.step` returns.
#[derive(Serialize)]
struct StepResult {
    reward: f64,
    cost: f64,
    terminated: bool,
    truncated: bool,
    info: Info,
}

/// Where things start, for `Env.place`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Starts {
    robot: Option<Pose>,
    boxes: Option<Vec<Pose>>,
}

/// The env of a task.
#[wasm_bindgen(js_name = Env)]
pub struct JsEnv {
    pub(crate) env: Env,
    seed: u64,
}

impl JsEnv {
    fn world(&self) -> Result<&crate::sim::World, JsError> {
        self.env.world().ok_or_else(|| js(Error::NotReset))
    }
}

#[wasm_bindgen(js_class = Env)]
impl JsEnv {
    /// `new Env(task, options)`: task "friction" or "mass"; options `{ cost, config, muBelow,
    /// muAbove, masses, startNoise, drive, observation }`, every one optional.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "string")] task: JsValue,
        #[wasm_bindgen(unchecked_optional_param_type = "EnvOptions")] options_: JsValue,
    ) -> Result<JsEnv, JsError> {
        let task = string(&task, "task")?;
        let o: EnvOptions = options(&options_, "env options")?;
        let base = TaskConfig::named(&task).map_err(js)?;
        let cfg = o.apply(base).map_err(js)?;
        let env = Env::new(cfg, o.cost.unwrap_or(CostVariant::PushingRunning)).map_err(js)?;
        Ok(JsEnv { env, seed: 0 })
    }

    /// The env a policy was trained for: its task config (without the training's shaping), its
    /// cost variant and its trained cost normaliser, so that c(t) is the cost it learnt with.
    /// `options` may still change the physics (`muBelow`, `masses`, ...).
    #[wasm_bindgen(js_name = fromPolicy)]
    pub fn from_policy(
        policy: &JsPolicy,
        #[wasm_bindgen(unchecked_optional_param_type = "EnvOptions")] options_: JsValue,
    ) -> Result<JsEnv, JsError> {
        let o: EnvOptions = options(&options_, "env options")?;
        let file = &policy.file;
        let mut base = file.task_config.clone().ok_or_else(|| bad("policy", "has no task config"))?;
        base.shaping = 0.0;
        let cfg = o.apply(base).map_err(js)?;
        let cost = o.cost.or(file.cost).unwrap_or(CostVariant::None);
        let mut env = Env::new(cfg, cost).map_err(js)?;
        if let Some(n) = file.normalisers.first() {
            if n.variant == cost {
                env.set_normaliser(*n).map_err(js)?;
            }
        }
        Ok(JsEnv { env, seed: 0 })
    }

    /// Starts an episode: `seed` (an integer, 0 to 2^53 - 1; default 0) and, for a turned layout,
    /// `configuration` (default: drawn by the seed). Returns the observation.
    pub fn reset(
        &mut self,
        #[wasm_bindgen(unchecked_optional_param_type = "number")] seed: JsValue,
        #[wasm_bindgen(unchecked_optional_param_type = "number")] configuration: JsValue,
    ) -> Result<Vec<f32>, JsError> {
        let seed = optional_integer(&seed, "seed", MAX_SAFE_INTEGER)?.unwrap_or(0);
        let k = optional_integer(&configuration, "configuration", 1e6)?;
        let obs = self.env.reset_with(seed, k.map(|k| k as usize)).map_err(js)?.to_vec();
        self.seed = seed;
        Ok(obs)
    }

    /// One action (0 forward, 1 turn left, 2 turn right, 3 stop).
    #[wasm_bindgen(unchecked_return_type = "StepResult")]
    pub fn step(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] action: JsValue,
    ) -> Result<JsValue, JsError> {
        let a = integer(&action, "action", 3.0)?;
        let s = self.env.step(a as i64).map_err(js)?;
        to_js(&StepResult {
            reward: s.reward,
            cost: s.cost,
            terminated: s.terminated,
            truncated: s.truncated,
            info: s.info,
        })
    }

    /// The observation.
    pub fn observation(&self) -> Vec<f32> {
        self.env.obs().to_vec()
    }

    /// The frame for drawing, one flat array: robot `[x, y, heading]`, then per box (config
    /// order) `[x, y, angle]`. Empty before the first reset.
    pub fn frame(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(3 * (1 + self.env.config().boxes.len()));
        if let Some(w) = self.env.world() {
            let (p, h) = w.robot_pose();
            out.extend([p.x as f32, p.y as f32, h as f32]);
            for i in 0..w.box_count() {
                let (p, a) = w.box_pose(i);
                out.extend([p.x as f32, p.y as f32, a as f32]);
            }
        }
        out
    }

    /// Observation length.
    #[wasm_bindgen(js_name = observationSize)]
    pub fn observation_size(&self) -> usize {
        self.env.observation_size()
    }

    /// Number of actions.
    #[wasm_bindgen(js_name = actionCount)]
    pub fn action_count(&self) -> usize {
        self.env.action_count()
    }

    /// The task config (camelCase).
    #[wasm_bindgen(unchecked_return_type = "TaskConfig")]
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.env.config())
    }

    /// The cost variant's name.
    pub fn cost(&self) -> String {
        self.env.normaliser().variant.name().to_string()
    }

    /// The episode so far: `{ summary, robotPath, boxPaths }` (paths as arrays of [x, y]).
    #[wasm_bindgen(unchecked_return_type = "Episode")]
    pub fn episode(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Episode<'a> {
            summary: &'a EpisodeSummary,
            robot_path: &'a [[f32; 2]],
            box_paths: &'a [Vec<[f32; 2]>],
            energy_to_go: f64,
        }
        let r = self.env.recorder();
        to_js(&Episode {
            summary: &r.summary,
            robot_path: &r.robot_path,
            box_paths: &r.box_paths,
            energy_to_go: self.env.energy_to_go(),
        })
    }

    /// FNV-1a digest of the observations since the last reset, as 16 hex digits.
    pub fn digest(&self) -> String {
        format!("{:016x}", self.env.digest())
    }

    /// The cost normaliser.
    #[wasm_bindgen(unchecked_return_type = "Normaliser")]
    pub fn normaliser(&self) -> Result<JsValue, JsError> {
        to_js(self.env.normaliser())
    }

    /// Restores a normaliser (as `normaliser()` gave it).
    #[wasm_bindgen(js_name = setNormaliser)]
    pub fn set_normaliser(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Normaliser")] n: JsValue,
    ) -> Result<(), JsError> {
        let n: Normaliser = from_js(&n, "normaliser")?;
        self.env.set_normaliser(n).map_err(js)
    }

    /// Is the episode over (or not started)?
    #[wasm_bindgen(js_name = isOver)]
    pub fn is_over(&self) -> bool {
        self.env.is_over()
    }

    /// Sets the energy budget, for this episode and the next ones: "none", "90J" or "1.3x" (of the
    /// scene's least energy at the episode's start). Refused, the budget unchanged, if malformed.
    #[wasm_bindgen(js_name = setBudget)]
    pub fn set_budget(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "string")] rule: JsValue,
    ) -> Result<(), JsError> {
        let rule = BudgetRule::parse(&string(&rule, "budget")?).map_err(js)?;
        self.env.set_budget(rule).map_err(js)
    }

    /// The energy budget of this episode (J), or undefined without one.
    pub fn budget(&self) -> Option<f64> {
        self.env.budget()
    }

    /// The scene's least pushing energy at the episode's start (J; NaN before a reset).
    #[wasm_bindgen(js_name = leastEnergy)]
    pub fn least_energy(&self) -> f64 {
        self.env.least_energy()
    }

    /// Each box's least energy at the episode's start (J, config order).
    #[wasm_bindgen(js_name = boxLeastEnergies)]
    pub fn box_least_energies(&self) -> Vec<f64> {
        self.env.box_least_energies().to_vec()
    }

    /// The names of the observation's components, in order.
    #[wasm_bindgen(js_name = observationNames)]
    pub fn observation_names(&self) -> Vec<String> {
        self.env.observation_names()
    }

    /// Puts the robot and the boxes where given (`{ robot: { x, y, angle }, boxes: [{ x, y, angle }] }`,
    /// either optional; angles in radians) and starts an episode from there with the last seed:
    /// the task becomes a fixed layout with these starts. Refused (the env unchanged) when
    /// anything would overlap or leave the room.
    pub fn place(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Starts")] starts: JsValue,
    ) -> Result<Vec<f32>, JsError> {
        let s: Starts = from_js(&starts, "starts")?;
        let w = self.world()?;
        let mut cfg = self.env.config().clone();
        // The goal circle stays where it is when the robot moves.
        if let Goal::LeaveCircle { radius, centre: None } = cfg.goal {
            let c = cfg.circle_centre();
            cfg.goal = Goal::LeaveCircle { radius, centre: Some([c.x, c.y]) };
        }
        let (p, h) = w.robot_pose();
        cfg.robot_start = s.robot.unwrap_or(Pose { x: p.x, y: p.y, angle: h });
        let boxes: Vec<Pose> = match s.boxes {
            Some(b) => b,
            None => (0..w.box_count())
                .map(|i| w.box_pose(i))
                .map(|(p, a)| Pose { x: p.x, y: p.y, angle: a })
                .collect(),
        };
        if boxes.len() != cfg.boxes.len() {
            return Err(js(Error::Length { what: "boxes", got: boxes.len(), expected: cfg.boxes.len() }));
        }
        for (b, p) in cfg.boxes.iter_mut().zip(&boxes) {
            b.start = *p;
        }
        cfg.layout = Layout::Fixed;
        cfg.start_noise = 0.0;
        let normaliser = *self.env.normaliser();
        let mut env = Env::new(cfg, normaliser.variant).map_err(js)?;
        env.set_normaliser(normaliser).map_err(js)?;
        let obs = env.reset(self.seed).map_err(js)?.to_vec();
        self.env = env;
        Ok(obs)
    }
}
