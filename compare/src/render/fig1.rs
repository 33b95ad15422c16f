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

use super::{Canvas, Rgb, BLACK, WHITE};
use crate::observables::Pipe;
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
const LEGEND_H: i64 = 34;
const BACKGROUND: Rgb = [214, 214, 214];
const OUTLINE: Rgb = [70, 70, 70];
/// Fill of the wall disks of rough walls: a colour no activity grey has.
pub const WALL_DISK: Rgb = [150, 105, 60];

/// Draws the panels side by side (flat walls: no wall disks).
pub fn render_fig1(
    panels: &[Panel<'_>],
    pipe: &Pipe,
    layout: &Fig1Layout,
    scale: &ActivityScale,
) -> Canvas {
    render_fig1_with_wall_disks(panels, pipe, &[], layout, scale)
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
    let pw = (pipe.width() * layout.px_per_m).round() as i64;
    let ph = ((layout.y_hi - layout.y_lo) * layout.px_per_m).round() as i64;
    let n = panels.len() as i64;
    let width = (2 * MARGIN + n * pw + (n - 1).max(0) * GAP).max(280);
    let height = 2 * MARGIN + ph + LABEL_H + LEGEND_H;
    let mut c = Canvas::new(width as usize, height as usize, WHITE);
    for (k, panel) in panels.iter().enumerate() {
        let x0 = MARGIN + k as i64 * (pw + GAP);
        let y0 = MARGIN;
        c.fill_rect(x0, y0, pw, ph, BACKGROUND);
        let to_px = |x: f64, y: f64| {
            (
                x0 as f64 + (x - pipe.x_left) * layout.px_per_m,
                y0 as f64 + (layout.y_hi - y) * layout.px_per_m,
            )
        };
        let r_px_outline = 0.6_f64.max(0.06 * layout.px_per_m * 1e-3);
        for w in wall_disks {
            let r = w.radius() * layout.px_per_m;
            let (cx, cy) = to_px(w.pos.x, w.pos.y);
            if cy + r < y0 as f64 || cy - r > (y0 + ph) as f64 {
                continue;
            }
            c.disk_in_columns((cx, cy, r), WALL_DISK, BLACK, r_px_outline, (x0, x0 + pw));
        }
        for i in 0..panel.snap.len() {
            let p = panel.snap.pos[i];
            let r = panel.snap.radius[i] * layout.px_per_m;
            let (cx, cy) = to_px(p.x, p.y);
            if cy + r < y0 as f64 || cy - r > (y0 + ph) as f64 {
                continue;
            }
            let a = panel.activity.get(panel.snap.id[i]).copied().unwrap_or(0) as f64;
            let g = scale.grey(a);
            c.disk(cx, cy, r, [g, g, g], OUTLINE, r_px_outline);
        }
        // Clear what spilled outside the panel, then draw the walls.
        c.fill_rect(x0, 0, pw, y0, WHITE);
        c.fill_rect(x0, y0 + ph, pw, LABEL_H + MARGIN, WHITE);
        c.line(x0 - 1, y0, x0 - 1, y0 + ph, 2, BLACK);
        c.line(x0 + pw + 1, y0, x0 + pw + 1, y0 + ph, 2, BLACK);
        c.text_centred(x0 + pw / 2, y0 + ph + 8, &panel.label, 2, BLACK);
    }
    // Legend: a grey bar from activity 1 to 300.
    let ly = height - LEGEND_H + 4;
    let bar_w = 200;
    let lx = MARGIN + 8 * 10;
    c.text(MARGIN, ly + 4, "activity", 1, BLACK);
    for u in 0..bar_w {
        let t = u as f64 / (bar_w - 1) as f64;
        let a = match scale.kind {
            GreyScale::Log => scale.white_at * (scale.black_at / scale.white_at).powf(t),
            GreyScale::Linear => scale.white_at + t * (scale.black_at - scale.white_at),
        };
        let g = scale.grey(a);
        c.fill_rect(lx + u, ly, 1, 14, [g, g, g]);
    }
    c.line(lx - 1, ly - 1, lx + bar_w, ly - 1, 1, BLACK);
    c.line(lx - 1, ly + 14, lx + bar_w, ly + 14, 1, BLACK);
    c.line(lx - 1, ly - 1, lx - 1, ly + 14, 1, BLACK);
    c.line(lx + bar_w, ly - 1, lx + bar_w, ly + 14, 1, BLACK);
    let lo = format!("{}", scale.white_at);
    let hi = format!("{} ({})", scale.black_at, scale.kind);
    c.text(lx, ly + 18, &lo, 1, BLACK);
    c.text(lx + bar_w - 16, ly + 18, &hi, 1, BLACK);
    c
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
