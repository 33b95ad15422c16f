//! The ensemble runner of the many-disk scenarios that average
//! realizations (short-fall, cooling): the seeds `seed, seed + 1, ...`,
//! each realization run in parallel, the DEM steps of all of them counted
//! for progress, each engine advanced sample by sample the same way, and
//! the mean with its standard error over the realizations.
//!
//! The realizations run in batches of at most `BATCH` consecutive seeds;
//! a batch advances in step, one sample of every realization at a time
//! (`drive`). Between samples a run can stop and write a checkpoint of the
//! finished realizations' records and the batch's engines and samples
//! (docs/checkpoints.md, "Ensemble runs"), from which the scenario's
//! `resume` goes on to the same bytes as an uninterrupted run.

mod resume;

pub(crate) use resume::{dem_from, ed_from, resumed};

/// The [`ComparisonScenario`](super::ComparisonScenario) items of an
/// ensemble scenario: checkpoints (no frames), its run through the
/// module's `run_with` and its resumption through the module's `resume`
/// (docs/checkpoints.md, "Ensemble runs"). Used inside the scenario's
/// `impl ComparisonScenario` block, where `run_with`, `resume`,
/// `Capabilities`, `CheckpointData`, `RunOptions` and `Path` are in scope.
macro_rules! checkpointed_ensemble {
    () => {
        const CAPABILITIES: Capabilities = Capabilities {
            frames: false,
            checkpoints: true,
        };

        fn compute_with(
            p: &Self::Params,
            out: &Path,
            progress: &dyn Progress,
            opts: &RunOptions<'_>,
        ) -> Result<Comparison, CompareError> {
            run_with(p, out, progress, opts)
        }

        fn resume_from(
            data: CheckpointData,
            out: &Path,
            progress: &dyn Progress,
            opts: &RunOptions<'_>,
        ) -> Result<Comparison, CompareError> {
            resume(&data, out, progress, opts)
        }
    };
}
pub(crate) use checkpointed_ensemble;

use super::RunOptions;
use super::{Progress, Steps};
use crate::checkpoint::{self, CheckpointData};
use crate::error::CompareError;
use crate::harness::Comparison;
use rayon::prelude::*;
use scene::CollisionRecord;
use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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

/// How many realizations are in progress at once, at most: the
/// realizations run in batches of consecutive seeds, so memory holds this
/// many realizations' engines whatever `runs` is (and the finished ones'
/// records). The default ensembles (8 and 4 realizations) are one batch.
pub(crate) const BATCH: usize = 16;

/// A realization in progress: its engines, sampled at the run's times.
pub(crate) trait Member: Send + Sized {
    /// What a checkpoint keeps of it.
    type Saved: Serialize + DeserializeOwned;
    /// What it leaves once every sample is taken.
    type Record: Serialize + DeserializeOwned;
    /// Advances its engines to the sample time `t` s and samples them.
    fn sample(&mut self, t: f64, steps: &Steps<'_>) -> Result<(), CompareError>;
    /// Its state at the sample just taken, for a checkpoint.
    fn save(&self) -> Result<Self::Saved, CompareError>;
    /// DEM steps taken so far (for the progress counter of a resumed run).
    fn dem_steps(&self) -> u64;
    /// DEM steps a finished realization took.
    fn record_steps(r: &Self::Record) -> u64;
    /// Its record, once every sample is taken.
    fn finish(self) -> Self::Record;
}

/// An ensemble run in progress: the finished realizations' records, in
/// seed order, then the batch in progress (the realizations after them)
/// and the samples it has taken.
pub(crate) struct Ensemble<M: Member> {
    pub done: Vec<M::Record>,
    pub batch: Vec<M>,
    pub next: usize,
}

impl<M: Member> Ensemble<M> {
    /// A run that has not begun.
    pub fn new() -> Self {
        Self {
            done: Vec::new(),
            batch: Vec::new(),
            next: 0,
        }
    }
}

/// The realizations of the batch that follows `done` finished ones, of
/// `runs`.
pub(crate) fn batch_after(done: usize, runs: usize) -> std::ops::Range<usize> {
    done..(done + BATCH).min(runs)
}

/// The run state of an ensemble checkpoint (the `state` of its
/// [`CheckpointData`]): the parameters it was written with, the finished
/// realizations' records, the samples taken by the batch in progress and
/// its realizations' states, in seed order.
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct EnsembleState<S, R> {
    /// The parameters as TOML, as the checkpoint's `params_toml` (which a
    /// resume must find unchanged: the state is of the run they give).
    pub params_toml: String,
    /// The finished realizations' records.
    pub done: Vec<R>,
    /// Samples taken by every realization of the batch.
    pub next: usize,
    /// The batch's realizations' states.
    pub members: Vec<S>,
}

/// [`EnsembleState`] as it is written (the same encoding), borrowing.
#[derive(Serialize)]
struct StateOut<'a, S, R> {
    params_toml: &'a str,
    done: &'a [R],
    next: usize,
    members: Vec<S>,
}

/// Where and for what an ensemble run writes its checkpoints.
pub(crate) struct Checkpoints<'a> {
    /// The output folder.
    pub out: &'a Path,
    /// The scenario's name.
    pub scenario: &'static str,
    /// The parameters as TOML (what `params.toml` holds after its first
    /// line).
    pub params_toml: String,
    /// The seed of the first realization.
    pub seed: u64,
}

impl<'a> Checkpoints<'a> {
    /// Where a run of `scenario` with parameters `p`, its first seed
    /// `seed`, into `out` writes its checkpoints.
    pub fn of(
        scenario: &'static str,
        p: &impl crate::params::ScenarioParams,
        seed: u64,
        out: &'a Path,
    ) -> Result<Self, CompareError> {
        Ok(Self {
            out,
            scenario,
            params_toml: p.to_toml()?,
            seed,
        })
    }

    /// The start of a fresh run: `params.toml` first, and an earlier run's
    /// checkpoint removed.
    pub fn start_fresh(&self) -> Result<(), CompareError> {
        self.write_params()?;
        remove_checkpoint(self.out)
    }

    /// Writes `params.toml`, as the finished run writes it.
    pub fn write_params(&self) -> Result<(), CompareError> {
        crate::output::create_dir(self.out)?;
        let file = Comparison::new(self.scenario, self.params_toml.clone()).scenario_file();
        crate::output::write_text(&self.out.join("params.toml"), &file)
    }

    /// Writes the checkpoint of `run`, whose batch's last sample is at
    /// `t_ms` (0 before the first).
    fn write<M: Member>(
        &self,
        run: &Ensemble<M>,
        t_ms: f64,
        every_ms: Option<f64>,
    ) -> Result<PathBuf, CompareError> {
        let state = StateOut {
            params_toml: &self.params_toml,
            done: &run.done,
            next: run.next,
            members: run
                .batch
                .iter()
                .map(M::save)
                .collect::<Result<Vec<_>, _>>()?,
        };
        CheckpointData {
            scenario: self.scenario.into(),
            compare_version: env!("CARGO_PKG_VERSION").into(),
            params_toml: self.params_toml.clone(),
            seed: self.seed,
            t_ms,
            checkpoint_every_ms: every_ms,
            vtk: false,
            dump: false,
            engine: Vec::new(),
            state: checkpoint::encode(&state)?,
        }
        .write(self.out)
    }
}

/// Removes the checkpoint of `out`, if there is one: a complete run does
/// not need it, and a new run must not leave an older run's checkpoint
/// beside its outputs.
pub(crate) fn remove_checkpoint(out: &Path) -> Result<(), CompareError> {
    let path = checkpoint::path_in(out);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CompareError::io(&path, e)),
        _ => Ok(()),
    }
}

/// `opts` for the resumption of the run of checkpoint `data`: its
/// checkpoint interval is the checkpoint's.
pub(crate) fn resumed_options<'o>(data: &CheckpointData, opts: &RunOptions<'o>) -> RunOptions<'o> {
    RunOptions {
        checkpoint_every_ms: data.checkpoint_every_ms,
        ..*opts
    }
}

/// The refusal of the checkpoint in `out` whose run state does not fit
/// its parameters; the message says what.
pub(crate) fn unfit(out: &Path) -> impl Fn(String) -> CompareError + '_ {
    move |message| CompareError::Checkpoint {
        path: checkpoint::path_in(out),
        message,
    }
}

/// The first multiple of the checkpoint interval `every` (ms) after `tm`
/// (ms; times within a picosecond of a multiple count as on it); `None`
/// without an interval.
fn next_after(every: Option<f64>, tm: f64) -> Option<f64> {
    every.map(|dt| ((tm + 1e-9) / dt).floor() * dt + dt)
}

/// The progress counter of a run whose realizations have taken DEM steps
/// already (a resumed run): `steps` with those counted.
pub(crate) fn count_done<'a, M: Member>(steps: Steps<'a>, run: &Ensemble<M>) -> Steps<'a> {
    let done: u64 = run.done.iter().map(M::record_steps).sum();
    let batch: u64 = run.batch.iter().map(M::dem_steps).sum();
    steps.done.store(done + batch, Ordering::Relaxed);
    steps
}

/// How a run checkpoints: where, its options, and whether it is fresh (a
/// run that has not begun, not a resumed one).
pub(crate) type Checkpointing<'a> = (&'a Checkpoints<'a>, &'a RunOptions<'a>, bool);

/// Runs the realizations left of `runs`, batch by batch (`start` builds
/// the realizations of a range at `t = 0`, [`batch_after`]), each batch
/// sampled at `times` s, all its realizations in parallel for each sample,
/// with the checkpoints and early stops of the options when `ck` is given:
/// a checkpoint at the first sample at or after every
/// `checkpoint_every_ms` of a batch (never at its last sample), and one
/// before the first sample of a fresh run that may stop or checkpoint, not
/// counted in `stop_after_checkpoints`. The stop flag is polled after
/// every sample. `None` once every realization is finished; else the time
/// (ms) and the checkpoint of the early stop.
pub(crate) fn drive<M: Member>(
    run: &mut Ensemble<M>,
    runs: usize,
    start: &dyn Fn(std::ops::Range<usize>) -> Result<Vec<M>, CompareError>,
    times: &[f64],
    steps: &Steps<'_>,
    ck: Option<Checkpointing<'_>>,
) -> Result<Option<(f64, PathBuf)>, CompareError> {
    let mut fresh = ck.is_some_and(|(_, _, f)| f);
    let mut written = 0;
    while run.done.len() < runs {
        if run.batch.is_empty() {
            run.batch = start(batch_after(run.done.len(), runs))?;
            run.next = 0;
        }
        if let Some((c, o, _)) = ck.filter(|_| std::mem::take(&mut fresh)) {
            if o.stop.is_some() || o.checkpoint_every_ms.is_some() {
                c.write(run, 0.0, o.checkpoint_every_ms)?;
            }
        }
        if let Some(end) = drive_batch(run, times, steps, ck, &mut written)? {
            return Ok(Some(end));
        }
        run.done.extend(run.batch.drain(..).map(M::finish));
    }
    Ok(None)
}

/// Takes the samples at `times[run.next..]` of the batch in progress (the
/// checkpoints and stops of [`drive`], counted in `written`).
fn drive_batch<M: Member>(
    run: &mut Ensemble<M>,
    times: &[f64],
    steps: &Steps<'_>,
    ck: Option<Checkpointing<'_>>,
    written: &mut usize,
) -> Result<Option<(f64, PathBuf)>, CompareError> {
    let every = ck.and_then(|(_, o, _)| o.checkpoint_every_ms);
    let mut next_checkpoint = match run.next {
        0 => every,
        k => next_after(every, times[k - 1] * 1e3),
    };
    while run.next < times.len() {
        let t = times[run.next];
        run.batch
            .par_iter_mut()
            .map(|m| m.sample(t, steps))
            .collect::<Result<Vec<()>, _>>()?;
        run.next += 1;
        let Some((c, o, _)) = ck.filter(|_| run.next < times.len()) else {
            continue;
        };
        let tm = t * 1e3;
        let stop = o.stop.is_some_and(|s| s.load(Ordering::SeqCst));
        if !(stop || next_checkpoint.is_some_and(|tc| tm + 1e-9 >= tc)) {
            continue;
        }
        let path = c.write(run, tm, every)?;
        *written += 1;
        next_checkpoint = next_after(every, tm);
        if stop || o.stop_after_checkpoints.is_some_and(|n| *written >= n) {
            return Ok(Some((tm, path)));
        }
    }
    Ok(None)
}

/// The error of a run stopped early at `t_ms` with the checkpoint `path`
/// in `out` (what `compare run` reports for pipe-fall's).
pub(crate) fn interrupted(t_ms: f64, path: PathBuf, out: &Path) -> CompareError {
    CompareError::Interrupted {
        t_ms,
        phase: "",
        checkpoint: path,
        tables: crate::error::TABLES_AT_END,
        dir: out.to_path_buf(),
    }
}
