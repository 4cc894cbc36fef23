//! The physics against closed forms: sliding, spinning, breakaway, straddling, tunnelling,
//! substep convergence, and exact work against the paper's E(t).
#![cfg(not(target_arch = "wasm32"))]

use pushwork::math::DVec2;
use pushwork::sim::lever_integral;
use pushwork::sim::Pose;
use pushwork::sim::World;
use pushwork::sim::{Floor, GRAVITY};
use pushwork::task::pushing_energy;
use pushwork::task::TaskConfig;

/// A world of the friction task with the robot parked in a corner and box 0 at `b`.
fn world_with_box(mut cfg: TaskConfig, b: Pose) -> World {
    cfg.robot_start = Pose { x: -3.0, y: 2.3, angle: 0.0 };
    cfg.boxes[0].start = b;
    cfg.validate().unwrap();
    World::new(&cfg.scene(), &cfg.robot_start, &[b])
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn sliding_box_decelerates_at_mu_g_and_its_work_is_mu_m_g_distance() {
    for (y, mu) in [(-1.0, 0.2), (1.0, 0.8)] {
        let mut w = world_with_box(TaskConfig::friction(), Pose { x: -1.0, y, angle: 0.3 });
        let v0 = 1.2;
        w.set_box_velocity(0, DVec2::new(v0, 0.0), 0.0);
        let start = w.box_pose(0).0;
        w.step((0.0, 0.0), 1);
        let mut work = w.box_steps()[0].exact_work;
        let (v1, _) = w.box_velocity(0);
        w.step((0.0, 0.0), 4);
        work += w.box_steps()[0].exact_work;
        let (v5, _) = w.box_velocity(0);
        let decel = (v1.x - v5.x) / (4.0 * w.dt());
        assert!(rel(decel, mu * GRAVITY) < 0.01, "mu {mu}: deceleration {decel}, expected {}", mu * GRAVITY);
        // Slide to rest, adding up the exact work.
        for _ in 0..200 {
            w.step((0.0, 0.0), 10);
            work += w.box_steps()[0].exact_work;
        }
        let (v, om) = w.box_velocity(0);
        assert_eq!((v, om), (DVec2::ZERO, 0.0), "the box comes to rest exactly");
        // A free slide is integrated exactly (constant deceleration, and the stop within the
        // substep it happens in): it stops at v0^2 / (2 mu g) to f32 rounding.
        let d = (w.box_pose(0).0 - start).length();
        let stop = v0 * v0 / (2.0 * mu * GRAVITY);
        assert!((d - stop).abs() < 1e-5 * stop, "stopping distance {d} vs {stop}");
        let expect = mu * 10.0 * GRAVITY * d;
        assert!(rel(work, expect) < 1e-4, "work {work} vs mu m g d {expect}");
    }
}

#[test]
fn spinning_box_feels_the_torque_mu_p_i() {
    let mut w = world_with_box(TaskConfig::friction(), Pose { x: 0.0, y: -1.0, angle: 0.0 });
    w.set_box_velocity(0, DVec2::ZERO, 4.0);
    w.step((0.0, 0.0), 1);
    let (_, w1) = w.box_velocity(0);
    w.step((0.0, 0.0), 5);
    let (v, w6) = w.box_velocity(0);
    let (m, j) = w.box_mass_properties(0);
    let torque = j * (w1 - w6) / (5.0 * w.dt());
    let s = 0.4529;
    let expect = 0.2 * m * GRAVITY / (s * s) * lever_integral(s, s);
    assert!(rel(torque, expect) < 0.02, "torque {torque} vs mu p I {expect}");
    assert!(v.length() < 1e-6, "a pure spin stays a pure spin: {v:?}");
}

#[test]
fn breakaway_force_is_mu_m_g_and_static_friction_holds_without_creep() {
    let mu_m_g = 0.2 * 10.0 * GRAVITY;
    for dir in [DVec2::new(1.0, 0.0), DVec2::new(0.6, -0.8)] {
        let mut w = world_with_box(TaskConfig::friction(), Pose { x: -1.0, y: -1.2, angle: 0.4 });
        let before = w.box_pose(0);
        w.set_box_force(0, dir * (0.98 * mu_m_g));
        for _ in 0..50 {
            w.step((0.0, 0.0), 10);
        }
        assert_eq!(w.box_pose(0), before, "below breakaway the box must not move at all");
        assert_eq!(w.box_velocity(0), (DVec2::ZERO, 0.0));
        // 2% above: it moves, with acceleration (F - mu m g)/m.
        w.set_box_force(0, dir * (1.02 * mu_m_g));
        w.step((0.0, 0.0), 10);
        let (v, _) = w.box_velocity(0);
        let a = v.length() / 0.1;
        let expect = 0.02 * mu_m_g / 10.0;
        assert!(rel(a, expect) < 0.05, "acceleration {a} vs {expect}");
        assert!((v.x * dir.y - v.y * dir.x).abs() < 1e-6, "moves along the force");
    }
}

#[test]
fn straddling_box_feels_the_area_weighted_friction() {
    // 30% of the footprint below y = 0 (mu 0.2), 70% above (mu 0.8).
    let s = 0.4529;
    let y = 0.5 * s - 0.3 * s;
    let mut w = world_with_box(TaskConfig::friction(), Pose { x: -1.0, y, angle: 0.0 });
    w.set_box_velocity(0, DVec2::new(1.0, 0.0), 0.0);
    w.step((0.0, 0.0), 1);
    let (v1, w1) = w.box_velocity(0);
    w.step((0.0, 0.0), 3);
    let (v4, _) = w.box_velocity(0);
    let decel = (v1.x - v4.x) / (3.0 * w.dt());
    let expect = (0.3 * 0.2 + 0.7 * 0.8) * GRAVITY;
    assert!(rel(decel, expect) < 0.01, "deceleration {decel} vs {expect}");
    // The rough side brakes harder, so the box turns towards it (counter-clockwise when moving +x
    // with the rough band above).
    assert!(w1 > 0.0, "the straddling box must start to turn: w = {w1}");
    let floor = Floor::two_band();
    assert!((floor.mean_mu(&w.footprint(0)) - 0.62).abs() < 0.02);
}

#[test]
fn pushed_box_never_tunnels_through_the_wall_or_the_robot() {
    let cfg = TaskConfig::friction();
    let mut w = World::new(&cfg.scene(), &cfg.robot_start, &[cfg.boxes[0].start]);
    let room = cfg.room;
    let reach = 0.5 * 0.4529 * std::f64::consts::SQRT_2;
    // Drive straight at the east wall and keep pushing for 30 s.
    let mut pushed = 0;
    for _ in 0..300 {
        w.step(cfg.robot.command(pushwork::sim::Action::Forward), cfg.substeps);
        pushed += w.box_steps()[0].pushed as u32;
        let (b, _) = w.box_pose(0);
        let (r, _) = w.robot_pose();
        assert!(
            b.x + 0.5 * 0.4529 < room.x_max + 0.01 && b.x - reach > room.x_min,
            "box left the room: {b:?}"
        );
        assert!(r.x + 0.25 < room.x_max + 0.01, "robot left the room: {r:?}");
        assert!(r.x < b.x, "the robot passed through the box: robot {r:?} box {b:?}");
    }
    // It reaches the box after about 0.7 s and pushes it all the way (into the wall).
    assert!(pushed >= 290, "pushing detected on {pushed} of 300 steps");
    // A box flung at 15 m/s into the wall stays inside.
    let mut w = world_with_box(TaskConfig::friction(), Pose { x: 2.5, y: -1.0, angle: 0.0 });
    w.set_box_velocity(0, DVec2::new(15.0, 0.0), 0.0);
    for _ in 0..20 {
        w.step((0.0, 0.0), 10);
        assert!(w.box_pose(0).0.x < room.x_max, "{:?}", w.box_pose(0));
    }
}

/// Exact work of a standard push: the robot drives forward from the friction task's start for
/// 4 s (it reaches the box after about 0.7 s), then stops.
fn standard_push_work(substeps: u32) -> f64 {
    let mut cfg = TaskConfig::friction();
    cfg.substeps = substeps;
    let mut w = World::new(&cfg.scene(), &cfg.robot_start, &[cfg.boxes[0].start]);
    let mut work = 0.0;
    for k in 0..60 {
        let action = if k < 40 { pushwork::sim::Action::Forward } else { pushwork::sim::Action::Stop };
        w.step(cfg.robot.command(action), cfg.substeps);
        work += w.box_steps()[0].exact_work;
    }
    work
}

#[test]
fn default_substep_converges_within_one_percent() {
    let base = TaskConfig::friction().substeps;
    let coarse = standard_push_work(base);
    let fine = standard_push_work(4 * base);
    assert!(coarse > 1.0, "the push must do work: {coarse}");
    assert!(rel(coarse, fine) < 0.01, "{base} substeps: {coarse} J; {} substeps: {fine} J", 4 * base);
}

#[test]
fn exact_work_equals_e_for_pure_motions_and_stays_below_it_for_combined_ones() {
    let mut cfg = TaskConfig::mass();
    cfg.layout = pushwork::task::Layout::Fixed;
    let start = |w: &World, i| w.footprint(i);
    let b = cfg.boxes[0];
    let check = |v: DVec2, om: f64, pure: bool| {
        let mut w = World::new(
            &cfg.scene(),
            &Pose { x: -2.5, y: -2.0, angle: 0.0 },
            &[b.start, Pose { x: 2.5, y: -2.0, angle: 0.0 }],
        );
        w.set_box_velocity(0, v, om);
        for _ in 0..15 {
            let fp0 = start(&w, 0);
            w.step((0.0, 0.0), cfg.substeps);
            let fp1 = w.footprint(0);
            let st = w.box_steps()[0];
            let e = pushing_energy(
                0.5,
                b.mass,
                b.size_x,
                b.size_y,
                (fp1.centre - fp0.centre).length(),
                st.rotation,
            );
            if pure {
                assert!(
                    (st.exact_work - e).abs() <= 1e-3 * e.max(1e-3),
                    "pure motion: exact {} vs E {e}",
                    st.exact_work
                );
            } else {
                assert!(
                    st.exact_work <= e * (1.0 + 1e-6) + 1e-9,
                    "combined motion: exact {} > E {e}",
                    st.exact_work
                );
            }
        }
    };
    check(DVec2::new(0.8, -0.3), 0.0, true);
    check(DVec2::ZERO, -3.0, true);
    for (v, om) in [
        (DVec2::new(0.5, 0.0), 2.0),
        (DVec2::new(0.1, 0.3), -4.0),
        (DVec2::new(1.0, 1.0), 0.5),
        (DVec2::new(0.05, 0.0), 5.0),
    ] {
        check(v, om, false);
    }
}
