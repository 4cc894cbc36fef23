//! Drawn scenes, the scene observation, energy budgets as a condition, and the measures that must
//! read the floor itself (alpha(tau) with the bands swapped or turned).
#![cfg(not(target_arch = "wasm32"))]

use pushwork::env::observation_names;
use pushwork::env::Env;
use pushwork::env::RewardCase;
use pushwork::eval::{evaluate, EvalOptions, EvalScenes};
use pushwork::io::PolicyFile;
use pushwork::math::SeededRng;
use pushwork::rl::Policy;
use pushwork::sim::{Floor, Pose};
use pushwork::task::CostVariant;
use pushwork::task::{BudgetRule, Layout, ObservationFrame, SceneDistribution, TaskConfig};
use pushwork::train::Recipe;

use rand_xoshiro::rand_core::SeedableRng;

/// Pushes straight ahead for `steps` actions from the task's start; returns the env.
fn push_ahead(cfg: TaskConfig, steps: usize) -> Env {
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    for _ in 0..steps {
        if env.step(0).unwrap().terminated {
            break;
        }
    }
    env
}

#[test]
fn alpha_reads_the_floor_when_the_bands_are_swapped() {
    // The paper's start pushes the box along y = -0.4. With the bands swapped that row is the
    // rough band (mu 0.8), so the box spends none of its path on the slippery one: alpha 0 (it
    // was 1 when alpha counted the path below the line whatever the mu).
    let mut swapped = TaskConfig::friction();
    swapped.floor.mu_below = 0.8;
    swapped.floor.mu_above = 0.2;
    let env = push_ahead(swapped, 25);
    let s = env.recorder().summary;
    assert!(env.recorder().path_length[0] > 0.5);
    assert_eq!(s.alpha, 0.0, "the box stayed on the rough band");
    assert!((s.rough_path - env.recorder().path_length[0]).abs() < 1e-12);
    // The paper's floor: all of it on the slippery band.
    let env = push_ahead(TaskConfig::friction(), 25);
    assert!((env.recorder().summary.alpha - 1.0).abs() < 1e-12);
    assert!(env.recorder().summary.rough_path.abs() < 1e-12);
    // A vertical line at x = -0.6: the box crosses it, so alpha is the share of its path left of
    // the line when the left band is the slippery one (an unturned square box's slippery share
    // falls linearly across the line, so the straddle counts half each way), and the share right
    // of it when the bands are swapped.
    let mut vertical = TaskConfig::friction();
    vertical.floor = Floor { mu_below: 0.2, mu_above: 0.8, split_y: 0.0, split_x: Some(-0.6) };
    for swap in [false, true] {
        if swap {
            vertical.floor = Floor { mu_below: 0.8, mu_above: 0.2, ..vertical.floor };
        }
        let env = push_ahead(vertical.clone(), 25);
        let path = &env.recorder().box_paths[0];
        let (x0, x1) = (path[0][0] as f64, path[path.len() - 1][0] as f64);
        let left = (-0.6 - x0) / (x1 - x0);
        let want = if swap { 1.0 - left } else { left };
        let alpha = env.recorder().summary.alpha;
        assert!(left > 0.2 && left < 0.8, "{left}");
        assert!((alpha - want).abs() < 0.02, "swapped {swap}: alpha {alpha}, share of the path {want}");
    }
    // One mu everywhere: no slippery band, alpha undefined.
    let mut one = TaskConfig::friction();
    one.floor = Floor::uniform(0.5);
    let s = push_ahead(one, 10).recorder().summary;
    assert!(s.alpha.is_nan() && s.rough_path.is_nan());
}

#[test]
fn a_budget_ends_the_episode_that_spends_more() {
    let mut cfg = TaskConfig::friction();
    cfg.budget = BudgetRule::Joules { joules: 5.0 };
    let mut env = Env::new(cfg.clone(), CostVariant::None).unwrap();
    env.reset(0).unwrap();
    assert_eq!(env.budget(), Some(5.0));
    let mut spent = 0.0;
    let (last, reward) = loop {
        let s = env.step(0).unwrap();
        spent += s.info.pushing_energy;
        if s.terminated || s.truncated {
            break (s.info, s.reward);
        }
        assert!(spent <= 5.0);
    };
    assert!(last.over_budget && !last.success && last.case == RewardCase::OverBudget);
    assert_eq!(reward, cfg.over_budget_reward);
    let summary = env.recorder().summary;
    assert!(summary.over_budget && summary.pushing_energy > 5.0 && summary.budget == Some(5.0));
    // A factor counts the scene's least energy at the start: 80.2 J in the paper's scene.
    cfg.budget = BudgetRule::Factor { factor: 1.5 };
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    let least = env.least_energy();
    assert!((79.5..81.0).contains(&least), "{least}");
    assert!((env.budget().unwrap() - 1.5 * least).abs() < 1e-9);
    // Set during an episode, a budget applies at once, and a bad one is refused.
    env.set_budget(BudgetRule::None).unwrap();
    assert_eq!(env.budget(), None);
    assert!(env.set_budget(BudgetRule::Factor { factor: f64::NAN }).is_err());
    assert!(env
        .set_budget(BudgetRule::Joules { joules: -1.0 })
        .unwrap_err()
        .to_string()
        .contains("budget.joules"));
}

#[test]
fn a_steps_energy_shaping_stays_bounded_where_the_least_energy_is_nearly_zero() {
    // The box starts 1 mm short of the goal region: its least energy is a fraction of a joule, and
    // a push that takes it back costs many times that. The step's energy shaping is bounded by
    // the over-budget reward; it was w * waste / E*, -8e6 in one measured training step.
    let mut cfg = TaskConfig::friction();
    let pushwork::task::Goal::Region { region } = cfg.goal else { panic!("a region") };
    cfg.observation = ObservationFrame::Scene;
    cfg.energy_shaping = 10.0;
    cfg.budget = BudgetRule::Factor { factor: 1.3 };
    let half = 0.5 * cfg.boxes[0].size_x;
    let y = region.y_min + 0.5;
    cfg.boxes[0].start = Pose { x: region.x_min - 0.001, y, angle: 0.0 };
    // The robot inside the region, facing the box: driving forward pushes it away.
    cfg.robot_start = Pose { x: region.x_min + half + 0.3, y, angle: std::f64::consts::PI };
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    let least = env.least_energy();
    assert!(least > 0.0 && least < 0.1, "least energy {least} J");
    let mut worst = 0.0f64;
    for _ in 0..40 {
        let step = env.step(0).unwrap();
        worst = worst.min(step.info.shaping);
        if step.terminated || step.truncated {
            break;
        }
    }
    assert!(worst < -1.0, "the push was charged: {worst}");
    assert!(worst >= -100.0 - 10.0, "a step's shaping of {worst}");
}

fn scene_env(task: &str, budget: BudgetRule) -> Env {
    let mut cfg = TaskConfig::named(task).unwrap();
    cfg.observation = ObservationFrame::Scene;
    cfg.budget = budget;
    Env::new(cfg, CostVariant::None).unwrap()
}

#[test]
fn the_scene_observation_names_every_component_and_sees_the_physics() {
    for task in ["friction", "mass"] {
        let mut env = scene_env(task, BudgetRule::None);
        let names = env.observation_names();
        assert_eq!(names.len(), env.observation_size());
        assert_eq!(names, observation_names(env.config()));
        env.reset(0).unwrap();
        assert!(env.obs().iter().all(|x| x.is_finite()));
    }
    let at = |env: &Env, name: &str| {
        let i = env.observation_names().iter().position(|n| n == name).unwrap();
        env.obs()[i]
    };
    let mut env = scene_env("friction", BudgetRule::None);
    env.reset(0).unwrap();
    // The paper's floor seen from the paper's start (heading 0): the normal from the slippery
    // band to the rough one points up (+y), the robot 0.4 m on the slippery side.
    assert_eq!((at(&env, "floor.mu_slippery"), at(&env, "floor.mu_rough")), (0.2, 0.8));
    assert!((at(&env, "floor.normal_y") - 1.0).abs() < 1e-6 && at(&env, "floor.normal_x").abs() < 1e-6);
    assert!((at(&env, "floor.robot_side") + 0.4).abs() < 1e-6);
    assert_eq!(at(&env, "box0.mass"), 10.0);
    assert_eq!((at(&env, "budget.on"), at(&env, "budget.slack")), (0.0, 4.0));
    // The same start with the bands swapped: the normal turns round and the robot is on the
    // rough side; the observation differs, so the policy can tell.
    let mut cfg = env.config().clone();
    cfg.floor = Floor { mu_below: 0.8, mu_above: 0.2, ..cfg.floor };
    let mut swapped = Env::new(cfg, CostVariant::None).unwrap();
    swapped.reset(0).unwrap();
    assert!((at(&swapped, "floor.normal_y") + 1.0).abs() < 1e-6);
    assert!((at(&swapped, "floor.robot_side") - 0.4).abs() < 1e-6);
    // A budget of 1.2 times the least energy: factor 1.2, the slack the same at the start, and
    // the slack falls as the robot pushes wastefully (into the rough band).
    let mut env = scene_env("friction", BudgetRule::Factor { factor: 1.2 });
    env.reset(0).unwrap();
    assert_eq!(at(&env, "budget.on"), 1.0);
    assert!((at(&env, "budget.factor") - 1.2).abs() < 1e-6 && (at(&env, "budget.slack") - 1.2).abs() < 1e-6);
    // The mass task: each box's mass, lightest first.
    let mut env = scene_env("mass", BudgetRule::None);
    env.reset_with(0, Some(1)).unwrap();
    assert_eq!((at(&env, "box0.mass"), at(&env, "box1.mass")), (10.0, 50.0));
}

#[test]
fn the_descent_observation_points_the_way_that_costs_least() {
    let at = |env: &Env, name: &str| {
        let i = env.observation_names().iter().position(|n| n == name).unwrap();
        env.obs()[i]
    };
    let descent = |floor: Floor, box_at: (f64, f64)| {
        let mut cfg = TaskConfig::friction();
        cfg.observation = ObservationFrame::SceneDescent;
        cfg.floor = floor;
        cfg.start_noise = 0.0;
        cfg.boxes[0].start = Pose { x: box_at.0, y: box_at.1, angle: 0.0 };
        cfg.robot_start = Pose { x: box_at.0 - 0.6, y: box_at.1, angle: 0.0 };
        let mut env = Env::new(cfg, CostVariant::None).unwrap();
        env.reset(0).unwrap();
        let names = env.observation_names();
        assert_eq!(names.len(), env.observation_size());
        assert_eq!(names, observation_names(env.config()));
        assert_eq!(&names[names.len() - 2..], ["box0.descent_x", "box0.descent_y"]);
        let d = (at(&env, "box0.descent_x"), at(&env, "box0.descent_y"));
        let goal = (at(&env, "box0.goal_x"), at(&env, "box0.goal_y"));
        (d, goal, env)
    };
    let unit = |v: (f32, f32)| (v.0.hypot(v.1) - 1.0).abs() < 1e-4;
    // One mu everywhere: the cheapest way is the shortest, straight at the region's nearest point.
    let flat = Floor { mu_below: 0.5, mu_above: 0.5, ..TaskConfig::friction().floor };
    let (d, g, _) = descent(flat, (-1.5, -0.3));
    let gl = g.0.hypot(g.1);
    assert!(unit(d), "{d:?}");
    assert!((d.0 - g.0 / gl).abs() < 1e-3 && (d.1 - g.1 / gl).abs() < 1e-3, "{d:?} against {g:?}");
    // The paper's bands (mu 0.2 below y = 0, 0.8 above) with the box on the rough band: the way
    // that costs least leaves it for the slippery band (-y in the robot's frame, heading 0), which
    // the way to the goal does not; swapped, it stays up.
    let paper = TaskConfig::friction().floor;
    let goal = match TaskConfig::friction().goal {
        pushwork::task::Goal::Region { region } => region,
        _ => panic!("a region"),
    };
    let (x, y) = (goal.x_min - 3.0, 0.6);
    let (d, g, env) = descent(paper, (x, y));
    assert!(unit(d) && d.1 < -0.2 && g.1 > -0.1, "{d:?} against the goal's {g:?}");
    assert!(env.obs().iter().all(|v| v.is_finite()));
    let swapped = Floor { mu_below: 0.8, mu_above: 0.2, ..paper };
    let (d, _, _) = descent(swapped, (x, y));
    assert!(unit(d) && d.1 > -0.05, "{d:?}");
    // The scene observation is a part of it, component by component.
    let mut cfg = TaskConfig::friction();
    cfg.observation = ObservationFrame::Scene;
    let scene = observation_names(&cfg);
    cfg.observation = ObservationFrame::SceneDescent;
    let wide = observation_names(&cfg);
    assert!(scene.iter().all(|n| wide.contains(n)) && wide.len() == scene.len() + 2);
    assert_eq!(ObservationFrame::parse("scene-descent").unwrap(), ObservationFrame::SceneDescent);
}

#[test]
fn the_no_mass_observation_withholds_the_masses_and_keeps_the_last_frames() {
    use pushwork::env::NO_MASS_FRAMES;
    // The paper's mass layout (10 kg at y = 0.7, 50 kg at y = -0.7) and the same with the masses
    // swapped, pushed by the same actions.
    let run = |masses: (f64, f64), budget: BudgetRule| {
        let mut cfg = TaskConfig::mass().only_configuration(0).unwrap();
        cfg.observation = ObservationFrame::SceneNoMass;
        cfg.start_noise = 0.0;
        cfg.budget = budget;
        (cfg.boxes[0].mass, cfg.boxes[1].mass) = masses;
        let mut env = Env::new(cfg, CostVariant::None).unwrap();
        let mut frames = vec![env.reset(0).unwrap().to_vec()];
        let mut energies = vec![0.0];
        for k in 0..60 {
            // Turn towards the 10 kg box's side, then push ahead.
            let s = env.step(if k < 4 { 1 } else { 0 }).unwrap();
            energies.push(s.info.pushing_energy);
            frames.push(s.obs.to_vec());
            if s.terminated || s.truncated {
                break;
            }
        }
        (env, frames, energies)
    };
    let (env, light_first, energies) = run((10.0, 50.0), BudgetRule::None);
    let names = env.observation_names();
    assert_eq!(names, observation_names(env.config()));
    assert_eq!(names.len(), env.observation_size());
    let frame = names.len() / NO_MASS_FRAMES;
    assert_eq!(frame, 18 + 2 * 7);
    assert_eq!(names[frame], "t-1.robot.x");
    assert!(names.iter().all(|n| !n.contains("mass") && !n.contains("slack") && !n.contains("fit")));
    let at = |obs: &[f32], name: &str| obs[names.iter().position(|n| n == name).unwrap()];
    // The start's frames are copies of its own; each later one is the step before's, moved back.
    let first = &light_first[0];
    for k in 1..NO_MASS_FRAMES {
        assert_eq!(first[..frame], first[k * frame..(k + 1) * frame]);
    }
    let pushed = energies.iter().filter(|&&e| e > 0.0).count();
    assert!(pushed >= 10, "the robot pushed a box in {pushed} steps");
    for (t, w) in light_first.windows(2).enumerate() {
        assert_eq!(w[1][frame..], w[0][..(NO_MASS_FRAMES - 1) * frame], "step {}", t + 1);
        assert_eq!(at(&w[1], "budget.step_energy"), energies[t + 1] as f32);
        assert_eq!((at(&w[1], "budget.on"), at(&w[1], "budget.factor")), (0.0, 4.0));
    }
    // Boxes in the scene's order: box 0 is the box at y = 0.7 whatever it weighs, and at the start
    // nothing tells the masses apart.
    let (_, heavy_first, heavy_energies) = run((50.0, 10.0), BudgetRule::None);
    assert_eq!(light_first[0], heavy_first[0]);
    // They show in what pushing costs: the same push costs five times more with 50 kg there.
    let (e_light, e_heavy): (f64, f64) = (energies.iter().sum(), heavy_energies.iter().sum());
    assert!(e_heavy > 3.0 * e_light, "{e_heavy} J against {e_light} J");
    // With a budget: its factor and the energy spent so far (kJ).
    let (env, frames, energies) = run((10.0, 50.0), BudgetRule::Factor { factor: 2.0 });
    let mut spent = 0.0;
    for (obs, e) in frames.iter().zip(&energies) {
        spent += e;
        assert_eq!((at(obs, "budget.on"), at(obs, "budget.factor")), (1.0, 2.0));
        assert!((at(obs, "budget.spent_kj") as f64 - 1e-3 * spent).abs() < 1e-6);
    }
    assert!(env.obs().iter().all(|v| v.is_finite()));
    // A budget of a factor of the least energy does not tell the masses either (its joules would:
    // twice the 10 kg box's least energy, or twice the 20 kg box's), nor does setting it after
    // the reset leave the start's frames apart.
    let start = |masses: (f64, f64)| run(masses, BudgetRule::Factor { factor: 2.0 }).1[0].clone();
    assert_eq!(start((10.0, 50.0)), start((20.0, 50.0)));
    let mut cfg = TaskConfig::mass().only_configuration(0).unwrap();
    cfg.observation = ObservationFrame::SceneNoMass;
    cfg.start_noise = 0.0;
    let mut env = Env::new(cfg, CostVariant::None).unwrap();
    env.reset(0).unwrap();
    env.set_budget(BudgetRule::Factor { factor: 2.0 }).unwrap();
    assert_eq!(env.obs(), &start((10.0, 50.0))[..]);
    assert_eq!(ObservationFrame::parse("scene-no-mass").unwrap(), ObservationFrame::SceneNoMass);
}

#[test]
fn drawn_layouts_draw_a_scene_per_reset() {
    let mut cfg = TaskConfig::friction();
    cfg.layout = Layout::Drawn { scenes: SceneDistribution::friction() };
    cfg.observation = ObservationFrame::Scene;
    let mut env = Env::new(cfg.clone(), CostVariant::None).unwrap();
    env.reset(5).unwrap();
    let first = env.config().clone();
    let obs = env.obs().to_vec();
    assert_eq!(first.layout, Layout::Fixed);
    SceneDistribution::friction().check(&first).unwrap();
    env.reset(6).unwrap();
    assert_ne!(env.config(), &first);
    env.reset(5).unwrap();
    assert_eq!(env.config(), &first);
    assert_eq!(env.obs(), &obs[..]);
    assert!(env.reset_with(5, Some(0)).is_err(), "no numbered configurations");
    assert_eq!(env.task().layout, cfg.layout);
}

#[test]
fn a_policy_file_written_for_another_observation_layout_is_refused() {
    let recipe = Recipe {
        drawn_scenes: true,
        observation: Some(ObservationFrame::Scene),
        steps: 256,
        ppo: pushwork::train::PpoOverrides {
            num_envs: Some(1),
            minibatch_size: Some(64),
            ..Default::default()
        },
        ..Recipe::new("friction", CostVariant::None)
    };
    let trained = recipe.train("test".into(), |_| {}).unwrap();
    let text = trained.file.to_json().unwrap();
    let file = PolicyFile::from_json(&text).unwrap();
    assert_eq!(file.observation, observation_names(file.task_config.as_ref().unwrap()));
    let mut other = file.clone();
    other.observation.swap(0, 5);
    let err = PolicyFile::from_json(&other.to_json().unwrap()).unwrap_err().to_string();
    assert!(err.contains("observation") && err.contains("layout"), "{err}");
}

/// An untrained policy (one hidden layer of 16) for `cfg`'s observation, from `seed`.
fn untrained(cfg: &TaskConfig, seed: u64) -> Policy {
    let env = Env::new(cfg.clone(), CostVariant::None).unwrap();
    Policy::new(env.observation_size(), 4, &[16], &mut SeededRng::seed_from_u64(seed))
}

#[test]
fn evaluation_draws_scenes_and_measures_each_episode_against_its_own_budget() {
    let mut cfg = TaskConfig::friction();
    cfg.observation = ObservationFrame::Scene;
    let policy = untrained(&cfg, 1);
    let opts = EvalOptions {
        episodes: 6,
        start_noise: 0.0,
        scenes: EvalScenes::Random { seed: 40 },
        budget_rule: BudgetRule::Factor { factor: 2.0 },
        trajectories: true,
        ..Default::default()
    };
    let report = evaluate(&policy, &cfg, CostVariant::None, &opts).unwrap();
    let d = SceneDistribution::friction();
    for (i, run) in report.runs.iter().enumerate() {
        let scene = run.scene.as_ref().unwrap();
        assert_eq!(scene.floor, d.draw_seeded(&cfg, 40 + i as u64).unwrap().floor);
        let s = run.summary;
        assert!((s.budget.unwrap() - 2.0 * s.least_energy).abs() < 1e-9);
        assert_eq!(run.box_least.len(), 1);
        assert!(
            run.straight_energy >= s.least_energy * (1.0 - 1e-9),
            "{} < {}",
            run.straight_energy,
            s.least_energy
        );
    }
    let within = report.runs.iter().filter(|r| r.summary.pushing_energy <= r.summary.budget.unwrap()).count();
    assert_eq!(report.within_budget, within as f64 / 6.0);
    // Drawn scenes take no edits.
    let bad =
        EvalOptions { edits: pushwork::task::Edits { mu_below: Some(0.3), ..Default::default() }, ..opts };
    assert!(evaluate(&policy, &cfg, CostVariant::None, &bad).is_err());
}

/// `detour_gain` evaluates over the drawn scenes where a detour along the slippery band pays
/// that much, and only there; a recipe trains on a share of them; both are refused elsewhere.
#[test]
fn evaluation_and_training_take_the_scenes_where_a_detour_pays() {
    let mut cfg = TaskConfig::friction();
    cfg.observation = ObservationFrame::Scene;
    let policy = untrained(&cfg, 2);
    let opts = EvalOptions {
        episodes: 6,
        start_noise: 0.0,
        scenes: EvalScenes::Random { seed: 91 },
        detour_gain: Some(1.3),
        trajectories: true,
        ..Default::default()
    };
    let report = evaluate(&policy, &cfg, CostVariant::None, &opts).unwrap();
    for run in &report.runs {
        assert!(run.slippery_reaches_goal, "{:?}", run.scene.as_ref().unwrap().floor);
        assert!(
            run.straight_energy >= 1.3 * run.summary.least_energy,
            "{} {}",
            run.straight_energy,
            run.summary.least_energy
        );
    }
    let plain =
        evaluate(&policy, &cfg, CostVariant::None, &EvalOptions { detour_gain: None, ..opts.clone() })
            .unwrap();
    assert!(plain.runs.iter().filter(|r| r.straight_energy >= 1.3 * r.summary.least_energy).count() < 6);
    for (bad, why) in [
        (EvalOptions { scenes: EvalScenes::Task, ..opts.clone() }, "drawn scenes"),
        (EvalOptions { detour_gain: Some(0.9), ..opts.clone() }, "detour_gain"),
        (EvalOptions { detour_gain: Some(f64::NAN), ..opts.clone() }, "detour_gain"),
    ] {
        let e = evaluate(&policy, &cfg, CostVariant::None, &bad).unwrap_err().to_string();
        assert!(e.contains("detour_gain") && e.contains(why), "{e}");
    }
    let mass = TaskConfig::mass();
    let mass_policy = Policy::new(
        Env::new(mass.clone(), CostVariant::None).unwrap().observation_size(),
        4,
        &[8],
        &mut SeededRng::seed_from_u64(3),
    );
    let e = evaluate(&mass_policy, &mass, CostVariant::None, &EvalOptions { episodes: 1, ..opts.clone() })
        .unwrap_err();
    assert!(e.to_string().contains("friction task"), "{e}");
    // Training: the recipe's share and gain reach the distribution and its command.
    let recipe = Recipe {
        drawn_scenes: true,
        observation: Some(ObservationFrame::Scene),
        detour_share: 0.3,
        detour_gain: 1.2,
        ..Recipe::new("friction", CostVariant::None)
    };
    let Layout::Drawn { scenes } = recipe.task_config().unwrap().layout else { panic!("drawn") };
    assert_eq!((scenes.detour_share, scenes.detour_gain), (0.3, 1.2));
    assert!(recipe.command("p.json").contains("--detour-share 0.3 --detour-gain 1.2"));
    let fixed = Recipe { drawn_scenes: false, ..recipe.clone() };
    assert!(fixed.validate().unwrap_err().to_string().contains("detour_share"));
    let on_mass = Recipe { task: "mass".into(), ..recipe };
    let e = on_mass.task_config().map(|_| ()).and_then(|_| on_mass.validate()).unwrap_err().to_string();
    assert!(e.contains("detour_share"), "{e}");
}

#[test]
fn a_recipe_trains_on_its_tasks_named_scenes_beside_the_drawn_ones() {
    use pushwork::train::paper_scene_names;
    assert_eq!(paper_scene_names("friction"), vec!["friction".to_string()]);
    let mass: Vec<String> = (0..8).map(|k| format!("mass-{k}")).collect();
    assert_eq!(paper_scene_names("mass"), mass, "the mass task's own layouts, not mass-near's");
    assert!(paper_scene_names("mass-near").iter().all(|n| n.starts_with("mass-near-")));
    let recipe = Recipe {
        drawn_scenes: true,
        observation: Some(ObservationFrame::Scene),
        named_share: 0.25,
        named_noise: 0.1,
        ..Recipe::new("mass", CostVariant::None)
    };
    let Layout::Drawn { scenes } = recipe.task_config().unwrap().layout else { panic!("drawn") };
    assert_eq!((scenes.named, scenes.named_share, scenes.named_noise), (mass, 0.25, 0.1));
    assert!(recipe.command("p.json").contains("--named-share 0.25 --named-noise 0.1"));
    // Named scenes are members of drawn scenes only; evaluating over drawn scenes leaves them out.
    let fixed = Recipe { drawn_scenes: false, ..recipe.clone() };
    assert!(fixed.validate().unwrap_err().to_string().contains("named_share"));
    let noise_only = Recipe { named_share: 0.0, ..fixed };
    assert!(noise_only.validate().unwrap_err().to_string().contains("named_noise"));
    let bad = Recipe { named_share: 1.5, ..recipe };
    assert!(bad.validate().unwrap_err().to_string().contains("named_share"));
    let mut cfg = TaskConfig::friction();
    cfg.observation = ObservationFrame::Scene;
    let d = SceneDistribution::friction();
    cfg.layout = Layout::Drawn {
        scenes: SceneDistribution { named: vec!["friction".into()], named_share: 1.0, ..d.clone() },
    };
    let policy = untrained(&cfg, 1);
    let opts = EvalOptions {
        episodes: 3,
        scenes: EvalScenes::Random { seed: 7 },
        trajectories: true,
        ..Default::default()
    };
    let report = evaluate(&policy, &cfg, CostVariant::None, &opts).unwrap();
    for (i, run) in report.runs.iter().enumerate() {
        let scene = run.scene.as_ref().unwrap();
        assert_eq!(scene.floor, d.draw_seeded(&cfg, 7 + i as u64).unwrap().floor);
        assert_ne!(scene.floor, TaskConfig::friction().floor);
    }
}

/// Every object of `value` as JSON, with one key it does not know added: each must be refused,
/// naming the key (a misspelt option is an error at any depth, also inside a tagged enum such
/// as a task's goal, reward or layout, or a budget rule).
fn refuses_an_unknown_key_in_every_object<T: serde::Serialize + serde::de::DeserializeOwned>(
    value: &T,
    what: &str,
) {
    fn objects(v: &serde_json::Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        match v {
            serde_json::Value::Object(m) => {
                out.push(path.clone());
                for (k, x) in m {
                    path.push(k.clone());
                    objects(x, path, out);
                    path.pop();
                }
            }
            serde_json::Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    path.push(i.to_string());
                    objects(x, path, out);
                    path.pop();
                }
            }
            _ => {}
        }
    }
    let json = serde_json::to_value(value).unwrap();
    assert!(serde_json::from_value::<T>(json.clone()).is_ok(), "{what} reads back");
    let mut paths = vec![];
    objects(&json, &mut vec![], &mut paths);
    assert!(paths.len() > 3, "{what}: {} objects", paths.len());
    for path in paths {
        let mut bad = json.clone();
        let mut at = &mut bad;
        for k in &path {
            at = match at {
                serde_json::Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
                other => other.get_mut(k).unwrap(),
            };
        }
        at.as_object_mut().unwrap().insert("no_such_option".into(), serde_json::json!(1));
        let text = serde_json::to_string(&bad).unwrap();
        match serde_json::from_str::<T>(&text) {
            Ok(_) => panic!("{what}: an unknown key at /{} was accepted", path.join("/")),
            Err(e) => assert!(e.to_string().contains("no_such_option"), "{what} /{}: {e}", path.join("/")),
        }
    }
}

#[test]
fn an_unknown_key_is_refused_at_every_depth_of_tasks_budgets_and_recipes() {
    let mut drawn = TaskConfig::friction();
    drawn.layout = Layout::Drawn { scenes: SceneDistribution::friction() };
    let mut drawn_mass = TaskConfig::mass();
    drawn_mass.layout = Layout::Drawn { scenes: SceneDistribution::mass() };
    for (cfg, what) in [
        (TaskConfig::friction(), "friction"),
        (TaskConfig::mass(), "mass"),
        (TaskConfig::mass_near(), "mass-near"),
        (drawn, "drawn friction"),
        (drawn_mass, "drawn mass"),
    ] {
        refuses_an_unknown_key_in_every_object(&cfg, what);
    }
    for rule in
        [BudgetRule::Joules { joules: 90.0 }, BudgetRule::Factor { factor: 1.3 }, BudgetRule::TRAINING]
    {
        let recipe = Recipe {
            budget_rule: rule,
            drawn_scenes: true,
            scene: Some(TaskConfig::mass()),
            ..Recipe::default()
        };
        refuses_an_unknown_key_in_every_object(&recipe, "recipe");
    }
    let options = EvalOptions { scenes: EvalScenes::Random { seed: 3 }, ..EvalOptions::default() };
    refuses_an_unknown_key_in_every_object(&options, "eval options");
}

#[test]
fn a_tagged_option_reads_its_defaults_and_refuses_another_kinds_field() {
    let layout: Layout = serde_json::from_str(r#"{"kind":"turned","headings":[0.5]}"#).unwrap();
    assert_eq!(layout, Layout::Turned { headings: vec![0.5], swap: true });
    let layout: Layout = serde_json::from_str(r#"{"headings":[0.5],"swap":false,"kind":"turned"}"#).unwrap();
    assert_eq!(layout, Layout::Turned { headings: vec![0.5], swap: false });
    let err = serde_json::from_str::<Layout>(r#"{"kind":"fixed","headings":[0.5]}"#).unwrap_err().to_string();
    assert!(err.contains("unknown field `headings`: kind `fixed` has no field besides `kind`"), "{err}");
    let err = serde_json::from_str::<BudgetRule>(r#"{"kind":"factor","factor":{"min":1,"max":2}}"#)
        .unwrap_err()
        .to_string();
    assert!(err.contains("`factor` of kind `factor` must be a number"), "{err}");
    let rule: BudgetRule = serde_json::from_str(r#"{"kind":"factor","factor":2}"#).unwrap();
    assert_eq!(rule, BudgetRule::Factor { factor: 2.0 });
}

#[test]
fn the_quicker_box_is_also_counted_where_it_is_not_the_lightest() {
    use pushwork::env::EpisodeSummary;
    use pushwork::eval::{EvalEpisode, EvalReport};
    // Box 0 light, box 1 heavy; `steps` are the scripted pushes' (box 0, box 1).
    let episode = |steps: [u32; 2], pushed: usize, success: bool| EvalEpisode {
        summary: EpisodeSummary { success, pushed_out: Some(pushed), ..Default::default() },
        robot_path: vec![],
        box_paths: vec![],
        scene: None,
        box_least: vec![20.0, 100.0],
        masses: vec![10.0, 50.0],
        straight_energy: f64::NAN,
        slippery_reaches_goal: false,
        scripted_steps: steps.iter().map(|&s| Some(s)).collect(),
        actions: vec![],
    };
    let runs = vec![
        episode([30, 60], 0, true), // light and quick agree: pushed the light one
        episode([30, 60], 0, true),
        episode([30, 60], 0, true),
        episode([60, 30], 0, true), // the heavy box is quicker: pushed the light one
        episode([60, 30], 1, true), // ... pushed the heavy, quicker one
        episode([60, 30], 0, true),
        episode([60, 30], 1, false), // a failure counts in neither
        episode([30, 31], 1, true),  // within 10%: no quicker box
    ];
    let task = TaskConfig::named("mass").unwrap();
    let report = EvalReport::of(&task, runs, None);
    assert!((report.quicker_rate - 4.0 / 6.0).abs() < 1e-12, "{}", report.quicker_rate);
    let (rate, n) = report.quicker_where_heavier();
    assert_eq!(n, 3);
    assert!((rate - 1.0 / 3.0).abs() < 1e-12, "{rate}");
    let none = EvalReport::of(&task, vec![episode([30, 60], 0, true)], None);
    let (rate, n) = none.quicker_where_heavier();
    assert_eq!(n, 0);
    assert!(rate.is_nan());
}

#[test]
fn under_a_budget_only_the_light_box_fits_the_approach_shaping_leads_to_the_light_box() {
    use pushwork::task::boxes_within;
    // mass-near: the 50 kg box 0.9 m straight ahead of the robot, the 10 kg one 0.9 m to its
    // left. Driving forward nears the heavy box and leaves the light one further away.
    let forward = |budget| {
        let mut cfg = TaskConfig::named("mass-near").unwrap();
        cfg.observation = ObservationFrame::Scene;
        cfg.shaping = 0.0;
        cfg.approach_shaping = 5.0;
        cfg.budget = budget;
        let mut env = Env::new(cfg, CostVariant::None).unwrap();
        env.reset_with(0, Some(0)).unwrap();
        let least = env.box_least_energies().to_vec();
        (least, env.step(0).unwrap().info.shaping)
    };
    let (least, free) = forward(BudgetRule::None);
    assert!(least[1] > 2.0 * least[0], "the heavy box needs more: {least:?}");
    assert!(free > 0.0, "without a budget the nearer box draws it: {free}");
    // Where the budget lets it push the light box only, the step away from it is charged; it
    // was paid as a step towards the nearer box, the heavy one the budget rules out.
    let (_, tight) = forward(BudgetRule::Factor { factor: 1.5 });
    assert!(tight < 0.0, "at 1.5x the least energy: {tight}");
    let (_, loose) = forward(BudgetRule::Factor { factor: 2.5 * least[1] / least[0] });
    assert!((loose - free).abs() < 1e-12, "where both fit: {loose} against {free}");
    assert_eq!(boxes_within(&least, None), 0b11);
    assert_eq!(boxes_within(&least, Some(1.5 * least[0])), 0b01);
    assert_eq!(boxes_within(&[50.0, 20.0], Some(30.0)), 0b10);
    assert_eq!(boxes_within(&least, Some(0.5 * least[0])), 0b11, "none fits: every box");
}

#[test]
fn the_approach_shaping_of_a_circle_measures_to_the_nearest_candidate_box() {
    use pushwork::math::DVec2;
    use pushwork::sim::Footprint;
    use pushwork::task::distance_to_work;
    let cfg = TaskConfig::named("mass").unwrap();
    let near = Footprint { centre: DVec2::new(0.9, 0.0), angle: 0.0, half_x: 0.2265, half_y: 0.4835 };
    let far = Footprint { centre: DVec2::new(0.0, -1.2), ..near };
    let at = |c: u32| distance_to_work(&cfg, DVec2::ZERO, &[near, far], c);
    assert!((at(0b11) - 0.9).abs() < 1e-12, "{}", at(0b11));
    assert!((at(0b10) - 1.2).abs() < 1e-12, "only the far box: {}", at(0b10));
    // A goal region's work is box 0, whatever the candidates.
    let friction = TaskConfig::friction();
    assert!((distance_to_work(&friction, DVec2::new(0.9, 1.0), &[near], 0b0) - 1.0).abs() < 1e-12);
}
