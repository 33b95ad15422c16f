//! The figures of a pipe-fall run: Fig. 1 (`fig1.png`, the panels'
//! disks shaded by activity), the space-time picture of the packing
//! fraction (`packing.png`) and the stress figures, the hydrostatic
//! balance at `t = 0` (`hydrostatic.png`) and the space-time picture of
//! `sigma_yy` (`stress.png`), `docs/pipe-fall.md`, "The stress in the
//! pile".

use super::prep::PrepReport;
use super::PipeFallParams;
use crate::error::CompareError;
use crate::harness::plot::plot;
use crate::harness::{Curve, Observable, Series, Source};
use crate::observables::Pipe;
use crate::render::fig1::{render_fig1_with_wall_disks, ActivityScale, Fig1Layout, Panel};
use crate::render::spacetime::{render_spacetime, SpaceTime, SpaceTimeStyle};
use scene::Snapshot;
use std::path::Path;

/// Draws Fig. 1 of the run `p` into `path`: the `panels` (disks and the
/// activity of every disk by scene index) side by side over the height
/// they span and half a mean diameter `d0` (m) more, between the flat
/// walls of the observables' `pipe`, with the wall disks. Nothing without
/// panels.
pub fn write_fig1(
    panels: &[(Snapshot, &[u32])],
    p: &PipeFallParams,
    pipe: &Pipe,
    d0: f64,
    path: &Path,
) -> Result<(), CompareError> {
    let mut y_min = f64::INFINITY;
    let mut y_max = f64::NEG_INFINITY;
    for (s, _) in panels {
        for (q, a) in s.pos.iter().zip(&s.radius) {
            y_min = y_min.min(q.y - a);
            y_max = y_max.max(q.y + a);
        }
    }
    if !y_min.is_finite() {
        return Ok(());
    }
    let layout = Fig1Layout {
        px_per_m: p.px_per_mm * 1e3,
        y_lo: y_min - 0.5 * d0,
        y_hi: y_max + 0.5 * d0,
    };
    let scale = ActivityScale {
        kind: p.grey,
        ..ActivityScale::default()
    };
    let fig_panels: Vec<Panel<'_>> = panels
        .iter()
        .map(|(s, a)| Panel {
            snap: s,
            activity: a,
            label: format!("{} ms", (s.time * 1e3 * 100.0).round() / 100.0),
        })
        .collect();
    // The picture spans the flat walls, with the wall disks.
    let inset = p.wall_inset_mm() * 1e-3;
    let walls = Pipe::new(pipe.x_left - inset, pipe.x_right + inset);
    let wall_disks = scene::packing::wall_rows(&p.packing(), layout.y_hi)?;
    render_fig1_with_wall_disks(&fig_panels, &walls, &wall_disks, &layout, &scale).write_png(path)
}

/// Draws the space-time picture of the packing fraction `st` of the run
/// `p` over `n_slices` slices to `t_end` s into `path`.
pub fn write_packing(
    st: &SpaceTime,
    p: &PipeFallParams,
    n_slices: usize,
    t_end: f64,
    path: &Path,
) -> Result<(), CompareError> {
    let style = SpaceTimeStyle {
        // Dense packings sit between 0.7 and 0.9: white at 0.5 shows their
        // dilution; anything more dilute is white too.
        v_min: 0.5,
        v_max: 0.9,
        plot_w: (st.times.len() * 6).clamp(200, 900),
        px_per_slice: ((400.0 / n_slices as f64).ceil() as usize).clamp(1, 8),
        title: format!("packing fraction, {} mm slices", p.slice_mm),
        t_tick: tick(t_end),
        y_tick: 10e-3,
    };
    render_spacetime(st, &style).write_png(path)
}

/// A tick spacing giving 3 to 10 ticks over `t_end` s: 1, 2 or 5 times a
/// power of ten.
pub fn tick(t_end: f64) -> f64 {
    let raw = t_end / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// Draws `sigma_yy L` of the counted slices at `t = 0` against the weight
/// of the disks above (the closed form it must equal), over the height,
/// into `path`. `width` is the pipe width `L`, m.
pub fn write_hydrostatic(r: &PrepReport, width: f64, path: &Path) -> Result<(), CompareError> {
    let mut ed = Curve::empty(Source::Ed);
    let mut weight = Curve::empty(Source::Analytic);
    for &(s, counted) in &r.profile {
        if counted {
            ed.push(s.y * 1e3, s.yy * width);
            weight.push(s.y * 1e3, s.weight * width);
        }
    }
    let mut series = Series::new(
        "hydrostatic",
        "sigma_yy L at t = 0 against the weight of the disks above",
        "y",
        "mm",
    );
    series.add(
        Observable::new(
            "sigma_yy_L",
            "N/m",
            "sigma_yy times the width (ED collisions); analytic: weight above",
        )
        .with(ed)
        .with(weight),
    );
    let title = format!(
        "t = 0: sigma_yy L (ED) and weight above (analytic); largest deviation {:.2} %",
        100.0 * r.hydrostatic_max_rel_err
    );
    plot(&series, &series.observables[0], &title).write_png(path)
}

/// Draws the space-time picture of `sigma_yy` (white at 0, black at
/// `v_max` Pa and above) into `path`.
pub fn write_stress_spacetime(
    st: &SpaceTime,
    v_max: f64,
    t_tick: f64,
    path: &Path,
) -> Result<(), CompareError> {
    let n = st.values.first().map_or(0, Vec::len);
    // A round black level: v_max up to two significant digits.
    let v_max = if v_max > 0.0 && v_max.is_finite() {
        let step = 10f64.powf(v_max.log10().floor() - 1.0);
        (v_max / step).ceil() * step
    } else {
        1.0
    };
    let style = SpaceTimeStyle {
        v_min: 0.0,
        v_max,
        plot_w: (st.times.len() * 6).clamp(200, 900),
        px_per_slice: ((400.0 / n.max(1) as f64).ceil() as usize).clamp(1, 8),
        title: format!("sigma_yy (Pa), {} mm slices", st.dy * 1e3),
        t_tick,
        y_tick: 10e-3,
    };
    render_spacetime(st, &style).write_png(path)
}
