//! Line plots: one observable against x, a curve per source, drawn with
//! `plotters` in the figures' one style ([`crate::render::chart`]) and
//! written as PNG with an SVG beside it.
//!
//! ED is black with disks, DEM blue with squares, rapier-native orange
//! with diamonds (markers when a curve has few enough points to tell them
//! apart); the analytic curve is a green line without markers drawn last,
//! over the others, so it shows where it coincides with ED. A closed form
//! known at any x can be drawn densely ([`plot_with_dense`]): the drawn
//! line then resolves features between the sample points (the kink of
//! Walton's rule at the stick/slip angle). The legend lists the curves
//! that have a finite value. The x axis goes logarithmic when every x is
//! positive and they span a factor of [`chart::AUTO_LOG_RATIO`] or more
//! (the Chung-Ooi speed sweeps); labels show Greek letters and units as
//! symbols ([`chart::pretty`]). Missing values (NaN) break the line.

use super::series::{Curve, Observable, Series, Source};
use crate::error::CompareError;
use crate::render::chart::{self, Line, LineChart, Marker, Scale};
use crate::render::{draw_error, Canvas, Rgb};
use std::path::{Path, PathBuf};

/// Figure width, pixels.
pub const WIDTH: usize = 720;
/// Figure height, pixels.
pub const HEIGHT: usize = 460;

fn plotters_colour(s: Source) -> plotters::style::RGBColor {
    match s {
        Source::Ed => chart::INK,
        Source::Dem => chart::BLUE,
        Source::RapierNative => chart::ORANGE,
        Source::Analytic => chart::GREEN,
    }
}

/// The colour of a source's curve.
pub fn colour(s: Source) -> Rgb {
    let c = plotters_colour(s);
    [c.0, c.1, c.2]
}

fn marker(s: Source) -> Marker {
    match s {
        Source::Ed => Marker::Disk,
        Source::Dem => Marker::Square,
        Source::RapierNative => Marker::Diamond,
        Source::Analytic => Marker::None,
    }
}

/// The chart of `obs` of `series`: the legend in the order of
/// [`Source::ALL`], curves drawn rapier-native, DEM, ED, then analytic on
/// top; `dense` replaces the analytic curve's drawn points.
pub fn line_chart(
    series: &Series,
    obs: &Observable,
    title: &str,
    dense: Option<&Curve>,
) -> LineChart {
    let layer = |s: Source| match s {
        Source::RapierNative => 0,
        Source::Dem => 1,
        Source::Ed => 2,
        Source::Analytic => 3,
    };
    let lines = Source::ALL
        .into_iter()
        .filter_map(|s| {
            let curve = match (s, dense) {
                (Source::Analytic, Some(d)) => d,
                _ => obs.curve(s)?,
            };
            Some(Line {
                name: s.name().to_string(),
                colour: plotters_colour(s),
                marker: marker(s),
                width: if s == Source::Analytic { 1.8 } else { 1.5 },
                points: curve
                    .x
                    .iter()
                    .copied()
                    .zip(curve.y.iter().copied())
                    .collect(),
                layer: layer(s),
            })
        })
        .collect();
    LineChart {
        title: title.to_string(),
        x_label: series.x_label(),
        y_label: obs.label(),
        x_scale: Scale::Auto,
        y_scale: Scale::Linear,
        y_zero: false,
        legend: true,
        lines,
    }
}

/// `n` points of the closed form `f` evenly over `[lo, hi]`, as an
/// analytic curve for [`plot_with_dense`].
pub fn dense_curve(lo: f64, hi: f64, n: usize, f: impl Fn(f64) -> f64) -> Curve {
    let n = n.max(2);
    let x: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let y = x.iter().map(|&v| f(v)).collect();
    Curve::new(Source::Analytic, x, y)
}

/// Draws `obs` of `series` against x (PNG pixels and SVG).
pub fn plot(series: &Series, obs: &Observable, title: &str) -> Canvas {
    plot_with_dense(series, obs, title, None)
}

/// [`plot`] with the analytic curve drawn from `dense` (e.g. a
/// [`dense_curve`] of the closed form) instead of its sample points.
pub fn plot_with_dense(
    series: &Series,
    obs: &Observable,
    title: &str,
    dense: Option<&Curve>,
) -> Canvas {
    let c = line_chart(series, obs, title, dense);
    match chart::line_chart_images(&c, WIDTH as u32, HEIGHT as u32) {
        Ok((rgb, svg)) => Canvas::from_rgb(WIDTH, HEIGHT, rgb).with_svg(svg),
        // Drawing into memory fails only on a plotters defect; a blank
        // figure keeps the run's other outputs.
        Err(_) => Canvas::new(WIDTH, HEIGHT, crate::render::WHITE),
    }
}

/// Writes `dir/<series>_<observable>.png` (and `.svg` beside it) for every
/// observable of `series` and returns the PNG paths.
pub fn write_plots(
    series: &Series,
    dir: &Path,
    title_prefix: &str,
) -> Result<Vec<PathBuf>, CompareError> {
    write_plots_with_dense(series, dir, title_prefix, &|_| None)
}

/// [`write_plots`] with the analytic curve of each observable drawn from
/// `dense(observable)` where it returns one (a closed form evaluated
/// densely, [`dense_curve`]).
pub fn write_plots_with_dense(
    series: &Series,
    dir: &Path,
    title_prefix: &str,
    dense: &dyn Fn(&Observable) -> Option<Curve>,
) -> Result<Vec<PathBuf>, CompareError> {
    let mut out = Vec::new();
    for o in &series.observables {
        let title = format!("{title_prefix}{}: {}", series.name, o.name);
        let path = dir.join(format!("{}_{}.png", series.name, o.name));
        let d = dense(o);
        let c = line_chart(series, o, &title, d.as_ref());
        let (rgb, svg) =
            chart::line_chart_images(&c, WIDTH as u32, HEIGHT as u32).map_err(draw_error)?;
        Canvas::from_rgb(WIDTH, HEIGHT, rgb)
            .with_svg(svg)
            .write_png(&path)?;
        out.push(path);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series() -> Series {
        let mut s = Series::new("s", "", "psi", "deg");
        let o = s.add(Observable::new("beta", "", ""));
        o.set(Curve::new(
            Source::Ed,
            vec![0.0, 30.0, 60.0, 90.0],
            vec![0.5, 0.5, 0.2, -0.1],
        ));
        s
    }

    #[test]
    fn curves_draw_in_their_colours_and_the_legend_names_them() {
        let mut s = series();
        s.observables[0].set(Curve::new(
            Source::Analytic,
            vec![0.0, 90.0],
            vec![0.4, 0.4],
        ));
        let c = plot(&s, &s.observables[0], "test");
        assert_eq!((c.width(), c.height()), (WIDTH, HEIGHT));
        let green = colour(Source::Analytic);
        // The analytic line spans the plot box (about 500 px, 1.8 px wide):
        // well over 300 pixels within a few levels of its green.
        let near = |a: Rgb, b: Rgb| a.iter().zip(&b).all(|(x, y)| x.abs_diff(*y) < 40);
        let n = (0..HEIGHT)
            .flat_map(|y| (0..WIDTH).map(move |x| (x, y)))
            .filter(|&(x, y)| near(c.get(x, y).unwrap(), green))
            .count();
        assert!(n > 300, "{n}");
        let texts = chart::svg_texts(c.svg().unwrap());
        for t in ["ED", "analytic", "ψ [°]", "β", "test"] {
            assert!(texts.iter().any(|s| s == t), "{t} in {texts:?}");
        }
        // An empty observable says so instead of failing.
        let e = Observable::new("none", "", "");
        let c = plot(&s, &e, "empty");
        assert!(chart::svg_texts(c.svg().unwrap()).contains(&"no data".to_string()));
    }

    #[test]
    fn no_legend_entry_without_a_finite_value() {
        // Walton's beta is undefined at head-on impact: an analytic curve of
        // NaN only is no curve.
        let mut s = series();
        s.observables[0].set(Curve::new(
            Source::Analytic,
            vec![0.0, 90.0],
            vec![f64::NAN, f64::NAN],
        ));
        let c = line_chart(&s, &s.observables[0], "t", None);
        let with_data: Vec<&str> = c
            .lines
            .iter()
            .filter(|l| l.has_data())
            .map(|l| l.name.as_str())
            .collect();
        assert_eq!(with_data, ["ED"]);
        let svg = plot(&s, &s.observables[0], "t").svg().unwrap().to_string();
        assert!(!svg.contains("analytic"), "{svg}");
    }

    #[test]
    fn the_analytic_curve_is_drawn_last_and_densely() {
        // A kink at 40 deg between the samples at 30 and 60: the dense
        // curve has it, the sampled one cannot.
        let s = series();
        let kink = |x: f64| {
            if x < 40.0 {
                0.5
            } else {
                0.5 - 0.01 * (x - 40.0)
            }
        };
        let d = dense_curve(0.0, 90.0, 361, kink);
        assert_eq!(d.len(), 361);
        assert_eq!(d.at(40.0), Some(0.5));
        let c = line_chart(&s, &s.observables[0], "t", Some(&d));
        let last = c.lines.iter().max_by_key(|l| l.layer).unwrap();
        assert_eq!(last.name, "analytic");
        assert!(c
            .lines
            .iter()
            .filter(|l| l.name != "analytic")
            .all(|l| l.layer < last.layer));
        assert_eq!(last.points.len(), 361);
        assert_eq!(last.marker, Marker::None);
    }

    #[test]
    fn near_equal_values_get_distinct_tick_labels() {
        // The wall-friction eps plot: ED at 0.99, DEM 2.6e-5 below it. Every
        // number written in the figure (the x labels 0, 20, ..., the y
        // labels) is written once.
        let mut s = Series::new("sweep", "", "psi", "deg");
        let o = s.add(Observable::new("eps", "", ""));
        let x: Vec<f64> = (0..18).map(|k| 5.0 * k as f64).collect();
        o.set(Curve::new(Source::Ed, x.clone(), vec![0.99; 18]));
        o.set(Curve::new(Source::Dem, x, vec![0.989974; 18]));
        let texts = chart::svg_texts(plot(&s, &s.observables[0], "t").svg().unwrap());
        let numbers: Vec<&String> = texts.iter().filter(|t| t.parse::<f64>().is_ok()).collect();
        let y: Vec<&&String> = numbers.iter().filter(|t| t.starts_with("0.9")).collect();
        assert!(y.len() >= 3, "{texts:?}");
        let mut unique = numbers.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), numbers.len(), "{texts:?}");
    }

    #[test]
    fn wide_positive_x_goes_logarithmic() {
        // The Chung-Ooi speed sweep: 0.01 to 1 m/s.
        let mut s = Series::new("normal_pair", "", "v_n", "m/s");
        s.add(Observable::new("eps", "", "")).set(Curve::new(
            Source::Ed,
            vec![0.01, 0.1, 1.0],
            vec![0.9, 0.9, 0.9],
        ));
        let texts = chart::svg_texts(plot(&s, &s.observables[0], "t").svg().unwrap());
        for label in ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"] {
            assert!(texts.iter().any(|t| t == label), "{label} in {texts:?}");
        }
    }
}
