//! N envs stepped inside Rust into flat buffers, with Gymnasium's same-step autoreset, the GIL
//! released while they step, and optionally a thread pool so that several cores step them.
//!
//! Seeding follows Gymnasium: `reset(seed)` starts env i with seed `seed + i`; each env then
//! draws the seeds of its later episodes from its own xoshiro (seeded from its first seed), so the
//! results do not depend on the number of threads.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyList;
use rand_xoshiro::rand_core::{Rng, SeedableRng};
use rayon::prelude::*;

use pushwork::env::EpisodeSummary;
use pushwork::math::SeededRng;
use pushwork::task::{CostVariant, TaskConfig};
use pushwork::Error;

use crate::{json_err, summary_dict, to_py};

/// What one env gives on one step.
#[derive(Clone, Copy, Default)]
struct Out {
    reward: f64,
    cost: f64,
    pushing: f64,
    exact: f64,
    robot: f64,
    terminated: bool,
    truncated: bool,
    success: bool,
    collision: bool,
    pushed: bool,
    summary: Option<EpisodeSummary>,
}

/// One env with its episode-seed generator and its outputs.
struct Slot {
    env: pushwork::env::Env,
    rng: SeededRng,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    out: Out,
}

impl Slot {
    fn reset(&mut self, seed: u64) -> Result<(), Error> {
        self.rng = SeededRng::seed_from_u64(seed ^ 0x5eed_f00d_e915_0de5);
        self.env.reset(seed)?;
        self.obs.copy_from_slice(self.env.obs());
        Ok(())
    }

    fn step(&mut self, action: i64) -> Result<(), Error> {
        let s = self.env.step(action)?;
        let i = s.info;
        self.out = Out {
            reward: s.reward,
            cost: s.cost,
            pushing: i.pushing_energy,
            exact: i.exact_work,
            robot: i.robot_energy,
            terminated: s.terminated,
            truncated: s.truncated,
            success: i.success,
            collision: i.collision,
            pushed: i.pushing,
            summary: None,
        };
        if s.terminated || s.truncated {
            self.final_obs.copy_from_slice(s.obs);
            self.out.summary = Some(self.env.recorder().summary);
            let seed = self.rng.next_u64();
            self.env.reset(seed)?;
        }
        self.obs.copy_from_slice(self.env.obs());
        Ok(())
    }
}

/// `VecEnv(config_json, cost, num_envs, threads=1)`: N envs of a task config.
#[pyclass(module = "pushwork._pushwork")]
pub struct VecEnv {
    slots: Vec<Slot>,
    k: usize,
    pool: Option<rayon::ThreadPool>,
    started: bool,
}

impl VecEnv {
    fn run<F>(&mut self, f: F) -> Result<(), Error>
    where
        F: Fn(usize, &mut Slot) -> Result<(), Error> + Sync + Send,
    {
        match &self.pool {
            None => {
                for (i, s) in self.slots.iter_mut().enumerate() {
                    f(i, s)?;
                }
                Ok(())
            }
            Some(pool) => {
                let slots = &mut self.slots;
                pool.install(|| {
                    let chunk = slots.len().div_ceil(pool.current_num_threads()).max(1);
                    slots.par_chunks_mut(chunk).enumerate().try_for_each(|(c, part)| {
                        for (j, s) in part.iter_mut().enumerate() {
                            f(c * chunk + j, s)?;
                        }
                        Ok(())
                    })
                })
            }
        }
    }

    fn gather_obs<'py>(&self, py: Python<'py>, final_obs: bool) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let mut flat = Vec::with_capacity(self.slots.len() * self.k);
        for s in &self.slots {
            flat.extend_from_slice(if final_obs { &s.final_obs } else { &s.obs });
        }
        PyArray1::from_vec(py, flat).reshape([self.slots.len(), self.k])
    }
}

#[pymethods]
impl VecEnv {
    #[new]
    #[pyo3(signature = (config_json, cost, num_envs, threads=1))]
    fn new(config_json: &str, cost: &str, num_envs: usize, threads: usize) -> PyResult<Self> {
        if num_envs == 0 || num_envs > 4096 {
            return Err(to_py(Error::invalid("num_envs", format!("is {num_envs}; must be 1 to 4096"))));
        }
        if threads == 0 || threads > 256 {
            return Err(to_py(Error::invalid("threads", format!("is {threads}; must be 1 to 256"))));
        }
        let cfg = TaskConfig::from_json(config_json).map_err(to_py)?;
        let variant = CostVariant::parse(cost).map_err(to_py)?;
        let mut slots = Vec::with_capacity(num_envs);
        for _ in 0..num_envs {
            let env = pushwork::env::Env::new(cfg.clone(), variant).map_err(to_py)?;
            let k = env.observation_size();
            slots.push(Slot {
                env,
                rng: SeededRng::seed_from_u64(0),
                obs: vec![0.0; k],
                final_obs: vec![0.0; k],
                out: Out::default(),
            });
        }
        let k = slots[0].obs.len();
        let pool = if threads > 1 {
            Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .map_err(|e| to_py(Error::invalid("threads", e.to_string())))?,
            )
        } else {
            None
        };
        Ok(VecEnv { slots, k, pool, started: false })
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.slots.len()
    }

    /// Observation length of one env.
    #[getter]
    fn observation_size(&self) -> usize {
        self.k
    }

    /// Resets every env: env i with `seeds[i]`. Returns the observations (`n x k` float32).
    fn reset<'py>(&mut self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        if seeds.len() != self.slots.len() {
            return Err(to_py(Error::Length { what: "seeds", got: seeds.len(), expected: self.slots.len() }));
        }
        let seeds = &seeds;
        py.detach(|| self.run(|i, s| s.reset(seeds[i]))).map_err(to_py)?;
        self.started = true;
        self.gather_obs(py, false)
    }

    /// Steps every env with its action (int64 array of length n), the GIL released. Returns
    /// `(obs, rewards, terminated, truncated, costs, pushing_energy, exact_work, robot_energy,
    /// success, collision, pushing, final_obs, summaries)`: `final_obs` holds the last
    /// observation of each env whose episode ended (rows of the others are stale) and
    /// `summaries` a list with the episode summary dict of each of those (None elsewhere).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<i64>,
    ) -> PyResult<Bound<'py, pyo3::types::PyTuple>> {
        if !self.started {
            return Err(to_py(Error::NotReset));
        }
        let a = actions.as_slice()?;
        let n = self.slots.len();
        if a.len() != n {
            return Err(to_py(Error::Length { what: "actions", got: a.len(), expected: n }));
        }
        for &x in a {
            pushwork::sim::Action::from_index(x).map_err(to_py)?;
        }
        let a: Vec<i64> = a.to_vec();
        let a = &a;
        let r = py.detach(|| self.run(|i, s| s.step(a[i])));
        if let Err(e) = r {
            // Only an internal failure can get here (actions were checked); the envs must be reset.
            self.started = false;
            return Err(to_py(e));
        }
        let col = |f: &dyn Fn(&Out) -> f64| -> Vec<f64> { self.slots.iter().map(|s| f(&s.out)).collect() };
        let flag = |f: &dyn Fn(&Out) -> bool| -> Vec<bool> { self.slots.iter().map(|s| f(&s.out)).collect() };
        let any_done = self.slots.iter().any(|s| s.out.summary.is_some());
        let summaries = PyList::empty(py);
        if any_done {
            for s in &self.slots {
                match &s.out.summary {
                    Some(sum) => summaries.append(summary_dict(py, sum)?)?,
                    None => summaries.append(py.None())?,
                }
            }
        }
        let items: Vec<Bound<'py, PyAny>> = vec![
            self.gather_obs(py, false)?.into_any(),
            PyArray1::from_vec(py, col(&|o| o.reward)).into_any(),
            PyArray1::from_vec(py, flag(&|o| o.terminated)).into_any(),
            PyArray1::from_vec(py, flag(&|o| o.truncated)).into_any(),
            PyArray1::from_vec(py, col(&|o| o.cost)).into_any(),
            PyArray1::from_vec(py, col(&|o| o.pushing)).into_any(),
            PyArray1::from_vec(py, col(&|o| o.exact)).into_any(),
            PyArray1::from_vec(py, col(&|o| o.robot)).into_any(),
            PyArray1::from_vec(py, flag(&|o| o.success)).into_any(),
            PyArray1::from_vec(py, flag(&|o| o.collision)).into_any(),
            PyArray1::from_vec(py, flag(&|o| o.pushed)).into_any(),
            if any_done { self.gather_obs(py, true)?.into_any() } else { py.None().into_bound(py) },
            summaries.into_any(),
        ];
        pyo3::types::PyTuple::new(py, items)
    }

    /// Steps `steps` times with actions drawn uniformly from a xoshiro seeded with `seed`, the
    /// GIL released throughout, without building any Python objects: the raw speed of the vector
    /// env from Python. Returns the number of episodes that ended.
    fn step_random(&mut self, py: Python<'_>, steps: usize, seed: u64) -> PyResult<u64> {
        if !self.started {
            return Err(to_py(Error::NotReset));
        }
        let n = self.slots.len();
        let mut rng = SeededRng::seed_from_u64(seed);
        let mut actions = vec![0i64; n];
        let mut ended = 0u64;
        let r: Result<(), Error> = py.detach(|| {
            for _ in 0..steps {
                for a in actions.iter_mut() {
                    *a = (rng.next_u64() % 4) as i64;
                }
                let a = &actions;
                self.run(|i, s| s.step(a[i]))?;
                ended += self.slots.iter().filter(|s| s.out.summary.is_some()).count() as u64;
            }
            Ok(())
        });
        r.map_err(to_py)?;
        Ok(ended)
    }

    /// The task config as JSON text.
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(self.slots[0].env.config()).map_err(|e| json_err("task config", e))
    }

    /// Env i's FNV-1a digest since its last reset.
    fn digest(&self, i: usize) -> PyResult<u64> {
        self.slots
            .get(i)
            .map(|s| s.env.digest())
            .ok_or_else(|| to_py(Error::invalid("index", format!("{i} is not below {}", self.slots.len()))))
    }
}
