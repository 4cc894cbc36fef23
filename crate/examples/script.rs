use pushwork::{CostVariant, Env};
fn ang(a: f64) -> f64 {
    let mut a = a;
    while a > std::f64::consts::PI {
        a -= 2.0 * std::f64::consts::PI;
    }
    while a < -std::f64::consts::PI {
        a += 2.0 * std::f64::consts::PI;
    }
    a
}
fn main() {
    let task = std::env::args().nth(1).unwrap_or("friction".into());
    let gy: f64 = std::env::args().nth(2).map(|s| s.parse().unwrap()).unwrap_or(0.8);
    let mut env = Env::named(&task, CostVariant::PushingRunning).unwrap();
    env.reset(0).unwrap();
    let goal = (1.7, gy);
    for t in 0..400 {
        let o = env.obs().to_vec();
        let (rx, ry, rh) = (o[0] as f64, o[1] as f64, (o[3] as f64).atan2(o[2] as f64));
        let (bx, by) = (o[4] as f64, o[5] as f64);
        // Waypoint: along the band first (stay at y=-0.4) until x > 0.6, then to goal.
        let target = if bx < 0.9 && gy > 0.0 { (1.2, by) } else { goal };
        let (dx, dy) = (target.0 - bx, target.1 - by);
        let d = (dx * dx + dy * dy).sqrt().max(1e-6);
        let (ux, uy) = (dx / d, dy / d);
        let px = bx - ux * 0.55;
        let py = by - uy * 0.55;
        let (ex, ey) = (px - rx, py - ry);
        let dist = (ex * ex + ey * ey).sqrt();
        let a = if dist > 0.12 {
            let h = ey.atan2(ex);
            let e = ang(h - rh);
            if e.abs() > 0.25 {
                if e > 0.0 {
                    1
                } else {
                    2
                }
            } else {
                0
            }
        } else {
            let h = uy.atan2(ux);
            let e = ang(h - rh);
            if e.abs() > 0.15 {
                if e > 0.0 {
                    1
                } else {
                    2
                }
            } else {
                0
            }
        };
        let s = env.step(a).unwrap();
        if s.terminated || s.truncated {
            let r = env.recorder().summary;
            println!(
                "t {t} success {} E {:.1} exact {:.1} alpha {:.2} ret {:.1} coll {}",
                r.success, r.pushing_energy, r.exact_work, r.alpha, r.episode_return, r.collisions
            );
            return;
        }
    }
}
