//! The ensemble runner of the many-disk scenarios that average
//! realizations (short-fall, cooling): the seeds `seed, seed + 1, ...`,
//! each realization run in parallel, the DEM steps of all of them counted
//! for progress, each engine advanced sample by sample the same way, and
//! the mean with its standard error over the realizations.

use super::{Progress, Steps};
use crate::error::CompareError;
use rayon::prelude::*;
use scene::CollisionRecord;
use std::sync::atomic::AtomicU64;

/// The seeds of `runs` realizations from `seed` on (wrapping).
pub fn seeds(seed: u64, runs: usize) -> Vec<u64> {
    (0..runs as u64).map(|k| seed.wrapping_add(k)).collect()
}

/// The progress counter of `runs` DEM runs to `t_end` s with contact
/// duration `t_c` s and `dt_fraction` steps per contact duration.
pub(crate) fn dem_steps(
    t_end: f64,
    dt_fraction: f64,
    t_c: f64,
    runs: usize,
    progress: &dyn Progress,
) -> Steps<'_> {
    Steps {
        done: AtomicU64::new(0),
        total: (t_end * dt_fraction / t_c).round() as u64 * runs as u64,
        t_end,
        progress,
    }
}

/// Runs `realize` on every item in parallel; the results in item order, or
/// the first error.
pub fn realize<T: Sync, R: Send>(
    items: &[T],
    realize: impl Fn(&T) -> Result<R, CompareError> + Sync + Send,
) -> Result<Vec<R>, CompareError> {
    items.par_iter().map(realize).collect()
}

/// Advances the event-driven engine to `t` s, wrapping an error with
/// [`CompareError::from_ed`] (`t_c` the TC duration the run has,
/// `fallback` the one to suggest if it is off), and returns the largest
/// relative overlap its check finds there (0 for none).
pub fn ed_to(
    engine: &mut ed::Engine,
    t: f64,
    observer: &mut impl ed::Observer,
    t_c: f64,
    fallback: f64,
) -> Result<f64, CompareError> {
    engine
        .run_until(t, observer)
        .map_err(|e| CompareError::from_ed(e, t_c, fallback))?;
    Ok(engine
        .check()
        .iter()
        .map(|o| o.relative())
        .fold(0.0, f64::max))
}

/// Steps the DEM engine to the step nearest `t` s (the last with
/// `time + dt / 2 <= t`), calling `after_step` after each, and adds the
/// steps taken to `steps`.
pub(crate) fn dem_to(
    engine: &mut dem::Engine,
    t: f64,
    observer: &mut impl dem::Observer,
    steps: &Steps<'_>,
    mut after_step: impl FnMut(&dem::Engine),
) -> Result<(), CompareError> {
    let dt = engine.dt();
    let before = engine.stats().steps;
    while engine.time() + 0.5 * dt <= t {
        engine.step(observer)?;
        after_step(engine);
    }
    steps.add(engine.stats().steps - before);
    Ok(())
}

/// Sums the energy that collisions dissipate, J/m.
#[derive(Debug, Default)]
pub struct Dissipated(pub f64);

impl dem::Observer for Dissipated {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.0 += rec.energy_lost;
    }
}

/// Mean and standard error of the mean of `x` (NaN error for fewer than
/// two values).
pub fn mean_sem(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    if x.len() < 2 {
        return (mean, f64::NAN);
    }
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}
