//! The one pseudo-random generator of the crate: xoshiro256++, seeded explicitly by whoever owns
//! it (an env at every reset, a trainer, a network's init), never from OS entropy.

use rand_xoshiro::rand_core::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The crate's seeded generator.
pub type SeededRng = Xoshiro256PlusPlus;

/// A uniform draw in [0, 1) from the top 53 bits.
pub fn uniform(rng: &mut SeededRng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}
