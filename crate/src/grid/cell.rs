//! A cell of the grid: its budget, one training run and its greedy evaluation.

use std::path::Path;

use crate::error::Error;
use crate::eval::{evaluate_file, EvalOptions, EvalReport};
use crate::rl::ppo::UpdateStats;
use crate::task::cost::CostVariant;
use crate::train::{Recipe, START_NOISE};

/// The grid's budget.
#[derive(Clone, Debug)]
pub struct Budget {
    /// Steps of a friction-task run.
    pub friction_steps: u64,
    /// Steps of a mass-task run.
    pub mass_steps: u64,
    /// Seeds of the friction task.
    pub seeds: usize,
    /// Configurations of the mass task.
    pub configurations: usize,
    /// Evaluation episodes per run.
    pub episodes: usize,
    /// Cost variants.
    pub variants: Vec<CostVariant>,
}

impl Budget {
    /// The full grid: friction over 3 seeds, mass over 10 configurations, all five variants.
    pub fn full() -> Self {
        Budget {
            friction_steps: 1_000_000,
            mass_steps: 300_000,
            seeds: 3,
            configurations: 10,
            episodes: 30,
            variants: CostVariant::ALL.to_vec(),
        }
    }

    /// A CI-sized grid that exercises every path.
    pub fn quick() -> Self {
        Budget {
            friction_steps: 8_192,
            mass_steps: 8_192,
            seeds: 2,
            configurations: 2,
            episodes: 4,
            ..Self::full()
        }
    }
}

/// One run of the grid.
pub struct Run {
    /// Task name.
    pub task: &'static str,
    /// Cost variant.
    pub variant: CostVariant,
    /// Seed (friction) or configuration (mass).
    pub index: usize,
    /// Statistics of every update.
    pub history: Vec<UpdateStats>,
    /// The greedy evaluation of the trained policy.
    pub report: EvalReport,
}

pub(crate) fn run_one(
    task: &'static str,
    variant: CostVariant,
    index: usize,
    budget: &Budget,
    out: &Path,
) -> Result<Run, Error> {
    let (steps, seed) = match task {
        "friction" => (budget.friction_steps, 1 + index as u64),
        _ => (budget.mass_steps, 1),
    };
    let recipe = Recipe {
        seed,
        steps,
        configuration: (task == "mass").then_some(index),
        threads: 1,
        ..Recipe::new(task, variant)
    };
    let name = format!("{task}-{}-{index}", variant.name());
    let path = out.join(format!("{name}.json"));
    let trained = recipe.train(recipe.command(&path.display().to_string()), |_| {})?;
    let opts = EvalOptions {
        episodes: budget.episodes,
        seed: 1000,
        start_noise: START_NOISE,
        ..EvalOptions::default()
    };
    let report = evaluate_file(&trained.file, &opts)?;
    trained.file.write(&path)?;
    Ok(Run { task, variant, index, history: trained.history, report })
}
