//! The `compare` command line: clap-derived arguments ([`args`]), turned
//! into validated settings and dispatched to a scenario run (by name or
//! from a scenario file, as a table or `--json`), the resumption of a run
//! from its checkpoint, a convergence study, a sweep or a listing. `main.rs`
//! only parses, installs the Ctrl-C handler ([`on_interrupt`]), calls
//! [`execute`] and maps errors to exit statuses
//! ([`CompareError::exit_code`]: 2 for bad input, 1 for a failed run, 130
//! for a run stopped by Ctrl-C).
//!
//! A run (`docs/architecture.md`): the scenario parses and validates its
//! settings once ([`configure`], [`crate::scenario::Scenario::configure`]);
//! the run flags are checked against what the scenario can do
//! ([`crate::scenario::Capabilities`]) and what its parameters allow, and
//! the configured scenario runs. A resumption reads the checkpoint once and
//! hands it to the scenario that wrote it
//! ([`crate::scenario::Scenario::resume`]).
//!
//! Ctrl-C (`docs/checkpoints.md`, [`signals`]): while a run that stops on
//! request is going, the first Ctrl-C asks it to stop at the next sample
//! with a final checkpoint and complete CSV tables; a second one, or one at
//! any other time, ends the process at once with status 130 (every file is
//! written atomically, so none is left half-written).

pub mod args;
mod run;
pub mod signals;
mod sweep;

pub use args::{Cli, Command, SweepMerge};
pub use signals::on_interrupt;

use crate::error::CompareError;
use crate::harness::{file, ScenarioFile};
use crate::params::split_assignment;
use crate::scenario::{self, Configured, Scenario};
use run::{ConvergeArgs, RunFlags, Show};
use std::io::Write;
use std::path::{Path, PathBuf};
use sweep::SweepArgs;

fn settings(args: &[String]) -> Result<Vec<(String, String)>, CompareError> {
    args.iter().map(|a| split_assignment(a)).collect()
}

/// A scenario and the settings to run it with.
pub type Resolved = (Box<dyn Scenario>, Vec<(String, String)>);

/// A scenario, the settings to run it with, and those settings parsed and
/// validated, once.
pub struct Configuration {
    /// The scenario.
    pub scenario: Box<dyn Scenario>,
    /// The settings, as given (a scenario file's, then `--set`).
    pub settings: Vec<(String, String)>,
    /// The settings parsed, ready to run.
    pub configured: Box<dyn Configured>,
}

/// The scenario and settings of a `run` or `converge` argument, configured:
/// a scenario name with its `--set` values, or a scenario file whose
/// settings come first and are overridden by `--set`. Errors in a file's
/// settings name the file. This is the entry point of `compare run` and
/// `compare converge`: every scenario file and `--set` value goes through
/// it.
pub fn configure(arg: &str, set: &[String]) -> Result<Configuration, CompareError> {
    let set = settings(set)?;
    if !file::is_scenario_file(arg) {
        let scenario = scenario::find(arg)?;
        let configured = scenario.configure(&set)?;
        return Ok(Configuration {
            scenario,
            settings: set,
            configured,
        });
    }
    let path = PathBuf::from(arg);
    let text = std::fs::read_to_string(&path).map_err(|e| CompareError::io(&path, e))?;
    configure_text(&text, &path, &set)
}

/// The scenario and settings of a scenario file's text (`path` names it in
/// messages), with `--set` settings (already split into `(key, value)`)
/// applied after the file's, configured: what [`configure`] does once it
/// has read the file.
pub fn configure_text(
    text: &str,
    path: &Path,
    set: &[(String, String)],
) -> Result<Configuration, CompareError> {
    let f = ScenarioFile::parse(text, path)?;
    let in_file = |e: CompareError| CompareError::InFile {
        path: path.to_path_buf(),
        source: Box::new(e),
    };
    let scenario = scenario::find(&f.scenario).map_err(in_file)?;
    // The file's own settings first, so that their errors name the file.
    scenario.configure(&f.settings).map_err(in_file)?;
    // A --set value overrides the file's setting of its parameter, whatever
    // the file's spelling (a params.toml's t_end_ms by --set t_end).
    let all = crate::params::overridden(&f.settings, set, |k| scenario.param_key(k));
    let configured = scenario.configure(&all)?;
    Ok(Configuration {
        scenario,
        settings: all,
        configured,
    })
}

/// The scenario and settings of a `run` or `converge` argument, checked as
/// [`configure`] checks them (the scenario-file tests use it to check the
/// messages users see).
pub fn resolve(arg: &str, set: &[String]) -> Result<Resolved, CompareError> {
    configure(arg, set).map(|c| (c.scenario, c.settings))
}

/// The scenario and settings of a scenario file's text, checked as
/// [`configure_text`] checks them.
pub fn resolve_text(
    text: &str,
    path: &Path,
    set: &[(String, String)],
) -> Result<Resolved, CompareError> {
    configure_text(text, path, set).map(|c| (c.scenario, c.settings))
}

fn io(e: std::io::Error) -> CompareError {
    CompareError::io(std::path::Path::new("standard output"), e)
}

/// `compare list`: every scenario's name and description.
fn list_scenarios(out: &mut dyn Write) -> Result<(), CompareError> {
    let all = scenario::all();
    let w = all.iter().map(|s| s.name().len()).max().unwrap_or(0);
    for s in all {
        writeln!(out, "{:<w$}  {}", s.name(), s.about()).map_err(io)?;
    }
    Ok(())
}

/// `compare params SCENARIO`: its parameters with units, defaults and
/// allowed values.
fn list_params(name: &str, out: &mut dyn Write) -> Result<(), CompareError> {
    let s = scenario::find(name)?;
    writeln!(
        out,
        "{:<13} {:<6} {:<11} {:<40} meaning",
        "key", "unit", "default", "allowed"
    )
    .map_err(io)?;
    for p in s.params() {
        writeln!(
            out,
            "{:<13} {:<6} {:<11} {:<40} {}",
            p.key, p.unit, p.default, p.expected, p.help
        )
        .map_err(io)?;
    }
    Ok(())
}

/// Carries out a parsed command line, writing results for people to `out`.
pub fn execute(cli: Cli, out: &mut dyn Write) -> Result<(), CompareError> {
    match cli.command {
        Command::List => list_scenarios(out),
        Command::Params { scenario } => list_params(&scenario, out),
        Command::Run {
            scenario,
            set,
            out: dir,
            quiet,
            json,
            at,
            vtk,
            dump,
            checkpoint_every,
            stop_after_checkpoint,
        } => run::run(
            &scenario,
            &set,
            dir,
            Show { quiet, json, at },
            RunFlags {
                vtk,
                dump,
                checkpoint_every,
                stop_after_checkpoint,
            },
            out,
        ),
        Command::Resume {
            dir,
            quiet,
            json,
            at,
            stop_after_checkpoint,
        } => run::resume(&dir, Show { quiet, json, at }, stop_after_checkpoint, out),
        Command::Converge {
            scenario,
            tc,
            set,
            metric,
            out: dir,
            quiet,
            json,
        } => run::converge(
            ConvergeArgs {
                scenario,
                tc,
                set,
                metric,
                dir,
                quiet,
                json,
            },
            out,
        ),
        Command::Sweep {
            merge: Some(SweepMerge::Merge { dir }),
            ..
        } => sweep::sweep_merge(&dir, out),
        Command::Sweep {
            merge: None,
            scenario,
            grid,
            list,
            point,
            shard,
            set,
            out: dir,
            threads,
            quiet,
        } => sweep::sweep(
            SweepArgs {
                scenario,
                grid,
                list_only: list,
                one: point,
                shard,
                set,
                dir,
                threads,
                quiet,
            },
            out,
        ),
    }
}
