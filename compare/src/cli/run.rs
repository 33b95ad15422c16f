//! `compare run`, `compare resume` and `compare converge`: the progress
//! bar, the run flags checked against what the scenario can do
//! ([`crate::scenario::Capabilities`]), the run of the configured
//! scenario, and the printing of its comparison.

use super::signals::{Listening, STOP};
use super::{configure, io};
use crate::checkpoint::CheckpointData;
use crate::converge::Convergence;
use crate::error::CompareError;
use crate::harness::{Comparison, MetricKind};
use crate::output::OutputLock;
use crate::scenario::{self, Capabilities, Progress, RunOptions, Scenario};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::Instant;

/// A progress bar on stderr: simulated time and events per second.
pub(super) struct Bar {
    pub(super) bar: ProgressBar,
    /// Wall time and event count of the first report (the run's t = 0
    /// after set-up, or the checkpoint of a resumed run).
    start: OnceLock<(Instant, u64)>,
}

impl Bar {
    pub(super) fn new(quiet: bool) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(1000),
            if quiet {
                ProgressDrawTarget::hidden()
            } else {
                ProgressDrawTarget::stderr()
            },
        );
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {msg}")
                .expect("the template is valid")
                .progress_chars("=> "),
        );
        Self {
            bar,
            start: OnceLock::new(),
        }
    }
}

impl Progress for Bar {
    fn update(&self, t_s: f64, t_end_s: f64, events: u64) {
        let (start, events0) = *self.start.get_or_init(|| (Instant::now(), events));
        let rate = events.saturating_sub(events0) as f64 / start.elapsed().as_secs_f64().max(1e-9);
        self.bar
            .set_position((1000.0 * t_s / t_end_s).round() as u64);
        self.bar.set_message(format!(
            "t = {:.2} / {} ms, {:.2} M events/s",
            t_s * 1e3,
            t_end_s * 1e3,
            rate / 1e6
        ));
    }
}

/// How a command shows its result: with or without the progress bar, as
/// JSON or as the table (at `at`, or each curve's last value).
#[derive(Debug, Clone, Copy)]
pub(super) struct Show {
    /// No progress bar.
    pub(super) quiet: bool,
    /// One JSON object instead of the table.
    pub(super) json: bool,
    /// The table's values at this x.
    pub(super) at: Option<f64>,
}

/// The `run` flags for frames and checkpoints.
#[derive(Debug, Clone, Copy)]
pub(super) struct RunFlags {
    /// `--vtk`.
    pub(super) vtk: bool,
    /// `--dump`.
    pub(super) dump: bool,
    /// `--checkpoint-every`, ms.
    pub(super) checkpoint_every: Option<f64>,
    /// `--stop-after-checkpoint`.
    pub(super) stop_after_checkpoint: Option<usize>,
}

/// The scenarios that can do what `has` asks, as said in messages: "the
/// pipe-fall scenario (the only one that writes frames)".
fn able(has: impl Fn(Capabilities) -> bool, what: &str) -> String {
    let names: Vec<&str> = scenario::all()
        .iter()
        .filter(|s| has(s.capabilities()))
        .map(|s| s.name())
        .collect();
    match names.as_slice() {
        [one] => format!("the {one} scenario (the only one that {what})"),
        many => format!("one of the scenarios that {what}: {}", many.join(", ")),
    }
}

/// The flag of `f` that scenario capabilities `caps` refuse, with the
/// scenarios that would take it.
fn refused_flag(caps: Capabilities, f: &RunFlags) -> Option<(&'static str, String)> {
    if (f.vtk || f.dump) && !caps.frames {
        let key = if f.vtk { "--vtk" } else { "--dump" };
        return Some((key, able(|c| c.frames, "writes frames")));
    }
    if (f.checkpoint_every.is_some() || f.stop_after_checkpoint.is_some()) && !caps.checkpoints {
        let key = if f.checkpoint_every.is_some() {
            "--checkpoint-every"
        } else {
            "--stop-after-checkpoint"
        };
        return Some((key, able(|c| c.checkpoints, "writes checkpoints")));
    }
    None
}

/// Run options from the `run` flags; frames and checkpoints are bad input
/// for a scenario that cannot write them.
fn run_options(s: &dyn Scenario, f: &RunFlags) -> Result<RunOptions<'static>, CompareError> {
    if let Some((key, expected)) = refused_flag(s.capabilities(), f) {
        return Err(CompareError::BadValue {
            key: key.into(),
            value: s.name().into(),
            expected,
        });
    }
    if let Some(t) = f.checkpoint_every {
        if !(t.is_finite() && t > 0.0) {
            return Err(CompareError::BadValue {
                key: "--checkpoint-every".into(),
                value: t.to_string(),
                expected: "a simulated time > 0 ms".into(),
            });
        }
    }
    Ok(RunOptions {
        vtk: f.vtk,
        dump: f.dump,
        checkpoint_every_ms: f.checkpoint_every,
        stop: Some(&STOP),
        stop_after_checkpoints: f.stop_after_checkpoint,
    })
}

/// Prints a comparison as `run` does: JSON, or the table and the folder.
fn print_comparison(
    c: &Comparison,
    show: Show,
    dir: &Path,
    out: &mut dyn Write,
) -> Result<(), CompareError> {
    if show.json {
        writeln!(out, "{}", c.to_json()).map_err(io)?;
    } else {
        for line in c.table(show.at) {
            writeln!(out, "{line}").map_err(io)?;
        }
        writeln!(out, "outputs in {}", dir.display()).map_err(io)?;
    }
    Ok(())
}

/// `compare run`: configures the scenario once, checks the run flags
/// against its capabilities and its parameters, takes the output folder's
/// lock and runs (listening for Ctrl-C if the run stops on request).
pub(super) fn run(
    scenario: &str,
    set: &[String],
    dir: Option<PathBuf>,
    show: Show,
    flags: RunFlags,
    out: &mut dyn Write,
) -> Result<(), CompareError> {
    let r = configure(scenario, set)?;
    let dir = dir.unwrap_or_else(|| PathBuf::from("out").join(r.scenario.name()));
    let bar = Bar::new(show.quiet || show.json);
    let cfg = r.configured.as_ref();
    let result = run_options(r.scenario.as_ref(), &flags).and_then(|opts| {
        cfg.check_options(&opts)?;
        let _lock = OutputLock::acquire(&dir)?;
        let _listening = cfg.stops_on_request().then(Listening::start);
        cfg.run(&dir, &bar, &opts)
            .map(|c| scenario::with_units(r.scenario.as_ref(), c))
    });
    bar.bar.finish_and_clear();
    print_comparison(&result?, show, &dir, out)
}

/// The resumption of the run whose checkpoint is in `dir`, by the scenario
/// that wrote it (refused for one that resumes no runs, or that no
/// scenario is called).
fn resume_in(
    dir: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    let data = CheckpointData::read(dir)?;
    match scenario::find(&data.scenario) {
        Ok(s) => s
            .resume(data, dir, progress, opts)
            .map(|c| scenario::with_units(s.as_ref(), c)),
        Err(_) => Err(scenario::refuse_resume(&data, dir)),
    }
}

/// `compare resume`: goes on with the run in `dir` from its checkpoint.
pub(super) fn resume(
    dir: &Path,
    show: Show,
    stop_after_checkpoint: Option<usize>,
    out: &mut dyn Write,
) -> Result<(), CompareError> {
    let bar = Bar::new(show.quiet || show.json);
    let opts = RunOptions {
        stop: Some(&STOP),
        stop_after_checkpoints: stop_after_checkpoint,
        ..RunOptions::default()
    };
    let r = {
        // A folder that is not there holds no checkpoint (the resume says
        // so); it is not created for the lock.
        let _lock = dir.is_dir().then(|| OutputLock::acquire(dir)).transpose()?;
        let _listening = Listening::start();
        resume_in(dir, &bar, &opts)
    };
    bar.bar.finish_and_clear();
    print_comparison(&r?, show, dir, out)
}

/// The arguments of `compare converge`.
pub(super) struct ConvergeArgs {
    /// Scenario name or scenario file.
    pub(super) scenario: String,
    /// DEM contact durations, s.
    pub(super) tc: Vec<f64>,
    /// `--set` values.
    pub(super) set: Vec<String>,
    /// The metric shown in the table.
    pub(super) metric: String,
    /// Output folder.
    pub(super) dir: Option<PathBuf>,
    /// No progress bar.
    pub(super) quiet: bool,
    /// JSON instead of the table.
    pub(super) json: bool,
}

/// `compare converge`: the scenario at each contact duration, and the
/// fitted orders.
pub(super) fn converge(a: ConvergeArgs, out: &mut dyn Write) -> Result<(), CompareError> {
    let kind = MetricKind::from_name(&a.metric).ok_or_else(|| CompareError::BadValue {
        key: "--metric".into(),
        value: a.metric.clone(),
        expected: format!(
            "one of {}",
            MetricKind::ALL.map(MetricKind::name).join(", ")
        ),
    })?;
    if let Some(bad) = a.tc.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
        return Err(CompareError::BadValue {
            key: "--tc".into(),
            value: bad.to_string(),
            expected: "contact durations > 0 s".into(),
        });
    }
    let r = configure(&a.scenario, &a.set)?;
    let s = r.scenario.as_ref();
    let dir = a
        .dir
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-converge", s.name())));
    let bar = Bar::new(a.quiet || a.json);
    let c = Convergence::run(s, &r.settings, &a.tc, &dir, &bar);
    bar.bar.finish_and_clear();
    let c = c?;
    if a.json {
        writeln!(out, "{}", c.to_json()).map_err(io)?;
    } else {
        for line in c.table(kind) {
            writeln!(out, "{line}").map_err(io)?;
        }
        writeln!(out, "outputs in {}", dir.display()).map_err(io)?;
    }
    Ok(())
}
