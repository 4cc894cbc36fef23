//! The native CLI: `pushwork bench` (and, later, train, eval, reproduce).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use clap::{Parser, Subcommand};
use pushwork::env::EnvRng;
use pushwork::physics::BareWorld;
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

#[derive(Subcommand)]
enum Command {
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
    },
}

pub fn main() -> i32 {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Bench { task, steps, soak_steps, seed, json } => bench(&task, steps, soak_steps, seed, json),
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

fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn bench(
    task: &str,
    steps: usize,
    soak_steps: usize,
    seed: u64,
    as_json: bool,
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
        let overhead_median = median(&mut ratios);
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
    if as_json {
        let out = json!({ "tasks": report, "overhead": worst, "steps": steps, "seed": seed });
        println!("{out}");
    }
    Ok(())
}
