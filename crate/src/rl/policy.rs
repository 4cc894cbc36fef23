//! A trained policy: actor and critic networks with the observation normalisation they expect,
//! greedy and sampled inference without allocation, and the softmax they share with the loss.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::math::{uniform, SeededRng};
use crate::rl::nn::Mlp;

/// A trained policy: actor and critic networks and the observation normalisation they expect.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Policy {
    /// Observation to action logits.
    pub actor: Mlp,
    /// Observation to value.
    pub critic: Mlp,
    /// Mean subtracted from each observation component.
    pub obs_mean: Vec<f32>,
    /// Each component is divided by this (sqrt(var + 1e-8)).
    pub obs_std: Vec<f32>,
}

/// Observations are clipped to this many standard deviations after normalising.
const OBS_CLIP: f32 = 10.0;

impl Policy {
    /// A fresh policy with orthogonal init.
    pub fn new(obs: usize, actions: usize, hidden: &[usize], rng: &mut SeededRng) -> Policy {
        let mut a = vec![obs];
        a.extend_from_slice(hidden);
        let mut c = a.clone();
        a.push(actions);
        c.push(1);
        Policy {
            actor: Mlp::orthogonal(&a, 0.01, rng),
            critic: Mlp::orthogonal(&c, 1.0, rng),
            obs_mean: vec![0.0; obs],
            obs_std: vec![1.0; obs],
        }
    }

    /// Observation length.
    pub fn observation_size(&self) -> usize {
        self.actor.inputs()
    }

    /// Number of actions.
    pub fn action_count(&self) -> usize {
        self.actor.outputs()
    }

    /// Normalises an observation into `out`.
    pub fn normalise(&self, obs: &[f32], out: &mut [f32]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = ((obs[k] - self.obs_mean[k]) / self.obs_std[k]).clamp(-OBS_CLIP, OBS_CLIP);
        }
    }

    /// This policy over a wider observation: `to` names the new inputs, which must include every
    /// one of `from` (this policy's); the inputs it lacks get zero weights in the first layer of
    /// both networks and a normalisation of mean 0 and std 1, so that the widened policy acts and
    /// values as this one does until training moves them (fine-tuning onto a richer observation).
    pub fn widened(&self, from: &[String], to: &[String]) -> Result<Policy, Error> {
        if from.len() != self.observation_size() {
            return Err(Error::invalid(
                "from",
                format!("names {} inputs, the policy takes {}", from.len(), self.observation_size()),
            ));
        }
        if let Some(missing) = from.iter().find(|f| !to.contains(f)) {
            return Err(Error::invalid(
                "from",
                format!("the new observation lacks the policy's input {missing}"),
            ));
        }
        let source: Vec<Option<usize>> = to.iter().map(|t| from.iter().position(|f| f == t)).collect();
        let widen = |net: &Mlp| {
            let no = net.sizes[1];
            let mut params = Vec::with_capacity(net.params.len() + (to.len() - from.len()) * no);
            for s in &source {
                match s {
                    Some(j) => params.extend_from_slice(&net.params[j * no..(j + 1) * no]),
                    None => params.extend(core::iter::repeat_n(0.0, no)),
                }
            }
            params.extend_from_slice(&net.params[from.len() * no..]);
            let mut sizes = net.sizes.clone();
            sizes[0] = to.len();
            Mlp { sizes, params }
        };
        let pick = |v: &[f32], missing: f32| source.iter().map(|s| s.map_or(missing, |j| v[j])).collect();
        let p = Policy {
            actor: widen(&self.actor),
            critic: widen(&self.critic),
            obs_mean: pick(&self.obs_mean, 0.0),
            obs_std: pick(&self.obs_std, 1.0),
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks shapes and values.
    pub fn validate(&self) -> Result<(), Error> {
        self.actor.validate("actor")?;
        self.critic.validate("critic")?;
        let n = self.actor.inputs();
        if self.critic.inputs() != n || self.critic.outputs() != 1 {
            return Err(Error::invalid("critic.sizes", "must take the actor's input and give one value"));
        }
        if self.obs_mean.len() != n || self.obs_std.len() != n {
            return Err(Error::Length {
                what: "observation normalisation",
                got: self.obs_mean.len(),
                expected: n,
            });
        }
        if self.obs_mean.iter().any(|x| !x.is_finite())
            || self.obs_std.iter().any(|x| !(x.is_finite() && *x > 0.0))
        {
            return Err(Error::invalid("obs_std", "normalisation must be finite with std > 0"));
        }
        Ok(())
    }

    /// Action probabilities and value of one observation.
    pub fn evaluate(&self, obs: &[f32], scratch: &mut PolicyScratch) -> (f32, usize) {
        scratch.ensure(self);
        self.normalise(obs, &mut scratch.x);
        self.actor.forward_one(&scratch.x, &mut scratch.logits, &mut scratch.bufs);
        softmax(&scratch.logits, &mut scratch.probs);
        let mut v = [0.0f32];
        self.critic.forward_one(&scratch.x, &mut v, &mut scratch.bufs);
        let greedy = argmax(&scratch.logits);
        (v[0], greedy)
    }

    /// The most probable action.
    pub fn act_greedy(&self, obs: &[f32], scratch: &mut PolicyScratch) -> usize {
        scratch.ensure(self);
        self.normalise(obs, &mut scratch.x);
        self.actor.forward_one(&scratch.x, &mut scratch.logits, &mut scratch.bufs);
        argmax(&scratch.logits)
    }

    /// An action drawn from the policy's distribution with one uniform draw of `rng`, as the
    /// rollouts of training draw theirs ([`sample_index`]); the probabilities are left in
    /// `scratch.probs`.
    pub fn act_sampled(&self, obs: &[f32], scratch: &mut PolicyScratch, rng: &mut SeededRng) -> usize {
        scratch.ensure(self);
        self.normalise(obs, &mut scratch.x);
        self.actor.forward_one(&scratch.x, &mut scratch.logits, &mut scratch.bufs);
        softmax(&scratch.logits, &mut scratch.probs);
        sample_index(&scratch.probs, uniform(rng) as f32)
    }
}

/// The action a uniform draw `u` in [0, 1) picks from `probs`: the first whose cumulative
/// probability exceeds `u` (the last one where rounding leaves their sum at or below `u`).
pub fn sample_index(probs: &[f32], u: f32) -> usize {
    let mut acc = 0.0;
    for (k, p) in probs.iter().enumerate() {
        acc += p;
        if u < acc {
            return k;
        }
    }
    probs.len().saturating_sub(1)
}

/// Buffers for single-observation inference (no allocation after the first call).
#[derive(Clone, Debug, Default)]
pub struct PolicyScratch {
    /// Normalised observation.
    pub x: Vec<f32>,
    /// Logits of the last call.
    pub logits: Vec<f32>,
    /// Probabilities of the last [`Policy::evaluate`].
    pub probs: Vec<f32>,
    bufs: [Vec<f32>; 2],
}

impl PolicyScratch {
    pub(crate) fn ensure(&mut self, p: &Policy) {
        self.x.resize(p.observation_size(), 0.0);
        self.logits.resize(p.action_count(), 0.0);
        self.probs.resize(p.action_count(), 0.0);
    }
}

fn argmax(xs: &[f32]) -> usize {
    let mut best = 0;
    for (i, x) in xs.iter().enumerate() {
        if *x > xs[best] {
            best = i;
        }
    }
    best
}

/// Softmax of `logits` into `out` (max-shifted).
pub fn softmax(logits: &[f32], out: &mut [f32]) {
    let m = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let mut s = 0.0;
    for (o, l) in out.iter_mut().zip(logits) {
        *o = libm::expf(l - m);
        s += *o;
    }
    out.iter_mut().for_each(|o| *o /= s);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_draw_picks_the_action_whose_share_of_the_unit_interval_holds_it() {
        let p = [0.25f32, 0.0, 0.5, 0.25];
        assert_eq!(sample_index(&p, 0.0), 0);
        assert_eq!(sample_index(&p, 0.2499), 0);
        // An action of probability 0 owns no part of the interval.
        assert_eq!(sample_index(&p, 0.25), 2);
        assert_eq!(sample_index(&p, 0.7499), 2);
        assert_eq!(sample_index(&p, 0.75), 3);
        // Rounding that leaves the sum at or below the draw falls to the last action.
        assert_eq!(sample_index(&[0.3, 0.3, 0.3999], 0.99995), 2);
    }

    #[test]
    fn a_widened_policy_acts_and_values_as_before_whatever_its_new_inputs() {
        use crate::math::SeededRng;
        use rand_xoshiro::rand_core::SeedableRng;
        let mut rng = SeededRng::seed_from_u64(5);
        let mut p = Policy::new(3, 4, &[8, 8], &mut rng);
        p.obs_mean = vec![0.5, -1.0, 2.0];
        p.obs_std = vec![2.0, 0.5, 1.5];
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let (from, to) = (names(&["a", "b", "c"]), names(&["a", "x", "b", "c", "y"]));
        let w = p.widened(&from, &to).unwrap();
        assert_eq!((w.observation_size(), w.action_count()), (5, 4));
        assert_eq!(w.obs_mean, [0.5, 0.0, -1.0, 2.0, 0.0]);
        assert_eq!(w.obs_std, [2.0, 1.0, 0.5, 1.5, 1.0]);
        let (mut s1, mut s2) = (PolicyScratch::default(), PolicyScratch::default());
        for k in 0..20 {
            let o = [0.3 * k as f32 - 2.0, 1.0 - 0.1 * k as f32, 0.7];
            let wide = [o[0], 40.0 - k as f32, o[1], o[2], -3.0 * k as f32];
            let (v1, a1) = p.evaluate(&o, &mut s1);
            let (v2, a2) = w.evaluate(&wide, &mut s2);
            assert_eq!((v1.to_bits(), a1), (v2.to_bits(), a2));
            assert_eq!(s1.probs, s2.probs);
        }
        // The new observation must hold every input the policy has, and the names its count.
        let e = p.widened(&from, &names(&["a", "c", "x"])).unwrap_err().to_string();
        assert!(e.contains("lacks the policy's input b"), "{e}");
        let e = p.widened(&names(&["a", "b"]), &to).unwrap_err().to_string();
        assert!(e.contains("names 2 inputs, the policy takes 3"), "{e}");
    }
}
