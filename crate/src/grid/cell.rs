//! A cell of the grid: its budget, one training run and its greedy evaluation, and the result
//! file each cell leaves behind so that a grid that stops half way resumes where it stopped.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::eval::{evaluate_file, EnergyBudget, EvalOptions, EvalReport};
use crate::io::write_atomically;
use crate::rl::ppo::{BudgetConfig, UpdateStats};
use crate::task::ObservationFrame;
use crate::task::START_NOISE;
use crate::task::{CostVariant, EnergyKind};
use crate::train::Recipe;

/// The grid's budget of compute: which cells it has and how long each trains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Budget {
    /// Steps of a friction-task run.
    pub friction_steps: u64,
    /// Steps of a mass-task run.
    pub mass_steps: u64,
    /// Steps of a mass-near run.
    pub mass_near_steps: u64,
    /// Seeds of the friction task (and of its energy budgets).
    pub seeds: usize,
    /// Configurations of the mass task.
    pub configurations: usize,
    /// Seeds of the mass-near scenario.
    pub mass_near_seeds: usize,
    /// Evaluation episodes per run.
    pub episodes: usize,
    /// The paper's cost variants (friction and mass task, Figures 2 to 5).
    pub variants: Vec<CostVariant>,
    /// Energy budgets (J) of the friction frontier (Figure 6), trained on the no-cost reward.
    pub friction_budgets: Vec<f64>,
    /// Cost variants of the mass-near scenario (robot-frame observation).
    pub mass_near_variants: Vec<CostVariant>,
    /// Energy budgets (J) of the mass-near scenario.
    pub mass_near_budgets: Vec<f64>,
    /// Drawn scenes of the frontier of the budget-conditioned policies ([`super::drawn`]; 0: none).
    #[serde(default)]
    pub drawn_scenes: usize,
    /// Its budgets besides none, as factors of each scene's least energy, loosest first.
    #[serde(default)]
    pub drawn_factors: Vec<f64>,
}

impl Budget {
    /// The full grid: friction over 3 seeds, mass over 10 configurations, all five variants; the
    /// friction frontier (budgets 120, 110, 100, 90 J over 3 seeds) and the mass-near scenario
    /// (no cost, the paper's variant and a 60 J budget, 2 seeds).
    pub fn full() -> Self {
        Budget {
            friction_steps: 1_000_000,
            mass_steps: 300_000,
            mass_near_steps: 1_000_000,
            seeds: 3,
            configurations: 10,
            mass_near_seeds: 2,
            episodes: 30,
            variants: CostVariant::ALL.to_vec(),
            friction_budgets: vec![120.0, 110.0, 100.0, 90.0],
            mass_near_variants: vec![CostVariant::None, CostVariant::PushingRunning],
            mass_near_budgets: vec![60.0],
            drawn_scenes: 200,
            drawn_factors: vec![3.0, 2.5, 2.0, 1.75, 1.5, 1.3, 1.2, 1.1],
        }
    }

    /// A CI-sized grid that exercises every path.
    pub fn quick() -> Self {
        Budget {
            friction_steps: 8_192,
            mass_steps: 8_192,
            mass_near_steps: 8_192,
            seeds: 2,
            configurations: 2,
            mass_near_seeds: 1,
            episodes: 4,
            friction_budgets: vec![100.0],
            drawn_scenes: 6,
            drawn_factors: vec![2.0, 1.3],
            ..Self::full()
        }
    }

    /// Only the frontier: the friction budgets and the mass-near scenario, with the paper's
    /// pushing-running variant as the reference point beside them.
    pub fn frontier_only(mut self) -> Self {
        self.variants = vec![CostVariant::None, CostVariant::PushingRunning];
        self.configurations = 0;
        self
    }

    /// Every cell of the grid, in a fixed order.
    pub fn cells(&self) -> Vec<Cell> {
        let mut cells = vec![];
        for &v in &self.variants {
            cells.extend((0..self.seeds).map(|s| Cell::new("friction", v, s, None)));
            cells.extend((0..self.configurations).map(|c| Cell::new("mass", v, c, None)));
        }
        for &b in &self.friction_budgets {
            cells.extend((0..self.seeds).map(|s| Cell::new("friction", CostVariant::None, s, Some(b))));
        }
        for &v in &self.mass_near_variants {
            cells.extend((0..self.mass_near_seeds).map(|s| Cell::new("mass-near", v, s, None)));
        }
        for &b in &self.mass_near_budgets {
            cells.extend(
                (0..self.mass_near_seeds).map(|s| Cell::new("mass-near", CostVariant::None, s, Some(b))),
            );
        }
        cells
    }
}

/// One training run of the grid: a task, a cost variant or an energy budget, and a seed (friction,
/// mass-near) or a start configuration (mass).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cell {
    /// Task name: friction, mass or mass-near.
    pub task: String,
    /// Cost variant of the reward (none for a budget cell).
    pub variant: CostVariant,
    /// Seed index (friction, mass-near: seed 1 + index) or configuration (mass).
    pub index: usize,
    /// An energy budget (J) on the pushing energy, trained with PPO-Lagrangian.
    pub energy_budget: Option<f64>,
}

impl Cell {
    /// A cell.
    pub fn new(task: &str, variant: CostVariant, index: usize, energy_budget: Option<f64>) -> Self {
        Cell { task: task.into(), variant, index, energy_budget }
    }

    /// The cell's name, the stem of its files: `friction-none-0`, `friction-budget-100-0`.
    pub fn name(&self) -> String {
        match self.energy_budget {
            Some(b) => format!("{}-budget-{b}-{}", self.task, self.index),
            None => format!("{}-{}-{}", self.task, self.variant.name(), self.index),
        }
    }

    /// What a figure calls the cell's series: the variant's name or `budget 100 J`.
    pub fn series(&self) -> String {
        match self.energy_budget {
            Some(b) => format!("budget {b} J"),
            None => self.variant.name().to_string(),
        }
    }

    /// The recipe this cell trains with.
    pub fn recipe(&self, budget: &Budget) -> Recipe {
        let mut recipe = Recipe::new(&self.task, self.variant);
        match self.task.as_str() {
            "mass" => {
                recipe.steps = budget.mass_steps;
                recipe.configuration = Some(self.index);
            }
            "mass-near" => {
                recipe.steps = budget.mass_near_steps;
                recipe.seed = 1 + self.index as u64;
                recipe.observation = Some(ObservationFrame::Robot);
            }
            _ => {
                recipe.steps = budget.friction_steps;
                recipe.seed = 1 + self.index as u64;
            }
        }
        recipe.budget = self.energy_budget.map(|b| BudgetConfig::new(b, EnergyKind::Pushing));
        recipe.threads = 1;
        recipe
    }

    /// The policy file a finished cell leaves in `runs`.
    pub fn policy_path(&self, runs: &Path) -> PathBuf {
        runs.join(format!("{}.json", self.name()))
    }

    /// The result file (training history and evaluation) a finished cell leaves in `runs`.
    pub fn result_path(&self, runs: &Path) -> PathBuf {
        runs.join(format!("{}.result.json", self.name()))
    }
}

/// One finished cell of the grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// The cell.
    pub cell: Cell,
    /// The budget it was run with (a result from another budget is not reused).
    pub budget: Budget,
    /// Statistics of every update.
    pub history: Vec<UpdateStats>,
    /// The greedy evaluation of the trained policy.
    pub report: EvalReport,
}

/// Trains and evaluates one cell, writing its policy file and then its result file into `runs`
/// (each atomically; the result file last, so that its presence means the cell is done).
pub fn run_cell(cell: &Cell, budget: &Budget, runs: &Path) -> Result<Run, Error> {
    let recipe = cell.recipe(budget);
    let path = cell.policy_path(runs);
    let trained = recipe.train(recipe.command(&path.display().to_string()), |_| {})?;
    let opts = EvalOptions {
        episodes: budget.episodes,
        seed: 1000,
        start_noise: START_NOISE,
        budget: cell.energy_budget.map(|joules| EnergyBudget { joules, energy: EnergyKind::Pushing }),
        ..EvalOptions::default()
    };
    let report = evaluate_file(&trained.file, &opts)?;
    trained.file.write(&path)?;
    let run = Run { cell: cell.clone(), budget: budget.clone(), history: trained.history, report };
    let json = serde_json::to_string(&run)
        .map_err(|e| Error::Parse { what: "grid result", message: e.to_string() })?;
    write_atomically(&cell.result_path(runs), json.as_bytes())?;
    Ok(run)
}

/// The result of a cell finished earlier with the same recipe and evaluation, if its files are
/// there (the rest of the budget may differ: a frontier-only grid's cells serve the full grid).
pub fn finished(cell: &Cell, budget: &Budget, runs: &Path) -> Option<Run> {
    if !cell.policy_path(runs).is_file() {
        return None;
    }
    let text = std::fs::read_to_string(cell.result_path(runs)).ok()?;
    let run: Run = serde_json::from_str(&text).ok()?;
    let same = run.cell == *cell
        && run.budget.episodes == budget.episodes
        && run.cell.recipe(&run.budget) == cell.recipe(budget);
    same.then_some(run)
}

impl Run {
    /// Whether this is a cell of the paper's grid (Figures 2 to 5): `task` with a cost variant.
    pub fn is_paper(&self, task: &str, variant: CostVariant) -> bool {
        self.cell.task == task && self.cell.variant == variant && self.cell.energy_budget.is_none()
    }
}
