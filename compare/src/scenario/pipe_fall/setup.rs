//! The fixed frame of a pipe-fall run: what it keeps of its packing
//! ([`Geometry`]), the frames of the observables derived from it and the
//! parameters ([`Setup`]: the pipe, the slices, the columns, the crack
//! criteria, the sampling schedule) and the change at `t = 0`
//! ([`FallStart`]).

use super::PipeFallParams;
use crate::error::CompareError;
use crate::observables::cracks::CrackParams;
use crate::observables::profile::Slices;
use crate::observables::Pipe;
use serde::{Deserialize, Serialize};

/// What the run keeps of its packing: enough to derive the frames of every
/// observable ([`Setup`]), so that a resumed run needs no packing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// x of the pipe's side walls, m.
    pub x_left: f64,
    pub x_right: f64,
    /// Top of the initial pile, m.
    pub top_m: f64,
    /// Packing fractions of the initial bulk and of the whole pile.
    pub phi_bulk: Option<f64>,
    pub phi_whole: f64,
    /// Gravity, m/s^2.
    pub gravity: [f64; 2],
}

/// The change at `t = 0` (protocol step 2): the bottom wall to remove and
/// the materials to switch on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FallStart {
    /// Scene index of the bottom wall.
    pub bottom: usize,
    /// Disk-disk material.
    pub disk: scene::Material,
    /// Every wall's material, in scene order.
    pub walls: Vec<scene::Material>,
}

/// The frames of the observables: fixed for a run, derived from its
/// parameters and [`Geometry`].
pub struct Setup {
    /// The parameters as TOML (the tables' header lines).
    pub toml: String,
    /// The observables' pipe (on rough walls, between the wall disks' tips).
    pub pipe: Pipe,
    /// Gravity, m/s^2.
    pub g: scene::Vec2,
    /// Mean diameter, m.
    pub d0: f64,
    /// End of the fall, s.
    pub t_end: f64,
    /// The slices of the height profiles.
    pub slices: Slices,
    /// Columns of the velocity profile.
    pub n_cols: usize,
    pub crack_params: CrackParams,
    /// The Fig. 1 panel times, ms.
    pub panel_times_ms: [f64; 5],
    /// Sample times, ms ([`schedule_ms`]).
    pub schedule: Vec<f64>,
}

impl Setup {
    pub fn new(p: &PipeFallParams, geo: &Geometry) -> Result<Self, CompareError> {
        // Rough walls: the observables' pipe ends at the wall disks' tips
        // (docs/rough-walls.md), where disks touch the wall.
        let inset = p.wall_inset_mm() * 1e-3;
        let pipe = Pipe::new(geo.x_left + inset, geo.x_right - inset);
        let g = scene::Vec2::new(geo.gravity[0], geo.gravity[1]);
        let d0 = p.d0_mm * 1e-3;
        // Fixed frames for the profiles: from below the deepest free fall,
        // or the outflow level if that is higher (a disk whose centre
        // passes it leaves), to above the pile (disks start at rest-ish, so
        // none rises more than v_rms^2 / 2g, a micrometre); docs/pipe-fall.md,
        // "Observables".
        let t_end = p.t_end_ms * 1e-3;
        let fall = (0.5 * g.length() * t_end * t_end + 3.0 * p.v_rms_m_s * t_end)
            .min(p.packing().outflow_depth_m);
        let slice = p.slice_mm * 1e-3;
        let y_lo = ((-fall - 2.0 * d0) / slice).floor() * slice;
        let y_hi = geo.top_m + 2.0 * d0;
        let slices = Slices {
            y0: y_lo,
            dy: slice,
            n: ((y_hi - y_lo) / slice).ceil() as usize,
        };
        let n_cols = ((pipe.width() / (p.column_mm * 1e-3)).round() as usize).max(2);
        let mut crack_params = CrackParams::for_diameter(d0, pipe.width());
        crack_params.column_width = pipe.width() / n_cols as f64;
        crack_params.min_gap = p.crack_gap_mm * 1e-3;
        crack_params.min_disks_each_side =
            p.crack_layers * (pipe.width() / d0).round().max(1.0) as usize;
        Ok(Self {
            toml: p.to_toml()?,
            pipe,
            g,
            d0,
            t_end,
            slices,
            n_cols,
            crack_params,
            panel_times_ms: p.panel_times_ms(),
            schedule: schedule_ms(p),
        })
    }

    /// True if `tm` (ms) is one of the Fig. 1 panel times.
    pub fn is_panel_time(&self, tm: f64) -> bool {
        self.panel_times_ms.iter().any(|&pt| (pt - tm).abs() < 2e-9)
    }
}

/// Sample times, ms: every `sample` from 0 to `t_end`, plus the panel
/// times (times closer than a picosecond count as one).
pub fn schedule_ms(p: &PipeFallParams) -> Vec<f64> {
    let n = (p.t_end_ms / p.sample_ms + 1e-9).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 * p.sample_ms).collect();
    t.extend(p.panel_times_ms());
    t.push(p.t_end_ms);
    t.retain(|&x| x <= p.t_end_ms);
    t.sort_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    t
}
