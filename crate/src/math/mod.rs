//! The maths every layer shares: the vector type, the seeded generator, the FNV-1a digest,
//! range checks of user input, and the reading of internally tagged enums (`tagged`).

mod fnv;
mod rng;
pub(crate) mod tagged;

/// The 2D vector of the physics maths: glam's f64 vector, from the glam that rapier itself uses
/// (through `rapier2d::glamx`), so the tree holds one glam. Its `dot`, `perp_dot`, `length` and
/// `rotate` are plain IEEE arithmetic (and a correctly rounded square root), identical natively
/// and in wasm.
pub use rapier2d::glamx::DVec2;

pub use self::fnv::Fnv1a;
pub use self::rng::{uniform, SeededRng};

use serde::{Deserialize, Serialize};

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

/// NaN, the serde default of a float that has no value yet.
pub fn nan() -> f64 {
    f64::NAN
}

/// [`nan_or_f64`] for `f32`.
pub fn nan_or_f32<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f32>::deserialize(d)?.unwrap_or(f32::NAN))
}

/// A closed range of a quantity (of a drawn one, say).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// The least value.
    pub min: f64,
    /// The greatest value.
    pub max: f64,
}

impl Range {
    /// The range [min, max].
    pub const fn new(min: f64, max: f64) -> Range {
        Range { min, max }
    }

    /// Whether x lies inside (with a relative tolerance of 1e-9 for values written to text).
    pub fn contains(&self, x: f64) -> bool {
        let tol = 1e-9 * self.min.abs().max(self.max.abs()).max(1.0);
        x >= self.min - tol && x <= self.max + tol
    }

    /// A value drawn uniformly from the range.
    pub fn draw(&self, rng: &mut SeededRng) -> f64 {
        self.min + (self.max - self.min) * uniform(rng)
    }

    /// Checks that both ends are finite and within [lo, hi] and that min <= max, naming `field`.
    pub fn validate(&self, field: &str, lo: f64, hi: f64) -> Result<(), Error> {
        check_range(&format!("{field}.min"), self.min, lo, hi)?;
        check_range(&format!("{field}.max"), self.max, lo, hi)?;
        if self.min > self.max {
            return Err(Error::invalid(
                field,
                format!("has min {} above max {}: a range needs min <= max", self.min, self.max),
            ));
        }
        Ok(())
    }
}
