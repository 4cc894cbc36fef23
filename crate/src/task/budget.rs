//! Energy budgets as a condition of the episode: the most pushing energy an episode may spend,
//! given to the policy in its observation (with the scene observation) so that one network keeps
//! whatever budget it is given, as in Saute RL (Sootla et al., "Saute RL: Almost Surely Safe
//! Reinforcement Learning Using State Augmentation", ICML 2022).
//!
//! A budget is hard: a step that takes the episode's pushing energy E above the budget ends the
//! episode there, unsuccessful, with the task's `over_budget_reward`. (In OmniSafe's on-policy
//! benchmark, early termination at the limit kept the cost limit in all 14 Safety-Gymnasium tasks,
//! the budget in the state in 12, PPO-Lagrangian in 8: its `benchmarks/on-policy/README.md`.) A
//! budget may be given in joules, or as a factor of the scene's least energy at the start
//! ([`crate::task::to_go::energy_to_go`]), which compares fairly across scenes; training draws it
//! per episode.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::math::{check_range, uniform, Range, SeededRng};

/// The budget of each episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", try_from = "RawBudgetRule")]
pub enum BudgetRule {
    /// No budget (the default).
    #[default]
    None,
    /// At most this pushing energy (J).
    Joules {
        /// The budget (J).
        joules: f64,
    },
    /// At most this many times the scene's least energy at the start.
    Factor {
        /// The factor (1 is the least energy itself).
        factor: f64,
    },
    /// Drawn per episode (training): no budget in a share of episodes, else a factor of the
    /// least energy drawn uniformly from a range.
    Drawn {
        /// The share of episodes without a budget.
        none_share: f64,
        /// The factor's range.
        factor: Range,
    },
}

/// [`BudgetRule`] as read ([`crate::math::tagged`]): its kind and every variant's fields.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBudgetRule {
    kind: BudgetKind,
    joules: Option<f64>,
    factor: Option<FactorOrRange>,
    none_share: Option<f64>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum BudgetKind {
    None,
    Joules,
    Factor,
    Drawn,
}

/// `factor`: a number (kind `factor`) or a range (kind `drawn`). Its visitor takes either; serde's
/// `untagged` would do the same by buffering the value, the cost [`crate::math::tagged`] avoids.
enum FactorOrRange {
    Number(f64),
    Range(Range),
}

impl<'de> Deserialize<'de> for FactorOrRange {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = FactorOrRange;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number, or a range {min, max}")
            }
            fn visit_f64<E: serde::de::Error>(self, x: f64) -> Result<FactorOrRange, E> {
                Ok(FactorOrRange::Number(x))
            }
            fn visit_u64<E: serde::de::Error>(self, x: u64) -> Result<FactorOrRange, E> {
                Ok(FactorOrRange::Number(x as f64))
            }
            fn visit_i64<E: serde::de::Error>(self, x: i64) -> Result<FactorOrRange, E> {
                Ok(FactorOrRange::Number(x as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<FactorOrRange, A::Error> {
                Range::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(FactorOrRange::Range)
            }
        }
        d.deserialize_any(V)
    }
}

impl TryFrom<RawBudgetRule> for BudgetRule {
    type Error = String;
    fn try_from(r: RawBudgetRule) -> Result<Self, String> {
        use crate::math::tagged::kind;
        let given = [
            ("joules", r.joules.is_some()),
            ("factor", r.factor.is_some()),
            ("none_share", r.none_share.is_some()),
        ];
        Ok(match r.kind {
            BudgetKind::None => {
                kind("none", &given, &[])?;
                BudgetRule::None
            }
            BudgetKind::Joules => {
                let k = kind("joules", &given, &["joules"])?;
                BudgetRule::Joules { joules: k.need("joules", r.joules)? }
            }
            BudgetKind::Factor => {
                let k = kind("factor", &given, &["factor"])?;
                match k.need("factor", r.factor)? {
                    FactorOrRange::Number(factor) => BudgetRule::Factor { factor },
                    FactorOrRange::Range(_) => {
                        return Err("`factor` of kind `factor` must be a number".into())
                    }
                }
            }
            BudgetKind::Drawn => {
                let k = kind("drawn", &given, &["none_share", "factor"])?;
                let none_share = k.need("none_share", r.none_share)?;
                match k.need("factor", r.factor)? {
                    FactorOrRange::Range(factor) => BudgetRule::Drawn { none_share, factor },
                    FactorOrRange::Number(_) => {
                        return Err("`factor` of kind `drawn` must be a range {min, max}".into())
                    }
                }
            }
        })
    }
}

/// The largest factor a budget may have (beyond it a budget changes nothing measurable).
pub const MAX_FACTOR: f64 = 100.0;

impl BudgetRule {
    /// The training default: a quarter of episodes without a budget, the rest 1.05 to 2.5 times
    /// the least energy.
    pub const TRAINING: BudgetRule = BudgetRule::Drawn { none_share: 0.25, factor: Range::new(1.05, 2.5) };

    /// Checks every field, naming the first at fault (prefixed `budget.`).
    pub fn validate(&self) -> Result<(), Error> {
        match *self {
            BudgetRule::None => Ok(()),
            BudgetRule::Joules { joules } => {
                check_range("budget.joules", joules, 0.0, 1e6)?;
                if joules > 0.0 {
                    Ok(())
                } else {
                    Err(Error::invalid("budget.joules", "must be above 0 J: a push spends energy"))
                }
            }
            // Below 1 a factor gives less than the least energy the scene needs: no episode could
            // keep it.
            BudgetRule::Factor { factor } => check_range("budget.factor", factor, 1.0, MAX_FACTOR),
            BudgetRule::Drawn { none_share, factor } => {
                check_range("budget.none_share", none_share, 0.0, 1.0)?;
                check_range("budget.factor.min", factor.min, 1.0, MAX_FACTOR)?;
                check_range("budget.factor.max", factor.max, 1.0, MAX_FACTOR)?;
                if factor.min > factor.max {
                    return Err(Error::invalid(
                        "budget.factor",
                        format!("has min {} above max {}: a range needs min <= max", factor.min, factor.max),
                    ));
                }
                Ok(())
            }
        }
    }

    /// Whether episodes may have a budget.
    pub fn is_some(&self) -> bool {
        !self.is_none()
    }

    /// Whether no episode has a budget.
    pub fn is_none(&self) -> bool {
        matches!(self, BudgetRule::None)
    }

    /// The budget of an episode (J) whose scene's least energy at the start is `least` (J); a
    /// drawn rule draws from `rng` (other rules leave it alone). None: no budget.
    pub fn joules(&self, least: f64, rng: &mut SeededRng) -> Option<f64> {
        match *self {
            BudgetRule::None => None,
            BudgetRule::Joules { joules } => Some(joules),
            BudgetRule::Factor { factor } => Some(factor * least),
            BudgetRule::Drawn { none_share, factor } => {
                let none = uniform(rng) < none_share;
                let k = factor.min + (factor.max - factor.min) * uniform(rng);
                if none {
                    None
                } else {
                    Some(k * least)
                }
            }
        }
    }

    /// The name and value of the rule for the command line (`none`, `90J`, `1.3x`, or a drawn rule's
    /// `drawn:0.25:1.05-2.5`).
    pub fn label(&self) -> String {
        match *self {
            BudgetRule::None => "none".into(),
            BudgetRule::Joules { joules } => format!("{joules}J"),
            BudgetRule::Factor { factor } => format!("{factor}x"),
            BudgetRule::Drawn { none_share, factor } => {
                format!("drawn:{none_share}:{}-{}", factor.min, factor.max)
            }
        }
    }

    /// Parses [`BudgetRule::label`]'s forms.
    pub fn parse(text: &str) -> Result<BudgetRule, Error> {
        let bad = || {
            Error::invalid(
                "budget",
                format!("\"{text}\" is not a budget: none, joules as 90J, a factor of the least energy as 1.3x, or drawn:SHARE:MIN-MAX"),
            )
        };
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
        let rule = if text == "none" {
            BudgetRule::None
        } else if let Some(j) = text.strip_suffix('J') {
            BudgetRule::Joules { joules: num(j)? }
        } else if let Some(k) = text.strip_suffix('x') {
            BudgetRule::Factor { factor: num(k)? }
        } else if let Some(rest) = text.strip_prefix("drawn:") {
            let (share, range) = rest.split_once(':').ok_or_else(bad)?;
            let (a, b) = range.split_once('-').ok_or_else(bad)?;
            BudgetRule::Drawn { none_share: num(share)?, factor: Range::new(num(a)?, num(b)?) }
        } else {
            return Err(bad());
        };
        rule.validate()?;
        Ok(rule)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_xoshiro::rand_core::SeedableRng;

    #[test]
    fn budgets_parse_draw_and_refuse_bad_values() {
        for rule in [
            BudgetRule::None,
            BudgetRule::Joules { joules: 90.0 },
            BudgetRule::Factor { factor: 1.3 },
            BudgetRule::TRAINING,
        ] {
            assert_eq!(BudgetRule::parse(&rule.label()).unwrap(), rule);
        }
        let mut rng = SeededRng::seed_from_u64(1);
        assert_eq!(BudgetRule::Factor { factor: 1.5 }.joules(80.0, &mut rng), Some(120.0));
        let draws: Vec<Option<f64>> =
            (0..400).map(|_| BudgetRule::TRAINING.joules(100.0, &mut rng)).collect();
        let none = draws.iter().filter(|d| d.is_none()).count();
        assert!((60..140).contains(&none), "{none}");
        assert!(draws.iter().flatten().all(|j| (105.0..=250.0).contains(j)));
        // A budget no episode could keep (no energy, or less than the least energy) is refused.
        for bad in [
            "-3J",
            "nanx",
            "drawn:2:1-2",
            "drawn:0.2:2-1",
            "90",
            "1e9J",
            "0J",
            "0x",
            "0.9x",
            "drawn:0.2:0.5-2",
        ] {
            assert!(BudgetRule::parse(bad).is_err(), "{bad}");
        }
        assert!(BudgetRule::parse("drawn:0.2:2-1").unwrap_err().to_string().contains("budget.factor"));
    }
}
