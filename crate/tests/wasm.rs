//! The wasm facade under Node (`wasm-pack test --node crate`): the API, a table of bad inputs
//! (each followed by a call that must still work), policy round trip, a short training with save
//! and resume, and the core's golden rollout digests, which must equal the native ones bit for
//! bit. (The JS side of the boundary, with random values of every type, is `tests/boundary.test.mjs`.)
#![cfg(target_arch = "wasm32")]

use pushwork::web::rollout_digest;
use pushwork::web::JsEnv;
use pushwork::web::JsPolicy;
use pushwork::web::JsTrainer;
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

/// The native golden digests (`tests/env.rs`).
const GOLDEN_FRICTION: &str = "f2665cf197d585b1";
const GOLDEN_MASS: &str = "19a96dd3aa1690bd";

fn options(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

fn s(x: &str) -> JsValue {
    JsValue::from_str(x)
}

fn n(x: f64) -> JsValue {
    JsValue::from_f64(x)
}

fn still_works() {
    let mut env = JsEnv::new(s("friction"), JsValue::UNDEFINED).unwrap();
    env.reset(n(1.0), JsValue::UNDEFINED).unwrap();
    assert!(env.step(n(0.0)).is_ok());
}

fn small_trainer() -> JsTrainer {
    JsTrainer::new(options(
        r#"{"task":"friction","cost":"pushing-running","seed":3,"steps":512,
            "ppo":{"numEnvs":2,"numSteps":128,"minibatchSize":64,"updateEpochs":2}}"#,
    ))
    .map_err(message)
    .unwrap()
}

/// The message of a JS error.
fn message(e: wasm_bindgen::JsError) -> String {
    let v: JsValue = e.into();
    js_sys::Reflect::get(&v, &s("message")).unwrap().as_string().unwrap_or_default()
}

#[wasm_bindgen_test]
fn env_api() {
    let mut env = JsEnv::new(s("mass"), options(r#"{"cost":"exact-running","masses":[12,40]}"#)).unwrap();
    assert_eq!((env.observation_size(), env.action_count()), (12, 4));
    let obs = env.reset(n(5.0), n(3.0)).unwrap();
    assert_eq!(obs.len(), 12);
    assert!(env.step(n(0.0)).is_ok());
    assert_eq!(env.frame().len(), 9);
    assert_eq!(env.digest().len(), 16);
    assert!(env.episode().is_ok() && env.config().is_ok() && env.normaliser().is_ok());
    // camelCase out: the step's info.
    let step = env.step(n(3.0)).unwrap();
    let info = js_sys::Reflect::get(&step, &s("info")).unwrap();
    assert!(js_sys::Reflect::get(&info, &s("pushingEnergy")).unwrap().as_f64().is_some());
    assert!(js_sys::Reflect::get(&info, &s("pushing_energy")).unwrap().is_undefined());
}

#[wasm_bindgen_test]
fn bad_inputs_raise_errors_and_the_module_keeps_working() {
    let bad_envs: [(JsValue, &str); 10] = [
        (s("stairs"), "{}"),
        (s("friction"), r#"{"masses":[-10]}"#),
        (s("friction"), r#"{"muBelow":11}"#),
        (s("mass"), r#"{"masses":[10]}"#),
        (s("friction"), r#"{"cost":"cheap"}"#),
        (s("friction"), r#"{"unknownField":1}"#),
        (s("friction"), r#"{"mu_below":0.3}"#),
        (s("friction"), r#"{"drive":"rocket"}"#),
        (n(7.0), "{}"),
        (JsValue::NULL, "{}"),
    ];
    for (task, opts) in bad_envs {
        assert!(JsEnv::new(task.clone(), options(opts)).is_err(), "{task:?} {opts}");
        still_works();
    }
    let mut env = JsEnv::new(s("friction"), JsValue::UNDEFINED).unwrap();
    for seed in [n(f64::NAN), n(f64::INFINITY), n(-1.0), n(1.5), n(2f64.powi(60)), s("3")] {
        assert!(env.reset(seed.clone(), JsValue::UNDEFINED).is_err(), "seed {seed:?}");
        still_works();
    }
    env.reset(n(0.0), JsValue::UNDEFINED).unwrap();
    for action in [n(4.0), n(-1.0), n(f64::NAN), n(0.5), n(f64::INFINITY), s("0"), JsValue::NULL] {
        assert!(env.step(action.clone()).is_err(), "action {action:?}");
        assert!(env.step(n(3.0)).is_ok(), "env usable after action {action:?}");
    }
    assert!(env.reset(n(0.0), n(1.0)).is_err(), "a fixed layout has one configuration");
    still_works();
    for text in ["", "{", "[1,2]", r#"{"format":"pushwork-policy"}"#] {
        assert!(JsPolicy::new(s(text)).is_err(), "{text}");
        still_works();
    }
    assert!(JsPolicy::new(n(3.0)).is_err());
    let huge = format!("{{\"pad\":\"{}\"}}", "x".repeat(17 << 20));
    assert!(JsPolicy::new(s(&huge)).is_err());
    still_works();
    // A friction policy asked about a mass observation.
    let mut p = small_trainer().policy().unwrap();
    let obs = |xs: &[f32]| JsValue::from(js_sys::Float32Array::from(xs));
    assert!(p.act(obs(&[0.0; 12])).is_err());
    assert!(p.act(obs(&[f32::NAN; 8])).is_err());
    assert!(p.act(s("[0,0,0,0,0,0,0,0]")).is_err());
    assert!(p.act(obs(&[0.0; 8])).is_ok());
    // Nested options: an unknown key or a NaN at depth is refused.
    assert!(JsTrainer::new(options(r#"{"task":"mass","steps":-5}"#)).is_err());
    assert!(JsTrainer::new(options(r#"{"ppo":{"lr":0.001}}"#)).is_err());
    let nan_lr = js_sys::Object::new();
    let ppo = js_sys::Object::new();
    js_sys::Reflect::set(&ppo, &s("learningRate"), &n(f64::NAN)).unwrap();
    js_sys::Reflect::set(&nan_lr, &s("ppo"), &ppo).unwrap();
    assert!(JsTrainer::new(nan_lr.into()).is_err());
    assert!(
        JsTrainer::new(options(r#"{"steps":1e12}"#)).is_err(),
        "an absurd size is refused before allocating"
    );
    assert!(JsTrainer::new(options(r#"{"ppo":{"numEnvs":100000}}"#)).is_err());
    assert!(JsTrainer::resume(s("{}")).is_err());
    let mut t = small_trainer();
    assert!(t.run(n(1e9)).is_err() && t.run(n(0.0)).is_err(), "unbounded runs are refused");
    still_works();
}

#[wasm_bindgen_test]
fn policy_round_trip_and_short_training() {
    let mut t = small_trainer();
    let mut progress = js_sys::Object::new().into();
    for _ in 0..3 {
        progress = t.run(n(1.0)).unwrap();
    }
    let steps = js_sys::Reflect::get(&progress, &s("steps")).unwrap().as_f64().unwrap();
    let done = js_sys::Reflect::get(&progress, &s("done")).unwrap().as_bool().unwrap();
    assert_eq!((steps, done), (512.0, true));
    let p = t.policy().unwrap();
    let text = p.to_json().unwrap();
    let back = JsPolicy::new(s(&text)).unwrap();
    assert_eq!(back.to_json().unwrap(), text);
    assert_eq!((back.task(), back.cost()), ("friction".to_string(), "pushing-running".to_string()));
    // The env a policy was trained for carries its normaliser.
    let env = JsEnv::from_policy(&back, JsValue::UNDEFINED).unwrap();
    assert_eq!(env.cost(), "pushing-running");
    // Save and resume.
    let saved = t.save().unwrap();
    let resumed = JsTrainer::resume(s(&saved)).unwrap();
    assert_eq!(resumed.steps(), 512.0);
}

#[wasm_bindgen_test]
fn golden_digests_match_native() {
    assert_eq!(
        rollout_digest(s("friction"), s("pushing-running"), n(7.0), n(3000.0)).unwrap(),
        GOLDEN_FRICTION
    );
    assert_eq!(rollout_digest(s("mass"), s("pushing-running"), n(7.0), n(3000.0)).unwrap(), GOLDEN_MASS);
}

/// A JS value made by a snippet of JS.
fn js(body: &str) -> JsValue {
    js_sys::Function::new_no_args(body).call0(&JsValue::NULL).unwrap()
}

#[wasm_bindgen_test]
fn hostile_values_are_refused_and_leave_the_objects_usable() {
    let mut env = JsEnv::new(s("friction"), JsValue::UNDEFINED).unwrap();
    env.reset(n(0.0), JsValue::UNDEFINED).unwrap();
    let hostile = [
        "return { get robot() { throw new Error('getter') } }",
        "return new Proxy({}, { ownKeys() { throw new Error('ownKeys') } })",
        "return new Proxy({}, { getPrototypeOf() { throw new Error('proto') } })",
        "const r = Proxy.revocable({}, {}); r.revoke(); return r.proxy",
        "const o = {}; o.boxes = o; return o",
        "return { boxes: new Array(100000).fill(new Array(100000).fill(0)) }",
        "return Object.create(new Float32Array(8))",
    ];
    for body in hostile {
        let e = env.place(js(body)).map_err(message).err().unwrap_or_default();
        assert!(!e.is_empty(), "{body} is refused with a message");
        // The env was borrowed during the call; a throw inside must not leave it borrowed.
        assert!(env.step(n(3.0)).is_ok(), "env usable after {body}: {e}");
    }
    let mut p = small_trainer().policy().unwrap();
    for body in [
        "return Object.create(new Float32Array(8))",
        "return new Proxy([1, 2], { get() { throw new Error('get') } })",
    ] {
        assert!(p.act(js(body)).is_err(), "{body}");
        assert!(p.act(JsValue::from(js_sys::Float32Array::from(&[0.0f32; 8][..]))).is_ok());
    }
    // A trainer whose updates would take hours in the page is refused before it is built.
    for recipe in [
        r#"{"ppo":{"numEnvs":1024,"numSteps":1024}}"#,
        r#"{"ppo":{"updateEpochs":1000,"hidden":[1024,1024,1024]}}"#,
    ] {
        let e = JsTrainer::new(options(recipe)).map(|_| ()).map_err(message).unwrap_err();
        assert!(e.contains("ppo"), "{e}");
    }
    // Error paths name the field at fault, in camelCase.
    let e = JsTrainer::new(options(r#"{"ppo":{"numEnvs":1.5}}"#)).map(|_| ()).map_err(message).unwrap_err();
    assert!(e.contains("ppo.numEnvs"), "{e}");
    let e = JsEnv::new(s("friction"), options(r#"{"config":{"floor":{"muBelow":"x"}}}"#))
        .map(|_| ())
        .map_err(message)
        .unwrap_err();
    assert!(e.contains("config.floor.muBelow") || e.contains("config"), "{e}");
    still_works();
}
