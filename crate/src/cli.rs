//! The native CLI: `pushwork bench` (and, later, train, eval, reproduce).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use pushwork::env::EnvRng;
use pushwork::eval::{evaluate, EvalOptions, EvalReport};
use pushwork::physics::BareWorld;
use pushwork::policy_file::PolicyFile;
use pushwork::ppo::{PpoConfig, Trainer, UpdateStats};
use pushwork::{Action, CostVariant, Env, TaskConfig};
use rand_xoshiro::rand_core::{Rng, SeedableRng};
use serde_json::json;

/// Counts heap allocations, so that the bench can report allocations per step.
pub struct CountingAllocator;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

fn allocations() -> u64 {
    ALLOCATIONS.load(Ordering::Relaxed)
}

#[derive(Parser)]
#[command(name = "pushwork", version, about = "Physics-aware box pushing: engine, benchmarks and (soon) PPO")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Hyperparameters and task options of a training run (unset flags keep the preset's value).
#[derive(Args, Clone, Debug)]
pub struct TrainArgs {
    /// Task: friction or mass.
    #[arg(long)]
    pub task: String,
    /// Cost variant: none, pushing-running, pushing-fixed, robot-running, exact-running.
    #[arg(long, default_value = "pushing-running")]
    pub cost: String,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Environment steps.
    #[arg(long, default_value_t = 1_000_000)]
    pub steps: u64,
    /// Hyperparameter preset: default or paper.
    #[arg(long, default_value = "default")]
    pub preset: String,
    /// Learning rate.
    #[arg(long)]
    pub lr: Option<f32>,
    /// Parallel envs.
    #[arg(long)]
    pub num_envs: Option<usize>,
    /// Steps per env per rollout.
    #[arg(long)]
    pub num_steps: Option<usize>,
    /// Minibatch size.
    #[arg(long)]
    pub minibatch: Option<usize>,
    /// Epochs per update.
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Entropy coefficient (default: the preset's, 0.01; 0.001 for the mass task).
    #[arg(long)]
    pub ent_coef: Option<f32>,
    /// Discount.
    #[arg(long)]
    pub gamma: Option<f32>,
    /// GAE lambda.
    #[arg(long)]
    pub gae_lambda: Option<f32>,
    /// Clip coefficient.
    #[arg(long)]
    pub clip: Option<f32>,
    /// Hidden widths, comma separated (e.g. 64,64).
    #[arg(long, value_delimiter = ',')]
    pub hidden: Option<Vec<usize>>,
    /// Threads (0: all cores). Results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Start noise of the training episodes (m and rad).
    #[arg(long, default_value_t = 0.0)]
    pub start_noise: f64,
    /// Weight of the potential-based shaping term (0: the paper's reward exactly).
    #[arg(long, default_value_t = 0.0)]
    pub shaping: f64,
    /// Train on one start configuration only (mass task: 0 to 7 are FACTS' eight, higher ones
    /// further turns of the scene).
    #[arg(long)]
    pub configuration: Option<usize>,
}

impl TrainArgs {
    /// The PPO config and the task config these flags describe.
    pub fn configs(&self) -> Result<(PpoConfig, TaskConfig, CostVariant), pushwork::Error> {
        let mut c = PpoConfig::preset(&self.preset)?;
        c.total_steps = self.steps;
        c.threads = self.threads;
        macro_rules! set {
            ($field:ident, $flag:ident) => {
                if let Some(v) = self.$flag.clone() {
                    c.$field = v;
                }
            };
        }
        set!(learning_rate, lr);
        set!(num_envs, num_envs);
        set!(num_steps, num_steps);
        set!(minibatch_size, minibatch);
        set!(update_epochs, epochs);
        set!(ent_coef, ent_coef);
        if self.ent_coef.is_none() && self.task == "mass" && self.preset == "default" {
            // The mass task's reward is sparse (0 until success): a 0.01 bonus keeps its policy
            // near uniform (entropy 1.19 of 1.39 after 300k steps, greedy success 0.23), 0.001
            // lets it converge (entropy 0.08, greedy success 1.00).
            c.ent_coef = MASS_ENT_COEF;
        }
        set!(gamma, gamma);
        set!(gae_lambda, gae_lambda);
        set!(clip_coef, clip);
        set!(hidden, hidden);
        c.validate()?;
        let mut task = TaskConfig::named(&self.task)?;
        if let Some(k) = self.configuration {
            task = task.only_configuration(k)?;
        }
        task.start_noise = self.start_noise;
        task.shaping = self.shaping;
        task.validate()?;
        Ok((c, task, CostVariant::parse(&self.cost)?))
    }
}

/// The default entropy coefficient of the mass task.
pub const MASS_ENT_COEF: f32 = 0.001;

#[derive(Subcommand)]
enum Command {
    /// Trains a policy with PPO; writes the policy JSON and a metrics CSV beside it.
    Train {
        #[command(flatten)]
        args: Box<TrainArgs>,
        /// Output policy file.
        #[arg(long)]
        out: std::path::PathBuf,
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
        out: std::path::PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Evaluates a policy with greedy episodes.
    Eval {
        /// Policy file.
        #[arg(long)]
        policy: std::path::PathBuf,
        /// Episodes.
        #[arg(long, default_value_t = 30)]
        episodes: usize,
        /// Seed of the first episode.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Start noise of the episodes (m and rad).
        #[arg(long, default_value_t = 0.05)]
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

pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench { task, steps, soak_steps, seed, json, skip_ppo } => {
            bench(&task, steps, soak_steps, seed, json, skip_ppo)
        }
        Command::Train { args, out, json, quiet } => train_command(&args, &out, json, quiet),
        Command::Reproduce { quick, out, quiet } => {
            let budget =
                if quick { crate::reproduce::Budget::quick() } else { crate::reproduce::Budget::full() };
            crate::reproduce::reproduce(&budget, &out, quiet).map(|path| println!("wrote {}", path.display()))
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

fn tasks(task: &str) -> Result<Vec<&'static str>, pushwork::Error> {
    match task {
        "both" => Ok(vec!["friction", "mass"]),
        "friction" => Ok(vec!["friction"]),
        "mass" => Ok(vec!["mass"]),
        _ => Err(pushwork::Error::UnknownName { what: "task", name: task.to_string() }),
    }
}

/// Times `steps` env steps under random actions; returns (seconds, allocations in steps that did
/// not reset, steps that did not reset).
fn time_env(task: &str, steps: usize, seed: u64) -> Result<(f64, u64, u64), pushwork::Error> {
    let mut env = Env::named(task, CostVariant::PushingRunning)?;
    let mut rng = EnvRng::seed_from_u64(seed);
    env.reset(seed)?;
    // Warm up one episode, so that buffers reach their size.
    for _ in 0..env.config().max_steps {
        let s = env.step((rng.next_u64() % 4) as i64)?;
        if s.terminated || s.truncated {
            break;
        }
    }
    env.reset(seed)?;
    let (mut allocs, mut plain_steps, mut episode) = (0u64, 0u64, 0u64);
    let t = Instant::now();
    for _ in 0..steps {
        let a = (rng.next_u64() % 4) as i64;
        let before = allocations();
        let s = env.step(a)?;
        let done = s.terminated || s.truncated;
        allocs += allocations() - before;
        plain_steps += 1;
        if done {
            episode += 1;
            env.reset(seed.wrapping_add(episode))?;
        }
    }
    Ok((t.elapsed().as_secs_f64(), allocs, plain_steps))
}

/// Times the same number of substeps in a bare rapier world.
fn time_bare(task: &str, steps: usize, seed: u64) -> Result<(f64, f64), pushwork::Error> {
    let cfg = TaskConfig::named(task)?;
    let mut rng = EnvRng::seed_from_u64(seed);
    let mut world = BareWorld::new(&cfg);
    let (mut allocs, mut plain) = (0u64, 0u64);
    let t = Instant::now();
    for k in 0..steps {
        if k % cfg.max_steps as usize == 0 {
            world = BareWorld::new(&cfg);
        }
        let action = Action::ALL[(rng.next_u64() % 4) as usize];
        let command = cfg.robot.command(action);
        let before = allocations();
        for _ in 0..cfg.substeps {
            world.substep(command);
        }
        allocs += allocations() - before;
        plain += 1;
    }
    std::hint::black_box(world.robot_x());
    Ok((t.elapsed().as_secs_f64(), allocs as f64 / plain as f64))
}

/// Drives a task with random actions and resets, checking every step; returns the violations.
fn soak(task: &str, steps: usize, seed: u64) -> Result<(u64, u64), pushwork::Error> {
    let mut env = Env::named(task, CostVariant::PushingRunning)?;
    let room = env.config().room;
    let mut rng = EnvRng::seed_from_u64(seed);
    env.reset(seed)?;
    let (mut bad, mut episodes) = (0u64, 0u64);
    for _ in 0..steps {
        let s = env.step((rng.next_u64() % 4) as i64)?;
        let i = s.info;
        let finite = s.obs.iter().all(|x| x.is_finite()) && s.reward.is_finite() && s.cost.is_finite();
        let energies = [i.pushing_energy, i.exact_work, i.robot_energy];
        let energy_ok = energies.iter().all(|e| e.is_finite() && *e >= 0.0);
        let inside = (0..s.obs.len() / 4).all(|k| {
            let (x, y) = (s.obs[4 * k] as f64, s.obs[4 * k + 1] as f64);
            x > room.x_min && x < room.x_max && y > room.y_min && y < room.y_max
        });
        if !(finite && energy_ok && inside) {
            bad += 1;
        }
        if s.terminated || s.truncated {
            episodes += 1;
            env.reset(seed.wrapping_add(episodes))?;
        }
    }
    Ok((bad, episodes))
}

/// Alternating rounds of the speed comparison.
const ROUNDS: usize = 5;

fn best(xs: &[f64]) -> f64 {
    xs.iter().copied().fold(f64::INFINITY, f64::min)
}

fn bench(
    task: &str,
    steps: usize,
    soak_steps: usize,
    seed: u64,
    as_json: bool,
    skip_ppo: bool,
) -> Result<(), pushwork::Error> {
    let mut report = serde_json::Map::new();
    let mut worst: f64 = 0.0;
    for t in tasks(task)? {
        let cfg = TaskConfig::named(t)?;
        let substeps = cfg.substeps as f64;
        // Alternate rounds of ours and bare rapier, so that both see the same machine noise; the
        // figures are the best round of each (noise only ever adds time), the ratio theirs.
        let per_round = (steps / ROUNDS).max(1);
        let (mut ours, mut bares, mut ratios) = (vec![], vec![], vec![]);
        let (mut allocs, mut plain, mut bare_allocs) = (0u64, 0u64, 0.0);
        for r in 0..ROUNDS {
            let (secs, a, p) = time_env(t, per_round, seed + r as u64)?;
            let (bare, ba) = time_bare(t, per_round, seed + r as u64)?;
            allocs += a;
            plain += p;
            bare_allocs += ba / ROUNDS as f64;
            ours.push(secs * 1e6 / (per_round as f64 * substeps));
            bares.push(bare * 1e6 / (per_round as f64 * substeps));
            ratios.push(ours[r] / bares[r]);
        }
        let (us_ours, us_bare) = (best(&ours), best(&bares));
        let overhead = us_ours / us_bare;
        let overhead_median = pushwork::eval::median(&ratios);
        let secs = us_ours * substeps * 1e-6;
        let steps_per_second = 1.0 / secs;
        worst = worst.max(overhead);
        let soak_start = Instant::now();
        let (violations, episodes) = soak(t, soak_steps, seed + 100)?;
        let soak_secs = soak_start.elapsed().as_secs_f64();
        let entry = json!({
            "env_steps_per_second": steps_per_second,
            "rounds": ROUNDS,
            "overhead_median_of_rounds": overhead_median,
            "us_per_substep": us_ours,
            "bare_rapier_us_per_substep": us_bare,
            "overhead": overhead,
            "substeps_per_step": cfg.substeps,
            "allocations_per_step": allocs as f64 / plain.max(1) as f64,
            "bare_rapier_allocations_per_step": bare_allocs,
            "soak": { "steps": soak_steps, "episodes": episodes, "violations": violations, "seconds": soak_secs },
        });
        if !as_json {
            println!(
                "{t:>8}: {:>8.0} env steps/s | {:.2} us/substep ours, {:.2} us bare rapier: overhead x{:.3} (median of rounds x{:.3}) | {:.3} allocations/step ({:.3} in bare rapier)",
                steps_per_second,
                us_ours,
                us_bare,
                overhead,
                overhead_median,
                allocs as f64 / plain.max(1) as f64,
                bare_allocs
            );
            println!("{t:>8}: soak {soak_steps} steps, {episodes} episodes, {violations} violations, {soak_secs:.1} s");
        }
        report.insert(t.to_string(), entry);
    }
    let ppo = if skip_ppo { serde_json::Value::Null } else { bench_ppo(seed, as_json)? };
    if as_json {
        let out = json!({ "tasks": report, "overhead": worst, "steps": steps, "seed": seed, "ppo": ppo });
        println!("{out}");
    }
    Ok(())
}

/// CleanRL's ppo.py on CartPole-v1 on one core of this machine (FACTS): about 5,000 steps/s.
const CLEANRL_CARTPOLE_STEPS_PER_SECOND: f64 = 5000.0;

/// PPO figures: collection and update throughput on the friction task (one thread), CartPole
/// solved from scratch on the full 200k budget over three seeds, and single-observation inference.
fn bench_ppo(seed: u64, as_json: bool) -> Result<serde_json::Value, pushwork::Error> {
    use pushwork::cartpole::CartPole;
    let cfg = PpoConfig { threads: 1, ..PpoConfig::default() };
    let envs = (0..cfg.num_envs)
        .map(|_| Env::named("friction", CostVariant::PushingRunning))
        .collect::<Result<Vec<_>, _>>()?;
    let batch = cfg.batch_size() as f64;
    let mut trainer = Trainer::new(envs, cfg, seed)?;
    let (mut collect, mut learn) = (0.0, 0.0);
    let updates = 5;
    for _ in 0..updates {
        let t = Instant::now();
        trainer.collect()?;
        collect += t.elapsed().as_secs_f64();
        let t = Instant::now();
        trainer.learn()?;
        learn += t.elapsed().as_secs_f64();
    }
    let collect_sps = updates as f64 * batch / collect;
    let learn_sps = updates as f64 * batch / learn;
    let overall = updates as f64 * batch / (collect + learn);
    // Inference.
    let policy = trainer.policy().clone();
    let mut scratch = pushwork::ppo::PolicyScratch::default();
    let obs = [-1.8f32, -0.4, 1.0, 0.0, -1.2, -0.4, 1.0, 0.0];
    let calls = 200_000;
    let t = Instant::now();
    let mut acc = 0usize;
    for k in 0..calls {
        let mut o = obs;
        o[0] += (k % 7) as f32 * 1e-3;
        acc += policy.act_greedy(std::hint::black_box(&o), &mut scratch);
    }
    std::hint::black_box(acc);
    let infer_us = t.elapsed().as_secs_f64() * 1e6 / calls as f64;
    // CartPole, the reference problem: 200k steps, three seeds, one thread.
    let mut cartpole = vec![];
    for s in 1..=3u64 {
        let cfg = PpoConfig {
            num_envs: 4,
            num_steps: 128,
            total_steps: 200_000,
            learning_rate: 2.5e-4,
            minibatch_size: 128,
            update_epochs: 4,
            threads: 1,
            ..PpoConfig::default()
        };
        let envs = (0..4).map(|_| CartPole::new()).collect();
        let mut t = Trainer::new(envs, cfg, s)?;
        let mut returns: Vec<f64> = vec![];
        let mut solved = None;
        let start = Instant::now();
        while !t.done() {
            let st = t.update()?;
            returns.extend(t.finished_episodes().map(|e| e.episode_return));
            let n = returns.len();
            if solved.is_none() && n >= 20 && returns[n - 20..].iter().sum::<f64>() / 20.0 >= 475.0 {
                solved = Some(st.global_step);
            }
        }
        let secs = start.elapsed().as_secs_f64();
        let n = returns.len();
        let last20 = returns[n.saturating_sub(20)..].iter().sum::<f64>() / 20f64.min(n as f64).max(1.0);
        cartpole.push(
            json!({ "seed": s, "solved_at": solved, "last20": last20, "steps_per_second": 200_000.0 / secs }),
        );
        if !as_json {
            println!("cartpole seed {s}: mean of the last 20 episodes {last20:.1}, reached 475 at {solved:?} steps, {:.0} steps/s (x{:.1} CleanRL's {CLEANRL_CARTPOLE_STEPS_PER_SECOND})", 200_000.0 / secs, 200_000.0 / secs / CLEANRL_CARTPOLE_STEPS_PER_SECOND);
        }
    }
    if !as_json {
        println!("ppo friction (1 thread): collection {collect_sps:.0} steps/s, update {learn_sps:.0} steps/s, overall {overall:.0} steps/s");
        println!("policy inference (8-64-64-4, one observation): {infer_us:.3} us");
    }
    Ok(json!({
        "friction_collect_steps_per_second": collect_sps,
        "friction_update_steps_per_second": learn_sps,
        "friction_training_steps_per_second": overall,
        "inference_us": infer_us,
        "cartpole": cartpole,
        "cleanrl_cartpole_steps_per_second": CLEANRL_CARTPOLE_STEPS_PER_SECOND,
    }))
}

/// The command line as typed, for the policy file.
fn command_line() -> String {
    let args: Vec<String> = std::env::args().collect();
    let quote = |a: &String| {
        if a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=,".contains(c)) {
            a.clone()
        } else {
            format!("'{}'", a.replace('\'', "'\\''"))
        }
    };
    let mut parts: Vec<String> = args.iter().map(quote).collect();
    if let Some(first) = parts.first_mut() {
        *first = "pushwork".into();
    }
    parts.join(" ")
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

/// Trains with a progress bar (unless `quiet`); returns the policy file and the per-update stats.
pub fn train(
    args: &TrainArgs,
    command: String,
    quiet: bool,
) -> Result<(PolicyFile, Vec<UpdateStats>), pushwork::Error> {
    let (_, task, _) = args.configs()?;
    train_with_task(args, task, command, quiet)
}

/// Trains on a given task config (the flags' start noise and shaping are applied to it).
pub fn train_with_task(
    args: &TrainArgs,
    mut task: TaskConfig,
    command: String,
    quiet: bool,
) -> Result<(PolicyFile, Vec<UpdateStats>), pushwork::Error> {
    let (ppo, _, cost) = args.configs()?;
    task.start_noise = args.start_noise;
    task.shaping = args.shaping;
    task.validate()?;
    let envs = (0..ppo.num_envs).map(|_| Env::new(task.clone(), cost)).collect::<Result<Vec<_>, _>>()?;
    let total = ppo.total_steps;
    let mut trainer = Trainer::new(envs, ppo, args.seed)?;
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(total) };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} steps {per_sec} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(format!("{} {}", task.name, cost.name()));
    let mut history = Vec::new();
    let (mut succ, mut energy) = (0.0, f64::NAN);
    while !trainer.done() {
        let s = trainer.update()?;
        if s.episodes > 0 {
            succ = s.success_rate;
            if s.success_energy.is_finite() {
                energy = s.success_energy;
            }
        }
        bar.set_position(s.global_step.min(total));
        bar.set_message(format!("success {:.2} energy {:.1} J", succ, energy));
        history.push(s);
    }
    bar.finish_and_clear();
    Ok((PolicyFile::from_trainer(&trainer, &task, cost, command), history))
}

fn train_command(
    args: &TrainArgs,
    out: &std::path::Path,
    as_json: bool,
    quiet: bool,
) -> Result<(), pushwork::Error> {
    let started = Instant::now();
    let (file, history) = train(args, command_line(), quiet)?;
    let io = |e: std::io::Error| pushwork::Error::Parse { what: "output file", message: e.to_string() };
    file.write(out).map_err(io)?;
    let csv_path = out.with_extension("csv");
    let mut csv = String::from(CSV_HEADER);
    csv.push('\n');
    for s in &history {
        csv.push_str(&csv_row(s));
        csv.push('\n');
    }
    pushwork::policy_file::write_atomically(&csv_path, csv.as_bytes()).map_err(io)?;
    let secs = started.elapsed().as_secs_f64();
    let last = history.last().cloned().unwrap_or_default();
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

fn read_policy(path: &std::path::Path) -> Result<PolicyFile, pushwork::Error> {
    let meta = std::fs::metadata(path).map_err(|e| pushwork::Error::Parse {
        what: "policy",
        message: format!("{}: {e}", path.display()),
    })?;
    if meta.len() > pushwork::policy_file::MAX_POLICY_BYTES as u64 {
        return Err(pushwork::Error::Parse {
            what: "policy",
            message: format!("{} bytes, above the limit", meta.len()),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| pushwork::Error::Parse {
        what: "policy",
        message: format!("{}: {e}", path.display()),
    })?;
    PolicyFile::from_json(&text)
}

/// Evaluates a policy file on its own task.
pub fn eval_file(file: &PolicyFile, opts: &EvalOptions) -> Result<EvalReport, pushwork::Error> {
    let task = file
        .task_config
        .clone()
        .ok_or_else(|| pushwork::Error::invalid("task_config", "is missing: not a pushing-task policy"))?;
    let cost = file.cost.unwrap_or(CostVariant::None);
    evaluate(&file.policy, &task, cost, opts)
}

fn eval_command(path: &std::path::Path, opts: &EvalOptions, as_json: bool) -> Result<(), pushwork::Error> {
    let file = read_policy(path)?;
    let report = eval_file(&file, opts)?;
    if as_json {
        println!("{}", serde_json::to_string(&report).unwrap_or_default());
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
