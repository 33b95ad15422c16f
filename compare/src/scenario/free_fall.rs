//! `free-fall`: a disk thrown under gravity with no contacts, against the
//! closed form `r(t) = r0 + v0 t + g t^2 / 2`, `v(t) = v0 + g t`,
//! `w(t) = w0` (docs/model.md section 2).
//!
//! A sanity case for the time axis of every engine: the event-driven
//! engine moves disks on the exact parabola; the DEM's velocity Verlet is
//! exact for a constant force (its position update `x + v dt + a dt^2 / 2`
//! is the parabola's Taylor series, which ends there), so both should agree
//! with the closed form to round-off. rapier's own integrator is
//! symplectic Euler (velocity first, then position with the new velocity),
//! which puts the position off by `g t h / 2` after a time `t` for a step
//! `h`: a first-order error. rapier runs its step as four substeps (its
//! default four solver iterations), `h = dt / 4`, so the lag expected is
//! `g t dt / 8`; the run reports the measured ratio.
//!
//! Observables against time (ms): the displacement `x - x0`, `y - y0`
//! (mm), the vertical velocity and the spin.

use super::{ComparisonScenario, Progress};
use crate::error::CompareError;
use crate::harness::sample::{sample_engines, times};
use crate::harness::{Comparison, Observable, Series, Source};
use crate::params::groups::{self, set_bool, DemRole};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::{Disk, Rect, Scene, Snapshot, Vec2};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every parameter of a free-fall run. Field names are the `--set` keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FreeFallParams {
    /// Disk diameter, mm. Default 1.
    pub d: f64,
    /// Initial horizontal velocity, m/s. Default 0.05.
    pub vx0: f64,
    /// Initial vertical velocity, m/s. Default 0.1 (upwards).
    pub vy0: f64,
    /// Initial spin, rad/s. Default 10.
    #[serde(alias = "w0")]
    pub spin0: f64,
    /// Duration, ms. Default 40.
    #[serde(rename = "t_end")]
    pub t_end_ms: f64,
    /// Samples (plus the initial state). Default 40.
    pub samples: usize,
    /// DEM contact duration `t_c` (it sets the step), s. Default 1e-5.
    #[serde(rename = "dem_t_c", alias = "t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    #[serde(alias = "dt_fraction")]
    pub dem_dt_fraction: f64,
    /// Also run rapier's own solver. Default true.
    pub native: bool,
}

impl Default for FreeFallParams {
    fn default() -> Self {
        Self {
            d: 1.0,
            vx0: 0.05,
            vy0: 0.1,
            spin0: 10.0,
            t_end_ms: 40.0,
            samples: 40,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
            native: true,
        }
    }
}

const SPEED: Range = Range::closed(-100.0, 100.0);

impl ScenarioParams for FreeFallParams {
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            vec![
                p(
                    "d",
                    Unit::Mm,
                    "disk diameter",
                    F64(|p| &mut p.d, crate::params::groups::DIAMETER_MM),
                ),
                p(
                    "vx0",
                    Unit::MPerS,
                    "initial horizontal velocity",
                    F64(|p| &mut p.vx0, SPEED),
                ),
                p(
                    "vy0",
                    Unit::MPerS,
                    "initial vertical velocity",
                    F64(|p| &mut p.vy0, SPEED),
                ),
                p(
                    "spin0",
                    Unit::RadPerS,
                    "initial spin",
                    F64(|p| &mut p.spin0, Range::closed(-1e6, 1e6)),
                )
                .formerly(&["w0"]),
                p(
                    "t_end",
                    Unit::Ms,
                    "duration",
                    F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e4)),
                ),
                p(
                    "samples",
                    Unit::None,
                    "samples",
                    Count(|p| &mut p.samples, 1, 100_000),
                ),
            ],
            groups::dem_contact(
                DemRole::Impacts,
                |p| &mut p.dem_t_c_s,
                |p| &mut p.dem_dt_fraction,
            ),
            vec![groups::native(|p, v| set_bool(&mut p.native, v))],
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

impl FreeFallParams {
    /// The scene: one disk at the origin in a domain the flight stays in.
    pub fn scene(&self) -> Scene {
        let t = self.t_end_ms * 1e-3;
        let reach = self.vx0.abs().max(self.vy0.abs()) * t + scene::G_STANDARD * t * t + 0.01;
        let mut s = Scene::new(Rect::new(Vec2::splat(-reach), Vec2::splat(reach)));
        s.add_disk(
            Disk::with_density(Vec2::ZERO, 0.5e-3 * self.d, scene::GLASS_DENSITY)
                .with_vel(Vec2::new(self.vx0, self.vy0))
                .with_spin(self.spin0),
        );
        s
    }

    fn dem(&self, mode: dem::DemMode) -> dem::DemParams {
        dem::DemParams {
            t_c: self.dem_t_c_s,
            dt_fraction: self.dem_dt_fraction,
            mode,
            ..dem::DemParams::default()
        }
    }
}

/// The free-fall run, without writing anything.
pub fn compute(p: &FreeFallParams) -> Result<Comparison, CompareError> {
    let started = Instant::now();
    let mut c = Comparison::new("free-fall", p.to_toml()?);
    let scene = p.scene();
    let g = scene.gravity;
    let (v0, w0) = (scene.disks[0].vel, scene.disks[0].spin);
    let t_end = p.t_end_ms * 1e-3;
    // Relative errors against the largest closed-form magnitude where the
    // value itself is smaller (x, y and v_y start at or cross 0).
    let peak = |f: &dyn Fn(f64) -> f64| {
        times(t_end, 1000)
            .into_iter()
            .map(|t| f(t).abs())
            .fold(0.0, f64::max)
    };
    let mut s = Series::new("flight", "a disk thrown under gravity", "t", "ms");
    s.add(
        Observable::new("x", "mm", "horizontal displacement").with_scale(peak(&|t| v0.x * t * 1e3)),
    );
    s.add(
        Observable::new("y", "mm", "vertical displacement")
            .with_scale(peak(&|t| (v0.y * t + 0.5 * g.y * t * t) * 1e3)),
    );
    s.add(Observable::new("vy", "m/s", "vertical velocity").with_scale(peak(&|t| v0.y + g.y * t)));
    s.add(Observable::new("spin", "rad/s", "spin").with_scale(w0.abs().max(1.0)));
    let push = |s: &mut Series, src: Source, snap: &Snapshot| {
        let t = snap.time * 1e3;
        let r = snap.pos[0];
        for (k, y) in [
            ("x", r.x * 1e3),
            ("y", r.y * 1e3),
            ("vy", snap.vel[0].y),
            ("spin", snap.spin[0]),
        ] {
            s.observable_mut(k).expect("added above").push(src, t, y);
        }
    };
    let ts = times(t_end, p.samples);
    for &t in &ts {
        let snap = Snapshot {
            time: t,
            id: vec![0],
            pos: vec![v0 * t + 0.5 * g * t * t],
            vel: vec![v0 + g * t],
            spin: vec![w0],
            radius: vec![scene.disks[0].radius()],
            mass: vec![scene.disks[0].mass],
        };
        push(&mut s, Source::Analytic, &snap);
    }
    sample_engines(
        &scene,
        ed::EdParams::default(),
        p.dem(dem::DemMode::SpringDashpot),
        p.native,
        &ts,
        |src, snap| push(&mut s, src, snap),
    )?;
    c.add_series(s);
    c.compare(Source::Ed, Source::Analytic)
        .compare(Source::Dem, Source::Analytic)
        .compare(Source::RapierNative, Source::Analytic)
        .compare(Source::Dem, Source::Ed);
    let dt = p.dem(dem::DemMode::SpringDashpot).dt();
    if let (Some(native), Some(exact)) = (
        c.series("flight")
            .and_then(|s| s.observable("y"))
            .and_then(|o| o.curve(Source::RapierNative))
            .and_then(|cv| cv.last()),
        c.series("flight")
            .and_then(|s| s.observable("y"))
            .and_then(|o| o.curve(Source::Analytic)),
    ) {
        if let Some(y) = exact.at(native.0) {
            let lag_mm = native.1 - y;
            let unit_mm = g.length() * native.0 * 1e-3 * dt * 1e3;
            c.text.push(format!(
                "rapier-native's height at {:.3} ms lags by {:.4e} mm = {:.4} g t dt (symplectic Euler with four substeps: 1/8)",
                native.0,
                -lag_mm,
                -lag_mm / unit_mm
            ));
        }
    }
    c.wall_s = started.elapsed().as_secs_f64();
    Ok(c)
}

/// The free-fall scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct FreeFall;

impl ComparisonScenario for FreeFall {
    type Params = FreeFallParams;
    const NAME: &'static str = "free-fall";
    const ABOUT: &'static str =
        "sanity: a disk thrown under gravity against r0 + v0 t + g t^2/2 in every engine";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(p: &FreeFallParams, _progress: &dyn Progress) -> Result<Comparison, CompareError> {
        compute(p)
    }
}
