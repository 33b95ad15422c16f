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

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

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

/// Replaces the ASCII spellings of Greek letters and units in a label by
/// their symbols: `psi` -> ψ, `beta` -> β, `eps` -> ε, `us` -> µs, `deg`
/// -> °, ... Only whole words (runs of ASCII letters) are replaced, so
/// `eps_eff` becomes `ε_eff` and `status` stays.
pub fn pretty(s: &str) -> String {
    fn symbol(word: &str) -> Option<&'static str> {
        Some(match word {
            "alpha" => "α",
            "beta" => "β",
            "gamma" => "γ",
            "delta" => "δ",
            "eps" | "epsilon" => "ε",
            "theta" => "θ",
            "mu" => "μ",
            "nu" => "ν",
            "pi" => "π",
            "rho" => "ρ",
            "sigma" => "σ",
            "tau" => "τ",
            "phi" => "φ",
            "psi" => "ψ",
            "omega" => "ω",
            "us" => "µs",
            "um" => "µm",
            "deg" => "°",
            _ => return None,
        })
    }
    let mut out = String::with_capacity(s.len());
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String| {
        match symbol(word) {
            Some(sym) => out.push_str(sym),
            None => out.push_str(word),
        }
        word.clear();
    };
    for c in s.chars() {
        if c.is_ascii_alphabetic() {
            word.push(c);
        } else {
            flush(&mut word, &mut out);
            out.push(c);
        }
    }
    flush(&mut word, &mut out);
    out
}

/// The most tick intervals an axis is given, whatever its range and step
/// (a bound on the tick loops).
pub const MAX_TICKS: i64 = 1000;

/// Tick values covering `[lo, hi]`: the multiples of a step of 1, 2 or 5
/// times a power of ten giving about `n` intervals.
pub fn linear_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * p);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    // About n ticks; a range whose ends lost the step in round-off (or
    // saturated the integer conversion) gets its ends only.
    if last.saturating_sub(first) > MAX_TICKS {
        return vec![lo, hi];
    }
    // k * step, rounded to the step's decimals so 3 * 0.2 reads 0.6.
    let decimals = (-step.log10().floor()).max(0.0) as i32 + 1;
    let unit = 10f64.powi(decimals);
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            if decimals < 15 {
                (v * unit).round() / unit
            } else {
                v
            }
        })
        .collect()
}

/// Ticks of a log axis over `[lo, hi]` (both positive): the labelled
/// values (powers of ten, with 2 and 5 times them when the range spans
/// fewer than two decades, or the linear ticks when it spans less than one
/// power of ten) and the unlabelled ones (the other whole multiples of
/// each power of ten, for grid lines).
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return (vec![lo], Vec::new());
    }
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let decades = hi.log10() - lo.log10();
    let mults: &[f64] = if decades < 2.5 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let mut major = Vec::new();
    let mut minor = Vec::new();
    for e in e0..=e1 {
        let p = 10f64.powi(e);
        for m in 1..10 {
            // m * 10^e, exact for the decimal it names.
            let v = format!("{m}e{e}").parse::<f64>().unwrap_or(m as f64 * p);
            if !inside(v) {
                continue;
            }
            if mults.contains(&(m as f64)) {
                major.push(v);
            } else {
                minor.push(v);
            }
        }
    }
    if major.len() < 2 {
        return (linear_ticks(lo, hi, 4), minor);
    }
    (major, minor)
}

/// The text of every `<text>` element of an SVG document, trimmed (what a
/// reader of the figure sees written).
pub fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

fn superscript(e: i32) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `v` with `decimals` decimals, or as `m×10ⁿ` with `digits` decimals in
/// the mantissa when `sci`.
fn format_tick(v: f64, sci: bool, decimals: usize) -> String {
    if v == 0.0 {
        return if sci {
            "0".into()
        } else {
            format!("{:.decimals$}", 0.0)
        };
    }
    if !sci {
        return format!("{v:.decimals$}");
    }
    let s = format!("{v:.decimals$e}");
    let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
    let e: i32 = e.parse().unwrap_or(0);
    if m == "1" {
        format!("10{}", superscript(e))
    } else if m == "-1" {
        format!("−10{}", superscript(e))
    } else {
        format!("{m}×10{}", superscript(e))
    }
}

/// The labels of the ticks `ticks` (ascending) of one axis: plain decimals
/// while the largest magnitude is in `[1e-3, 1e5)`, `m×10ⁿ` otherwise;
/// every label with the same number of decimals, the fewest for which
/// neighbouring ticks read differently.
pub fn tick_labels(ticks: &[f64]) -> Vec<String> {
    let big = ticks.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let step = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let sci = !(1e-3..1e5).contains(&big);
    // Clean values: a tick within a millionth of a step of zero is zero.
    let clean: Vec<f64> = ticks
        .iter()
        .map(|&v| {
            if step.is_finite() && v.abs() < 1e-6 * step {
                0.0
            } else {
                v
            }
        })
        .collect();
    let start = if !step.is_finite() {
        0
    } else if sci {
        (big.log10().floor() - step.log10().floor()).max(0.0) as usize
    } else {
        (-step.log10().floor()).max(0.0) as usize
    };
    let distinct = |l: &[String]| l.windows(2).all(|w| w[0] != w[1]);
    let mut labels = Vec::new();
    for d in start..start + 12 {
        labels = clean.iter().map(|&v| format_tick(v, sci, d)).collect();
        if distinct(&labels) {
            break;
        }
    }
    labels
}

/// The labels of log-axis ticks: each value in its shortest decimal form
/// (`0.01`, `0.5`, `1`, `20`) while the largest magnitude is in
/// `[1e-3, 1e5)`, `m×10ⁿ` (`10ⁿ` for m = 1) otherwise.
pub fn log_tick_labels(ticks: &[f64]) -> Vec<String> {
    let big = ticks.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let sci = !(1e-3..1e5).contains(&big);
    ticks
        .iter()
        .map(|&v| {
            if !sci {
                return format!("{v}");
            }
            let s = format!("{v:e}");
            let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
            let e: i32 = e.parse().unwrap_or(0);
            match m {
                "1" => format!("10{}", superscript(e)),
                _ => format!("{m}×10{}", superscript(e)),
            }
        })
        .collect()
}

/// The range of the finite values of `vs` (positive ones only when
/// `positive`), or `None` without any.
pub fn finite_range(vs: impl Iterator<Item = f64>, positive: bool) -> Option<(f64, f64)> {
    let (lo, hi) = vs
        .filter(|v| v.is_finite() && (!positive || *v > 0.0))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// Whether the distinct finite positive values of `vs` are spaced more
/// evenly in their logarithm than in themselves: the spread (standard
/// deviation over mean) of the gaps between neighbouring values is
/// smaller for the logarithms.
pub fn geometric_spacing(vs: &[f64]) -> bool {
    let mut v: Vec<f64> = vs
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    if v.len() < 3 {
        return false;
    }
    let spread = |g: Vec<f64>| {
        let n = g.len() as f64;
        let mean = g.iter().sum::<f64>() / n;
        let var = g.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n;
        var.sqrt() / mean
    };
    let lin = spread(v.windows(2).map(|w| w[1] - w[0]).collect());
    let log = spread(v.windows(2).map(|w| (w[1] / w[0]).ln()).collect());
    log < lin
}

/// One axis: its mapping, its range in plot coordinates (log10 of the
/// value on a log axis), ticks and labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Whether plot coordinates are log10 of the value.
    pub log: bool,
    /// Plot range.
    pub range: (f64, f64),
    /// Labelled ticks, values.
    pub ticks: Vec<f64>,
    /// Their labels.
    pub labels: Vec<String>,
    /// Unlabelled grid values.
    pub minor: Vec<f64>,
}

impl Axis {
    /// The axis of values `vs` with mapping `scale`; `pad` is the fraction
    /// of the range added on both sides of a linear axis (`n` ticks).
    pub fn fit(vs: &[f64], scale: Scale, pad: f64, n: usize) -> Option<Axis> {
        let all = finite_range(vs.iter().copied(), false)?;
        let log = match scale {
            Scale::Linear => false,
            Scale::Log => true,
            Scale::Auto => all.0 > 0.0 && all.1 >= AUTO_LOG_RATIO * all.0 && geometric_spacing(vs),
        };
        if log {
            let (lo, hi) = finite_range(vs.iter().copied(), true)?;
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo / 2.0, hi * 2.0)
            };
            let (l0, l1) = (lo.log10(), hi.log10());
            let p = pad * (l1 - l0);
            let range = (l0 - p, l1 + p);
            let (ticks, minor) = log_ticks(10f64.powf(range.0), 10f64.powf(range.1));
            let labels = log_tick_labels(&ticks);
            return Some(Axis {
                log,
                range,
                ticks,
                labels,
                minor,
            });
        }
        let (lo, hi) = all;
        let range = if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
            // A flat curve: a band of 10 % of its value, or +-1 around 0.
            let half = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
            (lo - half, hi + half)
        } else {
            let p = pad * (hi - lo);
            (lo - p, hi + p)
        };
        let ticks = linear_ticks(range.0, range.1, n);
        let labels = tick_labels(&ticks);
        Some(Axis {
            log,
            range,
            ticks,
            labels,
            minor: Vec::new(),
        })
    }

    /// A linear axis over exactly `[lo, hi]` with about `n` ticks.
    pub fn linear(lo: f64, hi: f64, n: usize) -> Axis {
        let ticks = linear_ticks(lo, hi, n);
        let labels = tick_labels(&ticks);
        Axis {
            log: false,
            range: (lo, hi),
            ticks,
            labels,
            minor: Vec::new(),
        }
    }

    /// A log axis over exactly `[lo, hi]` (positive values).
    pub fn log(lo: f64, hi: f64) -> Axis {
        let (ticks, minor) = log_ticks(lo, hi);
        let labels = log_tick_labels(&ticks);
        Axis {
            log: true,
            range: (lo.log10(), hi.log10()),
            ticks,
            labels,
            minor,
        }
    }

    /// The plot coordinate of value `v` (`None` for a non-positive value on
    /// a log axis, or a non-finite one).
    pub fn map(&self, v: f64) -> Option<f64> {
        if !v.is_finite() || (self.log && v <= 0.0) {
            return None;
        }
        Some(if self.log { v.log10() } else { v })
    }

    /// The plotters coordinate: the plot range with the ticks as bold key
    /// points and the minor values as light ones.
    pub fn coord(&self) -> Ticked {
        Ticked {
            inner: (self.range.0..self.range.1).into(),
            bold: self.ticks.iter().filter_map(|&v| self.map(v)).collect(),
            light: self.minor.iter().filter_map(|&v| self.map(v)).collect(),
        }
    }

    /// The label of the tick at plot coordinate `p`.
    pub fn label_at(&self, p: f64) -> String {
        self.ticks
            .iter()
            .zip(&self.labels)
            .filter_map(|(&v, l)| self.map(v).map(|m| ((m - p).abs(), l)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, l)| l.clone())
            .unwrap_or_default()
    }
}

/// A linear plotters coordinate whose key points are given: the ticks of
/// an [`Axis`] (mesh lines and labels at them, nowhere else).
#[derive(Clone)]
pub struct Ticked {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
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
        let (w, h) = root.dim_in_pixel();
        root.draw_text(
            &pretty(&chart.title),
            &font(TITLE_SIZE, s),
            (px(10.0, s), px(10.0, s)),
        )
        .map_err(err)?;
        return root
            .draw_text(
                "no data",
                &font(LABEL_SIZE, s),
                (w as i32 / 2 - px(25.0, s), h as i32 / 2),
            )
            .map_err(err);
    };
    let (w, _) = root.dim_in_pixel();
    let legend_w = if with_data.is_empty() || !chart.legend {
        0
    } else {
        let longest = with_data
            .iter()
            .map(|l| l.name.chars().count())
            .max()
            .unwrap_or(0);
        px(44.0 + 7.5 * longest as f64, s)
    };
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
    // Legend: a sample of each curve with data, beside the box.
    let top = px(12.0 + TITLE_SIZE + 16.0, s);
    let entries = if chart.legend { &with_data[..] } else { &[] };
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
            draw_marker(&legend_area, ((a + b) / 2, yc), line.marker, line.colour, s)?;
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
    root.present().map_err(err)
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
mod tests {
    use super::*;

    #[test]
    fn narrow_ranges_get_distinct_labels() {
        // The wall-friction eps plot: every value near 0.99.
        let t = linear_ticks(0.985, 0.995, 5);
        assert_eq!(t, vec![0.986, 0.988, 0.99, 0.992, 0.994]);
        assert_eq!(
            tick_labels(&t),
            ["0.986", "0.988", "0.990", "0.992", "0.994"]
        );
        // Narrower still: a band of a few millionths around 0.99.
        let t = linear_ticks(0.989_996, 0.990_004, 5);
        let l = tick_labels(&t);
        assert!(t.len() >= 4, "{t:?}");
        assert!(l.windows(2).all(|w| w[0] != w[1]), "{l:?}");
        assert_eq!(l[0], "0.989996");
        // Large and small magnitudes go scientific, still distinct.
        let l = tick_labels(&linear_ticks(1.0e-5, 1.2e-5, 4));
        assert_eq!(
            l,
            [
                "1.00×10⁻⁵",
                "1.05×10⁻⁵",
                "1.10×10⁻⁵",
                "1.15×10⁻⁵",
                "1.20×10⁻⁵"
            ]
        );
        assert_eq!(tick_labels(&[0.0, 20.0, 40.0]), ["0", "20", "40"]);
        assert_eq!(tick_labels(&[-0.5, 0.0, 0.5]), ["-0.5", "0.0", "0.5"]);
    }

    #[test]
    fn linear_ticks_are_round() {
        assert_eq!(
            linear_ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
        );
        let t = linear_ticks(0.0, 90.0, 6);
        assert_eq!(t, vec![0.0, 20.0, 40.0, 60.0, 80.0]);
    }

    #[test]
    fn extreme_ranges_get_few_ticks() {
        // Ranges at the ends of f64 (user-scaled values such as a 1e300 mm
        // slice): the tick loop ends with at most MAX_TICKS + 1 ticks, each
        // labelled.
        let big = f64::MAX;
        for (lo, hi) in [
            (-1e300, 1e300),
            (0.0, big),
            (-big, big),
            (1e300, 1e300 * (1.0 + 1e-15)),
            (-1e-300, 1e-300),
            (0.0, 5e-324),
        ] {
            let t = linear_ticks(lo, hi, 5);
            assert!(
                !t.is_empty() && t.len() as i64 <= MAX_TICKS + 1,
                "{lo} {hi}: {}",
                t.len()
            );
            assert_eq!(tick_labels(&t).len(), t.len());
        }
    }

    #[test]
    fn log_ticks_are_decades() {
        // Chung-Ooi speeds 0.01 to 1 m/s: the decades, labelled plainly,
        // with 2 and 5 times them (fewer than three decades).
        let (major, minor) = log_ticks(0.01, 1.0);
        assert_eq!(major, vec![0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]);
        assert_eq!(
            log_tick_labels(&major),
            ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"]
        );
        assert!(minor.contains(&0.03) && minor.contains(&0.9));
        // Many decades: powers of ten only, in ×10ⁿ form beyond 1e5.
        let (major, _) = log_ticks(1e3, 1e6);
        assert_eq!(major, vec![1e3, 1e4, 1e5, 1e6]);
        assert_eq!(log_tick_labels(&major), ["10³", "10⁴", "10⁵", "10⁶"]);
        assert_eq!(log_tick_labels(&[1e3, 1e4]), ["1000", "10000"]);
        // Auto scale: speeds spanning two decades go log, angles from 0 do not.
        let a = Axis::fit(&[0.01, 0.1, 1.0], Scale::Auto, 0.0, 6).unwrap();
        // Heights 0.5 to 70 mm in even slices span two decades too, but
        // are spaced evenly: linear.
        let heights: Vec<f64> = (0..70).map(|k| 0.5 + k as f64).collect();
        assert!(!Axis::fit(&heights, Scale::Auto, 0.0, 6).unwrap().log);
        assert!(a.log);
        assert_eq!(a.map(0.1), Some(-1.0));
        assert!(
            !Axis::fit(&[0.0, 45.0, 85.0], Scale::Auto, 0.0, 6)
                .unwrap()
                .log
        );
    }

    #[test]
    fn labels_use_symbols() {
        assert_eq!(pretty("psi [deg]"), "ψ [°]");
        assert_eq!(pretty("eps_eff"), "ε_eff");
        assert_eq!(pretty("duration [us]"), "duration [µs]");
        assert_eq!(pretty("status beta0 sigma_yy"), "status β0 σ_yy");
    }

    fn chart(lines: Vec<Line>) -> LineChart {
        LineChart {
            title: "t".into(),
            x_label: "psi [deg]".into(),
            y_label: "beta".into(),
            x_scale: Scale::Auto,
            y_scale: Scale::Linear,
            y_zero: false,
            legend: true,
            lines,
        }
    }

    #[test]
    fn legend_lists_curves_with_data_only() {
        let ed = Line {
            name: "ED".into(),
            colour: INK,
            marker: Marker::Disk,
            width: 1.5,
            points: vec![(0.0, 0.5), (10.0, 0.4)],
            layer: 0,
        };
        let empty = Line {
            name: "analytic".into(),
            colour: GREEN,
            marker: Marker::None,
            width: 2.0,
            points: vec![(0.0, f64::NAN), (10.0, f64::NAN)],
            layer: 1,
        };
        let svg = svg_image(600, 400, |a, s| {
            draw_line_chart(a, &chart(vec![ed.clone(), empty]), s)
        })
        .unwrap();
        let texts = svg_texts(&svg);
        assert!(texts.iter().any(|t| t == "ED"), "{texts:?}");
        assert!(!svg.contains("analytic"), "{svg}");
        // Unicode axis labels reach the SVG as text.
        assert!(texts.iter().any(|t| t == "ψ [°]"), "{texts:?}");
        assert!(texts.iter().any(|t| t == "β"), "{texts:?}");
        assert!(svg.contains(FONT));
        // The PNG path renders too, to the requested size.
        let rgb = rgb_image(300, 200, |a, s| draw_line_chart(a, &chart(vec![ed]), s)).unwrap();
        assert_eq!(rgb.len(), 300 * 200 * 3);
        assert!(rgb.iter().any(|&v| v < 50));
    }

    #[test]
    fn downsample_averages_blocks() {
        // 2 x 1 output from 4 x 2: left block all 0, right block half 255.
        let mut big = vec![0u8; 4 * 2 * 3];
        for i in [2usize, 3] {
            big[3 * i..3 * i + 3].copy_from_slice(&[255; 3]);
        }
        let out = downsample(&big, 2, 1, 2);
        assert_eq!(out, vec![0, 0, 0, 128, 128, 128]);
    }
}
