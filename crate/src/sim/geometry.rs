//! Plane geometry of footprints: the box footprint, small convex polygons with their moments and
//! the integrals the friction model needs, the paper's lever integral I(X, Y), and overlap tests of
//! start configurations (through parry, rapier's geometry crate).

use rapier2d::parry::query::intersection_test;
use rapier2d::parry::shape::{Ball, Cuboid};
use rapier2d::prelude::{Pose as Isometry, Vector};

use serde::{Deserialize, Serialize};

use crate::math::DVec2;

/// A pose on the floor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Heading (rad).
    #[serde(default)]
    pub angle: f64,
}

impl Pose {
    /// The position.
    pub fn pos(&self) -> DVec2 {
        DVec2::new(self.x, self.y)
    }
}

/// An axis-aligned rectangle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    /// Lower x (m).
    pub x_min: f64,
    /// Upper x (m).
    pub x_max: f64,
    /// Lower y (m).
    pub y_min: f64,
    /// Upper y (m).
    pub y_max: f64,
}

impl Rect {
    /// Is the point strictly inside?
    pub fn contains(&self, p: DVec2) -> bool {
        p.x > self.x_min && p.x < self.x_max && p.y > self.y_min && p.y < self.y_max
    }
}

/// `I(X, Y)`: the integral of |r| over an X x Y rectangle about its centre (m^3), in the paper's
/// closed form `X^3/12 (sin p / cos^2 p + ln((1 + sin p)/cos p)) - Y^3/12 (-cos p / sin^2 p +
/// ln|tan(p/2)|)` with `p = atan(Y/X)`.
pub fn lever_integral(x: f64, y: f64) -> f64 {
    let p = libm::atan2(y, x);
    let (s, c) = (libm::sin(p), libm::cos(p));
    x * x * x / 12.0 * (s / (c * c) + libm::log((1.0 + s) / c))
        - y * y * y / 12.0 * (-c / (s * s) + libm::log(libm::fabs(libm::tan(p / 2.0))))
}

/// |v|. The square root is `f64::sqrt`, IEEE 754's correctly rounded squareRoot (the same bits on
/// every platform, one instruction natively and in wasm); glam's `length` and `libm::sqrt` give the
/// same bits, but in wasm libm's is a software routine (it uses wasm's `f64.sqrt` only with nightly
/// intrinsics), which made a tenth of the module's time in the physics (docs/benchmarks.md).
pub fn norm(v: DVec2) -> f64 {
    v.dot(v).sqrt()
}

/// A rectangular footprint on the floor: centre, orientation and half-extents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// Centre in world coordinates (m).
    pub centre: DVec2,
    /// Orientation (rad).
    pub angle: f64,
    /// Half-extent along the box's own x axis (m).
    pub half_x: f64,
    /// Half-extent along the box's own y axis (m).
    pub half_y: f64,
}

impl Footprint {
    /// The four corners relative to the centre, counter-clockwise.
    pub fn corners_rel(&self) -> [DVec2; 4] {
        self.corners_rel_with(libm::sin(self.angle), libm::cos(self.angle))
    }

    /// [`Footprint::corners_rel`] given the sine and cosine of its angle.
    pub fn corners_rel_with(&self, s: f64, c: f64) -> [DVec2; 4] {
        let (a, b) = (self.half_x, self.half_y);
        [
            DVec2::new(-a, -b).rotate(DVec2::new(c, s)),
            DVec2::new(a, -b).rotate(DVec2::new(c, s)),
            DVec2::new(a, b).rotate(DVec2::new(c, s)),
            DVec2::new(-a, b).rotate(DVec2::new(c, s)),
        ]
    }

    /// Footprint area (m^2).
    pub fn area(&self) -> f64 {
        4.0 * self.half_x * self.half_y
    }
}

/// Most vertices a convex quadrilateral clipped by one line can have.
const MAX_VERTS: usize = 6;

/// A small convex polygon (counter-clockwise), stored inline: no allocation.
#[derive(Clone, Copy, Debug, Default)]
pub struct Polygon {
    v: [DVec2; MAX_VERTS],
    n: usize,
}

impl Polygon {
    /// A polygon from its counter-clockwise vertices (at most 6; extra ones are ignored).
    pub fn from_slice(pts: &[DVec2]) -> Self {
        let mut p = Polygon::default();
        for &q in pts.iter().take(MAX_VERTS) {
            p.v[p.n] = q;
            p.n += 1;
        }
        p
    }

    /// The vertices.
    pub fn vertices(&self) -> &[DVec2] {
        &self.v[..self.n]
    }

    /// Keeps the part with y < line (`below`) or y >= line (Sutherland-Hodgman, one plane).
    pub fn clip_y(&self, line: f64, below: bool) -> Polygon {
        self.clip_axis(1, line, below)
    }

    /// Keeps the part with x < line (`below`) or x >= line: [`Polygon::clip_y`] for a vertical
    /// line.
    pub fn clip_x(&self, line: f64, below: bool) -> Polygon {
        self.clip_axis(0, line, below)
    }

    /// Keeps the part whose coordinate `axis` (0: x, 1: y) is below `line` (`below`) or at or
    /// above it.
    fn clip_axis(&self, axis: usize, line: f64, below: bool) -> Polygon {
        let other = 1 - axis;
        let inside = |p: DVec2| if below { p[axis] < line } else { p[axis] >= line };
        let mut out = Polygon::default();
        for i in 0..self.n {
            let a = self.v[i];
            let b = self.v[(i + 1) % self.n];
            let (ia, ib) = (inside(a), inside(b));
            if ia && out.n < MAX_VERTS {
                out.v[out.n] = a;
                out.n += 1;
            }
            if ia != ib && out.n < MAX_VERTS {
                let t = (line - a[axis]) / (b[axis] - a[axis]);
                let mut p = DVec2::ZERO;
                p[axis] = line;
                p[other] = a[other] + t * (b[other] - a[other]);
                out.v[out.n] = p;
                out.n += 1;
            }
        }
        out
    }

    /// Signed area (positive for counter-clockwise).
    pub fn area(&self) -> f64 {
        let mut s = 0.0;
        for i in 0..self.n {
            s += self.v[i].perp_dot(self.v[(i + 1) % self.n]);
        }
        0.5 * s
    }

    /// The moments the far-field friction series needs, in the frame of the unit vector `e`: with
    /// `u = e.r` and `n = perp(e).r`, the integrals of 1, u, n, n^2, u n and u n^2 over the
    /// polygon (each edge's triangle with the origin, in closed form).
    pub fn frame_moments(&self, e: DVec2) -> FrameMoments {
        let mut m = FrameMoments::default();
        let f = e.perp();
        for i in 0..self.n {
            let (a, b) = (self.v[i], self.v[(i + 1) % self.n]);
            let (u1, n1, u2, n2) = (e.dot(a), f.dot(a), e.dot(b), f.dot(b));
            let c = u1 * n2 - u2 * n1;
            m.area += c / 2.0;
            m.u += c * (u1 + u2) / 6.0;
            m.n += c * (n1 + n2) / 6.0;
            m.nn += c * (n1 * n1 + n1 * n2 + n2 * n2) / 12.0;
            m.un += c * (2.0 * u1 * n1 + u1 * n2 + u2 * n1 + 2.0 * u2 * n2) / 24.0;
            m.unn += c
                * (u2 * (3.0 * n2 * n2 + 2.0 * n1 * n2 + n1 * n1)
                    + u1 * (n2 * n2 + 2.0 * n1 * n2 + 3.0 * n1 * n1))
                / 60.0;
        }
        m
    }

    /// `(Phi(c), G(c))`: the integrals of |r - c| and of (r - c)/|r - c| over the polygon.
    ///
    /// Each edge spans a signed triangle with c. With the edge's unit direction d, outward
    /// normal n, signed distance h = (p - c).n and abscissa t = (p - c).d, the triangle gives
    /// `h/6 [t |p| + h^2 asinh(t/|h|)]` to Phi and `h/2 [h n asinh(t/|h|) + d |p|]` to G,
    /// evaluated between the edge's end points.
    pub fn phi_and_grad(&self, c: DVec2) -> (f64, DVec2) {
        let mut phi = 0.0;
        let mut grad = DVec2::ZERO;
        // Each vertex relative to c and its distance, once: every vertex ends two edges.
        let mut rel = [DVec2::ZERO; MAX_VERTS];
        let mut dist = [0.0; MAX_VERTS];
        for i in 0..self.n {
            rel[i] = self.v[i] - c;
            dist[i] = norm(rel[i]);
        }
        for i in 0..self.n {
            let j = (i + 1) % self.n;
            let (p, q) = (rel[i], rel[j]);
            let e = q - p;
            let len = norm(e);
            if len == 0.0 {
                continue;
            }
            let d = e * (1.0 / len);
            let n = DVec2::new(d.y, -d.x);
            let h = p.dot(n);
            let ah = h.abs();
            // A triangle of (relative) height below 1e-12 contributes nothing measurable.
            if ah <= 1e-12 * len {
                continue;
            }
            let (t1, t2) = (p.dot(d), q.dot(d));
            let (lp, lq) = (dist[i], dist[j]);
            let dasinh = asinh_difference(t1, lp, t2, lq, ah);
            phi += h / 6.0 * (t2 * lq - t1 * lp + h * h * dasinh);
            grad += (n * (h * dasinh) + d * (lq - lp)) * (h / 2.0);
        }
        (phi, grad)
    }
}

/// Moments of a polygon in the frame of a unit vector e (see [`Polygon::frame_moments`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameMoments {
    /// Area.
    pub area: f64,
    /// Integral of u = e.r.
    pub u: f64,
    /// Integral of n = perp(e).r.
    pub n: f64,
    /// Integral of n^2.
    pub nn: f64,
    /// Integral of u n.
    pub un: f64,
    /// Integral of u n^2.
    pub unn: f64,
}

/// `asinh(t2 / h) - asinh(t1 / h)` for h > 0, given `l = sqrt(h^2 + t^2)` of each end, with one
/// logarithm: `asinh(t / h) = sign(t) ln((|t| + l) / h)`, and the two terms combine into the log
/// of a ratio (same signs) or of a product (opposite signs), free of cancellation.
fn asinh_difference(t1: f64, l1: f64, t2: f64, l2: f64, h: f64) -> f64 {
    let (a1, a2) = (t1.abs() + l1, t2.abs() + l2);
    match (t1 < 0.0, t2 < 0.0) {
        (false, false) => libm::log(a2 / a1),
        (true, true) => libm::log(a1 / a2),
        (true, false) => libm::log(a1 * a2 / (h * h)),
        (false, true) => -libm::log(a1 * a2 / (h * h)),
    }
}

/// A shape for overlap tests of start configurations.
#[derive(Clone, Copy, Debug)]
pub enum Shape2 {
    /// A disc.
    Disc {
        /// Centre.
        centre: DVec2,
        /// Radius.
        radius: f64,
    },
    /// A rectangle.
    Rect {
        /// Centre and orientation.
        pose: Pose,
        /// Half-extent along its x axis.
        half_x: f64,
        /// Half-extent along its y axis.
        half_y: f64,
    },
}

/// Do two shapes overlap?
pub fn overlaps(a: &Shape2, b: &Shape2) -> bool {
    fn parts(s: &Shape2) -> (Isometry, Box<dyn rapier2d::parry::shape::Shape>) {
        match *s {
            Shape2::Disc { centre, radius } => (
                Isometry::new(Vector::new(centre.x as f32, centre.y as f32), 0.0),
                Box::new(Ball::new(radius as f32)),
            ),
            Shape2::Rect { pose, half_x, half_y } => (
                Isometry::new(Vector::new(pose.x as f32, pose.y as f32), pose.angle as f32),
                Box::new(Cuboid::new(Vector::new(half_x as f32, half_y as f32))),
            ),
        }
    }
    let (pa, sa) = parts(a);
    let (pb, sb) = parts(b);
    intersection_test(&pa, sa.as_ref(), &pb, sb.as_ref()).map(|r| r.intersecting).unwrap_or(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_is_glams_length_bit_for_bit() {
        // f64::sqrt and libm's sqrt are both correctly rounded, so the same bits.
        let mut seed = 0x9e37_79b9_u64;
        for _ in 0..100_000 {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let (a, b) = ((seed >> 11) as f64 / (1u64 << 53) as f64, (seed & 0xffff) as f64 / 7.0);
            let v = DVec2::new((a - 0.5) * 10f64.powi((seed % 13) as i32 - 6), b - 4000.0);
            assert_eq!(norm(v).to_bits(), v.length().to_bits(), "{v:?}");
        }
    }

    /// Midpoint quadrature of |r| over the rectangle.
    fn quad(x: f64, y: f64, n: usize) -> f64 {
        let (hx, hy) = (x / n as f64, y / n as f64);
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                let px = -x / 2.0 + (i as f64 + 0.5) * hx;
                let py = -y / 2.0 + (j as f64 + 0.5) * hy;
                s += libm::sqrt(px * px + py * py);
            }
        }
        s * hx * hy
    }

    /// The same integral in half-widths a = X/2, b = Y/2 and d = sqrt(a^2 + b^2), summed over the
    /// four quarter rectangles: 4 [2 a b d + a^3 ln((b + d)/a) + b^3 ln((a + d)/b)] / 6.
    fn half_width_form(x: f64, y: f64) -> f64 {
        let (a, b) = (x / 2.0, y / 2.0);
        let d = libm::sqrt(a * a + b * b);
        4.0 * (2.0 * a * b * d + a.powi(3) * libm::log((b + d) / a) + b.powi(3) * libm::log((a + d) / b))
            / 6.0
    }

    #[test]
    fn lever_integral_matches_check_values_quadrature_and_the_polygon_form() {
        // A square of side s: I / s^2 = s (sqrt 2 + ln(1 + sqrt 2)) / 6 = 0.3826 s, its mean distance
        // from the centre.
        for s in [0.1, 0.4529, 1.0, 2.0] {
            assert!((lever_integral(s, s) / (s * s * s) - 0.3826).abs() < 5e-5);
        }
        // The friction task's 0.4529 m box: 0.4529^3 x 0.382598 = 0.0355426 m^3; the mass task's
        // 0.453 x 0.967 m box: 0.1237 m^3, a mean lever arm of 0.2824 m.
        assert!((lever_integral(0.4529, 0.4529) - 0.035545).abs() < 5e-6);
        assert!((lever_integral(0.453, 0.967) - 0.1237).abs() < 5e-5);
        assert!((lever_integral(0.453, 0.967) / (0.453 * 0.967) - 0.2824).abs() < 5e-5);
        for (x, y) in [(0.453, 0.967), (1.0, 0.1), (0.3, 0.7), (2.0, 1.0)] {
            let i = lever_integral(x, y);
            assert!((i - quad(x, y, 2000)).abs() / i < 1e-5, "{x} {y}");
            assert!((i - half_width_form(x, y)).abs() / i < 1e-12);
            let fp = Footprint { centre: DVec2::ZERO, angle: 0.7, half_x: x / 2.0, half_y: y / 2.0 };
            let (phi, g) = Polygon::from_slice(&fp.corners_rel()).phi_and_grad(DVec2::ZERO);
            assert!((i - phi).abs() / i < 1e-12 && g.length() < 1e-12);
        }
    }
}
