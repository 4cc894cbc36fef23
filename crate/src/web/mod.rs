//! The JavaScript facade (wasm32 only): thin wasm-bindgen classes over the core, with JS-style
//! names. Every call that can fail returns `Result<_, JsError>`, so bad input becomes a JS
//! exception naming the problem and the module keeps working.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use crate::env::{Env, EpisodeSummary, Info};
use crate::io::policy_file::PolicyFile;
use crate::rl::policy::PolicyScratch;
use crate::rl::ppo::{PpoConfig, Trainer, TrainerState};
use crate::task::config::TaskConfig;
use crate::task::cost::{CostVariant, Normaliser};
use crate::Error;

fn js(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

fn to_js<T: Serialize>(x: &T) -> Result<JsValue, JsError> {
    x.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(|e| JsError::new(&e.to_string()))
}

/// serde-wasm-bindgen reads only the fields it knows, so a misspelt option would pass silently:
/// reject keys outside `allowed`, naming them.
fn check_keys(v: &JsValue, allowed: &[&str], what: &'static str) -> Result<(), JsError> {
    if !v.is_object() {
        return Err(js(Error::Parse { what, message: "must be an object".into() }));
    }
    for k in js_sys::Object::keys(&js_sys::Object::from(v.clone())).iter() {
        let k = k.as_string().unwrap_or_default();
        if !allowed.contains(&k.as_str()) {
            return Err(js(Error::Parse {
                what,
                message: format!("unknown option `{k}` (known: {})", allowed.join(", ")),
            }));
        }
    }
    Ok(())
}

fn from_js<T: for<'de> Deserialize<'de>>(v: JsValue, what: &'static str) -> Result<T, JsError> {
    serde_wasm_bindgen::from_value(v).map_err(|e| js(Error::Parse { what, message: e.to_string() }))
}

/// Turns panics into readable console errors (the facade should never panic; this is the net).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// The options of `new Env(task, options)`; every field optional.
#[derive(Default, Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
struct EnvOptions {
    /// Cost variant name (default "pushing-running").
    cost: Option<String>,
    /// A whole task config, replacing the named task's defaults.
    config: Option<TaskConfig>,
    /// Friction below the split.
    mu_below: Option<f64>,
    /// Friction above the split.
    mu_above: Option<f64>,
    /// Box masses, in config order.
    masses: Option<Vec<f64>>,
    /// Start noise (m and rad).
    start_noise: Option<f64>,
}

fn task_from(task: &str, opts: &EnvOptions) -> Result<(TaskConfig, CostVariant), Error> {
    let mut cfg = match &opts.config {
        Some(c) => c.clone(),
        None => TaskConfig::named(task)?,
    };
    if let Some(m) = opts.mu_below {
        cfg.floor.mu_below = m;
    }
    if let Some(m) = opts.mu_above {
        cfg.floor.mu_above = m;
    }
    if let Some(ms) = &opts.masses {
        if ms.len() != cfg.boxes.len() {
            return Err(Error::Length { what: "masses", got: ms.len(), expected: cfg.boxes.len() });
        }
        for (b, m) in cfg.boxes.iter_mut().zip(ms) {
            b.mass = *m;
        }
    }
    if let Some(n) = opts.start_noise {
        cfg.start_noise = n;
    }
    cfg.validate()?;
    let cost = CostVariant::parse(opts.cost.as_deref().unwrap_or("pushing-running"))?;
    Ok((cfg, cost))
}

/// What `Env.step` returns.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct JsStep {
    reward: f64,
    cost: f64,
    terminated: bool,
    truncated: bool,
    info: Info,
}

/// The env of a task.
#[wasm_bindgen(js_name = Env)]
pub struct JsEnv(Env);

#[wasm_bindgen(js_class = Env)]
impl JsEnv {
    /// `new Env("friction" | "mass", { cost, config, muBelow, muAbove, masses, startNoise })`.
    #[wasm_bindgen(constructor)]
    pub fn new(task: &str, options: JsValue) -> Result<JsEnv, JsError> {
        let opts: EnvOptions = if options.is_undefined() || options.is_null() {
            EnvOptions::default()
        } else {
            check_keys(
                &options,
                &["cost", "config", "muBelow", "muAbove", "masses", "startNoise"],
                "env options",
            )?;
            from_js(options, "env options")?
        };
        let (cfg, cost) = task_from(task, &opts).map_err(js)?;
        Ok(JsEnv(Env::new(cfg, cost).map_err(js)?))
    }

    /// Starts an episode; `configuration` picks one of a turned layout's. Returns the observation.
    pub fn reset(&mut self, seed: f64, configuration: Option<u32>) -> Result<Vec<f32>, JsError> {
        if !(seed.is_finite() && seed >= 0.0) {
            return Err(js(Error::invalid("seed", format!("must be a finite number >= 0, not {seed}"))));
        }
        Ok(self.0.reset_with(seed as u64, configuration.map(|c| c as usize)).map_err(js)?.to_vec())
    }

    /// One action (0 forward, 1 turn left, 2 turn right, 3 stop): `{ reward, cost, terminated,
    /// truncated, info }`.
    pub fn step(&mut self, action: f64) -> Result<JsValue, JsError> {
        if !action.is_finite() || action.fract() != 0.0 {
            return Err(js(Error::invalid("action", format!("must be an integer 0 to 3, not {action}"))));
        }
        let s = self.0.step(action as i64).map_err(js)?;
        to_js(&JsStep {
            reward: s.reward,
            cost: s.cost,
            terminated: s.terminated,
            truncated: s.truncated,
            info: s.info,
        })
    }

    /// The observation.
    pub fn observation(&self) -> Vec<f32> {
        self.0.obs().to_vec()
    }

    /// The frame for drawing, one flat array: robot `[x, y, heading]`, then per box (config
    /// order) `[x, y, angle]`.
    pub fn frame(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(3 * (1 + self.0.config().boxes.len()));
        if let Some(w) = self.0.world() {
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
        self.0.observation_size()
    }

    /// Number of actions.
    #[wasm_bindgen(js_name = actionCount)]
    pub fn action_count(&self) -> usize {
        self.0.action_count()
    }

    /// The task config (room, floor, boxes, goal...).
    pub fn config(&self) -> Result<JsValue, JsError> {
        to_js(self.0.config())
    }

    /// The episode so far: `{ summary, robotPath, boxPaths }` (paths as arrays of [x, y]).
    pub fn episode(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        #[serde(rename_all = "camelCase")]
        struct Ep<'a> {
            summary: &'a EpisodeSummary,
            robot_path: &'a [[f32; 2]],
            box_paths: &'a [Vec<[f32; 2]>],
        }
        let r = self.0.recorder();
        to_js(&Ep { summary: &r.summary, robot_path: &r.robot_path, box_paths: &r.box_paths })
    }

    /// FNV-1a digest of the observations since the last reset, as 16 hex digits.
    pub fn digest(&self) -> String {
        format!("{:016x}", self.0.digest())
    }

    /// The cost normaliser (to save).
    pub fn normaliser(&self) -> Result<JsValue, JsError> {
        to_js(self.0.normaliser())
    }

    /// Restores a saved normaliser.
    #[wasm_bindgen(js_name = setNormaliser)]
    pub fn set_normaliser(&mut self, n: JsValue) -> Result<(), JsError> {
        let n: Normaliser = from_js(n, "normaliser")?;
        self.0.set_normaliser(n).map_err(js)
    }

    /// Is the episode over?
    #[wasm_bindgen(js_name = isOver)]
    pub fn is_over(&self) -> bool {
        self.0.is_over()
    }
}

/// A trained policy, from the policy JSON the CLI writes.
#[wasm_bindgen(js_name = Policy)]
pub struct JsPolicy {
    file: PolicyFile,
    scratch: PolicyScratch,
}

#[wasm_bindgen(js_class = Policy)]
impl JsPolicy {
    /// Parses and validates a policy file's text.
    #[wasm_bindgen(constructor)]
    pub fn new(json: &str) -> Result<JsPolicy, JsError> {
        Ok(JsPolicy { file: PolicyFile::from_json(json).map_err(js)?, scratch: PolicyScratch::default() })
    }

    fn check(&self, obs: &[f32]) -> Result<(), JsError> {
        let n = self.file.policy.observation_size();
        if obs.len() != n {
            return Err(js(Error::Length { what: "observation", got: obs.len(), expected: n }));
        }
        if obs.iter().any(|x| !x.is_finite()) {
            return Err(js(Error::invalid("observation", "must be finite")));
        }
        Ok(())
    }

    /// The greedy action.
    pub fn act(&mut self, obs: &[f32]) -> Result<usize, JsError> {
        self.check(obs)?;
        Ok(self.file.policy.act_greedy(obs, &mut self.scratch))
    }

    /// Action probabilities.
    pub fn probabilities(&mut self, obs: &[f32]) -> Result<Vec<f32>, JsError> {
        self.check(obs)?;
        self.file.policy.evaluate(obs, &mut self.scratch);
        Ok(self.scratch.probs.clone())
    }

    /// The value estimate.
    pub fn value(&mut self, obs: &[f32]) -> Result<f32, JsError> {
        self.check(obs)?;
        Ok(self.file.policy.evaluate(obs, &mut self.scratch).0)
    }

    /// Task name.
    pub fn task(&self) -> String {
        self.file.task.clone()
    }

    /// Cost variant name.
    pub fn cost(&self) -> String {
        self.file.cost.map(|c| c.name().to_string()).unwrap_or_default()
    }

    /// The task config the policy was trained on.
    #[wasm_bindgen(js_name = taskConfig)]
    pub fn task_config(&self) -> Result<JsValue, JsError> {
        to_js(&self.file.task_config)
    }

    /// The command that trained it.
    pub fn command(&self) -> String {
        self.file.command.clone()
    }

    /// The policy file's text.
    #[wasm_bindgen(js_name = toJSON)]
    pub fn to_json(&self) -> Result<String, JsError> {
        self.file.to_json().map_err(js)
    }
}

/// The options of `new Trainer(options)`.
#[derive(Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
struct TrainerOptions {
    task: String,
    cost: String,
    seed: f64,
    steps: f64,
    configuration: Option<usize>,
    start_noise: f64,
    /// Default: `tasks::training_shaping(task)`.
    shaping: Option<f64>,
    ppo: Option<PpoConfig>,
}

impl Default for TrainerOptions {
    fn default() -> Self {
        TrainerOptions {
            task: "friction".into(),
            cost: "pushing-running".into(),
            seed: 1.0,
            steps: 200_000.0,
            configuration: None,
            start_noise: 0.05,
            shaping: None,
            ppo: None,
        }
    }
}

/// Progress of `Trainer.run`.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Progress {
    steps: u64,
    total_steps: u64,
    updates: u64,
    done: bool,
    /// Success rate of the episodes ended in these updates (NaN if none).
    success_rate: f64,
    /// Mean pushing energy of their successes (NaN if none).
    success_energy: f64,
    episodes: usize,
    pg_loss: f32,
    v_loss: f32,
    entropy: f32,
    approx_kl: f32,
}

/// What `Trainer.save` writes.
#[derive(Serialize, Deserialize)]
struct SavedTraining {
    task: TaskConfig,
    cost: CostVariant,
    state: TrainerState,
    normalisers: Vec<Normaliser>,
}

/// PPO training in the page (single-threaded).
#[wasm_bindgen(js_name = Trainer)]
pub struct JsTrainer {
    trainer: Trainer<Env>,
    task: TaskConfig,
    cost: CostVariant,
}

#[wasm_bindgen(js_class = Trainer)]
impl JsTrainer {
    /// `new Trainer({ task, cost, seed, steps, configuration, startNoise, shaping, ppo })`; `shaping`
    /// defaults to the task's `training_shaping`, the other defaults are `TrainerOptions::default`.
    #[wasm_bindgen(constructor)]
    pub fn new(options: JsValue) -> Result<JsTrainer, JsError> {
        let o: TrainerOptions = if options.is_undefined() || options.is_null() {
            TrainerOptions::default()
        } else {
            check_keys(
                &options,
                &["task", "cost", "seed", "steps", "configuration", "startNoise", "shaping", "ppo"],
                "trainer options",
            )?;
            from_js(options, "trainer options")?
        };
        if !(o.seed.is_finite() && o.seed >= 0.0) {
            return Err(js(Error::invalid("seed", "must be a finite number >= 0")));
        }
        if !(o.steps.is_finite() && o.steps >= 1.0) {
            return Err(js(Error::invalid("steps", "must be a finite number >= 1")));
        }
        let mut task = TaskConfig::named(&o.task).map_err(js)?;
        if let Some(k) = o.configuration {
            task = task.only_configuration(k).map_err(js)?;
        }
        task.start_noise = o.start_noise;
        task.shaping = o.shaping.unwrap_or_else(|| crate::train::training_shaping(&o.task));
        task.validate().map_err(js)?;
        let cost = CostVariant::parse(&o.cost).map_err(js)?;
        let mut ppo = o.ppo.unwrap_or_else(|| {
            let mut p = PpoConfig { num_envs: 8, ..PpoConfig::default() };
            if o.task == "mass" {
                p.ent_coef = 0.001;
            }
            p
        });
        ppo.total_steps = o.steps as u64;
        ppo.threads = 1;
        let envs = (0..ppo.num_envs)
            .map(|_| Env::new(task.clone(), cost))
            .collect::<Result<Vec<_>, _>>()
            .map_err(js)?;
        let trainer = Trainer::new(envs, ppo, o.seed as u64).map_err(js)?;
        Ok(JsTrainer { trainer, task, cost })
    }

    /// Runs up to `updates` rollout-and-update iterations (fewer once training is complete).
    pub fn run(&mut self, updates: u32) -> Result<JsValue, JsError> {
        let (mut eps, mut succ, mut energy_sum, mut energy_n) = (0usize, 0usize, 0.0, 0usize);
        let mut last = None;
        for _ in 0..updates {
            if self.trainer.done() {
                break;
            }
            let s = self.trainer.update().map_err(js)?;
            for e in self.trainer.finished_episodes() {
                eps += 1;
                if e.success {
                    succ += 1;
                    energy_sum += e.pushing_energy;
                    energy_n += 1;
                }
            }
            last = Some(s);
        }
        let st = self.trainer.state();
        let s = last.unwrap_or_default();
        to_js(&Progress {
            steps: st.global_step,
            total_steps: st.config.total_steps,
            updates: st.updates,
            done: self.trainer.done(),
            success_rate: if eps > 0 { succ as f64 / eps as f64 } else { f64::NAN },
            success_energy: if energy_n > 0 { energy_sum / energy_n as f64 } else { f64::NAN },
            episodes: eps,
            pg_loss: s.pg_loss,
            v_loss: s.v_loss,
            entropy: s.entropy,
            approx_kl: s.approx_kl,
        })
    }

    /// The current policy.
    pub fn policy(&self) -> Result<JsPolicy, JsError> {
        Ok(JsPolicy { file: self.file(), scratch: PolicyScratch::default() })
    }

    fn file(&self) -> PolicyFile {
        let cmd = format!("trained in the pushwork lab (task {}, cost {})", self.task.name, self.cost.name());
        PolicyFile::from_trainer(&self.trainer, &self.task, self.cost, cmd)
    }

    /// Saves the whole training (networks, optimiser, statistics, normalisers) as JSON text.
    pub fn save(&self) -> Result<String, JsError> {
        let saved = SavedTraining {
            task: self.task.clone(),
            cost: self.cost,
            state: self.trainer.state().clone(),
            normalisers: self.trainer.envs().map(|e| *e.normaliser()).collect(),
        };
        serde_json::to_string(&saved).map_err(|e| JsError::new(&e.to_string()))
    }

    /// Resumes a training saved by [`JsTrainer::save`].
    pub fn resume(json: &str) -> Result<JsTrainer, JsError> {
        if json.len() > crate::io::policy_file::MAX_POLICY_BYTES * 4 {
            return Err(js(Error::Parse { what: "saved training", message: "too large".into() }));
        }
        let saved: SavedTraining = serde_json::from_str(json)
            .map_err(|e| js(Error::Parse { what: "saved training", message: e.to_string() }))?;
        saved.task.validate().map_err(js)?;
        let mut state = saved.state;
        state.config.threads = 1;
        let n = state.config.num_envs;
        let envs = (0..n)
            .map(|_| Env::new(saved.task.clone(), saved.cost))
            .collect::<Result<Vec<_>, _>>()
            .map_err(js)?;
        let mut trainer = Trainer::from_state(envs, state).map_err(js)?;
        if saved.normalisers.len() == n {
            for (e, nm) in trainer.envs_mut().zip(saved.normalisers) {
                e.set_normaliser(nm).map_err(js)?;
            }
        }
        Ok(JsTrainer { trainer, task: saved.task, cost: saved.cost })
    }

    /// Environment steps done.
    pub fn steps(&self) -> f64 {
        self.trainer.state().global_step as f64
    }
}

/// The golden-digest rollout of the core (`crate::env::rollout_digest`), as 16 hex digits.
#[wasm_bindgen(js_name = rolloutDigest)]
pub fn rollout_digest(task: &str, cost: &str, seed: f64, steps: u32) -> Result<String, JsError> {
    let cost = CostVariant::parse(cost).map_err(js)?;
    let d = crate::env::rollout_digest(task, cost, seed as u64, steps as usize).map_err(js)?;
    Ok(format!("{d:016x}"))
}

/// Runs `episodes` greedy episodes of a policy on its task: the evaluation report (success rate,
/// energies, alpha per episode, heavy-box counts per configuration).
#[wasm_bindgen(js_name = evaluatePolicy)]
pub fn evaluate_policy(
    policy: &JsPolicy,
    episodes: u32,
    seed: f64,
    start_noise: f64,
) -> Result<JsValue, JsError> {
    let task =
        policy.file.task_config.clone().ok_or_else(|| js(Error::invalid("policy", "has no task config")))?;
    let opts = crate::eval::EvalOptions {
        episodes: episodes as usize,
        seed: seed as u64,
        start_noise,
        trajectories: false,
    };
    let mut report = crate::eval::evaluate(
        &policy.file.policy,
        &task,
        policy.file.cost.unwrap_or(CostVariant::None),
        &opts,
    )
    .map_err(js)?;
    report.runs.iter_mut().for_each(|r| {
        r.robot_path.clear();
        r.box_paths.clear();
    });
    to_js(&report)
}

/// Runs `steps` env steps of a task under seeded random actions, with resets, entirely in wasm;
/// returns the episodes finished. The caller times it (benchmarks).
#[wasm_bindgen(js_name = benchEnv)]
pub fn bench_env(task: &str, steps: u32, seed: f64) -> Result<u32, JsError> {
    use rand_xoshiro::rand_core::{Rng, SeedableRng};
    let mut env = Env::named(task, CostVariant::PushingRunning).map_err(js)?;
    let mut rng = crate::math::SeededRng::seed_from_u64(seed as u64);
    env.reset(seed as u64).map_err(js)?;
    let mut episodes = 0u32;
    for _ in 0..steps {
        let s = env.step((rng.next_u64() % 4) as i64).map_err(js)?;
        if s.terminated || s.truncated {
            episodes += 1;
            env.reset(seed as u64 + episodes as u64).map_err(js)?;
        }
    }
    Ok(episodes)
}
