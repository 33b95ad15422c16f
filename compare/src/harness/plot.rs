//! PNG line plots: one observable against x, a curve per source, on the
//! crate's [`Canvas`] with its 8x8 bitmap font.
//!
//! Layout: title on top, the plot box with "nice" ticks (steps of 1, 2 or
//! 5 times a power of ten, about five per axis) and their values, the axis
//! labels, and a legend of the sources present to the right of the box.
//! ED is black, DEM blue, rapier-native orange, each with point markers
//! when it has few enough points to tell them apart; the analytic curve is
//! a thicker green line without markers. Lines are anti-aliased: a pixel
//! centre at distance `d` from a segment of width `w` is covered by
//! `clamp(w/2 - d + 1/2, 0, 1)`. Missing values (NaN) break the line.

use super::series::{Observable, Series, Source};
use crate::error::CompareError;
use crate::render::{Canvas, Rgb, BLACK, WHITE};
use std::path::{Path, PathBuf};

/// Canvas width, pixels.
pub const WIDTH: usize = 640;
/// Canvas height, pixels.
pub const HEIGHT: usize = 420;

const LEFT: f64 = 84.0;
const RIGHT: f64 = 150.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 52.0;
/// At most this many points get markers.
const MARKER_MAX: usize = 60;
const GRID: Rgb = [225, 225, 225];

/// The colour of a source's curve.
pub fn colour(s: Source) -> Rgb {
    match s {
        Source::Ed => BLACK,
        Source::Dem => [20, 90, 210],
        Source::RapierNative => [230, 120, 0],
        Source::Analytic => [0, 150, 60],
    }
}

/// An anti-aliased segment of width `w` pixels.
fn segment(c: &mut Canvas, (x0, y0): (f64, f64), (x1, y1): (f64, f64), w: f64, col: Rgb) {
    let h = 0.5 * w + 1.0;
    let (xa, xb) = (x0.min(x1) - h, x0.max(x1) + h);
    let (ya, yb) = (y0.min(y1) - h, y0.max(y1) + h);
    let (dx, dy) = (x1 - x0, y1 - y0);
    let len2 = dx * dx + dy * dy;
    for py in ya.floor() as i64..=yb.ceil() as i64 {
        for px in xa.floor() as i64..=xb.ceil() as i64 {
            let (cx, cy) = (px as f64 + 0.5, py as f64 + 0.5);
            let t = if len2 > 0.0 {
                (((cx - x0) * dx + (cy - y0) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = ((cx - x0 - t * dx).powi(2) + (cy - y0 - t * dy).powi(2)).sqrt();
            let cover = (0.5 * w - d + 0.5).clamp(0.0, 1.0);
            if cover > 0.0 {
                c.blend(px, py, col, cover);
            }
        }
    }
}

/// A marker: a filled disk for ED, a square for DEM, a diamond outline
/// for rapier-native.
fn marker(c: &mut Canvas, (x, y): (f64, f64), s: Source) {
    let col = colour(s);
    match s {
        Source::Ed => c.disk(x, y, 3.0, col, col, 0.0),
        Source::Dem => c.fill_rect(x.round() as i64 - 3, y.round() as i64 - 3, 7, 7, col),
        Source::RapierNative => {
            let p = [(x, y - 4.0), (x + 4.0, y), (x, y + 4.0), (x - 4.0, y)];
            for k in 0..4 {
                segment(c, p[k], p[(k + 1) % 4], 1.5, col);
            }
        }
        Source::Analytic => {}
    }
}

/// Tick values covering `[lo, hi]`: multiples of a step of 1, 2 or 5 times
/// a power of ten giving about `n` intervals.
pub fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / n.max(1) as f64;
    let p = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick value as short text: plain for moderate magnitudes, `1e-5`
/// style otherwise; `step` sets the decimals.
pub fn tick_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) && step >= 1e-4 {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        format!("{v:.decimals$}")
    } else {
        let s = format!("{v:.2e}");
        // 1.50e-5 -> 1.5e-5
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    }
}

/// The y range of every finite value, padded by 5% (a flat curve gets a
/// band of 10% of its value, or +-1 around 0).
fn y_range(obs: &Observable) -> Option<(f64, f64)> {
    let ys = obs.curves.iter().flat_map(|c| c.y.iter().copied());
    let (lo, hi) = ys
        .filter(|y| y.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    if lo > hi {
        return None;
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
        let half = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        return Some((lo - half, hi + half));
    }
    let pad = 0.05 * (hi - lo);
    Some((lo - pad, hi + pad))
}

fn x_range(obs: &Observable) -> Option<(f64, f64)> {
    let (lo, hi) = obs
        .curves
        .iter()
        .flat_map(|c| c.x.iter().copied())
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if lo > hi {
        None
    } else if hi == lo {
        Some((lo - 1.0, hi + 1.0))
    } else {
        Some((lo, hi))
    }
}

/// Draws `obs` of `series` against x.
pub fn plot(series: &Series, obs: &Observable, title: &str) -> Canvas {
    let mut c = Canvas::new(WIDTH, HEIGHT, WHITE);
    let (w, h) = (WIDTH as f64, HEIGHT as f64);
    let (px0, px1, py0, py1) = (LEFT, w - RIGHT, TOP, h - BOTTOM);
    c.text_centred((w / 2.0) as i64, 10, title, 1, BLACK);
    let (Some((xl, xh)), Some((yl, yh))) = (x_range(obs), y_range(obs)) else {
        c.text_centred((w / 2.0) as i64, (h / 2.0) as i64, "no data", 1, BLACK);
        return c;
    };
    let sx = |x: f64| px0 + (x - xl) / (xh - xl) * (px1 - px0);
    let sy = |y: f64| py1 - (y - yl) / (yh - yl) * (py1 - py0);
    // Grid, ticks and their labels.
    let xt = ticks(xl, xh, 6);
    let yt = ticks(yl, yh, 5);
    let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
    let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
    for &x in &xt {
        let xp = sx(x).round() as i64;
        c.line(xp, py0 as i64, xp, py1 as i64, 1, GRID);
        c.line(xp, py1 as i64, xp, py1 as i64 + 4, 1, BLACK);
        c.text_centred(xp, py1 as i64 + 8, &tick_label(x, xstep), 1, BLACK);
    }
    for &y in &yt {
        let yp = sy(y).round() as i64;
        c.line(px0 as i64, yp, px1 as i64, yp, 1, GRID);
        c.line(px0 as i64 - 4, yp, px0 as i64, yp, 1, BLACK);
        let label = tick_label(y, ystep);
        let tw = Canvas::text_width(&label, 1) as i64;
        c.text(px0 as i64 - 8 - tw, yp - 4, &label, 1, BLACK);
    }
    // The box.
    c.line(px0 as i64, py0 as i64, px1 as i64, py0 as i64, 1, BLACK);
    c.line(px0 as i64, py1 as i64, px1 as i64, py1 as i64, 1, BLACK);
    c.line(px0 as i64, py0 as i64, px0 as i64, py1 as i64, 1, BLACK);
    c.line(px1 as i64, py0 as i64, px1 as i64, py1 as i64, 1, BLACK);
    // Axis labels.
    c.text_centred(
        ((px0 + px1) / 2.0) as i64,
        h as i64 - 22,
        &series.x_label(),
        1,
        BLACK,
    );
    c.text(4, TOP as i64 - 16, &obs.label(), 1, BLACK);
    // Curves: analytic first (underneath), then rapier-native, DEM, ED.
    let order = [
        Source::Analytic,
        Source::RapierNative,
        Source::Dem,
        Source::Ed,
    ];
    for s in order {
        let Some(curve) = obs.curve(s) else { continue };
        let width = if s == Source::Analytic { 2.5 } else { 1.5 };
        let pts: Vec<Option<(f64, f64)>> = curve
            .x
            .iter()
            .zip(&curve.y)
            .map(|(&x, &y)| (x.is_finite() && y.is_finite()).then(|| (sx(x), sy(y))))
            .collect();
        for pair in pts.windows(2) {
            if let [Some(a), Some(b)] = pair {
                segment(&mut c, *a, *b, width, colour(s));
            }
        }
        if s != Source::Analytic && curve.len() <= MARKER_MAX {
            for p in pts.iter().flatten() {
                marker(&mut c, *p, s);
            }
        }
    }
    // Legend.
    let present: Vec<Source> = Source::ALL
        .into_iter()
        .filter(|&s| obs.curve(s).is_some())
        .collect();
    let (lx, mut ly) = (px1 + 8.0, py0 + 6.0);
    for s in present {
        let yc = ly + 9.0;
        let width = if s == Source::Analytic { 2.5 } else { 1.5 };
        segment(&mut c, (lx + 4.0, yc), (lx + 26.0, yc), width, colour(s));
        marker(&mut c, (lx + 15.0, yc), s);
        c.text(lx as i64 + 32, yc as i64 - 4, s.name(), 1, BLACK);
        ly += 14.0;
    }
    c
}

/// Writes `dir/<series>_<observable>.png` for every observable of `series`
/// and returns the paths.
pub fn write_plots(
    series: &Series,
    dir: &Path,
    title_prefix: &str,
) -> Result<Vec<PathBuf>, CompareError> {
    let mut out = Vec::new();
    for o in &series.observables {
        let title = format!("{title_prefix}{}: {}", series.name, o.name);
        let path = dir.join(format!("{}_{}.png", series.name, o.name));
        plot(series, o, &title).write_png(&path)?;
        out.push(path);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::series::Curve;

    #[test]
    fn nice_ticks() {
        assert_eq!(
            ticks(0.0, 1.0, 5),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = ticks(0.0, 90.0, 6);
        assert_eq!(t.first(), Some(&0.0));
        assert_eq!(t.last(), Some(&80.0));
        assert_eq!(t.len(), 5);
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(1.5e-5, 1e-5), "1.5e-5");
        assert_eq!(tick_label(20.0, 20.0), "20");
    }

    #[test]
    fn curves_draw_in_their_colours() {
        let mut s = Series::new("s", "", "t", "ms");
        let o = s.add(Observable::new("y", "m", ""));
        o.set(Curve::new(
            Source::Ed,
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0, 0.0],
        ));
        o.set(Curve::new(Source::Analytic, vec![0.0, 2.0], vec![1.0, 1.0]));
        let c = plot(&s, s.observable("y").unwrap(), "test");
        let count = |col: Rgb| {
            (0..HEIGHT)
                .flat_map(|y| (0..WIDTH).map(move |x| (x, y)))
                .filter(|&(x, y)| c.get(x, y) == Some(col))
                .count()
        };
        // The analytic line spans the plot box (about 540 px long, 2.5 px
        // wide) and the legend's sample: well over 500 fully green pixels.
        assert!(count(colour(Source::Analytic)) > 500);
        assert!(!c.is_grey());
        // An empty observable says so instead of failing.
        let e = Observable::new("none", "", "");
        let c = plot(&s, &e, "empty");
        assert_eq!(c.width(), WIDTH);
    }
}
