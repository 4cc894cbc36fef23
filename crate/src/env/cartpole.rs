//! CartPole, the classic-control reference problem (Gymnasium's CartPole-v1 dynamics), used to
//! validate the PPO implementation against known results.

use rand_xoshiro::rand_core::SeedableRng;

use crate::env::recorder::EpisodeSummary;
use crate::error::Error;
use crate::math::{uniform, SeededRng};

const GRAVITY: f64 = 9.8;
const CART_MASS: f64 = 1.0;
const POLE_MASS: f64 = 0.1;
const HALF_LENGTH: f64 = 0.5;
const FORCE: f64 = 10.0;
const TAU: f64 = 0.02;
const X_LIMIT: f64 = 2.4;
const ANGLE_LIMIT: f64 = 12.0 * 2.0 * core::f64::consts::PI / 360.0;
/// CartPole-v1's time limit.
pub const MAX_STEPS: u32 = 500;

/// One CartPole: state `[x, x_dot, theta, theta_dot]`, actions 0 (push left) and 1 (push right),
/// reward 1 per step, terminated when the pole falls past 12 degrees or the cart leaves +-2.4,
/// truncated at 500 steps.
#[derive(Clone, Debug)]
pub struct CartPole {
    state: [f64; 4],
    obs: [f32; 4],
    steps: u32,
    over: bool,
    summary: EpisodeSummary,
}

impl Default for CartPole {
    fn default() -> Self {
        Self::new()
    }
}

impl CartPole {
    /// A CartPole (reset it before stepping).
    pub fn new() -> Self {
        CartPole { state: [0.0; 4], obs: [0.0; 4], steps: 0, over: true, summary: EpisodeSummary::default() }
    }

    /// Starts an episode: each state variable uniform in [-0.05, 0.05].
    pub fn reset(&mut self, seed: u64) -> &[f32] {
        let mut rng = SeededRng::seed_from_u64(seed);
        for s in &mut self.state {
            *s = uniform(&mut rng) * 0.1 - 0.05;
        }
        self.steps = 0;
        self.over = false;
        self.summary = EpisodeSummary::default();
        self.write_obs();
        &self.obs
    }

    fn write_obs(&mut self) {
        for (o, s) in self.obs.iter_mut().zip(self.state) {
            *o = s as f32;
        }
    }

    /// The observation.
    pub fn obs(&self) -> &[f32] {
        &self.obs
    }

    /// The episode so far.
    pub fn summary(&self) -> EpisodeSummary {
        self.summary
    }

    /// One step: `(reward, terminated, truncated)`.
    pub fn step(&mut self, action: usize) -> Result<(f64, bool, bool), Error> {
        if action > 1 {
            return Err(Error::ActionOutOfRange { action: action as i64, count: 2 });
        }
        if self.over {
            return Err(Error::EpisodeOver);
        }
        let [x, x_dot, theta, theta_dot] = self.state;
        let force = if action == 1 { FORCE } else { -FORCE };
        let (c, s) = (libm::cos(theta), libm::sin(theta));
        let total = CART_MASS + POLE_MASS;
        let pml = POLE_MASS * HALF_LENGTH;
        let temp = (force + pml * theta_dot * theta_dot * s) / total;
        let theta_acc = (GRAVITY * s - c * temp) / (HALF_LENGTH * (4.0 / 3.0 - POLE_MASS * c * c / total));
        let x_acc = temp - pml * theta_acc * c / total;
        self.state =
            [x + TAU * x_dot, x_dot + TAU * x_acc, theta + TAU * theta_dot, theta_dot + TAU * theta_acc];
        self.steps += 1;
        let terminated = self.state[0].abs() > X_LIMIT || self.state[2].abs() > ANGLE_LIMIT;
        let truncated = !terminated && self.steps >= MAX_STEPS;
        self.over = terminated || truncated;
        self.write_obs();
        self.summary.steps = self.steps;
        self.summary.episode_return += 1.0;
        self.summary.success = truncated;
        Ok((1.0, terminated, truncated))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushing_one_way_drops_the_pole_and_alternating_keeps_it_longer() {
        let mut cp = CartPole::new();
        cp.reset(0);
        let mut n = 0;
        while !cp.step(1).unwrap().1 {
            n += 1;
        }
        assert!((5..40).contains(&n), "{n}");
        assert!(cp.step(0).is_err());
        cp.reset(0);
        let mut m = 0;
        loop {
            let (_, term, trunc) = cp.step(m % 2).unwrap();
            m += 1;
            if term || trunc {
                break;
            }
        }
        assert!(m > n, "{m} {n}");
        assert!(matches!(cp.step(2), Err(Error::ActionOutOfRange { .. })));
    }
}
