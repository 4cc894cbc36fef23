//! `Policy` in JS: a policy file, acting on observations.

use wasm_bindgen::prelude::*;

use crate::io::{PolicyFile, MAX_POLICY_BYTES};
use crate::rl::PolicyScratch;
use crate::web::convert::{js, observation, text, to_js};

/// A trained policy, from the policy JSON the CLI, the lab and Python write.
#[wasm_bindgen(js_name = Policy)]
pub struct JsPolicy {
    pub(crate) file: PolicyFile,
    scratch: PolicyScratch,
}

impl JsPolicy {
    pub(crate) fn of(file: PolicyFile) -> JsPolicy {
        JsPolicy { file, scratch: PolicyScratch::default() }
    }
}

#[wasm_bindgen(js_class = Policy)]
impl JsPolicy {
    /// Parses and validates a policy file's text (at most 16 MiB).
    #[wasm_bindgen(constructor)]
    pub fn new(#[wasm_bindgen(unchecked_param_type = "string")] json: JsValue) -> Result<JsPolicy, JsError> {
        let text = text(&json, "policy", MAX_POLICY_BYTES)?;
        Ok(JsPolicy::of(PolicyFile::from_json(&text).map_err(js)?))
    }

    /// The greedy action of an observation (a Float32Array or an array of numbers).
    pub fn act(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] obs: JsValue,
    ) -> Result<usize, JsError> {
        let x = observation(&obs, self.file.policy.observation_size())?;
        Ok(self.file.policy.act_greedy(&x, &mut self.scratch))
    }

    /// The probability of each action.
    pub fn probabilities(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] obs: JsValue,
    ) -> Result<Vec<f32>, JsError> {
        let x = observation(&obs, self.file.policy.observation_size())?;
        self.file.policy.evaluate(&x, &mut self.scratch);
        Ok(self.scratch.probs.clone())
    }

    /// The critic's value of an observation.
    pub fn value(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Float32Array | number[]")] obs: JsValue,
    ) -> Result<f32, JsError> {
        let x = observation(&obs, self.file.policy.observation_size())?;
        Ok(self.file.policy.evaluate(&x, &mut self.scratch).0)
    }

    /// The task it was trained for ("friction", "mass", "cartpole").
    pub fn task(&self) -> String {
        self.file.task.clone()
    }

    /// The cost variant it was trained with ("none" for a budget policy).
    pub fn cost(&self) -> String {
        self.file.cost.map(|c| c.name().to_string()).unwrap_or_default()
    }

    /// Its energy budget, `{ joules, energy, ... }`, or null.
    #[wasm_bindgen(unchecked_return_type = "Budget | null")]
    pub fn budget(&self) -> Result<JsValue, JsError> {
        to_js(&self.file.training.config.budget)
    }

    /// The task config it was trained on.
    #[wasm_bindgen(js_name = taskConfig, unchecked_return_type = "TaskConfig | null")]
    pub fn task_config(&self) -> Result<JsValue, JsError> {
        to_js(&self.file.task_config)
    }

    /// The cost normaliser its first training env ended with (what c(t) was computed with).
    #[wasm_bindgen(unchecked_return_type = "Normaliser | null")]
    pub fn normaliser(&self) -> Result<JsValue, JsError> {
        to_js(&self.file.normalisers.first())
    }

    /// The command that trained it.
    pub fn command(&self) -> String {
        self.file.command.clone()
    }

    /// The names of its observation components and of its actions.
    #[wasm_bindgen(unchecked_return_type = "{ observation: string[]; actions: string[] }")]
    pub fn names(&self) -> Result<JsValue, JsError> {
        #[derive(serde::Serialize)]
        struct Names<'a> {
            observation: &'a [String],
            actions: &'a [String],
        }
        to_js(&Names { observation: &self.file.observation, actions: &self.file.actions })
    }

    /// The policy file's text.
    #[wasm_bindgen(js_name = toJSON)]
    pub fn to_json(&self) -> Result<String, JsError> {
        self.file.to_json().map_err(js)
    }
}
