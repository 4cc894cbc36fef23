//! Physics edits: the changes a user makes to a task before running it (floor friction, box
//! masses, start noise, the robot's drive, the observation frame). One definition, used by the
//! CLI's `eval`, the browser facade and the Python package alike.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::sim::DriveModel;
use crate::task::config::{ObservationFrame, TaskConfig};

/// Changes to a task; a field left `None` keeps the task's own value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Edits {
    /// mu below the band line.
    pub mu_below: Option<f64>,
    /// mu above the band line.
    pub mu_above: Option<f64>,
    /// Box masses (kg), in config order.
    pub masses: Option<Vec<f64>>,
    /// Start noise (m and rad).
    pub start_noise: Option<f64>,
    /// The robot's drive.
    pub drive: Option<DriveModel>,
    /// The observation frame.
    pub observation: Option<ObservationFrame>,
}

impl Edits {
    /// Whether these edits change nothing.
    pub fn is_empty(&self) -> bool {
        *self == Edits::default()
    }

    /// `cfg` with these edits, validated (a negative mass or a NaN mu is an error naming the field).
    pub fn apply(&self, mut cfg: TaskConfig) -> Result<TaskConfig, Error> {
        if let Some(m) = self.mu_below {
            cfg.floor.mu_below = m;
        }
        if let Some(m) = self.mu_above {
            cfg.floor.mu_above = m;
        }
        if let Some(ms) = &self.masses {
            if ms.len() != cfg.boxes.len() {
                return Err(Error::Length { what: "masses", got: ms.len(), expected: cfg.boxes.len() });
            }
            for (b, m) in cfg.boxes.iter_mut().zip(ms) {
                b.mass = *m;
            }
        }
        if let Some(n) = self.start_noise {
            cfg.start_noise = n;
        }
        if let Some(d) = self.drive {
            cfg.robot.drive = d;
        }
        if let Some(o) = self.observation {
            cfg.observation = o;
        }
        cfg.validate()?;
        Ok(cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_apply_and_bad_ones_are_named() {
        let e = Edits { mu_below: Some(0.8), mu_above: Some(0.2), ..Default::default() };
        let cfg = e.apply(TaskConfig::friction()).unwrap();
        assert_eq!((cfg.floor.mu_below, cfg.floor.mu_above), (0.8, 0.2));
        let swapped = Edits { masses: Some(vec![200.0, 10.0]), ..Default::default() };
        let cfg = swapped.apply(TaskConfig::mass()).unwrap();
        assert_eq!(cfg.boxes[0].mass, 200.0);
        assert_eq!(cfg.boxes[1].mass, 10.0);
        assert!(Edits::default().is_empty());
        let short = Edits { masses: Some(vec![10.0]), ..Default::default() };
        assert!(short.apply(TaskConfig::mass()).unwrap_err().to_string().contains("masses"));
        let negative = Edits { masses: Some(vec![-1.0, 10.0]), ..Default::default() };
        assert!(negative.apply(TaskConfig::mass()).unwrap_err().to_string().contains("mass"));
        let nan = Edits { mu_below: Some(f64::NAN), ..Default::default() };
        assert!(nan.apply(TaskConfig::friction()).unwrap_err().to_string().contains("mu"));
    }
}
