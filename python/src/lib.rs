//! `pushwork._pushwork`: the Python extension. Everything here is a thin layer over the `pushwork`
//! crate: the env (`Env`), N envs stepped in Rust into numpy buffers (`VecEnv`), a policy file
//! (`Policy`), training (`train`), the golden digest (`rollout_digest`) and a software renderer of
//! the lab's scene (`render`). The Gymnasium classes are Python (`pushwork/envs.py`, `vector.py`).
//!
//! Nothing here panics on user input: every crate error becomes `pushwork.PushworkError` (a
//! `ValueError`) with the crate's message, and its `field` attribute names the field at fault.

mod grid;
mod render;
mod vec_env;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pushwork::env::{EpisodeSummary, Info};
use pushwork::io::PolicyFile;
use pushwork::rl::ppo::UpdateStats;
use pushwork::rl::PolicyScratch;
use pushwork::task::Edits;
use pushwork::task::{BudgetRule, CostVariant, TaskConfig};
use pushwork::train::Recipe;
use pushwork::Error;

create_exception!(
    _pushwork,
    PushworkError,
    PyValueError,
    "A pushwork validation error: the crate's message; `field` names the field at fault (or None)."
);

/// The Python exception of a crate error, with its `field`.
pub(crate) fn to_py(e: Error) -> PyErr {
    let field = match &e {
        Error::InvalidConfig { field, .. } => Some(field.clone()),
        Error::UnknownName { what, .. } => Some(what.to_string()),
        Error::ActionOutOfRange { .. } => Some("action".to_string()),
        Error::Length { what, .. } => Some(what.to_string()),
        _ => None,
    };
    let err = PushworkError::new_err(e.to_string());
    Python::attach(|py| {
        let _ = err.value(py).setattr("field", field);
    });
    err
}

pub(crate) fn json_err(what: &'static str, e: serde_json::Error) -> PyErr {
    to_py(Error::Parse { what, message: e.to_string() })
}

/// Reads `T` from JSON text, an error naming the field at fault by its path (`sampled: invalid
/// type: string "yes", expected a boolean`), where serde_json alone gives only a column of the
/// text that Python built.
pub(crate) fn from_json<T: serde::de::DeserializeOwned>(what: &'static str, text: &str) -> PyResult<T> {
    serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(text)).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner().to_string();
        let inner = inner.rfind(" at line ").map_or(inner.as_str(), |i| &inner[..i]);
        let message =
            if path.is_empty() || path == "." { inner.to_string() } else { format!("{path}: {inner}") };
        to_py(Error::Parse { what, message })
    })
}

/// A task config from JSON text (validated).
fn config_from_json(text: &str) -> PyResult<TaskConfig> {
    TaskConfig::from_json(text).map_err(to_py)
}

/// Every term of a step as a dict, with Safety-Gymnasium's `cost` (c(t)).
fn info_dict<'py>(py: Python<'py>, i: &Info, cost: f64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cost", cost)?;
    d.set_item("step", i.step)?;
    d.set_item("pushing_energy", i.pushing_energy)?;
    d.set_item("exact_work", i.exact_work)?;
    d.set_item("robot_energy", i.robot_energy)?;
    d.set_item("step_cost", i.step_cost)?;
    d.set_item("episode_cost", i.episode_cost)?;
    d.set_item("pushing", i.pushing)?;
    d.set_item("collision", i.collision)?;
    d.set_item("collisions", i.collisions)?;
    d.set_item("success", i.success)?;
    d.set_item("over_budget", i.over_budget)?;
    d.set_item("case", i.case.name())?;
    d.set_item("shaping", i.shaping)?;
    Ok(d)
}

/// An episode summary as a dict.
pub(crate) fn summary_dict<'py>(py: Python<'py>, s: &EpisodeSummary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("configuration", if s.configuration == usize::MAX { None } else { Some(s.configuration) })?;
    d.set_item("steps", s.steps)?;
    d.set_item("episode_return", s.episode_return)?;
    d.set_item("success", s.success)?;
    d.set_item("collided_out", s.collided_out)?;
    d.set_item("collisions", s.collisions)?;
    d.set_item("pushing_energy", s.pushing_energy)?;
    d.set_item("exact_work", s.exact_work)?;
    d.set_item("robot_energy", s.robot_energy)?;
    d.set_item("alpha", s.alpha)?;
    d.set_item("rough_path", s.rough_path)?;
    d.set_item("least_energy", s.least_energy)?;
    d.set_item("budget", s.budget)?;
    d.set_item("over_budget", s.over_budget)?;
    d.set_item("pushed_out", s.pushed_out)?;
    d.set_item("heavy_chosen", s.heavy_chosen)?;
    d.set_item("episode_cost", s.episode_cost)?;
    Ok(d)
}

/// One env of a task (the Rust `pushwork::env::Env`).
#[pyclass(module = "pushwork._pushwork")]
struct Env {
    env: pushwork::env::Env,
}

#[pymethods]
impl Env {
    /// `Env(config_json, cost)`: an env of a task config (JSON text) and a cost variant name.
    #[new]
    fn new(config_json: &str, cost: &str) -> PyResult<Self> {
        let cfg = config_from_json(config_json)?;
        let variant = CostVariant::parse(cost).map_err(to_py)?;
        Ok(Env { env: pushwork::env::Env::new(cfg, variant).map_err(to_py)? })
    }

    /// Observation length.
    #[getter]
    fn observation_size(&self) -> usize {
        self.env.observation_size()
    }

    /// Number of actions.
    #[getter]
    fn action_count(&self) -> usize {
        self.env.action_count()
    }

    /// Number of numbered start configurations of the layout.
    #[getter]
    fn configuration_count(&self) -> usize {
        self.env.config().configuration_count()
    }

    /// Whether the layout is turned (evaluation visits configuration `i mod count`).
    #[getter]
    fn is_turned(&self) -> bool {
        matches!(self.env.config().layout, pushwork::task::Layout::Turned { .. })
    }

    /// The cost variant's name.
    #[getter]
    fn cost(&self) -> &'static str {
        self.env.normaliser().variant.name()
    }

    /// The task config as JSON text.
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(self.env.config()).map_err(|e| json_err("task config", e))
    }

    /// The cost normaliser as JSON text.
    fn normaliser_json(&self) -> PyResult<String> {
        serde_json::to_string(self.env.normaliser()).map_err(|e| json_err("normaliser", e))
    }

    /// Starts an episode; `configuration` picks a numbered start of a turned layout.
    #[pyo3(signature = (seed, configuration=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        configuration: Option<usize>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let obs = self.env.reset_with(seed, configuration).map_err(to_py)?;
        Ok(PyArray1::from_slice(py, obs))
    }

    /// One step: `(obs, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let s = self.env.step(action).map_err(to_py)?;
        let obs = PyArray1::from_slice(py, s.obs);
        let info = info_dict(py, &s.info, s.cost)?;
        Ok((obs, s.reward, s.terminated, s.truncated, info))
    }

    /// The current observation.
    fn obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, self.env.obs())
    }

    /// FNV-1a digest of every observation since the last reset.
    #[getter]
    fn digest(&self) -> u64 {
        self.env.digest()
    }

    /// Is the episode over (or not started)?
    #[getter]
    fn is_over(&self) -> bool {
        self.env.is_over()
    }

    /// The least pushing energy still needed (J).
    fn energy_to_go(&self) -> f64 {
        self.env.energy_to_go()
    }

    /// The episode so far.
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        summary_dict(py, &self.env.recorder().summary)
    }

    /// The robot's path and each box's path so far, as lists of `[x, y]`.
    #[allow(clippy::type_complexity)]
    fn paths(&self) -> (Vec<[f32; 2]>, Vec<Vec<[f32; 2]>>) {
        let r = self.env.recorder();
        (r.robot_path.clone(), r.box_paths.clone())
    }

    /// The scene as an RGB image, `height x width x 3` uint8, in the lab's colours.
    #[pyo3(signature = (width=480, height=384, paths=true))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        height: usize,
        paths: bool,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
            return Err(to_py(Error::invalid("width/height", "must be 16 to 4096 pixels")));
        }
        let img = render::draw(&self.env, width, height, paths);
        let arr = PyArray1::from_vec(py, img);
        arr.reshape([height, width, 3])
    }
}

/// A policy file: load it, act with it, evaluate it.
#[pyclass(module = "pushwork._pushwork")]
struct Policy {
    file: PolicyFile,
    scratch: PolicyScratch,
}

impl Policy {
    fn check_obs(&self, obs: &[f32]) -> PyResult<()> {
        let n = self.file.policy.observation_size();
        if obs.len() != n {
            return Err(to_py(Error::Length { what: "obs", got: obs.len(), expected: n }));
        }
        if let Some(i) = obs.iter().position(|x| !x.is_finite()) {
            return Err(to_py(Error::invalid(format!("obs[{i}]"), "is not finite")));
        }
        Ok(())
    }
}

#[pymethods]
impl Policy {
    /// `Policy(json_text)`: a policy document (validated).
    #[new]
    fn new(json_text: &str) -> PyResult<Self> {
        Ok(Policy {
            file: PolicyFile::from_json(json_text).map_err(to_py)?,
            scratch: PolicyScratch::default(),
        })
    }

    /// Reads a policy file.
    #[staticmethod]
    fn read(path: &str) -> PyResult<Self> {
        let file = PolicyFile::read(std::path::Path::new(path)).map_err(to_py)?;
        Ok(Policy { file, scratch: PolicyScratch::default() })
    }

    /// The task's name.
    #[getter]
    fn task(&self) -> String {
        self.file.task.clone()
    }

    /// The cost variant's name (None for CartPole).
    #[getter]
    fn cost(&self) -> Option<&'static str> {
        self.file.cost.map(|c| c.name())
    }

    /// The command that trained it.
    #[getter]
    fn command(&self) -> String {
        self.file.command.clone()
    }

    /// Observation length.
    #[getter]
    fn observation_size(&self) -> usize {
        self.file.policy.observation_size()
    }

    /// Names of the observation components.
    #[getter]
    fn observation_names(&self) -> Vec<String> {
        self.file.observation.clone()
    }

    /// Names of the actions.
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.file.actions.clone()
    }

    /// Environment steps trained.
    #[getter]
    fn training_steps(&self) -> u64 {
        self.file.training.steps
    }

    /// The task config as JSON text (None for CartPole).
    fn task_config_json(&self) -> PyResult<Option<String>> {
        self.file
            .task_config
            .as_ref()
            .map(|c| serde_json::to_string(c).map_err(|e| json_err("task config", e)))
            .transpose()
    }

    /// The compact JSON text of the file (the bytes `pushwork train` writes).
    fn to_json(&self) -> PyResult<String> {
        self.file.to_json().map_err(to_py)
    }

    /// The greedy action of one observation.
    fn act(&mut self, obs: PyReadonlyArray1<f32>) -> PyResult<usize> {
        let o = obs.as_slice()?;
        self.check_obs(o)?;
        Ok(self.file.policy.act_greedy(o, &mut self.scratch))
    }

    /// The greedy actions of a batch of observations (`n x observation_size`).
    fn act_batch<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray2<f32>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let view = obs.as_array();
        let (rows, cols) = view.dim();
        let n = self.file.policy.observation_size();
        if cols != n {
            return Err(to_py(Error::Length { what: "obs rows", got: cols, expected: n }));
        }
        let mut out = Vec::with_capacity(rows);
        let mut row = vec![0.0f32; n];
        for r in view.rows() {
            for (d, s) in row.iter_mut().zip(r.iter()) {
                *d = *s;
            }
            self.check_obs(&row)?;
            out.push(self.file.policy.act_greedy(&row, &mut self.scratch) as i64);
        }
        Ok(PyArray1::from_vec(py, out))
    }

    /// Action probabilities and the value of one observation.
    fn probabilities<'py>(
        &mut self,
        py: Python<'py>,
        obs: PyReadonlyArray1<f32>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f32)> {
        let o = obs.as_slice()?;
        self.check_obs(o)?;
        let (v, _) = self.file.policy.evaluate(o, &mut self.scratch);
        Ok((PyArray1::from_slice(py, &self.scratch.probs), v))
    }

    /// Greedy evaluation with `pushwork eval`'s metrics; `options_json` is an `EvalOptions`
    /// document. Returns the report as JSON text.
    fn evaluate_json(&self, py: Python<'_>, options_json: &str) -> PyResult<String> {
        let opts: pushwork::eval::EvalOptions = from_json("eval options", options_json)?;
        let file = &self.file;
        let report = py.detach(|| pushwork::eval::evaluate_file(file, &opts)).map_err(to_py)?;
        serde_json::to_string(&report).map_err(|e| json_err("evaluation report", e))
    }
}

/// Trains the recipe (`Recipe` JSON) with the GIL released, calling `progress(stats_json)` after
/// every update (with the GIL; an exception from it stops training and is raised). Writes the
/// policy file to `out` and the metrics CSV beside it, byte for byte as `pushwork train --out out`
/// does. Returns the policy file's JSON text.
#[pyfunction]
#[pyo3(signature = (recipe_json, out=None, progress=None, threads=0))]
fn train(
    py: Python<'_>,
    recipe_json: &str,
    out: Option<String>,
    progress: Option<Py<PyAny>>,
    threads: usize,
) -> PyResult<String> {
    let mut recipe: Recipe = from_json("recipe", recipe_json)?;
    recipe.threads = threads;
    recipe.validate().map_err(to_py)?;
    let out_path = out.clone().unwrap_or_else(|| "policy.json".into());
    let command = recipe.command(&out_path);
    let result: Result<(String, String), PyErr> = py.detach(|| {
        let mut trainer = recipe.trainer().map_err(to_py)?;
        let mut csv = String::from(UpdateStats::CSV_HEADER);
        csv.push('\n');
        while !trainer.done() {
            let s = trainer.update().map_err(to_py)?;
            csv.push_str(&s.csv_row());
            csv.push('\n');
            Python::attach(|py| -> PyResult<()> {
                py.check_signals()?;
                if let Some(cb) = &progress {
                    let text = serde_json::to_string(&s).map_err(|e| json_err("update stats", e))?;
                    cb.call1(py, (text,))?;
                }
                Ok(())
            })?;
        }
        let file = recipe.policy_file(&trainer, command).map_err(to_py)?;
        Ok((file.to_json().map_err(to_py)?, csv))
    });
    let (json, csv) = result?;
    if let Some(out) = out {
        let path = std::path::Path::new(&out);
        pushwork::io::write_atomically(path, json.as_bytes()).map_err(to_py)?;
        pushwork::io::write_atomically(&path.with_extension("csv"), csv.as_bytes()).map_err(to_py)?;
    }
    Ok(json)
}

/// The `pushwork train ...` command of a recipe (JSON), writing `out`.
#[pyfunction]
fn recipe_command(recipe_json: &str, out: &str) -> PyResult<String> {
    let recipe: Recipe = from_json("recipe", recipe_json)?;
    recipe.validate().map_err(to_py)?;
    Ok(recipe.command(out))
}

/// The golden-digest rollout of the crate (`pushwork::env::rollout_digest`).
#[pyfunction]
fn rollout_digest(py: Python<'_>, task: &str, cost: &str, seed: u64, steps: usize) -> PyResult<u64> {
    let variant = CostVariant::parse(cost).map_err(to_py)?;
    let task = task.to_string();
    py.detach(|| pushwork::env::rollout_digest(&task, variant, seed, steps)).map_err(to_py)
}

/// A named task's config (`friction`, `mass`, `mass-near`) as JSON text.
#[pyfunction]
fn task_config_json(name: &str) -> PyResult<String> {
    let cfg = TaskConfig::named(name).map_err(to_py)?;
    serde_json::to_string(&cfg).map_err(|e| json_err("task config", e))
}

/// A task config (JSON) with edits (JSON `Edits`) applied and validated, as JSON text.
#[pyfunction]
fn apply_edits(config_json: &str, edits_json: &str) -> PyResult<String> {
    let cfg = config_from_json(config_json)?;
    let edits: Edits = from_json("edits", edits_json)?;
    let cfg = edits.apply(cfg).map_err(to_py)?;
    serde_json::to_string(&cfg).map_err(|e| json_err("task config", e))
}

/// The names of the cost variants.
/// The energy budget rule `text` names (`none`, `90J`, `1.3x`, `drawn:0.25:1.05-2.5`) as JSON.
#[pyfunction]
fn budget_rule_json(text: &str) -> PyResult<String> {
    let rule = BudgetRule::parse(text).map_err(to_py)?;
    serde_json::to_string(&rule).map_err(|e| json_err("budget rule", e))
}

#[pyfunction]
fn cost_variants() -> Vec<&'static str> {
    CostVariant::ALL.iter().map(|c| c.name()).collect()
}

/// The default recipe as JSON text (every field the recipe of `train` takes).
#[pyfunction]
fn default_recipe_json() -> PyResult<String> {
    serde_json::to_string(&Recipe::default()).map_err(|e| json_err("recipe", e))
}

/// A physics-aware recipe by name (`friction-aware`, `mass-aware`: `Recipe::aware`) as JSON text.
#[pyfunction]
fn aware_recipe_json(name: &str) -> PyResult<String> {
    let r = Recipe::aware(name).map_err(to_py)?;
    serde_json::to_string(&r).map_err(|e| json_err("recipe", e))
}

#[pymodule]
fn _pushwork(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("PushworkError", m.py().get_type::<PushworkError>())?;
    m.add("TASK_VERSION", pushwork::task::TASK_VERSION)?;
    m.add("POLICY_FORMAT_VERSION", pushwork::io::VERSION)?;
    m.add("START_NOISE", pushwork::task::START_NOISE)?;
    m.add_class::<Env>()?;
    m.add_class::<vec_env::VecEnv>()?;
    m.add_class::<Policy>()?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(recipe_command, m)?)?;
    m.add_function(wrap_pyfunction!(rollout_digest, m)?)?;
    m.add_function(wrap_pyfunction!(task_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(apply_edits, m)?)?;
    m.add_function(wrap_pyfunction!(cost_variants, m)?)?;
    m.add_function(wrap_pyfunction!(budget_rule_json, m)?)?;
    m.add_function(wrap_pyfunction!(default_recipe_json, m)?)?;
    m.add_function(wrap_pyfunction!(aware_recipe_json, m)?)?;
    grid::register(m)?;
    Ok(())
}
