//! What is still to do: the distance and the least energy still needed to reach the goal, from
//! where the boxes are. The distance is the reward's shaping potential; the energy the potential
//! of an energy budget's cost shaping.

use crate::sim::friction::{Floor, GRAVITY};
use crate::sim::geometry::Footprint;
use crate::task::config::{Goal, TaskConfig};

/// The distance (m) still to go: box 0 to the goal region, or the farthest box to the circle's
/// edge (0 once there). The reward's shaping potential is `-shaping x` this.
pub fn distance_to_go(cfg: &TaskConfig, footprints: &[Footprint]) -> f64 {
    match cfg.goal {
        Goal::Region { region } => {
            let Some(fp) = footprints.first() else { return 0.0 };
            let p = fp.centre;
            let dx = (region.x_min - p.x).max(0.0).max(p.x - region.x_max);
            let dy = (region.y_min - p.y).max(0.0).max(p.y - region.y_max);
            libm::sqrt(dx * dx + dy * dy)
        }
        Goal::LeaveCircle { radius, .. } => {
            let o = cfg.circle_centre();
            let far = footprints.iter().map(|fp| (fp.centre - o).length()).fold(0.0, f64::max);
            (radius - far).max(0.0)
        }
    }
}

/// The least pushing energy still needed to reach the goal (J): the paper's E of the cheapest
/// path of pure translation from where the boxes are, ignoring the robot and the other boxes. For a
/// goal region: box 0 travels horizontally along one row and vertically to it and from it, the row
/// chosen among its own, the goal's and the rows wholly on either band, each metre charged at the
/// footprint-averaged mu of its height. For leaving a circle: the cheapest box pushed straight out.
/// Zero once the goal is reached. A learning aid (the potential of the budget's cost shaping), not
/// a physical quantity of the episode.
pub fn energy_to_go(cfg: &TaskConfig, footprints: &[Footprint]) -> f64 {
    let floor = &cfg.floor;
    match cfg.goal {
        Goal::Region { region } => {
            let Some(fp) = footprints.first() else { return 0.0 };
            let p = fp.centre;
            if region.contains(p) {
                return 0.0;
            }
            let (s, c) = (libm::sin(fp.angle), libm::cos(fp.angle));
            let ext = fp.half_x * s.abs() + fp.half_y * c.abs();
            let mg = cfg.boxes[0].mass * GRAVITY;
            let dx = (region.x_min - p.x).max(0.0).max(p.x - region.x_max);
            let inset = (region.y_max - region.y_min).min(2e-3) * 0.5;
            let y_goal = p.y.clamp(region.y_min + inset, region.y_max - inset);
            let low = floor.split_y - ext - 1e-3;
            let high = floor.split_y + ext + 1e-3;
            let room = &cfg.room;
            [p.y, y_goal, low, high]
                .into_iter()
                .filter(|y| *y > room.y_min + ext && *y < room.y_max - ext)
                .map(|row| {
                    mg * (vertical_mu(floor, ext, p.y, row)
                        + band_mu(floor, ext, row) * dx
                        + vertical_mu(floor, ext, row, y_goal))
                })
                .fold(f64::INFINITY, f64::min)
                .min(f64::MAX)
        }
        Goal::LeaveCircle { radius, .. } => {
            let o = cfg.circle_centre();
            let outside = footprints.iter().filter(|fp| (fp.centre - o).length() > radius).count();
            if outside == 1 {
                return 0.0;
            }
            footprints
                .iter()
                .zip(&cfg.boxes)
                .map(|(fp, b)| {
                    floor.mean_mu(fp) * b.mass * GRAVITY * (radius - (fp.centre - o).length()).max(0.0)
                })
                .fold(f64::INFINITY, f64::min)
        }
    }
}

/// The footprint-averaged mu of a box of vertical half-extent `ext` centred at height `y`.
fn band_mu(floor: &Floor, ext: f64, y: f64) -> f64 {
    let below = ((floor.split_y - (y - ext)) / (2.0 * ext)).clamp(0.0, 1.0);
    floor.mu_above + (floor.mu_below - floor.mu_above) * below
}

/// The integral of [`band_mu`] over heights from `a` to `b` (its absolute value): exact, as the
/// integrand is piecewise linear with corners where the footprint's edges cross the band line.
fn vertical_mu(floor: &Floor, ext: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let mut cuts = [lo, floor.split_y - ext, floor.split_y + ext, hi];
    cuts[1] = cuts[1].clamp(lo, hi);
    cuts[2] = cuts[2].clamp(lo, hi);
    cuts.windows(2)
        .map(|w| 0.5 * (band_mu(floor, ext, w[0]) + band_mu(floor, ext, w[1])) * (w[1] - w[0]))
        .sum()
}
