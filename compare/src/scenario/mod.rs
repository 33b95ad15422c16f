//! Scenarios: named, parameterised experiments that the `compare` command
//! runs. Each implements [`Scenario`]: a name, a one-line description, a
//! `--set` parameter table, and [`Scenario::configure`], which parses and
//! validates the settings once into a [`Configured`] value (the typed
//! parameters) whose run writes the outputs into a folder and returns a
//! [`Comparison`]; a scenario that writes checkpoints also resumes from
//! them ([`Scenario::resume`]). [`all`] lists them; adding one is adding a
//! type and a line there.
//!
//! The ED/DEM comparison scenarios implement [`ComparisonScenario`]
//! instead: a parameter type with the shared [`ScenarioParams`] plumbing
//! (defaults, `--set` table, checks, TOML), a name, a description, the
//! `--set` key of the DEM contact duration and a computation that returns
//! a [`Comparison`]; one blanket implementation makes each of them a
//! [`Scenario`] that writes the comparison's outputs (and, if its
//! capabilities say so, frames and checkpoints, and resumes).

pub mod binary_collision;
pub mod chung_ooi;
pub mod cooling;
pub mod ensemble;
pub mod free_fall;
pub mod pipe_fall;
pub mod run;
pub mod short_fall;
pub mod stack;
pub mod wall_friction;

use crate::checkpoint::CheckpointData;
use crate::error::CompareError;
use crate::harness::Comparison;
pub use crate::harness::Summary;
pub use crate::params::ParamInfo;
use crate::params::ScenarioParams;
pub use run::{refuse_resume, Configured, RunOptions};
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
    /// Neither frames nor checkpoints (the default).
    pub const NONE: Capabilities = Capabilities {
        frames: false,
        checkpoints: false,
    };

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
    /// The `--set` key of the parameter a setting's key names (by its key,
    /// a former spelling or its name in `params.toml`); `None` for a key
    /// the scenario does not know.
    fn param_key(&self, key: &str) -> Option<&'static str>;
    /// Parses and validates `key=value` settings over the defaults, once:
    /// the typed parameters, ready to run (or refused, on the first bad
    /// setting).
    fn configure(&self, settings: &[(String, String)])
        -> Result<Box<dyn Configured>, CompareError>;

    /// Checks `key=value` settings without running anything:
    /// [`Scenario::configure`], its result dropped.
    fn check(&self, settings: &[(String, String)]) -> Result<(), CompareError> {
        self.configure(settings).map(|_| ())
    }

    /// The complete parameters that `settings` give, as a TOML document:
    /// [`Configured::to_toml`] of [`Scenario::configure`].
    fn resolved(&self, settings: &[(String, String)]) -> Result<String, CompareError> {
        self.configure(settings)?.to_toml()
    }

    /// Runs with `settings` applied over the defaults, without frames or
    /// checkpoints, writing outputs into `out`: [`Configured::run`] of
    /// [`Scenario::configure`].
    fn run_comparison(
        &self,
        settings: &[(String, String)],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        let c = self
            .configure(settings)?
            .run(out, progress, &RunOptions::default())?;
        Ok(with_units(self, c))
    }

    /// Goes on with the run whose checkpoint `data` was read from `out`,
    /// with the early stops of `opts`, to its end (`compare resume`;
    /// `docs/checkpoints.md`). Default: refused, for a scenario that writes
    /// no checkpoints.
    fn resume(
        &self,
        data: CheckpointData,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        let _ = (progress, opts);
        Err(refuse_resume(&data, out))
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
pub trait ComparisonScenario: Sync + 'static {
    /// The parameters; their field names are the `--set` keys.
    type Params: ScenarioParams + Send + Sync;
    /// Name on the command line, e.g. "free-fall".
    const NAME: &'static str;
    /// One line saying what it does.
    const ABOUT: &'static str;
    /// The `--set` key of the DEM contact duration `t_c` (in s) that
    /// `compare converge` varies.
    const DEM_T_C_KEY: &'static str;
    /// What the run can do besides writing its outputs
    /// ([`Scenario::capabilities`]); nothing by default. A scenario that
    /// writes frames or checkpoints says so here and does it in
    /// [`ComparisonScenario::compute_with`] and
    /// [`ComparisonScenario::resume_from`].
    const CAPABILITIES: Capabilities = Capabilities::NONE;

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

    /// The run with the frames, checkpoints and early stops of `opts` that
    /// [`ComparisonScenario::CAPABILITIES`] allow, its outputs written into
    /// `out`; an early stop is [`CompareError::Interrupted`]. Default:
    /// [`ComparisonScenario::compute_into`] (no frames, no checkpoints).
    fn compute_with(
        p: &Self::Params,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        let _ = opts;
        Self::compute_into(p, out, progress)
    }

    /// Goes on from the checkpoint `data` read from `out`
    /// ([`Scenario::resume`]). Default: refused, for a scenario that writes
    /// no checkpoints.
    fn resume_from(
        data: CheckpointData,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        let _ = (progress, opts);
        Err(refuse_resume(&data, out))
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

    fn param_key(&self, key: &str) -> Option<&'static str> {
        crate::params::lookup(&T::Params::table(), key).map(|q| q.key)
    }

    fn configure(
        &self,
        settings: &[(String, String)],
    ) -> Result<Box<dyn Configured>, CompareError> {
        Ok(Box::new(run::Compared::<T>::from_settings(settings)?))
    }

    fn resume(
        &self,
        data: CheckpointData,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        T::resume_from(data, out, progress, opts)
    }

    fn dem_t_c_key(&self) -> Option<&'static str> {
        Some(T::DEM_T_C_KEY)
    }

    fn capabilities(&self) -> Capabilities {
        T::CAPABILITIES
    }
}

/// `c` with the units of its parameters from `s`'s table (for its JSON).
pub fn with_units<S: Scenario + ?Sized>(s: &S, mut c: Comparison) -> Comparison {
    c.set_param_units(&s.params(), |k| s.param_key(k));
    c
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
