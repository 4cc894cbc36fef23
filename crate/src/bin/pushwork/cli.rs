//! The command line: `train`, `eval`, `reproduce` and `bench`, each a thin layer over the
//! library (the recipe, the evaluation, the grid, the benchmark).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pushwork::eval::{evaluate_file, EnergyBudget, EvalOptions, EvalScenes};
use pushwork::io::PolicyFile;
use pushwork::io::{read_text, write_atomically};
use pushwork::rl::ppo::BudgetConfig;
use pushwork::rl::ppo::UpdateStats;
use pushwork::sim::DriveModel;
use pushwork::task::CostVariant;
use pushwork::task::Edits;
use pushwork::task::{
    BudgetRule, EnergyKind, NamedPhysics, ObservationFrame, TaskConfig, MAX_CONFIG_BYTES, START_NOISE,
};
use pushwork::train::{PpoOverrides, Recipe};
use pushwork::Error;

use serde_json::json;

#[derive(Parser)]
#[command(
    name = "pushwork",
    version,
    about = "Physics-aware box pushing: train, evaluate, reproduce the paper's figures, benchmark"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The flags of a training run: a [`Recipe`] (unset PPO flags keep the preset's value).
#[derive(Args, Clone, Debug)]
struct TrainArgs {
    /// Task: friction or mass.
    #[arg(long)]
    task: String,
    /// Cost variant: none, pushing-running, pushing-fixed, robot-running, exact-running (default:
    /// pushing-running; none with --budget).
    #[arg(long)]
    cost: Option<String>,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Environment steps.
    #[arg(long, default_value_t = 1_000_000)]
    steps: u64,
    /// Hyperparameter preset: default or paper.
    #[arg(long, default_value = "default")]
    preset: String,
    /// Learning rate.
    #[arg(long, allow_negative_numbers = true)]
    lr: Option<f32>,
    /// Parallel envs.
    #[arg(long)]
    num_envs: Option<usize>,
    /// Steps per env per rollout.
    #[arg(long)]
    num_steps: Option<usize>,
    /// Minibatch size.
    #[arg(long)]
    minibatch: Option<usize>,
    /// Epochs per update.
    #[arg(long)]
    epochs: Option<usize>,
    /// Entropy coefficient (default: the preset's, 0.01; 0.001 for the mass task).
    #[arg(long, allow_negative_numbers = true)]
    ent_coef: Option<f32>,
    /// Discount.
    #[arg(long, allow_negative_numbers = true)]
    gamma: Option<f32>,
    /// GAE lambda.
    #[arg(long, allow_negative_numbers = true)]
    gae_lambda: Option<f32>,
    /// Clip coefficient.
    #[arg(long, allow_negative_numbers = true)]
    clip: Option<f32>,
    /// Hidden widths, comma separated (e.g. 64,64).
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// Threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Start noise of the training episodes (m and rad).
    #[arg(long, allow_negative_numbers = true, default_value_t = START_NOISE)]
    start_noise: f64,
    /// Weight of the potential-based shaping term (default: 10 for friction, 30 for mass; 0 is the
    /// paper's reward exactly).
    #[arg(long, allow_negative_numbers = true)]
    shaping: Option<f64>,
    /// Train on one start configuration only (mass task: 0 to 7 are the layout's eight, higher
    /// ones further turns of the scene).
    #[arg(long)]
    configuration: Option<usize>,
    /// An energy budget (J): train the no-cost reward subject to a mean episode energy of at most
    /// this (PPO-Lagrangian, PID multiplier).
    #[arg(long, allow_negative_numbers = true)]
    budget: Option<f64>,
    /// The energy the budget counts: pushing, exact or robot.
    #[arg(long, default_value = "pushing")]
    budget_cost: String,
    /// The multiplier's PID gains, kp,ki,kd (default 0.1,0.02,0.05).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',')]
    budget_gains: Option<Vec<f64>>,
    /// A budget curriculum: start at this many joules and fall to --budget.
    #[arg(long, allow_negative_numbers = true)]
    budget_from: Option<f64>,
    /// The fraction of training over which the curriculum falls (default 0.6).
    #[arg(long, allow_negative_numbers = true)]
    budget_anneal: Option<f64>,
    /// Shape the learner's cost with the potential of the energy still needed to finish.
    #[arg(long)]
    budget_shape: bool,
    /// The largest the multiplier may grow (default 100).
    #[arg(long, allow_negative_numbers = true)]
    budget_max: Option<f64>,
    /// Keep the learning rate constant (no annealing).
    #[arg(long)]
    no_anneal_lr: bool,
    /// Observation frame: world (the paper's), robot, scene, scene-descent or scene-no-mass.
    #[arg(long)]
    observation: Option<String>,
    /// Robot drive: fetch (torque- and power-limited wheels) or servo (holds its speed).
    #[arg(long)]
    drive: Option<String>,
    /// Scenes: the task's own starts (task) or drawn from its distribution at every reset (random).
    #[arg(long, default_value = "task")]
    scenes: String,
    /// The energy budget of each episode, seen by the policy with --observation scene: none, 90J,
    /// 1.3x (of the scene's least energy), or drawn:SHARE:MIN-MAX (no budget in SHARE of the
    /// episodes, else a factor drawn from MIN to MAX).
    #[arg(long, default_value = "none")]
    budget_rule: String,
    /// The reward of the step that spends more than the episode's budget (default -100).
    #[arg(long, allow_negative_numbers = true)]
    over_budget_reward: Option<f64>,
    /// Weight of the approach shaping: the robot's distance to the box it must push (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    approach_shaping: f64,
    /// With --scenes random: the share of scenes whose robot starts behind a box (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    behind_share: f64,
    /// With --scenes random (friction): the share of scenes redrawn until a detour along the
    /// slippery band pays, a straight push costing at least --detour-gain times the least energy
    /// (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    detour_share: f64,
    /// How much that detour must pay (default 1.4).
    #[arg(long, allow_negative_numbers = true, default_value_t = pushwork::task::DETOUR_GAIN)]
    detour_gain: f64,
    /// With --scenes random: the share of scenes that are the task's own (the paper's) (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    named_share: f64,
    /// The start noise of those scenes, m and rad (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    named_noise: f64,
    /// The floor and masses of those scenes: drawn, or the scene's own (default drawn).
    #[arg(long, default_value = "drawn")]
    named_physics: String,
    /// Episodes have no budget until this fraction of training (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    budget_after: f64,
    /// Weight of the energy shaping of episodes with a budget: the energy a step wastes, priced
    /// by the budget's tightness (default 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    energy_shaping: f64,
    /// Fine-tune this policy file (its weights start the training; train with its --hidden and
    /// --observation) instead of a fresh policy.
    #[arg(long)]
    from: Option<PathBuf>,
    /// Train on this scene (a task config JSON of the task, e.g. a policy file's
    /// training.recipe.scene or a page's scene) in place of the task's own starts.
    #[arg(long)]
    scene: Option<PathBuf>,
}

impl TrainArgs {
    fn recipe(&self) -> Result<Recipe, Error> {
        let default_cost = if self.budget.is_some() { "none" } else { "pushing-running" };
        let budget = match self.budget {
            Some(j) => {
                let mut b = BudgetConfig::new(j, EnergyKind::parse(&self.budget_cost)?);
                b.shape_cost = self.budget_shape;
                b.start_joules = self.budget_from;
                if let Some(f) = self.budget_anneal {
                    b.anneal_fraction = f;
                }
                if let Some(m) = self.budget_max {
                    b.max_multiplier = m;
                }
                if let Some(g) = &self.budget_gains {
                    if g.len() != 3 {
                        return Err(pushwork::Error::invalid(
                            "budget-gains",
                            "must be three numbers: kp,ki,kd",
                        ));
                    }
                    (b.kp, b.ki, b.kd) = (g[0], g[1], g[2]);
                }
                Some(b)
            }
            None => None,
        };
        let recipe = Recipe {
            task: self.task.clone(),
            cost: CostVariant::parse(self.cost.as_deref().unwrap_or(default_cost))?,
            seed: self.seed,
            steps: self.steps,
            preset: self.preset.clone(),
            configuration: self.configuration,
            start_noise: self.start_noise,
            shaping: self.shaping,
            ppo: PpoOverrides {
                learning_rate: self.lr,
                num_envs: self.num_envs,
                num_steps: self.num_steps,
                minibatch_size: self.minibatch,
                update_epochs: self.epochs,
                ent_coef: self.ent_coef,
                gamma: self.gamma,
                gae_lambda: self.gae_lambda,
                clip_coef: self.clip,
                hidden: self.hidden.clone(),
                anneal_lr: self.no_anneal_lr.then_some(false),
            },
            budget,
            observation: self.observation.as_deref().map(ObservationFrame::parse).transpose()?,
            drive: self.drive.as_deref().map(DriveModel::parse).transpose()?,
            drawn_scenes: parse_scenes(&self.scenes)?,
            budget_rule: BudgetRule::parse(&self.budget_rule)?,
            over_budget_reward: self.over_budget_reward,
            approach_shaping: self.approach_shaping,
            behind_share: self.behind_share,
            detour_share: self.detour_share,
            detour_gain: self.detour_gain,
            named_share: self.named_share,
            named_noise: self.named_noise,
            named_physics: NamedPhysics::parse(&self.named_physics)?,
            budget_after: self.budget_after,
            energy_shaping: self.energy_shaping,
            scene: match &self.scene {
                Some(p) => Some(TaskConfig::from_json(&read_text(p, MAX_CONFIG_BYTES, "scene")?)?),
                None => None,
            },
            from: self.from.as_ref().map(|p| p.display().to_string()),
            threads: self.threads,
        };
        recipe.validate()?;
        Ok(recipe)
    }
}

#[derive(Subcommand)]
enum Command {
    /// Trains a policy with PPO; writes the policy JSON and a metrics CSV beside it.
    Train {
        #[command(flatten)]
        args: Box<TrainArgs>,
        /// Output policy file.
        #[arg(long)]
        out: PathBuf,
        /// Print the final statistics as JSON.
        #[arg(long)]
        json: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// The paper's grid: Figures 2 to 6, CSVs and a markdown report; then the lab's
    /// budget-conditioned policies over drawn scenes (Figure 7).
    Reproduce {
        /// A CI-sized budget that still exercises every path.
        #[arg(long)]
        quick: bool,
        /// Only the energy-budget cells (Figure 6) and their no-cost and pushing-running
        /// references, not the paper's whole grid.
        #[arg(long)]
        frontier_only: bool,
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// A word on the machine for the report's wall time, after its cores and load average
        /// (e.g. "shared with a CI run").
        #[arg(long)]
        note: Option<String>,
        /// Train nothing: rewrite `report.md` from the folder's `summary.csv` and `sessions.csv`
        /// (with the same --quick and --frontier-only as the grid that made them).
        #[arg(long)]
        report_only: bool,
        /// Train nothing: evaluate only the budget-conditioned policies over drawn scenes
        /// (`drawn_frontier.csv`, `fig7_drawn_frontier.svg`), then rewrite `report.md` from the
        /// folder's tables.
        #[arg(long, conflicts_with = "report_only")]
        drawn_only: bool,
        /// The folder of friction-aware.json and mass-aware.json, the policies of Figure 7
        /// (default: the repository's web/policies).
        #[arg(long)]
        aware_policies: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Evaluates a policy with greedy (or sampled) episodes.
    Eval {
        /// Policy file.
        #[arg(long)]
        policy: PathBuf,
        /// Episodes.
        #[arg(long, default_value_t = 30)]
        episodes: usize,
        /// Seed of the first episode.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Start noise of the episodes (m and rad).
        #[arg(long, allow_negative_numbers = true, default_value_t = START_NOISE)]
        start_noise: f64,
        /// Include the trajectories (with --json).
        #[arg(long)]
        trajectories: bool,
        /// Report the share of episodes within this energy budget (J; default: a budget policy's own).
        #[arg(long, allow_negative_numbers = true)]
        budget: Option<f64>,
        /// The energy the budget counts: pushing, exact or robot.
        #[arg(long, default_value = "pushing")]
        budget_cost: String,
        /// mu below the band line, in place of the task's.
        #[arg(long, allow_negative_numbers = true)]
        mu_below: Option<f64>,
        /// mu above the band line, in place of the task's.
        #[arg(long, allow_negative_numbers = true)]
        mu_above: Option<f64>,
        /// Box masses in kg, comma-separated in config order (e.g. 200,10).
        #[arg(long, allow_negative_numbers = true, value_delimiter = ',')]
        masses: Option<Vec<f64>>,
        /// The robot's drive: fetch or servo, in place of the policy's.
        #[arg(long)]
        drive: Option<String>,
        /// Run every episode in this start configuration (mass tasks; default: episode i runs
        /// configuration i mod count).
        #[arg(long)]
        configuration: Option<usize>,
        /// Scenes: task (the policy's own), random (drawn from the task's distribution, episode i
        /// with --scene-seed + i), or a named scene of the paper's (friction, mass-0 to mass-7,
        /// mass-near-0 to mass-near-3).
        #[arg(long, default_value = "task")]
        scenes: String,
        /// The seed of the first drawn scene (with --scenes random).
        #[arg(long, default_value_t = 0)]
        scene_seed: u64,
        /// The energy budget each episode is given: none, 90J, 1.3x (of its scene's least energy).
        #[arg(long, default_value = "none")]
        budget_rule: String,
        /// Time a scripted push of each box too (mass tasks), to report how often the policy
        /// pushes the quicker box.
        #[arg(long)]
        scripted: bool,
        /// Draw each action from the policy's distribution, as training does, instead of taking
        /// the most probable one (seeded by the episode's seed).
        #[arg(long)]
        sampled: bool,
        /// With --scenes random (friction): only scenes where a detour along the slippery band
        /// pays, a straight push costing at least this many times the least energy (e.g. 1.4).
        #[arg(long, allow_negative_numbers = true)]
        detour_gain: Option<f64>,
        /// Print the report as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Env speed against bare rapier, allocations per step, and a soak run.
    Bench {
        /// Task: friction, mass, or both.
        #[arg(long, default_value = "both")]
        task: String,
        /// Env steps to time per task.
        #[arg(long, default_value_t = 100_000)]
        steps: usize,
        /// Soak steps per task (random actions with resets; every step checked).
        #[arg(long, default_value_t = 1_000_000)]
        soak_steps: usize,
        /// Seed of the random actions.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Skip the PPO figures.
        #[arg(long)]
        skip_ppo: bool,
        /// Run only one side's loop (ours or bare) for --steps steps of --task, for a profiler.
        #[arg(long)]
        profile: Option<String>,
    },
}

/// `task` (the task's own starts) or `random` (scenes drawn from its distribution).
fn parse_scenes(name: &str) -> Result<bool, Error> {
    match name {
        "task" => Ok(false),
        "random" => Ok(true),
        _ => Err(Error::UnknownName { what: "scenes (task or random)", name: name.to_string() }),
    }
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench { task, steps, soak_steps, seed, json, skip_ppo, profile } => match profile {
            Some(side) => crate::bench::profile(&task, &side, steps, seed),
            None => crate::bench::bench(&task, steps, soak_steps, seed, json, skip_ppo),
        },
        Command::Train { args, out, json, quiet } => train_command(&args, &out, json, quiet),
        Command::Reproduce {
            quick,
            frontier_only,
            out,
            note,
            report_only,
            drawn_only,
            aware_policies,
            quiet,
        } => {
            let mut budget =
                if quick { pushwork::grid::Budget::quick() } else { pushwork::grid::Budget::full() };
            if frontier_only {
                budget = budget.frontier_only();
            }
            // The binary's own repository: where `cargo build` ran, whatever the working folder.
            let aware = aware_policies
                .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../web/policies"));
            let written = if report_only {
                pushwork::grid::rewrite_report(&budget, &out)
            } else if drawn_only {
                pushwork::grid::redraw_frontier(&budget, &out, &aware)
            } else {
                pushwork::grid::reproduce(&budget, &out, quiet, note.as_deref(), &aware)
            };
            written.map(|path| outln!("wrote {}", path.display()))
        }
        Command::Eval {
            policy,
            episodes,
            seed,
            start_noise,
            trajectories,
            budget,
            budget_cost,
            mu_below,
            mu_above,
            masses,
            drive,
            configuration,
            scenes,
            scene_seed,
            budget_rule,
            scripted,
            sampled,
            detour_gain,
            json,
        } => (|| {
            let kind = EnergyKind::parse(&budget_cost)?;
            let drive = drive.as_deref().map(DriveModel::parse).transpose()?;
            let scenes = match scenes.as_str() {
                "task" => EvalScenes::Task,
                "random" => EvalScenes::Random { seed: scene_seed },
                name => EvalScenes::Named { name: name.to_string() },
            };
            let opts = EvalOptions {
                episodes,
                seed,
                start_noise,
                trajectories,
                budget: budget.map(|joules| EnergyBudget { joules, energy: kind }),
                budget_rule: BudgetRule::parse(&budget_rule)?,
                edits: Edits { mu_below, mu_above, masses, drive, ..Default::default() },
                configuration,
                scenes,
                scripted,
                sampled,
                detour_gain,
            };
            eval_command(&policy, &opts, json)
        })(),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

fn train_command(args: &TrainArgs, out: &Path, as_json: bool, quiet: bool) -> Result<(), Error> {
    let started = Instant::now();
    let recipe = args.recipe()?;
    let total = recipe.steps;
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(total) };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} steps {per_sec} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(format!("{} {}", recipe.task, recipe.cost.name()));
    let (mut succ, mut energy) = (0.0, f64::NAN);
    let csv_path = out.with_extension("csv");
    let mut csv = String::from(UpdateStats::CSV_HEADER);
    csv.push('\n');
    let mut csv_error = None;
    let trainer = match &args.from {
        Some(p) => recipe.trainer_from(&PolicyFile::read(p)?)?,
        None => recipe.trainer()?,
    };
    let trained = recipe.run(trainer, recipe.command(&out.display().to_string()), |s| {
        if s.episodes > 0 {
            succ = s.success_rate;
            if s.success_energy.is_finite() {
                energy = s.success_energy;
            }
        }
        bar.set_position(s.global_step.min(total));
        bar.set_message(format!("success {succ:.2} energy {energy:.1} J"));
        csv.push_str(&s.csv_row());
        csv.push('\n');
        // The CSV is kept up to date while a long run trains (every 25 updates).
        if s.update % 25 == 0 && csv_error.is_none() {
            csv_error = write_atomically(&csv_path, csv.as_bytes()).err();
        }
    })?;
    bar.finish_and_clear();
    if let Some(e) = csv_error {
        return Err(e);
    }
    trained.file.write(out)?;
    write_atomically(&csv_path, csv.as_bytes())?;
    let secs = started.elapsed().as_secs_f64();
    let last = trained.history.last().cloned().unwrap_or_default();
    if as_json {
        outln!(
            "{}",
            json!({ "policy": out, "metrics": csv_path, "seconds": secs, "steps": last.global_step, "last_update": last })
        );
    } else {
        outln!(
            "wrote {} and {} ({} steps in {:.1} s, {:.0} steps/s)",
            out.display(),
            csv_path.display(),
            last.global_step,
            secs,
            last.global_step as f64 / secs
        );
    }
    Ok(())
}

fn eval_command(path: &Path, opts: &EvalOptions, as_json: bool) -> Result<(), Error> {
    let file = PolicyFile::read(path)?;
    let report = evaluate_file(&file, opts)?;
    if as_json {
        let text = serde_json::to_string(&report)
            .map_err(|e| Error::Parse { what: "evaluation report", message: e.to_string() })?;
        outln!("{text}");
        return Ok(());
    }
    outln!("{}: {} episodes, success {:.2}, mean energy of successes {:.1} J (exact work {:.1} J, robot {:.1} J), mean return {:.1}, mean steps {:.1}",
        report.task, report.episodes, report.success_rate, report.mean_energy, report.mean_exact_work, report.mean_robot_energy, report.mean_return, report.mean_steps);
    outln!(
        "energy over every episode: mean {:.1} J, 90th percentile {:.1} J",
        report.mean_energy_all,
        report.energy_p90
    );
    outln!(
        "least energy of the scenes: mean {:.1} J; successes spent {:.2}x it on average",
        report.mean_least_energy,
        report.mean_energy_ratio
    );
    if report.within_budget.is_finite() {
        match report.budget_energy {
            Some(kind) => outln!(
                "within the budget of {:.1} J ({} energy): {:.2} of episodes",
                report.budget,
                kind.name(),
                report.within_budget
            ),
            None => outln!("within their budgets: {:.2} of episodes", report.within_budget),
        }
        outln!("ended over budget: {:.2} of episodes", report.over_budget_rate);
    }
    if report.mean_rough_path.is_finite() {
        outln!("box path on the rougher band: {:.2} m on average over successes", report.mean_rough_path);
    }
    if !report.alpha.is_empty() {
        outln!(
            "alpha(tau): median {:.3}, per episode {:?}",
            report.median_alpha,
            report.alpha.iter().map(|a| (a * 1000.0).round() / 1000.0).collect::<Vec<_>>()
        );
    }
    for c in &report.configurations {
        outln!(
            "configuration {}: {} episodes, {} successes, heavy box pushed {} times",
            c.configuration,
            c.episodes,
            c.successes,
            c.heavy
        );
    }
    if !report.heavy_rate.is_nan() {
        outln!(
            "heavy box chosen in {:.2} of successful episodes, the lightest in {:.2}",
            report.heavy_rate,
            report.lighter_rate
        );
    }
    if report.quicker_rate.is_finite() {
        outln!(
            "the quicker box (by a scripted push) chosen in {:.2} of successes where one is",
            report.quicker_rate
        );
        let (rate, n) = report.quicker_where_heavier();
        if n > 0 {
            outln!("  where it is not the lightest (time and energy disagree): {rate:.2} of {n} successes");
            let (slower, _) = report.proven_slower_where_heavier();
            outln!(
                "  of these, {slower} took another box out in more steps than the script takes the quicker one \
                 (so at most {:.2} went to the quicker box, however the policy's pushes compare with the script's)",
                (n - slower) as f64 / n as f64
            );
        }
    }
    Ok(())
}
