//! The command line: `train`, `eval`, `reproduce` and `bench`, each a thin layer over the
//! library (the recipe, the evaluation, the grid, the benchmark).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pushwork::eval::{evaluate_file, EvalOptions};
use pushwork::io::fs::write_atomically;
use pushwork::io::PolicyFile;
use pushwork::rl::ppo::UpdateStats;
use pushwork::train::{PpoOverrides, Recipe, START_NOISE};
use pushwork::{CostVariant, Error};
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
    /// Cost variant: none, pushing-running, pushing-fixed, robot-running, exact-running.
    #[arg(long, default_value = "pushing-running")]
    cost: String,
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
    #[arg(long)]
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
    #[arg(long)]
    ent_coef: Option<f32>,
    /// Discount.
    #[arg(long)]
    gamma: Option<f32>,
    /// GAE lambda.
    #[arg(long)]
    gae_lambda: Option<f32>,
    /// Clip coefficient.
    #[arg(long)]
    clip: Option<f32>,
    /// Hidden widths, comma separated (e.g. 64,64).
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// Threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Start noise of the training episodes (m and rad).
    #[arg(long, default_value_t = START_NOISE)]
    start_noise: f64,
    /// Weight of the potential-based shaping term (default: 10 for friction, 30 for mass; 0 is the
    /// paper's reward exactly).
    #[arg(long)]
    shaping: Option<f64>,
    /// Train on one start configuration only (mass task: 0 to 7 are the layout's eight, higher
    /// ones further turns of the scene).
    #[arg(long)]
    configuration: Option<usize>,
}

impl TrainArgs {
    fn recipe(&self) -> Result<Recipe, Error> {
        let recipe = Recipe {
            task: self.task.clone(),
            cost: CostVariant::parse(&self.cost)?,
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
            },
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
    /// The paper's grid: Figures 2 to 5, CSVs and a markdown report.
    Reproduce {
        /// A CI-sized budget that still exercises every path.
        #[arg(long)]
        quick: bool,
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Evaluates a policy with greedy episodes.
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
        #[arg(long, default_value_t = START_NOISE)]
        start_noise: f64,
        /// Include the trajectories (with --json).
        #[arg(long)]
        trajectories: bool,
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
    },
}

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench { task, steps, soak_steps, seed, json, skip_ppo } => {
            crate::bench::bench(&task, steps, soak_steps, seed, json, skip_ppo)
        }
        Command::Train { args, out, json, quiet } => train_command(&args, &out, json, quiet),
        Command::Reproduce { quick, out, quiet } => {
            let budget = if quick { pushwork::grid::Budget::quick() } else { pushwork::grid::Budget::full() };
            pushwork::grid::reproduce(&budget, &out, quiet).map(|path| println!("wrote {}", path.display()))
        }
        Command::Eval { policy, episodes, seed, start_noise, trajectories, json } => {
            let opts = EvalOptions { episodes, seed, start_noise, trajectories };
            eval_command(&policy, &opts, json)
        }
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}

const CSV_HEADER: &str = "update,global_step,episodes,success_rate,success_energy,success_exact_work,mean_return,pg_loss,v_loss,entropy,approx_kl,clipfrac,explained_variance,learning_rate";

fn csv_row(s: &UpdateStats) -> String {
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        s.update,
        s.global_step,
        s.episodes,
        s.success_rate,
        s.success_energy,
        s.success_exact_work,
        s.mean_return,
        s.pg_loss,
        s.v_loss,
        s.entropy,
        s.approx_kl,
        s.clipfrac,
        s.explained_variance,
        s.learning_rate
    )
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
    let trained = recipe.train(recipe.command(&out.display().to_string()), |s| {
        if s.episodes > 0 {
            succ = s.success_rate;
            if s.success_energy.is_finite() {
                energy = s.success_energy;
            }
        }
        bar.set_position(s.global_step.min(total));
        bar.set_message(format!("success {succ:.2} energy {energy:.1} J"));
    })?;
    bar.finish_and_clear();
    trained.file.write(out)?;
    let csv_path = out.with_extension("csv");
    let mut csv = String::from(CSV_HEADER);
    csv.push('\n');
    for s in &trained.history {
        csv.push_str(&csv_row(s));
        csv.push('\n');
    }
    write_atomically(&csv_path, csv.as_bytes())?;
    let secs = started.elapsed().as_secs_f64();
    let last = trained.history.last().cloned().unwrap_or_default();
    if as_json {
        println!(
            "{}",
            json!({ "policy": out, "metrics": csv_path, "seconds": secs, "steps": last.global_step, "last_update": last })
        );
    } else {
        println!(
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
        println!("{text}");
        return Ok(());
    }
    println!("{}: {} episodes, success {:.2}, mean energy of successes {:.1} J (exact work {:.1} J, robot {:.1} J), mean return {:.1}",
        report.task, report.episodes, report.success_rate, report.mean_energy, report.mean_exact_work, report.mean_robot_energy, report.mean_return);
    if !report.alpha.is_empty() {
        println!(
            "alpha(tau): median {:.3}, per episode {:?}",
            report.median_alpha,
            report.alpha.iter().map(|a| (a * 1000.0).round() / 1000.0).collect::<Vec<_>>()
        );
    }
    for c in &report.configurations {
        println!(
            "configuration {}: {} episodes, {} successes, heavy box pushed {} times",
            c.configuration, c.episodes, c.successes, c.heavy
        );
    }
    if !report.heavy_rate.is_nan() {
        println!("heavy box chosen in {:.2} of successful episodes", report.heavy_rate);
    }
    Ok(())
}
