//! Internally tagged enums (`{"kind": "joules", "joules": 90}`) read without serde's buffering.
//!
//! serde reads `#[serde(tag = "kind")]` by buffering the whole object first (its private
//! `Content`) and then reading the variant from the buffer, so that every type inside is compiled
//! a second time for the buffer's reader (about 80 kB of the wasm module for six enums, one of
//! which holds the whole scene distribution), and a variant's unknown keys pass unless the enum
//! also says `deny_unknown_fields`. Each enum that uses this module is read instead as a flat
//! struct of its `kind` and every variant's fields, all optional (with `deny_unknown_fields`, so
//! a key no variant has is refused by serde itself, with the keys it expected), then converted
//! with `try_from`: a key the kind does not have is refused, naming it and the kind's keys, and a
//! missing one is named. The JSON is the same as serde's tagged form, which still writes it.

/// Refuses a given field that kind `kind` does not have: `given` pairs each optional field's
/// name with whether it was given; `allowed` lists the kind's own fields.
pub(crate) fn only(kind: &str, given: &[(&str, bool)], allowed: &[&str]) -> Result<(), String> {
    match given.iter().find(|(name, there)| *there && !allowed.contains(name)) {
        None => Ok(()),
        Some((name, _)) => Err(match allowed {
            [] => format!("unknown field `{name}`: kind `{kind}` has no field besides `kind`"),
            [one] => format!("unknown field `{name}` for kind `{kind}`, expected `{one}`"),
            many => {
                let list: Vec<String> = many.iter().map(|m| format!("`{m}`")).collect();
                format!("unknown field `{name}` for kind `{kind}`, expected one of {}", list.join(", "))
            }
        }),
    }
}

/// A field kind `kind` must have.
pub(crate) fn need<T>(kind: &str, name: &str, value: Option<T>) -> Result<T, String> {
    value.ok_or_else(|| format!("missing field `{name}` (kind `{kind}` needs it)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_field_and_the_kinds_fields() {
        assert_eq!(only("fixed", &[("a", false)], &[]), Ok(()));
        assert_eq!(
            only("fixed", &[("a", true)], &[]).unwrap_err(),
            "unknown field `a`: kind `fixed` has no field besides `kind`"
        );
        assert_eq!(
            only("joules", &[("joules", true), ("factor", true)], &["joules"]).unwrap_err(),
            "unknown field `factor` for kind `joules`, expected `joules`"
        );
        assert_eq!(
            only("drawn", &[("joules", true)], &["none_share", "factor"]).unwrap_err(),
            "unknown field `joules` for kind `drawn`, expected one of `none_share`, `factor`"
        );
        assert_eq!(need("joules", "joules", Some(3)), Ok(3));
        assert_eq!(
            need::<u8>("joules", "joules", None).unwrap_err(),
            "missing field `joules` (kind `joules` needs it)"
        );
    }
}
