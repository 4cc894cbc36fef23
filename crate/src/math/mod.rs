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
