//! The maths every layer shares: the vector type, the seeded generator, the FNV-1a digest and
//! range checks of user input.

mod fnv;
mod rng;

/// The 2D vector of the physics maths: glam's f64 vector, from the glam that rapier itself uses
/// (through `rapier2d::glamx`), so the tree holds one glam. Its `dot`, `perp_dot`, `length` and
/// `rotate` are plain IEEE arithmetic (and a correctly rounded square root), identical natively
/// and in wasm.
pub use rapier2d::glamx::DVec2;

pub use self::fnv::Fnv1a;
pub use self::rng::{uniform, SeededRng};

use crate::error::Error;

/// Checks that a value is finite and within [lo, hi], naming the field otherwise.
pub fn check_range(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), Error> {
    if !x.is_finite() {
        return Err(Error::invalid(field, format!("must be a finite number, not {x}")));
    }
    if x < lo || x > hi {
        return Err(Error::invalid(field, format!("must be within [{lo}, {hi}], not {x}")));
    }
    Ok(())
}

/// Reads back a float that JSON wrote as `null` (serde_json writes NaN, "no value", as `null`) as
/// NaN, so that reports holding NaN, e.g. the mean energy of no successes, survive a round trip.
/// Use as `#[serde(deserialize_with = "crate::math::nan_or_f64")]`.
pub fn nan_or_f64<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`nan_or_f64`] for `f32`.
pub fn nan_or_f32<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f32>::deserialize(d)?.unwrap_or(f32::NAN))
}
