//! Scripted reference pushes on the friction task, to set the learned policies beside what a
//! hand-written controller reaches: a box path straight along the slippery band then straight up
//! (the "L", the lowest pushing energy a disc robot can give), and the same with the turn up
//! started earlier. Prints the pushing energy, the steps and the paper's return (reward without
//! shaping) under running bounds taken from a trained policy file, if one is given.
//!
//! `cargo run --release --example scripted_push -- [policy.json]`
use pushwork::floor::V2;
use pushwork::policy_file::PolicyFile;
use pushwork::{CostVariant, Env, TaskConfig};

const TURN_TOL: f64 = 0.12;

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// Action that drives the robot towards `p` (turn until it faces `p`, then forward).
fn towards(env: &Env, p: V2) -> i64 {
    let (r, h) = env.world().unwrap().robot_pose();
    let d = p - r;
    let err = wrap(d.y.atan2(d.x) - h);
    if err > TURN_TOL {
        1
    } else if err < -TURN_TOL {
        2
    } else {
        0
    }
}

/// Runs the L push with the turn up at box x = `turn_x`; returns (success, E, steps, return).
/// (Turning up before x = 1.25, this controller's way round below the box meets it.)
fn l_push(env: &mut Env, turn_x: f64) -> (bool, f64, u32, f64) {
    env.reset(0).unwrap();
    let (mut ret, mut energy, mut steps) = (0.0, 0.0, 0);
    let mut phase = 0;
    loop {
        let w = env.world().unwrap();
        let (b, _) = w.box_pose(0);
        let (r, _) = w.robot_pose();
        let a = match phase {
            // Push along +x, aiming through the box centre at a point on y = box start y.
            0 if b.x < turn_x => towards(env, V2::new(b.x + 1.0, -0.4)),
            0 => {
                phase = 1;
                3
            }
            // Go round below the box: to a point under its left-lower corner, then under it.
            1 if r.y > -1.05 => towards(env, V2::new(r.x, -1.15)),
            1 => {
                phase = 2;
                3
            }
            2 if (r.x - b.x).abs() > 0.04 => towards(env, V2::new(b.x, -1.15)),
            2 => {
                phase = 3;
                3
            }
            // Push up through the box centre towards the goal.
            _ => towards(env, V2::new(b.x, b.y + 1.0)),
        };
        let s = env.step(a).unwrap();
        ret += s.reward;
        energy += s.info.pushing_energy;
        steps += 1;
        if s.terminated || s.truncated {
            return (s.info.success, energy, steps, ret);
        }
    }
}

fn main() {
    let mut cfg = TaskConfig::friction();
    cfg.shaping = 0.0;
    let file = std::env::args()
        .nth(1)
        .map(|path| PolicyFile::from_json(&std::fs::read_to_string(path).unwrap()).unwrap());
    let variant = file.as_ref().and_then(|f| f.cost).unwrap_or(CostVariant::PushingRunning);
    let mut env = Env::new(cfg, variant).unwrap();
    if let Some(f) = &file {
        env.set_normaliser(f.normalisers[0]).unwrap();
        println!("running bounds of the step energy: max {:.3} J", f.normalisers[0].step.max);
        // The learned policy, greedy, from the same (noise-free) start and bounds.
        let n = *env.normaliser();
        let mut scratch = pushwork::ppo::PolicyScratch::default();
        env.reset(0).unwrap();
        let (mut ret, mut energy, mut steps) = (0.0, 0.0, 0);
        loop {
            let a = f.policy.act_greedy(env.obs(), &mut scratch);
            let s = env.step(a as i64).unwrap();
            ret += s.reward;
            energy += s.info.pushing_energy;
            steps += 1;
            if s.terminated || s.truncated {
                println!(
                    "learned policy: success {}, E {energy:.1} J, {steps} steps, paper return {ret:.2}",
                    s.info.success
                );
                break;
            }
        }
        env.set_normaliser(n).unwrap();
    }
    for turn_x in [1.25, 1.3, 1.4, 1.5] {
        let n = *env.normaliser();
        let (ok, e, steps, ret) = l_push(&mut env, turn_x);
        env.set_normaliser(n).unwrap();
        println!("L push, turn up at box x = {turn_x}: success {ok}, E {e:.1} J, {steps} steps, paper return {ret:.2}");
    }
}
