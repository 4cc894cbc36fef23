//! Where things start: the configurations of a turned layout (the whole scene turned about the
//! robot's start, boxes swapped or not), one configuration as a fixed task, the checks that starts
//! fit the room and overlap nothing, and the observation order of the boxes.

use crate::error::Error;
use crate::math::DVec2;
use crate::sim::{overlaps, Pose, Shape2};
use crate::task::config::{BoxSpec, Layout, TaskConfig};

impl TaskConfig {
    /// The number of start configurations (1 for a fixed layout, 0 for random ones).
    pub fn configuration_count(&self) -> usize {
        match &self.layout {
            Layout::Fixed => 1,
            Layout::Turned { headings, swap } => (1 + *swap as usize) * headings.len(),
            Layout::RandomTurn | Layout::Drawn { .. } => 0,
        }
    }

    /// The starts of a configuration: the scene turned by `heading` about the robot's start,
    /// boxes 0 and 1 swapped if `swap`.
    pub fn turned_starts(&self, heading: f64, swap: bool) -> (Pose, Vec<Pose>) {
        let mut starts: Vec<Pose> = self.boxes.iter().map(|b| b.start).collect();
        if swap && starts.len() >= 2 {
            let (p0, p1) = (starts[0], starts[1]);
            starts[0] = Pose { angle: p0.angle, ..p1 };
            starts[1] = Pose { angle: p1.angle, ..p0 };
        }
        let o = self.robot_start;
        let (s, c) = (libm::sin(heading), libm::cos(heading));
        let turn = |p: Pose| {
            let r = (p.pos() - o.pos()).rotate(DVec2::new(c, s)) + o.pos();
            Pose { x: r.x, y: r.y, angle: p.angle + heading }
        };
        (turn(o), starts.into_iter().map(turn).collect())
    }

    /// The starts of configuration `index` of a turned layout.
    pub fn configuration(&self, index: usize) -> Result<(Pose, Vec<Pose>), Error> {
        match &self.layout {
            Layout::Fixed if index == 0 => {
                Ok((self.robot_start, self.boxes.iter().map(|b| b.start).collect()))
            }
            Layout::Turned { headings, swap: true } if index < 2 * headings.len() => {
                Ok(self.turned_starts(headings[index / 2], index % 2 == 1))
            }
            Layout::Turned { headings, swap: false } if index < headings.len() => {
                Ok(self.turned_starts(headings[index], false))
            }
            _ => Err(Error::invalid(
                "configuration",
                format!(
                    "{index} is out of range: the layout has {} configurations",
                    self.configuration_count()
                ),
            )),
        }
    }

    /// This task restricted to one start configuration, as a fixed layout. Beyond the layout's own
    /// configurations, index k gives a further turn of the scene (heading spaced by the golden
    /// ratio, boxes swapped on odd k), so that any number of configurations can be drawn; of a
    /// drawn layout, the scene drawn with seed k.
    pub fn only_configuration(&self, k: usize) -> Result<TaskConfig, Error> {
        if let Layout::Drawn { scenes } = &self.layout {
            return scenes.draw_seeded(self, k as u64);
        }
        let beyond = match &self.layout {
            Layout::Turned { .. } => k >= self.configuration_count(),
            Layout::RandomTurn => true,
            Layout::Fixed | Layout::Drawn { .. } => false,
        };
        let (robot, boxes) = if beyond {
            let h = ((k as f64 * 0.618_033_988_749_895).fract() * 2.0 - 1.0) * core::f64::consts::PI;
            let swap = !matches!(self.layout, Layout::Turned { swap: false, .. });
            self.turned_starts(h, swap && k % 2 == 1)
        } else {
            self.configuration(k)?
        };
        let mut cfg = self.clone();
        cfg.robot_start = robot;
        for (b, p) in cfg.boxes.iter_mut().zip(boxes) {
            b.start = p;
        }
        cfg.layout = Layout::Fixed;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks that starts lie inside the room and overlap nothing (with `margin` to spare).
    pub fn check_starts(&self, robot: &Pose, boxes: &[Pose], margin: f64) -> Result<(), Error> {
        let room = &self.room;
        let rr = self.robot.radius + margin;
        let inside = |p: DVec2, m: f64| {
            p.x - m > room.x_min && p.x + m < room.x_max && p.y - m > room.y_min && p.y + m < room.y_max
        };
        if !inside(robot.pos(), rr) {
            return Err(Error::invalid("robot_start", "the robot must lie inside the room"));
        }
        let disc = Shape2::Disc { centre: robot.pos(), radius: rr };
        let rect = |b: &BoxSpec, p: &Pose| Shape2::Rect {
            pose: *p,
            half_x: b.size_x / 2.0 + margin,
            half_y: b.size_y / 2.0 + margin,
        };
        for (i, (b, p)) in self.boxes.iter().zip(boxes).enumerate() {
            let reach = 0.5 * libm::sqrt(b.size_x * b.size_x + b.size_y * b.size_y) + margin;
            if !inside(p.pos(), reach) {
                return Err(Error::invalid(format!("boxes[{i}].start"), "the box must lie inside the room"));
            }
            if overlaps(&disc, &rect(b, p)) {
                return Err(Error::invalid(format!("boxes[{i}].start"), "the box overlaps the robot"));
            }
            for (j, (b2, p2)) in self.boxes.iter().zip(boxes).enumerate().skip(i + 1) {
                if overlaps(&rect(b, p), &rect(b2, p2)) {
                    return Err(Error::invalid(
                        format!("boxes[{j}].start"),
                        format!("the box overlaps box {i}"),
                    ));
                }
            }
            for (k, o) in self.obstacles.iter().enumerate() {
                let obs = Shape2::Rect { pose: o.pose, half_x: o.size_x / 2.0, half_y: o.size_y / 2.0 };
                if overlaps(&rect(b, p), &obs) {
                    return Err(Error::invalid(
                        format!("boxes[{i}].start"),
                        format!("the box overlaps obstacle {k}"),
                    ));
                }
            }
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            let obs = Shape2::Rect { pose: o.pose, half_x: o.size_x / 2.0, half_y: o.size_y / 2.0 };
            if overlaps(&disc, &obs) {
                return Err(Error::invalid("robot_start", format!("the robot overlaps obstacle {k}")));
            }
        }
        Ok(())
    }

    /// Observation slot of each box: boxes sorted by mass, lightest first (ties keep their order),
    /// so that in the mass task each box keeps its slot whichever side it starts on.
    pub fn observation_order(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.boxes.len()).collect();
        order.sort_by(|&a, &b| self.boxes[a].mass.total_cmp(&self.boxes[b].mass));
        order
    }
}

#[cfg(test)]
mod tests {
    use crate::task::config::{Layout, TaskConfig};

    #[test]
    fn only_configuration_fixes_the_layout() {
        let mass = TaskConfig::mass();
        let c3 = mass.only_configuration(3).unwrap();
        assert_eq!(c3.layout, Layout::Fixed);
        let (r, b) = mass.configuration(3).unwrap();
        assert_eq!((c3.robot_start, c3.boxes[0].start, c3.boxes[1].start), (r, b[0], b[1]));
        let c9 = mass.only_configuration(9).unwrap();
        assert!(c9.boxes[0].start != mass.boxes[1].start && c9.validate().is_ok());
        assert!(TaskConfig::friction().only_configuration(1).is_err());
    }

    #[test]
    fn mass_configurations_turn_and_swap_the_scene() {
        let cfg = TaskConfig::mass();
        let (r, b) = cfg.configuration(0).unwrap();
        assert_eq!((r.angle, b[0].y, b[1].y), (0.0, 0.7, -0.7));
        let (_, b) = cfg.configuration(1).unwrap();
        assert_eq!((b[0].y, b[1].y), (-0.7, 0.7), "swapped: the light box starts below");
        let (r, b) = cfg.configuration(6).unwrap();
        assert!((r.angle - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((b[0].x + 0.7).abs() < 1e-12 && (b[0].y - 0.7).abs() < 1e-12, "{b:?}");
        assert!(cfg.configuration(8).is_err());
        assert_eq!(cfg.observation_order(), vec![0, 1]);
    }
}
