//! What is still to do: the distance and the least energy still needed to reach the goal, from
//! where the boxes are. The distance is the reward's shaping potential; the least energy is what
//! an energy budget is measured against (a budget of 1.3 is 1.3 times the scene's least energy at
//! the start) and the potential of the Lagrangian budget's cost shaping.
//!
//! The least energy is the paper's pushing energy E of the cheapest path of pure translation,
//! ignoring the robot and the other boxes: `m g integral mu_bar ds` over the box centre's path,
//! where `mu_bar` is the mu averaged over the footprint. On a two-band floor `mu_bar` depends only
//! on the signed distance u from the band line (constant on each band, linear where the footprint
//! straddles the line), so the cheapest path obeys Snell's law, `mu_bar sin(phi) = c` along it
//! (phi from the line's normal), and may run along a line of least mu ("a lane"). The solver below
//! follows that exactly, in closed form per piece of the floor, for paths that cross the band line
//! at most once each way or detour to a lane; the tests compare it with Dijkstra on a fine grid.

use crate::math::DVec2;
use crate::sim::{Floor, GRAVITY};
use crate::sim::{Footprint, Rect};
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

/// The distance (m) from the robot at `robot` to the box it has to push (the potential of the
/// approach shaping): box 0 for a goal region; for a circle the nearest of the boxes in
/// `candidates` (bit i for box i, [`boxes_within`]).
// Not inlined: inlined at its two calls in `Env::step` it made the wasm module 138 bytes larger
// (scripts/package.sh, 2026-12-24: 1,500,131 against 1,499,993 bytes, then over the 1.5 MB goal).
#[inline(never)]
pub fn distance_to_work(cfg: &TaskConfig, robot: DVec2, footprints: &[Footprint], candidates: u32) -> f64 {
    match cfg.goal {
        Goal::Region { .. } => footprints.first().map_or(0.0, |fp| (fp.centre - robot).length()),
        Goal::LeaveCircle { .. } => footprints
            .iter()
            .enumerate()
            .filter(|&(i, _)| candidates >> i & 1 == 1)
            .map(|(_, fp)| (fp.centre - robot).length())
            .fold(f64::INFINITY, f64::min)
            .min(1e3),
    }
}

/// The boxes (bit i for box i) whose least energy at the start (`box_least`, J) fits the
/// episode's budget: the ones worth approaching. Every box without a budget, or where none fits.
pub fn boxes_within(box_least: &[f64], budget: Option<f64>) -> u32 {
    let all = (1 << box_least.len()) - 1;
    let Some(b) = budget else { return all };
    let mut fit = 0;
    for (i, &e) in box_least.iter().enumerate() {
        fit |= ((e <= b) as u32) << i;
    }
    if fit == 0 {
        all
    } else {
        fit
    }
}

/// The least pushing energy still needed to reach the goal (J), from where the boxes are: for a
/// goal region, box 0's cheapest path into it; for leaving a circle, the cheapest box pushed
/// straight out ([`box_energy_to_go`]). Zero once the goal is reached.
pub fn energy_to_go(cfg: &TaskConfig, footprints: &[Footprint]) -> f64 {
    match cfg.goal {
        Goal::Region { region } => {
            let Some(fp) = footprints.first() else { return 0.0 };
            if region.contains(fp.centre) {
                return 0.0;
            }
            cfg.boxes[0].mass * GRAVITY * least_mu_length(&cfg.floor, &cfg.room, fp, &region)
        }
        Goal::LeaveCircle { radius, .. } => {
            let o = cfg.circle_centre();
            let outside = footprints.iter().filter(|fp| (fp.centre - o).length() > radius).count();
            if outside == 1 {
                return 0.0;
            }
            (0..footprints.len()).map(|i| box_energy_to_go(cfg, footprints, i)).fold(f64::INFINITY, f64::min)
        }
    }
}

/// The least energy (J) to finish with box `i`: for a goal region, [`energy_to_go`] (only box 0
/// counts); for leaving a circle, box i pushed straight out along the radius through its centre
/// (0 if it is already out), the integral of `mu_bar` along that segment.
pub fn box_energy_to_go(cfg: &TaskConfig, footprints: &[Footprint], i: usize) -> f64 {
    let Some(fp) = footprints.get(i) else { return f64::INFINITY };
    match cfg.goal {
        Goal::Region { .. } if i == 0 => energy_to_go(cfg, footprints),
        Goal::Region { .. } => f64::INFINITY,
        Goal::LeaveCircle { radius, .. } => {
            let o = cfg.circle_centre();
            let r = fp.centre - o;
            let d = r.length();
            if d > radius {
                return 0.0;
            }
            let dir = if d > 0.0 { r * (1.0 / d) } else { DVec2::new(1.0, 0.0) };
            let exit = o + dir * radius;
            let medium = Medium::of(&cfg.floor, &cfg.room, fp);
            let (ua, ub) = (medium.u(fp.centre), medium.u(exit));
            cfg.boxes[i].mass * GRAVITY * medium.mean_mu(ua, ub) * (radius - d)
        }
    }
}

/// The integral of `mu_bar` (m) along the cheapest pure translation of `fp` into `region`, inside
/// the room (`INFINITY` if the region holds no place for the box centre).
pub fn least_mu_length(floor: &Floor, room: &Rect, fp: &Footprint, region: &Rect) -> f64 {
    least_mu_path(floor, room, fp, region).0
}

/// The unit vector (world frame) in which to push `fp` for the cheapest way into `region`: minus
/// the gradient of [`least_mu_length`] in the box centre, by forward differences of `h` (m) along
/// x and y of the cost of the cheapest path's plan (where across the bands it ends, and by which
/// lane) from the shifted start. The plan is kept because the least cost is its minimum over
/// plans, whose gradient is the best plan's (the envelope theorem): one path's cost per difference
/// instead of a search. Zero in the region, or where no place in it fits or the gradient vanishes.
pub fn least_mu_descent(floor: &Floor, room: &Rect, fp: &Footprint, region: &Rect, h: f64) -> DVec2 {
    least_mu_length_and_descent(floor, room, fp, region, h).1
}

/// A goal region's [`energy_to_go`] (box 0's, J, from `fp`, box 0's footprint) and box 0's
/// [`least_mu_descent`], from one search for the cheapest path: the scene-descent observation
/// needs both after every step that moves the box, and the search is most of their cost.
pub fn region_to_go_and_descent(cfg: &TaskConfig, fp: &Footprint, region: &Rect, h: f64) -> (f64, DVec2) {
    if region.contains(fp.centre) {
        return (0.0, DVec2::ZERO);
    }
    let (length, descent) = least_mu_length_and_descent(&cfg.floor, &cfg.room, fp, region, h);
    (cfg.boxes[0].mass * GRAVITY * length, descent)
}

/// [`least_mu_length`] and [`least_mu_descent`] from one search for the cheapest path.
fn least_mu_length_and_descent(
    floor: &Floor,
    room: &Rect,
    fp: &Footprint,
    region: &Rect,
    h: f64,
) -> (f64, DVec2) {
    let (best, plan) = least_mu_path(floor, room, fp, region);
    let Some(plan) = plan.filter(|_| best.is_finite() && best > 0.0) else { return (best, DVec2::ZERO) };
    let cost = |d: DVec2| {
        let moved = Footprint { centre: fp.centre + d * h, ..*fp };
        plan.cost(floor, room, &moved, region)
    };
    let base = cost(DVec2::ZERO);
    let g = DVec2::new(cost(DVec2::new(1.0, 0.0)) - base, cost(DVec2::new(0.0, 1.0)) - base) / h;
    let len = libm::sqrt(g.x * g.x + g.y * g.y);
    (best, if len.is_finite() && len > 1e-12 { -g / len } else { DVec2::ZERO })
}

/// The cheapest path's plan: where across the bands it ends in the region (`uq`), and the lane it
/// runs along first on a detour beyond both ends.
#[derive(Clone, Copy, Debug)]
struct PathPlan {
    lane: Option<f64>,
    uq: f64,
}

impl PathPlan {
    /// The plan's least cost (the integral of `mu_bar`) from `fp`, for [`least_mu_descent`].
    fn cost(&self, floor: &Floor, room: &Rect, fp: &Footprint, region: &Rect) -> f64 {
        let Some(frame) = PathFrame::of(floor, room, fp, region) else { return f64::INFINITY };
        let mut legs = Legs::default();
        match self.lane {
            None => frame.medium.push_path(&mut legs, frame.up, self.uq),
            Some(lane) => {
                frame.medium.push_path(&mut legs, frame.up, lane);
                frame.medium.push_path(&mut legs, lane, self.uq);
            }
        }
        legs.cost(frame.d)
    }
}

/// A footprint's place against the bands and the region, in (u, v): u across the band line, v
/// along it.
struct PathFrame {
    medium: Medium,
    up: f64,
    d: f64,
    ulo: f64,
    uhi: f64,
}

impl PathFrame {
    /// `None` if the region holds no place for the box centre.
    fn of(floor: &Floor, room: &Rect, fp: &Footprint, region: &Rect) -> Option<PathFrame> {
        let medium = Medium::of(floor, room, fp);
        let (n, _) = floor.line();
        let t = DVec2::new(n.y, n.x);
        let p = fp.centre;
        let (up, vp) = (medium.u(p), t.dot(p));
        // The region in (u, v), clipped to where the box centre fits in the room.
        let (region_u, region_v, room_v) = if floor.split_x.is_some() {
            ((region.x_min, region.x_max), (region.y_min, region.y_max), (room.y_min, room.y_max))
        } else {
            ((region.y_min, region.y_max), (region.x_min, region.x_max), (room.x_min, room.x_max))
        };
        let off = floor.line().1;
        let ulo = (region_u.0 - off).max(medium.lo);
        let uhi = (region_u.1 - off).min(medium.hi);
        let ext_t = footprint_extent(fp, t);
        let vlo = region_v.0.max(room_v.0 + ext_t);
        let vhi = region_v.1.min(room_v.1 - ext_t);
        if ulo > uhi || vlo > vhi {
            return None;
        }
        let d = (vlo - vp).max(0.0).max(vp - vhi);
        Some(PathFrame { medium, up, d, ulo, uhi })
    }
}

/// [`least_mu_length`] and the plan of the path that gives it.
fn least_mu_path(floor: &Floor, room: &Rect, fp: &Footprint, region: &Rect) -> (f64, Option<PathPlan>) {
    let Some(PathFrame { medium, up, d, ulo, uhi }) = PathFrame::of(floor, room, fp, region) else {
        return (f64::INFINITY, None);
    };
    let clamp_q = |u: f64| u.clamp(ulo, uhi);
    let lanes = [-medium.e, medium.e, medium.lo, medium.hi].map(|u| u.clamp(medium.lo, medium.hi));
    let monotone = |uq: f64| {
        let mut legs = Legs::default();
        medium.push_path(&mut legs, up, uq);
        legs.cost(d)
    };
    // Monotone paths into the region: the place where they end is searched between the corners of
    // mu_bar (golden section, the cost being unimodal between them).
    let mut cuts = [ulo, clamp_q(up), clamp_q(-medium.e), clamp_q(medium.e), uhi];
    cuts.sort_by(f64::total_cmp);
    // The cost at each cut, once: neighbouring windows share an end, and where the region lies
    // beyond the line's strip, cuts coincide (four of the five in the paper's scene).
    let mut at_cut = [0.0; 5];
    for k in 0..cuts.len() {
        at_cut[k] = if k > 0 && cuts[k].to_bits() == cuts[k - 1].to_bits() {
            at_cut[k - 1]
        } else {
            monotone(cuts[k])
        };
    }
    let (mut best, mut plan) = (f64::INFINITY, None);
    for (k, w) in cuts.windows(2).enumerate() {
        let (cost, uq) = golden_min(&monotone, (w[0], at_cut[k]), (w[1], at_cut[k + 1]));
        if cost < best || plan.is_none() {
            plan = Some(PathPlan { lane: None, uq });
        }
        best = best.min(cost);
    }
    // Detours to a lane beyond both ends (a cheaper band on the far side), then into the region.
    for lane in lanes {
        let uq = clamp_q(lane);
        let (a, b) = (up.min(uq), up.max(uq));
        if lane < a || lane > b {
            let mut legs = Legs::default();
            medium.push_path(&mut legs, up, lane);
            medium.push_path(&mut legs, lane, uq);
            let cost = legs.cost(d);
            if cost < best {
                plan = Some(PathPlan { lane: Some(lane), uq });
            }
            best = best.min(cost);
        }
    }
    (best, plan)
}

/// The pushing energy (J) of box 0 pushed in a straight line, in pure translation, to the goal
/// region's nearest point: the path that ignores the floor (NaN for a circle task).
pub fn straight_energy(cfg: &TaskConfig, fp: &Footprint) -> f64 {
    let Goal::Region { region } = cfg.goal else { return f64::NAN };
    // Where the box centre fits: the region inside the room less the footprint's reach.
    let (ex, ey) = (footprint_extent(fp, DVec2::new(1.0, 0.0)), footprint_extent(fp, DVec2::new(0.0, 1.0)));
    let room = &cfg.room;
    let region = Rect {
        x_min: region.x_min.max(room.x_min + ex),
        x_max: region.x_max.min(room.x_max - ex),
        y_min: region.y_min.max(room.y_min + ey),
        y_max: region.y_max.min(room.y_max - ey),
    };
    if region.x_min > region.x_max || region.y_min > region.y_max {
        return f64::INFINITY;
    }
    let p = fp.centre;
    let q = DVec2::new(p.x.clamp(region.x_min, region.x_max), p.y.clamp(region.y_min, region.y_max));
    let medium = Medium::of(&cfg.floor, &cfg.room, fp);
    cfg.boxes[0].mass * GRAVITY * medium.mean_mu(medium.u(p), medium.u(q)) * (q - p).length()
}

/// Whether the goal region holds a place where box 0 (at the angle of `fp`) lies wholly on the
/// lower-mu band (false on a floor of one mu, or for a circle task).
pub fn slippery_band_reaches_goal(cfg: &TaskConfig, fp: &Footprint) -> bool {
    let Goal::Region { region } = cfg.goal else { return false };
    let floor = &cfg.floor;
    if !floor.is_banded() {
        return false;
    }
    let medium = Medium::of(floor, &cfg.room, fp);
    let (_, off) = floor.line();
    let (lo, hi) =
        if floor.split_x.is_some() { (region.x_min, region.x_max) } else { (region.y_min, region.y_max) };
    let (ulo, uhi) = ((lo - off).max(medium.lo), (hi - off).min(medium.hi));
    if floor.mu_below < floor.mu_above {
        ulo <= uhi && ulo <= -medium.e
    } else {
        ulo <= uhi && uhi >= medium.e
    }
}

/// The least of `f` over [a, b], by golden-section search (for `f` unimodal there), the ends
/// included (given with their values, `fa = f(a)` and `fb = f(b)`), and where it is.
fn golden_min(f: &impl Fn(f64) -> f64, (a, fa): (f64, f64), (b, fb): (f64, f64)) -> (f64, f64) {
    let mut at = if fb < fa { b } else { a };
    let mut best = fa.min(fb);
    if b - a <= 1e-12 {
        return (best, at);
    }
    const R: f64 = 0.618_033_988_749_895;
    let (mut lo, mut hi) = (a, b);
    let (mut x1, mut x2) = (hi - R * (hi - lo), lo + R * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..44 {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - R * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + R * (hi - lo);
            f2 = f(x2);
        }
    }
    for (x, fx) in [(x1, f1), (x2, f2)] {
        if fx < best {
            at = x;
        }
        best = best.min(fx);
    }
    (best, at)
}

/// The half-extent of a footprint along a unit direction.
fn footprint_extent(fp: &Footprint, n: DVec2) -> f64 {
    let (s, c) = (libm::sin(fp.angle), libm::cos(fp.angle));
    fp.half_x * (c * n.x + s * n.y).abs() + fp.half_y * (-s * n.x + c * n.y).abs()
}

/// The floor as a box of one footprint feels it: `mu_bar(u)`, u the signed distance of the
/// centre from the band line (mu_below for u <= -e, mu_above for u >= e, linear between), with the
/// range of u where the footprint fits in the room.
struct Medium {
    below: f64,
    above: f64,
    e: f64,
    off: f64,
    n: DVec2,
    lo: f64,
    hi: f64,
}

impl Medium {
    fn of(floor: &Floor, room: &Rect, fp: &Footprint) -> Medium {
        let (n, off) = floor.line();
        let e = footprint_extent(fp, n).max(1e-9);
        let (rlo, rhi) =
            if floor.split_x.is_some() { (room.x_min, room.x_max) } else { (room.y_min, room.y_max) };
        let (lo, hi) = (rlo - off + e, rhi - off - e);
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.5 * (lo + hi), 0.5 * (lo + hi)) };
        Medium { below: floor.mu_below, above: floor.mu_above, e, off, n, lo, hi }
    }

    fn u(&self, p: DVec2) -> f64 {
        self.n.dot(p) - self.off
    }

    fn mu(&self, u: f64) -> f64 {
        let below_share = ((self.e - u) / (2.0 * self.e)).clamp(0.0, 1.0);
        self.above + (self.below - self.above) * below_share
    }

    /// The mean of `mu_bar` over u from a to b (mu_bar(a) if they agree).
    fn mean_mu(&self, a: f64, b: f64) -> f64 {
        let mut legs = Legs::default();
        self.push_path(&mut legs, a, b);
        let len: f64 = legs.pieces[..legs.n].iter().map(|p| p.len).sum();
        if len > 0.0 {
            legs.pieces[..legs.n].iter().map(|p| 0.5 * (p.mu0 + p.mu1) * p.len).sum::<f64>() / len
        } else {
            self.mu(a)
        }
    }

    /// Appends the pieces of the floor met going from u = a to u = b.
    fn push_path(&self, legs: &mut Legs, a: f64, b: f64) {
        let mut cuts = [a, -self.e, self.e, b];
        let (lo, hi) = (a.min(b), a.max(b));
        cuts[1] = cuts[1].clamp(lo, hi);
        cuts[2] = cuts[2].clamp(lo, hi);
        if a > b {
            cuts.swap(1, 2);
        }
        for w in cuts.windows(2) {
            let len = (w[1] - w[0]).abs();
            if len > 0.0 {
                legs.push(Piece { len, mu0: self.mu(w[0]), mu1: self.mu(w[1]) });
            }
        }
        if a == b {
            // No way across the bands: a point, where the path runs along the line.
            legs.push(Piece { len: 0.0, mu0: self.mu(a), mu1: self.mu(a) });
        }
    }
}

/// A stretch of a path across the bands: its length in u and `mu_bar` at its two ends (linear
/// between).
#[derive(Clone, Copy, Default)]
struct Piece {
    len: f64,
    mu0: f64,
    mu1: f64,
}

impl Piece {
    fn is_flat(&self) -> bool {
        (self.mu1 - self.mu0).abs() <= 1e-12 * self.mu0.abs().max(1e-300)
    }

    /// The distance along the band line and the cost (integral of mu ds) of crossing this piece
    /// with Snell's constant `c` (c <= the piece's least mu; infinite distance at c = mu on a flat
    /// piece).
    fn crossing(&self, c: f64) -> (f64, f64) {
        (self.along(c), self.cost(c))
    }

    /// The distance of [`Piece::crossing`] alone (the bisection needs only it; the cost's
    /// logarithms were half of the time the scene observation took).
    fn along(&self, c: f64) -> f64 {
        Along::of(self).at(c)
    }

    /// The cost of [`Piece::crossing`].
    fn cost(&self, c: f64) -> f64 {
        if self.len == 0.0 {
            return 0.0;
        }
        if self.is_flat() {
            let mu = self.mu0;
            let s = root(mu, c);
            if s == 0.0 {
                return if c == 0.0 { 0.0 } else { f64::INFINITY };
            }
            return self.len * mu * mu / s;
        }
        let (ml, mh, slope) = self.sloped();
        let g = |m: f64| 0.5 * m * root(m, c) + 0.5 * c * c * log_root(m, c);
        (g(mh) - g(ml)) / slope
    }

    /// The least and greatest mu of a sloped piece, and its slope.
    fn sloped(&self) -> (f64, f64, f64) {
        let (ml, mh) = (self.mu0.min(self.mu1), self.mu0.max(self.mu1));
        (ml, mh, (mh - ml) / self.len)
    }
}

/// sqrt(m^2 - c^2), 0 below.
fn root(m: f64, c: f64) -> f64 {
    Along::root2(m * m, c)
}

/// ln(m + sqrt(m^2 - c^2)), the antiderivative in Snell's integrals.
fn log_root(m: f64, c: f64) -> f64 {
    libm::log(m + root(m, c))
}

/// [`Piece::along`] with what does not depend on c worked out once (a piece's kind, its least
/// and greatest mu, their squares and its slope): the bisection evaluates it 48 times per path.
/// The same arithmetic on the same values, so the same bits (a unit test compares the two).
#[derive(Clone, Copy)]
enum Along {
    /// A piece of no length.
    None,
    /// One mu along the piece, and its square.
    Flat { len: f64, mu2: f64 },
    /// mu from `ml` to `mh` at `slope` per metre, with their squares.
    Sloped { ml: f64, ml2: f64, mh: f64, mh2: f64, slope: f64 },
}

impl Along {
    fn of(p: &Piece) -> Along {
        if p.len == 0.0 {
            Along::None
        } else if p.is_flat() {
            Along::Flat { len: p.len, mu2: p.mu0 * p.mu0 }
        } else {
            let (ml, mh, slope) = p.sloped();
            Along::Sloped { ml, ml2: ml * ml, mh, mh2: mh * mh, slope }
        }
    }

    /// `root(m, c)` of [`root`], given m's square.
    fn root2(m2: f64, c: f64) -> f64 {
        libm::sqrt((m2 - c * c).max(0.0))
    }

    fn at(&self, c: f64) -> f64 {
        match *self {
            Along::None => 0.0,
            Along::Flat { len, mu2 } => {
                let s = Along::root2(mu2, c);
                if s == 0.0 {
                    return if c == 0.0 { 0.0 } else { f64::INFINITY };
                }
                len * c / s
            }
            Along::Sloped { ml, ml2, mh, mh2, slope } => {
                if c > 0.0 {
                    c / slope * (libm::log(mh + Along::root2(mh2, c)) - libm::log(ml + Along::root2(ml2, c)))
                } else {
                    0.0
                }
            }
        }
    }
}

/// The pieces of one path (a few at most: two crossings of the line's strip).
#[derive(Default)]
struct Legs {
    pieces: [Piece; 8],
    n: usize,
}

impl Legs {
    fn push(&mut self, p: Piece) {
        if self.n < self.pieces.len() {
            self.pieces[self.n] = p;
            self.n += 1;
        }
    }

    fn crossing(&self, c: f64, skip_flat_at: Option<f64>) -> (f64, f64) {
        let (mut par, mut cost) = (0.0, 0.0);
        for p in &self.pieces[..self.n] {
            if skip_flat_at.is_some_and(|m| p.is_flat() && p.mu0 <= m) {
                continue;
            }
            let (a, b) = p.crossing(c);
            par += a;
            cost += b;
        }
        (par, cost)
    }

    /// The least integral of mu ds over paths through these pieces (in order, monotone in u along
    /// each) that also travel `d` along the band line: Snell's constant c solved for the distance,
    /// or, when the distance needs more, a run along the pieces of least mu (a lane).
    fn cost(&self, d: f64) -> f64 {
        let pieces = &self.pieces[..self.n];
        let m = pieces.iter().map(|p| p.mu0.min(p.mu1)).fold(f64::INFINITY, f64::min);
        if !m.is_finite() {
            return 0.0;
        }
        // Where the least mu holds only at a point (a corner of mu_bar, or a path that does not
        // cross the bands), the path runs along the line there once Snell's curve reaches it
        // tangentially. Where it holds along a stretch, a ray crosses that stretch at an angle
        // for any distance (the distance grows without bound as c nears m), so c is solved for.
        let lane: f64 = pieces.iter().filter(|p| p.is_flat() && p.mu0 <= m).map(|p| p.len).sum();
        if lane == 0.0 {
            let (par, cost) = self.crossing(m, Some(m));
            if d >= par {
                return m * (d - par) + cost;
            }
        }
        // Bisection on c in [0, m): the distance along the line grows with c.
        let (mut lo, mut hi) = (0.0, m);
        if d == 0.0 {
            // Every piece's distance is at least 0 (a sloped piece's two mu differ by more than
            // 1e-12 of mu, is_flat's bound, so its logarithms differ by far more than log's
            // error), so `along < d` never holds: the bisection's steps are its halvings of hi
            // (a sixth of the paths the scene-descent training solves; the same bits).
            for _ in 0..48 {
                hi = 0.5 * (lo + hi);
            }
        } else {
            let mut along = [Along::None; 8];
            for (a, p) in along.iter_mut().zip(pieces) {
                *a = Along::of(p);
            }
            for _ in 0..48 {
                let mid = 0.5 * (lo + hi);
                let at = along[..self.n].iter().fold(0.0, |sum, a| sum + a.at(mid));
                if at < d {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
        }
        self.crossing(0.5 * (lo + hi), None).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::task::config::ROOM;
    use rand_xoshiro::rand_core::SeedableRng;

    /// Dijkstra over box-centre positions on a grid of `h` metres with moves of up to `reach` cells
    /// each way (reach 5: 80 directions, at most 5.7 degrees off any heading, so at most 0.5%
    /// longer), each move charged the midpoint-rule integral of mu_bar along it: a feasible path,
    /// so an upper bound a little above the continuous least energy. Paths start with a straight
    /// move from the exact start to a node near it and end with one into the region.
    fn dijkstra(floor: &Floor, room: &Rect, fp: &Footprint, region: &Rect, h: f64, reach: i64) -> f64 {
        use std::cmp::Reverse;
        use std::collections::BinaryHeap;
        let medium = Medium::of(floor, room, fp);
        let ext_x = footprint_extent(fp, DVec2::new(1.0, 0.0));
        let ext_y = footprint_extent(fp, DVec2::new(0.0, 1.0));
        let (x0, y0) = (room.x_min + ext_x, room.y_min + ext_y);
        let nx = ((room.x_max - ext_x - x0) / h) as i64 + 1;
        let ny = ((room.y_max - ext_y - y0) / h) as i64 + 1;
        let at = |i: i64, j: i64| DVec2::new(x0 + i as f64 * h, y0 + j as f64 * h);
        let si = ((fp.centre.x - x0) / h).round() as i64;
        let sj = ((fp.centre.y - y0) / h).round() as i64;
        let mut dist = vec![f64::INFINITY; (nx * ny) as usize];
        let mut heap = BinaryHeap::new();
        // From the exact start straight to each node near it.
        for i in (si - reach).max(0)..=(si + reach).min(nx - 1) {
            for j in (sj - reach).max(0)..=(sj + reach).min(ny - 1) {
                let s = at(i, j);
                let c = medium.mean_mu(medium.u(fp.centre), medium.u(s)) * (s - fp.centre).length();
                dist[(j * nx + i) as usize] = c;
                heap.push((Reverse(c.to_bits()), i, j));
            }
        }
        let mut moves = vec![];
        for a in -reach..=reach {
            for b in -reach..=reach {
                let g = (1..=reach).filter(|k| a % k == 0 && b % k == 0).max().unwrap_or(1);
                if (a, b) != (0, 0) && g == 1 {
                    moves.push((a, b));
                }
            }
        }
        // Each node settled also ends a path by a straight move to the region's nearest point.
        let mut best = f64::INFINITY;
        while let Some((Reverse(bits), i, j)) = heap.pop() {
            let e = f64::from_bits(bits);
            if e >= best {
                return best;
            }
            if e > dist[(j * nx + i) as usize] {
                continue;
            }
            let p = at(i, j);
            let q = DVec2::new(p.x.clamp(region.x_min, region.x_max), p.y.clamp(region.y_min, region.y_max));
            best = best.min(e + medium.mean_mu(medium.u(p), medium.u(q)) * (q - p).length());
            for &(a, b) in &moves {
                let (ni, nj) = (i + a, j + b);
                if ni < 0 || nj < 0 || ni >= nx || nj >= ny {
                    continue;
                }
                let q = at(ni, nj);
                let (ua, ub) = (medium.u(p), medium.u(q));
                let mid: f64 = (0..8).map(|k| medium.mu(ua + (ub - ua) * (k as f64 + 0.5) / 8.0)).sum();
                let c = e + mid / 8.0 * (q - p).length();
                let slot = &mut dist[(nj * nx + ni) as usize];
                if c < *slot {
                    *slot = c;
                    heap.push((Reverse(c.to_bits()), ni, nj));
                }
            }
        }
        best
    }

    fn square(x: f64, y: f64) -> Footprint {
        Footprint { centre: DVec2::new(x, y), angle: 0.0, half_x: 0.22645, half_y: 0.22645 }
    }

    #[test]
    fn the_papers_scene_costs_its_least_energy() {
        // The paper's friction scene: the closed form against Dijkstra on a 1 cm grid (whose 32
        // directions, as `python3 scripts/min_energy.py` has them, give 81.2 J: 1.2% above).
        let cfg = TaskConfig::friction();
        let fp = square(-1.2, -0.4);
        let Goal::Region { region } = cfg.goal else { unreachable!() };
        let exact = 98.0 * least_mu_length(&cfg.floor, &cfg.room, &fp, &region);
        let grid = 98.0 * dijkstra(&cfg.floor, &cfg.room, &fp, &region, 0.01, 7);
        assert!(exact <= grid + 1e-9 && exact > 0.995 * grid, "closed form {exact} J, grid {grid} J");
        assert!((80.0..80.5).contains(&exact), "{exact}");
        assert_eq!(energy_to_go(&cfg, &[fp]), exact);
    }

    #[test]
    fn least_energy_agrees_with_dijkstra_on_drawn_floors() {
        // Floors of every kind (either band rough, horizontal and vertical lines, one mu), starts
        // and regions across the room: the closed form is never above the grid's feasible path
        // and within 1.2% below it (the grid's own excess over the continuous minimum: its
        // directions, and the start snapped to a node).
        let mut rng = crate::math::SeededRng::seed_from_u64(11);
        let mut worst = 0.0f64;
        for case in 0..60 {
            let r = |rng: &mut crate::math::SeededRng, lo: f64, hi: f64| {
                lo + (hi - lo) * crate::math::uniform(rng)
            };
            let split = r(&mut rng, -1.5, 1.5);
            let floor = Floor {
                mu_below: r(&mut rng, 0.05, 1.0),
                mu_above: if case % 7 == 0 { 0.4 } else { r(&mut rng, 0.05, 1.0) },
                split_y: split,
                split_x: if case % 2 == 0 { Some(split) } else { None },
            };
            let floor = if case % 7 == 0 { Floor { mu_below: 0.4, ..floor } } else { floor };
            let fp = Footprint {
                centre: DVec2::new(r(&mut rng, -2.8, 2.8), r(&mut rng, -2.2, 2.1)),
                angle: if case % 3 == 0 { 0.0 } else { r(&mut rng, -1.5, 1.5) },
                half_x: 0.22645,
                half_y: 0.22645,
            };
            let (cx, cy) = (r(&mut rng, -2.5, 2.6), r(&mut rng, -2.0, 1.9));
            let (w, h) = (r(&mut rng, 0.6, 1.6), r(&mut rng, 0.6, 1.6));
            let region =
                Rect { x_min: cx - w / 2.0, x_max: cx + w / 2.0, y_min: cy - h / 2.0, y_max: cy + h / 2.0 };
            if region.contains(fp.centre) {
                continue;
            }
            let exact = least_mu_length(&floor, &ROOM, &fp, &region);
            let grid = dijkstra(&floor, &ROOM, &fp, &region, 0.02, 5);
            // The grid's excess over the continuous minimum: its directions (relative), and the
            // start and end joined to it through one node (up to half a cell each, absolute).
            let slack = 0.012 * grid + 0.5 * 0.02 * floor.mu_range().1;
            let gap = (grid - exact) / grid;
            if grid > 0.1 {
                worst = worst.max(gap);
            }
            assert!(
                exact <= grid * (1.0 + 1e-6),
                "case {case}: {exact} above the grid's {grid}: {floor:?} {fp:?} {region:?}"
            );
            assert!(
                grid - exact < slack,
                "case {case}: {exact} is {gap:.4} below the grid's {grid}: {floor:?} {fp:?} {region:?}"
            );
        }
        eprintln!("closed form at most {:.2}% below the grid path (paths above 0.1 m)", 100.0 * worst);
    }

    #[test]
    fn no_drawn_scene_has_a_straight_push_cheaper_than_its_least_energy() {
        // The straight push to the region is one of the paths the least energy ranges over.
        let (task, d) = (TaskConfig::friction(), crate::task::config::SceneDistribution::friction());
        for seed in 0..300 {
            let s = d.draw_seeded(&task, 10_000 + seed).unwrap();
            let fp = s.boxes[0].footprint();
            let (least, straight) = (energy_to_go(&s, &[fp]), straight_energy(&s, &fp));
            assert!(least <= straight * (1.0 + 1e-9), "seed {seed}: least {least} J, straight {straight} J");
            assert!(least > 0.0 && least.is_finite());
        }
    }

    #[test]
    fn on_one_mu_the_least_energy_is_the_straight_line() {
        let floor = Floor::uniform(0.5);
        let fp = square(-1.0, -1.0);
        let region = Rect { x_min: 1.0, x_max: 2.0, y_min: 1.0, y_max: 2.0 };
        let e = least_mu_length(&floor, &ROOM, &fp, &region);
        assert!((e - 0.5 * 8f64.sqrt()).abs() < 1e-9, "{e}");
        // A region the box cannot enter (a strip along a wall thinner than the box).
        let thin = Rect { x_min: 3.5, x_max: 3.533, y_min: -1.0, y_max: 1.0 };
        assert_eq!(least_mu_length(&floor, &ROOM, &fp, &thin), f64::INFINITY);
    }

    #[test]
    fn the_descent_is_minus_the_gradient_of_the_least_cost() {
        // On drawn floors and starts, the plan's forward differences (one path each) agree with
        // central differences of the whole search, wherever the least cost is smooth there (its
        // two one-sided slopes agree: not on a tie between two plans).
        let mut rng = crate::math::SeededRng::seed_from_u64(23);
        let r =
            |rng: &mut crate::math::SeededRng, lo: f64, hi: f64| lo + (hi - lo) * crate::math::uniform(rng);
        let (mut checked, mut detours) = (0, 0);
        for case in 0..200 {
            let split = r(&mut rng, -1.5, 1.5);
            let floor = Floor {
                mu_below: r(&mut rng, 0.05, 1.0),
                mu_above: r(&mut rng, 0.05, 1.0),
                split_y: split,
                split_x: if case % 2 == 0 { Some(split) } else { None },
            };
            let fp = Footprint {
                centre: DVec2::new(r(&mut rng, -2.8, 2.8), r(&mut rng, -2.2, 2.1)),
                angle: r(&mut rng, -1.5, 1.5),
                half_x: 0.22645,
                half_y: 0.22645,
            };
            let (cx, cy) = (r(&mut rng, -2.5, 2.6), r(&mut rng, -2.0, 1.9));
            let region = Rect { x_min: cx - 0.5, x_max: cx + 0.5, y_min: cy - 0.4, y_max: cy + 0.4 };
            let f = |d: DVec2| {
                least_mu_length(&floor, &ROOM, &Footprint { centre: fp.centre + d, ..fp }, &region)
            };
            let descent = least_mu_descent(&floor, &ROOM, &fp, &region, 1e-3);
            if region.contains(fp.centre) {
                assert_eq!(descent, DVec2::ZERO);
                continue;
            }
            let h = 1e-5;
            let one_sided = |e: DVec2| ((f(e * h) - f(DVec2::ZERO)) / h, (f(DVec2::ZERO) - f(-e * h)) / h);
            let (xs, ys) = (one_sided(DVec2::X), one_sided(DVec2::Y));
            let smooth = |(a, b): (f64, f64)| (a - b).abs() < 1e-3 * (a.abs() + b.abs() + 1e-3);
            if !(smooth(xs) && smooth(ys)) {
                continue;
            }
            let g = DVec2::new(0.5 * (xs.0 + xs.1), 0.5 * (ys.0 + ys.1));
            let want = -g / g.length();
            assert!((descent.length() - 1.0).abs() < 1e-9, "case {case}: {descent:?}");
            assert!(
                descent.dot(want) > 0.9999,
                "case {case}: {descent:?} against {want:?}: {floor:?} {fp:?} {region:?}"
            );
            checked += 1;
            // A detour: the way that costs least is more than 10 degrees off the way to the region.
            let near = DVec2::new(
                fp.centre.x.clamp(region.x_min, region.x_max),
                fp.centre.y.clamp(region.y_min, region.y_max),
            );
            if descent.dot((near - fp.centre).normalize()) < 0.985 {
                detours += 1;
            }
        }
        eprintln!("{checked} starts checked, {detours} of them detours");
        assert!(checked >= 150 && detours >= 10, "{checked} checked, {detours} detours");
    }

    /// The bisection as it was written before [`Along`] and the shortcut at d = 0: every piece's
    /// distance from its own fields at every step.
    fn reference_cost(legs: &Legs, d: f64) -> f64 {
        fn along(p: &Piece, c: f64) -> f64 {
            if p.len == 0.0 {
                return 0.0;
            }
            if p.is_flat() {
                let s = libm::sqrt((p.mu0 * p.mu0 - c * c).max(0.0));
                if s == 0.0 {
                    return if c == 0.0 { 0.0 } else { f64::INFINITY };
                }
                return p.len * c / s;
            }
            let (ml, mh, slope) = p.sloped();
            let lr = |m: f64| libm::log(m + libm::sqrt((m * m - c * c).max(0.0)));
            if c > 0.0 {
                c / slope * (lr(mh) - lr(ml))
            } else {
                0.0
            }
        }
        let pieces = &legs.pieces[..legs.n];
        let m = pieces.iter().map(|p| p.mu0.min(p.mu1)).fold(f64::INFINITY, f64::min);
        if !m.is_finite() {
            return 0.0;
        }
        let lane: f64 = pieces.iter().filter(|p| p.is_flat() && p.mu0 <= m).map(|p| p.len).sum();
        if lane == 0.0 {
            let (par, cost) = legs.crossing(m, Some(m));
            if d >= par {
                return m * (d - par) + cost;
            }
        }
        let (mut lo, mut hi) = (0.0, m);
        for _ in 0..48 {
            let mid = 0.5 * (lo + hi);
            let at = pieces.iter().fold(0.0, |sum, p| sum + along(p, mid));
            if at < d {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        legs.crossing(0.5 * (lo + hi), None).1
    }

    #[test]
    fn the_bisection_gives_the_bits_of_its_plain_form() {
        // Paths across floors of every kind (one mu, either band rough, thin and wide straddles),
        // from anywhere to anywhere across the bands, at distances along the line of 0 (a sixth of
        // the paths in training) to far beyond the lane's: the same bits as the plain bisection.
        let mut rng = crate::math::SeededRng::seed_from_u64(23);
        let r =
            |rng: &mut crate::math::SeededRng, lo: f64, hi: f64| lo + (hi - lo) * crate::math::uniform(rng);
        let (mut bisected, mut at_zero) = (0, 0);
        for case in 0..4000 {
            let uniform = case % 10 == 0;
            let below = r(&mut rng, 0.05, 1.0);
            let above = if uniform { below } else { r(&mut rng, 0.05, 1.0) };
            let e = if case % 7 == 0 { 1e-9 } else { r(&mut rng, 0.05, 0.7) };
            let medium = Medium { below, above, e, off: 0.0, n: DVec2::Y, lo: -2.5, hi: 2.5 };
            let (a, b) = (r(&mut rng, -2.5, 2.5), r(&mut rng, -2.5, 2.5));
            let mut legs = Legs::default();
            if case % 5 == 0 {
                let lane = r(&mut rng, -2.5, 2.5);
                medium.push_path(&mut legs, a, lane);
                medium.push_path(&mut legs, lane, b);
            } else {
                medium.push_path(&mut legs, a, b);
            }
            let d = match case % 6 {
                0 => 0.0,
                1 => r(&mut rng, 0.0, 1e-6),
                _ => r(&mut rng, 0.0, 6.0),
            };
            let (got, want) = (legs.cost(d), reference_cost(&legs, d));
            assert_eq!(got.to_bits(), want.to_bits(), "case {case}: {got} against {want} at d = {d}");
            for p in &legs.pieces[..legs.n] {
                let c = r(&mut rng, 0.0, p.mu0.min(p.mu1));
                assert_eq!(p.along(c).to_bits(), {
                    let mut one = Legs::default();
                    one.push(*p);
                    one.crossing(c, None).0.to_bits()
                });
            }
            let m = legs.pieces[..legs.n].iter().map(|p| p.mu0.min(p.mu1)).fold(f64::INFINITY, f64::min);
            let lane: f64 =
                legs.pieces[..legs.n].iter().filter(|p| p.is_flat() && p.mu0 <= m).map(|p| p.len).sum();
            if lane > 0.0 || d < legs.crossing(m, Some(m)).0 {
                bisected += 1;
                at_zero += (d == 0.0) as u32;
            }
        }
        assert!(bisected > 2000 && at_zero > 300, "{bisected} bisected, {at_zero} of them at d = 0");
    }
}
