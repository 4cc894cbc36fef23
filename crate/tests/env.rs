//! The env contract: reset/step, reward rules, termination, metrics, errors, determinism, the
//! vectorised env, and a short soak.
#![cfg(not(target_arch = "wasm32"))]

use pushwork::env::{rollout_digest, RewardCase};
use pushwork::env::{Env, VecEnv};
use pushwork::math::DVec2;
use pushwork::math::SeededRng as EnvRng;
use pushwork::sim::Action;
use pushwork::task::CostVariant;
use pushwork::task::{Layout, TaskConfig};
use pushwork::Error;

use rand_xoshiro::rand_core::{Rng, SeedableRng};

/// Golden digests of `rollout_digest(task, pushing-running, 7, 3000)`. They pin the simulation bit
/// for bit: the wasm build must reproduce them (crate/tests/wasm.rs). A change of physics or
/// reward that alters them is deliberate and updates them here.
const GOLDEN_FRICTION: u64 = 0xf266_5cf1_97d5_85b1;
const GOLDEN_MASS: u64 = 0x19a9_6dd3_aa16_90bd;

#[test]
fn sizes_and_layout_of_the_observation() {
    let mut f = Env::named("friction", CostVariant::PushingRunning).unwrap();
    assert_eq!((f.observation_size(), f.action_count()), (8, 4));
    let obs = f.reset(1).unwrap().to_vec();
    let expect = [-1.8f32, -0.4, 1.0, 0.0, -1.2, -0.4, 1.0, 0.0];
    for (a, b) in obs.iter().zip(expect) {
        assert!((a - b).abs() < 1e-6, "{obs:?}");
    }
    let mut m = Env::named("mass", CostVariant::PushingRunning).unwrap();
    assert_eq!(m.observation_size(), 12);
    // Configuration 1 swaps the boxes: the light box (slot 1) starts below.
    let obs = m.reset_with(1, Some(1)).unwrap();
    assert!((obs[5] + 0.7).abs() < 1e-6 && (obs[9] - 0.7).abs() < 1e-6, "{obs:?}");
    let obs = m.reset_with(1, Some(0)).unwrap();
    assert!((obs[5] - 0.7).abs() < 1e-6 && (obs[9] + 0.7).abs() < 1e-6, "{obs:?}");
}

#[test]
fn bad_calls_return_errors_and_leave_the_env_usable() {
    let mut env = Env::named("friction", CostVariant::None).unwrap();
    assert_eq!(env.step(0).unwrap_err(), Error::NotReset);
    env.reset(3).unwrap();
    for a in [4, -1, i64::MAX] {
        assert!(matches!(env.step(a), Err(Error::ActionOutOfRange { .. })));
    }
    env.step(0).unwrap();
    assert!(matches!(env.reset_with(0, Some(1)), Err(Error::InvalidConfig { .. })));
    assert!(matches!(Env::named("stairs", CostVariant::None), Err(Error::UnknownName { .. })));
    let mut cfg = TaskConfig::friction();
    cfg.max_steps = 2;
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    assert!(!env.step(3).unwrap().truncated);
    let s = env.step(3).unwrap();
    assert!(s.truncated && !s.terminated);
    assert_eq!(env.step(3).unwrap_err(), Error::EpisodeOver);
    env.reset(0).unwrap();
    assert!(env.step(3).is_ok(), "usable again after reset");
    let mut bad = *env.normaliser();
    bad.variant = CostVariant::ExactRunning;
    assert!(env.set_normaliser(bad).is_err());
}

#[test]
fn friction_task_reward_cases() {
    let mut env = Env::named("friction", CostVariant::None).unwrap();
    env.reset(0).unwrap();
    // Far from the box, turning: idle.
    let s = env.step(Action::TurnLeft as i64).unwrap();
    assert_eq!((s.reward, s.info.case, s.cost), (-1.0, RewardCase::Idle, 1.0));
    // Drive into the box: a pushing step earns r_p c(t) = -0.5 without physical cost.
    env.reset(0).unwrap();
    let mut first_push = None;
    for k in 0..20 {
        let s = env.step(0).unwrap();
        if s.info.pushing {
            assert_eq!((s.reward, s.info.case), (-0.5, RewardCase::Push));
            first_push.get_or_insert(k);
        }
    }
    assert!(first_push.is_some_and(|k| k < 10), "{first_push:?}");
    // The box in the goal region: success, +10, terminated.
    env.world_mut().unwrap().place_box(0, DVec2::new(1.8, 1.0), 0.0);
    let s = env.step(3).unwrap();
    assert!(s.terminated && s.info.success);
    assert_eq!((s.reward, s.info.case), (10.0, RewardCase::Success));
}

#[test]
fn cost_weights_the_pushing_reward() {
    let mut env = Env::named("friction", CostVariant::PushingRunning).unwrap();
    env.reset(0).unwrap();
    let mut saw = 0;
    for _ in 0..30 {
        let s = env.step(0).unwrap();
        assert!((0.0..=1.0).contains(&s.cost));
        if s.info.case == RewardCase::Push {
            assert!((s.reward - (-0.5 * s.cost)).abs() < 1e-12);
            saw += 1;
        }
        assert!(s.info.pushing_energy >= 0.0 && s.info.exact_work >= 0.0 && s.info.robot_energy >= 0.0);
    }
    assert!(saw > 10);
    assert!(env.normaliser().step.count == 30 && env.normaliser().step.max > 0.0);
}

/// Resting against the box, or wiggling it by micrometres, is not pushing: such steps get the idle
/// reward, else "pushing" at E(t) ~ 0 would be free for ever under running bounds.
#[test]
fn touching_without_moving_the_box_is_not_pushing() {
    // Drive into the box, then turn left and right in place against it (the policy that found
    // the loophole did exactly this).
    let actions: Vec<i64> = (0..12).map(|_| 0).chain((0..40).map(|k| 1 + (k / 2) % 2)).collect();
    let run = |min_push_travel: f64| {
        let mut cfg = TaskConfig::friction();
        cfg.min_push_travel = min_push_travel;
        let mut env = Env::new(cfg, CostVariant::PushingRunning).unwrap();
        env.reset(0).unwrap();
        actions.iter().map(|&a| env.step(a).unwrap().info).collect::<Vec<_>>()
    };
    let (touch, push) = (run(0.0), run(0.005));
    let mut rests = 0;
    for (t, p) in touch.iter().zip(&push) {
        // Same physics either way; only the reward case differs.
        assert_eq!(t.pushing_energy, p.pushing_energy);
        assert!(!p.pushing || t.pushing, "a push is a touch");
        if t.pushing && !p.pushing {
            rests += 1;
            // Travel (spin included) under 5 mm, so E(t) = mu m g travel under mu_max m g 0.005.
            assert!(p.pushing_energy < 0.8 * 10.0 * 9.8 * 0.005, "{}", p.pushing_energy);
            assert_eq!(p.case, RewardCase::Idle);
        }
        if p.pushing {
            assert_eq!(p.case, RewardCase::Push);
        }
    }
    assert!(rests >= 10, "the wiggle rests against the box in {rests} steps");
    assert!(push.iter().take(12).filter(|p| p.pushing).count() >= 5, "driving into the box pushes it");
}

#[test]
fn collisions_cost_and_end_the_episode() {
    let mut cfg = TaskConfig::friction();
    cfg.max_collisions = 3;
    // Face the west wall, 0.5 m away.
    cfg.robot_start = pushwork::sim::Pose { x: -2.9, y: -1.5, angle: std::f64::consts::PI };
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    let mut collisions = 0;
    let mut ended = false;
    for _ in 0..60 {
        let s = env.step(0).unwrap();
        if s.info.collision {
            collisions += 1;
            assert_eq!((s.reward, s.info.case), (-10.0, RewardCase::Collision));
        }
        if s.terminated {
            assert_eq!(collisions, 4, "ends after more than max_collisions");
            assert!(!s.info.success);
            ended = true;
            break;
        }
    }
    assert!(ended && env.recorder().summary.collided_out);
    let (r, _) = env.world().unwrap().robot_pose();
    assert!(r.x - 0.25 > -3.418 - 0.01, "the wall stops the robot: {r:?}");
}

#[test]
fn mass_task_success_charges_the_episode_cost() {
    let mut env = Env::named("mass", CostVariant::PushingRunning).unwrap();
    let mut rewards = vec![];
    for (episode, target) in [(0, 0usize), (1, 1), (2, 0)] {
        env.reset_with(episode, Some(0)).unwrap();
        // Push the chosen box for a few steps, then teleport it out of the circle.
        for _ in 0..5 {
            let s = env.step(Action::Stop as i64).unwrap();
            assert_eq!((s.reward, s.info.case), (0.0, RewardCase::Idle));
        }
        let world = env.world_mut().unwrap();
        let p = world.box_pose(target).0;
        world.place_box(target, p * 2.2, 0.0);
        world.set_box_velocity(target, p * (0.3 * (episode as f64 + 1.0)), 0.0);
        let s = env.step(Action::Stop as i64).unwrap();
        assert!(s.info.success && s.terminated);
        let c = s.info.episode_cost.unwrap();
        assert!((s.reward - 100.0 * (1.0 - c)).abs() < 1e-9);
        let summary = env.recorder().summary;
        assert_eq!(summary.pushed_out, Some(target));
        assert_eq!(summary.heavy_chosen, Some(target == 1));
        rewards.push((c, summary.pushing_energy));
    }
    // First success: flat bounds, c = 0. The others normalised over the successes so far.
    assert_eq!(rewards[0].0, 0.0);
    let (e0, e1, e2) = (rewards[0].1, rewards[1].1, rewards[2].1);
    assert!(e1 > e0, "the heavy box slid faster and costs more: {e0} {e1}");
    let lo = e0.min(e1).min(e2);
    let hi = e0.max(e1).max(e2);
    assert!((rewards[2].0 - (e2 - lo) / (hi - lo)).abs() < 1e-12);
}

#[test]
fn alpha_measures_the_box_path_on_the_slippery_band() {
    let mut env = Env::named("friction", CostVariant::None).unwrap();
    env.reset(0).unwrap();
    for _ in 0..25 {
        env.step(0).unwrap();
    }
    let rec = env.recorder();
    assert_eq!(rec.box_paths[0].len(), 26);
    assert!(rec.path_length[0] > 0.5, "{}", rec.path_length[0]);
    assert!((rec.summary.alpha - 1.0).abs() < 1e-12, "straight along y = -0.4: alpha 1");
    let mut cfg = TaskConfig::friction();
    cfg.robot_start.y = 0.5;
    cfg.boxes[0].start.y = 0.5;
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    for _ in 0..25 {
        env.step(0).unwrap();
    }
    assert_eq!(env.recorder().summary.alpha, 0.0);
}

#[test]
fn same_seed_and_actions_give_a_bit_identical_rollout() {
    for task in ["friction", "mass"] {
        let a = rollout_digest(task, CostVariant::PushingRunning, 11, 1500).unwrap();
        let b = rollout_digest(task, CostVariant::PushingRunning, 11, 1500).unwrap();
        let c = rollout_digest(task, CostVariant::PushingRunning, 12, 1500).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}

#[test]
fn golden_rollout_digests() {
    let f = rollout_digest("friction", CostVariant::PushingRunning, 7, 3000).unwrap();
    let m = rollout_digest("mass", CostVariant::PushingRunning, 7, 3000).unwrap();
    assert_eq!((f, m), (GOLDEN_FRICTION, GOLDEN_MASS), "friction {f:#x} mass {m:#x}");
}

#[test]
fn vec_env_autoresets_and_is_reproducible() {
    let mut cfg = TaskConfig::mass();
    cfg.max_steps = 7;
    let run = || {
        let mut v = VecEnv::new(&cfg, CostVariant::ExactRunning, 3, 5).unwrap();
        let mut rng = EnvRng::seed_from_u64(1);
        let mut trace = vec![];
        for _ in 0..20 {
            let actions: Vec<i64> = (0..3).map(|_| (rng.next_u64() % 4) as i64).collect();
            v.step(&actions).unwrap();
            trace.extend_from_slice(&v.obs);
            trace.extend_from_slice(&v.rewards);
            for i in 0..3 {
                if v.truncated[i] {
                    // The env restarted: its new observation differs from the final one.
                    assert_ne!(&v.obs[12 * i..12 * i + 12], &v.final_obs[12 * i..12 * i + 12]);
                }
            }
        }
        let finished: Vec<_> = v.drain_finished().collect();
        (trace, finished.len(), v.normalisers())
    };
    let (a, na, norm_a) = run();
    let (b, nb, _) = run();
    assert_eq!(a, b);
    assert_eq!((na, nb), (6, 6), "3 envs, 20 steps of 7-step episodes: 2 each");
    let mut v = VecEnv::new(&cfg, CostVariant::ExactRunning, 3, 5).unwrap();
    v.set_normalisers(&norm_a).unwrap();
    assert_eq!(v.normalisers(), norm_a);
    assert!(matches!(v.step(&[0, 1]), Err(Error::Length { .. })));
    assert!(matches!(v.step(&[0, 1, 9]), Err(Error::ActionOutOfRange { .. })));
}

#[test]
fn random_layouts_draw_configurations() {
    let mut env = Env::named("mass", CostVariant::None).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for seed in 0..64 {
        env.reset(seed).unwrap();
        seen.insert(env.recorder().summary.configuration);
    }
    assert_eq!(seen.len(), 8, "{seen:?}");
    let mut cfg = TaskConfig::mass();
    cfg.layout = Layout::RandomTurn;
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    let a = env.reset(1).unwrap().to_vec();
    let b = env.reset(2).unwrap().to_vec();
    assert_ne!(a, b);
}

/// Drives a task with random actions; checks every step. Returns the steps taken.
pub fn soak(task: &str, steps: usize, seed: u64) -> usize {
    let mut env = Env::named(task, CostVariant::PushingRunning).unwrap();
    let room = env.config().room;
    let mut rng = EnvRng::seed_from_u64(seed);
    env.reset(seed).unwrap();
    let mut episode = 0;
    for _ in 0..steps {
        let a = (rng.next_u64() % 4) as i64;
        let s = env.step(a).unwrap();
        assert!(s.obs.iter().all(|x| x.is_finite()), "{:?}", s.obs);
        assert!(s.reward.is_finite() && (0.0..=1.0).contains(&s.cost));
        let i = s.info;
        assert!(i.pushing_energy >= 0.0 && i.exact_work >= 0.0 && i.robot_energy >= 0.0, "{i:?}");
        for k in 0..s.obs.len() / 4 {
            let (x, y) = (s.obs[4 * k] as f64, s.obs[4 * k + 1] as f64);
            assert!(x > room.x_min && x < room.x_max && y > room.y_min && y < room.y_max, "{:?}", s.obs);
        }
        if s.terminated || s.truncated {
            episode += 1;
            env.reset(seed + episode).unwrap();
        }
    }
    steps
}

#[test]
fn short_soak_of_both_tasks() {
    assert_eq!(soak("friction", 20_000, 1), 20_000);
    assert_eq!(soak("mass", 20_000, 2), 20_000);
}

#[test]
fn the_robot_frame_observation_is_the_same_for_every_turn_of_the_scene() {
    // The mass task's configurations turn the scene about the robot's start: in the robot's frame
    // configurations 0, 2, 4, 6 (not swapped) look alike, and so do 1, 3, 5, 7.
    let mut cfg = TaskConfig::mass();
    cfg.observation = pushwork::task::ObservationFrame::Robot;
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    for parity in [0, 1] {
        let first = env.reset_with(0, Some(parity)).unwrap().to_vec();
        // The start is the robot's own position: (0, 0), heading 0 from the start heading.
        assert!(first[0].abs() < 1e-6 && first[1].abs() < 1e-6 && (first[2] - 1.0).abs() < 1e-6);
        for k in [parity + 2, parity + 4, parity + 6] {
            let obs = env.reset_with(0, Some(k)).unwrap().to_vec();
            for (a, b) in first.iter().zip(&obs) {
                assert!((a - b).abs() < 1e-5, "configuration {k}: {obs:?} vs {first:?}");
            }
        }
    }
    // And it follows the robot: after driving forward the boxes come nearer along its x axis.
    env.reset_with(0, Some(0)).unwrap();
    let before = env.obs().to_vec();
    for _ in 0..3 {
        env.step(0).unwrap();
    }
    assert!(env.obs()[4] < before[4] - 0.1, "{:?} -> {:?}", before, env.obs());
}

/// The energy still needed to finish, as `Env::energy_to_go` gives it after each step, against
/// the solve from where the boxes stand: with no budget the env solves it only when asked, with a
/// budget after every step that moves a box (its observation reads it).
#[test]
fn energy_to_go_is_solved_from_where_the_boxes_are_budget_or_not() {
    use pushwork::task::{energy_to_go, BudgetRule};
    for (task, budget, keep) in [
        ("friction", None, false),
        ("mass-near", None, false),
        ("friction", None, true),
        ("friction", Some(2.0), false),
        ("mass-near", Some(3.0), false),
    ] {
        let mut cfg = TaskConfig::named(task).unwrap();
        if let Some(f) = budget {
            cfg.budget = BudgetRule::Factor { factor: f };
        }
        let mut env = Env::new(cfg, CostVariant::PushingRunning).unwrap();
        // Kept up to date every step, as the cost shaping asks, or solved on demand.
        if keep {
            env.keep_energy_to_go();
        }
        let mut rng = EnvRng::seed_from_u64(41);
        let (mut moved, mut checked) = (0, 0);
        for episode in 0..4 {
            env.reset(episode).unwrap();
            let start = env.energy_to_go();
            assert_eq!(start.to_bits(), env.least_energy().to_bits());
            loop {
                // Forward half the time, so that the robot reaches a box.
                let action = if rng.next_u32() % 2 == 0 { 0 } else { (rng.next_u32() % 4) as i64 };
                let over = {
                    let s = env.step(action).unwrap();
                    s.terminated || s.truncated
                };
                let world = env.world().unwrap();
                let fps: Vec<_> = (0..world.box_count()).map(|i| world.footprint(i)).collect();
                let want = energy_to_go(env.config(), &fps);
                let got = env.energy_to_go();
                assert_eq!(
                    got.to_bits(),
                    want.to_bits(),
                    "{task} {budget:?} episode {episode}: {got} against {want}"
                );
                checked += 1;
                if got != start {
                    moved += 1;
                }
                if over {
                    break;
                }
            }
        }
        // Whatever is pushed in mass-near under a budget, the light box's energy to go is the
        // least and stays.
        let changes = budget.is_none() || task == "friction";
        assert!(
            checked > 100 && (!changes || moved > 10),
            "{task} {budget:?}: {moved} of {checked} steps changed it"
        );
    }
}

/// A budget given in the middle of an episode that had none (as training does once budgets
/// start, or `env.setBudget` in JS) is observed against the energy still needed from where the boxes
/// are now, not against a value left stale while the episode had no budget; and so is every step
/// after it until a box moves again.
#[test]
fn a_budget_given_mid_episode_observes_the_energy_to_go_from_where_the_boxes_are() {
    use pushwork::env::{observation_names, BUDGET_RATIO_CAP};
    use pushwork::task::{BudgetRule, ObservationFrame};
    let mut cfg = TaskConfig::friction();
    cfg.observation = ObservationFrame::Scene;
    cfg.start_noise = 0.0;
    let slack = observation_names(&cfg).iter().position(|n| n == "budget.slack").unwrap();
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(3).unwrap();
    let start = env.energy_to_go();
    // The paper's robot faces its box: forward pushes it until the energy to go has changed.
    let mut steps = 0;
    while (env.energy_to_go() - start).abs() < 0.05 * start {
        let s = env.step(0).unwrap();
        assert!(!(s.terminated || s.truncated) && steps < 200, "the box did not move");
        steps += 1;
    }
    env.set_budget(BudgetRule::Factor { factor: 2.0 }).unwrap();
    let ratio = |env: &Env| {
        let left = env.budget().unwrap() - env.recorder().summary.pushing_energy;
        (left / env.energy_to_go()).clamp(0.0, BUDGET_RATIO_CAP)
    };
    let got = env.obs()[slack] as f64;
    assert!((got - ratio(&env)).abs() < 1e-5, "slack {got} against {} after {steps} steps", ratio(&env));
    // Turning in place moves no box: the energy to go must not go stale again.
    for _ in 0..3 {
        env.step(1).unwrap();
        let got = env.obs()[slack] as f64;
        assert!((got - ratio(&env)).abs() < 1e-5, "slack {got} against {}", ratio(&env));
    }
}
