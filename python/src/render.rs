//! A small software renderer of an env's scene into an RGB buffer, in the lab's colours
//! (`pushwork::palette`, shared with the browser's `Renderer` in `crate/src/web/render.rs`, which
//! draws on a canvas, which native code has not): the floor's slippery and rough band, the walls,
//! obstacles, the goal (dashed), the robot's and boxes' paths (each box segment coloured by the
//! band under it), the boxes (the heaviest darker) and the robot with its heading. No text.

use pushwork::palette::{
    Band, Rgb, BOX, GOAL, HEADING, HEAVY_BOX, INK, OBSTACLE, ROBOT, ROBOT_PATH, ROBOT_RIM, WALL,
};
use pushwork::task::{Goal, TaskConfig};

const BACKGROUND: Rgb = [255, 255, 255];

struct Canvas {
    w: usize,
    h: usize,
    px: Vec<u8>,
    scale: f64,
    ox: f64,
    oy: f64,
}

impl Canvas {
    fn x(&self, x: f64) -> f64 {
        self.ox + x * self.scale
    }
    fn y(&self, y: f64) -> f64 {
        self.oy - y * self.scale
    }

    fn put(&mut self, i: i64, j: i64, c: Rgb) {
        if i >= 0 && j >= 0 && (i as usize) < self.w && (j as usize) < self.h {
            let o = 3 * (j as usize * self.w + i as usize);
            self.px[o..o + 3].copy_from_slice(&c);
        }
    }

    fn bbox(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> (i64, i64, i64, i64) {
        let cl = |v: f64, hi: usize| (v.floor() as i64).clamp(0, hi as i64 - 1);
        (cl(x0, self.w), cl(x1, self.w), cl(y0, self.h), cl(y1, self.h))
    }

    /// Fills a convex polygon given in pixels (pixel centres inside).
    fn fill_convex(&mut self, pts: &[(f64, f64)], c: Rgb) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let (i0, i1, j0, j1) = self.bbox(x0, x1, y0, y1);
        let n = pts.len();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
                let (mut pos, mut neg) = (false, false);
                for k in 0..n {
                    let (ax, ay) = pts[k];
                    let (bx, by) = pts[(k + 1) % n];
                    let cr = (bx - ax) * (py - ay) - (by - ay) * (px - ax);
                    pos |= cr > 0.0;
                    neg |= cr < 0.0;
                }
                if !(pos && neg) {
                    self.put(i, j, c);
                }
            }
        }
    }

    /// A segment of width `width` pixels (round caps).
    fn line(&mut self, a: (f64, f64), b: (f64, f64), width: f64, c: Rgb) {
        let r = 0.5 * width.max(1.0);
        let (i0, i1, j0, j1) =
            self.bbox(a.0.min(b.0) - r, a.0.max(b.0) + r, a.1.min(b.1) - r, a.1.max(b.1) + r);
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        for j in j0..=j1 {
            for i in i0..=i1 {
                let (px, py) = (i as f64 + 0.5, j as f64 + 0.5);
                let t = if len2 > 0.0 {
                    (((px - a.0) * dx + (py - a.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (qx, qy) = (a.0 + t * dx - px, a.1 + t * dy - py);
                if qx * qx + qy * qy <= r * r {
                    self.put(i, j, c);
                }
            }
        }
    }

    /// A dashed segment (dash and gap in pixels).
    fn dashed(&mut self, a: (f64, f64), b: (f64, f64), width: f64, dash: f64, gap: f64, c: Rgb) {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            return;
        }
        let mut s = 0.0;
        while s < len {
            let e = (s + dash).min(len);
            self.line(
                (a.0 + dx * s / len, a.1 + dy * s / len),
                (a.0 + dx * e / len, a.1 + dy * e / len),
                width,
                c,
            );
            s += dash + gap;
        }
    }

    fn disc(&mut self, cx: f64, cy: f64, r: f64, c: Rgb) {
        let (i0, i1, j0, j1) = self.bbox(cx - r, cx + r, cy - r, cy + r);
        for j in j0..=j1 {
            for i in i0..=i1 {
                let (px, py) = (i as f64 + 0.5 - cx, j as f64 + 0.5 - cy);
                if px * px + py * py <= r * r {
                    self.put(i, j, c);
                }
            }
        }
    }

    /// The corners (pixels) of a rectangle of `size` (m) at `(x, y, angle)`.
    fn corners(&self, x: f64, y: f64, angle: f64, sx: f64, sy: f64) -> [(f64, f64); 4] {
        let (c, s) = (angle.cos(), angle.sin());
        let mut out = [(0.0, 0.0); 4];
        for (k, (u, v)) in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)].iter().enumerate() {
            let (lx, ly) = (u * sx, v * sy);
            out[k] = (self.x(x + c * lx - s * ly), self.y(y + s * lx + c * ly));
        }
        out
    }

    fn rect(&mut self, pose: (f64, f64, f64), size: (f64, f64), fill: Rgb, outline: Rgb, width: f64) {
        let pts = self.corners(pose.0, pose.1, pose.2, size.0, size.1);
        self.fill_convex(&pts, fill);
        for k in 0..4 {
            self.line(pts[k], pts[(k + 1) % 4], width, outline);
        }
    }
}

/// The scene of `env` as `height x width x 3` bytes (row-major RGB).
pub fn draw(env: &pushwork::env::Env, width: usize, height: usize, paths: bool) -> Vec<u8> {
    let cfg: &TaskConfig = env.config();
    let r = cfg.room;
    let pad = 6.0;
    let scale = ((width as f64 - 2.0 * pad) / (r.x_max - r.x_min))
        .min((height as f64 - 2.0 * pad) / (r.y_max - r.y_min));
    let (dw, dh) = ((r.x_max - r.x_min) * scale, (r.y_max - r.y_min) * scale);
    let ox = 0.5 * (width as f64 - dw) - r.x_min * scale;
    let oy = 0.5 * (height as f64 - dh) + r.y_max * scale;
    let mut c = Canvas { w: width, h: height, px: vec![0; width * height * 3], scale, ox, oy };
    for p in c.px.chunks_mut(3) {
        p.copy_from_slice(&BACKGROUND);
    }
    // Floor bands.
    let f = cfg.floor;
    let split = f.split_y.clamp(r.y_min, r.y_max);
    let band = |c: &Canvas, y0: f64, y1: f64| {
        [(c.x(r.x_min), c.y(y0)), (c.x(r.x_max), c.y(y0)), (c.x(r.x_max), c.y(y1)), (c.x(r.x_min), c.y(y1))]
    };
    let above = band(&c, split, r.y_max);
    c.fill_convex(&above, Band::of(f.mu_above, f.mu_below, f.mu_above).fill());
    let below = band(&c, r.y_min, split);
    c.fill_convex(&below, Band::of(f.mu_below, f.mu_below, f.mu_above).fill());
    // Walls.
    let room = band(&c, r.y_min, r.y_max);
    for k in 0..4 {
        c.line(room[k], room[(k + 1) % 4], 3.0, WALL);
    }
    for ob in &cfg.obstacles {
        c.rect((ob.pose.x, ob.pose.y, ob.pose.angle), (ob.size_x, ob.size_y), OBSTACLE, INK, 1.5);
    }
    // The goal, dashed.
    match cfg.goal {
        Goal::Region { region: g } => {
            let (x0, x1) = (g.x_min.max(r.x_min), g.x_max.min(r.x_max));
            let (y0, y1) = (g.y_min.max(r.y_min), g.y_max.min(r.y_max));
            let pts = [(c.x(x0), c.y(y0)), (c.x(x1), c.y(y0)), (c.x(x1), c.y(y1)), (c.x(x0), c.y(y1))];
            for k in 0..4 {
                c.dashed(pts[k], pts[(k + 1) % 4], 2.0, 6.0, 4.0, GOAL);
            }
        }
        Goal::LeaveCircle { radius, .. } => {
            let o = cfg.circle_centre();
            let n = 96;
            for k in 0..n {
                if k % 2 == 1 {
                    continue;
                }
                let (a0, a1) = (
                    k as f64 / n as f64 * std::f64::consts::TAU,
                    (k + 1) as f64 / n as f64 * std::f64::consts::TAU,
                );
                let p0 = (c.x(o.x + radius * a0.cos()), c.y(o.y + radius * a0.sin()));
                let p1 = (c.x(o.x + radius * a1.cos()), c.y(o.y + radius * a1.sin()));
                c.line(p0, p1, 2.0, GOAL);
            }
        }
    }
    let Some(world) = env.world() else { return c.px };
    if paths {
        let rec = env.recorder();
        for seg in rec.robot_path.windows(2) {
            let a = (c.x(seg[0][0] as f64), c.y(seg[0][1] as f64));
            let b = (c.x(seg[1][0] as f64), c.y(seg[1][1] as f64));
            c.line(a, b, 2.0, ROBOT_PATH);
        }
        for path in &rec.box_paths {
            for seg in path.windows(2) {
                let mid_y = 0.5 * (seg[0][1] + seg[1][1]) as f64;
                let mu = if mid_y < f.split_y { f.mu_below } else { f.mu_above };
                let a = (c.x(seg[0][0] as f64), c.y(seg[0][1] as f64));
                let b = (c.x(seg[1][0] as f64), c.y(seg[1][1] as f64));
                c.line(a, b, 3.0, Band::of(mu, f.mu_below, f.mu_above).path());
            }
        }
    }
    let heaviest = cfg.boxes.iter().map(|b| b.mass).fold(0.0, f64::max);
    for (i, b) in cfg.boxes.iter().enumerate() {
        let (p, a) = world.box_pose(i);
        let fill = if cfg.boxes.len() > 1 && b.mass == heaviest { HEAVY_BOX } else { BOX };
        c.rect((p.x, p.y, a), (b.size_x, b.size_y), fill, INK, 1.5);
    }
    let (p, h) = world.robot_pose();
    let rad = cfg.robot.radius * c.scale;
    let (x, y) = (c.x(p.x), c.y(p.y));
    c.disc(x, y, rad + 1.5, ROBOT_RIM);
    c.disc(x, y, rad - 1.5, ROBOT);
    c.line((x, y), (x + h.cos() * rad, y - h.sin() * rad), 3.0, HEADING);
    c.px
}
