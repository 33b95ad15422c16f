//! The stress figures of a pipe-fall run: the hydrostatic balance at
//! `t = 0` (`hydrostatic.png`) and the space-time picture of `sigma_yy`
//! (`stress.png`), `docs/pipe-fall.md`, "The stress in the pile".

use super::prep::PrepReport;
use crate::error::CompareError;
use crate::harness::plot::plot;
use crate::harness::{Curve, Observable, Series, Source};
use crate::render::spacetime::{render_spacetime, SpaceTime, SpaceTimeStyle};
use std::path::Path;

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
