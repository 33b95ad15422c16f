//! Time series from the engines: run a scene in the event-driven engine or
//! the DEM (either mode) and hand a [`Snapshot`] to a closure at each
//! sample time.
//!
//! The event-driven engine stops exactly at each sample time
//! (`Engine::run_until`); the DEM at the step closest to it (within half a
//! step, `dem::Engine::run_until`), so its snapshots carry their own
//! `time`, which is the x to use: the metrics interpolate the reference
//! curve there ([`super::metrics`]).

use super::series::Source;
use crate::error::CompareError;
use scene::{Scene, Snapshot};

/// Runs `scene` in the event-driven engine and calls `f` with the snapshot
/// at each of `times_s` (ascending, s; 0 is the initial state). `obs`
/// receives every collision. Returns the engine's counters.
pub fn sample_ed(
    scene: &Scene,
    params: ed::EdParams,
    times_s: &[f64],
    obs: &mut impl ed::Observer,
    mut f: impl FnMut(&Snapshot),
) -> Result<ed::Stats, CompareError> {
    let mut e = ed::Engine::new(scene, params)?;
    for &t in times_s {
        if t > e.time() {
            e.run_until(t, obs)?;
        }
        f(&e.snapshot());
    }
    Ok(e.stats())
}

/// Runs `scene` in the DEM and calls `f` with the snapshot at the step
/// nearest each of `times_s` (ascending, s). `obs` receives every ended
/// contact. Returns the engine's counters.
pub fn sample_dem(
    scene: &Scene,
    params: dem::DemParams,
    times_s: &[f64],
    obs: &mut impl dem::Observer,
    mut f: impl FnMut(&Snapshot),
) -> Result<dem::Stats, CompareError> {
    let mut e = dem::Engine::new(scene, params)?;
    for &t in times_s {
        e.run_until(t, obs)?;
        f(&e.snapshot());
    }
    Ok(e.stats())
}

/// `n + 1` evenly spaced times from 0 to `t_end` (s).
pub fn times(t_end: f64, n: usize) -> Vec<f64> {
    let n = n.max(1);
    (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
}

/// Samples `scene` at `times_s` in every engine: the event-driven one
/// with `ed`, the DEM reference with `dem` in spring-dashpot mode and, if
/// `native`, rapier's own solver with the same contact duration and step;
/// `f` receives each sample with its source. Returns the event-driven
/// engine's statistics.
pub fn sample_engines(
    scene: &Scene,
    ed: ed::EdParams,
    dem: dem::DemParams,
    native: bool,
    times_s: &[f64],
    mut f: impl FnMut(Source, &Snapshot),
) -> Result<ed::Stats, CompareError> {
    let stats = sample_ed(scene, ed, times_s, &mut (), |s| f(Source::Ed, s))?;
    let spring = dem::DemParams {
        mode: dem::DemMode::SpringDashpot,
        ..dem
    };
    sample_dem(scene, spring, times_s, &mut (), |s| f(Source::Dem, s))?;
    if native {
        let rapier = dem::DemParams {
            mode: dem::DemMode::RapierNative,
            ..dem
        };
        sample_dem(scene, rapier, times_s, &mut (), |s| {
            f(Source::RapierNative, s)
        })?;
    }
    Ok(stats)
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::{Disk, Rect, Vec2};

    #[test]
    fn both_engines_sample_a_free_flight() {
        let mut s = Scene::new(Rect::new(Vec2::splat(-1.0), Vec2::splat(1.0)));
        s.add_disk(Disk::new(Vec2::ZERO, 1e-3, 1e-3).with_vel(Vec2::new(0.1, 0.2)));
        let t = times(1e-3, 4);
        let mut ed_y = Vec::new();
        sample_ed(&s, ed::EdParams::default(), &t, &mut (), |snap| {
            ed_y.push((snap.time, snap.pos[0].y))
        })
        .unwrap();
        let mut dem_y = Vec::new();
        sample_dem(&s, dem::DemParams::default(), &t, &mut (), |snap| {
            dem_y.push((snap.time, snap.pos[0].y))
        })
        .unwrap();
        assert_eq!(ed_y.len(), 5);
        assert_eq!(dem_y.len(), 5);
        for ((te, ye), (td, yd)) in ed_y.iter().zip(&dem_y) {
            // Closed form at each snapshot's own time; the DEM lands within
            // half a step (1e-7 s) of the sample time.
            let y = |t: f64| 0.2 * t - 0.5 * 9.81 * t * t;
            assert!((ye - y(*te)).abs() < 1e-15);
            assert!((yd - y(*td)).abs() < 1e-15);
            assert!((te - td).abs() <= 1e-7);
        }
    }
}
