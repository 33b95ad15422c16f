//! A space-time picture: a field sampled at a series of times over
//! horizontal slices, drawn with time to the right and height upwards, the
//! value in grey (white at `v_min`, black at `v_max`, linear; NaN in a pale
//! colour). Each sample fills the time interval up to the next one, each
//! slice its height interval. Axes in ms and mm with ticks every `t_tick`
//! and `y_tick`, and a colour bar with ticks and the field's name, drawn
//! with `plotters` in the figures' style ([`super::chart`]).

use super::chart::{self, Axis};
use super::{Canvas, Rgb, WHITE};
use plotters::prelude::*;
/// The data of a space-time picture.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceTime {
    /// Sampling times, s, increasing.
    pub times: Vec<f64>,
    /// Bottom of the lowest slice, m.
    pub y0: f64,
    /// Slice height, m.
    pub dy: f64,
    /// `values[k][j]`: the field at time `k` in slice `j`.
    pub values: Vec<Vec<f64>>,
}

/// Look of the picture.
#[derive(Debug, Clone, PartialEq)]
pub struct SpaceTimeStyle {
    /// Value drawn white.
    pub v_min: f64,
    /// Value drawn black.
    pub v_max: f64,
    /// Width of the plot area, pixels.
    pub plot_w: usize,
    /// Pixels per slice.
    pub px_per_slice: usize,
    /// Title above the plot.
    pub title: String,
    /// Time between labelled ticks, s.
    pub t_tick: f64,
    /// Height between labelled ticks, m.
    pub y_tick: f64,
}

/// Left margin (y tick labels and description), pixels.
pub const LEFT: i64 = 80;
/// Top margin (title), pixels.
pub const TOP: i64 = 40;
const BOTTOM: i64 = 52;
const RIGHT: i64 = 130;
const NAN_COLOUR: Rgb = [235, 225, 200];

/// The field's name on the colour bar, from a title such as
/// `packing fraction, 1 mm slices`: the part before the first comma.
pub fn bar_label(title: &str) -> String {
    title.split(',').next().unwrap_or("").trim().to_string()
}

/// Draws the picture; the colour bar is labelled [`bar_label`] of the
/// title.
pub fn render_spacetime(st: &SpaceTime, style: &SpaceTimeStyle) -> Canvas {
    render_spacetime_labelled(st, style, &bar_label(&style.title))
}

/// Draws the picture with the colour bar labelled `bar`.
pub fn render_spacetime_labelled(st: &SpaceTime, style: &SpaceTimeStyle, bar: &str) -> Canvas {
    let n_slices = st.values.first().map_or(0, |v| v.len());
    let pw = style.plot_w as i64;
    let ph = (n_slices * style.px_per_slice) as i64;
    let (w, h) = ((LEFT + pw + RIGHT) as usize, (TOP + ph + BOTTOM) as usize);
    match chart::rgb_image(w as u32, h as u32, |a, s| draw(a, st, style, bar, s)) {
        Ok(rgb) => Canvas::from_rgb(w, h, rgb),
        // Drawing into memory fails only on a plotters defect.
        Err(_) => Canvas::new(w, h, WHITE),
    }
}

fn grey(style: &SpaceTimeStyle, v: f64) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(NAN_COLOUR[0], NAN_COLOUR[1], NAN_COLOUR[2]);
    }
    let t = ((v - style.v_min) / (style.v_max - style.v_min)).clamp(0.0, 1.0);
    let g = (255.0 * (1.0 - t)).round() as u8;
    RGBColor(g, g, g)
}

/// Ticks every `step` over `[lo, hi]` as an axis (fewer than 40 of them,
/// else the axis's own; the count is also checked on the integers, which
/// saturate for ends far beyond the step).
fn stepped_axis(lo: f64, hi: f64, step: f64) -> Axis {
    let mut a = Axis::linear(lo, hi, 5);
    if step > 0.0 && (hi - lo) / step < 40.0 {
        let first = (lo / step - 1e-9).ceil() as i64;
        let last = (hi / step + 1e-9).floor() as i64;
        if last.saturating_sub(first) > chart::MAX_TICKS {
            return a;
        }
        a.ticks = (first..=last).map(|k| k as f64 * step).collect();
        a.labels = chart::tick_labels(&a.ticks);
    }
    a
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    st: &SpaceTime,
    style: &SpaceTimeStyle,
    bar: &str,
    s: f64,
) -> Result<(), String> {
    let p = |v: i64| (v as f64 * s).round() as i32;
    root.fill(&WHITE_COLOUR).map_err(err)?;
    root.draw(&Text::new(
        chart::pretty(&style.title),
        (p(LEFT), p(10)),
        chart::font(chart::TITLE_SIZE, s),
    ))
    .map_err(err)?;
    let n_slices = st.values.first().map_or(0, |v| v.len());
    let (t0, t1) = match (st.times.first(), st.times.last()) {
        (Some(&a), Some(&b)) if b > a && n_slices > 0 => (a, b),
        _ => return root.present().map_err(err),
    };
    // Sample k covers [times[k], times[k + 1]); the last one a mean interval.
    let mean_dt = (t1 - t0) / (st.times.len() - 1) as f64;
    let t_end = t1 + mean_dt;
    let (w, h) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w as i32 - p(RIGHT));
    field(&main, st, style, s, (t0, t_end))?;
    colour_bar(&side, h, style, bar, s)?;
    root.present().map_err(err)
}

fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// The field: one grey rectangle per sample and slice, on time and height
/// axes, sample `k` covering `[times[k], times[k + 1])` and the last one
/// a mean interval up to `t_end` (s).
fn field<DB: DrawingBackend>(
    main: &DrawingArea<DB, plotters::coord::Shift>,
    st: &SpaceTime,
    style: &SpaceTimeStyle,
    s: f64,
    (t0, t_end): (f64, f64),
) -> Result<(), String> {
    let p = |v: i64| (v as f64 * s).round() as i32;
    let n_slices = st.values.first().map_or(0, |v| v.len());
    let y_top = st.y0 + n_slices as f64 * st.dy;
    let xa = stepped_axis(t0 * 1e3, t_end * 1e3, style.t_tick * 1e3);
    let ya = stepped_axis(st.y0 * 1e3, y_top * 1e3, style.y_tick * 1e3);
    let mut ctx = ChartBuilder::on(main)
        .margin_top(p(TOP))
        .margin_bottom(p(BOTTOM) - p(44))
        .margin_left(p(10))
        .x_label_area_size(p(44))
        .y_label_area_size(p(LEFT - 10))
        .build_cartesian_2d(xa.coord(), ya.coord())
        .map_err(err)?;
    let x_fmt = |v: &f64| xa.label_at(*v);
    let y_fmt = |v: &f64| ya.label_at(*v);
    ctx.configure_mesh()
        .disable_mesh()
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .axis_style(chart::INK.stroke_width(p(1).max(1) as u32))
        .set_all_tick_mark_size(p(5))
        .label_style(chart::font(chart::TICK_SIZE, s))
        .axis_desc_style(chart::font(chart::LABEL_SIZE, s))
        .x_desc("time [ms]")
        .y_desc("y [mm]")
        .draw()
        .map_err(err)?;
    let edges: Vec<f64> = st
        .times
        .iter()
        .map(|t| t * 1e3)
        .chain(std::iter::once(t_end * 1e3))
        .collect();
    ctx.draw_series(st.values.iter().enumerate().flat_map(|(k, col)| {
        let (ta, tb) = (edges[k], edges[k + 1]);
        col.iter().enumerate().map(move |(j, &v)| {
            let ya = (st.y0 + j as f64 * st.dy) * 1e3;
            let yb = ya + st.dy * 1e3;
            Rectangle::new([(ta, ya), (tb, yb)], grey(style, v).filled())
        })
    }))
    .map_err(err)?;
    let (x0, x1) = xa.range;
    let (y0, y1) = ya.range;
    ctx.draw_series(std::iter::once(PathElement::new(
        vec![(x0, y1), (x1, y1), (x1, y0)],
        chart::INK.stroke_width(p(1).max(1) as u32),
    )))
    .map_err(err)?;
    Ok(())
}

/// The colour bar: the grey ramp against the value, ticks and the name
/// `bar`, in the `side` area of height `h` pixels.
fn colour_bar<DB: DrawingBackend>(
    side: &DrawingArea<DB, plotters::coord::Shift>,
    h: u32,
    style: &SpaceTimeStyle,
    bar: &str,
    s: f64,
) -> Result<(), String> {
    let p = |v: i64| (v as f64 * s).round() as i32;
    let bar_h = (h as i32 - p(TOP) - p(BOTTOM)).min(p(240));
    let ba = Axis::linear(style.v_min, style.v_max, 4);
    let mut bctx = ChartBuilder::on(side)
        .margin_top(p(TOP))
        .margin_bottom(h as i32 - p(TOP) - bar_h)
        .margin_left(p(14))
        .margin_right(p(50))
        .right_y_label_area_size(p(44))
        .build_cartesian_2d(0.0..1.0, ba.coord())
        .map_err(err)?;
    let b_fmt = |v: &f64| ba.label_at(*v);
    bctx.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&b_fmt)
        .axis_style(chart::INK.stroke_width(p(1).max(1) as u32))
        .set_all_tick_mark_size(p(4))
        .label_style(chart::font(chart::TICK_SIZE, s))
        .draw()
        .map_err(err)?;
    let steps = 200;
    bctx.draw_series((0..steps).map(|k| {
        let a = style.v_min + (style.v_max - style.v_min) * k as f64 / steps as f64;
        let b = style.v_min + (style.v_max - style.v_min) * (k + 1) as f64 / steps as f64;
        let mid = 0.5 * (a + b);
        Rectangle::new([(0.0, a), (1.0, b)], grey(style, mid).filled())
    }))
    .map_err(err)?;
    bctx.draw_series(std::iter::once(Rectangle::new(
        [(0.0, style.v_min), (1.0, style.v_max)],
        chart::INK.stroke_width(p(1).max(1) as u32),
    )))
    .map_err(err)?;
    // The name, upright beside the bar's labels.
    let (sw, _) = side.dim_in_pixel();
    side.draw(&Text::new(
        chart::pretty(bar),
        (sw as i32 - p(28), p(TOP) + bar_h / 2),
        chart::font(chart::LABEL_SIZE, s)
            .transform(plotters::style::FontTransform::Rotate90)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            )),
    ))
    .map_err(err)?;
    Ok(())
}

const WHITE_COLOUR: RGBColor = RGBColor(255, 255, 255);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::BLACK;

    #[test]
    fn stepped_axes_of_extreme_ranges_end() {
        // A 1e300 m slice drawn in mm with 10 mm ticks: the step is lost
        // in the ends' round-off; the axis falls back to its own ticks.
        for (lo, hi) in [(0.0, 1e303), (1e303, 2e303), (-f64::MAX, f64::MAX)] {
            let a = stepped_axis(lo, hi, 10.0);
            assert!(a.ticks.len() as i64 <= chart::MAX_TICKS + 1);
            assert_eq!(a.labels.len(), a.ticks.len());
        }
    }

    #[test]
    fn cells_land_where_their_time_and_height_are() {
        // Two samples at 0 and 1 ms, two slices; value 1 only in the upper
        // slice of the second sample.
        let st = SpaceTime {
            times: vec![0.0, 1e-3],
            y0: 0.0,
            dy: 1e-3,
            values: vec![vec![0.0, 0.0], vec![0.0, 1.0]],
        };
        let style = SpaceTimeStyle {
            v_min: 0.0,
            v_max: 1.0,
            plot_w: 100,
            px_per_slice: 10,
            title: "phi".into(),
            t_tick: 1e-3,
            y_tick: 1e-3,
        };
        let c = render_spacetime(&st, &style);
        // The plot spans 2 ms over 100 px: the second sample is u >= 50; the
        // upper slice is rows TOP..TOP+10.
        assert_eq!(c.get((LEFT + 75) as usize, (TOP + 5) as usize), Some(BLACK));
        assert_eq!(c.get((LEFT + 25) as usize, (TOP + 5) as usize), Some(WHITE));
        assert_eq!(
            c.get((LEFT + 75) as usize, (TOP + 15) as usize),
            Some(WHITE)
        );
    }
}
