//! `Renderer` in JS: the scene drawn in Rust, straight from an env's state onto a 2D canvas (an
//! `HTMLCanvasElement`, or an `OffscreenCanvas` in a worker), with no per-frame serialisation: to
//! scale, the bands coloured by their mu (with a legend), the goal, obstacles, the robot's and the
//! boxes' paths (each box segment coloured by the band under it), the boxes with their masses and
//! the robot with its heading; sharp at any devicePixelRatio. It also maps canvas points back to the
//! floor, so that a page can let people drag the robot, the boxes and the goal.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, OffscreenCanvas};

use crate::sim::geometry::Rect;
use crate::task::config::{Goal, TaskConfig};
use crate::web::convert::{bad, finite, get_index, is_array, length_of, options, to_js};
use crate::web::env::JsEnv;

/// The options of `draw`.
#[derive(Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RenderOptions {
    paths: bool,
    labels: bool,
    legend: bool,
    title: Option<String>,
    accent: Option<String>,
    /// The part of the floor to draw (m); default: the whole room.
    view: Option<Rect>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions { paths: true, labels: true, legend: true, title: None, accent: None, view: None }
    }
}

/// What `pick` found under a point.
#[derive(Serialize)]
struct Picked {
    kind: &'static str,
    index: usize,
    x: f64,
    y: f64,
}

/// The canvas drawn on.
enum Surface {
    Element(HtmlCanvasElement),
    Offscreen(OffscreenCanvas),
}

/// Draws an env's scene on a canvas.
#[wasm_bindgen(js_name = Renderer)]
pub struct JsRenderer {
    surface: Surface,
    ctx: CanvasRenderingContext2d,
    /// CSS pixels of the drawing, and the device pixels per CSS pixel.
    size: (f64, f64),
    dpr: f64,
    /// The label font size (CSS px), from the canvas width: 11 on a phone to 14.
    font_px: f64,
    /// Box paths of other episodes, drawn faintly under the scene (`setGhosts`).
    ghosts: Vec<Vec<[f32; 2]>>,
    /// The last transform: CSS pixels per metre and the room drawn.
    scale: f64,
    room: Rect,
    pad: f64,
}

/// The colour of a floor of friction `mu`: pale blue for slippery (mu 0) through to a warm sand
/// for rough (mu 1 and above), so that a swapped floor is drawn as what it is.
fn band_colour(mu: f64) -> String {
    let t = (mu / 1.0).clamp(0.0, 1.0);
    let (a, b) = ((207.0, 227.0, 247.0), (240.0, 205.0, 170.0));
    let c = |x: f64, y: f64| (x + (y - x) * t).round() as u8;
    format!("rgb({},{},{})", c(a.0, b.0), c(a.1, b.1), c(a.2, b.2))
}

/// The darker colour of a box path over a band of friction `mu`.
fn path_colour(mu: f64) -> &'static str {
    if mu < 0.5 {
        "#1f5fa8"
    } else {
        "#b03a2e"
    }
}

#[wasm_bindgen(js_class = Renderer)]
impl JsRenderer {
    /// `new Renderer(canvas)`: an `HTMLCanvasElement` (its CSS size is drawn at the screen's
    /// devicePixelRatio) or an `OffscreenCanvas` (drawn at its own size).
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "HTMLCanvasElement | OffscreenCanvas")] canvas: JsValue,
    ) -> Result<JsRenderer, JsError> {
        let (surface, ctx) = if let Some(c) = canvas.dyn_ref::<HtmlCanvasElement>() {
            let ctx = c.get_context("2d").ok().flatten().ok_or_else(|| bad("canvas", "has no 2d context"))?;
            (Surface::Element(c.clone()), ctx)
        } else if let Some(c) = canvas.dyn_ref::<OffscreenCanvas>() {
            let ctx = c.get_context("2d").ok().flatten().ok_or_else(|| bad("canvas", "has no 2d context"))?;
            (Surface::Offscreen(c.clone()), ctx)
        } else {
            return Err(bad("canvas", "must be an HTMLCanvasElement or an OffscreenCanvas"));
        };
        let ctx: CanvasRenderingContext2d = ctx.unchecked_into();
        let mut r = JsRenderer {
            surface,
            ctx,
            size: (1.0, 1.0),
            dpr: 1.0,
            scale: 1.0,
            room: Rect { x_min: 0.0, x_max: 1.0, y_min: 0.0, y_max: 1.0 },
            pad: 8.0,
            font_px: 13.0,
            ghosts: vec![],
        };
        r.fit();
        Ok(r)
    }

    /// Matches the canvas's backing store to its CSS size times devicePixelRatio (call after a
    /// resize; `draw` calls it too).
    pub fn fit(&mut self) {
        match &self.surface {
            Surface::Element(c) => {
                let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio()).clamp(0.5, 4.0);
                let (w, h) = (c.client_width().max(1) as f64, c.client_height().max(1) as f64);
                let (pw, ph) = ((w * dpr).round() as u32, (h * dpr).round() as u32);
                if c.width() != pw || c.height() != ph {
                    c.set_width(pw);
                    c.set_height(ph);
                }
                self.size = (w, h);
                self.dpr = dpr;
            }
            Surface::Offscreen(c) => {
                self.size = (c.width().max(1) as f64, c.height().max(1) as f64);
                self.dpr = 1.0;
            }
        }
    }

    /// Draws the env's scene (its state now, and the episode's paths).
    pub fn draw(
        &mut self,
        env: &JsEnv,
        #[wasm_bindgen(unchecked_optional_param_type = "RenderOptions")] options_: JsValue,
    ) -> Result<(), JsError> {
        let o: RenderOptions = options(&options_, "render options")?;
        if o.title.as_ref().is_some_and(|t| t.chars().count() > 200)
            || o.accent.as_ref().is_some_and(|a| a.len() > 64)
        {
            return Err(bad("render options", "title: at most 200 characters; accent: a CSS colour"));
        }
        self.fit();
        let cfg = env.env.config();
        let ctx = &self.ctx;
        let _ = ctx.set_transform(self.dpr, 0.0, 0.0, self.dpr, 0.0, 0.0);
        let (w, h) = self.size;
        ctx.clear_rect(0.0, 0.0, w, h);
        let room = match o.view {
            Some(v)
                if v.x_max > v.x_min
                    && v.y_max > v.y_min
                    && [v.x_min, v.x_max, v.y_min, v.y_max].iter().all(|x| x.is_finite()) =>
            {
                v
            }
            Some(_) => {
                return Err(bad(
                    "render options",
                    "view: must be a finite rectangle with xMax > xMin and yMax > yMin",
                ))
            }
            None => cfg.room,
        };
        self.font_px = (w / 45.0).clamp(11.0, 14.0);
        let legend_h = if o.legend { 2.0 * self.font_px } else { 0.0 };
        self.pad = 8.0;
        let s = ((w - 2.0 * self.pad) / (room.x_max - room.x_min))
            .min((h - 2.0 * self.pad - legend_h) / (room.y_max - room.y_min))
            .max(1e-3);
        self.scale = s;
        self.room = room;
        self.draw_floor(cfg, &o);
        self.draw_ghosts();
        if let Some(world) = env.env.world() {
            if o.paths {
                self.draw_paths(env, cfg);
            }
            self.draw_bodies(world, cfg, &o);
        }
        if let Some(t) = &o.title {
            self.text(t, self.pad + 6.0, self.pad + 1.4 * self.font_px, &self.font(true), "#1d2330", "left");
        }
        if o.legend {
            self.draw_legend(cfg, h - legend_h + 4.0);
        }
        Ok(())
    }

    /// Box paths of other episodes (an array of paths, each an array of `[x, y]`), drawn faintly
    /// under the scene by every later `draw`, so that a policy's spread of paths shows at a glance;
    /// an empty array clears them. At most 1000 paths of 2000 points.
    #[wasm_bindgen(js_name = setGhosts)]
    pub fn set_ghosts(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "[number, number][][]")] paths: JsValue,
    ) -> Result<(), JsError> {
        self.ghosts = ghost_paths(&paths)?;
        Ok(())
    }

    /// The floor point `[x, y]` (m) under a canvas point in CSS pixels.
    #[wasm_bindgen(js_name = worldAt)]
    pub fn world_at(
        &self,
        #[wasm_bindgen(unchecked_param_type = "number")] px: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] py: JsValue,
    ) -> Result<Vec<f64>, JsError> {
        let (x, y) = self.world(finite(&px, "x")?, finite(&py, "y")?);
        Ok(vec![x, y])
    }

    /// What lies under a canvas point (CSS pixels): `{ kind: "robot" | "box" | "goal", index,
    /// x, y }` (the body's centre in metres), or null.
    #[wasm_bindgen(
        unchecked_return_type = "{ kind: 'robot' | 'box' | 'goal'; index: number; x: number; y: number } | null"
    )]
    pub fn pick(
        &self,
        env: &JsEnv,
        #[wasm_bindgen(unchecked_param_type = "number")] px: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number")] py: JsValue,
    ) -> Result<JsValue, JsError> {
        let (x, y) = self.world(finite(&px, "x")?, finite(&py, "y")?);
        let p = crate::math::DVec2::new(x, y);
        let Some(world) = env.env.world() else { return Ok(JsValue::NULL) };
        for i in 0..world.box_count() {
            let fp = world.footprint(i);
            let local =
                (p - fp.centre).rotate(crate::math::DVec2::new(libm::cos(-fp.angle), libm::sin(-fp.angle)));
            if local.x.abs() <= fp.half_x && local.y.abs() <= fp.half_y {
                return to_js(&Picked { kind: "box", index: i, x: fp.centre.x, y: fp.centre.y });
            }
        }
        let (r, _) = world.robot_pose();
        if (p - r).length() <= env.env.config().robot.radius {
            return to_js(&Picked { kind: "robot", index: 0, x: r.x, y: r.y });
        }
        let cfg = env.env.config();
        match cfg.goal {
            Goal::Region { region } if region.contains(p) => {
                let c = (0.5 * (region.x_min + region.x_max), 0.5 * (region.y_min + region.y_max));
                return to_js(&Picked { kind: "goal", index: 0, x: c.0, y: c.1 });
            }
            // The circle is picked by its rim (its inside is where the robot and boxes are).
            Goal::LeaveCircle { radius, .. } => {
                let c = cfg.circle_centre();
                if ((p - c).length() - radius).abs() <= 0.12 {
                    return to_js(&Picked { kind: "goal", index: 0, x: c.x, y: c.y });
                }
            }
            _ => {}
        }
        Ok(JsValue::NULL)
    }
}

impl JsRenderer {
    fn x(&self, x: f64) -> f64 {
        self.pad + (x - self.room.x_min) * self.scale
    }
    fn y(&self, y: f64) -> f64 {
        self.pad + (self.room.y_max - y) * self.scale
    }
    fn world(&self, px: f64, py: f64) -> (f64, f64) {
        (self.room.x_min + (px - self.pad) / self.scale, self.room.y_max - (py - self.pad) / self.scale)
    }

    fn font(&self, bold: bool) -> String {
        format!("{}{:.0}px system-ui, sans-serif", if bold { "bold " } else { "" }, self.font_px)
    }

    fn text(&self, t: &str, x: f64, y: f64, font: &str, colour: &str, align: &str) {
        let ctx = &self.ctx;
        ctx.set_font(font);
        ctx.set_fill_style_str(colour);
        ctx.set_text_align(align);
        let _ = ctx.fill_text(t, x, y);
    }

    fn draw_floor(&self, cfg: &TaskConfig, o: &RenderOptions) {
        let ctx = &self.ctx;
        let (r, f) = (cfg.room, cfg.floor);
        let (x0, x1, y0, y1) = (self.x(r.x_min), self.x(r.x_max), self.y(r.y_max), self.y(r.y_min));
        let split = f.split_y.clamp(r.y_min, r.y_max);
        ctx.set_fill_style_str(&band_colour(f.mu_above));
        ctx.fill_rect(x0, y0, x1 - x0, self.y(split) - y0);
        ctx.set_fill_style_str(&band_colour(f.mu_below));
        ctx.fill_rect(x0, self.y(split), x1 - x0, y1 - self.y(split));
        if o.labels {
            // At the corners of what is drawn (the room, or the view inside it).
            let font = self.font(false);
            let (w, h) = self.size;
            let lx1 = x1.min(w - self.pad);
            let (ly0, ly1) = (y0.max(self.pad), y1.min(h - self.pad));
            let fp = self.font_px;
            if f.mu_below == f.mu_above {
                self.text(&format!("mu = {}", f.mu_below), lx1 - 6.0, ly1 - 0.6 * fp, &font, "#333", "right");
            } else {
                self.text(&format!("mu = {}", f.mu_above), lx1 - 6.0, ly0 + 1.4 * fp, &font, "#333", "right");
                self.text(&format!("mu = {}", f.mu_below), lx1 - 6.0, ly1 - 0.6 * fp, &font, "#333", "right");
            }
        }
        ctx.set_stroke_style_str("#222");
        ctx.set_line_width(3.0);
        ctx.stroke_rect(x0, y0, x1 - x0, y1 - y0);
        for ob in &cfg.obstacles {
            self.rect((ob.pose.x, ob.pose.y, ob.pose.angle), (ob.size_x, ob.size_y), "#777", None);
        }
        // The goal.
        let _ = ctx.set_line_dash(&js_sys::Array::of2(&6.0.into(), &4.0.into()));
        ctx.set_stroke_style_str("#1e7b34");
        ctx.set_line_width(2.0);
        match cfg.goal {
            Goal::Region { region: g } => {
                let (gx, gy) = (self.x(g.x_min.max(r.x_min)), self.y(g.y_max.min(r.y_max)));
                let (gw, gh) = (self.x(g.x_max.min(r.x_max)) - gx, self.y(g.y_min.max(r.y_min)) - gy);
                ctx.stroke_rect(gx, gy, gw, gh);
                if o.labels {
                    let fp = self.font_px;
                    self.text(
                        "goal",
                        gx + 6.0,
                        gy.max(self.pad) + 1.4 * fp,
                        &self.font(true),
                        "#1e7b34",
                        "left",
                    );
                }
            }
            Goal::LeaveCircle { radius, .. } => {
                let c = cfg.circle_centre();
                ctx.begin_path();
                let _ = ctx.arc(self.x(c.x), self.y(c.y), radius * self.scale, 0.0, std::f64::consts::TAU);
                ctx.stroke();
                if o.labels {
                    let (cx, cy) = (self.x(c.x), self.y(c.y - radius));
                    let fp = self.font_px;
                    self.text("push one box out", cx, cy + 1.3 * fp, &self.font(true), "#1e7b34", "center");
                }
            }
        }
        let _ = ctx.set_line_dash(&js_sys::Array::new());
    }

    fn draw_ghosts(&self) {
        let ctx = &self.ctx;
        ctx.set_line_width(1.5);
        ctx.set_stroke_style_str("rgba(29, 35, 48, 0.28)");
        for path in &self.ghosts {
            self.stroke_polyline(path);
        }
    }

    /// Strokes a path of world points in the current style.
    fn stroke_polyline(&self, path: &[[f32; 2]]) {
        let ctx = &self.ctx;
        ctx.begin_path();
        for (i, p) in path.iter().enumerate() {
            let (x, y) = (self.x(p[0] as f64), self.y(p[1] as f64));
            if i == 0 {
                ctx.move_to(x, y);
            } else {
                ctx.line_to(x, y);
            }
        }
        ctx.stroke();
    }

    fn draw_paths(&self, env: &JsEnv, cfg: &TaskConfig) {
        let ctx = &self.ctx;
        let rec = env.env.recorder();
        ctx.set_line_width(2.0);
        let _ = ctx.set_line_dash(&js_sys::Array::of2(&4.0.into(), &3.0.into()));
        ctx.set_stroke_style_str("#7a7f8a");
        self.stroke_polyline(&rec.robot_path);
        let _ = ctx.set_line_dash(&js_sys::Array::new());
        ctx.set_line_width(3.0);
        for path in &rec.box_paths {
            for seg in path.windows(2) {
                let mid_y = 0.5 * (seg[0][1] + seg[1][1]) as f64;
                let mu = if mid_y < cfg.floor.split_y { cfg.floor.mu_below } else { cfg.floor.mu_above };
                ctx.set_stroke_style_str(path_colour(mu));
                ctx.begin_path();
                ctx.move_to(self.x(seg[0][0] as f64), self.y(seg[0][1] as f64));
                ctx.line_to(self.x(seg[1][0] as f64), self.y(seg[1][1] as f64));
                ctx.stroke();
            }
        }
    }

    fn draw_bodies(&self, world: &crate::sim::World, cfg: &TaskConfig, o: &RenderOptions) {
        let heaviest = cfg.boxes.iter().map(|b| b.mass).fold(0.0, f64::max);
        for (i, b) in cfg.boxes.iter().enumerate() {
            let (p, a) = world.box_pose(i);
            let fill = if cfg.boxes.len() > 1 && b.mass == heaviest { "#5a3f1e" } else { "#a87b45" };
            let label = o.labels.then(|| format!("{} kg", b.mass));
            self.rect((p.x, p.y, a), (b.size_x, b.size_y), fill, label.as_deref());
        }
        let ctx = &self.ctx;
        let (p, h) = world.robot_pose();
        let r = cfg.robot.radius * self.scale;
        let (x, y) = (self.x(p.x), self.y(p.y));
        ctx.set_fill_style_str("#34405e");
        ctx.begin_path();
        let _ = ctx.arc(x, y, r, 0.0, std::f64::consts::TAU);
        ctx.fill();
        ctx.set_line_width(3.0);
        ctx.set_stroke_style_str(o.accent.as_deref().unwrap_or("#ffffff"));
        ctx.stroke();
        ctx.set_stroke_style_str("#ffd34d");
        ctx.begin_path();
        ctx.move_to(x, y);
        ctx.line_to(x + libm::cos(h) * r, y - libm::sin(h) * r);
        ctx.stroke();
    }

    /// A rectangle of `size` (m) at `pose` (centre x, y and angle), filled and outlined, with an
    /// upright label.
    fn rect(&self, pose: (f64, f64, f64), size: (f64, f64), fill: &str, label: Option<&str>) {
        let ((cx, cy, angle), (sx, sy)) = (pose, size);
        let ctx = &self.ctx;
        let (w, h) = (sx * self.scale, sy * self.scale);
        ctx.save();
        let _ = ctx.translate(self.x(cx), self.y(cy));
        let _ = ctx.rotate(-angle);
        ctx.set_fill_style_str(fill);
        ctx.fill_rect(-w / 2.0, -h / 2.0, w, h);
        ctx.set_stroke_style_str("#1d2330");
        ctx.set_line_width(1.5);
        ctx.stroke_rect(-w / 2.0, -h / 2.0, w, h);
        if let Some(t) = label {
            let _ = ctx.rotate(angle);
            let fp = self.font_px - 1.0;
            self.ctx.set_font(&format!("bold {fp:.0}px system-ui, sans-serif"));
            // Dark outline, so that the mass reads on any fill.
            self.ctx.set_stroke_style_str("#1d2330");
            self.ctx.set_line_width(3.0);
            self.ctx.set_text_align("center");
            let _ = self.ctx.stroke_text(t, 0.0, 0.35 * fp);
            self.text(
                t,
                0.0,
                0.35 * fp,
                &format!("bold {fp:.0}px system-ui, sans-serif"),
                "#ffffff",
                "center",
            );
        }
        ctx.restore();
    }

    fn draw_legend(&self, cfg: &TaskConfig, top: f64) {
        let f = cfg.floor;
        let mut entries = vec![];
        let (lo, hi) =
            if f.mu_below <= f.mu_above { (f.mu_below, f.mu_above) } else { (f.mu_above, f.mu_below) };
        entries.push((band_colour(lo), format!("mu {lo}{}", if lo < hi { " (slippery)" } else { "" })));
        if hi != lo {
            entries.push((band_colour(hi), format!("mu {hi} (rough)")));
        }
        let ctx = &self.ctx;
        let mut x = self.pad;
        for (c, t) in entries {
            ctx.set_fill_style_str(&c);
            ctx.fill_rect(x, top, 16.0, 14.0);
            ctx.set_stroke_style_str("#555");
            ctx.set_line_width(1.0);
            ctx.stroke_rect(x, top, 16.0, 14.0);
            self.text(&t, x + 22.0, top + 12.0, &self.font(false), "#1d2330", "left");
            x += 34.0 + ctx.measure_text(&t).map_or(8.0 * t.len() as f64, |m| m.width());
        }
        ctx.set_stroke_style_str("#1f5fa8");
        ctx.set_line_width(3.0);
        ctx.begin_path();
        ctx.move_to(x, top + 7.0);
        ctx.line_to(x + 18.0, top + 7.0);
        ctx.stroke();
        ctx.set_stroke_style_str("#b03a2e");
        ctx.begin_path();
        ctx.move_to(x + 18.0, top + 7.0);
        ctx.line_to(x + 36.0, top + 7.0);
        ctx.stroke();
        self.text("box path (by band)", x + 42.0, top + 12.0, &self.font(false), "#1d2330", "left");
    }
}

/// Most ghost paths, and points per path.
const MAX_GHOSTS: u32 = 1000;
const MAX_GHOST_POINTS: u32 = 2000;

/// Reads ghost paths (an array of arrays of `[x, y]`), every length checked before it is read.
fn ghost_paths(v: &JsValue) -> Result<Vec<Vec<[f32; 2]>>, JsError> {
    let what = "ghost paths";
    let limits =
        || bad(what, format!("at most {MAX_GHOSTS} paths of at most {MAX_GHOST_POINTS} points [x, y]"));
    if !is_array(v) {
        return Err(bad(what, "must be an array of paths, each an array of [x, y]"));
    }
    let n = length_of(v, what)?;
    if n > MAX_GHOSTS {
        return Err(limits());
    }
    let mut out = Vec::with_capacity(n as usize);
    for i in 0..n {
        let path = get_index(v, i, what)?;
        if !is_array(&path) {
            return Err(bad(what, format!("[{i}] must be an array of [x, y]")));
        }
        let m = length_of(&path, what)?;
        if m > MAX_GHOST_POINTS {
            return Err(limits());
        }
        let mut pts = Vec::with_capacity(m as usize);
        for j in 0..m {
            let p = get_index(&path, j, what)?;
            let xy = if is_array(&p) && length_of(&p, what)? == 2 {
                (get_index(&p, 0, what)?.as_f64(), get_index(&p, 1, what)?.as_f64())
            } else {
                (None, None)
            };
            match xy {
                (Some(x), Some(y)) if x.is_finite() && y.is_finite() => pts.push([x as f32, y as f32]),
                _ => return Err(bad(what, format!("[{i}][{j}] must be [x, y], two finite numbers"))),
            }
        }
        out.push(pts);
    }
    Ok(out)
}
