//! The policies shipped in `web/policies/` still load and still reach the level the README reports
//! for them, so that an engine change that breaks them is caught: the targets, except the
//! 25% energy gap, which these policies (and the grid) do not reach; the README gives the numbers.
#![cfg(not(target_arch = "wasm32"))]

use pushwork::eval::{evaluate, EvalOptions, EvalReport};
use pushwork::io::PolicyFile;
use pushwork::CostVariant;

fn load(name: &str) -> PolicyFile {
    let path = format!("{}/../web/policies/{name}.json", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    PolicyFile::from_json(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn run(file: &PolicyFile, episodes: usize) -> EvalReport {
    let task = file.task_config.clone().expect("a pushing-task policy");
    let opts = EvalOptions { episodes, seed: 77, start_noise: 0.05, ..EvalOptions::default() };
    evaluate(&file.policy, &task, file.cost.unwrap(), &opts).unwrap()
}

#[test]
fn every_shipped_policy_loads_and_records_its_command() {
    for task in ["friction", "mass"] {
        for v in CostVariant::ALL {
            let f = load(&format!("{task}-{}", v.name()));
            assert_eq!((f.task.as_str(), f.cost), (task, Some(v)));
            assert!(
                f.command.starts_with(&format!("pushwork train --task {task} --cost {}", v.name())),
                "{}",
                f.command
            );
            assert!(f.training.steps <= 1_010_000, "at most 1M steps per run");
        }
    }
}

#[test]
fn shipped_friction_policies_succeed_and_the_cost_aware_one_keeps_to_the_slippery_band() {
    let cost = run(&load("friction-pushing-running"), 10);
    let none = run(&load("friction-none"), 10);
    assert!(cost.success_rate >= 0.9, "cost-aware success {}", cost.success_rate);
    assert!(none.success_rate >= 0.9, "no-cost success {}", none.success_rate);
    assert!(cost.median_alpha >= 0.7, "median alpha {}", cost.median_alpha);
    assert!(
        (cost.success_rate - none.success_rate).abs() <= 0.05,
        "success within 5 points: {} vs {}",
        cost.success_rate,
        none.success_rate
    );
}

#[test]
fn shipped_mass_policies_succeed_and_the_cost_aware_one_avoids_the_heavy_box() {
    let cost = run(&load("mass-pushing-running"), 10);
    let none = run(&load("mass-none"), 10);
    assert!(
        cost.success_rate >= 0.9 && none.success_rate >= 0.9,
        "{} {}",
        cost.success_rate,
        none.success_rate
    );
    assert!(cost.heavy_rate <= 0.1, "heavy box chosen in {}", cost.heavy_rate);
}
