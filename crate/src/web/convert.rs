//! The boundary's one casing and its checks. Everything crosses in camelCase: options are read
//! from JS values by walking them (so a NaN, an infinity, a BigInt, a function or a value nested
//! too deep is refused with the path to it, instead of becoming `null` or `0`), their keys turned
//! into the core's snake_case, and deserialized with every struct's `deny_unknown_fields`, so an
//! unknown key is refused at any depth; results go out through JSON values with their keys turned
//! into camelCase. Scalar arguments (seeds, actions, counts) are checked for type and range.

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{Map, Value};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use crate::error::Error;

/// The error of the core, as a JS exception.
pub fn js(e: Error) -> JsError {
    JsError::new(&e.to_string())
}

/// An error naming a JS argument or option.
pub fn bad(what: &str, reason: impl std::fmt::Display) -> JsError {
    JsError::new(&format!("invalid {what}: {reason}"))
}

/// Deepest nesting of an options object.
const MAX_DEPTH: usize = 16;
/// Most elements of an array, or keys of an object, in options.
const MAX_ITEMS: u32 = 100_000;

/// `snake_case` of a `camelCase` key (`muBelow` -> `mu_below`; digits stay: `x2` -> `x2`).
pub fn snake(key: &str) -> String {
    let mut out = String::with_capacity(key.len() + 4);
    for c in key.chars() {
        if c.is_ascii_uppercase() {
            out.push('_');
            out.push(c.to_ascii_lowercase());
        } else {
            out.push(c);
        }
    }
    out
}

/// `camelCase` of a `snake_case` key.
pub fn camel(key: &str) -> String {
    let mut out = String::with_capacity(key.len());
    let mut up = false;
    for c in key.chars() {
        if c == '_' {
            up = true;
        } else if up {
            out.push(c.to_ascii_uppercase());
            up = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// Turns the snake_case field names that serde quotes in its messages (`` `mu_below` ``) into the
/// camelCase names JS wrote.
fn camel_message(msg: &str) -> String {
    let mut out = String::with_capacity(msg.len());
    let mut parts = msg.split('`');
    if let Some(first) = parts.next() {
        out.push_str(first);
    }
    for (i, part) in parts.enumerate() {
        out.push('`');
        if i % 2 == 0 {
            out.push_str(&camel(part));
        } else {
            out.push_str(part);
        }
    }
    out
}

/// Reads a JS value as JSON, with its keys in snake_case; `path` names it in errors.
pub fn json_of(v: &JsValue, path: &str, depth: usize) -> Result<Value, JsError> {
    if depth > MAX_DEPTH {
        return Err(bad(path, format!("nested more than {MAX_DEPTH} deep")));
    }
    if v.is_null() || v.is_undefined() {
        return Ok(Value::Null);
    }
    if let Some(b) = v.as_bool() {
        return Ok(Value::Bool(b));
    }
    if let Some(x) = v.as_f64() {
        // Whole numbers as integers, so that counts deserialize into integer fields.
        if x.fract() == 0.0 && x.abs() <= MAX_SAFE_INTEGER {
            return Ok(if x >= 0.0 { Value::from(x as u64) } else { Value::from(x as i64) });
        }
        return serde_json::Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| bad(path, format!("must be a finite number, not {x}")));
    }
    if let Some(s) = v.as_string() {
        return Ok(Value::String(s));
    }
    if v.is_bigint() {
        return Err(bad(path, "must be a number, not a BigInt"));
    }
    if v.is_function() || v.is_symbol() {
        return Err(bad(path, "must be plain data, not a function or a symbol"));
    }
    if js_sys::Array::is_array(v) {
        let a: &js_sys::Array = v.unchecked_ref();
        if a.length() > MAX_ITEMS {
            return Err(bad(path, format!("has {} elements, more than {MAX_ITEMS}", a.length())));
        }
        return a.iter().enumerate().map(|(i, x)| json_of(&x, &format!("{path}[{i}]"), depth + 1)).collect();
    }
    if let Some(t) = v.dyn_ref::<js_sys::Float32Array>() {
        return t.to_vec().iter().map(|x| json_of(&JsValue::from_f64(*x as f64), path, depth + 1)).collect();
    }
    if v.is_object() {
        let o: &js_sys::Object = v.unchecked_ref();
        let proto = js_sys::Object::get_prototype_of(o);
        if !(proto.is_null() || proto == js_sys::Object::get_prototype_of(&js_sys::Object::new())) {
            return Err(bad(path, "must be a plain object (not a class instance, Map or Set)"));
        }
        let keys = js_sys::Object::keys(o);
        if keys.length() > MAX_ITEMS {
            return Err(bad(path, "has too many keys"));
        }
        let mut map = Map::new();
        for k in keys.iter() {
            let k = k.as_string().unwrap_or_default();
            if k.contains('_') {
                let sub = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                return Err(bad(&sub, format!("keys are camelCase: write `{}`", camel(&k))));
            }
            let x = js_sys::Reflect::get(o, &JsValue::from_str(&k)).unwrap_or(JsValue::UNDEFINED);
            if x.is_undefined() {
                continue; // an absent option, as JSON would have it
            }
            let sub = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
            map.insert(snake(&k), json_of(&x, &sub, depth + 1)?);
        }
        return Ok(Value::Object(map));
    }
    Err(bad(path, "is of a type that cannot be read"))
}

/// Deserializes options written in camelCase; `what` names them. Unknown keys are refused at every
/// depth, with the path of the field at fault.
pub fn from_json_value<T: DeserializeOwned>(v: Value, what: &str) -> Result<T, JsError> {
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        let path = path.split('.').map(camel).collect::<Vec<_>>().join(".");
        let msg = camel_message(&e.inner().to_string());
        if path == "." || path.is_empty() {
            bad(what, msg)
        } else {
            bad(what, format!("{path}: {msg}"))
        }
    })
}

/// Reads options (a plain object, or undefined/null for the defaults).
pub fn options<T: DeserializeOwned + Default>(v: &JsValue, what: &str) -> Result<T, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(T::default());
    }
    if !v.is_object() || js_sys::Array::is_array(v) {
        return Err(bad(what, "must be an object"));
    }
    from_json_value(json_of(v, "", 0)?, what)
}

/// A value as JSON with camelCase keys.
fn camel_json(v: Value) -> Value {
    match v {
        Value::Object(m) => Value::Object(m.into_iter().map(|(k, x)| (camel(&k), camel_json(x))).collect()),
        Value::Array(a) => Value::Array(a.into_iter().map(camel_json).collect()),
        x => x,
    }
}

/// A result for JS: its keys in camelCase; numbers that are not finite (a mean over no episodes)
/// become `null`.
pub fn to_js<T: Serialize>(x: &T) -> Result<JsValue, JsError> {
    let v = serde_json::to_value(x).map_err(|e| JsError::new(&e.to_string()))?;
    camel_json(v)
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&e.to_string()))
}

/// A task config or other core value from JS options (camelCase) into the core type.
pub fn from_js<T: DeserializeOwned>(v: &JsValue, what: &str) -> Result<T, JsError> {
    from_json_value(json_of(v, "", 0)?, what)
}

/// Largest integer a JS number holds exactly (2^53 - 1).
pub const MAX_SAFE_INTEGER: f64 = 9_007_199_254_740_991.0;

/// A non-negative integer argument up to `max`, refusing anything else (a string, NaN, 1.5).
pub fn integer(v: &JsValue, what: &str, max: f64) -> Result<u64, JsError> {
    let Some(x) = v.as_f64() else {
        return Err(bad(what, format!("must be a number, not {}", type_name(v))));
    };
    if !x.is_finite() || x.fract() != 0.0 || x < 0.0 || x > max {
        return Err(bad(what, format!("must be an integer from 0 to {max}, not {x}")));
    }
    Ok(x as u64)
}

/// An optional non-negative integer (undefined or null give `None`).
pub fn optional_integer(v: &JsValue, what: &str, max: f64) -> Result<Option<u64>, JsError> {
    if v.is_undefined() || v.is_null() {
        Ok(None)
    } else {
        integer(v, what, max).map(Some)
    }
}

/// A string argument.
pub fn string(v: &JsValue, what: &str) -> Result<String, JsError> {
    v.as_string().ok_or_else(|| bad(what, format!("must be a string, not {}", type_name(v))))
}

/// An observation: a Float32Array or an array of finite numbers, of length `n`.
pub fn observation(v: &JsValue, n: usize) -> Result<Vec<f32>, JsError> {
    let xs: Vec<f32> = if let Some(t) = v.dyn_ref::<js_sys::Float32Array>() {
        t.to_vec()
    } else if let Some(t) = v.dyn_ref::<js_sys::Float64Array>() {
        t.to_vec().into_iter().map(|x| x as f32).collect()
    } else if js_sys::Array::is_array(v) {
        let a: &js_sys::Array = v.unchecked_ref();
        if a.length() as usize > 4 * n + 16 {
            return Err(js(Error::Length { what: "observation", got: a.length() as usize, expected: n }));
        }
        a.iter()
            .map(|x| x.as_f64().map(|x| x as f32).ok_or_else(|| bad("observation", "must hold numbers")))
            .collect::<Result<_, _>>()?
    } else {
        return Err(bad("observation", format!("must be a Float32Array or an array, not {}", type_name(v))));
    };
    if xs.len() != n {
        return Err(js(Error::Length { what: "observation", got: xs.len(), expected: n }));
    }
    if xs.iter().any(|x| !x.is_finite()) {
        return Err(bad("observation", "must be finite"));
    }
    Ok(xs)
}

/// A short name of a JS value's type, for messages.
pub fn type_name(v: &JsValue) -> String {
    if v.is_undefined() {
        "undefined".into()
    } else if v.is_null() {
        "null".into()
    } else if js_sys::Array::is_array(v) {
        "an array".into()
    } else {
        v.js_typeof().as_string().unwrap_or_else(|| "a value".into())
    }
}
