//! One run of a scenario once its settings are parsed: the typed
//! parameters behind [`Configured`] (what [`super::Scenario::configure`]
//! returns, parsed and validated once), the [`RunOptions`] that drive a run
//! beyond its parameters (frames, checkpoints, early stops;
//! `docs/checkpoints.md`), and the refusal of `compare resume` for a
//! checkpoint no scenario resumes.

use super::{all, ComparisonScenario, Progress};
use crate::checkpoint::{self, CheckpointData};
use crate::error::CompareError;
use crate::harness::Comparison;
use crate::params::ScenarioParams;
use std::marker::PhantomData;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// How a run is driven beyond its parameters: frames, checkpoints and
/// stopping (`compare run pipe-fall --vtk --dump --checkpoint-every T`,
/// Ctrl-C). `Default`: no frames, no checkpoint, never stops early.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Write VTK frames into `OUT/vtk` (`--vtk`).
    pub vtk: bool,
    /// Write extended-XYZ frames into `OUT/xyz` (`--dump`).
    pub dump: bool,
    /// Write a checkpoint at the first sample at or after every multiple of
    /// this simulated time, ms (`--checkpoint-every`; `None`: none).
    pub checkpoint_every_ms: Option<f64>,
    /// Once set (by a Ctrl-C handler), the run stops at the next sample with
    /// a final checkpoint.
    pub stop: Option<&'a AtomicBool>,
    /// Stop after writing this many checkpoints (tests of resume).
    pub stop_after_checkpoints: Option<usize>,
}

impl RunOptions<'_> {
    /// Whether frames or checkpoints are asked for (`--vtk`, `--dump`,
    /// `--checkpoint-every`, `--stop-after-checkpoint`); a stop on request
    /// alone is not.
    pub fn asks_frames_or_checkpoints(&self) -> bool {
        self.vtk
            || self.dump
            || self.checkpoint_every_ms.is_some()
            || self.stop_after_checkpoints.is_some()
    }
}

/// A scenario with its settings parsed and validated: the typed
/// parameters, ready to run (any number of times, from any thread).
pub trait Configured: Send + Sync {
    /// The complete parameters as a TOML document: the run's
    /// `params.toml`.
    fn to_toml(&self) -> Result<String, CompareError>;

    /// Checks `opts` against these parameters without running anything
    /// (a combination the scenario's capabilities allow but its parameters
    /// do not); [`Configured::run`] checks the same. Nothing to check by
    /// default.
    fn check_options(&self, opts: &RunOptions<'_>) -> Result<(), CompareError> {
        let _ = opts;
        Ok(())
    }

    /// Whether the run honours [`RunOptions::stop`] (stops at its next
    /// sample with a checkpoint when asked): then the first Ctrl-C asks it
    /// to stop rather than ending the process. False by default.
    fn stops_on_request(&self) -> bool {
        false
    }

    /// Runs, writing every output into `out` (created if needed), with the
    /// frames, checkpoints and early stops of `opts` that the scenario's
    /// capabilities allow (others are ignored: the command line refuses
    /// them before). Returns the comparison (series, metrics, final
    /// values), or [`CompareError::Interrupted`] for an early stop.
    fn run(
        &self,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError>;
}

/// The parameters of a [`ComparisonScenario`] `T`.
pub(super) struct Compared<T: ComparisonScenario> {
    /// The parameters.
    pub(super) p: <T as ComparisonScenario>::Params,
    scenario: PhantomData<fn() -> T>,
}

impl<T: ComparisonScenario> Compared<T> {
    /// `T`'s parameters from `settings` over the defaults, validated.
    pub(super) fn from_settings(settings: &[(String, String)]) -> Result<Self, CompareError> {
        Ok(Self {
            p: T::Params::from_settings(T::NAME, settings)?,
            scenario: PhantomData,
        })
    }
}

impl<T: ComparisonScenario> Configured for Compared<T> {
    fn to_toml(&self) -> Result<String, CompareError> {
        self.p.to_toml()
    }

    fn stops_on_request(&self) -> bool {
        T::CAPABILITIES.checkpoints
    }

    fn run(
        &self,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        T::compute_with(&self.p, out, progress, opts)
    }
}

/// The refusal to resume from `data`, the checkpoint in `out`, for a
/// scenario that writes no checkpoints (or that no scenario is called):
/// names the scenarios whose runs resume.
pub fn refuse_resume(data: &CheckpointData, out: &Path) -> CompareError {
    let names: Vec<&str> = all()
        .iter()
        .filter(|s| s.capabilities().checkpoints)
        .map(|s| s.name())
        .collect();
    let names = match names.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => "no scenario's".to_string(),
    };
    CompareError::Checkpoint {
        path: checkpoint::path_in(out),
        message: format!(
            "it is a checkpoint of scenario '{}'; only {names} runs resume",
            data.scenario
        ),
    }
}
