//! Energy budgets: PPO-Lagrangian with the PID multiplier of Stooke, Achiam and Abbeel, "Responsive
//! Safety in Reinforcement Learning by PID Lagrangian Methods" (2020), as OmniSafe's `CPPOPID`
//! implements it.
//!
//! The problem is `max E[return]` subject to `E[episode energy] <= B` joules. The trainer keeps a
//! second critic for the cost and a second GAE over it; the policy's advantage becomes
//! `(A_r - lambda A_c) / (1 + lambda)`. The multiplier lambda starts at zero and is set once per
//! rollout by a PID controller on the constraint's violation `J_c - 1`, where the cost of a step is
//! its energy over the budget (so `J_c`, the mean cost of the episodes that ended in the rollout,
//! failures included, is the mean episode energy in budgets): the integral term only grows while
//! the constraint is violated and never goes below zero, the proportional term acts on an
//! exponential moving average of the violation, and the derivative term only on rises of the
//! (smoothed) cost, so lambda grows fast when the energy climbs and relaxes slowly.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::math::check_range;
use crate::task::EnergyKind;

/// An energy budget and the PID controller of its multiplier (defaults: measured on the friction
/// task, docs/training.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BudgetConfig {
    /// The budget B: the most energy an episode may spend on average (J) (default: 100).
    pub joules: f64,
    /// Which energy the budget counts (default: pushing, the paper's E(t)).
    pub energy: EnergyKind,
    /// Proportional gain, on the smoothed violation (default: 0.1).
    pub kp: f64,
    /// Integral gain (default: 0.02).
    pub ki: f64,
    /// Derivative gain, on rises of the smoothed cost (default: 0.05).
    pub kd: f64,
    /// Updates over which the derivative looks back (default: 10).
    pub d_delay: usize,
    /// Moving-average factor of the proportional term's violation (default: 0.9).
    pub p_ema: f64,
    /// Moving-average factor of the derivative term's cost (default: 0.9).
    pub d_ema: f64,
    /// The largest multiplier (default: 100).
    pub max_multiplier: f64,
    /// A curriculum: the budget starts at this (J) and falls linearly to `joules` over the first
    /// `anneal_fraction` of training (default: none, the budget is `joules` throughout).
    #[serde(default)]
    pub start_joules: Option<f64>,
    /// The fraction of training over which the budget falls to `joules` (default: 0.6).
    #[serde(default = "default_anneal")]
    pub anneal_fraction: f64,
    /// Shape the learner's cost with the potential of the energy still needed to finish
    /// ([`crate::env::Environment::energy_to_go`]): a step costs its energy plus the change of
    /// that potential, `E + gamma Phi(s') - Phi(s)`. Potential-based, so the best policies are
    /// the same, but a step that makes the rest of the task dearer is charged at once, and an
    /// episode that fails is charged the energy it left undone. The multiplier still sees the true
    /// energy (default: false).
    #[serde(default)]
    pub shape_cost: bool,
    /// The discount of the cost returns (default: PPO's gamma; 1 counts a step's energy the same
    /// whether spent now or at the end, as the budget does, but measured noisier: docs/training.md).
    #[serde(default)]
    pub cost_gamma: Option<f64>,
}

fn default_anneal() -> f64 {
    0.6
}

impl Default for BudgetConfig {
    fn default() -> Self {
        BudgetConfig {
            joules: 100.0,
            energy: EnergyKind::Pushing,
            kp: 0.1,
            ki: 0.02,
            kd: 0.05,
            d_delay: 10,
            p_ema: 0.9,
            d_ema: 0.9,
            max_multiplier: 100.0,
            start_joules: None,
            anneal_fraction: default_anneal(),
            shape_cost: false,
            cost_gamma: None,
        }
    }
}

impl BudgetConfig {
    /// A budget of `joules` on `energy`, the controller at its defaults.
    pub fn new(joules: f64, energy: EnergyKind) -> Self {
        BudgetConfig { joules, energy, ..BudgetConfig::default() }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        check_range("budget.joules", self.joules, 0.01, 1e6)?;
        check_range("budget.kp", self.kp, 0.0, 1e3)?;
        check_range("budget.ki", self.ki, 0.0, 1e3)?;
        check_range("budget.kd", self.kd, 0.0, 1e3)?;
        if self.d_delay == 0 || self.d_delay > 1000 {
            return Err(Error::invalid("budget.d_delay", format!("must be 1 to 1000, not {}", self.d_delay)));
        }
        check_range("budget.p_ema", self.p_ema, 0.0, 1.0)?;
        check_range("budget.d_ema", self.d_ema, 0.0, 1.0)?;
        check_range("budget.max_multiplier", self.max_multiplier, 0.0, 1e6)?;
        if let Some(s) = self.start_joules {
            check_range("budget.start_joules", s, 0.01, 1e6)?;
        }
        check_range("budget.anneal_fraction", self.anneal_fraction, 0.0, 1.0)?;
        match self.cost_gamma {
            Some(g) => check_range("budget.cost_gamma", g, 0.0, 1.0),
            None => Ok(()),
        }
    }

    /// The budget (J) after `progress` (0 to 1) of training.
    pub fn joules_at(&self, progress: f64) -> f64 {
        match self.start_joules {
            Some(s) if self.anneal_fraction > 0.0 => {
                let t = (progress / self.anneal_fraction).clamp(0.0, 1.0);
                s + (self.joules - s) * t
            }
            _ => self.joules,
        }
    }
}

/// The multiplier's controller state (saved with the trainer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Multiplier {
    /// The multiplier lambda (starts at 0).
    pub lambda: f64,
    /// The integral term (already times ki).
    pub integral: f64,
    /// The smoothed violation of the proportional term.
    pub delta_p: f64,
    /// The smoothed episode cost of the derivative term.
    pub cost_d: f64,
    /// The last `d_delay` smoothed costs, oldest first.
    pub history: VecDeque<f64>,
}

impl Default for Multiplier {
    fn default() -> Self {
        Multiplier { lambda: 0.0, integral: 0.0, delta_p: 0.0, cost_d: 0.0, history: VecDeque::from([0.0]) }
    }
}

impl Multiplier {
    /// One PID update with the mean episode cost `jc` (energy over the budget) of a rollout.
    pub fn update(&mut self, cfg: &BudgetConfig, jc: f64) {
        let delta = jc - 1.0;
        self.integral = (self.integral + cfg.ki * delta).max(0.0);
        self.delta_p = cfg.p_ema * self.delta_p + (1.0 - cfg.p_ema) * delta;
        self.cost_d = cfg.d_ema * self.cost_d + (1.0 - cfg.d_ema) * jc;
        let oldest = self.history.front().copied().unwrap_or(0.0);
        let rise = (self.cost_d - oldest).max(0.0);
        self.lambda = (cfg.kp * self.delta_p + self.integral + cfg.kd * rise).clamp(0.0, cfg.max_multiplier);
        self.history.push_back(self.cost_d);
        while self.history.len() > cfg.d_delay {
            self.history.pop_front();
        }
    }

    /// The advantage of the constrained problem: `(a_r - lambda a_c) / (1 + lambda)`.
    pub fn advantage(&self, a_r: f32, a_c: f32) -> f32 {
        let l = self.lambda as f32;
        (a_r - l * a_c) / (1.0 + l)
    }

    /// Checks a restored state.
    pub fn validate(&self) -> Result<(), Error> {
        let finite = [self.lambda, self.integral, self.delta_p, self.cost_d].iter().all(|x| x.is_finite())
            && self.history.iter().all(|x| x.is_finite());
        if !finite || self.lambda < 0.0 || self.integral < 0.0 || self.history.len() > 1000 {
            return Err(Error::invalid("multiplier", "must be finite, with lambda and the integral >= 0"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_multiplier_follows_a_hand_computed_sequence() {
        let cfg = BudgetConfig {
            kp: 0.5,
            ki: 0.2,
            kd: 1.0,
            d_delay: 2,
            p_ema: 0.5,
            d_ema: 0.5,
            ..BudgetConfig::default()
        };
        let mut m = Multiplier::default();
        // Within budget from the start: lambda stays 0 (the integral cannot go below zero).
        m.update(&cfg, 0.6);
        // delta -0.4: integral max(0, -0.08) = 0; delta_p = -0.2; cost_d = 0.3; rise 0.3 - 0 = 0.3;
        // lambda = max(0, 0.5 * -0.2 + 0 + 1.0 * 0.3) = 0.2.
        assert!((m.lambda - 0.2).abs() < 1e-12, "{m:?}");
        // Over budget: delta 1.0: integral 0.2; delta_p = 0.5 * -0.2 + 0.5 = 0.4; cost_d = 0.5 * 0.3 +
        // 0.5 * 2.0 = 1.15; history [0, 0.3] -> oldest 0: rise 1.15; lambda = 0.2 + 0.2 + 1.15 = 1.55.
        m.update(&cfg, 2.0);
        assert!((m.lambda - 1.55).abs() < 1e-12, "{m:?}");
        // Back at the budget: delta 0: integral 0.2; delta_p 0.2; cost_d = 0.575 + 0.5 = 1.075;
        // history [0.3, 1.15] -> rise 1.075 - 0.3 = 0.775; lambda = 0.1 + 0.2 + 0.775 = 1.075.
        m.update(&cfg, 1.0);
        assert!((m.lambda - 1.075).abs() < 1e-12, "{m:?}");
        // The advantage mixes the two, divided by 1 + lambda.
        assert!((m.advantage(2.0, 1.0) - (2.0 - 1.075 * 1.0) / 2.075).abs() < 1e-6);
        // The multiplier is capped.
        let cap = BudgetConfig { max_multiplier: 0.5, ..cfg };
        m.update(&cap, 50.0);
        assert_eq!(m.lambda, 0.5);
    }

    #[test]
    fn bad_budgets_are_named() {
        assert!(BudgetConfig::default().validate().is_ok());
        for (b, field) in [
            (BudgetConfig { joules: -1.0, ..BudgetConfig::default() }, "budget.joules"),
            (BudgetConfig { kp: f64::NAN, ..BudgetConfig::default() }, "budget.kp"),
            (BudgetConfig { d_delay: 0, ..BudgetConfig::default() }, "budget.d_delay"),
            (BudgetConfig { p_ema: 1.5, ..BudgetConfig::default() }, "budget.p_ema"),
        ] {
            match b.validate() {
                Err(Error::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
