//! The wasm facade under Node (`wasm-pack test --node crate`): the API, a table of bad inputs
//! (each followed by a call that must still work), policy round trip, a short training, and the
//! core's golden rollout digests, which must equal the native ones bit for bit.
#![cfg(target_arch = "wasm32")]

use pushwork::web::{rollout_digest, JsEnv, JsPolicy, JsTrainer};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

/// The native golden digests (`tests/env.rs`).
const GOLDEN_FRICTION: &str = "f2665cf197d585b1";
const GOLDEN_MASS: &str = "19a96dd3aa1690bd";

fn options(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

fn still_works() {
    let mut env = JsEnv::new("friction", JsValue::UNDEFINED).unwrap();
    env.reset(1.0, None).unwrap();
    assert!(env.step(0.0).is_ok());
}

fn small_trainer() -> JsTrainer {
    JsTrainer::new(options(
        r#"{"task":"friction","cost":"pushing-running","seed":3,"steps":512,
            "ppo":{"num_envs":2,"num_steps":128,"minibatch_size":64,"update_epochs":2}}"#,
    ))
    .unwrap()
}

#[wasm_bindgen_test]
fn env_api() {
    let mut env = JsEnv::new("mass", options(r#"{"cost":"exact-running","masses":[12,40]}"#)).unwrap();
    assert_eq!((env.observation_size(), env.action_count()), (12, 4));
    let obs = env.reset(5.0, Some(3)).unwrap();
    assert_eq!(obs.len(), 12);
    assert!(env.step(0.0).is_ok());
    assert_eq!(env.frame().len(), 9);
    assert_eq!(env.digest().len(), 16);
    assert!(env.episode().is_ok() && env.config().is_ok() && env.normaliser().is_ok());
}

#[wasm_bindgen_test]
fn bad_inputs_raise_errors_and_the_module_keeps_working() {
    let bad_envs: [(&str, &str); 6] = [
        ("stairs", "{}"),
        ("friction", r#"{"masses":[-10]}"#),
        ("friction", r#"{"muBelow":11}"#),
        ("mass", r#"{"masses":[10]}"#),
        ("friction", r#"{"cost":"cheap"}"#),
        ("friction", r#"{"unknownField":1}"#),
    ];
    for (task, opts) in bad_envs {
        assert!(JsEnv::new(task, options(opts)).is_err(), "{task} {opts}");
        still_works();
    }
    let mut env = JsEnv::new("friction", JsValue::UNDEFINED).unwrap();
    for seed in [f64::NAN, f64::INFINITY, -1.0] {
        assert!(env.reset(seed, None).is_err(), "seed {seed}");
        still_works();
    }
    env.reset(0.0, None).unwrap();
    for action in [4.0, -1.0, f64::NAN, 0.5, f64::INFINITY] {
        assert!(env.step(action).is_err(), "action {action}");
        assert!(env.step(3.0).is_ok(), "env usable after action {action}");
    }
    assert!(env.reset(0.0, Some(1)).is_err(), "a fixed layout has one configuration");
    still_works();
    for text in ["", "{", "[1,2]", r#"{"format":"pushwork-policy"}"#] {
        assert!(JsPolicy::new(text).is_err(), "{text}");
        still_works();
    }
    let huge = format!("{{\"pad\":\"{}\"}}", "x".repeat(17 << 20));
    assert!(JsPolicy::new(&huge).is_err());
    still_works();
    // A friction policy asked about a mass observation.
    let mut p = small_trainer().policy().unwrap();
    assert!(p.act(&[0.0; 12]).is_err());
    assert!(p.act(&[f32::NAN; 8]).is_err());
    assert!(p.act(&[0.0; 8]).is_ok());
    assert!(JsTrainer::new(options(r#"{"task":"mass","steps":-5}"#)).is_err());
    assert!(JsTrainer::resume("{}").is_err());
    still_works();
}

#[wasm_bindgen_test]
fn policy_round_trip_and_short_training() {
    let mut t = small_trainer();
    let mut progress = js_sys::Object::new().into();
    for _ in 0..3 {
        progress = t.run(1).unwrap();
    }
    let steps = js_sys::Reflect::get(&progress, &"steps".into()).unwrap().as_f64().unwrap();
    let done = js_sys::Reflect::get(&progress, &"done".into()).unwrap().as_bool().unwrap();
    assert_eq!((steps, done), (512.0, true));
    let p = t.policy().unwrap();
    let text = p.to_json().unwrap();
    let back = JsPolicy::new(&text).unwrap();
    assert_eq!(back.to_json().unwrap(), text);
    assert_eq!((back.task(), back.cost()), ("friction".to_string(), "pushing-running".to_string()));
    // Save and resume.
    let saved = t.save().unwrap();
    let resumed = JsTrainer::resume(&saved).unwrap();
    assert_eq!(resumed.steps(), 512.0);
}

#[wasm_bindgen_test]
fn golden_digests_match_native() {
    assert_eq!(rollout_digest("friction", "pushing-running", 7.0, 3000).unwrap(), GOLDEN_FRICTION);
    assert_eq!(rollout_digest("mass", "pushing-running", 7.0, 3000).unwrap(), GOLDEN_MASS);
}
