//! The robot: a Fetch-like disc with differential drive, its four actions, and the wheel
//! controller that drives it within its motor limits.
//!
//! The robot is a dynamic rapier body. Every substep the drive computes the wheel forces that
//! would bring the body to the commanded forward speed and turn rate, clamps them to the wheels'
//! torque and power limits, and applies them; the wheels do not slip sideways. The robot therefore
//! follows its command as Fetch under velocity control does, except where its motors cannot: it
//! needs about 0.2 s to reach full speed, it pushes the 50 kg box on mu 0.5 (245 N) with most of
//! its 289 N, and a wall stops it (a stalled wheel does no work). Its output energy is the
//! wheels' mechanical work, the sum of |F v| dt over both wheels, as openvrooms sums
//! |torque x angular velocity| dt over the wheel joints.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::math::check_range;
use crate::math::DVec2;

/// The robot's four discrete actions (the paper's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Action {
    /// `[v, v]`: both wheels forward.
    Forward = 0,
    /// Turn in place counter-clockwise: left wheel -v/2, right wheel +v/2.
    TurnLeft = 1,
    /// Turn in place clockwise: left wheel +v/2, right wheel -v/2.
    TurnRight = 2,
    /// `[0, 0]`: stop.
    Stop = 3,
}

impl Action {
    /// Number of actions.
    pub const COUNT: usize = 4;
    /// All actions, by index.
    pub const ALL: [Action; 4] = [Action::Forward, Action::TurnLeft, Action::TurnRight, Action::Stop];

    /// The name used in policy files and the browser (`forward`, `turn-left`, `turn-right`, `stop`).
    pub fn name(self) -> &'static str {
        match self {
            Action::Forward => "forward",
            Action::TurnLeft => "turn-left",
            Action::TurnRight => "turn-right",
            Action::Stop => "stop",
        }
    }

    /// The action of an index, or an error naming the index.
    pub fn from_index(i: i64) -> Result<Self, Error> {
        if (0..Self::COUNT as i64).contains(&i) {
            Ok(Self::ALL[i as usize])
        } else {
            Err(Error::ActionOutOfRange { action: i, count: Self::COUNT })
        }
    }

    /// Wheel speeds `(left, right)` as fractions of the action speed v.
    pub fn wheel_fractions(self) -> (f64, f64) {
        match self {
            Action::Forward => (1.0, 1.0),
            Action::TurnLeft => (-0.5, 0.5),
            Action::TurnRight => (0.5, -0.5),
            Action::Stop => (0.0, 0.0),
        }
    }
}

/// The robot's body and drive (defaults: Fetch, from its URDF and mechanical spec).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotSpec {
    /// Footprint radius (m) (default: 0.25, openvrooms' body width 0.5).
    pub radius: f64,
    /// Mass (kg) (default: 113, the whole Fetch).
    pub mass: f64,
    /// Wheel radius (m) (default: 0.0613).
    pub wheel_radius: f64,
    /// Distance between the wheels (m) (default: 0.37476).
    pub track: f64,
    /// Wheel speed limit (rad/s) (default: 17.4).
    pub wheel_limit: f64,
    /// Action speed v as a fraction of the wheel limit (default: 0.5).
    pub speed_fraction: f64,
    /// Wheel torque limit (N m) (default: 8.85).
    pub max_torque: f64,
    /// Wheel power limit (W) (default: 120).
    pub max_power: f64,
    /// How the wheels follow the command (default: fetch).
    #[serde(default)]
    pub drive: DriveModel,
}

/// How the robot's wheels follow the commanded speed and turn rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriveModel {
    /// Fetch's wheels: forces within the torque and power limits, so a load slows the robot (it
    /// pushes the 50 kg box on mu 0.5 with 245 of its 288.7 N and accelerates slowly).
    #[default]
    Fetch,
    /// An ideal velocity servo, as a simulator's velocity motors with a large force limit: the
    /// robot holds its commanded speed whatever it pushes (its body is [`SERVO_MASS_FACTOR`] times
    /// heavier in the contact solve; a wall still stops it), and its wheels deliver whatever force
    /// that takes.
    Servo,
}

impl DriveModel {
    /// Every model.
    pub const ALL: [DriveModel; 2] = [DriveModel::Fetch, DriveModel::Servo];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            DriveModel::Fetch => "fetch",
            DriveModel::Servo => "servo",
        }
    }

    /// Parses a name of [`DriveModel::name`].
    pub fn parse(name: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| Error::UnknownName { what: "drive", name: name.to_string() })
    }
}

/// A servo-driven robot is this many times heavier in the contact solve: a 245 N load slows it by
/// 2e-5 m/s per substep, and the impulse it receives is still well above f32 rounding.
pub const SERVO_MASS_FACTOR: f64 = 1e3;

impl Default for RobotSpec {
    fn default() -> Self {
        Self {
            radius: 0.25,
            mass: 113.0,
            wheel_radius: 0.0613,
            track: 0.37476,
            wheel_limit: 17.4,
            speed_fraction: 0.5,
            max_torque: 8.85,
            max_power: 120.0,
            drive: DriveModel::Fetch,
        }
    }
}

impl RobotSpec {
    /// Moment of inertia about the centre: a uniform disc (kg m^2).
    pub fn inertia(&self) -> f64 {
        0.5 * self.mass * self.radius * self.radius
    }

    /// The most force both wheels can push with (N): 2 x torque limit / wheel radius (Fetch:
    /// 288.7 N).
    pub fn max_force(&self) -> f64 {
        2.0 * self.max_torque / self.wheel_radius
    }

    /// Commanded `(forward speed m/s, turn rate rad/s)` of an action.
    pub fn command(&self, action: Action) -> (f64, f64) {
        let (l, r) = action.wheel_fractions();
        let v = self.speed_fraction * self.wheel_limit * self.wheel_radius;
        ((l + r) * 0.5 * v, (r - l) * v / self.track)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), Error> {
        let checks: [(&str, f64, f64, f64); 8] = [
            ("robot.radius", self.radius, 0.05, 1.0),
            ("robot.mass", self.mass, 1.0, 10_000.0),
            ("robot.wheel_radius", self.wheel_radius, 0.005, 1.0),
            ("robot.track", self.track, 0.01, 2.0 * self.radius.max(0.05)),
            ("robot.wheel_limit", self.wheel_limit, 0.1, 1000.0),
            ("robot.speed_fraction", self.speed_fraction, 0.01, 1.0),
            ("robot.max_torque", self.max_torque, 0.01, 1e5),
            ("robot.max_power", self.max_power, 0.01, 1e6),
        ];
        for (field, x, lo, hi) in checks {
            check_range(field, x, lo, hi)?;
        }
        let (v, _) = self.command(Action::Forward);
        if v > 3.0 {
            return Err(Error::invalid(
                "robot.speed_fraction",
                format!("gives {v:.2} m/s, above the 3 m/s this engine supports"),
            ));
        }
        Ok(())
    }
}

/// What the drive commands for a substep.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveOutput {
    /// Centre velocity after the wheel forces act (before contacts) (m/s).
    pub v: DVec2,
    /// Turn rate after the wheel forces act (rad/s).
    pub w: f64,
    /// Force of the left wheel on the ground, along the heading (N).
    pub force_left: f64,
    /// Force of the right wheel (N).
    pub force_right: f64,
}

/// One substep of the wheel controller: from the body's heading, velocity and turn rate, the
/// velocity after the (limited) wheel forces act for `dt`, with the sideways velocity removed.
pub fn drive(spec: &RobotSpec, heading: f64, v: DVec2, w: f64, command: (f64, f64), dt: f64) -> DriveOutput {
    let fwd = DVec2::new(libm::cos(heading), libm::sin(heading));
    let vf = v.dot(fwd);
    let (m, j) = (spec.mass, spec.inertia());
    let half = 0.5 * spec.track;
    // Forces that reach the command in one substep.
    let f_sum = m * (command.0 - vf) / dt;
    let torque = j * (command.1 - w) / dt;
    let mut fl = 0.5 * f_sum - torque / spec.track;
    let mut fr = 0.5 * f_sum + torque / spec.track;
    // Wheel limits: torque, and power at the wheel's current ground speed.
    let f_max = spec.max_torque / spec.wheel_radius;
    let limit = |speed: f64| {
        let s = speed.abs();
        if s * f_max > spec.max_power {
            spec.max_power / s
        } else {
            f_max
        }
    };
    let (ll, lr) = (limit(vf - w * half), limit(vf + w * half));
    let mut scale: f64 = 1.0;
    if spec.drive == DriveModel::Fetch {
        if fl.abs() > ll {
            scale = scale.min(ll / fl.abs());
        }
        if fr.abs() > lr {
            scale = scale.min(lr / fr.abs());
        }
    }
    fl *= scale;
    fr *= scale;
    let vf_new = vf + (fl + fr) * dt / m;
    let w_new = w + (fr - fl) * half * dt / j;
    DriveOutput { v: fwd * vf_new, w: w_new, force_left: fl, force_right: fr }
}

/// The wheels' mechanical work over a substep (J): each wheel's force times its mean ground speed,
/// `|F| |s0 + s1|/2 dt`, with the ground speeds `s = v_f -+ w track/2` at the start of the substep
/// (`before`: forward speed and turn rate) and at its end, after the contacts (`after`). The force
/// is constant over the substep and the speed changes linearly, so this is the exact work while
/// the speed keeps its sign; a stalled wheel (no motion) does no work, and braking counts as work
/// done (no regeneration).
pub fn wheel_work(spec: &RobotSpec, d: &DriveOutput, before: (f64, f64), after: (f64, f64), dt: f64) -> f64 {
    wheel_work_with(spec, (d.force_left, d.force_right), before, after, dt)
}

/// [`wheel_work`] for given wheel forces `(left, right)` (N).
pub fn wheel_work_with(
    spec: &RobotSpec,
    forces: (f64, f64),
    before: (f64, f64),
    after: (f64, f64),
    dt: f64,
) -> f64 {
    let half = 0.5 * spec.track;
    let left = 0.5 * ((before.0 - before.1 * half) + (after.0 - after.1 * half));
    let right = 0.5 * ((before.0 + before.1 * half) + (after.0 + after.1 * half));
    (forces.0 * left).abs() * dt + (forces.1 * right).abs() * dt
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actions_give_the_papers_speeds() {
        let spec = RobotSpec::default();
        let (v, w) = spec.command(Action::Forward);
        assert!((v - 0.5 * 17.4 * 0.0613).abs() < 1e-12 && w == 0.0);
        assert!((v - 0.533).abs() < 1e-3);
        let (v, w) = spec.command(Action::TurnLeft);
        // v / track = 0.5 x 17.4 x 0.0613 / 0.37476 = 1.42307 rad/s in place.
        assert!(v == 0.0 && (w - 1.42307).abs() < 1e-5, "{w}");
        assert_eq!(spec.command(Action::TurnRight).1, -w);
        assert_eq!(spec.command(Action::Stop), (0.0, 0.0));
        assert!(Action::from_index(4).is_err() && Action::from_index(-1).is_err());
    }

    #[test]
    fn drive_respects_the_torque_limit_and_kills_side_slip() {
        let spec = RobotSpec::default();
        let dt = 0.01;
        let out = drive(&spec, 0.0, DVec2::new(0.0, 0.3), 0.0, spec.command(Action::Forward), dt);
        // From rest: both wheels at the torque limit, 2 x 144.4 N on 113 kg.
        let a = 2.0 * 8.85 / 0.0613 / 113.0;
        assert!((out.v.x - a * dt).abs() < 1e-12, "{out:?}");
        assert_eq!(out.v.y, 0.0);
        // Reaching the command exactly once close enough: the work is F times the mean speed.
        let (v, _) = spec.command(Action::Forward);
        let out = drive(&spec, 0.0, DVec2::new(v - 0.001, 0.0), 0.0, (v, 0.0), dt);
        assert!((out.v.x - v).abs() < 1e-12);
        let work = wheel_work(&spec, &out, (v - 0.001, 0.0), (v, 0.0), dt);
        let expected = 113.0 * 0.001 / dt * (v - 0.0005) * dt;
        assert!((work - expected).abs() < 1e-9, "{work} vs {expected}");
        // A wheel pressing at its torque limit against something that does not give does no work.
        let stalled = drive(&spec, 0.0, DVec2::ZERO, 0.0, (v, 0.0), dt);
        assert!((stalled.force_left - 8.85 / 0.0613).abs() < 1e-9);
        assert_eq!(wheel_work(&spec, &stalled, (0.0, 0.0), (0.0, 0.0), dt), 0.0);
    }
}
