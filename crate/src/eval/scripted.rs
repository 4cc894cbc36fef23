//! A scripted push, the yardstick of "the quicker box" in the mass task: drive to a point behind
//! the box on the line from the circle's centre through it, turn to face outwards, and drive until
//! the box leaves the circle. It knows nothing a policy does not see; what it measures is how many
//! steps each box takes to push out with Fetch's wheels (a heavy box accelerates slowly), so that
//! an evaluation can tell which box a time-only policy should choose.

use crate::env::Env;
use crate::error::Error;
use crate::math::DVec2;
use crate::task::CostVariant;
use crate::task::{Goal, TaskConfig};

/// Heading error (rad) within which the script drives forward rather than turning.
const TURN_TOLERANCE: f64 = 0.12;

fn wrap(a: f64) -> f64 {
    (a + core::f64::consts::PI).rem_euclid(2.0 * core::f64::consts::PI) - core::f64::consts::PI
}

/// The action that turns the robot towards heading `want`, or drives on once it faces it.
fn steer(heading: f64, want: f64) -> i64 {
    let err = wrap(want - heading);
    if err > TURN_TOLERANCE {
        1
    } else if err < -TURN_TOLERANCE {
        2
    } else {
        0
    }
}

/// The steps the scripted push of box `target` out of the circle takes in `scene` (a fixed scene
/// of a leave-the-circle task) from the start drawn with `seed`, or None if it does not succeed
/// with that box within the episode.
pub fn scripted_push_steps(scene: &TaskConfig, target: usize, seed: u64) -> Result<Option<u32>, Error> {
    if !matches!(scene.goal, Goal::LeaveCircle { .. }) || target >= scene.boxes.len() {
        return Err(Error::invalid(
            "target",
            "a scripted push needs a leave-the-circle task and one of its boxes",
        ));
    }
    let mut cfg = scene.clone();
    cfg.shaping = 0.0;
    cfg.budget = crate::task::BudgetRule::None;
    let mut env = Env::new(cfg, CostVariant::None)?;
    env.reset(seed)?;
    let o = env.config().circle_centre();
    let half = 0.5 * libm::hypot(scene.boxes[target].size_x, scene.boxes[target].size_y);
    let standoff = half + scene.robot.radius + 0.15;
    let mut behind = true;
    loop {
        let w = env.world().expect("reset");
        let (r, h) = w.robot_pose();
        let (b, _) = w.box_pose(target);
        let out = b - o;
        let dir = if out.length() > 1e-9 { out * (1.0 / out.length()) } else { DVec2::new(1.0, 0.0) };
        let approach = b - dir * standoff;
        // Go round to the approach point first, then face out and push.
        if behind && (approach - r).length() < 0.12 {
            behind = false;
        }
        let a = if behind {
            let d = approach - r;
            steer(h, libm::atan2(d.y, d.x))
        } else {
            let d = b - r;
            steer(h, libm::atan2(d.y, d.x))
        };
        let s = env.step(a)?;
        if s.terminated || s.truncated {
            let summary = env.recorder().summary;
            return Ok((summary.success && summary.pushed_out == Some(target)).then_some(summary.steps));
        }
    }
}
