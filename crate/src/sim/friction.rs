//! The floor: a friction field mu(x, y) and the exact Coulomb friction of a box on it.
//!
//! A top-down world has no normal force, so the box-floor friction is modelled here, not in
//! rapier. A box of mass m and footprint X x Y presses on the floor with the uniform pressure
//! p = m g / (X Y). A point r of the footprint moves with v(r) = v + w x r and feels the force
//! density -mu(r) p v(r)/|v(r)|. This module integrates that density over the footprint in closed
//! form, for any combined translation and rotation and for a footprint that straddles the band
//! boundary:
//!
//! * the footprint is clipped by the boundary line into (at most two) convex polygons, each with
//!   one mu;
//! * for rotating motion every point turns about the instantaneous centre of rotation c, so the
//!   force needs only `G(c) = integral (r - c)/|r - c| dA` and the torque and dissipation only
//!   `Phi(c) = integral |r - c| dA`; both have closed forms per polygon edge (polar integration
//!   over the triangle the edge spans with c);
//! * for pure translation the force is -mu p A v/|v| per piece, and the torque comes from the
//!   piece's first moment.
//!
//! No quadrature is involved: the result is exact to floating point (tests compare it with brute
//! force quadrature). All maths here is f64, its transcendental functions from `libm` and its
//! square roots `f64::sqrt` (correctly rounded by IEEE 754), so that results are bit-identical on
//! every platform.

use serde::{Deserialize, Serialize};

use crate::math::DVec2;
use crate::sim::geometry::{lever_integral, norm, Footprint, Polygon};

/// The friction field: two bands meeting at a straight line, horizontal (y = `split_y`, the
/// paper's) or vertical (x = `split_x`); a uniform floor has the same mu on both sides.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Floor {
    /// Friction coefficient on the low side of the line: y < split_y, or x < split_x for a
    /// vertical line (default: 0.2, the slippery band).
    pub mu_below: f64,
    /// Friction coefficient on the other side: y >= split_y, or x >= split_x (default: 0.8, the
    /// rough band).
    pub mu_above: f64,
    /// The y of a horizontal boundary between the bands, in metres (default: 0.0; unused when
    /// `split_x` is set).
    #[serde(default)]
    pub split_y: f64,
    /// The x of a vertical boundary in place of the horizontal one (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub split_x: Option<f64>,
}

impl Floor {
    /// A floor with one mu everywhere.
    pub const fn uniform(mu: f64) -> Self {
        Self { mu_below: mu, mu_above: mu, split_y: 0.0, split_x: None }
    }

    /// The paper's two-band floor: mu 0.2 for y < 0 and 0.8 for y > 0.
    pub const fn two_band() -> Self {
        Self { mu_below: 0.2, mu_above: 0.8, split_y: 0.0, split_x: None }
    }

    /// The boundary line as `(n, offset)`: its unit normal, pointing from the `mu_below` side to
    /// the `mu_above` side ((0, 1) or (1, 0)), and `n . p` on the line.
    pub fn line(&self) -> (DVec2, f64) {
        match self.split_x {
            Some(x) => (DVec2::new(1.0, 0.0), x),
            None => (DVec2::new(0.0, 1.0), self.split_y),
        }
    }

    /// The signed distance of a point from the boundary, negative on the `mu_below` side.
    pub fn side(&self, p: DVec2) -> f64 {
        match self.split_x {
            Some(x) => p.x - x,
            None => p.y - self.split_y,
        }
    }

    /// Whether the two bands differ.
    pub fn is_banded(&self) -> bool {
        self.mu_below != self.mu_above
    }

    /// The lower and the higher mu.
    pub fn mu_range(&self) -> (f64, f64) {
        (self.mu_below.min(self.mu_above), self.mu_below.max(self.mu_above))
    }

    /// mu at a point.
    pub fn mu_at(&self, p: DVec2) -> f64 {
        if self.side(p) < 0.0 {
            self.mu_below
        } else {
            self.mu_above
        }
    }

    /// The pieces of a footprint, one per band it touches, with their mu. The polygons are
    /// given relative to the footprint's centre (world orientation).
    pub fn pieces(&self, fp: &Footprint) -> Pieces {
        self.pieces_of(fp, fp.corners_rel())
    }

    /// [`Floor::pieces`] of a footprint whose corners (relative to its centre) are known.
    fn pieces_of(&self, fp: &Footprint, corners: [DVec2; 4]) -> Pieces {
        let mut out = Pieces::default();
        if self.mu_below == self.mu_above {
            out.push(Polygon::from_slice(&corners), self.mu_below);
            return out;
        }
        // The boundary in coordinates relative to the centre.
        let whole = Polygon::from_slice(&corners);
        let (below, above) = match self.split_x {
            Some(x) => (whole.clip_x(x - fp.centre.x, true), whole.clip_x(x - fp.centre.x, false)),
            None => {
                let line = self.split_y - fp.centre.y;
                (whole.clip_y(line, true), whole.clip_y(line, false))
            }
        };
        if below.vertices().len() >= 3 {
            out.push(below, self.mu_below);
        }
        if above.vertices().len() >= 3 {
            out.push(above, self.mu_above);
        }
        out
    }

    /// The share of a footprint's area on the lower-mu band (NaN on a floor of one mu).
    pub fn slippery_share(&self, fp: &Footprint) -> f64 {
        if !self.is_banded() {
            return f64::NAN;
        }
        let low = self.mu_range().0;
        let (mut on_low, mut area) = (0.0, 0.0);
        for (poly, mu) in self.pieces(fp).iter() {
            let a = poly.area();
            if mu == low {
                on_low += a;
            }
            area += a;
        }
        if area > 0.0 {
            on_low / area
        } else {
            (self.mu_at(fp.centre) == low) as u8 as f64
        }
    }

    /// The area-weighted mean mu under a footprint.
    pub fn mean_mu(&self, fp: &Footprint) -> f64 {
        let pieces = self.pieces(fp);
        let (mut sum, mut area) = (0.0, 0.0);
        for (poly, mu) in pieces.iter() {
            let a = poly.area();
            sum += mu * a;
            area += a;
        }
        if area > 0.0 {
            sum / area
        } else {
            self.mu_at(fp.centre)
        }
    }
}

/// Up to two polygons with their mu (a footprint on one band, or split across the boundary).
#[derive(Clone, Copy, Debug, Default)]
pub struct Pieces {
    polys: [Polygon; 2],
    mus: [f64; 2],
    n: usize,
}

impl Pieces {
    fn push(&mut self, p: Polygon, mu: f64) {
        if self.n < 2 {
            self.polys[self.n] = p;
            self.mus[self.n] = mu;
            self.n += 1;
        }
    }
    /// The pieces with their mu.
    pub fn iter(&self) -> impl Iterator<Item = (&Polygon, f64)> {
        self.polys[..self.n].iter().zip(self.mus[..self.n].iter().copied())
    }
}

/// The friction wrench on a box and the power it dissipates, for one velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Friction force (N), world frame.
    pub force: DVec2,
    /// Friction torque about the box centre (N m).
    pub torque: f64,
    /// Dissipated power: integral of mu p |v(r)| dA (W); equals -(force.v + torque w).
    pub power: f64,
}

/// The Coulomb friction of a footprint pressing with `pressure` (Pa) on `floor`, for the centre
/// velocity `v` (m/s) and angular velocity `w` (rad/s).
///
/// A velocity of zero gives a zero wrench (the static case is the job of [`project_velocity`]).
pub fn friction_wrench(floor: &Floor, fp: &Footprint, pressure: f64, v: DVec2, w: f64) -> Wrench {
    let pieces = floor.pieces(fp);
    wrench_of_pieces(&pieces, fp, pressure, v, w)
}

fn wrench_of_pieces(pieces: &Pieces, fp: &Footprint, pressure: f64, v: DVec2, w: f64) -> Wrench {
    let speed = norm(v);
    let reach = (fp.half_x * fp.half_x + fp.half_y * fp.half_y).sqrt();
    if speed == 0.0 && w == 0.0 {
        return Wrench::default();
    }
    // The instantaneous centre of rotation c = perp(v)/w lies |c| = speed/|w| from the centre.
    // Near the footprint the closed forms of Phi and G are exact; far from it the torque
    // Phi + c.G cancels catastrophically (error about eps (|c|/R)^3), so beyond FAR_CENTRE
    // half-diagonals the wrench comes from its series in eps = R/|c|, three terms deep
    // (truncation error about (R/|c|)^3 of mu m g R: below 1e-6 there).
    if speed >= FAR_CENTRE * reach * w.abs() {
        return far_wrench(pieces, pressure, v, w, speed);
    }
    let c = v.perp() * (1.0 / w);
    let s = if w > 0.0 { 1.0 } else { -1.0 };
    let mut out = Wrench::default();
    for (poly, mu) in pieces.iter() {
        let k = mu * pressure;
        let (phi, g) = poly.phi_and_grad(c);
        out.force -= g.perp() * (s * k);
        out.torque -= s * k * (phi + c.dot(g));
        out.power += w.abs() * k * phi;
    }
    out
}

/// The wrench for a far centre of rotation (pure translation when `w` is 0), by the series of
/// the integrands in eps = |w|/speed = 1/|c|. With e the unit vector from the centre of rotation to
/// the box centre and u = e.r, n = perp(e).r over the footprint:
/// `|r - c| = |c| (1 + u eps + n^2 eps^2/2 - u n^2 eps^3/2 + ...)`,
/// `r.(r - c)/|r - c| = u + n^2 eps - 3/2 u n^2 eps^2 + ...` and
/// `(r - c)/|r - c| = e (1 - n^2 eps^2/2) + perp(e) (n eps - u n eps^2) + ...`.
fn far_wrench(pieces: &Pieces, pressure: f64, v: DVec2, w: f64, speed: f64) -> Wrench {
    let s = if w < 0.0 { -1.0 } else { 1.0 };
    let dir = v * (1.0 / speed);
    // c = perp(v)/w, so e = -c/|c| = -s perp(dir), and perp(e) = s dir.
    let e = -dir.perp() * s;
    let eps = w.abs() / speed;
    let mut out = Wrench::default();
    for (poly, mu) in pieces.iter() {
        let k = mu * pressure;
        let m = poly.frame_moments(e);
        let g_e = m.area - 0.5 * eps * eps * m.nn;
        let g_n = eps * m.n - eps * eps * m.un;
        // F = -s k perp(G), with G = g_e e + g_n perp(e) and perp(perp(e)) = -e.
        out.force -= (e.perp() * g_e - e * g_n) * (s * k);
        out.torque -= s * k * (m.u + eps * m.nn - 1.5 * eps * eps * m.unn);
        out.power +=
            k * speed * (m.area + eps * m.u + 0.5 * eps * eps * m.nn - 0.5 * eps * eps * eps * m.unn);
    }
    out
}

/// A box's constants in the implicit friction step, computed once per box: its mass and moment
/// of inertia, their square roots (the scales of the mass-scaled coordinates) and the lever
/// integral of its footprint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxInertia {
    /// Mass (kg).
    pub mass: f64,
    /// Moment of inertia about the centre (kg m^2).
    pub inertia: f64,
    /// sqrt(mass).
    pub sqrt_mass: f64,
    /// sqrt(inertia).
    pub sqrt_inertia: f64,
    /// `I(X, Y)` of the footprint ([`lever_integral`]).
    lever: f64,
}

impl BoxInertia {
    /// The constants of a box of `mass` and `inertia` with half-extents `half_x` x `half_y`.
    pub fn new(mass: f64, inertia: f64, half_x: f64, half_y: f64) -> Self {
        Self {
            mass,
            inertia,
            sqrt_mass: mass.sqrt(),
            sqrt_inertia: inertia.sqrt(),
            lever: lever_integral(2.0 * half_x, 2.0 * half_y),
        }
    }
}

/// The outcome of one implicit friction step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Projected {
    /// Centre velocity after friction (m/s).
    pub v: DVec2,
    /// Angular velocity after friction (rad/s).
    pub w: f64,
    /// Support evaluations the solver used (a measure of its effort).
    pub iterations: u32,
}

/// Applies box-floor friction for one substep of length `dt`, implicitly (backward Euler):
/// the new velocity u minimises `1/2 |u - u0|_M^2 + dt D(u)`, with D the dissipated power and
/// M = diag(m, m, j). Friction therefore never reverses a velocity within a step, and a body whose
/// velocity change `u0` is within the friction limit (static friction) stops exactly.
///
/// In the mass-scaled coordinates z = M^(1/2) u the solution is `z0 - proj_K(z0)`, with K the
/// set of friction impulses; K is known through its support points (the wrench for a given
/// direction), and the projection is found by Frank-Wolfe iterations with exact line search.
#[allow(clippy::too_many_arguments)]
pub fn project_velocity(
    floor: &Floor,
    fp: &Footprint,
    mass: f64,
    inertia: f64,
    v0: DVec2,
    w0: f64,
    dt: f64,
) -> Projected {
    project_box_velocity(floor, fp, &BoxInertia::new(mass, inertia, fp.half_x, fp.half_y), v0, w0, dt)
}

/// [`project_velocity`] for a box whose constants are computed already (the world's boxes).
pub fn project_box_velocity(
    floor: &Floor,
    fp: &Footprint,
    body: &BoxInertia,
    v0: DVec2,
    w0: f64,
    dt: f64,
) -> Projected {
    if v0 == DVec2::ZERO && w0 == 0.0 {
        return Projected::default();
    }
    let mass = body.mass;
    let pressure = mass * GRAVITY / fp.area();
    let (bs, bc) = (libm::sin(fp.angle), libm::cos(fp.angle));
    let pieces = floor.pieces_of(fp, fp.corners_rel_with(bs, bc));
    let (sm, sj) = (body.sqrt_mass, body.sqrt_inertia);
    let z0 = [v0.x * sm, v0.y * sm, w0 * sj];
    let mut iterations = 0u32;
    // Support point of K in the direction z (an impulse, in scaled coordinates).
    let mut support = |z: [f64; 3]| {
        iterations += 1;
        let wr = wrench_of_pieces(&pieces, fp, pressure, DVec2::new(z[0] / sm, z[1] / sm), z[2] / sj);
        [-wr.force.x * dt / sm, -wr.force.y * dt / sm, -wr.torque * dt / sj]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    // K is symmetric and convex, so it holds the octahedron spanned by the support points of the
    // three pure motions (slide along the box's x and y axes, spin). Inside it: certainly static.
    let pure = [[bc * sm, bs * sm, 0.0], [-bs * sm, bc * sm, 0.0], [0.0, 0.0, sj]];
    let hull: [[f64; 3]; 3] = match pieces.iter().next() {
        // On one band the support points are closed forms: mu m g along the slide, mu p I spin.
        Some((_, mu)) if pieces.n == 1 => {
            let a = mu * GRAVITY * dt * sm;
            let b = mu * pressure * body.lever * dt / sj;
            [[bc * a, bs * a, 0.0], [-bs * a, bc * a, 0.0], [0.0, 0.0, b]]
        }
        _ => [support(pure[0]), support(pure[1]), support(pure[2])],
    };
    if in_octahedron(hull, z0) {
        return Projected { iterations, ..Projected::default() };
    }
    // Tolerances relative to the larger of the incoming velocity and the size of K.
    let mut k = support(z0);
    let scale = dot(z0, z0).max(dot(k, k));
    let mut converged = false;
    for _ in 0..FW_ITERATIONS {
        let r = sub(z0, k);
        if dot(r, r) <= STOP_TOLERANCE * scale {
            converged = true;
            break;
        }
        let a = support(r);
        let d = sub(a, k);
        let gap = dot(r, d);
        if gap <= GAP_TOLERANCE * scale {
            converged = true;
            break;
        }
        let gamma = (gap / dot(d, d)).clamp(0.0, 1.0);
        k = [k[0] + gamma * d[0], k[1] + gamma * d[1], k[2] + gamma * d[2]];
    }
    let r = sub(z0, k);
    if !converged && dot(r, r) > 0.0 {
        // Frank-Wolfe crawls where K's boundary is flat; finish with Newton's method on the
        // direction n of the residual: at the solution the tangential part of z0 - s(n) vanishes.
        if let Some(kn) = newton_projection(&mut support, z0, r, scale) {
            k = kn;
        }
    }
    let r = sub(z0, k);
    if dot(r, r) <= STOP_TOLERANCE * scale {
        return Projected { iterations, ..Projected::default() };
    }
    Projected { v: DVec2::new(r[0] / sm, r[1] / sm), w: r[2] / sj, iterations }
}

/// Newton's method for the projection of `z0` on K, from the residual direction `start`: finds
/// the unit n whose support point s(n) leaves `z0 - s(n)` parallel to n, with the tangential
/// Hessian of the support function by finite differences. Returns the projection, or None if it
/// did not converge (the caller keeps its Frank-Wolfe estimate). A z0 inside K returns z0.
fn newton_projection(
    support: &mut impl FnMut([f64; 3]) -> [f64; 3],
    z0: [f64; 3],
    start: [f64; 3],
    scale: f64,
) -> Option<[f64; 3]> {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let norm = |a: [f64; 3]| {
        let l = dot(a, a).sqrt();
        [a[0] / l, a[1] / l, a[2] / l]
    };
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    };
    let mut n = norm(start);
    for _ in 0..NEWTON_ITERATIONS {
        let s0 = support(n);
        let g = [z0[0] - s0[0], z0[1] - s0[1], z0[2] - s0[2]];
        let t = dot(g, n);
        // A tangent basis of the sphere at n.
        let seed = if n[0].abs() < 0.6 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
        let t1 = norm(cross(n, seed));
        let t2 = cross(n, t1);
        let gt = [dot(g, t1), dot(g, t2)];
        if gt[0] * gt[0] + gt[1] * gt[1] <= NEWTON_TOLERANCE * scale {
            return Some(if t <= 0.0 { z0 } else { s0 });
        }
        let h = 1e-6;
        let step = |d: [f64; 3]| [n[0] + h * d[0], n[1] + h * d[1], n[2] + h * d[2]];
        let (s1, s2) = (support(step(t1)), support(step(t2)));
        let d1 = [(s1[0] - s0[0]) / h, (s1[1] - s0[1]) / h, (s1[2] - s0[2]) / h];
        let d2 = [(s2[0] - s0[0]) / h, (s2[1] - s0[1]) / h, (s2[2] - s0[2]) / h];
        let off = 0.5 * (dot(t1, d2) + dot(t2, d1));
        let (a, b, c) = (dot(t1, d1) + t, off, dot(t2, d2) + t);
        let det = a * c - b * b;
        if det <= 0.0 || a <= 0.0 || !det.is_finite() {
            return None;
        }
        let mut delta = [(c * gt[0] - b * gt[1]) / det, (a * gt[1] - b * gt[0]) / det];
        let len = (delta[0] * delta[0] + delta[1] * delta[1]).sqrt();
        if len > 0.5 {
            delta = [delta[0] * 0.5 / len, delta[1] * 0.5 / len];
        }
        n = norm([
            n[0] + delta[0] * t1[0] + delta[1] * t2[0],
            n[1] + delta[0] * t1[1] + delta[1] * t2[1],
            n[2] + delta[0] * t1[2] + delta[1] * t2[2],
        ]);
    }
    None
}

/// Is `z` inside the convex hull of `+-p` for the three columns p of `hull` (solves z = A lambda by
/// Cramer's rule and checks |lambda|_1 <= 1)?
fn in_octahedron(hull: [[f64; 3]; 3], z: [f64; 3]) -> bool {
    let [a, b, c] = hull;
    let det3 = |x: [f64; 3], y: [f64; 3], w: [f64; 3]| {
        x[0] * (y[1] * w[2] - y[2] * w[1]) - y[0] * (x[1] * w[2] - x[2] * w[1])
            + w[0] * (x[1] * y[2] - x[2] * y[1])
    };
    let d = det3(a, b, c);
    if d == 0.0 || !d.is_finite() {
        return false;
    }
    let l = [det3(z, b, c) / d, det3(a, z, c) / d, det3(a, b, z) / d];
    l[0].abs() + l[1].abs() + l[2].abs() <= 1.0
}

/// Beyond this many half-diagonals a centre of rotation is far: the wrench comes from its series
/// ([`far_wrench`]) rather than the closed forms.
const FAR_CENTRE: f64 = 100.0;
/// Gravity (m/s^2), openvrooms' value.
pub const GRAVITY: f64 = 9.8;
/// Frank-Wolfe iterations of [`project_velocity`] before it switches to Newton's method.
const FW_ITERATIONS: usize = 2;
/// Newton iteration cap.
const NEWTON_ITERATIONS: usize = 12;
/// Newton stops when the tangential residual (squared) is below this, relative to the scale.
const NEWTON_TOLERANCE: f64 = 1e-18;
/// A remaining velocity below 1e-6 of the incoming one or of K's size (in kinetic-energy norm) is
/// rest.
const STOP_TOLERANCE: f64 = 1e-12;
/// Frank-Wolfe duality gap, relative to the same scale, at which to stop.
const GAP_TOLERANCE: f64 = 1e-13;

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force midpoint quadrature of the friction wrench over the footprint.
    fn quadrature(floor: &Floor, fp: &Footprint, p: f64, v: DVec2, w: f64, n: usize) -> Wrench {
        let (s, c) = (libm::sin(fp.angle), libm::cos(fp.angle));
        let (hx, hy) = (2.0 * fp.half_x / n as f64, 2.0 * fp.half_y / n as f64);
        let da = hx * hy;
        let mut out = Wrench::default();
        for i in 0..n {
            for j in 0..n {
                let local =
                    DVec2::new(-fp.half_x + (i as f64 + 0.5) * hx, -fp.half_y + (j as f64 + 0.5) * hy);
                let r = local.rotate(DVec2::new(c, s));
                let vr = v + r.perp() * w;
                let sp = vr.length();
                if sp == 0.0 {
                    continue;
                }
                let mu = floor.mu_at(fp.centre + r);
                let f = vr * (-mu * p * da / sp);
                out.force += f;
                out.torque += r.perp_dot(f);
                out.power += mu * p * da * sp;
            }
        }
        out
    }

    /// Gauss-Legendre nodes and weights on [-1, 1], 8 points.
    const GL8: [(f64, f64); 8] = [
        (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
        (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
        (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
        (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
        (0.183_434_642_495_649_8, 0.362_683_783_378_362),
        (0.525_532_409_916_329, 0.313_706_645_877_887_3),
        (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
        (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    ];

    /// Composite Gauss-Legendre nodes over [a, b], the sub-intervals graded geometrically towards
    /// the ends in `towards` (where the integrand is singular), uniform otherwise.
    fn nodes(a: f64, b: f64, towards: &[f64]) -> Vec<(f64, f64)> {
        let mut cuts = vec![a, b];
        for k in 1..16 {
            cuts.push(a + (b - a) * k as f64 / 16.0);
        }
        for &t in towards {
            if (t - a).abs() < 1e-12 * (b - a).abs().max(1.0)
                || (t - b).abs() < 1e-12 * (b - a).abs().max(1.0)
            {
                let (from, sign) = if (t - a).abs() < (t - b).abs() { (a, 1.0) } else { (b, -1.0) };
                let mut len = (b - a).abs() / 16.0;
                for _ in 0..20 {
                    len *= 0.3;
                    cuts.push(from + sign * len);
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let mut out = vec![];
        for w in cuts.windows(2) {
            let (lo, hi) = (w[0], w[1]);
            for (x, wt) in GL8 {
                out.push((0.5 * (lo + hi) + 0.5 * (hi - lo) * x, 0.5 * (hi - lo) * wt));
            }
        }
        out
    }

    /// An independent quadrature of the friction wrench: in world axes (the band boundary is a
    /// line y = split), the footprint cut into horizontal pieces at its corners, at the band line
    /// and at the centre of rotation, each integrated by composite Gauss-Legendre in y and, along
    /// each line, in x (cut again at the centre of rotation), graded towards that centre.
    fn precise_quadrature(floor: &Floor, fp: &Footprint, p: f64, v: DVec2, w: f64) -> Wrench {
        let corners = fp.corners_rel();
        let c = if w != 0.0 { Some(v.perp() * (1.0 / w)) } else { None };
        let (ylo, yhi) =
            corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| (a.min(q.y), b.max(q.y)));
        let mut ybreaks: Vec<f64> = corners.iter().map(|q| q.y).collect();
        ybreaks.push(floor.split_y - fp.centre.y);
        if let Some(c) = c {
            ybreaks.push(c.y);
        }
        ybreaks.retain(|y| *y >= ylo && *y <= yhi);
        ybreaks.sort_by(f64::total_cmp);
        ybreaks.dedup();
        let cy: Vec<f64> = c.iter().map(|c| c.y).collect();
        let mut out = Wrench::default();
        for seg in ybreaks.windows(2) {
            for (y, wy) in nodes(seg[0], seg[1], &cy) {
                // The footprint's chord at height y.
                let (mut xl, mut xr) = (f64::INFINITY, f64::NEG_INFINITY);
                for i in 0..4 {
                    let (a, b) = (corners[i], corners[(i + 1) % 4]);
                    if (a.y - y) * (b.y - y) <= 0.0 && a.y != b.y {
                        let x = a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x);
                        xl = xl.min(x);
                        xr = xr.max(x);
                    }
                }
                if xl >= xr {
                    continue;
                }
                let mu = floor.mu_at(DVec2::new(0.0, fp.centre.y + y));
                let mut xb = vec![xl, xr];
                let mut cx = vec![];
                if let Some(c) = c {
                    if c.x > xl && c.x < xr {
                        xb.push(c.x);
                    }
                    cx.push(c.x);
                }
                xb.sort_by(f64::total_cmp);
                for xs in xb.windows(2) {
                    for (x, wx) in nodes(xs[0], xs[1], &cx) {
                        let r = DVec2::new(x, y);
                        let vr = v + r.perp() * w;
                        let sp = vr.length();
                        if sp == 0.0 {
                            continue;
                        }
                        let da = wx * wy;
                        let f = vr * (-mu * p * da / sp);
                        out.force += f;
                        out.torque += r.perp_dot(f);
                        out.power += mu * p * da * sp;
                    }
                }
            }
        }
        out
    }

    #[test]
    fn wrench_is_accurate_for_every_distance_of_the_centre_of_rotation() {
        // Centres of rotation from 1e-2 to 1e8 half-diagonals, in several directions, for a box on
        // one band and one straddling the boundary: force within 1e-4 of mu m g, torque within
        // 1e-4 of mu m g R, power within 1e-4 of mu m g |v| (relative to the quadrature's scale).
        let floor = Floor::two_band();
        let boxes = [
            Footprint { centre: DVec2::new(0.3, -0.9), angle: 0.37, half_x: 0.2265, half_y: 0.4835 },
            Footprint { centre: DVec2::new(-0.2, 0.07), angle: -0.6, half_x: 0.2265, half_y: 0.2265 },
        ];
        let mut worst = (0.0f64, 0.0f64, 0.0f64);
        for fp in boxes {
            let mass = 10.0;
            let p = mass * GRAVITY / fp.area();
            let reach = (fp.half_x * fp.half_x + fp.half_y * fp.half_y).sqrt();
            for rho in
                [1e-2, 0.1, 0.5, 0.9, 1.3, 3.0, 20.0, 99.0, 101.0, 300.0, 1e3, 1e4, 1e5, 3e5, 1e6, 1e7, 1e8]
            {
                for (k, angle) in [0.3f64, 1.9, 4.0].into_iter().enumerate() {
                    let w = if k == 1 { -1.7 } else { 0.8 };
                    // c = perp(v)/w at distance rho R in direction `angle`: v = -w perp(c).
                    let c = DVec2::new(angle.cos(), angle.sin()) * (rho * reach);
                    let v = -c.perp() * w;
                    let exact = friction_wrench(&floor, &fp, p, v, w);
                    let quad = precise_quadrature(&floor, &fp, p, v, w);
                    let scale = 0.8 * mass * GRAVITY;
                    let ef = (exact.force - quad.force).length() / scale;
                    let et = (exact.torque - quad.torque).abs() / (scale * reach);
                    let speed = v.length() + w.abs() * reach;
                    let ep = (exact.power - quad.power).abs() / (scale * speed);
                    worst = (worst.0.max(ef), worst.1.max(et), worst.2.max(ep));
                    assert!(
                        ef < 1e-4 && et < 1e-4 && ep < 1e-4,
                        "rho {rho}, direction {angle}: force {ef:e}, torque {et:e}, power {ep:e}\n{exact:?}\n{quad:?}"
                    );
                }
            }
        }
        eprintln!("worst relative errors: force {:e}, torque {:e}, power {:e}", worst.0, worst.1, worst.2);
    }

    #[test]
    fn a_vertical_boundary_is_the_horizontal_one_turned() {
        // The world turned by -90 degrees, (x, y) -> (y, -x), takes the line x = a, mu1 on its left
        // and mu2 on its right, to the line y = -a with mu1 above and mu2 below: the wrench must turn
        // with it (force turned, torque and power unchanged), and agree with brute force.
        let (a, mu1, mu2) = (0.13, 0.3, 0.9);
        let vertical = Floor { mu_below: mu1, mu_above: mu2, split_y: 0.0, split_x: Some(a) };
        let horizontal = Floor { mu_below: mu2, mu_above: mu1, split_y: -a, split_x: None };
        let turn = |p: DVec2| DVec2::new(p.y, -p.x);
        for (cx, cy, angle) in [(0.05, 0.4, 0.3), (0.2, -1.0, -0.9), (0.13, 0.0, 0.0), (-0.5, 0.2, 1.2)] {
            let fp = Footprint { centre: DVec2::new(cx, cy), angle, half_x: 0.2265, half_y: 0.4835 };
            let fp_turned =
                Footprint { centre: turn(fp.centre), angle: angle - core::f64::consts::FRAC_PI_2, ..fp };
            let p = 10.0 * GRAVITY / fp.area();
            for (v, w) in [(DVec2::new(0.3, -0.2), 0.0), (DVec2::new(-0.1, 0.25), 0.7), (DVec2::ZERO, -1.1)] {
                let wv = friction_wrench(&vertical, &fp, p, v, w);
                let wh = friction_wrench(&horizontal, &fp_turned, p, turn(v), w);
                let scale = mu2 * 10.0 * GRAVITY;
                assert!((turn(wv.force) - wh.force).length() < 1e-9 * scale, "{wv:?} vs {wh:?}");
                assert!((wv.torque - wh.torque).abs() < 1e-9 * scale);
                assert!((wv.power - wh.power).abs() < 1e-9 * scale);
                let q = quadrature(&vertical, &fp, p, v, w, 400);
                assert!((wv.force - q.force).length() < 5e-3 * scale, "{wv:?} vs {q:?}");
                assert!((wv.power - q.power).abs() < 5e-3 * scale * (v.length() + w.abs()));
            }
            // The share on the slippery band and the mean mu agree between the two.
            assert!((vertical.mean_mu(&fp) - horizontal.mean_mu(&fp_turned)).abs() < 1e-12);
            assert!((vertical.slippery_share(&fp) - horizontal.slippery_share(&fp_turned)).abs() < 1e-12);
        }
        assert!(Floor::uniform(0.5)
            .slippery_share(&Footprint { centre: DVec2::ZERO, angle: 0.0, half_x: 0.2, half_y: 0.2 })
            .is_nan());
    }

    #[test]
    fn a_nearly_pure_slide_keeps_its_spin_small() {
        // A box sliding at 0.5 m/s with a tiny spin: friction can only slow the spin (over one
        // action it must shrink and never change sign). The far-centre torque used to cancel
        // catastrophically here and amplify the spin 2.5x to 109x with the sign reversed.
        let floor = Floor::uniform(0.5);
        let fp = Footprint { centre: DVec2::ZERO, angle: 0.2, half_x: 0.2265, half_y: 0.4835 };
        let (m, dt) = (50.0, 0.01);
        let j = m * (0.453f64.powi(2) + 0.967f64.powi(2)) / 12.0;
        for w0 in [5e-6, 1e-5, 2e-5, 5e-5, -3e-5] {
            let (mut v, mut w) = (DVec2::new(0.5, 0.0), w0);
            for _ in 0..10 {
                let out = project_velocity(&floor, &fp, m, j, v, w, dt);
                assert!(out.w.abs() <= w.abs() * (1.0 + 1e-9), "spin {w0}: {w} -> {}", out.w);
                assert!(out.w == 0.0 || out.w.signum() == w0.signum(), "spin {w0} reversed: {}", out.w);
                (v, w) = (out.v, out.w);
            }
        }
    }

    fn close(a: f64, b: f64, rel: f64, abs: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()) + abs
    }

    #[test]
    fn closed_form_wrench_matches_quadrature_for_combined_motion_and_straddling() {
        let floor = Floor::two_band();
        let cases = [
            (DVec2::new(0.0, -0.05), 0.3, DVec2::new(0.4, 0.1), 0.0),
            (DVec2::new(0.1, 0.02), 0.7, DVec2::new(0.2, -0.3), 1.1),
            (DVec2::new(-0.3, 0.3), -1.2, DVec2::new(0.0, 0.0), -0.8),
            (DVec2::new(0.0, 0.1), 0.0, DVec2::new(0.05, 0.01), 3.0),
            (DVec2::new(0.5, -0.4), 2.0, DVec2::new(-0.5, 0.2), 0.2),
        ];
        for (centre, angle, v, w) in cases {
            let fp = Footprint { centre, angle, half_x: 0.25, half_y: 0.45 };
            let p = 50.0 * GRAVITY / fp.area();
            let exact = friction_wrench(&floor, &fp, p, v, w);
            let quad = quadrature(&floor, &fp, p, v, w, 600);
            let scale = 0.5 * 50.0 * GRAVITY;
            assert!(close(exact.force.x, quad.force.x, 2e-3, 2e-3 * scale), "{exact:?} vs {quad:?}");
            assert!(close(exact.force.y, quad.force.y, 2e-3, 2e-3 * scale), "{exact:?} vs {quad:?}");
            assert!(close(exact.torque, quad.torque, 2e-3, 2e-3 * scale * 0.5), "{exact:?} vs {quad:?}");
            assert!(close(exact.power, quad.power, 2e-3, 1e-6), "{exact:?} vs {quad:?}");
            // The paper's E(t) bounds it pointwise: |v + w x r| <= |v| + |w| |r|.
            let bound = |mu: f64| mu * p * (fp.area() * v.length() + w.abs() * lever_integral(0.5, 0.9));
            assert!(exact.power <= bound(0.8) * (1.0 + 1e-12));
            // Dissipation identity: power = -(F.v + tau w).
            let p2 = -(exact.force.dot(v) + exact.torque * w);
            assert!(close(exact.power, p2, 1e-9, 1e-9), "{} vs {}", exact.power, p2);
        }
    }

    #[test]
    fn pure_translation_and_pure_spin_have_the_textbook_wrench() {
        let floor = Floor::uniform(0.5);
        let fp = Footprint { centre: DVec2::new(0.3, 0.2), angle: 0.4, half_x: 0.2265, half_y: 0.2265 };
        let m = 10.0;
        let p = m * GRAVITY / fp.area();
        let t = friction_wrench(&floor, &fp, p, DVec2::new(0.3, -0.4), 0.0);
        assert!(close(t.force.length(), 0.5 * m * GRAVITY, 1e-12, 0.0));
        assert!(t.torque.abs() < 1e-9);
        let s = friction_wrench(&floor, &fp, p, DVec2::ZERO, 2.0);
        assert!(s.force.length() < 1e-9, "{s:?}");
        let lever = lever_integral(0.453, 0.453);
        assert!(close(-s.torque, 0.5 * p * lever, 1e-9, 0.0), "{} vs {}", -s.torque, 0.5 * p * lever);
    }

    #[test]
    fn clipping_splits_area_between_bands() {
        let floor = Floor::two_band();
        let fp = Footprint { centre: DVec2::new(0.0, 0.1), angle: 0.0, half_x: 0.2, half_y: 0.2 };
        let pieces = floor.pieces(&fp);
        let areas: Vec<(f64, f64)> = pieces.iter().map(|(p, mu)| (p.area(), mu)).collect();
        assert_eq!(areas.len(), 2);
        assert!(close(areas[0].0, 0.4 * 0.1, 1e-12, 0.0) && areas[0].1 == 0.2);
        assert!(close(areas[1].0, 0.4 * 0.3, 1e-12, 0.0) && areas[1].1 == 0.8);
        assert!(close(floor.mean_mu(&fp), (0.2 * 0.1 + 0.8 * 0.3) / 0.4, 1e-12, 0.0));
    }

    #[test]
    fn static_impulse_within_the_limit_stops_the_box_exactly() {
        let floor = Floor::uniform(0.5);
        let fp = Footprint { centre: DVec2::ZERO, angle: 0.3, half_x: 0.2265, half_y: 0.4835 };
        let (m, dt) = (50.0, 0.01);
        let j = m * (0.453f64.powi(2) + 0.967f64.powi(2)) / 12.0;
        // A velocity change from a force of 0.9 mu m g, off the centre line (a wrench): rest.
        let dv = 0.9 * 0.5 * GRAVITY * dt;
        let out = project_velocity(&floor, &fp, m, j, DVec2::new(dv * 0.6, dv * 0.8), 0.0, dt);
        assert_eq!((out.v, out.w), (DVec2::ZERO, 0.0), "{out:?}");
        // And above the limit it moves, losing exactly mu g dt of speed.
        let v0 = 1.0;
        let out = project_velocity(&floor, &fp, m, j, DVec2::new(v0, 0.0), 0.0, dt);
        assert!(close(out.v.x, v0 - 0.5 * GRAVITY * dt, 1e-9, 0.0), "{out:?}");
        assert!(out.v.y.abs() < 1e-12 && out.w.abs() < 1e-12);
    }

    #[test]
    fn projection_never_gains_energy_and_never_reverses() {
        let floor = Floor::two_band();
        let mut seed = 0x1234_5678_u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let fp = Footprint {
                centre: DVec2::new(rnd(), rnd() * 0.5),
                angle: rnd() * 3.0,
                half_x: 0.1 + 0.4 * rnd().abs(),
                half_y: 0.1 + 0.4 * rnd().abs(),
            };
            let (m, dt) = (10.0, 0.01);
            let j = m * (4.0 * fp.half_x * fp.half_x + 4.0 * fp.half_y * fp.half_y) / 12.0;
            let v0 = DVec2::new(rnd(), rnd()) * 0.3;
            let w0 = rnd() * 2.0;
            let out = project_velocity(&floor, &fp, m, j, v0, w0, dt);
            let ke0 = 0.5 * m * v0.dot(v0) + 0.5 * j * w0 * w0;
            let ke1 = 0.5 * m * out.v.dot(out.v) + 0.5 * j * out.w * out.w;
            assert!(ke1 <= ke0 * (1.0 + 1e-12), "{ke0} -> {ke1}");
            // The friction impulse does negative work on the motion that remains.
            let jv = (out.v - v0) * m;
            let jw = (out.w - w0) * j;
            assert!(jv.dot(out.v) + jw * out.w <= 1e-12, "friction pushed forward");
        }
    }
}
