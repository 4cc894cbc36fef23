//! A hand-written push of the mass task's lighter box over drawn scenes, as a yardstick for what a
//! tight energy budget asks of the robot's four discrete actions. It knows the whole scene: it
//! picks the box face whose normal points most nearly out of the circle (a push square to a face
//! does not turn the box), drives round to a point behind that face (optionally pushed off every
//! box by a repulsion of gain `K`, so that the approach does not brush them), then pushes, steering
//! half-way between the face normal and the box centre. Prints the share of scenes whose push
//! succeeds within 1.2, 1.3, 1.5 and 2 times the box's least energy (`task::box_energy_to_go` at
//! the start: the straight radial push), and the median and 90th percentile of that ratio over
//! the successes.
//!
//! `cargo run --release --example mass_push_yardstick -- POLICY [SCENES] [SCENE_SEED] [K]`
//! (defaults 200, 1000 and 2): the scenes of `pushwork eval --policy POLICY --scenes random
//! --scene-seed 1000 --episodes 200 --start-noise 0`, drawn from the policy's distribution.
use pushwork::env::Env;
use pushwork::io::PolicyFile;
use pushwork::math::DVec2;
use pushwork::task::{BudgetRule, CostVariant, Goal, Layout, SceneDistribution, TaskConfig};

/// Heading error (rad) within which the push drives forward; a turn action turns about 0.1 rad a
/// step, so a tighter tolerance oscillates.
const TURN_TOL: f64 = 0.12;

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

fn steer(heading: f64, want: f64) -> i64 {
    let e = wrap(want - heading);
    if e > TURN_TOL {
        1
    } else if e < -TURN_TOL {
        2
    } else {
        0
    }
}

/// One scripted push of box `target`; the pushing energy over the box's least energy, or None if
/// it does not push that box out within the episode.
fn push(cfg: &TaskConfig, seed: u64, repulsion: f64) -> Option<f64> {
    let mut env = Env::new(cfg.clone(), CostVariant::None).ok()?;
    env.reset(seed).ok()?;
    let least = env.box_least_energies().to_vec();
    let target = if least[0] <= least[1] { 0 } else { 1 };
    let o = env.config().circle_centre();
    let bx = cfg.boxes[target];
    let rr = cfg.robot.radius;
    let (b0, angle) = env.world()?.box_pose(target);
    let out = b0 - o;
    let radial = if out.length() > 1e-9 { out * (1.0 / out.length()) } else { DVec2::new(1.0, 0.0) };
    let (ax, ay) = (DVec2::new(angle.cos(), angle.sin()), DVec2::new(-angle.sin(), angle.cos()));
    let faces =
        [(ax, bx.size_x / 2.0), (-ax, bx.size_x / 2.0), (ay, bx.size_y / 2.0), (-ay, bx.size_y / 2.0)];
    let (normal, half) = faces.into_iter().max_by(|a, b| a.0.dot(radial).total_cmp(&b.0.dot(radial)))?;
    let clear = 0.5 * bx.size_x.hypot(bx.size_y) + rr + 0.05;
    let side = DVec2::new(-normal.y, normal.x);
    // 0: decide the way round; 1: to the box's side; 2: behind the face; 3: push.
    let mut phase = 0;
    let mut energy = 0.0;
    loop {
        let w = env.world()?;
        let (r, h) = w.robot_pose();
        let (b, _) = w.box_pose(target);
        let behind = b - normal * (half + rr + 0.05);
        if phase == 0 {
            let in_front = (r - b).dot(normal) > -(half + rr) && (r - b).length() < clear + 0.3;
            phase = if in_front { 1 } else { 2 };
        }
        let goal = match phase {
            1 => {
                let s = if (r - b).dot(side) >= 0.0 { 1.0 } else { -1.0 };
                let p = b + side * (s * clear);
                if (p - r).length() < 0.08 {
                    phase = 2;
                }
                p
            }
            2 => {
                if (behind - r).length() < 0.05 {
                    phase = 3;
                }
                behind
            }
            _ => b,
        };
        let a = if phase == 3 {
            let to_box = b - r;
            let base = normal.y.atan2(normal.x);
            steer(h, base + 0.5 * wrap(to_box.y.atan2(to_box.x) - base))
        } else {
            let mut d = goal - r;
            d = d * (1.0 / d.length().max(1e-9));
            for k in 0..cfg.boxes.len() {
                let (c, _) = w.box_pose(k);
                let reach = 0.5 * cfg.boxes[k].size_x.hypot(cfg.boxes[k].size_y) + rr + 0.1;
                let v = r - c;
                let l = v.length();
                if l < reach {
                    d += v * (repulsion * (reach - l) / (l * reach));
                }
            }
            steer(h, d.y.atan2(d.x))
        };
        let s = env.step(a).ok()?;
        energy += s.info.pushing_energy;
        if s.terminated || s.truncated {
            let sm = env.recorder().summary;
            return (sm.success && sm.pushed_out == Some(target)).then_some(energy / least[target]);
        }
    }
}

fn main() {
    let arg = |i: usize, d: &str| std::env::args().nth(i).unwrap_or_else(|| d.to_string());
    let path = arg(1, "web/policies/mass-aware.json");
    let file = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let policy = PolicyFile::from_json(&file).unwrap_or_else(|e| panic!("{path}: {e}"));
    let n: u64 = arg(2, "200").parse().expect("SCENES: a count");
    let seed0: u64 = arg(3, "1000").parse().expect("SCENE_SEED: an integer");
    let repulsion: f64 = arg(4, "2").parse().expect("K: a number");
    let task = policy.task_config.unwrap_or_else(TaskConfig::mass);
    if !matches!(task.goal, Goal::LeaveCircle { .. }) {
        eprintln!("{path} is not a policy of the mass task");
        std::process::exit(2);
    }
    // The scenes `pushwork eval --scenes random` draws for this policy.
    let scenes = match &task.layout {
        Layout::Drawn { scenes } => scenes.without_named(),
        _ => SceneDistribution::for_task(&task),
    };
    let mut ratios = vec![];
    for i in 0..n {
        let mut cfg = scenes.draw_seeded(&task, seed0 + i).expect("a drawn scene");
        cfg.start_noise = 0.0;
        cfg.shaping = 0.0;
        cfg.budget = BudgetRule::None;
        ratios.extend(push(&cfg, seed0 + i, repulsion));
    }
    ratios.sort_by(f64::total_cmp);
    let share = |x: f64| ratios.iter().filter(|&&r| r <= x).count() as f64 / n as f64;
    let at = |q: f64| ratios.get(((ratios.len() as f64 - 1.0) * q) as usize).copied().unwrap_or(f64::NAN);
    println!(
        "{} of {n} scenes pushed out; within 1.2x the least energy {:.2}, 1.3x {:.2}, 1.5x {:.2}, 2x {:.2}; successes: median {:.2}x, 90th percentile {:.2}x",
        ratios.len(),
        share(1.2),
        share(1.3),
        share(1.5),
        share(2.0),
        at(0.5),
        at(0.9)
    );
}
