//! PPO end to end: CartPole is solved, training is deterministic whatever the thread count, a
//! training state survives serde, and policy files are reproducible.
#![cfg(not(target_arch = "wasm32"))]

use pushwork::env::CartPole;
use pushwork::env::Env;
use pushwork::io::PolicyFile;
use pushwork::rl::ppo::{PpoConfig, Trainer, TrainerState};
use pushwork::task::{CostVariant, TaskConfig};

/// The CartPole settings of the tests and the bench (CleanRL's, with our default observation and
/// reward normalisation).
pub fn cartpole_config(total_steps: u64, threads: usize) -> PpoConfig {
    PpoConfig {
        num_envs: 4,
        num_steps: 128,
        total_steps,
        learning_rate: 2.5e-4,
        minibatch_size: 128,
        update_epochs: 4,
        threads,
        ..PpoConfig::default()
    }
}

/// Trains CartPole; returns the step at which the mean return of the last 20 episodes first
/// reached 475, if it did.
fn solve_cartpole(seed: u64, budget: u64) -> Option<u64> {
    let cfg = cartpole_config(budget, 1);
    let envs = (0..cfg.num_envs).map(|_| CartPole::new()).collect();
    let mut t = Trainer::new(envs, cfg, seed).unwrap();
    let mut returns = vec![];
    while !t.done() {
        let s = t.update().unwrap();
        returns.extend(t.finished_episodes().map(|e| e.episode_return));
        let n = returns.len();
        if n >= 20 && returns[n - 20..].iter().sum::<f64>() / 20.0 >= 475.0 {
            return Some(s.global_step);
        }
    }
    None
}

#[test]
fn ppo_solves_cartpole_on_a_small_budget() {
    // Seen across seeds 1 to 5: solved between 44k and 60k steps. The bench runs the full 200k.
    let solved: Vec<Option<u64>> = (1..=3).map(|s| solve_cartpole(s, 100_000)).collect();
    assert!(solved.iter().filter(|s| s.is_some()).count() >= 2, "{solved:?}");
}

fn short_friction_training(threads: usize) -> Trainer<Env> {
    let cfg = PpoConfig {
        num_envs: 4,
        num_steps: 64,
        total_steps: 512,
        minibatch_size: 64,
        threads,
        ..PpoConfig::default()
    };
    let envs = (0..4).map(|_| Env::named("friction", CostVariant::PushingRunning).unwrap()).collect();
    let mut t = Trainer::new(envs, cfg, 3).unwrap();
    while !t.done() {
        t.update().unwrap();
    }
    t
}

#[test]
fn training_is_identical_whatever_the_thread_count() {
    let one = short_friction_training(1);
    let two = short_friction_training(2);
    let four = short_friction_training(4);
    let json = |t: &Trainer<Env>| serde_json::to_string(t.state()).unwrap();
    assert!(json(&one) == json(&two), "1 and 2 threads differ");
    assert!(json(&one) == json(&four), "1 and 4 threads differ");
    assert_eq!(one.state().updates, 2);
}

#[test]
fn training_twice_writes_byte_identical_policy_files() {
    let task = TaskConfig::friction();
    let a = PolicyFile::from_trainer(
        &short_friction_training(0),
        &task,
        CostVariant::PushingRunning,
        "cmd".into(),
    );
    let b = PolicyFile::from_trainer(
        &short_friction_training(2),
        &task,
        CostVariant::PushingRunning,
        "cmd".into(),
    );
    assert!(a.to_json().unwrap() == b.to_json().unwrap(), "two trainings gave different files");
    let back = PolicyFile::from_json(&a.to_json().unwrap()).unwrap();
    assert!(back.to_json().unwrap() == a.to_json().unwrap(), "the file does not round-trip");
}

#[test]
fn a_training_state_round_trips_and_resumes() {
    let t = short_friction_training(1);
    let json = serde_json::to_string(t.state()).unwrap();
    let state: TrainerState = serde_json::from_str(&json).unwrap();
    assert!(serde_json::to_string(&state).unwrap() == json);
    let envs = (0..4).map(|_| Env::named("friction", CostVariant::PushingRunning).unwrap()).collect();
    let mut resumed = Trainer::from_state(envs, state).unwrap();
    let s = resumed.update().unwrap();
    assert_eq!((s.update, s.global_step), (3, 768));
    // A state of the wrong shape is refused.
    let envs = (0..4).map(|_| Env::named("mass", CostVariant::PushingRunning).unwrap()).collect();
    assert!(Trainer::from_state(envs, t.state().clone()).is_err());
}

#[test]
fn evaluation_visits_every_configuration_and_reports_the_metrics() {
    use pushwork::eval::{evaluate, EvalOptions};
    let t = short_friction_training(1);
    let mut rng = <pushwork::math::SeededRng as rand_xoshiro::rand_core::SeedableRng>::seed_from_u64(1);
    let mass_policy = pushwork::rl::Policy::new(12, 4, &[16, 16], &mut rng);
    let opts = EvalOptions { episodes: 16, seed: 5, trajectories: true, ..EvalOptions::default() };
    let mut short = TaskConfig::mass();
    short.max_steps = 20;
    let r = evaluate(&mass_policy, &short, CostVariant::PushingRunning, &opts).unwrap();
    assert_eq!(r.runs.len(), 16);
    assert_eq!(r.configurations.len(), 8);
    assert!(r.configurations.iter().all(|c| c.episodes == 2), "{:?}", r.configurations);
    assert!(r.runs.iter().all(|e| e.robot_path.len() == e.summary.steps as usize + 1));
    // A friction policy does not fit the mass task.
    assert!(evaluate(t.policy(), &TaskConfig::mass(), CostVariant::None, &opts).is_err());
    let mut short = TaskConfig::friction();
    short.max_steps = 10;
    let r = evaluate(t.policy(), &short, CostVariant::None, &EvalOptions { episodes: 3, ..opts.clone() })
        .unwrap();
    assert_eq!(r.episodes, 3);
    assert!(r.configurations.is_empty() && r.heavy_rate.is_nan());
}

/// A one-step problem whose constrained optimum is known: action 0 earns 1 and costs 1 J, action
/// 1 earns nothing and costs nothing. Under a budget of 0.3 J per episode the best policy takes
/// action 0 with probability 0.3: the constraint binds, and the return is 0.3.
struct Bandit {
    obs: [f32; 2],
    summary: pushwork::env::EpisodeSummary,
}

impl pushwork::env::Environment for Bandit {
    fn observation_size(&self) -> usize {
        2
    }
    fn action_count(&self) -> usize {
        2
    }
    fn reset_env(&mut self, _seed: u64) -> Result<(), pushwork::Error> {
        self.summary = pushwork::env::EpisodeSummary::default();
        Ok(())
    }
    fn step_env(&mut self, action: usize) -> Result<pushwork::env::Transition, pushwork::Error> {
        let (reward, joules) = if action == 0 { (1.0, 1.0) } else { (0.0, 0.0) };
        self.summary = pushwork::env::EpisodeSummary {
            steps: 1,
            episode_return: reward,
            success: true,
            pushing_energy: joules,
            ..Default::default()
        };
        let energy = pushwork::task::StepEnergy { pushing: joules, ..Default::default() };
        Ok(pushwork::env::Transition { reward, energy, terminated: true, truncated: false })
    }
    fn observation(&self) -> &[f32] {
        &self.obs
    }
    fn summary(&self) -> pushwork::env::EpisodeSummary {
        self.summary
    }
}

/// Trains the bandit under a budget (or none); returns (probability of action 0, mean episode
/// energy and multiplier over the last 20 updates).
fn constrained_bandit(seed: u64, budget: Option<f64>, threads: usize) -> (f32, f64, f64) {
    let cfg = PpoConfig {
        num_envs: 4,
        num_steps: 64,
        total_steps: 200_000,
        minibatch_size: 64,
        update_epochs: 4,
        learning_rate: 1e-3,
        ent_coef: 0.0,
        budget: budget.map(|j| pushwork::rl::ppo::BudgetConfig::new(j, pushwork::task::EnergyKind::Pushing)),
        threads,
        ..PpoConfig::default()
    };
    let envs = (0..4).map(|_| Bandit { obs: [0.5, -0.5], summary: Default::default() }).collect();
    let mut t = Trainer::new(envs, cfg, seed).unwrap();
    let mut tail = vec![];
    while !t.done() {
        let s = t.update().unwrap();
        tail.push((s.episode_energy, s.lagrange_multiplier));
    }
    let mut scratch = pushwork::rl::PolicyScratch::default();
    t.policy().evaluate(&[0.5, -0.5], &mut scratch);
    let last = &tail[tail.len() - 20..];
    let mean = |f: &dyn Fn(&(f64, f64)) -> f64| last.iter().map(f).sum::<f64>() / last.len() as f64;
    (scratch.probs[0], mean(&|x| x.0), mean(&|x| x.1))
}

#[test]
fn an_energy_budget_binds_at_the_known_constrained_optimum() {
    // Seen over seeds 1 to 6: P(action 0) 0.29 to 0.31, mean episode energy 0.30 to 0.32 J over the
    // last 20 updates, multiplier 0.64 to 0.80.
    for seed in [1, 2, 3] {
        let (p0, energy, lambda) = constrained_bandit(seed, Some(0.3), 1);
        assert!((0.2..=0.4).contains(&p0), "seed {seed}: P(action 0) {p0}, expected about 0.3");
        assert!((0.25..=0.35).contains(&energy), "seed {seed}: mean episode energy {energy} J, budget 0.3 J");
        assert!(lambda > 0.0, "seed {seed}: the constraint binds, so the multiplier is positive: {lambda}");
    }
    // Without the budget the same problem takes action 0 always.
    let (p0, _, lambda) = constrained_bandit(1, None, 1);
    assert!(p0 > 0.95 && lambda == 0.0, "unconstrained: P(action 0) {p0}");
}

#[test]
fn budget_training_is_identical_whatever_the_thread_count() {
    let mut one = pushwork::train::Recipe::new("friction", CostVariant::None);
    one.steps = 2048;
    one.budget = Some(pushwork::rl::ppo::BudgetConfig::new(50.0, pushwork::task::EnergyKind::Exact));
    one.ppo.num_envs = Some(4);
    one.ppo.num_steps = Some(256);
    one.threads = 1;
    let two = pushwork::train::Recipe { threads: 2, ..one.clone() };
    let a = one.train("a".into(), |_| {}).unwrap();
    let b = two.train("a".into(), |_| {}).unwrap();
    assert_eq!(a.file.to_json().unwrap(), b.file.to_json().unwrap());
    // NaN-safe: the statistics as JSON (NaN, "no episode ended", is null).
    let stats = |h: &[pushwork::rl::ppo::UpdateStats]| serde_json::to_string(h).unwrap();
    assert_eq!(stats(&a.history), stats(&b.history));
    assert!(a.file.training.config.budget.is_some(), "the policy file records the budget");
    assert!(a.history.iter().any(|s| s.episode_energy.is_finite()), "episodes ended and were charged");
}

#[test]
fn fine_tuning_starts_from_the_policy_and_trains_on_the_given_scene() {
    use pushwork::train::{PpoOverrides, Recipe};
    let mut base = Recipe::new("friction", CostVariant::None);
    base.steps = 2048;
    base.threads = 1;
    base.ppo = PpoOverrides {
        hidden: Some(vec![16, 16]),
        num_envs: Some(4),
        num_steps: Some(64),
        minibatch_size: Some(64),
        ..Default::default()
    };
    let start = base.train("start".into(), |_| {}).unwrap().file;
    // The friction scene with its box moved and its rough band smoother.
    let mut scene = TaskConfig::named("friction").unwrap();
    scene.boxes[0].start.x += 0.3;
    scene.floor.mu_above = 0.6;
    let mut tune = base.clone();
    tune.scene = Some(scene.clone());
    tune.seed = 9;
    tune.from = Some("start.json".into());
    let trainer = tune.trainer_from(&start).unwrap();
    // Before an update the policy is the file's, normalisation included; a fresh one is not.
    assert_eq!(trainer.policy(), &start.policy);
    let mean: Vec<f32> = trainer.state().obs_rms.mean.iter().map(|&m| m as f32).collect();
    assert_eq!(mean, start.policy.obs_mean);
    assert_ne!(tune.trainer().unwrap().policy(), &start.policy);
    for env in trainer.envs() {
        assert_eq!(env.task().floor.mu_above, 0.6);
        assert_eq!(env.task().boxes[0].start, scene.boxes[0].start);
    }
    // Another architecture, or a scene of another task, is refused by name.
    let mut wide = tune.clone();
    wide.ppo.hidden = Some(vec![32, 32]);
    let e = wide.trainer_from(&start).err().expect("another architecture").to_string();
    assert!(e.contains("layers"), "{e}");
    let mut wrong = tune.clone();
    wrong.scene = Some(TaskConfig::named("mass").unwrap());
    let e = wrong.validate().unwrap_err().to_string();
    assert!(e.contains("scene"), "{e}");
    // The command names both; the training runs from the policy and moves away from it.
    let c = tune.command("tuned.json");
    assert!(c.contains(" --scene scene.json") && c.contains(" --from start.json"), "{c}");
    let tuned = tune.run(trainer, c, |_| {}).unwrap().file;
    assert_ne!(tuned.policy, start.policy);
    assert_eq!(tuned.task_config.as_ref().unwrap().floor.mu_above, 0.6);
}

/// A sampled evaluation draws its actions from the policy's distribution (every action of a
/// near-uniform fresh policy in about its share), repeatably for a seed, and the actions an
/// episode records are the ones it played: replayed in a fresh env they give the same episode.
#[test]
fn a_sampled_evaluation_draws_from_the_policy_repeatably_and_records_what_it_played() {
    use pushwork::eval::{evaluate, EvalOptions};
    let mut rng = <pushwork::math::SeededRng as rand_xoshiro::rand_core::SeedableRng>::seed_from_u64(4);
    let policy = pushwork::rl::Policy::new(8, 4, &[16, 16], &mut rng);
    let mut task = TaskConfig::friction();
    task.max_steps = 200;
    let opts =
        EvalOptions { episodes: 4, seed: 11, trajectories: true, sampled: true, ..EvalOptions::default() };
    let r = evaluate(&policy, &task, CostVariant::None, &opts).unwrap();
    let mut counts = [0usize; 4];
    for e in &r.runs {
        assert_eq!(e.actions.len(), e.summary.steps as usize);
        e.actions.iter().for_each(|&a| counts[a as usize] += 1);
    }
    let n = counts.iter().sum::<usize>() as f64;
    assert!(n >= 400.0, "{n} steps");
    for (a, c) in counts.iter().enumerate() {
        let share = *c as f64 / n;
        assert!((0.15..0.35).contains(&share), "action {a} in {share:.3} of {n} sampled steps: {counts:?}");
    }
    // Greedy, the same policy plays one action nearly always.
    let greedy =
        evaluate(&policy, &task, CostVariant::None, &EvalOptions { sampled: false, ..opts.clone() }).unwrap();
    let mut g = [0usize; 4];
    greedy.runs.iter().flat_map(|e| &e.actions).for_each(|&a| g[a as usize] += 1);
    assert!(*g.iter().max().unwrap() as f64 >= 0.9 * g.iter().sum::<usize>() as f64, "greedy {g:?}");
    // The same seed, the same episodes; an episode is its seed's, whatever run it is in; another
    // seed, other draws.
    // (Compared as Debug text, where NaN equals NaN.)
    let again = evaluate(&policy, &task, CostVariant::None, &opts).unwrap();
    assert!(format!("{again:?}") == format!("{r:?}"), "another run of the same sampled evaluation differs");
    let later =
        evaluate(&policy, &task, CostVariant::None, &EvalOptions { seed: 12, ..opts.clone() }).unwrap();
    assert!(
        format!("{:?}", later.runs[0]) == format!("{:?}", r.runs[1]),
        "episode of seed 12 differs between runs"
    );
    assert_ne!(r.runs[0].actions, r.runs[1].actions);
    // Replaying the recorded actions reproduces each episode.
    for (i, e) in r.runs.iter().enumerate() {
        let mut cfg = task.clone();
        cfg.shaping = 0.0;
        cfg.start_noise = opts.start_noise;
        let mut env = Env::new(cfg, CostVariant::None).unwrap();
        env.reset(opts.seed + i as u64).unwrap();
        for &a in &e.actions {
            env.step(a as i64).unwrap();
        }
        let replayed = &env.recorder().summary;
        assert!(format!("{replayed:?}") == format!("{:?}", e.summary), "episode {i} replayed: {replayed:?}");
    }
}
