//! The crate's error type: every failure of a scenario run, a sweep or the
//! command line, with a message that says what was wrong and what was
//! expected, and the process exit status it maps to.

use ed::Short;
use std::path::{Path, PathBuf};

/// Everything that can go wrong in `compare`.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A `--set key=value` or `--grid` key that the scenario does not have.
    #[error("unknown parameter '{key}' for scenario {scenario}; known parameters: {known}")]
    UnknownParam {
        /// The key given.
        key: String,
        /// The scenario name.
        scenario: String,
        /// The known keys, comma-separated.
        known: String,
    },
    /// A value that does not parse or is out of range.
    #[error("bad value '{value}' for parameter '{key}': expected {expected}")]
    BadValue {
        /// The key.
        key: String,
        /// The value given.
        value: String,
        /// What is allowed, e.g. "a number in [0, 1]".
        expected: String,
    },
    /// A malformed `key=value` (or `key=v1,v2`) argument.
    #[error("malformed argument '{arg}': expected {expected}")]
    Malformed {
        /// The argument given.
        arg: String,
        /// The expected form.
        expected: &'static str,
    },
    /// Parameters that are each valid but not together.
    #[error("inconsistent parameters: {0}")]
    Inconsistent(String),
    /// A scenario name that does not exist.
    #[error("unknown scenario '{name}'; known scenarios: {known}")]
    UnknownScenario {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// A file could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A CSV file could not be written.
    #[error("cannot write CSV {path}: {source}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: csv::Error,
    },
    /// PNG encoding failed.
    #[error("cannot encode PNG: {0}")]
    Png(String),
    /// The packing generator refused its parameters.
    #[error("cannot build the packing: {0}")]
    Packing(#[from] scene::packing::PackingError),
    /// The event-driven engine stopped because the event rate ran away
    /// (inelastic collapse, docs/model.md section 4).
    #[error("{}", collapse_message(*.t_c, *.suggest, source))]
    Collapse {
        /// The TC-model contact duration the run had, s.
        t_c: f64,
        /// A contact duration to suggest, s.
        suggest: f64,
        /// The engine's report.
        source: ed::EdError,
    },
    /// Any other failure of the event-driven engine.
    #[error("the event-driven engine failed: {0}")]
    Engine(#[from] ed::EdError),
    /// The engine's state has overlapping disks: a failed assertion on
    /// the engine (hard disks never overlap).
    #[error("overlap found at t = {} s: {what}; expected none (hard disks): an assertion on the event-driven engine failed, please report it with the run's params.toml", Short(*.time_s))]
    Overlap {
        /// Simulated time, s.
        time_s: f64,
        /// Which pair and how deep.
        what: String,
    },
    /// Some points of a sweep failed (their messages are in the summary).
    #[error("{failed} of {points} sweep points failed; first: {first}")]
    SweepFailed {
        /// Failed points.
        failed: usize,
        /// All points.
        points: usize,
        /// The first failure's message.
        first: String,
    },
    /// `compare sweep merge` found points that have not run (yet).
    #[error("{missing} of {points} sweep points have no result yet ({first}); summary.csv lists them as missing")]
    SweepIncomplete {
        /// Points without a result.
        missing: usize,
        /// All points.
        points: usize,
        /// The first missing point's folder.
        first: String,
    },
    /// A scenario file that cannot be used (not TOML, no `scenario` key,
    /// a value that is not a plain number or word).
    #[error("scenario file {path}: {message}")]
    ScenarioFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it and what was expected.
        message: String,
    },
    /// An error in the settings of a scenario file.
    #[error("in scenario file {path}: {source}")]
    InFile {
        /// The file.
        path: PathBuf,
        /// The error its settings gave.
        source: Box<CompareError>,
    },
    /// The soft-sphere reference failed.
    #[error("the DEM reference failed: {0}")]
    Dem(#[from] dem::DemError),
    /// The parameters could not be written as TOML.
    #[error("cannot write parameters as TOML: {0}")]
    Toml(String),
    /// A checkpoint that cannot be resumed from: missing, truncated,
    /// corrupt, foreign or of another format version.
    #[error("cannot resume from {path}: {message}")]
    Checkpoint {
        /// The checkpoint file (or the folder that should hold one).
        path: PathBuf,
        /// What is wrong with it and what was expected.
        message: String,
    },
    /// The dynamic preparation of the pipe-fall pile did not become
    /// stationary within its cap (`prep_max`).
    #[error("the pile's preparation did not become stationary within {} ms ({windows} windows): the stress profiles of the last two windows differ by chi2 = {chi2:.3} per slice, expected at most {}; raise prep_max, or lengthen prep_window for smaller statistical errors", Short(*.t_ms), Short(*.chi2_max))]
    NotStationary {
        /// Simulated preparation time reached, ms.
        t_ms: f64,
        /// Stationarity windows run.
        windows: usize,
        /// `chi2` of the last two windows.
        chi2: f64,
        /// The largest `chi2` that counts as stationary.
        chi2_max: f64,
    },
    /// An output folder that another `compare` run writes into (its lock,
    /// `crate::output::OutputLock`).
    #[error("output folder {dir} is busy: {message}")]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// Who holds it and what to do.
        message: String,
    },
    /// A run that panicked (a failed assertion), caught so that a sweep's
    /// other points go on.
    #[error(
        "the run stopped on a failed assertion ({0}); please report it with the run's params.toml"
    )]
    Panicked(String),
    /// A run stopped on request (Ctrl-C) after writing a checkpoint; not a
    /// failure, but the run is not complete.
    #[error("interrupted at t = {t_ms} ms{phase}: checkpoint written to {checkpoint}, {tables}; continue with: compare resume {dir}")]
    Interrupted {
        /// Simulated time of the checkpoint, ms.
        t_ms: f64,
        /// `""` in the run proper, `" of the pile's preparation"` during
        /// it (whose clock `t_ms` then is).
        phase: &'static str,
        /// The checkpoint file.
        checkpoint: PathBuf,
        /// What the folder's tables hold: [`TABLES_SO_FAR`] or
        /// [`TABLES_AT_END`].
        tables: &'static str,
        /// The run's output folder.
        dir: PathBuf,
    },
}

impl CompareError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Wraps an event-driven engine error: an inelastic collapse becomes
    /// [`CompareError::Collapse`] suggesting ten times the run's TC contact
    /// duration `t_c` (s), or `fallback` (s) if the TC model was off.
    pub fn from_ed(e: ed::EdError, t_c: f64, fallback: f64) -> Self {
        match e {
            ed::EdError::InelasticCollapse { .. } => Self::Collapse {
                t_c,
                suggest: if t_c > 0.0 { 10.0 * t_c } else { fallback },
                source: e,
            },
            e => Self::Engine(e),
        }
    }

    /// [`CompareError::Panicked`] from a caught panic's payload (its
    /// message when it is text, first line only).
    pub fn panicked(payload: &(dyn std::any::Any + Send)) -> Self {
        let text = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        Self::Panicked(text.lines().next().unwrap_or("").to_string())
    }

    /// A CSV error on `path`.
    pub fn csv(path: &Path, source: csv::Error) -> Self {
        Self::Csv {
            path: path.to_path_buf(),
            source,
        }
    }

    /// The process exit status for this error: 2 for bad user input (as for
    /// command-line usage errors, an unusable checkpoint included), 130 for
    /// a run interrupted by Ctrl-C (128 + SIGINT, the shell's convention),
    /// 1 for a run that failed.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Checkpoint { .. } | Self::Busy { .. } => 2,
            Self::Interrupted { .. } => 130,
            Self::UnknownParam { .. }
            | Self::BadValue { .. }
            | Self::Malformed { .. }
            | Self::Inconsistent(_)
            | Self::UnknownScenario { .. }
            | Self::ScenarioFile { .. } => 2,
            Self::InFile { source, .. } => source.exit_code(),
            _ => 1,
        }
    }
}

/// The collapse message in the scenario's terms: the run's `ed_t_c`, when
/// and how fast the events came, and the `ed_t_c` to rerun with (a longer
/// TC contact time when the model was on, the model switched on when it
/// was off; the collapse guard's ceiling is not a scenario key, so the
/// engine's own advice, in its parameter names, is left out).
fn collapse_message(t_c: f64, suggest: f64, source: &ed::EdError) -> String {
    let what = match source {
        ed::EdError::InelasticCollapse {
            time,
            rate_hz,
            max_rate_hz,
            ..
        } => format!(
            "inelastic collapse at t = {} s, {} events per particle per second, above the collapse guard's ceiling of {}",
            Short(*time),
            Short(*rate_hz),
            Short(*max_rate_hz)
        ),
        other => other.to_string(),
    };
    let hint = if t_c > 0.0 {
        "for a longer TC contact time"
    } else {
        "to switch the TC model on"
    };
    format!(
        "the run collapsed (ed_t_c = {} s): {what}; rerun with --set ed_t_c={} {hint}",
        Short(t_c),
        Short(suggest)
    )
}

/// [`CompareError::Interrupted`] of a run that writes its tables as it
/// goes (pipe-fall).
pub const TABLES_SO_FAR: &str = "CSV files complete up to that time";

/// [`CompareError::Interrupted`] of a run that writes its tables when it
/// ends (the ensembles of short-fall and cooling).
pub const TABLES_AT_END: &str = "tables written when the resumed run ends";
