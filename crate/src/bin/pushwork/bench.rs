//! `pushwork bench`: env speed against a bare rapier world with the same bodies, allocations per
//! step (a counting global allocator), a soak run, and PPO throughput (collection, update,
//! inference, CartPole solved from scratch).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use pushwork::env::Env;
use pushwork::math::SeededRng;
use pushwork::rl::ppo::{PpoConfig, Trainer};
use pushwork::sim::{Action, BareWorld};
use pushwork::task::{CostVariant, SceneDistribution, TaskConfig};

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
    let mut rng = SeededRng::seed_from_u64(seed);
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
    let scene = cfg.scene();
    let (robot, boxes) = cfg.configuration(0)?;
    let mut rng = SeededRng::seed_from_u64(seed);
    let mut world = BareWorld::new(&scene, &robot, &boxes);
    let (mut allocs, mut plain) = (0u64, 0u64);
    let t = Instant::now();
    for k in 0..steps {
        if k % cfg.max_steps as usize == 0 {
            world = BareWorld::new(&scene, &robot, &boxes);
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

/// Drives a task with random actions and resets, checking every step (finite values, energies at
/// least 0, every body inside the room) and every episode (its energy closes: the steps' pushing
/// energies add up to the episode's); `drawn`: every episode in a scene drawn from the task's
/// distribution. Returns the violations and the episodes.
fn soak(task: &str, steps: usize, seed: u64, drawn: bool) -> Result<(u64, u64), pushwork::Error> {
    let mut cfg = TaskConfig::named(task)?;
    if drawn {
        cfg.layout = pushwork::task::Layout::Drawn { scenes: SceneDistribution::for_task(&cfg) };
    }
    let mut env = Env::new(cfg, CostVariant::PushingRunning)?;
    let mut rng = SeededRng::seed_from_u64(seed);
    env.reset(seed)?;
    let (mut bad, mut episodes, mut energy) = (0u64, 0u64, 0.0f64);
    for _ in 0..steps {
        let s = env.step((rng.next_u64() % 4) as i64)?;
        let i = s.info;
        energy += i.pushing_energy;
        let finite = s.obs.iter().all(|x| x.is_finite()) && s.reward.is_finite() && s.cost.is_finite();
        let energies = [i.pushing_energy, i.exact_work, i.robot_energy];
        let energy_ok = energies.iter().all(|e| e.is_finite() && *e >= 0.0);
        let done = s.terminated || s.truncated;
        let room = env.config().room;
        let inside = env.world().is_some_and(|w| {
            let within = |p: pushwork::math::DVec2| {
                p.x > room.x_min && p.x < room.x_max && p.y > room.y_min && p.y < room.y_max
            };
            within(w.robot_pose().0) && (0..w.box_count()).all(|k| within(w.box_pose(k).0))
        });
        if !(finite && energy_ok && inside) {
            bad += 1;
        }
        if done {
            let total = env.recorder().summary.pushing_energy;
            if (total - energy).abs() > 1e-9 * total.max(1.0) {
                bad += 1;
            }
            episodes += 1;
            energy = 0.0;
            env.reset(seed.wrapping_add(episodes))?;
        }
    }
    Ok((bad, episodes))
}

/// `pushwork bench --profile ours|bare`: runs only one side's loop of the comparison (`steps` env
/// steps of `task` under random actions, ours after a warm-up episode), for a profiler. The loops
/// are functions of their own (never inlined), so that `valgrind --tool=callgrind
/// --toggle-collect='*profile_loop_*'` counts exactly them.
pub fn profile(task: &str, side: &str, steps: usize, seed: u64) -> Result<(), pushwork::Error> {
    let t = Instant::now();
    match side {
        "ours" => {
            let mut env = Env::named(task, CostVariant::PushingRunning)?;
            let mut rng = SeededRng::seed_from_u64(seed);
            env.reset(seed)?;
            for _ in 0..env.config().max_steps {
                let s = env.step((rng.next_u64() % 4) as i64)?;
                if s.terminated || s.truncated {
                    break;
                }
            }
            env.reset(seed)?;
            profile_loop_ours(&mut env, &mut rng, steps, seed)?;
        }
        "bare" => {
            let cfg = TaskConfig::named(task)?;
            profile_loop_bare(&cfg, &mut SeededRng::seed_from_u64(seed), steps)?;
        }
        _ => {
            return Err(pushwork::Error::UnknownName {
                what: "profile side (ours or bare)",
                name: side.to_string(),
            })
        }
    }
    let secs = t.elapsed().as_secs_f64();
    outln!("{task} {side}: {steps} env steps in {secs:.3} s ({:.0} env steps/s)", steps as f64 / secs);
    Ok(())
}

#[inline(never)]
fn profile_loop_ours(
    env: &mut Env,
    rng: &mut SeededRng,
    steps: usize,
    seed: u64,
) -> Result<(), pushwork::Error> {
    let mut episode = 0u64;
    for _ in 0..steps {
        let s = env.step((rng.next_u64() % 4) as i64)?;
        if s.terminated || s.truncated {
            episode += 1;
            env.reset(seed.wrapping_add(episode))?;
        }
    }
    Ok(())
}

#[inline(never)]
fn profile_loop_bare(cfg: &TaskConfig, rng: &mut SeededRng, steps: usize) -> Result<(), pushwork::Error> {
    let scene = cfg.scene();
    let (robot, boxes) = cfg.configuration(0)?;
    let mut world = BareWorld::new(&scene, &robot, &boxes);
    for k in 0..steps {
        if k % cfg.max_steps as usize == 0 {
            world = BareWorld::new(&scene, &robot, &boxes);
        }
        let command = cfg.robot.command(Action::ALL[(rng.next_u64() % 4) as usize]);
        for _ in 0..cfg.substeps {
            world.substep(command);
        }
    }
    std::hint::black_box(world.robot_x());
    Ok(())
}

/// Alternating rounds of the speed comparison.
const ROUNDS: usize = 5;

fn best(xs: &[f64]) -> f64 {
    xs.iter().copied().fold(f64::INFINITY, f64::min)
}

pub fn bench(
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
        let (violations, episodes) = soak(t, soak_steps, seed + 100, false)?;
        let soak_secs = soak_start.elapsed().as_secs_f64();
        let drawn_start = Instant::now();
        let (drawn_violations, drawn_episodes) = soak(t, soak_steps, seed + 200, true)?;
        let drawn_secs = drawn_start.elapsed().as_secs_f64();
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
            "soak_drawn_scenes": { "steps": soak_steps, "episodes": drawn_episodes, "violations": drawn_violations, "seconds": drawn_secs },
        });
        if !as_json {
            outln!(
                "{t:>8}: {:>8.0} env steps/s | {:.2} us/substep ours, {:.2} us bare rapier: overhead x{:.3} (median of rounds x{:.3}) | {:.3} allocations/step ({:.3} in bare rapier)",
                steps_per_second,
                us_ours,
                us_bare,
                overhead,
                overhead_median,
                allocs as f64 / plain.max(1) as f64,
                bare_allocs
            );
            outln!("{t:>8}: soak {soak_steps} steps, {episodes} episodes, {violations} violations, {soak_secs:.1} s");
            outln!(
                "{t:>8}: soak over drawn scenes {soak_steps} steps, {drawn_episodes} episodes, {drawn_violations} violations, {drawn_secs:.1} s"
            );
        }
        report.insert(t.to_string(), entry);
    }
    let ppo = if skip_ppo { serde_json::Value::Null } else { bench_ppo(seed, as_json)? };
    if as_json {
        let out = json!({ "tasks": report, "overhead": worst, "steps": steps, "seed": seed, "ppo": ppo });
        outln!("{out}");
    }
    Ok(())
}

/// A dated reference, not measured by this command (it runs no Python): CleanRL's `ppo.py`
/// (`--env-id CartPole-v1`, PyTorch on one thread) ran at about 5,000 env steps/s on a 2-core
/// x86-64 machine in December 2026. The bench prints it beside our CartPole figure, labelled so.
const CLEANRL_CARTPOLE_REFERENCE: f64 = 5000.0;
const CLEANRL_CARTPOLE_REFERENCE_WHEN: &str = "CleanRL ppo.py, PyTorch 1 thread, 2-core x86-64, 2026-12";

/// PPO figures: collection and update throughput on the friction task (one thread), CartPole
/// solved from scratch on the full 200k budget over three seeds, and single-observation inference.
fn bench_ppo(seed: u64, as_json: bool) -> Result<serde_json::Value, pushwork::Error> {
    let (collect_sps, learn_sps, overall, policy) = bench_friction_training(seed)?;
    let infer_us = bench_inference(&policy);
    let cartpole = (1..=3u64).map(|s| bench_cartpole(s, as_json)).collect::<Result<Vec<_>, _>>()?;
    if !as_json {
        outln!("ppo friction (1 thread): collection {collect_sps:.0} steps/s, update {learn_sps:.0} steps/s, overall {overall:.0} steps/s");
        outln!("policy inference (8-64-64-4, one observation): {infer_us:.3} us");
    }
    Ok(json!({
        "friction_collect_steps_per_second": collect_sps,
        "friction_update_steps_per_second": learn_sps,
        "friction_training_steps_per_second": overall,
        "inference_us": infer_us,
        "cartpole": cartpole,
        "cleanrl_cartpole_reference": {
            "steps_per_second": CLEANRL_CARTPOLE_REFERENCE,
            "measured": CLEANRL_CARTPOLE_REFERENCE_WHEN,
        },
    }))
}

/// Five PPO updates on the friction task, one thread: collection, update and overall samples per
/// second, and the policy they left.
fn bench_friction_training(seed: u64) -> Result<(f64, f64, f64, pushwork::rl::Policy), pushwork::Error> {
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
    let n = updates as f64 * batch;
    Ok((n / collect, n / learn, n / (collect + learn), trainer.policy().clone()))
}

/// Microseconds per single-observation greedy action.
fn bench_inference(policy: &pushwork::rl::Policy) -> f64 {
    let mut scratch = pushwork::rl::PolicyScratch::default();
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
    t.elapsed().as_secs_f64() * 1e6 / calls as f64
}

/// CartPole, the reference problem: 200k steps from scratch, one thread, seed `s`.
fn bench_cartpole(s: u64, as_json: bool) -> Result<serde_json::Value, pushwork::Error> {
    use pushwork::env::CartPole;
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
    if !as_json {
        let sps = 200_000.0 / secs;
        outln!("cartpole seed {s}: mean of the last 20 episodes {last20:.1}, reached 475 at {solved:?} steps, {sps:.0} steps/s (x{:.1} the dated reference of {CLEANRL_CARTPOLE_REFERENCE} steps/s, not this run: {CLEANRL_CARTPOLE_REFERENCE_WHEN})", sps / CLEANRL_CARTPOLE_REFERENCE);
    }
    Ok(json!({ "seed": s, "solved_at": solved, "last20": last20, "steps_per_second": 200_000.0 / secs }))
}
