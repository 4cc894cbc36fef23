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

/// Most values (numbers, strings, array elements, object fields) one options object may hold in
/// all: a budget counted while walking it, so that an array shared many times over (cheap in JS)
/// cannot make the walk long or the copy large.
pub const MAX_NODES: usize = 1_000_000;
/// Longest string inside options (UTF-16 units, checked before the string is copied).
pub const MAX_OPTION_STRING: u32 = 1 << 16;
/// Longest name argument (a task, a cost variant).
pub const MAX_NAME: u32 = 256;

// Reflection that cannot throw past Rust frames: a Proxy's trap or a getter that throws becomes
// an `Err` here instead of unwinding through the call (which would leave the object it was
// called on borrowed for good).
#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(catch, js_namespace = Array, js_name = isArray)]
    fn is_array_checked(v: &JsValue) -> Result<bool, JsValue>;
    #[wasm_bindgen(catch, js_namespace = Object, js_name = keys)]
    fn keys_checked(v: &JsValue) -> Result<js_sys::Array, JsValue>;
    #[wasm_bindgen(catch, js_namespace = Object, js_name = getPrototypeOf)]
    fn prototype_checked(v: &JsValue) -> Result<JsValue, JsValue>;
    /// True only for a real typed array or DataView (never throws, unlike `instanceof` plus
    /// `length` on an object that merely inherits from a typed array).
    #[wasm_bindgen(js_namespace = ArrayBuffer, js_name = isView)]
    fn is_view(v: &JsValue) -> bool;
}

/// `v` as a Float32Array, if it really is one.
fn float32_array(v: &JsValue) -> Option<&js_sys::Float32Array> {
    if is_view(v) {
        v.dyn_ref::<js_sys::Float32Array>()
    } else {
        None
    }
}

/// The message of a JS exception, for an error of ours.
fn thrown(e: &JsValue) -> String {
    js_sys::Reflect::get(e, &JsValue::from_str("message"))
        .ok()
        .and_then(|m| m.as_string())
        .or_else(|| e.as_string())
        .unwrap_or_else(|| "an exception".into())
}

/// Is `v` an array (false for anything whose inspection throws)?
pub fn is_array(v: &JsValue) -> bool {
    is_array_checked(v).unwrap_or(false)
}

/// A property of a JS object, turning a throwing getter or Proxy trap into an error.
fn get(o: &JsValue, key: &JsValue, path: &str) -> Result<JsValue, JsError> {
    js_sys::Reflect::get(o, key).map_err(|e| bad(path, format!("reading it threw: {}", thrown(&e))))
}

/// The length of an array (read through `get`, for Proxies).
fn length(a: &JsValue, path: &str) -> Result<u32, JsError> {
    let n = get(a, &JsValue::from_str("length"), path)?.as_f64().unwrap_or(-1.0);
    if !(0.0..=u32::MAX as f64).contains(&n) || n.fract() != 0.0 {
        return Err(bad(path, "has no valid length"));
    }
    Ok(n as u32)
}

/// The length of a JS array (a checked read).
pub fn length_of(a: &JsValue, what: &str) -> Result<u32, JsError> {
    length(a, what)
}

/// Element `i` of a JS array (a checked read).
pub fn get_index(a: &JsValue, i: u32, what: &str) -> Result<JsValue, JsError> {
    get(a, &JsValue::from(i), what)
}

/// Walks a JS value into JSON within the node budget.
struct Walk {
    nodes: usize,
}

impl Walk {
    fn count(&mut self, n: usize, path: &str) -> Result<(), JsError> {
        self.nodes += n;
        if self.nodes > MAX_NODES {
            return Err(bad(
                if path.is_empty() { "options" } else { path },
                format!("hold more than {MAX_NODES} values"),
            ));
        }
        Ok(())
    }

    fn value(&mut self, v: &JsValue, path: &str, depth: usize) -> Result<Value, JsError> {
        if depth > MAX_DEPTH {
            return Err(bad(path, format!("nested more than {MAX_DEPTH} deep")));
        }
        self.count(1, path)?;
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
        if let Some(s) = v.dyn_ref::<js_sys::JsString>() {
            if s.length() > MAX_OPTION_STRING {
                return Err(bad(
                    path,
                    format!("a string of {} characters, more than {MAX_OPTION_STRING}", s.length()),
                ));
            }
            return Ok(Value::String(String::from(s)));
        }
        if v.is_bigint() {
            return Err(bad(path, "must be a number, not a BigInt"));
        }
        if v.is_function() || v.is_symbol() {
            return Err(bad(path, "must be plain data, not a function or a symbol"));
        }
        if is_array_checked(v).map_err(|e| bad(path, format!("inspecting it threw: {}", thrown(&e))))? {
            return self.array(v, path, depth);
        }
        if let Some(t) = float32_array(v) {
            return self.float32(t, path);
        }
        if v.is_object() {
            return self.object(v, path, depth);
        }
        Err(bad(path, "is of a type that cannot be read"))
    }

    /// A JS array, element by element.
    fn array(&mut self, v: &JsValue, path: &str, depth: usize) -> Result<Value, JsError> {
        let n = length(v, path)?;
        if n > MAX_ITEMS {
            return Err(bad(path, format!("has {n} elements, more than {MAX_ITEMS}")));
        }
        self.count(n as usize, path)?;
        let mut out = Vec::with_capacity(n as usize);
        for i in 0..n {
            let sub = format!("{path}[{i}]");
            let x = get(v, &JsValue::from(i), &sub)?;
            out.push(self.value(&x, &sub, depth + 1)?);
        }
        Ok(Value::Array(out))
    }

    /// A Float32Array, as numbers.
    fn float32(&mut self, t: &js_sys::Float32Array, path: &str) -> Result<Value, JsError> {
        if t.length() > MAX_ITEMS {
            return Err(bad(path, format!("has {} elements, more than {MAX_ITEMS}", t.length())));
        }
        self.count(t.length() as usize, path)?;
        t.to_vec()
            .into_iter()
            .map(|x| {
                serde_json::Number::from_f64(x as f64)
                    .map(Value::Number)
                    .ok_or_else(|| bad(path, "must hold finite numbers"))
            })
            .collect()
    }

    /// A plain JS object: camelCase keys in, snake_case keys out.
    fn object(&mut self, v: &JsValue, path: &str, depth: usize) -> Result<Value, JsError> {
        let proto =
            prototype_checked(v).map_err(|e| bad(path, format!("inspecting it threw: {}", thrown(&e))))?;
        if !(proto.is_null()
            || proto == JsValue::from(js_sys::Object::get_prototype_of(&js_sys::Object::new())))
        {
            return Err(bad(path, "must be a plain object (not a class instance, Map or Set)"));
        }
        let keys =
            keys_checked(v).map_err(|e| bad(path, format!("listing its keys threw: {}", thrown(&e))))?;
        if keys.length() > MAX_ITEMS {
            return Err(bad(path, "has too many keys"));
        }
        self.count(keys.length() as usize, path)?;
        let mut map = Map::new();
        for k in keys.iter() {
            let Some(k) = k.dyn_ref::<js_sys::JsString>() else { continue };
            if k.length() > MAX_OPTION_STRING {
                return Err(bad(path, "has a key too long"));
            }
            let k = String::from(k);
            let sub = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
            if k.contains('_') {
                return Err(bad(&sub, format!("keys are camelCase: write `{}`", camel(&k))));
            }
            let x = get(v, &JsValue::from_str(&k), &sub)?;
            if x.is_undefined() {
                continue; // an absent option, as JSON would have it
            }
            map.insert(snake(&k), self.value(&x, &sub, depth + 1)?);
        }
        Ok(Value::Object(map))
    }
}

/// Reads a JS value as JSON, with its keys in snake_case; `path` names it in errors. Refuses
/// (with the path to the fault) NaN and infinities, BigInts, functions, symbols, class instances,
/// nesting deeper than 16, more than 100,000 elements or keys in one array or object, more than
/// [`MAX_NODES`] values in all, strings longer than [`MAX_OPTION_STRING`], and values whose
/// getters or Proxy traps throw.
pub fn json_of(v: &JsValue, path: &str, depth: usize) -> Result<Value, JsError> {
    Walk { nodes: 0 }.value(v, path, depth)
}

/// Deserializes options written in camelCase; `what` names them. Unknown keys are refused at every
/// depth, with the path of the field at fault. (The value goes through JSON text, so that every
/// type is deserialized by the one JSON reader that policy files and checkpoints use too: a
/// second deserializer per type, over `Value` or with a path-tracking wrapper, cost the module
/// over 100 kB. The path is found again from the error's column, in the spans `write` records.)
pub fn from_json_value<T: DeserializeOwned>(v: Value, what: &str) -> Result<T, JsError> {
    let mut text = String::new();
    let mut spans = vec![];
    write(&v, &mut String::new(), &mut text, &mut spans);
    serde_json::from_str(&text).map_err(|e| {
        let msg = e.to_string();
        let msg = match msg.rfind(" at line ") {
            Some(i) => &msg[..i],
            None => &msg,
        };
        let msg = camel_message(msg);
        // The innermost value around the place the reader stopped: the column is that of the
        // last character read, and a span ends before the character after its value, so that an
        // error raised at an object's closing brace (a missing field, a kind's unknown one) names
        // the object, not its last member.
        let at = e.column().saturating_sub(1);
        let path = spans
            .iter()
            .filter(|(a, b, _)| *a <= at && at < *b)
            .min_by_key(|(a, b, _)| b - a)
            .map(|(_, _, p)| p.as_str())
            .unwrap_or("");
        if path.is_empty() {
            bad(what, msg)
        } else {
            bad(what, format!("{path}: {msg}"))
        }
    })
}

/// Writes `v` as compact JSON text into `out`, recording each value's byte span and its path
/// (with the camelCase keys JS wrote).
fn write(v: &Value, path: &mut String, out: &mut String, spans: &mut Vec<(usize, usize, String)>) {
    let start = out.len();
    match v {
        Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                let n = path.len();
                path.push_str(&format!("[{i}]"));
                write(x, path, out, spans);
                path.truncate(n);
            }
            out.push(']');
        }
        Value::Object(m) => {
            out.push('{');
            for (i, (k, x)) in m.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String(k.clone()).to_string());
                out.push(':');
                let n = path.len();
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(&camel(k));
                write(x, path, out, spans);
                path.truncate(n);
            }
            out.push('}');
        }
        x => out.push_str(&x.to_string()),
    }
    spans.push((start, out.len(), path.clone()));
}

/// Reads options (a plain object, or undefined/null for the defaults).
pub fn options<T: DeserializeOwned + Default>(v: &JsValue, what: &str) -> Result<T, JsError> {
    if v.is_undefined() || v.is_null() {
        return Ok(T::default());
    }
    if !v.is_object() || is_array(v) {
        return Err(bad(what, "must be an object"));
    }
    from_json_value(json_of(v, "", 0)?, what)
}

/// JSON text with every object key turned into camelCase (keys are the strings followed by `:`).
fn camel_keys(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    let bytes = json.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != b'"' {
            let next = json[i..].find('"').map_or(json.len(), |j| i + j);
            out.push_str(&json[i..next]);
            i = next;
            continue;
        }
        // A string: find its end, skipping escapes.
        let mut j = i + 1;
        while j < bytes.len() && bytes[j] != b'"' {
            j += if bytes[j] == b'\\' { 2 } else { 1 };
        }
        let j = j.min(bytes.len() - 1);
        let s = &json[i..=j];
        if bytes.get(j + 1) == Some(&b':') && s.contains('_') {
            out.push_str(&camel(s));
        } else {
            out.push_str(s);
        }
        i = j + 1;
    }
    out
}

/// A result for JS: its keys in camelCase; numbers that are not finite (a mean over no episodes)
/// become `null`. It crosses as JSON text, parsed by the engine's `JSON.parse` (the core's types
/// are serialized to text for policy files anyway, so this adds no serializer to the module).
pub fn to_js<T: Serialize>(x: &T) -> Result<JsValue, JsError> {
    let text = serde_json::to_string(x).map_err(|e| JsError::new(&e.to_string()))?;
    js_sys::JSON::parse(&camel_keys(&text)).map_err(|_| JsError::new("cannot parse a result"))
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

/// A name argument (a task, a cost variant): a string of at most [`MAX_NAME`] characters.
pub fn string(v: &JsValue, what: &str) -> Result<String, JsError> {
    let Some(s) = v.dyn_ref::<js_sys::JsString>() else {
        return Err(bad(what, format!("must be a string, not {}", type_name(v))));
    };
    if s.length() > MAX_NAME {
        return Err(bad(what, format!("a name of {} characters, more than {MAX_NAME}", s.length())));
    }
    Ok(String::from(s))
}

/// A text argument (a policy file, a saved training) of at most `max` bytes, its length checked
/// before it is copied into the module.
pub fn text(v: &JsValue, what: &str, max: usize) -> Result<String, JsError> {
    let Some(s) = v.dyn_ref::<js_sys::JsString>() else {
        return Err(bad(what, format!("must be a string, not {}", type_name(v))));
    };
    // UTF-8 takes at least one byte per UTF-16 unit.
    if s.length() as usize > max {
        return Err(bad(what, format!("{} characters, above the limit of {max} bytes", s.length())));
    }
    let t = String::from(s);
    if t.len() > max {
        return Err(bad(what, format!("{} bytes, above the limit of {max}", t.len())));
    }
    Ok(t)
}

/// A finite number argument (canvas coordinates).
pub fn finite(v: &JsValue, what: &str) -> Result<f64, JsError> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(bad(what, format!("must be a finite number, not {x}"))),
        None => Err(bad(what, format!("must be a number, not {}", type_name(v)))),
    }
}

/// An observation: a Float32Array, a Float64Array or an array of finite numbers, of length `n`
/// (the length is checked before anything is copied).
pub fn observation(v: &JsValue, n: usize) -> Result<Vec<f32>, JsError> {
    let wrong = |got: usize| js(Error::Length { what: "observation", got, expected: n });
    let f64_array = if is_view(v) { v.dyn_ref::<js_sys::Float64Array>() } else { None };
    let xs: Vec<f32> = if let Some(t) = float32_array(v) {
        if t.length() as usize != n {
            return Err(wrong(t.length() as usize));
        }
        t.to_vec()
    } else if let Some(t) = f64_array {
        if t.length() as usize != n {
            return Err(wrong(t.length() as usize));
        }
        t.to_vec().into_iter().map(|x| x as f32).collect()
    } else if is_array(v) {
        let len = length(v, "observation")? as usize;
        if len != n {
            return Err(wrong(len));
        }
        (0..len as u32)
            .map(|i| {
                get(v, &JsValue::from(i), "observation")?
                    .as_f64()
                    .map(|x| x as f32)
                    .ok_or_else(|| bad("observation", "must hold numbers"))
            })
            .collect::<Result<_, _>>()?
    } else {
        return Err(bad("observation", format!("must be a Float32Array or an array, not {}", type_name(v))));
    };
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
    } else if is_array(v) {
        "an array".into()
    } else {
        v.js_typeof().as_string().unwrap_or_else(|| "a value".into())
    }
}
