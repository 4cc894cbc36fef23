//! The maths every layer shares: the vector type, the seeded generator, and range checks of
//! user input.

mod fnv;
mod rng;
mod vec;

pub use self::fnv::Fnv1a;
pub use self::rng::{uniform, SeededRng};
pub use self::vec::V2;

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
