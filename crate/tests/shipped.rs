//! The policies shipped in `web/policies/` (made by `scripts/make-policies.sh`) still load, record
//! the command the script ran, and still behave as the lab and the README say: the paper's
//! friction pair differs visibly (the budget policy keeps the box off the rough band and spends
//! less), in mass-near the no-cost policy pushes the heavy box and the budget policies the light
//! one, the paper's mass policies succeed in every configuration and with the masses swapped, and
//! the physics-aware mass policy pushes the lighter box wherever the boxes are and spends less at a
//! budget. Evaluation seeds here are used by no other test.
#![cfg(not(target_arch = "wasm32"))]

use std::collections::BTreeMap;

use pushwork::eval::{evaluate, EvalOptions, EvalReport, EvalScenes};
use pushwork::io::PolicyFile;
use pushwork::task::{named_scene, scene_names, BudgetRule, Edits, SceneDistribution, TaskConfig};

fn root() -> String {
    format!("{}/..", env!("CARGO_MANIFEST_DIR"))
}

fn load(name: &str) -> PolicyFile {
    let path = format!("{}/web/policies/{name}.json", root());
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    PolicyFile::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn run_with(file: &PolicyFile, episodes: usize, seed: u64, edits: Edits) -> EvalReport {
    let task = file.task_config.clone().expect("a pushing-task policy");
    let opts = EvalOptions {
        episodes,
        seed,
        start_noise: 0.05,
        trajectories: true,
        edits,
        ..EvalOptions::default()
    };
    evaluate(&file.policy, &task, file.cost.unwrap(), &opts).unwrap()
}

fn run(file: &PolicyFile, episodes: usize) -> EvalReport {
    run_with(file, episodes, 31337, Edits::default())
}

/// The flags of a command line as (flag, value) pairs, order-free (`--quiet` dropped).
fn flags(command: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let words: Vec<&str> = command.split_whitespace().filter(|w| *w != "--quiet").collect();
    let mut i = 0;
    while i < words.len() {
        if let Some(flag) = words[i].strip_prefix("--") {
            let value = words.get(i + 1).filter(|w| !w.starts_with("--")).copied().unwrap_or("");
            i += if value.is_empty() { 1 } else { 2 };
            out.insert(flag.to_string(), value.to_string());
        } else {
            i += 1;
        }
    }
    out
}

/// The policies `scripts/make-policies.sh` makes, with the flags it passes.
fn script_policies() -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(format!("{}/scripts/make-policies.sh", root())).unwrap();
    text.lines()
        .filter_map(|l| {
            let l = l.trim();
            let (name, args) = l.strip_prefix('[')?.split_once("]=\"")?;
            Some((name.to_string(), args.trim_end_matches('"').to_string()))
        })
        .collect()
}

#[test]
fn every_shipped_policy_is_made_by_the_script_and_listed_in_the_index() {
    let script = script_policies();
    assert!(script.len() >= 8, "{script:?}");
    let index: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{}/web/policies/index.json", root())).unwrap(),
    )
    .unwrap();
    let mut listed: Vec<String> = vec![];
    for (task, spec) in index["tasks"].as_object().unwrap() {
        assert!(spec["note"].as_str().unwrap().len() > 80, "{task}: write a real note");
        for p in spec["policies"].as_array().unwrap() {
            let id = p["id"].as_str().unwrap();
            assert_eq!(p["file"].as_str().unwrap(), format!("{id}.json"));
            assert!(p["label"].as_str().unwrap().len() > 3);
            let f = load(id);
            // A physics-aware policy (the scene observation) is also listed in the tasks whose
            // scenes are in its task's distribution (mass-near's in mass's).
            let aware = f.task_config.as_ref().is_some_and(|t| t.observation.sees_scene());
            if aware && &f.task != task {
                let own = SceneDistribution::for_task(&TaskConfig::named(&f.task).unwrap());
                for name in scene_names().iter().filter(|n| n.starts_with(&format!("{task}-")) || *n == task)
                {
                    own.check(&named_scene(name).unwrap())
                        .unwrap_or_else(|e| panic!("{id} in {task}: {name}: {e}"));
                }
            } else {
                assert_eq!(&f.task, task, "{id}");
            }
            if !listed.iter().any(|l| l == id) {
                listed.push(id.to_string());
            }
        }
        for d in spec["default"].as_array().unwrap() {
            assert!(listed.contains(&d.as_str().unwrap().to_string()), "{task}: default {d} is not listed");
        }
    }
    for (name, args) in &script {
        assert!(listed.contains(name), "{name} is made but not listed in index.json");
        let f = load(name);
        let mut want = flags(args);
        want.entry("start-noise".into()).or_insert_with(|| "0.05".into());
        want.insert("out".into(), format!("web/policies/{name}.json"));
        // A scene file (mass-aware's reward) is recorded as `--scene scene.json`, the scene itself
        // as the task the file trained on: the file's task is the script's scene with the
        // recipe's flags laid over it.
        if let Some(path) = want.get("scene").cloned() {
            let text = std::fs::read_to_string(format!("{}/{path}", root())).unwrap();
            let scene = TaskConfig::from_json(&text).unwrap();
            let trained = f.task_config.as_ref().expect("a pushing-task policy");
            assert_eq!(scene.reward, trained.reward, "{name}: the reward of {path}");
            let named = TaskConfig::named(&f.task).unwrap();
            assert_eq!(
                TaskConfig { reward: named.reward, ..scene },
                named,
                "{name}: {path} is the task but for its reward"
            );
            want.insert("scene".into(), "scene.json".into());
        }
        let mut got = flags(&f.command);
        // The recorded command also spells out the defaults it ran with.
        got.retain(|k, _| want.contains_key(k) || !["cost", "seed"].contains(&k.as_str()));
        assert_eq!(got, want, "{name}: the file records `{}`", f.command);
    }
    for id in &listed {
        assert!(script.contains_key(id), "{id} is listed but not made by the script");
    }
}

#[test]
fn the_papers_budget_pair_differs_the_budget_policy_keeps_off_the_rough_band_and_spends_less() {
    let (a, b) = (load("friction-budget-90"), load("friction-none"));
    let (ra, rb) = (run(&a, 20), run(&b, 20));
    assert!(
        ra.success_rate >= 0.9 && rb.success_rate >= 0.9,
        "success {} {}",
        ra.success_rate,
        rb.success_rate
    );
    // The engine's measure (EvalReport::mean_rough_path, by the footprint's share on the rough
    // band). Measured here, over these 20 episodes: 0.556 m against 0.732 m, 1.32x; the threshold leaves room
    // for another platform's last bits, not for another behaviour.
    let (pa, pb) = (ra.mean_rough_path, rb.mean_rough_path);
    assert!(pb >= 1.2 * pa, "rough-band box path: budget {pa:.2} m, no cost {pb:.2} m");
    assert!(
        ra.mean_energy <= 0.95 * rb.mean_energy,
        "energy: budget {} J, no cost {} J",
        ra.mean_energy,
        rb.mean_energy
    );
    // The paper's variant, one click away in the lab, succeeds too.
    let paper = run(&load("friction-pushing-running"), 10);
    assert!(paper.success_rate >= 0.9, "pushing-running success {}", paper.success_rate);
}

#[test]
fn mass_near_default_pair_pushes_different_boxes() {
    let budget = run(&load("mass-near-budget-60"), 20);
    let none = run(&load("mass-near-none"), 20);
    assert!(
        budget.success_rate >= 0.9 && none.success_rate >= 0.9,
        "{} {}",
        budget.success_rate,
        none.success_rate
    );
    assert!(none.heavy_rate >= 0.9, "no-cost heavy share {}", none.heavy_rate);
    assert!(budget.heavy_rate <= 0.1, "budget heavy share {}", budget.heavy_rate);
    assert!(budget.mean_energy <= 60.0, "budget policy energy {}", budget.mean_energy);
}

#[test]
fn mass_policies_succeed_in_every_configuration_and_with_the_masses_swapped() {
    for name in ["mass-none", "mass-pushing-running"] {
        let f = load(name);
        let count = f.task_config.as_ref().unwrap().configuration_count();
        assert!(count >= 8, "{name}: {count} configurations");
        for (edits, what) in [
            (Edits::default(), "as shipped"),
            (Edits { masses: Some(vec![200.0, 10.0]), ..Edits::default() }, "masses 200 kg and 10 kg"),
        ] {
            let r = run_with(&f, 4 * count, 2718, edits);
            for c in &r.configurations {
                assert!(
                    c.successes as f64 >= 0.75 * c.episodes as f64,
                    "{name}, {what}: configuration {} succeeded {} of {}",
                    c.configuration,
                    c.successes,
                    c.episodes
                );
            }
            assert!(r.success_rate >= 0.9, "{name}, {what}: success {}", r.success_rate);
        }
    }
}

/// Greedy episodes of a physics-aware policy in `scenes`, each with the budget `rule` ("none",
/// "1.5x", ...), from `seed`.
fn aware(
    file: &PolicyFile,
    scenes: EvalScenes,
    rule: &str,
    episodes: usize,
    seed: u64,
    edits: Edits,
) -> EvalReport {
    let task = file.task_config.clone().expect("a pushing-task policy");
    let opts = EvalOptions {
        episodes,
        seed,
        start_noise: if matches!(scenes, EvalScenes::Random { .. }) { 0.0 } else { 0.05 },
        budget_rule: BudgetRule::parse(rule).unwrap(),
        edits,
        scenes,
        ..EvalOptions::default()
    };
    evaluate(&file.policy, &task, file.cost.unwrap(), &opts).unwrap()
}

fn named(name: &str) -> EvalScenes {
    EvalScenes::Named { name: name.into() }
}

#[test]
fn the_physics_aware_mass_policy_pushes_the_lighter_box_whatever_the_masses_and_their_places() {
    let f = load("mass-aware");
    // Drawn scenes (masses 5 to 100 kg in either order, anywhere in a circle anywhere in the room):
    // measured over 200 scenes from scene seed 1000, success 0.96, the lightest box in 0.99; over
    // these 60, 0.98 (0.88 for the recipe's file before the fine-tunes for time).
    let r = aware(&f, EvalScenes::Random { seed: 5151 }, "none", 60, 77, Edits::default());
    assert!(r.success_rate >= 0.65, "drawn scenes: success {}", r.success_rate);
    assert!(r.lighter_rate >= 0.9, "drawn scenes: lighter box in {}", r.lighter_rate);
    // The lab's mass-near scene, as shipped and with the masses swapped (the 10 kg box now ahead):
    // the shipped no-cost policy of that scene fails once they are swapped; this one follows the
    // light box (measured 1.00 both ways).
    for masses in [None, Some(vec![50.0, 10.0])] {
        let edits = Edits { masses: masses.clone(), ..Edits::default() };
        let r = aware(&f, named("mass-near-0"), "none", 20, 606, edits);
        assert!(r.success_rate >= 0.9, "mass-near, masses {masses:?}: success {}", r.success_rate);
        assert!(r.lighter_rate >= 0.9, "mass-near, masses {masses:?}: lighter box in {}", r.lighter_rate);
    }
}

#[test]
fn the_physics_aware_mass_policy_spends_less_under_a_budget_and_keeps_it() {
    let f = load("mass-aware");
    // The paper's eight layouts, 20 episodes each (measured from seeds 909, 999, 2718 and 4321):
    // without a budget 37.7 to 38.2 J on average (per seed; per layout 1.46x to 1.59x the least
    // energy of 24.7 to 25.3 J, seed 909), so twice the least energy hardly binds (0.99x the
    // energy without); at 1.75x it spends
    // 0.96x to 0.97x, success and within the budget 1.00 in every layout; at 1.5x it succeeds in
    // only 0.40 to 0.60 of some layouts (seed 909, docs/training.md).
    let (mut free_sum, mut held_sum) = (0.0, 0.0);
    for k in 0..8 {
        let scene = format!("mass-{k}");
        let free = aware(&f, named(&scene), "none", 20, 4321, Edits::default());
        let loose = aware(&f, named(&scene), "2x", 20, 4321, Edits::default());
        let held = aware(&f, named(&scene), "1.75x", 20, 4321, Edits::default());
        for (what, r) in [("none", &free), ("2x", &loose), ("1.75x", &held)] {
            assert!(r.success_rate >= 0.9, "{scene} at {what}: success {}", r.success_rate);
        }
        for (what, r) in [("2x", &loose), ("1.75x", &held)] {
            assert!(r.within_budget >= 0.9, "{scene} at {what}: within budget {}", r.within_budget);
        }
        free_sum += free.mean_energy;
        held_sum += held.mean_energy;
    }
    assert!(
        held_sum <= 0.98 * free_sum,
        "{} J at 1.75x against {} J without a budget",
        held_sum / 8.0,
        free_sum / 8.0
    );
}

#[test]
fn the_physics_aware_friction_policy_plays_drawn_scenes_and_spends_less_at_a_budget() {
    let f = load("friction-aware");
    // Drawn scenes (any box place and angle, any band line, either band rough, mu 0.05 to 1):
    // measured over 200 scenes from scene seed 1000, success 0.93 without a budget (171.8 J) and
    // 0.94 at twice the least energy (163.1 J, 1.30x the least, within the budget in 0.99); over
    // 60 scenes from seeds 7373, 4242 and 9090: 0.95 to 0.98 and 0.90 to 0.98 (within 0.95 to 1.00).
    let free = aware(&f, EvalScenes::Random { seed: 7373 }, "none", 60, 11, Edits::default());
    let held = aware(&f, EvalScenes::Random { seed: 7373 }, "2x", 60, 11, Edits::default());
    assert!(free.success_rate >= 0.9, "drawn scenes: success {}", free.success_rate);
    assert!(held.success_rate >= 0.9, "drawn scenes at 2x: success {}", held.success_rate);
    assert!(held.within_budget >= 0.9, "drawn scenes at 2x: within budget {}", held.within_budget);
    assert!(
        held.mean_energy < free.mean_energy && held.mean_energy_ratio <= 1.45,
        "drawn scenes: {} J ({}x the least) at 2x against {} J without a budget",
        held.mean_energy,
        held.mean_energy_ratio,
        free.mean_energy
    );
}

/// With the bands swapped, the box of the policy without a budget (or of the one-scene policy)
/// crosses at least this many times the rough band the budget's box crosses (measured 1.65x to
/// 1.76x for friction-aware without a budget and 2.5x to 2.7x for friction-none, over 30
/// episodes from seeds 999, 2718 and 4040; the lab's fan, fewer episodes, asserts the same in
/// tests/e2e.test.mjs).
const ROUGH_RATIO: f64 = 1.5;

#[test]
fn the_friction_default_pair_the_budget_pane_keeps_its_budget_spends_less_and_follows_the_floor() {
    // The lab's friction default: friction-aware at twice the least energy beside friction-aware
    // without a budget, on evaluation seeds no other test uses. Measured over 30 episodes from
    // seeds 999, 2718 and 4040 (2026-12-24, the remade chain): in the paper's scene success 0.93
    // to 0.97 at 2x, within 1.00; without a budget 1.00 at 113.8 to 123.0 J, at most 1.53x the
    // least energy (80.3 J), so 2x (160.6 J) does not bind there and the pane spends about what
    // the other does; the knob binds below what it spends: 1.75x spends 0.92x to 0.94x, within
    // 0.90 to 0.97. Bands swapped: 2x 1.00 and within 1.00, 0.82x to 0.83x the energy without a
    // budget (113.9 J against 139.0 J from seed 2718). Without a budget it keeps to the slippery
    // band too (its box 1.05 to 1.10 m on the rough band against 0.75 to 0.76 m at 2x): the
    // floor is followed against the paper's one-scene friction-none, one click away, which
    // replays its habit there (221.8 to 238.2 J, its box 2.22 to 2.47 m on the rough band).
    let (f, none) = (load("friction-aware"), load("friction-none"));
    let swapped = Edits { mu_below: Some(0.8), mu_above: Some(0.2), ..Edits::default() };
    let paper = aware(&f, named("friction"), "2x", 30, 2718, Edits::default());
    let free = aware(&f, named("friction"), "none", 30, 2718, Edits::default());
    let tighter = aware(&f, named("friction"), "1.75x", 30, 2718, Edits::default());
    assert!(paper.success_rate >= 0.8, "paper's scene at 2x: success {}", paper.success_rate);
    assert!(paper.within_budget >= 0.85, "paper's scene at 2x: within budget {}", paper.within_budget);
    assert!(free.success_rate >= 0.9, "paper's scene without a budget: success {}", free.success_rate);
    assert!(
        free.mean_energy <= 1.6 * free.mean_least_energy,
        "paper's scene without a budget: {} J, least {} J",
        free.mean_energy,
        free.mean_least_energy
    );
    assert!(
        tighter.mean_energy <= 0.98 * free.mean_energy && tighter.within_budget >= 0.85,
        "paper's scene: {} J at 1.75x (within {}) against {} J without a budget",
        tighter.mean_energy,
        tighter.within_budget,
        free.mean_energy
    );
    let held = aware(&f, named("friction"), "2x", 30, 2718, swapped.clone());
    let loose = aware(&f, named("friction"), "none", 30, 2718, swapped.clone());
    let habit = run_with(&none, 30, 2718, swapped);
    assert!(held.success_rate >= 0.9 && held.within_budget >= 0.9, "bands swapped at 2x: {held:?}");
    assert!(loose.success_rate >= 0.9, "bands swapped without a budget: success {}", loose.success_rate);
    assert!(
        held.mean_energy <= 0.85 * loose.mean_energy && held.mean_rough_path <= loose.mean_rough_path,
        "bands swapped: at 2x {} J ({} m rough), without a budget {} J ({} m rough)",
        held.mean_energy,
        held.mean_rough_path,
        loose.mean_energy,
        loose.mean_rough_path
    );
    assert!(
        held.mean_energy <= 0.85 * habit.mean_energy
            && habit.mean_rough_path >= ROUGH_RATIO * held.mean_rough_path,
        "bands swapped: at 2x {} J ({} m rough), friction-none {} J ({} m rough)",
        held.mean_energy,
        held.mean_rough_path,
        habit.mean_energy,
        habit.mean_rough_path
    );
}

/// The physics-aware recipes the seed sweep trains (`Recipe::aware`) are the ones that made the
/// shipped policies: the first stage of each as `scripts/make-policies.sh` runs it (the shipped
/// files fine-tune it: friction-aware three times, mass-aware twice).
#[test]
fn the_sweeps_physics_aware_recipes_are_the_shipped_ones() {
    use pushwork::train::Recipe;
    let script = std::fs::read_to_string(format!("{}/scripts/make-policies.sh", root())).unwrap();
    for (name, steps) in [("friction-aware", "--steps 24000000"), ("mass-aware", "--steps 14000000")] {
        let stage1 = script.lines().find(|l| l.contains(steps)).expect("the first stage");
        let want = flags(stage1.trim().trim_matches('"'));
        let got = flags(&Recipe::aware(name).unwrap().command("x.json"));
        assert_eq!(got.into_iter().filter(|(k, _)| k != "out").collect::<BTreeMap<_, _>>(), want, "{name}");
    }
    let mass = load("mass-aware");
    assert!(mass.command.contains("--from target/policy-stages/mass-aware-2.json"), "{}", mass.command);
    let e = Recipe::aware("friction-none").unwrap_err().to_string();
    assert!(e.contains("friction-none"), "{e}");
}

/// A short training of each physics-aware recipe (their shipped commands, 65,536 steps) gives the
/// bytes of the engine that trained the shipped files: its digest (FNV-1a of every parameter
/// and normalisation value) is pinned, as the rollouts' are. A change to what a recipe with
/// `--budget-after` trains shows here, where the rollout digests, which never give a budget
/// mid-episode, did not (1100139 let such a budget read a stale energy to go, and the shipped
/// mass-aware's command stopped giving its file). With this engine `scripts/make-policies.sh
/// mass-aware` gives web/policies/mass-aware.json byte for byte (docs/training.md). The
/// mass digest changed on purpose when the approach shaping came to lead only to boxes the budget
/// allows (`task::boxes_within`, CHANGELOG 0.3.0); friction's goal region is unchanged.
#[test]
fn a_short_training_of_the_aware_recipes_gives_the_bytes_of_the_engine_that_trained_them() {
    use pushwork::math::Fnv1a;
    use pushwork::train::Recipe;
    let mut got = vec![];
    for name in ["mass-aware", "friction-aware"] {
        let recipe = Recipe { steps: 65_536, threads: 2, ..Recipe::aware(name).unwrap() };
        let trained = recipe.run(recipe.trainer().unwrap(), recipe.command("p.json"), |_| {}).unwrap();
        let p = &trained.file.policy;
        let mut d = Fnv1a::default();
        for xs in [&p.actor.params, &p.critic.params, &p.obs_mean, &p.obs_std] {
            d.add_f32s(xs);
        }
        got.push(format!("{name} {:016x}", d.0));
    }
    assert_eq!(got, ["mass-aware c2ebffcefa06dab4", "friction-aware 99653997f2a1be30"]);
}
