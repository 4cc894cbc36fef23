//! Internally tagged enums (`{"kind": "joules", "joules": 90}`) read without serde's buffering.
//!
//! serde reads `#[serde(tag = "kind")]` by buffering the whole object first (its private
//! `Content`) and then reading the variant from the buffer, so that every type inside is compiled
//! a second time for the buffer's reader (63,845 bytes of the optimised wasm module for six
//! enums, one of which holds the whole scene distribution), and a variant's unknown keys pass
//! unless the enum also says `deny_unknown_fields`. Each enum that uses this module is read
//! instead as a flat struct of its `kind` and every variant's fields, all optional (with
//! `deny_unknown_fields`, so a key no variant has is refused by serde itself, with the keys it
//! expected), then converted with `try_from`: [`kind`] refuses a key the kind does not have,
//! naming it and the kind's keys, and [`Kind::need`] names a missing one. The JSON is the same as
//! serde's tagged form, which still writes it.

/// A kind whose given fields were checked: see [`kind`].
pub(crate) struct Kind<'a>(&'a str);

/// Kind `name`, after refusing a given field it does not have: `given` pairs each optional
/// field's name with whether it was given; `allowed` lists the kind's own fields.
pub(crate) fn kind<'a>(name: &'a str, given: &[(&str, bool)], allowed: &[&str]) -> Result<Kind<'a>, String> {
    match given.iter().find(|(field, there)| *there && !allowed.contains(field)) {
        None => Ok(Kind(name)),
        Some((field, _)) => Err(match allowed {
            [] => format!("unknown field `{field}`: kind `{name}` has no field besides `kind`"),
            [one] => format!("unknown field `{field}` for kind `{name}`, expected `{one}`"),
            many => {
                let list: Vec<String> = many.iter().map(|m| format!("`{m}`")).collect();
                format!("unknown field `{field}` for kind `{name}`, expected one of {}", list.join(", "))
            }
        }),
    }
}

impl Kind<'_> {
    /// A field this kind must have.
    pub(crate) fn need<T>(&self, field: &str, value: Option<T>) -> Result<T, String> {
        value.ok_or_else(|| format!("missing field `{field}` (kind `{}` needs it)", self.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_field_and_the_kinds_fields() {
        assert!(kind("fixed", &[("a", false)], &[]).is_ok());
        assert_eq!(
            kind("fixed", &[("a", true)], &[]).err().unwrap(),
            "unknown field `a`: kind `fixed` has no field besides `kind`"
        );
        assert_eq!(
            kind("joules", &[("joules", true), ("factor", true)], &["joules"]).err().unwrap(),
            "unknown field `factor` for kind `joules`, expected `joules`"
        );
        assert_eq!(
            kind("drawn", &[("joules", true)], &["none_share", "factor"]).err().unwrap(),
            "unknown field `joules` for kind `drawn`, expected one of `none_share`, `factor`"
        );
        let joules = kind("joules", &[("joules", true)], &["joules"]).unwrap();
        assert_eq!(joules.need("joules", Some(3)), Ok(3));
        assert_eq!(
            joules.need::<u8>("joules", None).unwrap_err(),
            "missing field `joules` (kind `joules` needs it)"
        );
    }
}
