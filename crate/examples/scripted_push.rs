//! Scripted reference pushes on the friction task, to set a learned policy beside what a
//! hand-written controller reaches: a box path straight along the slippery band, then round the box
//! and straight up (an "L", for a low pushing energy), turning up at a few box positions. Prints
//! the pushing energy, the steps and the paper's return (reward without shaping) of each, and of the
//! policy of a trained file if one is given, under that file's cost variant and running bounds.
//!
//! `cargo run --release --example scripted_push -- [policy.json]`
use pushwork::env::Env;
use pushwork::io::PolicyFile;
use pushwork::math::DVec2;
use pushwork::rl::PolicyScratch;
use pushwork::task::{CostVariant, TaskConfig};

const TURN_TOL: f64 = 0.12;

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

/// Action that drives the robot towards `p` (turn until it faces `p`, then forward).
fn towards(env: &Env, p: DVec2) -> i64 {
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

/// One episode from the plain start with `act` choosing the actions; the env's normaliser is put
/// back afterwards, so every episode sees the same bounds. Prints success, E, steps and return.
fn episode(env: &mut Env, label: &str, mut act: impl FnMut(&Env) -> i64) {
    let bounds = *env.normaliser();
    env.reset(0).unwrap();
    let (mut ret, mut energy, mut steps) = (0.0, 0.0, 0);
    loop {
        let a = act(env);
        let s = env.step(a).unwrap();
        ret += s.reward;
        energy += s.info.pushing_energy;
        steps += 1;
        if s.terminated || s.truncated {
            let ok = s.info.success;
            println!("{label}: success {ok}, E {energy:.1} J, {steps} steps, paper return {ret:.2}");
            break;
        }
    }
    env.set_normaliser(bounds).unwrap();
}

/// The L push with the turn up at box x = `turn_x`, as a controller for [`episode`].
/// (Turning up before x = 1.25, this controller's way round below the box meets it.)
fn l_push(turn_x: f64) -> impl FnMut(&Env) -> i64 {
    let mut phase = 0;
    move |env| {
        let w = env.world().unwrap();
        let (b, _) = w.box_pose(0);
        let (r, _) = w.robot_pose();
        match phase {
            // Push along +x, aiming through the box centre at a point on y = box start y.
            0 if b.x < turn_x => towards(env, DVec2::new(b.x + 1.0, -0.4)),
            // Go round below the box: down to y = -1.15, then along under it.
            1 if r.y > -1.05 => towards(env, DVec2::new(r.x, -1.15)),
            2 if (r.x - b.x).abs() > 0.04 => towards(env, DVec2::new(b.x, -1.15)),
            // Push up through the box centre towards the goal.
            3 => towards(env, DVec2::new(b.x, b.y + 1.0)),
            // A phase is over: stop for one step and go on to the next.
            _ => {
                phase += 1;
                3
            }
        }
    }
}

fn path_arg() -> String {
    std::env::args().nth(1).unwrap_or_default()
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
        // A policy of another observation (the physics-aware `scene` ones) cannot drive this env:
        // say so instead of failing inside the network.
        if f.policy.observation_size() != env.observation_size() {
            eprintln!(
                "{} observes {} inputs, the paper's friction task {}: give a policy trained on it (web/policies/friction-*.json but friction-aware)",
                path_arg(),
                f.policy.observation_size(),
                env.observation_size()
            );
            std::process::exit(2);
        }
        if let Some(n) = f.normalisers.first() {
            env.set_normaliser(*n).unwrap();
            println!("running bounds of the step energy: max {:.3} J", n.step.max);
        }
        let mut scratch = PolicyScratch::default();
        episode(&mut env, "learned policy", |env| f.policy.act_greedy(env.obs(), &mut scratch) as i64);
    }
    for turn_x in [1.25, 1.3, 1.4, 1.5] {
        episode(&mut env, &format!("L push, turn up at box x = {turn_x}"), l_push(turn_x));
    }
}
