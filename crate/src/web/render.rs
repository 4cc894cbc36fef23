//! `Renderer` in JS: the scene drawn in Rust, straight from an env's state onto a 2D canvas (an
//! `HTMLCanvasElement`, or an `OffscreenCanvas` in a worker), with no per-frame serialisation: to
//! scale, the floor's own slippery and rough band (colours from [`crate::palette`], with a legend
//! that a page may also draw itself, `legend`), the goal, obstacles, the robot's and the boxes'
//! paths (each box segment coloured by the band under it), the boxes with their masses and the
//! robot with its heading; sharp at any devicePixelRatio. Labels are placed where they overlap
//! nothing and stay on the canvas (a mass too wide for its box goes beside it). It also maps canvas
//! points back to the floor, so that a page can let people drag the robot, the boxes and the goal.

use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, OffscreenCanvas};

use crate::palette::{self, css, Band};
use crate::sim::Rect;
use crate::task::{Goal, TaskConfig};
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

/// One entry of the legend (`legend`): a swatch of `colour` drawn as a `fill`, a `line`, a
/// `dash`ed line or a `faint` line, and its text.
#[derive(Serialize)]
struct LegendEntry {
    kind: &'static str,
    colour: String,
    label: String,
}

/// A label's box on the canvas (CSS pixels, top-left corner and size).
#[derive(Clone, Copy)]
struct Boxed {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
}

impl Boxed {
    fn overlaps(&self, o: &Boxed) -> bool {
        self.x < o.x + o.w && o.x < self.x + self.w && self.y < o.y + o.h && o.y < self.y + self.h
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
        let entries = if o.legend { self.legend_entries(cfg) } else { vec![] };
        let legend_rows = self.legend_layout(&entries).last().map_or(0.0, |p| p.1 + 1.0);
        let legend_h = legend_rows * 1.6 * self.font_px + if o.legend { 0.4 * self.font_px } else { 0.0 };
        self.pad = 8.0;
        let s = ((w - 2.0 * self.pad) / (room.x_max - room.x_min))
            .min((h - 2.0 * self.pad - legend_h) / (room.y_max - room.y_min))
            .max(1e-3);
        self.scale = s;
        self.room = room;
        // Labels are placed clear of each other, of the boxes and of the robot; the title's place
        // is taken first, and it is drawn last, over the floor.
        let mut taken = vec![];
        let bold = self.font(true);
        let title = o.title.as_ref().and_then(|t| {
            let t = self.fitted(t, w - 2.0 * self.pad - 8.0, &bold);
            self.place(&t, &bold, &[(self.pad + 4.0, self.pad + 2.0)], &mut taken, &[]).map(|b| (t, b))
        });
        self.draw_floor(cfg);
        self.draw_ghosts();
        let mut bodies = vec![];
        if let Some(world) = env.env.world() {
            if o.paths {
                self.draw_paths(env, cfg);
            }
            bodies = self.draw_bodies(world, cfg, &o);
            if o.labels {
                self.label_boxes(world, cfg, &bodies, &mut taken);
            }
        }
        if o.labels {
            self.label_floor(cfg, &mut taken, &bodies);
        }
        if let Some((t, b)) = title {
            self.label(&t, b, &bold, &css(palette::INK));
        }
        if o.legend {
            self.draw_legend(&entries, h - legend_h + 4.0);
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

    /// The legend of an env's scene, for a page to draw beside the canvas: `[{ kind: "fill" |
    /// "line" | "dash" | "faint", colour, label }]` (the floor's bands with their mu, the box path
    /// on each, the goal, and the faint paths of other episodes when some are set).
    #[wasm_bindgen(
        unchecked_return_type = "{ kind: 'fill' | 'line' | 'dash' | 'faint'; colour: string; label: string }[]"
    )]
    pub fn legend(&self, env: &JsEnv) -> Result<JsValue, JsError> {
        to_js(&self.legend_entries(env.env.config()))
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

    /// The floor's bands as the legend names them: (band, mu) below and above the split.
    fn bands(cfg: &TaskConfig) -> [(Band, f64); 2] {
        let f = cfg.floor;
        [
            (Band::of(f.mu_below, f.mu_below, f.mu_above), f.mu_below),
            (Band::of(f.mu_above, f.mu_below, f.mu_above), f.mu_above),
        ]
    }

    fn legend_entries(&self, cfg: &TaskConfig) -> Vec<LegendEntry> {
        let entry = |kind, colour, label: String| LegendEntry { kind, colour, label };
        let mut out = vec![];
        let [below, above] = Self::bands(cfg);
        if below.0 == Band::Even {
            out.push(entry("fill", css(Band::Even.fill()), format!("floor, mu {}", below.1)));
            out.push(entry("line", css(Band::Even.path()), "box path".into()));
        } else {
            let (slippery, rough) = if below.0 == Band::Slippery { (below, above) } else { (above, below) };
            out.push(entry("fill", css(Band::Slippery.fill()), format!("slippery band, mu {}", slippery.1)));
            out.push(entry("fill", css(Band::Rough.fill()), format!("rough band, mu {}", rough.1)));
            out.push(entry("line", css(Band::Slippery.path()), "box path on the slippery band".into()));
            out.push(entry("line", css(Band::Rough.path()), "box path on the rough band".into()));
        }
        out.push(entry("dash", css(palette::ROBOT_PATH), "robot path".into()));
        let goal = match cfg.goal {
            Goal::Region { .. } => "goal",
            Goal::LeaveCircle { .. } => "goal: push one box out of the circle",
        };
        out.push(entry("dash", css(palette::GOAL), goal.into()));
        if !self.ghosts.is_empty() {
            out.push(entry("faint", ghost_colour(), "faint: the box in other episodes".into()));
        }
        out
    }

    /// `t`, cut with an ellipsis to at most `max` pixels wide in `font`.
    fn fitted(&self, t: &str, max: f64, font: &str) -> String {
        self.ctx.set_font(font);
        let width = |s: &str| self.ctx.measure_text(s).map_or(7.0 * s.len() as f64, |m| m.width());
        if width(t) <= max {
            return t.to_string();
        }
        let mut chars: Vec<char> = t.chars().collect();
        while !chars.is_empty() && width(&format!("{}\u{2026}", chars.iter().collect::<String>())) > max {
            chars.pop();
        }
        format!("{}\u{2026}", chars.iter().collect::<String>())
    }

    /// The box a label of `t` in `font` takes (with a pixel of margin round the glyphs).
    fn measure(&self, t: &str, font: &str) -> (f64, f64) {
        self.ctx.set_font(font);
        let w = self.ctx.measure_text(t).map_or(7.0 * t.len() as f64, |m| m.width());
        (w + 4.0, 1.3 * self.font_px)
    }

    /// The first of `candidates` (top-left corners) where a label of `t` lies on the canvas,
    /// clear of the labels `taken` and of `avoid`; it is then taken. None if there is no room.
    fn place(
        &self,
        t: &str,
        font: &str,
        candidates: &[(f64, f64)],
        taken: &mut Vec<Boxed>,
        avoid: &[Boxed],
    ) -> Option<Boxed> {
        let (w, h) = self.measure(t, font);
        let (cw, ch) = self.size;
        let b = candidates.iter().map(|&(x, y)| Boxed { x, y, w, h }).find(|b| {
            b.x >= 0.0
                && b.y >= 0.0
                && b.x + b.w <= cw
                && b.y + b.h <= ch
                && !taken.iter().chain(avoid).any(|o| o.overlaps(b))
        })?;
        taken.push(b);
        Some(b)
    }

    /// Draws a label in its box, dark on a light halo so that it reads on any floor.
    fn label(&self, t: &str, b: Boxed, font: &str, colour: &str) {
        let ctx = &self.ctx;
        ctx.set_font(font);
        ctx.set_text_align("left");
        let (x, y) = (b.x + 2.0, b.y + 0.98 * self.font_px);
        ctx.set_stroke_style_str("rgba(255, 255, 255, 0.85)");
        ctx.set_line_width(3.0);
        ctx.set_line_join("round");
        let _ = ctx.stroke_text(t, x, y);
        ctx.set_fill_style_str(colour);
        let _ = ctx.fill_text(t, x, y);
    }

    /// The canvas box of the room drawn: left, top, right, bottom.
    fn room_px(&self, cfg: &TaskConfig) -> (f64, f64, f64, f64) {
        let r = cfg.room;
        (self.x(r.x_min), self.y(r.y_max), self.x(r.x_max), self.y(r.y_min))
    }

    fn draw_floor(&self, cfg: &TaskConfig) {
        let ctx = &self.ctx;
        let f = cfg.floor;
        let (x0, y0, x1, y1) = self.room_px(cfg);
        let split = self.y(f.split_y.clamp(cfg.room.y_min, cfg.room.y_max));
        let [below, above] = Self::bands(cfg);
        if below.0 == Band::Even {
            // One fill, so that no seam shows where the bands would meet.
            ctx.set_fill_style_str(&css(Band::Even.fill()));
            ctx.fill_rect(x0, y0, x1 - x0, y1 - y0);
        } else {
            ctx.set_fill_style_str(&css(above.0.fill()));
            ctx.fill_rect(x0, y0, x1 - x0, split - y0);
            ctx.set_fill_style_str(&css(below.0.fill()));
            ctx.fill_rect(x0, split, x1 - x0, y1 - split);
        }
        ctx.set_stroke_style_str(&css(palette::WALL));
        ctx.set_line_width(3.0);
        ctx.stroke_rect(x0, y0, x1 - x0, y1 - y0);
        for ob in &cfg.obstacles {
            self.rect((ob.pose.x, ob.pose.y, ob.pose.angle), (ob.size_x, ob.size_y), &css(palette::OBSTACLE));
        }
        // The goal.
        let _ = ctx.set_line_dash(&js_sys::Array::of2(&6.0.into(), &4.0.into()));
        ctx.set_stroke_style_str(&css(palette::GOAL));
        ctx.set_line_width(2.0);
        match cfg.goal {
            Goal::Region { .. } => {
                let g = self.goal_px(cfg);
                ctx.stroke_rect(g.x, g.y, g.w, g.h);
            }
            Goal::LeaveCircle { radius, .. } => {
                let c = cfg.circle_centre();
                ctx.begin_path();
                let _ = ctx.arc(self.x(c.x), self.y(c.y), radius * self.scale, 0.0, std::f64::consts::TAU);
                ctx.stroke();
            }
        }
        let _ = ctx.set_line_dash(&js_sys::Array::new());
    }

    /// The goal region's box on the canvas, clipped to the room.
    fn goal_px(&self, cfg: &TaskConfig) -> Boxed {
        let r = cfg.room;
        let Goal::Region { region: g } = cfg.goal else { return Boxed { x: 0.0, y: 0.0, w: 0.0, h: 0.0 } };
        let (gx, gy) = (self.x(g.x_min.max(r.x_min)), self.y(g.y_max.min(r.y_max)));
        Boxed { x: gx, y: gy, w: self.x(g.x_max.min(r.x_max)) - gx, h: self.y(g.y_min.max(r.y_min)) - gy }
    }

    /// The mu of each band and the goal's name, each where it overlaps nothing (or left out: the
    /// legend names them too).
    fn label_floor(&self, cfg: &TaskConfig, taken: &mut Vec<Boxed>, bodies: &[Boxed]) {
        let (x0, y0, x1, y1) = self.room_px(cfg);
        let split = self.y(cfg.floor.split_y.clamp(cfg.room.y_min, cfg.room.y_max));
        let font = self.font(false);
        let ink = css(palette::INK);
        let m = 6.0;
        let [below, above] = Self::bands(cfg);
        let corners = |t: &str, top: f64, bottom: f64| {
            let (w, h) = self.measure(t, &font);
            vec![
                (x1 - m - w, top + 4.0),
                (x1 - m - w, bottom - 4.0 - h),
                (x0 + m, bottom - 4.0 - h),
                (x0 + m, top + 4.0),
                (0.5 * (x0 + x1 - w), bottom - 4.0 - h),
                (0.5 * (x0 + x1 - w), top + 4.0),
            ]
        };
        if below.0 == Band::Even {
            let t = format!("mu = {}", below.1);
            if let Some(b) = self.place(&t, &font, &corners(&t, y0, y1), taken, bodies) {
                self.label(&t, b, &font, &ink);
            }
        } else {
            for (band, top, bottom) in [(above, y0, split), (below, split, y1)] {
                let t = format!("mu = {}", band.1);
                if let Some(b) = self.place(&t, &font, &corners(&t, top, bottom), taken, bodies) {
                    self.label(&t, b, &font, &ink);
                }
            }
        }
        let bold = self.font(true);
        let goal = css(palette::GOAL);
        let (t, candidates) = match cfg.goal {
            Goal::Region { .. } => {
                let g = self.goal_px(cfg);
                let (w, h) = self.measure("goal", &bold);
                let right = g.x + g.w - m - w;
                let bottom = g.y + g.h - 4.0 - h;
                (
                    "goal",
                    vec![
                        (g.x + m, g.y + 4.0),
                        (g.x + m, bottom),
                        (right, bottom),
                        (right, g.y + 4.0),
                        (g.x - w - 4.0, g.y + 4.0),
                        (g.x + m, g.y + g.h + 4.0),
                    ],
                )
            }
            Goal::LeaveCircle { radius, .. } => {
                let t = "push one box out";
                let c = cfg.circle_centre();
                let (cx, top, bottom) = (self.x(c.x), self.y(c.y + radius), self.y(c.y - radius));
                let (w, h) = self.measure(t, &bold);
                (
                    t,
                    vec![
                        (cx - w / 2.0, bottom + 4.0),
                        (cx - w / 2.0, top - 4.0 - h),
                        (cx - w / 2.0, bottom - 4.0 - h),
                        (cx - w / 2.0, top + 4.0),
                    ],
                )
            }
        };
        if let Some(b) = self.place(t, &bold, &candidates, taken, bodies) {
            self.label(t, b, &bold, &goal);
        }
    }

    fn draw_ghosts(&self) {
        let ctx = &self.ctx;
        ctx.set_line_width(1.5);
        ctx.set_stroke_style_str(&ghost_colour());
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
        let f = cfg.floor;
        ctx.set_line_width(2.0);
        let _ = ctx.set_line_dash(&js_sys::Array::of2(&4.0.into(), &3.0.into()));
        ctx.set_stroke_style_str(&css(palette::ROBOT_PATH));
        self.stroke_polyline(&rec.robot_path);
        let _ = ctx.set_line_dash(&js_sys::Array::new());
        ctx.set_line_width(3.0);
        for path in &rec.box_paths {
            for seg in path.windows(2) {
                let mid_y = 0.5 * (seg[0][1] + seg[1][1]) as f64;
                let mu = if mid_y < f.split_y { f.mu_below } else { f.mu_above };
                ctx.set_stroke_style_str(&css(Band::of(mu, f.mu_below, f.mu_above).path()));
                ctx.begin_path();
                ctx.move_to(self.x(seg[0][0] as f64), self.y(seg[0][1] as f64));
                ctx.line_to(self.x(seg[1][0] as f64), self.y(seg[1][1] as f64));
                ctx.stroke();
            }
        }
    }

    /// Draws the boxes and the robot; returns their boxes on the canvas (the boxes', then the
    /// robot's), which labels keep clear of.
    fn draw_bodies(&self, world: &crate::sim::World, cfg: &TaskConfig, o: &RenderOptions) -> Vec<Boxed> {
        let heaviest = cfg.boxes.iter().map(|b| b.mass).fold(0.0, f64::max);
        let mut out = vec![];
        for (i, b) in cfg.boxes.iter().enumerate() {
            let (p, a) = world.box_pose(i);
            let fill =
                if cfg.boxes.len() > 1 && b.mass == heaviest { palette::HEAVY_BOX } else { palette::BOX };
            self.rect((p.x, p.y, a), (b.size_x, b.size_y), &css(fill));
            let (hw, hh) = self.turned_half(b.size_x, b.size_y, a);
            out.push(Boxed { x: self.x(p.x) - hw, y: self.y(p.y) - hh, w: 2.0 * hw, h: 2.0 * hh });
        }
        let ctx = &self.ctx;
        let (p, h) = world.robot_pose();
        let r = cfg.robot.radius * self.scale;
        let (x, y) = (self.x(p.x), self.y(p.y));
        ctx.set_fill_style_str(&css(palette::ROBOT));
        ctx.begin_path();
        let _ = ctx.arc(x, y, r, 0.0, std::f64::consts::TAU);
        ctx.fill();
        ctx.set_line_width(3.0);
        ctx.set_stroke_style_str(&o.accent.clone().unwrap_or_else(|| css(palette::ROBOT_RIM)));
        ctx.stroke();
        ctx.set_stroke_style_str(&css(palette::HEADING));
        ctx.begin_path();
        ctx.move_to(x, y);
        ctx.line_to(x + libm::cos(h) * r, y - libm::sin(h) * r);
        ctx.stroke();
        out.push(Boxed { x: x - r - 1.5, y: y - r - 1.5, w: 2.0 * r + 3.0, h: 2.0 * r + 3.0 });
        out
    }

    /// Half the width and height (px) of the upright box round a `sx` x `sy` m box turned by `a`.
    fn turned_half(&self, sx: f64, sy: f64, a: f64) -> (f64, f64) {
        let (c, s) = (libm::cos(a).abs(), libm::sin(a).abs());
        (0.5 * self.scale * (sx * c + sy * s), 0.5 * self.scale * (sx * s + sy * c))
    }

    /// Each box's mass: inside the box, white on dark, when it fits there upright; else beside
    /// the box, wherever it overlaps nothing.
    fn label_boxes(
        &self,
        world: &crate::sim::World,
        cfg: &TaskConfig,
        bodies: &[Boxed],
        taken: &mut Vec<Boxed>,
    ) {
        let font = format!("bold {:.0}px system-ui, sans-serif", self.font_px - 1.0);
        for (i, b) in cfg.boxes.iter().enumerate() {
            let t = format!("{} kg", b.mass);
            let (p, a) = world.box_pose(i);
            let (w, h) = self.measure(&t, &font);
            let (tw, th) = (w - 2.0, 0.9 * (self.font_px - 1.0));
            let (c, s) = (libm::cos(a).abs(), libm::sin(a).abs());
            let (bw, bh) = (b.size_x * self.scale, b.size_y * self.scale);
            let (cx, cy) = (self.x(p.x), self.y(p.y));
            if tw * c + th * s <= bw - 2.0 && tw * s + th * c <= bh - 2.0 {
                let ctx = &self.ctx;
                ctx.set_font(&font);
                ctx.set_text_align("center");
                ctx.set_stroke_style_str(&css(palette::INK));
                ctx.set_line_width(3.0);
                let y = cy + 0.35 * (self.font_px - 1.0);
                let _ = ctx.stroke_text(&t, cx, y);
                ctx.set_fill_style_str("#ffffff");
                let _ = ctx.fill_text(&t, cx, y);
                taken.push(Boxed { x: cx - w / 2.0, y: cy - h / 2.0, w, h });
                continue;
            }
            let o = bodies[i];
            let candidates = [
                (cx - w / 2.0, o.y - h - 1.0),
                (cx - w / 2.0, o.y + o.h + 1.0),
                (o.x + o.w + 2.0, cy - h / 2.0),
                (o.x - w - 2.0, cy - h / 2.0),
                (o.x + o.w + 2.0, o.y - h - 1.0),
                (o.x - w - 2.0, o.y - h - 1.0),
                (o.x + o.w + 2.0, o.y + o.h + 1.0),
                (o.x - w - 2.0, o.y + o.h + 1.0),
            ];
            if let Some(bx) = self.place(&t, &font, &candidates, taken, bodies) {
                self.label(&t, bx, &font, &css(palette::INK));
            }
        }
    }

    /// A rectangle of `size` (m) at `pose` (centre x, y and angle), filled and outlined.
    fn rect(&self, pose: (f64, f64, f64), size: (f64, f64), fill: &str) {
        let ((cx, cy, angle), (sx, sy)) = (pose, size);
        let ctx = &self.ctx;
        let (w, h) = (sx * self.scale, sy * self.scale);
        ctx.save();
        let _ = ctx.translate(self.x(cx), self.y(cy));
        let _ = ctx.rotate(-angle);
        ctx.set_fill_style_str(fill);
        ctx.fill_rect(-w / 2.0, -h / 2.0, w, h);
        ctx.set_stroke_style_str(&css(palette::INK));
        ctx.set_line_width(1.5);
        ctx.stroke_rect(-w / 2.0, -h / 2.0, w, h);
        ctx.restore();
    }

    /// Where each legend entry goes: its x (px) and its row, the rows as wide as the canvas.
    fn legend_layout(&self, entries: &[LegendEntry]) -> Vec<(f64, f64)> {
        self.ctx.set_font(&self.font(false));
        let (mut x, mut row) = (self.pad, 0.0);
        let mut out = vec![];
        for e in entries {
            let w = 34.0 + self.ctx.measure_text(&e.label).map_or(8.0 * e.label.len() as f64, |m| m.width());
            if x + w > self.size.0 && x > self.pad {
                x = self.pad;
                row += 1.0;
            }
            out.push((x, row));
            x += w;
        }
        out
    }

    /// The legend drawn on the canvas, in rows from `top`.
    fn draw_legend(&self, entries: &[LegendEntry], top: f64) {
        let ctx = &self.ctx;
        let font = self.font(false);
        for (e, (x, row)) in entries.iter().zip(self.legend_layout(entries)) {
            let top = top + row * 1.6 * self.font_px;
            match e.kind {
                "fill" => {
                    ctx.set_fill_style_str(&e.colour);
                    ctx.fill_rect(x, top, 16.0, 14.0);
                    ctx.set_stroke_style_str("#555");
                    ctx.set_line_width(1.0);
                    ctx.stroke_rect(x, top, 16.0, 14.0);
                }
                kind => {
                    if kind == "dash" {
                        let _ = ctx.set_line_dash(&js_sys::Array::of2(&4.0.into(), &3.0.into()));
                    }
                    ctx.set_stroke_style_str(&e.colour);
                    ctx.set_line_width(if kind == "faint" { 1.5 } else { 3.0 });
                    ctx.begin_path();
                    ctx.move_to(x, top + 7.0);
                    ctx.line_to(x + 16.0, top + 7.0);
                    ctx.stroke();
                    let _ = ctx.set_line_dash(&js_sys::Array::new());
                }
            }
            ctx.set_font(&font);
            ctx.set_text_align("left");
            ctx.set_fill_style_str(&css(palette::INK));
            let _ = ctx.fill_text(&e.label, x + 22.0, top + 12.0);
        }
    }
}

/// The faint colour of other episodes' box paths.
fn ghost_colour() -> String {
    let [r, g, b] = palette::GHOST;
    format!("rgba({r}, {g}, {b}, {})", palette::GHOST_ALPHA)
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
