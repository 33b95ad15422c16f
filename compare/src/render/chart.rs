//! The one style of every figure, drawn with the `plotters` crate: the
//! embedded font, the colours and markers, tick positions and their
//! labels (linear and logarithmic), Unicode labels, and line charts
//! written as SVG and as PNG.
//!
//! This file depends on `plotters` and the standard library only, so the
//! scaling figure of docs/performance.md (`ed/examples/scaling_plot.rs`)
//! includes it and shares the style.
//!
//! Text is DejaVu Sans (`fonts/DejaVuSans.ttf`, licence in
//! `fonts/LICENSE-DejaVu.txt`), embedded in the binary and rasterised by
//! `ab_glyph`: no system font library is needed. SVG output keeps the text
//! as text in that font family.
//!
//! PNG output is drawn at [`SUPERSAMPLE`] times the size and averaged down
//! over `SUPERSAMPLE x SUPERSAMPLE` blocks ([`downsample`]): the bitmap
//! backend draws lines, disks and glyph edges without anti-aliasing, and
//! the average is the coverage of each output pixel.
//!
//! Ticks ([`linear_ticks`], [`log_ticks`]) are multiples of 1, 2 or 5 times
//! a power of ten; [`tick_labels`] gives every tick of an axis the same
//! number of decimals, enough for neighbouring ticks to read differently.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

// Submodules by path, relative to this file, so that a crate including
// this file by `#[path]` (the scaling figure) finds them too.
#[path = "chart/axis.rs"]
mod axis;
#[path = "chart/ticks.rs"]
mod ticks;

// The chart's API; a crate including this file by path uses part of it.
#[allow(unused_imports)]
pub use axis::{Axis, Ticked};
#[allow(unused_imports)]
pub use ticks::{
    finite_range, geometric_spacing, linear_ticks, log_tick_labels, log_ticks, pretty, svg_texts,
    tick_labels, MAX_TICKS,
};

/// The family name the embedded font is registered under.
pub const FONT: &str = "DejaVu Sans";

static FONT_DATA: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Registers the embedded font with `plotters` (once per process).
pub fn ensure_font() {
    REGISTER.call_once(|| {
        // The file is part of the source tree; a failure is a broken build.
        if plotters::style::register_font(FONT, FontStyle::Normal, FONT_DATA).is_err() {
            panic!("the embedded font {FONT} does not parse");
        }
    });
}

/// Factor of the supersampled PNG drawing.
pub const SUPERSAMPLE: u32 = 3;

/// Curve colours: black, blue, orange, green, red, purple.
pub const INK: RGBColor = RGBColor(0, 0, 0);
/// Blue.
pub const BLUE: RGBColor = RGBColor(31, 100, 200);
/// Orange.
pub const ORANGE: RGBColor = RGBColor(230, 120, 0);
/// Green.
pub const GREEN: RGBColor = RGBColor(0, 150, 60);
/// Red.
pub const RED: RGBColor = RGBColor(200, 40, 40);
/// Grid lines at labelled ticks.
pub const GRID: RGBColor = RGBColor(220, 220, 220);
/// Grid lines between labelled ticks (log axes).
pub const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);

/// Font sizes, logical pixels.
pub const TITLE_SIZE: f64 = 17.0;
/// Axis descriptions.
pub const LABEL_SIZE: f64 = 15.0;
/// Tick labels and legend entries.
pub const TICK_SIZE: f64 = 13.0;

/// A point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// None: a line only.
    None,
    /// A filled disk.
    Disk,
    /// A filled square.
    Square,
    /// A diamond outline.
    Diamond,
}

/// One curve of a [`LineChart`].
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    /// Legend entry.
    pub name: String,
    /// Colour.
    pub colour: RGBColor,
    /// Marker at each point (drawn only when the curve has at most
    /// [`MARKER_MAX`] points).
    pub marker: Marker,
    /// Line width, logical pixels (0: markers only).
    pub width: f64,
    /// Points; a non-finite coordinate breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Drawing layer: lines are drawn by ascending layer (the legend keeps
    /// the list order).
    pub layer: u8,
}

impl Line {
    /// Whether the line has a point to draw.
    pub fn has_data(&self) -> bool {
        self.points
            .iter()
            .any(|&(x, y)| x.is_finite() && y.is_finite())
    }
}

/// At most this many points get markers.
pub const MARKER_MAX: usize = 60;

/// How an axis maps values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// Logarithmic (base 10); non-positive values are left out.
    Log,
    /// Logarithmic when every finite value is positive, they span at
    /// least [`AUTO_LOG_RATIO`] and are spaced evenly in their logarithm
    /// rather than in themselves (a sweep over decades,
    /// [`geometric_spacing`]), linear otherwise.
    Auto,
}

/// Largest over smallest value from which [`Scale::Auto`] goes
/// logarithmic: at 20 the lower twentieth of a linear axis, where the
/// smallest values bunch, would hold half the decades.
pub const AUTO_LOG_RATIO: f64 = 20.0;

/// A line chart: curves drawn in list order (later on top), a legend of
/// the curves with data.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the plot.
    pub title: String,
    /// x axis description.
    pub x_label: String,
    /// y axis description.
    pub y_label: String,
    /// x mapping.
    pub x_scale: Scale,
    /// y mapping.
    pub y_scale: Scale,
    /// Whether a linear y axis reaches down (or up) to 0.
    pub y_zero: bool,
    /// Whether to draw the legend (of the curves with data) beside the box.
    pub legend: bool,
    /// The curves.
    pub lines: Vec<Line>,
}

/// A font of `size` logical pixels at scale `s`.
pub fn font(size: f64, s: f64) -> TextStyle<'static> {
    ensure_font();
    (FONT, size * s).into_font().color(&INK)
}

fn px(v: f64, s: f64) -> i32 {
    (v * s).round() as i32
}

/// Draws the marker `m` centred at backend pixel `(x, y)` (scale `s`).
pub fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    m: Marker,
    colour: RGBColor,
    s: f64,
) -> Result<(), String> {
    let r = px(3.5, s);
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    match m {
        Marker::None => Ok(()),
        Marker::Disk => area
            .draw(&Circle::new((x, y), r, colour.filled()))
            .map_err(err),
        Marker::Square => area
            .draw(&Rectangle::new(
                [(x - r, y - r), (x + r, y + r)],
                colour.filled(),
            ))
            .map_err(err),
        Marker::Diamond => {
            let d = px(5.0, s);
            area.draw(&PathElement::new(
                vec![(x, y - d), (x + d, y), (x, y + d), (x - d, y), (x, y - d)],
                colour.stroke_width(px(1.5, s).max(1) as u32),
            ))
            .map_err(err)
        }
    }
}

/// Draws `chart` into `root` at scale `s` (logical pixels times `s` are
/// backend pixels).
pub fn draw_line_chart<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LineChart,
    s: f64,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let with_data: Vec<&Line> = chart.lines.iter().filter(|l| l.has_data()).collect();
    let xs: Vec<f64> = with_data
        .iter()
        .flat_map(|l| l.points.iter().filter(|p| p.1.is_finite()).map(|p| p.0))
        .collect();
    let mut ys: Vec<f64> = with_data
        .iter()
        .flat_map(|l| l.points.iter().filter(|p| p.0.is_finite()).map(|p| p.1))
        .collect();
    if chart.y_zero && !ys.is_empty() {
        ys.push(0.0);
    }
    let (Some(xa), Some(ya)) = (
        Axis::fit(&xs, chart.x_scale, 0.015, 6),
        Axis::fit(&ys, chart.y_scale, 0.05, 5),
    ) else {
        return no_data(root, chart, s);
    };
    let (w, _) = root.dim_in_pixel();
    let legend_w = legend_width(chart, &with_data, s);
    let (plot_area, legend_area) = root.split_horizontally(w as i32 - legend_w);
    let mut ctx = ChartBuilder::on(&plot_area)
        .caption(pretty(&chart.title), font(TITLE_SIZE, s))
        .margin(px(12.0, s))
        .x_label_area_size(px(42.0, s))
        .y_label_area_size(px(72.0, s))
        .build_cartesian_2d(xa.coord(), ya.coord())
        .map_err(err)?;
    let x_fmt = |v: &f64| xa.label_at(*v);
    let y_fmt = |v: &f64| ya.label_at(*v);
    ctx.configure_mesh()
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(GRID.stroke_width(px(1.0, s).max(1) as u32))
        .light_line_style(GRID_LIGHT.stroke_width(px(1.0, s).max(1) as u32))
        .axis_style(INK.stroke_width(px(1.0, s).max(1) as u32))
        .set_all_tick_mark_size(px(5.0, s))
        .label_style(font(TICK_SIZE, s))
        .axis_desc_style(font(LABEL_SIZE, s))
        .x_desc(pretty(&chart.x_label))
        .y_desc(pretty(&chart.y_label))
        .draw()
        .map_err(err)?;
    // The plot box's top and right edges.
    let (x0, x1) = xa.range;
    let (y0, y1) = ya.range;
    ctx.draw_series(std::iter::once(PathElement::new(
        vec![(x0, y1), (x1, y1), (x1, y0)],
        INK.stroke_width(px(1.0, s).max(1) as u32),
    )))
    .map_err(err)?;
    let map = |&(x, y): &(f64, f64)| Some((xa.map(x)?, ya.map(y)?));
    let mut by_layer = with_data.clone();
    by_layer.sort_by_key(|l| l.layer);
    for line in &by_layer {
        let style = line.colour.stroke_width(px(line.width, s).max(1) as u32);
        if line.width > 0.0 {
            // Runs of drawable points, broken at missing values.
            let mut run: Vec<(f64, f64)> = Vec::new();
            for p in line.points.iter().map(map).chain(std::iter::once(None)) {
                match p {
                    Some(q) => run.push(q),
                    None => {
                        if run.len() > 1 {
                            ctx.draw_series(LineSeries::new(run.drain(..), style))
                                .map_err(err)?;
                        }
                        run.clear();
                    }
                }
            }
        }
        if line.marker != Marker::None && line.points.len() <= MARKER_MAX {
            let area = ctx.plotting_area().strip_coord_spec();
            for q in line.points.iter().filter_map(map) {
                let (bx, by) = ctx.backend_coord(&q);
                let (ox, oy) = area.get_base_pixel();
                draw_marker(&area, (bx - ox, by - oy), line.marker, line.colour, s)?;
            }
        }
    }
    let entries = if chart.legend { &with_data[..] } else { &[] };
    legend(&legend_area, entries, s)?;
    root.present().map_err(err)
}

/// The title and "no data", for a chart without a drawable point.
fn no_data<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LineChart,
    s: f64,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (w, h) = root.dim_in_pixel();
    root.draw_text(
        &pretty(&chart.title),
        &font(TITLE_SIZE, s),
        (px(10.0, s), px(10.0, s)),
    )
    .map_err(err)?;
    root.draw_text(
        "no data",
        &font(LABEL_SIZE, s),
        (w as i32 / 2 - px(25.0, s), h as i32 / 2),
    )
    .map_err(err)
}

/// The legend's width in backend pixels: room for the longest name, or
/// none without a legend.
fn legend_width(chart: &LineChart, with_data: &[&Line], s: f64) -> i32 {
    if with_data.is_empty() || !chart.legend {
        return 0;
    }
    let longest = with_data
        .iter()
        .map(|l| l.name.chars().count())
        .max()
        .unwrap_or(0);
    px(44.0 + 7.5 * longest as f64, s)
}

/// The legend: a sample of each curve of `entries` (those with data),
/// beside the plot box.
fn legend<DB: DrawingBackend>(
    legend_area: &DrawingArea<DB, Shift>,
    entries: &[&Line],
    s: f64,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let top = px(12.0 + TITLE_SIZE + 16.0, s);
    for (k, line) in entries.iter().enumerate() {
        let yc = top + k as i32 * px(20.0, s);
        let (a, b) = (px(4.0, s), px(30.0, s));
        if line.width > 0.0 {
            legend_area
                .draw(&PathElement::new(
                    vec![(a, yc), (b, yc)],
                    line.colour.stroke_width(px(line.width, s).max(1) as u32),
                ))
                .map_err(err)?;
        }
        if line.points.len() <= MARKER_MAX {
            draw_marker(legend_area, ((a + b) / 2, yc), line.marker, line.colour, s)?;
        }
        legend_area
            .draw(&Text::new(
                line.name.clone(),
                (px(36.0, s), yc),
                font(TICK_SIZE, s).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                )),
            ))
            .map_err(err)?;
    }
    Ok(())
}

/// Draws with `f` onto an RGB buffer of `w x h` pixels, supersampled
/// ([`SUPERSAMPLE`]): `f` gets the area and the scale.
pub fn rgb_image(
    w: u32,
    h: u32,
    f: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>, f64) -> Result<(), String>,
) -> Result<Vec<u8>, String> {
    ensure_font();
    let k = SUPERSAMPLE;
    let mut big = vec![255u8; (w * k * h * k * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut big, (w * k, h * k)).into_drawing_area();
        f(&root, k as f64)?;
    }
    Ok(downsample(&big, w as usize, h as usize, k as usize))
}

/// The `w x h` RGB image whose pixels are the means of the `k x k` blocks
/// of `big` (`w k x h k` RGB pixels), rounded.
pub fn downsample(big: &[u8], w: usize, h: usize, k: usize) -> Vec<u8> {
    let mut out = vec![0u8; w * h * 3];
    let n = (k * k) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            for dy in 0..k {
                let row = (y * k + dy) * w * k;
                for dx in 0..k {
                    let i = 3 * (row + x * k + dx);
                    for c in 0..3 {
                        sum[c] += big[i + c] as u32;
                    }
                }
            }
            for c in 0..3 {
                out[3 * (y * w + x) + c] = ((sum[c] + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// Draws with `f` into an SVG document of `w x h` pixels (scale 1).
pub fn svg_image(
    w: u32,
    h: u32,
    f: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>, f64) -> Result<(), String>,
) -> Result<String, String> {
    ensure_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (w, h)).into_drawing_area();
        f(&root, 1.0)?;
    }
    Ok(out)
}

/// `chart` as an RGB image and as an SVG document, both `w x h` pixels.
pub fn line_chart_images(chart: &LineChart, w: u32, h: u32) -> Result<(Vec<u8>, String), String> {
    let rgb = rgb_image(w, h, |a, s| draw_line_chart(a, chart, s))?;
    let svg = svg_image(w, h, |a, s| draw_line_chart(a, chart, s))?;
    Ok((rgb, svg))
}

#[cfg(test)]
#[path = "chart/tests.rs"]
mod tests;
