//! The seed paper's Fig. 1: snapshots of the pipe side by side, each disk
//! drawn in a grey that encodes its activity (collisions during the last
//! millisecond): white for activity at or below 1, black at or above 300,
//! grey in between (docs/model.md section 5).
//!
//! Grey between the two ends is interpolated either logarithmically,
//! `t = ln(A / 1) / ln(300 / 1)` (the default: activity spans more than two
//! decades, and a linear scale would paint every disk below ~30 collisions
//! almost white), or linearly, `t = (A - 1) / (300 - 1)`; the grey level is
//! `255 (1 - t)`. Disks get a thin dark outline so white disks show on the
//! light grey background; the two side walls are black lines; the time is written
//! under each panel. All panels share one vertical range (the lab frame), so
//! the fall of the packing shows from panel to panel. The immobile wall
//! disks of rough walls ([`render_fig1_with_wall_disks`]) are drawn in
//! brown with a black outline, in every panel (they do not move), clipped
//! to the pipe: the half behind a wall line is hidden by the wall.
//!
//! Under the panels: the activity bar (the grey of each activity, with
//! ticks and its name) and a length scale bar ([`scale_bar_mm`]). Drawn
//! with `plotters`' bitmap backend, supersampled ([`super::chart`]): the
//! disks are anti-aliased by the averaging.

use super::chart::{self, Axis};
use super::{Canvas, Rgb, BLACK, WHITE};
use crate::observables::Pipe;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use scene::{Snapshot, WallDisk};
use serde::{Deserialize, Serialize};

/// How activity between the white and the black end is mapped to grey.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GreyScale {
    /// Logarithmic in activity (default).
    #[default]
    Log,
    /// Linear in activity.
    Linear,
}

crate::params::keyword_enum!(GreyScale { Log => "log", Linear => "linear" });

impl Serialize for GreyScale {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for GreyScale {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse()
            .map_err(|e: String| serde::de::Error::custom(format!("grey = '{s}': expected {e}")))
    }
}

/// The activity-to-grey map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivityScale {
    /// Interpolation between the ends.
    pub kind: GreyScale,
    /// Activity at or below which a disk is white (paper: 1).
    pub white_at: f64,
    /// Activity at or above which a disk is black (paper: 300).
    pub black_at: f64,
}

impl Default for ActivityScale {
    fn default() -> Self {
        Self {
            kind: GreyScale::Log,
            white_at: 1.0,
            black_at: 300.0,
        }
    }
}

impl ActivityScale {
    /// Grey level (0 black, 255 white) for activity `a`.
    pub fn grey(&self, a: f64) -> u8 {
        if a <= self.white_at {
            return 255;
        }
        if a >= self.black_at {
            return 0;
        }
        let t = match self.kind {
            GreyScale::Log => (a / self.white_at).ln() / (self.black_at / self.white_at).ln(),
            GreyScale::Linear => (a - self.white_at) / (self.black_at - self.white_at),
        };
        (255.0 * (1.0 - t)).round().clamp(0.0, 255.0) as u8
    }
}

/// One panel: a snapshot, the activity of each disk by scene id, and the
/// label written under it.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// The disks.
    pub snap: &'a Snapshot,
    /// Activity by scene id.
    pub activity: &'a [u32],
    /// Text under the panel, e.g. "5 ms".
    pub label: String,
}

/// Page layout of the figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fig1Layout {
    /// Pixels per metre.
    pub px_per_m: f64,
    /// Bottom of the drawn range, m.
    pub y_lo: f64,
    /// Top of the drawn range, m.
    pub y_hi: f64,
}

const MARGIN: i64 = 14;
const GAP: i64 = 24;
const LABEL_H: i64 = 30;
const LEGEND_H: i64 = 64;
const BACKGROUND: Rgb = [214, 214, 214];
const OUTLINE: Rgb = [70, 70, 70];
/// Fill of the wall disks of rough walls: a colour no activity grey has.
pub const WALL_DISK: Rgb = [150, 105, 60];
/// Length of the activity bar, pixels.
const BAR_W: i64 = 240;
/// Height of the activity bar and thickness of the scale bar, pixels.
const BAR_H: i64 = 12;
const SCALE_BAR_H: i64 = 5;

/// The length of the scale bar, mm: the longest of 1, 2, 5, 10, 20, 50 mm
/// within half the pipe width `width` (m), so it reads against a panel.
pub fn scale_bar_mm(width: f64) -> f64 {
    let half = 0.5 * width * 1e3;
    [50.0, 20.0, 10.0, 5.0, 2.0, 1.0]
        .into_iter()
        .find(|&l| l <= half)
        .unwrap_or(1.0)
}

/// Draws the panels side by side (flat walls: no wall disks).
pub fn render_fig1(
    panels: &[Panel<'_>],
    pipe: &Pipe,
    layout: &Fig1Layout,
    scale: &ActivityScale,
) -> Canvas {
    render_fig1_with_wall_disks(panels, pipe, &[], layout, scale)
}

/// Pixel layout: panel width and height, image width and height.
fn geometry(n: usize, pipe: &Pipe, layout: &Fig1Layout) -> (i64, i64, i64, i64) {
    let pw = (pipe.width() * layout.px_per_m).round() as i64;
    let ph = ((layout.y_hi - layout.y_lo) * layout.px_per_m).round() as i64;
    let n = n as i64;
    let scale_px = (scale_bar_mm(pipe.width()) * 1e-3 * layout.px_per_m).round() as i64;
    let legend_min = 2 * MARGIN + 90 + BAR_W + 40 + scale_px.max(60);
    let width = (2 * MARGIN + n * pw + (n - 1).max(0) * GAP).max(legend_min);
    let height = 2 * MARGIN + ph + LABEL_H + LEGEND_H;
    (pw, ph, width, height)
}

/// Draws the panels side by side, with the immobile `wall_disks` of rough
/// walls in every panel (module docs).
pub fn render_fig1_with_wall_disks(
    panels: &[Panel<'_>],
    pipe: &Pipe,
    wall_disks: &[WallDisk],
    layout: &Fig1Layout,
    scale: &ActivityScale,
) -> Canvas {
    let (_, _, width, height) = geometry(panels.len(), pipe, layout);
    let (w, h) = (width as usize, height as usize);
    let draw = |a: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>, s: f64| {
        draw(a, panels, pipe, wall_disks, layout, scale, s)
    };
    match chart::rgb_image(w as u32, h as u32, draw) {
        Ok(rgb) => Canvas::from_rgb(w, h, rgb),
        // Drawing into memory fails only on a plotters defect.
        Err(_) => Canvas::new(w, h, WHITE),
    }
}

fn colour(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// What every drawing step of the figure needs: the drawing area, the
/// supersampling factor `s` and the pixel layout.
struct Sheet<'r, 'a, DB: DrawingBackend> {
    root: &'r DrawingArea<DB, plotters::coord::Shift>,
    s: f64,
    panels: &'r [Panel<'a>],
    pipe: &'r Pipe,
    layout: &'r Fig1Layout,
    scale: &'r ActivityScale,
    /// Panel width and height, image width and height (layout pixels).
    pw: i64,
    ph: i64,
    width: i64,
    height: i64,
}

type Drawn = Result<(), String>;

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

impl<DB: DrawingBackend> Sheet<'_, '_, DB> {
    /// A layout length in supersampled pixels.
    fn p(&self, v: i64) -> i32 {
        (v as f64 * self.s).round() as i32
    }

    fn pf(&self, v: f64) -> i32 {
        (v * self.s).round() as i32
    }

    /// A filled rectangle. (The bitmap backend fills a rectangle's pixels
    /// from the upper-left corner up to, not including, the lower-right
    /// one.)
    fn rect(&self, x0: i64, y0: i64, w: i64, h: i64, c: Rgb) -> Drawn {
        let r = Rectangle::new(
            [(self.p(x0), self.p(y0)), (self.p(x0 + w), self.p(y0 + h))],
            colour(c).filled(),
        );
        self.root.draw(&r).map_err(err)
    }

    /// A disk with an outline: the outline colour's disk under the fill's.
    fn disk(&self, cx: f64, cy: f64, r: f64, fill: Rgb, outline: Rgb, ow: f64) -> Drawn {
        let c = (self.pf(cx), self.pf(cy));
        let under = Circle::new(c, self.pf(r).max(1), colour(outline).filled());
        self.root.draw(&under).map_err(err)?;
        let over = Circle::new(c, self.pf(r - ow).max(0), colour(fill).filled());
        self.root.draw(&over).map_err(err)
    }

    fn text(&self, t: String, at: (i32, i32), style: &TextStyle<'_>) -> Drawn {
        self.root
            .draw(&Text::new(t, at, style.clone()))
            .map_err(err)
    }

    fn panel_x0(&self, k: usize) -> i64 {
        MARGIN + k as i64 * (self.pw + GAP)
    }

    /// Each panel's background, wall disks and disks.
    fn panels(&self, wall_disks: &[WallDisk]) -> Drawn {
        let (y0, layout) = (MARGIN, self.layout);
        let outline_w = 0.6_f64.max(0.06 * layout.px_per_m * 1e-3);
        for (k, panel) in self.panels.iter().enumerate() {
            let x0 = self.panel_x0(k);
            self.rect(x0, y0, self.pw, self.ph, BACKGROUND)?;
            let to_px = |x: f64, y: f64| {
                (
                    x0 as f64 + (x - self.pipe.x_left) * layout.px_per_m,
                    y0 as f64 + (layout.y_hi - y) * layout.px_per_m,
                )
            };
            let visible = |cy: f64, r: f64| cy + r >= y0 as f64 && cy - r <= (y0 + self.ph) as f64;
            for wd in wall_disks {
                let r = wd.radius() * layout.px_per_m;
                let (cx, cy) = to_px(wd.pos.x, wd.pos.y);
                if visible(cy, r) {
                    self.disk(cx, cy, r, WALL_DISK, BLACK, outline_w)?;
                }
            }
            for i in 0..panel.snap.len() {
                let q = panel.snap.pos[i];
                let r = panel.snap.radius[i] * layout.px_per_m;
                let (cx, cy) = to_px(q.x, q.y);
                if !visible(cy, r) {
                    continue;
                }
                let a = panel.activity.get(panel.snap.id[i]).copied().unwrap_or(0) as f64;
                let g = self.scale.grey(a);
                self.disk(cx, cy, r, [g, g, g], OUTLINE, outline_w)?;
            }
        }
        Ok(())
    }

    /// Clears what spilled outside the panels (wall disks reach beyond the
    /// wall lines), then draws the walls and the labels.
    fn walls_and_labels(&self) -> Drawn {
        let (y0, pw, ph, width, height) = (MARGIN, self.pw, self.ph, self.width, self.height);
        let n = self.panels.len() as i64;
        self.rect(0, 0, width, y0, WHITE)?;
        self.rect(0, y0 + ph, width, height - y0 - ph, WHITE)?;
        self.rect(0, 0, MARGIN, height, WHITE)?;
        for k in 0..n {
            let x1 = MARGIN + k * (pw + GAP) + pw;
            let gap = if k + 1 < n { GAP } else { width - x1 };
            self.rect(x1, 0, gap, height, WHITE)?;
        }
        let label =
            chart::font(chart::LABEL_SIZE + 3.0, self.s).pos(Pos::new(HPos::Center, VPos::Top));
        for (k, panel) in self.panels.iter().enumerate() {
            let x0 = self.panel_x0(k);
            self.rect(x0 - 2, y0, 2, ph, BLACK)?;
            self.rect(x0 + pw, y0, 2, ph, BLACK)?;
            let at = (self.p(x0 + pw / 2), self.p(y0 + ph + 7));
            self.text(panel.label.clone(), at, &label)?;
        }
        Ok(())
    }

    /// The activity bar's axis: 1, 3, 10, 30, ... within the ends and the
    /// black end on a log scale, five linear ticks otherwise.
    fn bar_axis(&self) -> Axis {
        let scale = self.scale;
        if scale.kind != GreyScale::Log {
            return Axis::linear(scale.white_at, scale.black_at, 5);
        }
        let mut a = Axis::log(scale.white_at, scale.black_at);
        let (lo, hi) = (scale.white_at, scale.black_at);
        let mut ticks: Vec<f64> = (-3..=6)
            .flat_map(|e| [format!("1e{e}"), format!("3e{e}")])
            .filter_map(|t| t.parse::<f64>().ok())
            .filter(|&v| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9))
            .collect();
        if ticks.last().is_some_and(|&v| v < hi * (1.0 - 1e-9)) {
            ticks.push(hi);
        }
        a.labels = chart::log_tick_labels(&ticks);
        a.ticks = ticks;
        a
    }

    /// The activity bar: the grey of each activity from the white to the
    /// black end, ticks under it, its name on the left.
    fn activity_bar(&self, lx: i64, ly: i64) -> Drawn {
        let log = self.scale.kind == GreyScale::Log;
        let bar_axis = self.bar_axis();
        let (b0, b1) = bar_axis.range;
        let to_u = |v: f64| bar_axis.map(v).map(|m| (m - b0) / (b1 - b0));
        let steps = 4 * BAR_W;
        for u in 0..steps {
            let t = (u as f64 + 0.5) / steps as f64;
            let a = if log {
                10f64.powf(b0 + t * (b1 - b0))
            } else {
                b0 + t * (b1 - b0)
            };
            let g = self.scale.grey(a);
            let xa = (lx as f64 + u as f64 * BAR_W as f64 / steps as f64) * self.s;
            let xb = (lx as f64 + (u + 1) as f64 * BAR_W as f64 / steps as f64) * self.s;
            let strip = Rectangle::new(
                [
                    (xa.round() as i32, self.p(ly)),
                    (xb.round() as i32, self.p(ly + BAR_H)),
                ],
                colour([g, g, g]).filled(),
            );
            self.root.draw(&strip).map_err(err)?;
        }
        let ink = chart::INK.stroke_width(self.p(1).max(1) as u32);
        let frame = Rectangle::new(
            [
                (self.p(lx), self.p(ly)),
                (self.p(lx + BAR_W), self.p(ly + BAR_H)),
            ],
            ink,
        );
        self.root.draw(&frame).map_err(err)?;
        let tick_font = self.tick_font();
        for (v, l) in bar_axis.ticks.iter().zip(&bar_axis.labels) {
            let Some(u) = to_u(*v) else { continue };
            let x = lx as f64 + u * BAR_W as f64;
            let tick = PathElement::new(
                vec![
                    (self.pf(x), self.p(ly + BAR_H)),
                    (self.pf(x), self.p(ly + BAR_H + 4)),
                ],
                ink,
            );
            self.root.draw(&tick).map_err(err)?;
            self.text(l.clone(), (self.pf(x), self.p(ly + BAR_H + 6)), &tick_font)?;
        }
        let name = chart::font(chart::TICK_SIZE, self.s).pos(Pos::new(HPos::Left, VPos::Center));
        let mid = self.p(ly + BAR_H / 2);
        self.text("activity".into(), (self.p(MARGIN), mid), &name)?;
        let what = format!("collisions in the last ms ({} scale)", self.scale.kind);
        self.text(what, (self.p(lx), self.p(ly - 10)), &name)
    }

    fn tick_font(&self) -> TextStyle<'static> {
        chart::font(chart::TICK_SIZE, self.s).pos(Pos::new(HPos::Center, VPos::Top))
    }

    /// The length scale bar, right-aligned under the last panel, beside
    /// the activity bar at height `ly`.
    fn scale_bar(&self, ly: i64) -> Drawn {
        let len_mm = scale_bar_mm(self.pipe.width());
        let len = (len_mm * 1e-3 * self.layout.px_per_m).round() as i64;
        let sx = self.width - MARGIN - len;
        let sy = ly + BAR_H / 2 - SCALE_BAR_H / 2;
        self.rect(sx, sy, len, SCALE_BAR_H, BLACK)?;
        let at = (self.p(sx + len / 2), self.p(sy + SCALE_BAR_H + 4));
        self.text(format!("{len_mm} mm"), at, &self.tick_font())
    }
}

#[allow(clippy::too_many_arguments)]
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    panels: &[Panel<'_>],
    pipe: &Pipe,
    wall_disks: &[WallDisk],
    layout: &Fig1Layout,
    scale: &ActivityScale,
    s: f64,
) -> Result<(), String> {
    let (pw, ph, width, height) = geometry(panels.len(), pipe, layout);
    let sheet = Sheet {
        root,
        s,
        panels,
        pipe,
        layout,
        scale,
        pw,
        ph,
        width,
        height,
    };
    root.fill(&colour(WHITE)).map_err(err)?;
    sheet.panels(wall_disks)?;
    sheet.walls_and_labels()?;
    let ly = height - LEGEND_H + 18;
    sheet.activity_bar(MARGIN + 90, ly)?;
    sheet.scale_bar(ly)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::Vec2;

    #[test]
    fn grey_scale_ends_and_middle() {
        let log = ActivityScale::default();
        assert_eq!(log.grey(0.0), 255);
        assert_eq!(log.grey(1.0), 255);
        assert_eq!(log.grey(300.0), 0);
        assert_eq!(log.grey(1000.0), 0);
        // sqrt(300) is half-way on the log scale: 255 / 2 rounds to 128.
        assert_eq!(log.grey(300f64.sqrt()), 128);
        let lin = ActivityScale {
            kind: GreyScale::Linear,
            ..log
        };
        assert_eq!(lin.grey(150.5), 128);
        // 17 collisions: nearly white on the linear scale, mid-grey on the log one.
        assert!(lin.grey(17.0) > 240 && log.grey(17.0) < 130);
    }

    #[test]
    fn grey_scale_parses() {
        assert_eq!("log".parse::<GreyScale>(), Ok(GreyScale::Log));
        assert_eq!("linear".parse::<GreyScale>(), Ok(GreyScale::Linear));
        assert!("cubic".parse::<GreyScale>().is_err());
        assert_eq!(GreyScale::Linear.to_string(), "linear");
    }

    #[test]
    fn panels_show_active_disks_black_and_idle_ones_white() {
        // Two disks of radius 1 mm in a 10 mm pipe, drawn at 10 px/mm: disk 0
        // at activity 500 (black), disk 1 at 0 (white).
        let snap = Snapshot {
            time: 0.0,
            id: vec![0, 1],
            pos: vec![Vec2::new(3e-3, 5e-3), Vec2::new(7e-3, 5e-3)],
            vel: vec![Vec2::ZERO; 2],
            spin: vec![0.0; 2],
            radius: vec![1e-3; 2],
            mass: vec![1.0; 2],
        };
        let act = [500, 0];
        let panels = [
            Panel {
                snap: &snap,
                activity: &act,
                label: "5 ms".into(),
            },
            Panel {
                snap: &snap,
                activity: &act,
                label: "15 ms".into(),
            },
        ];
        let layout = Fig1Layout {
            px_per_m: 1e4,
            y_lo: 0.0,
            y_hi: 10e-3,
        };
        let c = render_fig1(
            &panels,
            &Pipe::new(0.0, 10e-3),
            &layout,
            &ActivityScale::default(),
        );
        // Panel 0 spans x in [14, 114), y in [14, 114); disk centres at
        // (44, 64) and (84, 64); panel 1 starts at 14 + 100 + 24 = 138.
        assert_eq!(c.get(44, 64), Some(BLACK));
        assert_eq!(c.get(84, 64), Some(WHITE));
        assert_eq!(c.get(138 + 30, 64), Some(BLACK));
        assert_eq!(c.get(60, 30), Some(BACKGROUND));
        // Label text under panel 0 has dark pixels.
        assert!((114..144).any(|y| (30..100).any(|x| c.get(x, y) == Some(BLACK))));
    }

    #[test]
    fn fig1_has_a_length_scale_bar() {
        // The 20.2 mm pipe of the paper gets a 10 mm bar, a 10 mm pipe 5 mm.
        assert_eq!(scale_bar_mm(20.2e-3), 10.0);
        assert_eq!(scale_bar_mm(10e-3), 5.0);
        assert_eq!(scale_bar_mm(1e-3), 1.0);
        let snap = Snapshot {
            time: 0.0,
            id: vec![0],
            pos: vec![Vec2::new(5e-3, 5e-3)],
            vel: vec![Vec2::ZERO],
            spin: vec![0.0],
            radius: vec![1e-3],
            mass: vec![1.0],
        };
        let act = [0];
        let panel = Panel {
            snap: &snap,
            activity: &act,
            label: "0 ms".into(),
        };
        let layout = Fig1Layout {
            px_per_m: 1e4,
            y_lo: 0.0,
            y_hi: 10e-3,
        };
        let pipe = Pipe::new(0.0, 10e-3);
        let c = render_fig1(&[panel], &pipe, &layout, &ActivityScale::default());
        // The bar: 5 mm at 10 px/mm, black, in the legend row at the right
        // edge (inside the margin); the longest black run of its middle row
        // is exactly 50 px (the bar is a whole-pixel rectangle).
        let (_, _, width, height) = geometry(1, &pipe, &layout);
        let row = (height - LEGEND_H + 18 + BAR_H / 2) as usize;
        let (mut best, mut run, mut end) = (0, 0, 0);
        for x in 0..c.width() {
            if c.get(x, row) == Some(BLACK) {
                run += 1;
                if run > best {
                    (best, end) = (run, x);
                }
            } else {
                run = 0;
            }
        }
        assert_eq!(best, 50);
        assert_eq!(end as i64, width - MARGIN - 1);
    }

    #[test]
    fn wall_disks_are_drawn_inside_the_pipe_only() {
        // One wall disk of radius 1 mm centred on the left wall line at
        // y = 5 mm, 10 px/mm: its inner half shows in brown in every panel,
        // its outer half is clipped (the margin left of the panel stays
        // white).
        let snap = Snapshot {
            time: 0.0,
            id: vec![0],
            pos: vec![Vec2::new(7e-3, 5e-3)],
            vel: vec![Vec2::ZERO],
            spin: vec![0.0],
            radius: vec![1e-3],
            mass: vec![1.0],
        };
        let act = [0];
        let panel = Panel {
            snap: &snap,
            activity: &act,
            label: "5 ms".into(),
        };
        let layout = Fig1Layout {
            px_per_m: 1e4,
            y_lo: 0.0,
            y_hi: 10e-3,
        };
        let wd = [WallDisk::new(Vec2::new(0.0, 5e-3), 1e-3, 0)];
        let c = render_fig1_with_wall_disks(
            &[panel.clone(), panel],
            &Pipe::new(0.0, 10e-3),
            &wd,
            &layout,
            &ActivityScale::default(),
        );
        // Panel 0: wall line at x = 14, disk centre row y = 14 + 50 = 64;
        // 5 px inside the pipe is wall disk, 5 px outside is the margin.
        assert_eq!(c.get(19, 64), Some(WALL_DISK));
        assert_eq!(c.get(138 + 5, 64), Some(WALL_DISK));
        assert_eq!(c.get(8, 64), Some(WHITE));
        // Far from it, the background; the moving disk stays white.
        assert_eq!(c.get(19, 30), Some(BACKGROUND));
        assert_eq!(c.get(84, 64), Some(WHITE));
        // Without wall disks the same spot is background.
        let plain = render_fig1(
            &[Panel {
                snap: &snap,
                activity: &act,
                label: "5 ms".into(),
            }],
            &Pipe::new(0.0, 10e-3),
            &layout,
            &ActivityScale::default(),
        );
        assert_eq!(plain.get(19, 64), Some(BACKGROUND));
    }
}
