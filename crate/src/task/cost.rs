//! Physical cost: the paper's pushing energy E(t), and the normalisers that turn an energy into
//! the costs c(t) and c(tau) of the reward.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::sim::lever_integral;
use crate::sim::GRAVITY;

/// How far an X x Y footprint travels on average over a step (m): `|dx| + |dtheta| I(X, Y)/(X Y)`,
/// the distance that the paper's pushing energy charges at `mu m g` per metre.
pub fn footprint_travel(x: f64, y: f64, dx: f64, dtheta: f64) -> f64 {
    dx.abs() + dtheta.abs() * lever_integral(x, y) / (x * y)
}

/// The paper's pushing energy of one box over one action step (J):
/// `mu m g |dx| + mu (m g / (X Y)) |dtheta| I(X, Y)`, that is `mu m g` times [`footprint_travel`]
/// (kept in the paper's order of operations, which the golden digests and shipped policies pin).
pub fn pushing_energy(mu: f64, mass: f64, x: f64, y: f64, dx: f64, dtheta: f64) -> f64 {
    let g = GRAVITY;
    mu * mass * g * dx.abs() + mu * mass * g / (x * y) * dtheta.abs() * lever_integral(x, y)
}

/// Which energy feeds the cost, and how it is normalised: the four variants of the paper and ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CostVariant {
    /// No physical cost: c(t) = 1, c(tau) = 0.
    None,
    /// The paper's method: pushing energy E(t), running bounds.
    PushingRunning,
    /// Pushing energy E(t), fixed bounds.
    PushingFixed,
    /// The robot's drive output energy, running bounds.
    RobotRunning,
    /// Ours: the exact dissipated friction work, running bounds.
    ExactRunning,
}

impl CostVariant {
    /// Every variant, in the order of the figures.
    pub const ALL: [CostVariant; 5] = [
        CostVariant::None,
        CostVariant::PushingRunning,
        CostVariant::PushingFixed,
        CostVariant::RobotRunning,
        CostVariant::ExactRunning,
    ];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            CostVariant::None => "none",
            CostVariant::PushingRunning => "pushing-running",
            CostVariant::PushingFixed => "pushing-fixed",
            CostVariant::RobotRunning => "robot-running",
            CostVariant::ExactRunning => "exact-running",
        }
    }

    /// Parses a name of [`CostVariant::name`].
    pub fn parse(name: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|v| v.name() == name)
            .ok_or_else(|| Error::UnknownName { what: "cost variant", name: name.to_string() })
    }

    /// The energy of a step that this variant charges.
    pub fn energy(self, e: &StepEnergy) -> f64 {
        match self {
            CostVariant::None | CostVariant::PushingRunning | CostVariant::PushingFixed => e.pushing,
            CostVariant::RobotRunning => e.robot,
            CostVariant::ExactRunning => e.exact,
        }
    }
}

/// Which energy: the paper's pushing energy E(t), the exact friction work, or the robot's wheel
/// work (what an energy budget counts).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EnergyKind {
    /// The paper's pushing energy E(t).
    #[default]
    Pushing,
    /// The exact dissipated box-floor friction work.
    Exact,
    /// The robot's wheel work.
    Robot,
}

impl EnergyKind {
    /// Every kind.
    pub const ALL: [EnergyKind; 3] = [EnergyKind::Pushing, EnergyKind::Exact, EnergyKind::Robot];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            EnergyKind::Pushing => "pushing",
            EnergyKind::Exact => "exact",
            EnergyKind::Robot => "robot",
        }
    }

    /// Parses a name of [`EnergyKind::name`].
    pub fn parse(name: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| Error::UnknownName { what: "energy", name: name.to_string() })
    }
}

/// The energies of one action step (J), summed over the boxes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepEnergy {
    /// The paper's pushing energy E(t).
    pub pushing: f64,
    /// The exact dissipated box-floor friction work.
    pub exact: f64,
    /// The mechanical work of the robot's wheels, sum of |F v| dt.
    pub robot: f64,
}

impl StepEnergy {
    /// The energy of a kind.
    pub fn of(&self, kind: EnergyKind) -> f64 {
        match kind {
            EnergyKind::Pushing => self.pushing,
            EnergyKind::Exact => self.exact,
            EnergyKind::Robot => self.robot,
        }
    }
}

/// Running minimum and maximum of the values seen so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunningBounds {
    /// Smallest value seen (meaningless while `count` is 0).
    pub min: f64,
    /// Largest value seen.
    pub max: f64,
    /// How many values were seen.
    pub count: u64,
}

impl RunningBounds {
    /// Adds a value to the bounds.
    pub fn observe(&mut self, x: f64) {
        if self.count == 0 {
            self.min = x;
            self.max = x;
        } else {
            self.min = self.min.min(x);
            self.max = self.max.max(x);
        }
        self.count += 1;
    }

    /// `(x - min)/(max - min)`, or `flat` when max equals min (or nothing was seen).
    pub fn normalise(&self, x: f64, flat: f64) -> f64 {
        if self.count == 0 || self.max <= self.min {
            flat
        } else {
            ((x - self.min) / (self.max - self.min)).clamp(0.0, 1.0)
        }
    }

    fn validate(&self, field: &'static str) -> Result<(), Error> {
        if self.count > 0 && !(self.min.is_finite() && self.max.is_finite() && self.min <= self.max) {
            return Err(Error::invalid(field, "bounds must be finite with min <= max"));
        }
        Ok(())
    }
}

/// Fixed normalising bounds (the paper's ablation); openvrooms' defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedBounds {
    /// Upper bound of a step's energy, mu_max m_max g v_max dt (J) (default: 24.5).
    pub step: f64,
    /// Upper bound of an episode's energy (J) (default: 9800, 400 steps of 24.5).
    pub episode: f64,
}

impl Default for FixedBounds {
    fn default() -> Self {
        Self { step: 24.5, episode: 9800.0 }
    }
}

/// The state that turns energies into costs: running bounds of step energies and of the
/// energies of successful episodes, plus the fixed bounds. The trainer owns it (each env keeps one,
/// as each RLlib worker of openvrooms kept its own) and can save and restore it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normaliser {
    /// Which energy and which bounds.
    pub variant: CostVariant,
    /// Bounds of step energies over every step seen.
    pub step: RunningBounds,
    /// Bounds of episode energies over the successful episodes seen.
    pub episode: RunningBounds,
    /// The fixed bounds used by [`CostVariant::PushingFixed`].
    pub fixed: FixedBounds,
}

impl Normaliser {
    /// A fresh normaliser (no history).
    pub fn new(variant: CostVariant, fixed: FixedBounds) -> Self {
        Self { variant, step: RunningBounds::default(), episode: RunningBounds::default(), fixed }
    }

    /// Checks a restored normaliser.
    pub fn validate(&self) -> Result<(), Error> {
        self.step.validate("normaliser.step")?;
        self.episode.validate("normaliser.episode")?;
        if !(self.fixed.step > 0.0 && self.fixed.step.is_finite()) {
            return Err(Error::invalid("normaliser.fixed.step", "must be finite and > 0"));
        }
        if !(self.fixed.episode > 0.0 && self.fixed.episode.is_finite()) {
            return Err(Error::invalid("normaliser.fixed.episode", "must be finite and > 0"));
        }
        Ok(())
    }

    /// Records a step energy and returns its cost c(t) in [0, 1]. openvrooms sets c = 1 while the
    /// bounds are flat; without physical cost c(t) = 1.
    pub fn step_cost(&mut self, e: f64) -> f64 {
        match self.variant {
            CostVariant::None => 1.0,
            CostVariant::PushingFixed => (e / self.fixed.step).clamp(0.0, 1.0),
            _ => {
                self.step.observe(e);
                self.step.normalise(e, 1.0)
            }
        }
    }

    /// Records the energy of a successful episode and returns its cost c(tau) in [0, 1]
    /// (0 while the bounds are flat, and always 0 without physical cost).
    pub fn episode_cost(&mut self, e: f64) -> f64 {
        match self.variant {
            CostVariant::None => 0.0,
            CostVariant::PushingFixed => (e / self.fixed.episode).clamp(0.0, 1.0),
            _ => {
                self.episode.observe(e);
                self.episode.normalise(e, 0.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushing_energy_has_translation_and_rotation_terms() {
        let e = pushing_energy(0.2, 10.0, 0.4529, 0.4529, 1.5, 0.0);
        assert!((e - 0.2 * 10.0 * 9.8 * 1.5).abs() < 1e-12);
        let r = pushing_energy(0.8, 10.0, 0.4529, 0.4529, 0.0, -2.0);
        assert!((r - 0.8 * 10.0 * 9.8 / (0.4529 * 0.4529) * 2.0 * 0.0355426).abs() < 1e-4);
        // The travel that E(t) charges at mu m g per metre (the pushing-step rule uses it).
        let t = footprint_travel(0.453, 0.967, -0.03, 0.2);
        assert!((t - (0.03 + 0.2 * 0.2824)).abs() < 2e-5, "{t}");
        let e = pushing_energy(0.5, 50.0, 0.453, 0.967, -0.03, 0.2);
        assert!((e - 0.5 * 50.0 * 9.8 * t).abs() < 1e-12 * e);
    }

    #[test]
    fn running_bounds_follow_openvrooms_edge_cases() {
        let mut n = Normaliser::new(CostVariant::PushingRunning, FixedBounds::default());
        assert_eq!(n.step_cost(3.0), 1.0, "flat bounds give c = 1");
        assert_eq!(n.step_cost(1.0), 0.0);
        assert_eq!(n.step_cost(5.0), 1.0);
        assert!((n.step_cost(2.0) - 0.25).abs() < 1e-12);
        assert_eq!(n.episode_cost(100.0), 0.0, "flat episode bounds give c = 0");
        assert_eq!(n.episode_cost(300.0), 1.0);
        assert!((n.episode_cost(150.0) - 0.25).abs() < 1e-12);
        let mut none = Normaliser::new(CostVariant::None, FixedBounds::default());
        assert_eq!((none.step_cost(7.0), none.episode_cost(7.0)), (1.0, 0.0));
        let mut fixed = Normaliser::new(CostVariant::PushingFixed, FixedBounds::default());
        assert!((fixed.step_cost(12.25) - 0.5).abs() < 1e-12);
        assert_eq!(fixed.step_cost(100.0), 1.0);
        assert!((fixed.episode_cost(980.0) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn normaliser_round_trips_and_rejects_bad_state() {
        let mut n = Normaliser::new(CostVariant::ExactRunning, FixedBounds::default());
        n.step_cost(0.5);
        n.step_cost(2.5);
        n.episode_cost(40.0);
        let json = serde_json::to_string(&n).unwrap();
        let back: Normaliser = serde_json::from_str(&json).unwrap();
        assert_eq!(back, n);
        assert!(back.validate().is_ok());
        let mut bad = n;
        bad.step.min = 9.0;
        assert!(bad.validate().is_err());
        let mut bad = n;
        bad.fixed.step = -1.0;
        assert!(bad.validate().is_err());
    }
}
