//! What a resume of an ensemble scenario checks before it goes on
//! (docs/checkpoints.md, "Ensemble runs"): the checkpoint's parameters
//! through the checks of a fresh run, its run state's shape, and each
//! engine state it holds.

use super::{batch_after, EnsembleState, BATCH};
use crate::checkpoint::{self, CheckpointData};
use crate::error::CompareError;
use crate::harness::ScenarioFile;
use crate::params::ScenarioParams;
use serde::de::DeserializeOwned;
use std::path::Path;

/// The parameters of a checkpoint's TOML `text`, through the checks of a
/// fresh run of scenario `name`: read as the scenario file `params.toml`
/// is (its ranges, then the combinations), and written back to the same
/// text.
fn checked_params<P: ScenarioParams>(name: &str, text: &str) -> Result<P, CompareError> {
    let file = format!("scenario = \"{name}\"\n{text}");
    let f = ScenarioFile::parse(&file, Path::new("params.toml"))?;
    if f.scenario != name {
        return Err(CompareError::Inconsistent(format!(
            "they name scenario '{}'",
            f.scenario
        )));
    }
    let p = P::from_settings(name, &f.settings)?;
    if p.to_toml()? != text {
        return Err(CompareError::Inconsistent(
            "they are not written as compare writes them".into(),
        ));
    }
    Ok(p)
}

/// What a resume of an ensemble scenario checks before its realizations:
/// the parameters of the checkpoint `data` (of `out`) through the checks of
/// a fresh run of scenario `name` (`seed` and `runs` read from them), its
/// seed, its checkpoint interval, and a run state that decodes, has `runs`
/// realizations and took the samples of `times` (s) up to the checkpoint's
/// time. The error of a refused one names the checkpoint.
pub(crate) fn resumed<P: ScenarioParams, S: DeserializeOwned, R: DeserializeOwned>(
    data: &CheckpointData,
    out: &Path,
    name: &str,
    seed_runs: fn(&P) -> (u64, usize),
    times: fn(&P) -> Vec<f64>,
) -> Result<(P, EnsembleState<S, R>), CompareError> {
    let path = checkpoint::path_in(out);
    let bad = |message: String| CompareError::Checkpoint {
        path: path.clone(),
        message,
    };
    if data.scenario != name {
        return Err(bad(format!(
            "it is a checkpoint of scenario '{}', not of {name}",
            data.scenario
        )));
    }
    let p: P = checked_params(name, &data.params_toml).map_err(|e| {
        bad(format!(
            "its parameters are refused ({e}); expected those of a run that compare starts"
        ))
    })?;
    let (seed, runs) = seed_runs(&p);
    if seed != data.seed {
        return Err(bad(format!(
            "its parameters have seed {seed} but it was written for seed {}",
            data.seed
        )));
    }
    if let Some(dt) = data.checkpoint_every_ms {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(bad(format!(
                "its checkpoint interval is {dt} ms; expected a simulated time > 0 ms"
            )));
        }
    }
    if data.vtk || data.dump || !data.engine.is_empty() {
        return Err(bad(format!(
            "it says it has frames or one engine's state, which {name} checkpoints do not; expected a checkpoint as it was written"
        )));
    }
    let state: EnsembleState<S, R> = checkpoint::decode(&data.state, &path)?;
    check_state(&state, data, &times(&p), runs).map_err(bad)?;
    Ok((p, state))
}

/// Whether the run `state` of the checkpoint `data` was written with the
/// checkpoint's parameters, has fewer than `runs` realizations done and the
/// batch after them in progress, and took the samples at `times` (s) up to
/// the checkpoint's time, before the last; else what is wrong.
fn check_state<S, R>(
    state: &EnsembleState<S, R>,
    data: &CheckpointData,
    times: &[f64],
    runs: usize,
) -> Result<(), String> {
    if state.params_toml != data.params_toml {
        return Err(
            "its run state was written with other parameters than those it holds; expected a checkpoint as it was written".into(),
        );
    }
    let t_ok = match state.next.checked_sub(1) {
        None => data.t_ms == 0.0,
        Some(k) => k + 1 < times.len() && times[k] * 1e3 == data.t_ms,
    };
    let batch = batch_after(state.done.len(), runs).len();
    if !t_ok || state.done.len() >= runs || state.members.len() != batch {
        return Err(format!(
            "its run state ({} realizations done, {} in progress after {} samples) does not fit its parameters ({runs} realizations in batches of {BATCH}, {} samples) and its time {} ms; expected a checkpoint as it was written",
            state.done.len(),
            state.members.len(),
            state.next,
            times.len(),
            data.t_ms
        ));
    }
    Ok(())
}

/// The event-driven engine of checkpoint bytes, holding the run's `n`
/// disks (those in the pipe and those that left) at time `t` s with
/// contact duration `t_c` s; the message says what is wrong.
pub(crate) fn ed_from(bytes: &[u8], n: usize, t: f64, t_c: f64) -> Result<ed::Engine, String> {
    let cp = ed::Checkpoint::from_bytes(bytes)
        .map_err(|e| format!("its engine state does not decode ({e})"))?;
    let e = ed::Engine::from_checkpoint(&cp)
        .map_err(|e| format!("its engine state is refused ({e})"))?;
    let disks = e.snapshot().len() as u64 + e.stats().exits;
    // The engine stops exactly at a sample time; a microsecond is far
    // beyond round-off and far below a sample interval.
    if disks != n as u64 || e.params().t_c != t_c || (e.time() - t).abs() > 1e-6 {
        return Err(format!(
            "its engine state ({disks} disks at t = {} s, t_c = {} s) is not the run's ({n} disks at t = {t} s, t_c = {t_c} s); expected a checkpoint as it was written",
            e.time(),
            e.params().t_c
        ));
    }
    Ok(e)
}

/// The DEM engine of checkpoint bytes, holding the run's `n` disks at
/// the step nearest `t` s with the run's contact duration and steps per
/// contact (`params`); the message says what is wrong.
pub(crate) fn dem_from(
    bytes: &[u8],
    n: usize,
    t: f64,
    params: &dem::DemParams,
) -> Result<dem::Engine, String> {
    let cp = dem::Checkpoint::from_bytes(bytes)
        .map_err(|e| format!("its DEM state does not decode ({e})"))?;
    let e =
        dem::Engine::from_checkpoint(&cp).map_err(|e| format!("its DEM state is refused ({e})"))?;
    let q = e.params();
    let disks = e.snapshot().len() as u64 + e.stats().exits;
    // `dem_to` stops within half a step of the sample time (the picosecond:
    // round-off of the engine's clock).
    let at_sample = (e.time() - t).abs() <= 0.5 * e.dt() + 1e-12;
    if disks != n as u64 || q.t_c != params.t_c || q.dt_fraction != params.dt_fraction || !at_sample
    {
        return Err(format!(
            "its DEM state ({disks} disks at t = {} s, t_c = {} s, dt_fraction = {}) is not the run's ({n} disks at t = {t} s, t_c = {} s, dt_fraction = {}); expected a checkpoint as it was written",
            e.time(),
            q.t_c,
            q.dt_fraction,
            params.t_c,
            params.dt_fraction
        ));
    }
    Ok(e)
}
