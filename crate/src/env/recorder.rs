//! The episode recorder: the robot's and every box's path, path lengths, alpha(tau), running
//! energy totals, and the compact summary of a finished episode.

use serde::{Deserialize, Serialize};

use crate::task::{EnergyKind, StepEnergy};

/// A compact summary of a finished episode (no allocation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// The start configuration (0 for a fixed layout; `usize::MAX` for a random one).
    pub configuration: usize,
    /// Steps taken.
    pub steps: u32,
    /// Sum of the paper's rewards (without shaping).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub episode_return: f64,
    /// Did it succeed?
    pub success: bool,
    /// Did it end by too many collisions?
    pub collided_out: bool,
    /// Collision steps.
    pub collisions: u32,
    /// Total pushing energy (J).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub pushing_energy: f64,
    /// Total exact friction work (J).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub exact_work: f64,
    /// Total robot energy (J).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub robot_energy: f64,
    /// alpha(tau): the share of box 0's path on the lower-mu band, by the share of its footprint
    /// there (NaN if it never moved or the floor has one mu).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub alpha: f64,
    /// Box 0's path on the rougher band (m), by the share of its footprint there (NaN on a floor of
    /// one mu).
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub rough_path: f64,
    /// The least pushing energy of the scene at the start (J): [`crate::task::energy_to_go`].
    #[serde(default = "crate::math::nan", deserialize_with = "crate::math::nan_or_f64")]
    pub least_energy: f64,
    /// The episode's energy budget (J), if it had one.
    #[serde(default)]
    pub budget: Option<f64>,
    /// Did the episode end by spending more pushing energy than its budget?
    #[serde(default)]
    pub over_budget: bool,
    /// On success in a leave-the-circle task, the box (config index) that left.
    pub pushed_out: Option<usize>,
    /// Was the box that left the heaviest one?
    pub heavy_chosen: Option<bool>,
    /// The episode cost c(tau) it was rewarded with (successful episodes).
    pub episode_cost: Option<f64>,
}

/// The episode recorder: box paths and running totals.
#[derive(Clone, Debug, Default)]
pub struct Recorder {
    /// Summary so far.
    pub summary: EpisodeSummary,
    /// Robot centre after each step, the start first.
    pub robot_path: Vec<[f32; 2]>,
    /// Each box's centre after each step (config order), the start first.
    pub box_paths: Vec<Vec<[f32; 2]>>,
    /// Each box's path length (m).
    pub path_length: Vec<f64>,
    /// Each box's path length on the lower-mu band (m), by the share of its footprint there.
    pub slippery_length: Vec<f64>,
}

impl EpisodeSummary {
    /// The episode's total energy of a kind (J).
    pub fn energy(&self, kind: EnergyKind) -> f64 {
        StepEnergy { pushing: self.pushing_energy, exact: self.exact_work, robot: self.robot_energy }.of(kind)
    }
}

impl Recorder {
    pub(crate) fn clear(&mut self, boxes: usize, capacity: usize) {
        self.summary = EpisodeSummary::default();
        self.robot_path.clear();
        self.robot_path.reserve(capacity);
        self.box_paths.resize_with(boxes, Vec::new);
        for p in &mut self.box_paths {
            p.clear();
            p.reserve(capacity);
        }
        self.path_length.clear();
        self.path_length.resize(boxes, 0.0);
        self.slippery_length.clear();
        self.slippery_length.resize(boxes, 0.0);
    }

    /// alpha(tau) of box `i`: its path length on the lower-mu band over its whole path (NaN if it
    /// never moved, or on a floor of one mu, where the slippery length is NaN).
    pub fn alpha(&self, i: usize) -> f64 {
        if self.path_length[i] > 0.0 {
            self.slippery_length[i] / self.path_length[i]
        } else {
            f64::NAN
        }
    }

    /// Box `i`'s path length on the rougher band (m; NaN on a floor of one mu).
    pub fn rough_length(&self, i: usize) -> f64 {
        self.path_length[i] - self.slippery_length[i]
    }
}
