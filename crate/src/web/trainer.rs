//! `Trainer` in JS: the project's training recipe, run in the page: one update at a time in one
//! module (`run`), or each update spread over workers, each with its own module (the steps after
//! `run`; `rl::ppo::spread` says how, and why the bytes do not depend on the number of workers).

use serde::Serialize;
use serde_json::Value;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use crate::env::Env;
use crate::rl::ppo::{decode_chunks, encode_chunks, Minibatch, PpoConfig, Trainer, UpdateStats};
use crate::train::MAX_CHECKPOINT_BYTES;
use crate::train::{Checkpoint, Progress, Recipe};
use crate::web::convert::{bad, from_json_value, integer, is_array, js, json_of, text, to_js};
use crate::web::policy::JsPolicy;

/// Most updates one `Trainer.run` call may run (about a second each on the friction task), so
/// that a call cannot freeze the page for long.
pub const MAX_UPDATES_PER_RUN: u32 = 64;
/// Most environment steps a trainer in the page may train for.
pub const MAX_TRAIN_STEPS: u64 = 50_000_000;
/// Most samples one update may collect in the page (`numEnvs x numSteps`), so that one update
/// cannot run for hours (the project's recipe collects 4,096; the paper's 4,000).
pub const MAX_PAGE_BATCH: usize = 1 << 16;
/// Most multiply-adds one update's epochs may cost in the page, estimated as samples x epochs x
/// the weights of the actor and both critics (the paper's preset: about 3e10, a minute or two).
pub const MAX_UPDATE_WORK: f64 = 6e10;

/// Refuses a recipe whose updates would be too long for the page (checked before anything is
/// allocated).
fn check_page_limits(recipe: &Recipe) -> Result<(), JsError> {
    let what = "trainer options";
    if recipe.steps > MAX_TRAIN_STEPS {
        return Err(bad(what, format!("steps: at most {MAX_TRAIN_STEPS} in the page, not {}", recipe.steps)));
    }
    let ppo = recipe.ppo_config().map_err(js)?;
    ppo.validate().map_err(js)?;
    let batch = ppo.num_envs.saturating_mul(ppo.num_steps);
    if batch > MAX_PAGE_BATCH {
        return Err(bad(
            what,
            format!("ppo: numEnvs x numSteps is {batch}, above the {MAX_PAGE_BATCH} samples an update may collect in the page"),
        ));
    }
    // Weights of one network: the largest observation (8 boxes, 4 numbers each, and a few more)
    // through the hidden layers to the actions.
    let mut widths = vec![48usize];
    widths.extend(&ppo.hidden);
    widths.push(4);
    let weights: f64 = widths.windows(2).map(|w| (w[0] * w[1]) as f64).sum();
    let work = batch as f64 * ppo.update_epochs as f64 * 3.0 * weights;
    if work > MAX_UPDATE_WORK {
        return Err(bad(
            what,
            format!(
                "ppo: an update would cost about {work:.1e} multiply-adds (samples x updateEpochs x weights), above the {MAX_UPDATE_WORK:.0e} the page allows"
            ),
        ));
    }
    Ok(())
}

/// What `Trainer.run` returns: where the training is, and the episodes of the updates it ran.
#[derive(Serialize)]
struct RunProgress {
    steps: u64,
    total_steps: u64,
    updates: u64,
    done: bool,
    episodes: usize,
    success_rate: f64,
    success_energy: f64,
    /// Under a budget: the multiplier and the mean episode energy of the last update.
    lagrange_multiplier: f64,
    episode_energy: f64,
    /// The last update's diagnostics.
    last: UpdateStats,
}

/// PPO training in the page.
#[wasm_bindgen(js_name = Trainer)]
pub struct JsTrainer {
    trainer: Trainer<Env>,
    recipe: Recipe,
    /// The minibatch being learnt (spread over workers), as given out or followed.
    job: Option<Minibatch>,
}

#[wasm_bindgen(js_class = Trainer)]
impl JsTrainer {
    /// `new Trainer(recipe)`: the recipe in camelCase (`{ task, cost, seed, steps, preset,
    /// configuration, startNoise, shaping, observation, drive, ppo: { numEnvs, learningRate, ... },
    /// budget }`), every field optional; `budget` is an object `{ joules, energy, ... }` or a
    /// number of joules. Defaults: the project's recipe (`pushwork train`).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_optional_param_type = "Recipe")] options: JsValue,
    ) -> Result<JsTrainer, JsError> {
        let recipe = recipe_of(&options)?;
        let trainer = recipe.trainer().map_err(js)?;
        Ok(JsTrainer { trainer, recipe, job: None })
    }

    /// `Trainer.fineTune(policy, recipe)`: a training of `recipe` (as for `new Trainer`; give the
    /// policy's `hidden` widths and observation frame) that starts from `policy`'s weights, e.g. a
    /// physics-aware policy fine-tuned to the scene on screen (`recipe.scene`). `recipe.from`
    /// names the policy in the new policy's command (default: "a policy of the page").
    #[wasm_bindgen(js_name = fineTune)]
    pub fn fine_tune(
        policy: &JsPolicy,
        #[wasm_bindgen(unchecked_optional_param_type = "Recipe")] options: JsValue,
    ) -> Result<JsTrainer, JsError> {
        let mut recipe = recipe_of(&options)?;
        recipe.from.get_or_insert_with(|| "a policy of the page".into());
        // What the options leave out is the policy's: its observation, its reward's shaping and
        // budget rule, and its PPO settings, but for the learning rate: a fresh training's, as
        // `pushwork train --from` takes it (fine-tuning friction-aware to the paper's scene at
        // 1.25x its least energy succeeded in 0.14 of episodes at 3e-5, 1.00 at 3e-4: docs/lab.md).
        let file = &policy.file;
        let given = |k: &str| named(&options, k);
        if let Some(t) = &file.task_config {
            if !given("observation") {
                recipe.observation = Some(t.observation);
            }
            if !given("budgetRule") {
                recipe.budget_rule = t.budget;
            }
            if !given("approachShaping") {
                recipe.approach_shaping = t.approach_shaping;
            }
            if !given("energyShaping") {
                recipe.energy_shaping = t.energy_shaping;
            }
            if !given("shaping") {
                recipe.shaping = Some(t.shaping);
            }
            if !given("overBudgetReward") {
                recipe.over_budget_reward = Some(t.over_budget_reward);
            }
        }
        let c = &file.training.config;
        let o = &mut recipe.ppo;
        o.hidden.get_or_insert_with(|| c.hidden.clone());
        o.num_envs.get_or_insert(c.num_envs);
        o.num_steps.get_or_insert(c.num_steps);
        o.minibatch_size.get_or_insert(c.minibatch_size);
        o.update_epochs.get_or_insert(c.update_epochs);
        o.ent_coef.get_or_insert(c.ent_coef);
        o.learning_rate.get_or_insert(PpoConfig::default().learning_rate);
        check_page_limits(&recipe)?;
        let trainer = recipe.trainer_from(file).map_err(js)?;
        Ok(JsTrainer { trainer, recipe, job: None })
    }

    /// Runs up to `updates` rollout-and-update iterations (1 to 64; fewer once training is
    /// complete).
    #[wasm_bindgen(unchecked_return_type = "Progress")]
    pub fn run(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "number")] updates: JsValue,
    ) -> Result<JsValue, JsError> {
        let n = integer(&updates, "updates", MAX_UPDATES_PER_RUN as f64)?;
        if n == 0 {
            return Err(bad("updates", "must be at least 1"));
        }
        let mut done = vec![];
        for _ in 0..n {
            if self.trainer.done() {
                break;
            }
            self.recipe.stage(&mut self.trainer).map_err(js)?;
            done.push(self.trainer.update().map_err(js)?);
        }
        self.progress(&done)
    }

    /// Where the training is after the updates `done`, as `run` returns it.
    fn progress(&self, done: &[UpdateStats]) -> Result<JsValue, JsError> {
        let p = Progress::of(done);
        let st = self.trainer.state();
        let last = done.last().cloned().unwrap_or_default();
        to_js(&RunProgress {
            steps: st.global_step,
            // The steps the training will have taken when done: whole updates, so at least the
            // recipe's (705k for 700k of 8,192-step updates), the figure `steps` ends at.
            total_steps: st.config.num_updates() * st.config.batch_size() as u64,
            updates: st.updates,
            done: self.trainer.done(),
            episodes: p.episodes,
            success_rate: p.success_rate,
            success_energy: p.success_energy,
            lagrange_multiplier: last.lagrange_multiplier,
            episode_energy: last.episode_energy,
            last,
        })
    }

    // One update spread over workers (each a replica: a trainer made with the same arguments in
    // its own module). The coordinator calls beginRollout, rollOut of its envs, importRollouts
    // of each worker's, endRollout, batch, beginLearning, then for each nextMinibatch its own
    // gradients and applyGradients of all, and endUpdate; a worker calls followRollout, rollOut,
    // rollouts, setBatch, followMinibatch and gradients. The bytes are the same whatever the
    // number of workers (docs/lab.md).

    /// How many envs the training rolls out (the ranges `rollOut` shares out).
    #[wasm_bindgen(js_name = envCount)]
    pub fn env_count(&self) -> u32 {
        self.trainer.state().config.num_envs as u32
    }

    /// Coordinator: starts an update's rollout; returns the order for the workers.
    #[wasm_bindgen(js_name = beginRollout)]
    pub fn begin_rollout(&mut self) -> Result<Vec<u8>, JsError> {
        if self.trainer.done() {
            return Err(bad("beginRollout", "the training is complete"));
        }
        self.recipe.stage(&mut self.trainer).map_err(js)?;
        self.trainer.begin_rollout();
        Ok(self.trainer.rollout_order())
    }

    /// Worker: takes the coordinator's order (its networks, and where the training is).
    #[wasm_bindgen(js_name = followRollout)]
    pub fn follow_rollout(&mut self, order: &[u8]) -> Result<(), JsError> {
        self.trainer.follow_rollout_order(order).map_err(js)?;
        self.recipe.stage(&mut self.trainer).map_err(js)
    }

    /// Rolls out the envs `first..end`.
    #[wasm_bindgen(js_name = rollOut)]
    pub fn roll_out(&mut self, first: u32, end: u32) -> Result<(), JsError> {
        self.trainer.roll_out(first as usize..end as usize).map_err(js)
    }

    /// Worker: the rollouts of envs `first..end`, for the coordinator.
    pub fn rollouts(&self, first: u32, end: u32) -> Result<Vec<u8>, JsError> {
        self.trainer.rollout_bytes(first as usize..end as usize).map_err(js)
    }

    /// Coordinator: a worker's rollouts.
    #[wasm_bindgen(js_name = importRollouts)]
    pub fn import_rollouts(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        self.trainer.import_rollouts(bytes).map(|_| ()).map_err(js)
    }

    /// Coordinator: ends the rollout once every env rolled out or was imported.
    #[wasm_bindgen(js_name = endRollout)]
    pub fn end_rollout(&mut self) -> Result<(), JsError> {
        self.trainer.end_rollout().map_err(js)
    }

    /// Coordinator: the batch, for the workers.
    pub fn batch(&self) -> Vec<u8> {
        self.trainer.batch_bytes()
    }

    /// Worker: takes the coordinator's batch.
    #[wasm_bindgen(js_name = setBatch)]
    pub fn set_batch(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        self.trainer.set_batch(bytes).map_err(js)
    }

    /// Coordinator: starts the update's epochs.
    #[wasm_bindgen(js_name = beginLearning)]
    pub fn begin_learning(&mut self) -> Result<(), JsError> {
        self.job = None;
        self.trainer.begin_learning().map_err(js)
    }

    /// Coordinator: the next minibatch with the networks as they are, for the workers, or
    /// undefined once the epochs are over.
    #[wasm_bindgen(js_name = nextMinibatch)]
    pub fn next_minibatch(&mut self) -> Option<Vec<u8>> {
        self.job = self.trainer.next_minibatch();
        self.job.as_ref().map(|j| self.trainer.minibatch_bytes(j))
    }

    /// How many chunks the current minibatch's gradient is summed over (the ranges `gradients`
    /// shares out).
    #[wasm_bindgen(js_name = chunkCount)]
    pub fn chunk_count(&self) -> u32 {
        self.job.as_ref().map_or(0, |j| j.chunks() as u32)
    }

    /// Worker: takes a minibatch and the coordinator's networks.
    #[wasm_bindgen(js_name = followMinibatch)]
    pub fn follow_minibatch(&mut self, bytes: &[u8]) -> Result<(), JsError> {
        self.job = Some(self.trainer.follow_minibatch(bytes).map_err(js)?);
        Ok(())
    }

    /// The gradients of chunks `first..end` of the current minibatch.
    pub fn gradients(&self, first: u32, end: u32) -> Result<Vec<u8>, JsError> {
        let job = self.job.as_ref().ok_or_else(|| bad("gradients", "no minibatch is being learnt"))?;
        let chunks = self.trainer.chunk_gradients(job, first as usize..end as usize).map_err(js)?;
        Ok(encode_chunks(&chunks))
    }

    /// Coordinator: every chunk's gradients (the workers' `gradients`, in chunk order) summed
    /// in that order, and a step of the optimiser.
    #[wasm_bindgen(js_name = applyGradients)]
    pub fn apply_gradients(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array[]")] parts: JsValue,
    ) -> Result<(), JsError> {
        if !is_array(&parts) {
            return Err(bad("applyGradients", "takes an array of the workers' gradients"));
        }
        let mut all = vec![];
        for (k, p) in js_sys::Array::from(&parts).iter().enumerate() {
            let bytes = p
                .dyn_into::<js_sys::Uint8Array>()
                .map_err(|_| bad("applyGradients", format!("part {k} is not a Uint8Array")))?;
            all.extend(decode_chunks(&bytes.to_vec()).map_err(js)?);
        }
        self.trainer.apply_minibatch(all).map_err(js)
    }

    /// Coordinator: ends the update once nextMinibatch gave undefined; returns the progress, as
    /// `run(1)` does.
    #[wasm_bindgen(js_name = endUpdate, unchecked_return_type = "Progress")]
    pub fn end_update(&mut self) -> Result<JsValue, JsError> {
        let stats = self.trainer.end_learning().map_err(js)?;
        self.progress(&[stats])
    }

    /// The current policy.
    pub fn policy(&self) -> Result<JsPolicy, JsError> {
        let cmd = format!("trained in the pushwork lab: {}", self.recipe.command("lab.json"));
        Ok(JsPolicy::of(self.recipe.policy_file(&self.trainer, cmd).map_err(js)?))
    }

    /// The whole training (recipe, networks, optimiser, statistics, normalisers) as JSON text.
    pub fn save(&self) -> Result<String, JsError> {
        Checkpoint::of(&self.recipe, &self.trainer).to_json().map_err(js)
    }

    /// Resumes a training saved by `save`.
    pub fn resume(
        #[wasm_bindgen(unchecked_param_type = "string")] json: JsValue,
    ) -> Result<JsTrainer, JsError> {
        let text = text(&json, "saved training", MAX_CHECKPOINT_BYTES)?;
        let c = Checkpoint::from_json(&text).map_err(js)?;
        let recipe = c.recipe.clone();
        check_page_limits(&recipe)?;
        Ok(JsTrainer { trainer: c.resume(1).map_err(js)?, recipe, job: None })
    }

    /// Environment steps done.
    pub fn steps(&self) -> f64 {
        self.trainer.state().global_step as f64
    }

    /// The recipe (camelCase).
    #[wasm_bindgen(unchecked_return_type = "Recipe")]
    pub fn recipe(&self) -> Result<JsValue, JsError> {
        to_js(&self.recipe)
    }
}

/// The recipe of a page's trainer options (checked against the page's limits).
fn recipe_of(options: &JsValue) -> Result<Recipe, JsError> {
    let mut v = if options.is_undefined() || options.is_null() {
        Value::Object(Default::default())
    } else if options.is_object() && !is_array(options) {
        json_of(options, "", 0)?
    } else {
        return Err(bad("trainer options", "must be an object"));
    };
    // A budget given as a number of joules.
    if let Some(b) = v.get_mut("budget") {
        if let Some(j) = b.as_f64() {
            *b = serde_json::json!({ "joules": j });
        }
    }
    let mut recipe: Recipe = from_json_value(v, "trainer options")?;
    check_page_limits(&recipe)?;
    if recipe.budget.is_some() && !options_name_cost(options) {
        recipe.cost = crate::task::CostVariant::None;
    }
    recipe.threads = 1;
    Ok(recipe)
}

/// Did the options name a cost variant? (A budget without one trains the no-cost reward.)
fn options_name_cost(options: &JsValue) -> bool {
    named(options, "cost")
}

/// Did the options give `key` (not undefined)?
fn named(options: &JsValue, key: &str) -> bool {
    options.is_object() && js_sys::Reflect::get(options, &key.into()).is_ok_and(|c| !c.is_undefined())
}
