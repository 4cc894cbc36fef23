//! The digest of a reproducible random rollout: the golden digests that pin the simulation bit
//! for bit, natively and in wasm.

use rand_xoshiro::rand_core::{Rng, SeedableRng};

use crate::env::pushing::Env;
use crate::error::Error;
use crate::math::{Fnv1a, SeededRng};
use crate::sim::Action;
use crate::task::CostVariant;

/// The digest of a reproducible rollout: `steps` actions drawn from a xoshiro seeded with
/// `seed`, episodes reset with successive seeds. Used by the golden-digest tests natively and in
/// wasm.
pub fn rollout_digest(task: &str, variant: CostVariant, seed: u64, steps: usize) -> Result<u64, Error> {
    let mut env = Env::named(task, variant)?;
    let mut rng = SeededRng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
    let mut digest = Fnv1a::default();
    let mut episode = 0u64;
    env.reset(seed)?;
    digest.add_f32s(env.obs());
    for _ in 0..steps {
        let a = (rng.next_u64() % Action::COUNT as u64) as i64;
        let s = env.step(a)?;
        let done = s.terminated || s.truncated;
        digest.add_f32s(s.obs);
        digest.add_f32s(&[s.reward as f32, s.cost as f32]);
        if done {
            episode += 1;
            env.reset(seed.wrapping_add(episode))?;
            digest.add_f32s(env.obs());
        }
    }
    Ok(digest.0)
}
