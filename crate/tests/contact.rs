//! Floor friction under contact: a robot cannot move a box whose friction it cannot overcome, a box
//! it can move accelerates as the force balance says, a push never starts with a jump backwards,
//! and energy closes: the wheels' work pays for the friction work and the boxes' motion, and a
//! released box turns all its kinetic energy into friction work and stops where it should.
#![cfg(not(target_arch = "wasm32"))]

use pushwork::env::Env;
use pushwork::math::{DVec2, SeededRng};
use pushwork::sim::Pose;
use pushwork::sim::{Action, World, GRAVITY};
use pushwork::task::CostVariant;
use pushwork::task::{BoxSpec, TaskConfig};

use rand_xoshiro::rand_core::{Rng, SeedableRng};

/// The robot's largest forward force: two wheels at the torque limit (N).
fn robot_force(cfg: &TaskConfig) -> f64 {
    2.0 * cfg.robot.max_torque / cfg.robot.wheel_radius
}

/// A room with one box of `mass` on a floor of `mu`, and the robot at rest facing the middle of
/// one of its faces (its long face, or with `turned` its short one), `gap` metres away.
fn head_on(mass: f64, mu: f64, turned: bool, gap: f64) -> (TaskConfig, World) {
    let mut cfg = TaskConfig::friction();
    cfg.floor = pushwork::sim::Floor::uniform(mu);
    let angle = if turned { std::f64::consts::FRAC_PI_2 } else { 0.0 };
    cfg.boxes = vec![BoxSpec { mass, size_x: 0.453, size_y: 0.967, start: Pose { x: 0.5, y: 0.0, angle } }];
    let reach = if turned { 0.5 * 0.967 } else { 0.5 * 0.453 };
    cfg.robot_start = Pose { x: 0.5 - reach - cfg.robot.radius - gap, y: 0.0, angle: 0.0 };
    cfg.validate().unwrap();
    let w = World::new(&cfg.scene(), &cfg.robot_start, &[cfg.boxes[0].start]);
    (cfg, w)
}

#[test]
fn a_robot_stalls_against_a_box_it_cannot_move() {
    // Every box here needs more than the robot's 288.7 N to break away (mu m g).
    for (mass, mu, angle) in [
        (50.0, 0.8, false),
        (50.0, 0.6, true),
        (200.0, 0.5, true),
        (30.0, 1.0, false),
        (1000.0, 10.0, false),
        (50.0, 2.0, true),
    ] {
        let (cfg, mut w) = head_on(mass, mu, angle, 1e-4);
        assert!(mu * mass * GRAVITY > robot_force(&cfg));
        let box0 = w.box_pose(0);
        let mut wheel_work = 0.0;
        for _ in 0..50 {
            let s = w.step(cfg.robot.command(Action::Forward), cfg.substeps);
            wheel_work += s.robot_work;
        }
        let (b, a) = w.box_pose(0);
        let moved = (b - box0.0).length();
        assert!(moved < 1e-3 && (a - box0.1).abs() < 1e-3, "{mass} kg on mu {mu}: the box moved {moved} m");
        let (rv, _) = w.robot_velocity();
        assert!(rv.length() < 1e-3, "{mass} kg on mu {mu}: the robot still moves at {rv:?}");
        // A stalled wheel does no work: nothing moved, so (almost) nothing was paid.
        assert!(wheel_work < 0.05, "{mass} kg on mu {mu}: {wheel_work} J of wheel work in a stall");
        eprintln!(
            "{mass} kg on mu {mu}: box moved {moved:e} m, robot speed {:e}, wheel work {wheel_work:.4} J",
            rv.length()
        );
    }
}

/// An independent computation of robot and box pushed head-on as one rigid body: the robot's
/// velocity controller (the force that would reach the commanded speed in one control step, clamped
/// to each wheel's torque and power limits) against the box's kinetic friction. Returns the speed
/// and the distance travelled after each action step.
fn force_balance(cfg: &TaskConfig, mass: f64, mu: f64, steps: usize) -> Vec<(f64, f64)> {
    let r = &cfg.robot;
    let (v_cmd, _) = r.command(Action::Forward);
    let dt = cfg.dt();
    let total = r.mass + mass;
    let (mut v, mut x): (f64, f64) = (0.0, 0.0);
    let mut out = vec![];
    for _ in 0..steps {
        for _ in 0..cfg.substeps {
            let per_wheel_limit =
                (r.max_torque / r.wheel_radius).min(if v > 0.0 { r.max_power / v } else { f64::INFINITY });
            let wanted = r.mass * (v_cmd - v) / dt;
            let drive = wanted.clamp(-2.0 * per_wheel_limit, 2.0 * per_wheel_limit);
            let friction = mu * mass * GRAVITY;
            // Static until the drive beats the friction; then one body under the net force.
            if v > 0.0 || drive > friction {
                let v1 = (v + (drive - friction) * dt / total).max(0.0);
                x += 0.5 * (v + v1) * dt;
                v = v1;
            }
        }
        out.push((v, x));
    }
    out
}

#[test]
fn a_pushed_box_moves_as_the_force_balance_says() {
    for mu in [0.5, 0.58] {
        let (cfg, mut w) = head_on(50.0, mu, false, 1e-4);
        let reference = force_balance(&cfg, 50.0, mu, 20);
        let start = w.box_pose(0).0;
        for (k, &(v_ref, _)) in reference.iter().enumerate() {
            w.step(cfg.robot.command(Action::Forward), cfg.substeps);
            let (v, _) = w.box_velocity(0);
            if (k + 1) % 5 == 0 {
                eprintln!(
                    "mu {mu}, t {:.1} s: box {:.5} m/s, force balance {v_ref:.5} m/s",
                    (k + 1) as f64 * 0.1,
                    v.x
                );
                assert!(
                    (v.x - v_ref).abs() <= 0.03 * v_ref,
                    "mu {mu}, t {:.1} s: {} vs {v_ref}",
                    (k + 1) as f64 * 0.1,
                    v.x
                );
            }
        }
        let travel = (w.box_pose(0).0 - start).length();
        let travel_ref = reference.last().unwrap().1;
        eprintln!("mu {mu}: travel in 2 s {travel:.5} m, force balance {travel_ref:.5} m");
        assert!((travel - travel_ref).abs() <= 0.03 * travel_ref, "mu {mu}: travel {travel} vs {travel_ref}");
    }
}

#[test]
fn a_push_never_starts_with_a_jump_backwards() {
    // Drive into boxes of several masses and frictions from a few centimetres away and from contact;
    // the box's position along the push never decreases, substep by substep.
    for (mass, mu, gap) in
        [(10.0, 0.2, 0.05), (10.0, 0.8, 1e-4), (50.0, 0.5, 0.02), (50.0, 0.58, 1e-4), (5.0, 0.2, 0.1)]
    {
        let (cfg, mut w) = head_on(mass, mu, false, gap);
        let mut last = w.box_pose(0).0.x;
        for k in 0..300 {
            w.step(cfg.robot.command(Action::Forward), 1);
            let x = w.box_pose(0).0.x;
            assert!(
                x >= last,
                "{mass} kg, mu {mu}, gap {gap}: the box went back by {} at substep {k}",
                last - x
            );
            last = x;
        }
        assert!(
            last > w.box_pose(0).0.x - 1.0 && last > 0.5 + 0.01 || mu * mass * GRAVITY > robot_force(&cfg)
        );
    }
}

#[test]
fn a_released_box_turns_its_kinetic_energy_into_friction_work_and_stops_where_it_should() {
    let mut cfg = TaskConfig::friction();
    cfg.robot_start = Pose { x: -3.0, y: 2.3, angle: 0.0 };
    for (mu, v0, spin) in [
        (0.8, 0.533, 0.0),
        (0.2, 0.533, 0.0),
        (0.5, 1.5, 0.0),
        (0.8, 0.0, 3.0),
        (0.5, 0.6, 1.5),
        (0.2, 0.3, -4.0),
    ] {
        cfg.floor = pushwork::sim::Floor::uniform(mu);
        cfg.boxes[0].start = Pose { x: -1.0, y: -1.0, angle: 0.3 };
        let mut w = World::new(&cfg.scene(), &cfg.robot_start, &[cfg.boxes[0].start]);
        let (m, j) = w.box_mass_properties(0);
        w.set_box_velocity(0, DVec2::new(v0, 0.0), spin);
        let ke = 0.5 * m * v0 * v0 + 0.5 * j * spin * spin;
        let (start, a0) = w.box_pose(0);
        let mut work = 0.0;
        for _ in 0..100 {
            w.step((0.0, 0.0), cfg.substeps);
            work += w.box_steps()[0].exact_work;
        }
        assert_eq!(w.box_velocity(0), (DVec2::ZERO, 0.0), "mu {mu}: the box comes to rest");
        assert!(
            (work - ke).abs() <= 0.01 * ke,
            "mu {mu}, v0 {v0}, spin {spin}: work {work} J vs kinetic energy {ke} J"
        );
        let (end, a1) = w.box_pose(0);
        if spin == 0.0 {
            let d = (end - start).length();
            let stop = v0 * v0 / (2.0 * mu * GRAVITY);
            assert!(
                (d - stop).abs() <= 0.01 * stop,
                "mu {mu}, v0 {v0}: stopped after {d} m, v^2/(2 mu g) = {stop} m"
            );
        }
        if v0 == 0.0 {
            // A pure spin decelerates at mu p I / j.
            let s = 0.4529;
            let alpha = mu * m * GRAVITY / (s * s) * pushwork::sim::lever_integral(s, s) / j;
            let stop = spin * spin / (2.0 * alpha);
            assert!(
                ((a1 - a0).abs() - stop).abs() <= 0.01 * stop,
                "spin {spin}: turned {} rad, expected {stop}",
                a1 - a0
            );
        }
    }
}

#[test]
fn exact_work_is_at_most_the_papers_energy_of_each_substeps_motion() {
    // |v + w x r| <= |v| + |w| |r| at every point of the footprint, so over any motion the friction
    // work is at most the paper's E of that motion, up to the f32 rounding of the poses (a box
    // that stops within a substep can lose micro-joules over a displacement f32 cannot hold).
    // Random pushes in both tasks, substep by substep.
    let (mut checked, mut worst) = (0, 0.0f64);
    for task in ["friction", "mass"] {
        let cfg = TaskConfig::named(task).unwrap();
        for e in 0..40u64 {
            let mut rng = SeededRng::seed_from_u64(e + 77);
            let (r, b) = cfg.configuration((e % cfg.configuration_count() as u64) as usize).unwrap();
            let mut w = World::new(&cfg.scene(), &r, &b);
            for _ in 0..150 {
                let a = Action::ALL[(rng.next_u64() % 4) as usize];
                for _ in 0..cfg.substeps {
                    let before: Vec<_> = (0..w.box_count()).map(|i| w.footprint(i)).collect();
                    w.step(cfg.robot.command(a), 1);
                    for (i, start) in before.iter().enumerate() {
                        let st = w.box_steps()[i];
                        let end = w.footprint(i);
                        let dx = (end.centre - start.centre).length();
                        let mu = 0.5 * (cfg.floor.mean_mu(start) + cfg.floor.mean_mu(&end));
                        let bs = cfg.boxes[i];
                        let e_t = pushwork::task::pushing_energy(
                            mu,
                            bs.mass,
                            bs.size_x,
                            bs.size_y,
                            dx,
                            st.rotation,
                        );
                        if st.exact_work > 0.0 {
                            // The rounding of f32 poses: a few ulps of the centre and of the angle,
                            // charged at the largest friction.
                            let mu_max = cfg.floor.mu_below.max(cfg.floor.mu_above);
                            let lever =
                                pushwork::sim::lever_integral(bs.size_x, bs.size_y) / (bs.size_x * bs.size_y);
                            let ulps = 4.0
                                * f32::EPSILON as f64
                                * (1.0 + end.centre.length() + lever * std::f64::consts::PI);
                            let rounding = mu_max * bs.mass * GRAVITY * ulps;
                            checked += 1;
                            worst = worst.max(st.exact_work - e_t);
                            assert!(
                                st.exact_work <= e_t + rounding,
                                "{task}: exact {} J > E {e_t} J over a substep",
                                st.exact_work
                            );
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 10_000, "{checked} substeps with friction work");
    eprintln!("{checked} substeps with friction work; largest excess of exact work over E: {worst:e} J");
}

/// One episode's energy account: (wheel work, exact friction work, boxes' kinetic energy at the
/// end), all J.
fn episode_energy(env: &mut Env, seed: u64, mut policy: impl FnMut(usize, &[f32]) -> i64) -> (f64, f64, f64) {
    env.reset(seed).unwrap();
    let (mut wheels, mut exact) = (0.0, 0.0);
    for k in 0.. {
        let a = policy(k, env.obs());
        let s = env.step(a).unwrap();
        wheels += s.info.robot_energy;
        exact += s.info.exact_work;
        if s.terminated || s.truncated {
            break;
        }
    }
    let w = env.world().unwrap();
    let ke: f64 = (0..w.box_count())
        .map(|i| {
            let (m, j) = w.box_mass_properties(i);
            let (v, om) = w.box_velocity(i);
            0.5 * m * v.dot(v) + 0.5 * j * om * om
        })
        .sum();
    (wheels, exact, ke)
}

#[test]
fn energy_closes_in_every_episode() {
    // 100 episodes per task: random actions, scripted pushes (drive at the box, then sweep), and
    // random actions with the masses and mu edited to the ends of their validated ranges.
    let mut worst: f64 = f64::INFINITY;
    for task in ["friction", "mass"] {
        for e in 0..100u64 {
            let mut cfg = TaskConfig::named(task).unwrap();
            let mut rng = SeededRng::seed_from_u64(e * 7 + 3);
            if e >= 70 {
                let pick = |rng: &mut SeededRng, xs: &[f64]| xs[(rng.next_u64() % xs.len() as u64) as usize];
                cfg.floor.mu_below = pick(&mut rng, &[0.0, 0.05, 0.5, 2.0, 10.0]);
                cfg.floor.mu_above = pick(&mut rng, &[0.0, 0.8, 5.0, 10.0]);
                for b in &mut cfg.boxes {
                    b.mass = pick(&mut rng, &[0.1, 1.0, 10.0, 200.0, 1000.0]);
                }
            }
            cfg.max_steps = 200;
            let mut env = Env::new(cfg, CostVariant::ExactRunning).unwrap();
            let scripted = (40..70).contains(&e);
            let (wheels, exact, ke) = episode_energy(&mut env, e, |k, _| {
                if scripted {
                    // Forward into the box, then turns and pushes in a fixed rhythm.
                    if k < 15 || (k / 10) % 3 == 0 {
                        0
                    } else {
                        1 + ((k / 10) % 2) as i64
                    }
                } else {
                    (rng.next_u64() % 4) as i64
                }
            });
            let margin = wheels - exact - ke;
            worst = worst.min(margin);
            assert!(
                margin >= 0.0,
                "{task} episode {e}: wheel work {wheels} J < friction work {exact} J + kinetic energy {ke} J"
            );
        }
    }
    eprintln!("smallest margin of wheel work over friction work plus kinetic energy: {worst:.4} J");
}

#[test]
fn a_servo_robot_holds_its_speed_whatever_it_pushes_and_pays_for_it() {
    // Fetch's wheels cannot move 200 kg on mu 0.5 (980 N); an ideal velocity servo pushes it at
    // the commanded speed, and its wheels' work pays for the friction work and the motion.
    for (mass, mu) in [(50.0, 0.5), (200.0, 0.5), (10.0, 0.8)] {
        let (mut cfg, _) = head_on(mass, mu, false, 1e-4);
        cfg.robot.drive = pushwork::sim::DriveModel::Servo;
        let mut w = World::new(&cfg.scene(), &cfg.robot_start, &[cfg.boxes[0].start]);
        let (v_cmd, _) = cfg.robot.command(Action::Forward);
        let (mut wheels, mut friction) = (0.0, 0.0);
        for _ in 0..20 {
            let s = w.step(cfg.robot.command(Action::Forward), cfg.substeps);
            wheels += s.robot_work;
            friction += w.box_steps()[0].exact_work;
        }
        let (v, _) = w.box_velocity(0);
        assert!(
            (v.x - v_cmd).abs() < 1e-3 * v_cmd,
            "{mass} kg on mu {mu}: box at {} m/s, command {v_cmd}",
            v.x
        );
        let (m, _) = w.box_mass_properties(0);
        let (rv, _) = w.robot_velocity();
        let ke = 0.5 * m * v.x * v.x + 0.5 * cfg.robot.mass * rv.length_squared();
        // Friction work plus both bodies' kinetic energy, within 2% of the wheels' work.
        assert!(
            (wheels - friction - ke).abs() <= 0.02 * wheels,
            "{mass} kg: wheels {wheels} J, friction {friction} J, kinetic {ke} J"
        );
    }
}
