//! The episode recorder: the robot's and every box's path, path lengths, alpha(tau), running
//! energy totals, and the compact summary of a finished episode.

use serde::{Deserialize, Serialize};

use crate::math::DVec2;
use crate::task::cost::{EnergyKind, StepEnergy};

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
    /// Box 0's path on the low-friction band over its whole path (NaN if it never moved).
    #[serde(deserialize_with = "crate::math::nan_or_f64")]
    pub alpha: f64,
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
    /// Each box's path length on the low-friction band (m).
    pub low_band_length: Vec<f64>,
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
        self.low_band_length.clear();
        self.low_band_length.resize(boxes, 0.0);
    }

    /// alpha(tau) of box `i`: path length on the low band over the whole path (NaN if none).
    pub fn alpha(&self, i: usize) -> f64 {
        if self.path_length[i] > 0.0 {
            self.low_band_length[i] / self.path_length[i]
        } else {
            f64::NAN
        }
    }
}

/// Length of the part of segment a-b with y < split.
pub(crate) fn low_band_part(a: DVec2, b: DVec2, split: f64) -> f64 {
    let len = (b - a).length();
    let (la, lb) = (a.y < split, b.y < split);
    match (la, lb) {
        (true, true) => len,
        (false, false) => 0.0,
        _ => {
            let t = (split - a.y) / (b.y - a.y);
            let frac = if la { t } else { 1.0 - t };
            len * frac.clamp(0.0, 1.0)
        }
    }
}
