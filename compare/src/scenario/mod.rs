//! Scenarios: named, parameterised experiments that the `compare` command
//! runs. Each implements [`Scenario`]: a name, a one-line description, a
//! `--set` parameter table and a run that writes its outputs into a folder
//! and returns a [`Summary`]. [`all`] lists them; adding one is adding a
//! type and a line there.
//!
//! The ED/DEM comparison scenarios implement [`ComparisonScenario`]
//! instead: a parameter type with the shared [`ScenarioParams`] plumbing
//! (defaults, `--set` table, checks, TOML), a name, a description, the
//! `--set` key of the DEM contact duration and a computation that returns
//! a [`Comparison`]; one blanket implementation makes each of them a
//! [`Scenario`] that writes the comparison's outputs.

pub mod binary_collision;
pub mod chung_ooi;
pub mod cooling;
pub mod ensemble;
pub mod free_fall;
pub mod pipe_fall;
pub mod short_fall;
pub mod stack;
pub mod wall_friction;

use crate::error::CompareError;
use crate::harness::Comparison;
pub use crate::harness::Summary;
pub use crate::params::ParamInfo;
use crate::params::ScenarioParams;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// Receives progress reports of a running scenario. `()` ignores them.
pub trait Progress: Sync {
    /// Simulated time `t_s` of `t_end_s` reached, after `events` engine events.
    fn update(&self, t_s: f64, t_end_s: f64, events: u64) {
        let _ = (t_s, t_end_s, events);
    }
}

impl Progress for () {}

/// Counts engine steps of runs that go on in parallel (the realizations of
/// a scenario) and reports the fraction of the total as simulated time.
pub(crate) struct Steps<'a> {
    /// Steps done so far.
    pub(crate) done: AtomicU64,
    /// Steps of all the runs together.
    pub(crate) total: u64,
    /// Simulated time of one run, s.
    pub(crate) t_end: f64,
    /// Where the reports go.
    pub(crate) progress: &'a dyn Progress,
}

impl Steps<'_> {
    /// Adds `n` steps and reports.
    pub(crate) fn add(&self, n: u64) {
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        self.progress.update(
            self.t_end * done as f64 / self.total.max(1) as f64,
            self.t_end,
            done,
        );
    }
}

/// What a scenario's run can do besides writing its outputs: the `run`
/// flags that need it are refused for a scenario without it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    /// Writes frames of its samples (`--vtk`, `--dump`).
    pub frames: bool,
    /// Writes checkpoints and resumes from them (`--checkpoint-every`,
    /// `--stop-after-checkpoint`, `compare resume`).
    pub checkpoints: bool,
}

impl Capabilities {
    /// Frames and checkpoints.
    pub const ALL: Capabilities = Capabilities {
        frames: true,
        checkpoints: true,
    };
}

/// A named experiment.
pub trait Scenario: Sync {
    /// Name on the command line, e.g. "pipe-fall".
    fn name(&self) -> &'static str;
    /// One line saying what it does.
    fn about(&self) -> &'static str;
    /// The parameters `--set` accepts, with defaults.
    fn params(&self) -> Vec<ParamInfo>;
    /// Checks `key=value` settings without running anything.
    fn check(&self, settings: &[(String, String)]) -> Result<(), CompareError>;
    /// The `--set` key of the parameter a setting's key names (by its key,
    /// a former spelling or its name in `params.toml`); `None` for a key
    /// the scenario does not know.
    fn param_key(&self, key: &str) -> Option<&'static str>;
    /// The complete parameters that `settings` give, as a TOML document.
    fn resolved(&self, settings: &[(String, String)]) -> Result<String, CompareError>;
    /// Runs with `settings` applied over the defaults, writing outputs into
    /// `out` (created if needed).
    fn run(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Summary, CompareError>;

    /// Runs like [`Scenario::run`] and returns the whole comparison
    /// (series, metrics, final values) for tables and `--json`. Comparison
    /// scenarios override it (and implement `run` as its
    /// [`Comparison::summary`]); the default wraps `run`'s summary in a
    /// comparison without series.
    fn run_comparison(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        let params = self.resolved(settings)?;
        let summary = self.run(settings, out, progress)?;
        Ok(Comparison::from_summary(self.name(), params, summary))
    }

    /// The `--set` key of the DEM contact duration `t_c` (in s) that
    /// `compare converge` varies; `None` (the default) if the scenario has
    /// no DEM run.
    fn dem_t_c_key(&self) -> Option<&'static str> {
        None
    }

    /// What the run can do besides writing its outputs; nothing by
    /// default.
    fn capabilities(&self) -> Capabilities {
        Capabilities::default()
    }

    /// Settings `compare converge` applies before the user's (a scenario
    /// that runs one engine by default says here how to run both); none
    /// by default.
    fn converge_settings(&self) -> Vec<(String, String)> {
        Vec::new()
    }
}

/// A scenario that compares engines and returns a [`Comparison`]; the
/// blanket implementation below makes it a [`Scenario`] (parameters from
/// [`ScenarioParams`], outputs from [`Comparison::write_outputs`]).
pub trait ComparisonScenario: Sync {
    /// The parameters; their field names are the `--set` keys.
    type Params: ScenarioParams;
    /// Name on the command line, e.g. "free-fall".
    const NAME: &'static str;
    /// One line saying what it does.
    const ABOUT: &'static str;
    /// The `--set` key of the DEM contact duration `t_c` (in s) that
    /// `compare converge` varies.
    const DEM_T_C_KEY: &'static str;

    /// The run, without writing anything.
    fn compute(p: &Self::Params, progress: &dyn Progress) -> Result<Comparison, CompareError>;

    /// The run, with its outputs written into `out` (created if needed).
    /// Default: [`ComparisonScenario::compute`], then
    /// [`Comparison::write_outputs`].
    fn compute_into(
        p: &Self::Params,
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        let c = Self::compute(p, progress)?;
        c.write_outputs(out)?;
        Ok(c)
    }
}

impl<T: ComparisonScenario> Scenario for T {
    fn name(&self) -> &'static str {
        T::NAME
    }

    fn about(&self) -> &'static str {
        T::ABOUT
    }

    fn params(&self) -> Vec<ParamInfo> {
        T::Params::infos()
    }

    fn check(&self, settings: &[(String, String)]) -> Result<(), CompareError> {
        T::Params::from_settings(T::NAME, settings).map(|_| ())
    }

    fn param_key(&self, key: &str) -> Option<&'static str> {
        crate::params::lookup(&T::Params::table(), key).map(|q| q.key)
    }

    fn resolved(&self, settings: &[(String, String)]) -> Result<String, CompareError> {
        T::Params::from_settings(T::NAME, settings)?.to_toml()
    }

    fn run(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Summary, CompareError> {
        Ok(self.run_comparison(settings, out, progress)?.summary())
    }

    fn run_comparison(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        let p = T::Params::from_settings(T::NAME, settings)?;
        T::compute_into(&p, out, progress)
    }

    fn dem_t_c_key(&self) -> Option<&'static str> {
        Some(T::DEM_T_C_KEY)
    }
}

/// Every scenario.
pub fn all() -> Vec<Box<dyn Scenario>> {
    vec![
        Box::new(binary_collision::BinaryCollision),
        Box::new(pipe_fall::PipeFall),
        Box::new(wall_friction::WallFriction),
        Box::new(short_fall::ShortFall),
        Box::new(cooling::Cooling),
        Box::new(free_fall::FreeFall),
        Box::new(stack::Stack),
        Box::new(chung_ooi::ChungOoi),
    ]
}

/// The scenario called `name`.
pub fn find(name: &str) -> Result<Box<dyn Scenario>, CompareError> {
    let known = all();
    let names: Vec<&str> = known.iter().map(|s| s.name()).collect();
    let joined = names.join(", ");
    known
        .into_iter()
        .find(|s| s.name() == name)
        .ok_or(CompareError::UnknownScenario {
            name: name.into(),
            known: joined,
        })
}
