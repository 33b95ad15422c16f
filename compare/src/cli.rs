//! The `compare` command line: clap-derived arguments, turned into
//! validated settings and dispatched to a scenario run (by name or from a
//! scenario file, as a table or `--json`), the resumption of a run from its
//! checkpoint, a convergence study, a sweep or a listing. `main.rs` only
//! parses, installs the Ctrl-C handler ([`on_interrupt`]), calls [`execute`]
//! and maps errors to exit statuses ([`CompareError::exit_code`]: 2 for bad
//! input, 1 for a failed run, 130 for a run stopped by Ctrl-C).
//!
//! Ctrl-C (`docs/checkpoints.md`): while a pipe-fall run is going, the first
//! Ctrl-C asks it to stop at the next sample with a final checkpoint and
//! complete CSV tables; a second one, or one at any other time, ends the
//! process at once with status 130 (every file is written atomically, so
//! none is left half-written).

use crate::converge::Convergence;
use crate::error::CompareError;
use crate::harness::{file, Comparison, MetricKind, ScenarioFile};
use crate::output::OutputLock;
use crate::params::split_assignment;
use crate::scenario::pipe_fall::{self, PipeFall};
use crate::scenario::{self, Capabilities, Progress, Scenario as _};
use crate::sweep::{
    check_keys, count, folder_name, list, merge, parse_axis, point, run_sweep, Selection, SweepSpec,
};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

/// Event-driven granular simulations and their comparison with a soft-sphere
/// reference.
#[derive(Debug, Parser)]
#[command(name = "compare", version, about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scenario with its defaults, overridden by a scenario file and
    /// then by --set.
    Run {
        /// Scenario name (see `compare list`), or a scenario file
        /// `path/to/file.toml` (`scenario = "name"` plus parameters).
        scenario: String,
        /// Override a parameter (repeatable); see `compare params SCENARIO`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output folder [default: out/SCENARIO].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print one JSON object (metrics, parameters, seed, versions, final
        /// values) on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Show the table's values at this x (in each series' x unit)
        /// instead of each curve's last value.
        #[arg(long, value_name = "X")]
        at: Option<f64>,
        /// Also write every sample as VTK for ParaView: OUT/vtk/disks.pvd
        /// and one .vtu per frame, with walls.vtu (pipe-fall only).
        #[arg(long)]
        vtk: bool,
        /// Also write every sample as extended XYZ for OVITO:
        /// OUT/xyz/disks_NNNNNN.xyz (pipe-fall only).
        #[arg(long)]
        dump: bool,
        /// Write OUT/checkpoint.bin (and the CSV tables so far) at the first
        /// sample after every T ms of simulated time; `compare resume OUT`
        /// goes on from it (pipe-fall only).
        #[arg(long, value_name = "T")]
        checkpoint_every: Option<f64>,
        /// Stop with exit status 130 after writing this many checkpoints, as
        /// if interrupted (for tests of resume).
        #[arg(long, value_name = "N", hide = true)]
        stop_after_checkpoint: Option<usize>,
    },
    /// Go on with an interrupted pipe-fall run from DIR/checkpoint.bin, to
    /// its end; the outputs are those of an uninterrupted run.
    Resume {
        /// The run's output folder.
        dir: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Show the table's values at this x instead of each curve's last
        /// value.
        #[arg(long, value_name = "X")]
        at: Option<f64>,
        /// Stop with exit status 130 after writing this many checkpoints (for
        /// tests of resume).
        #[arg(long, value_name = "N", hide = true)]
        stop_after_checkpoint: Option<usize>,
    },
    /// Run a comparison scenario at shrinking DEM contact durations and fit
    /// the order of the ED/DEM discrepancy.
    Converge {
        /// Scenario name (see `compare list`), or a scenario file.
        scenario: String,
        /// DEM contact durations, s, e.g. 1e-5,1e-6,1e-7.
        #[arg(
            long = "tc",
            value_name = "T1,T2,...",
            value_delimiter = ',',
            required = true
        )]
        tc: Vec<f64>,
        /// Override a parameter for every run (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// The metric shown in the table (max_rel_err, max_abs_err, l2,
        /// final_rel_err, final_abs_err); --json has them all.
        #[arg(long, default_value = "max_abs_err")]
        metric: String,
        /// Output folder [default: out/SCENARIO-converge].
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Print one JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Run a scenario over a grid of parameters, in parallel.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep {
        /// `merge DIR`: build DIR/summary.csv from the points that have run.
        #[command(subcommand)]
        merge: Option<SweepMerge>,
        /// Scenario name (see `compare list`).
        #[arg(required = true)]
        scenario: Option<String>,
        /// A grid axis KEY=V1,V2,... (repeatable; the grid is their product).
        #[arg(long = "grid", value_name = "KEY=V1,V2,...", required = true)]
        grid: Vec<String>,
        /// Print the grid's points (number, folder, settings), run nothing.
        #[arg(long, conflicts_with_all = ["point", "shard"])]
        list: bool,
        /// Run point I alone (from 0; see --list), for one job of a job
        /// array; `compare sweep merge OUT` then builds the summary.
        #[arg(long, value_name = "I", conflicts_with = "shard")]
        point: Option<usize>,
        /// Run share K of N (from 0): the points K, K + N, K + 2N, ...; for
        /// one job of an array of N.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Override a parameter for every point (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Output folder [default: out/SCENARIO-sweep].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// List the scenarios.
    List,
    /// List a scenario's parameters: key, unit, default, allowed values.
    Params {
        /// Scenario name.
        scenario: String,
    },
}

/// `compare sweep merge DIR`.
#[derive(Debug, Subcommand)]
pub enum SweepMerge {
    /// Build DIR/summary.csv from the points of the sweep in DIR that have
    /// finished (run by one process, or by the jobs of an array), and name
    /// the missing ones (exit status 1 while any is missing).
    Merge {
        /// The sweep's folder (its --out).
        dir: PathBuf,
    },
}

/// A progress bar on stderr: simulated time and events per second.
struct Bar {
    bar: ProgressBar,
    /// Wall time and event count of the first report (the run's t = 0
    /// after set-up, or the checkpoint of a resumed run).
    start: OnceLock<(Instant, u64)>,
}

impl Bar {
    fn new(quiet: bool) -> Self {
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

fn settings(args: &[String]) -> Result<Vec<(String, String)>, CompareError> {
    args.iter().map(|a| split_assignment(a)).collect()
}

/// A scenario and the settings to run it with.
pub type Resolved = (Box<dyn scenario::Scenario>, Vec<(String, String)>);

/// The scenario and settings of a `run` or `converge` argument: a scenario
/// name with its `--set` values, or a scenario file whose settings come
/// first and are overridden by `--set`. Errors in a file's settings name
/// the file. This is the entry point of `compare run` and `compare
/// converge`: every scenario file and `--set` value goes through it, and the
/// scenario-file tests use it to check the messages users see.
pub fn resolve(arg: &str, set: &[String]) -> Result<Resolved, CompareError> {
    let set = settings(set)?;
    if !file::is_scenario_file(arg) {
        let s = scenario::find(arg)?;
        s.check(&set)?;
        return Ok((s, set));
    }
    let path = PathBuf::from(arg);
    let text = std::fs::read_to_string(&path).map_err(|e| CompareError::io(&path, e))?;
    resolve_text(&text, &path, &set)
}

/// The scenario and settings of a scenario file's text (`path` names it in
/// messages), with `--set` settings (already split into `(key, value)`)
/// applied after the file's: what [`resolve`] does once it has read the
/// file.
pub fn resolve_text(
    text: &str,
    path: &Path,
    set: &[(String, String)],
) -> Result<Resolved, CompareError> {
    let f = ScenarioFile::parse(text, path)?;
    let in_file = |e: CompareError| CompareError::InFile {
        path: path.to_path_buf(),
        source: Box::new(e),
    };
    let s = scenario::find(&f.scenario).map_err(in_file)?;
    s.check(&f.settings).map_err(in_file)?;
    // A --set value overrides the file's setting of its parameter, whatever
    // the file's spelling (a params.toml's t_end_ms by --set t_end).
    let all = crate::params::overridden(&f.settings, set, |k| s.param_key(k));
    s.check(&all)?;
    Ok((s, all))
}

/// Ctrl-C: whether a run listens for it, and whether it came.
static LISTENING: AtomicBool = AtomicBool::new(false);
static STOP: AtomicBool = AtomicBool::new(false);

/// What the binary's handler of Ctrl-C (SIGINT), SIGTERM and SIGHUP
/// calls: the first signal during a pipe-fall run asks it to stop at the
/// next sample with a checkpoint; otherwise (no run listening, or a second
/// signal) the process ends at once with status 130, after removing the
/// temporary files it is writing and the output folder's lock
/// ([`crate::output::exit_abandoning`]).
pub fn on_interrupt() {
    if LISTENING.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
        eprintln!(
            "\ninterrupt: stopping at the next sample with a checkpoint (Ctrl-C again to quit at once)"
        );
    } else {
        crate::output::exit_abandoning(130);
    }
}

/// Marks a run as listening for Ctrl-C while it lives.
struct Listening;

impl Listening {
    fn start() -> Self {
        LISTENING.store(true, Ordering::SeqCst);
        Self
    }
}

impl Drop for Listening {
    fn drop(&mut self) {
        LISTENING.store(false, Ordering::SeqCst);
    }
}

/// What a pipe-fall run or resume ended with: its comparison (the plain
/// run's summary), or [`CompareError::Interrupted`] for an early stop.
fn pipe_fall_end(
    p: &pipe_fall::PipeFallParams,
    end: pipe_fall::RunEnd,
    dir: &Path,
) -> Result<Comparison, CompareError> {
    match end {
        pipe_fall::RunEnd::Done(r) => Ok(Comparison::from_summary(
            PipeFall.name(),
            p.to_toml()?,
            r.summary(),
        )),
        pipe_fall::RunEnd::Stopped {
            t_ms,
            checkpoint,
            in_prep,
        } => Err(CompareError::Interrupted {
            t_ms,
            phase: if in_prep {
                " of the pile's preparation"
            } else {
                ""
            },
            checkpoint,
            dir: dir.to_path_buf(),
        }),
    }
}

/// What scenario `s` can do besides writing its outputs.
fn capabilities(s: &dyn scenario::Scenario) -> Capabilities {
    s.capabilities()
}

/// The scenarios that can do what `has` asks, as said in messages: "the
/// pipe-fall scenario (the only one that writes frames)".
fn able(has: impl Fn(Capabilities) -> bool, what: &str) -> String {
    let names: Vec<&str> = scenario::all()
        .iter()
        .filter(|s| has(capabilities(s.as_ref())))
        .map(|s| s.name())
        .collect();
    match names.as_slice() {
        [one] => format!("the {one} scenario (the only one that {what})"),
        many => format!("one of the scenarios that {what}: {}", many.join(", ")),
    }
}

/// Run options from the `run` flags; frames and checkpoints are bad input
/// for a scenario that cannot write them.
fn run_options(
    s: &dyn scenario::Scenario,
    vtk: bool,
    dump: bool,
    checkpoint_every: Option<f64>,
    stop_after_checkpoint: Option<usize>,
) -> Result<pipe_fall::RunOptions<'static>, CompareError> {
    let caps = capabilities(s);
    let refused = if (vtk || dump) && !caps.frames {
        let key = if vtk { "--vtk" } else { "--dump" };
        Some((key, able(|c| c.frames, "writes frames")))
    } else if (checkpoint_every.is_some() || stop_after_checkpoint.is_some()) && !caps.checkpoints {
        let key = if checkpoint_every.is_some() {
            "--checkpoint-every"
        } else {
            "--stop-after-checkpoint"
        };
        Some((key, able(|c| c.checkpoints, "writes checkpoints")))
    } else {
        None
    };
    if let Some((key, expected)) = refused {
        return Err(CompareError::BadValue {
            key: key.into(),
            value: s.name().into(),
            expected,
        });
    }
    if let Some(t) = checkpoint_every {
        if !(t.is_finite() && t > 0.0) {
            return Err(CompareError::BadValue {
                key: "--checkpoint-every".into(),
                value: t.to_string(),
                expected: "a simulated time > 0 ms".into(),
            });
        }
    }
    Ok(pipe_fall::RunOptions {
        vtk,
        dump,
        checkpoint_every_ms: checkpoint_every,
        stop: Some(&STOP),
        stop_after_checkpoints: stop_after_checkpoint,
    })
}

/// Prints a comparison as `run` does: JSON, or the table and the folder.
fn print_comparison(
    c: &Comparison,
    json: bool,
    at: Option<f64>,
    dir: &Path,
    out: &mut dyn Write,
) -> Result<(), CompareError> {
    if json {
        writeln!(out, "{}", c.to_json()).map_err(io)?;
    } else {
        for line in c.table(at) {
            writeln!(out, "{line}").map_err(io)?;
        }
        writeln!(out, "outputs in {}", dir.display()).map_err(io)?;
    }
    Ok(())
}

fn io(e: std::io::Error) -> CompareError {
    CompareError::io(std::path::Path::new("standard output"), e)
}

/// Carries out a parsed command line, writing results for people to `out`.
pub fn execute(cli: Cli, out: &mut dyn Write) -> Result<(), CompareError> {
    match cli.command {
        Command::List => {
            let all = scenario::all();
            let w = all.iter().map(|s| s.name().len()).max().unwrap_or(0);
            for s in all {
                writeln!(out, "{:<w$}  {}", s.name(), s.about()).map_err(io)?;
            }
        }
        Command::Params { scenario } => {
            let s = scenario::find(&scenario)?;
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
        }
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
        } => {
            let (s, set) = resolve(&scenario, &set)?;
            let dir = dir.unwrap_or_else(|| PathBuf::from("out").join(s.name()));
            let special =
                vtk || dump || checkpoint_every.is_some() || stop_after_checkpoint.is_some();
            let bar = Bar::new(quiet || json);
            let caps = capabilities(s.as_ref());
            let r = if caps.frames || caps.checkpoints || special {
                run_options(
                    s.as_ref(),
                    vtk,
                    dump,
                    checkpoint_every,
                    stop_after_checkpoint,
                )
                .and_then(|opts| {
                    let p = PipeFall::params_from(&set)?;
                    if p.engine == pipe_fall::params::EngineKind::Both {
                        if special {
                            return Err(CompareError::Inconsistent(
                                "engine = both writes no frames and no checkpoints (--vtk, --dump, --checkpoint-every); run engine = ed or dem for those".into(),
                            ));
                        }
                        let _lock = OutputLock::acquire(&dir)?;
                        return pipe_fall::both::run_both(&p, &dir, &bar);
                    }
                    let _lock = OutputLock::acquire(&dir)?;
                    let _listening = Listening::start();
                    let end = pipe_fall::run_with(&p, &dir, &bar, &opts)?;
                    pipe_fall_end(&p, end, &dir)
                })
            } else {
                OutputLock::acquire(&dir).and_then(|_lock| s.run_comparison(&set, &dir, &bar))
            };
            bar.bar.finish_and_clear();
            print_comparison(&r?, json, at, &dir, out)?;
        }
        Command::Resume {
            dir,
            quiet,
            json,
            at,
            stop_after_checkpoint,
        } => {
            let bar = Bar::new(quiet || json);
            let opts = pipe_fall::RunOptions {
                stop: Some(&STOP),
                stop_after_checkpoints: stop_after_checkpoint,
                ..pipe_fall::RunOptions::default()
            };
            let r = {
                // A folder that is not there holds no checkpoint (the
                // resume says so); it is not created for the lock.
                let _lock = dir
                    .is_dir()
                    .then(|| OutputLock::acquire(&dir))
                    .transpose()?;
                let _listening = Listening::start();
                pipe_fall::resume(&dir, &bar, &opts)
                    .and_then(|(p, end)| pipe_fall_end(&p, end, &dir))
            };
            bar.bar.finish_and_clear();
            print_comparison(&r?, json, at, &dir, out)?;
        }
        Command::Converge {
            scenario,
            tc,
            set,
            metric,
            out: dir,
            quiet,
            json,
        } => {
            let kind = MetricKind::from_name(&metric).ok_or_else(|| CompareError::BadValue {
                key: "--metric".into(),
                value: metric.clone(),
                expected: format!(
                    "one of {}",
                    MetricKind::ALL.map(MetricKind::name).join(", ")
                ),
            })?;
            if let Some(bad) = tc.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
                return Err(CompareError::BadValue {
                    key: "--tc".into(),
                    value: bad.to_string(),
                    expected: "contact durations > 0 s".into(),
                });
            }
            let (s, set) = resolve(&scenario, &set)?;
            let dir =
                dir.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-converge", s.name())));
            let bar = Bar::new(quiet || json);
            let r = Convergence::run(s.as_ref(), &set, &tc, &dir, &bar);
            bar.bar.finish_and_clear();
            let c = r?;
            if json {
                writeln!(out, "{}", c.to_json()).map_err(io)?;
            } else {
                for line in c.table(kind) {
                    writeln!(out, "{line}").map_err(io)?;
                }
                writeln!(out, "outputs in {}", dir.display()).map_err(io)?;
            }
        }
        Command::Sweep {
            merge: Some(SweepMerge::Merge { dir }),
            ..
        } => {
            let report = merge(&dir)?;
            let summary = report.summary.as_deref().unwrap_or(&dir);
            writeln!(
                out,
                "sweep in {}: {} points, {} finished ({} failed), {} missing; summary in {}",
                dir.display(),
                report.points,
                report.points - report.missing.len(),
                report.failed.len(),
                report.missing.len(),
                summary.display()
            )
            .map_err(io)?;
            let spec = SweepSpec::read(&dir)?;
            let axes = spec.axes();
            for &k in &report.missing {
                writeln!(
                    out,
                    "missing: point {k} ({})",
                    folder_name(k, &point(&axes, k))
                )
                .map_err(io)?;
            }
            for (k, e) in &report.failed {
                writeln!(out, "point {k}: {e}").map_err(io)?;
            }
            if let Some(&k) = report.missing.first() {
                return Err(CompareError::SweepIncomplete {
                    missing: report.missing.len(),
                    points: report.points,
                    first: folder_name(k, &point(&axes, k)),
                });
            }
        }
        Command::Sweep {
            merge: None,
            scenario,
            grid,
            list: list_only,
            point: one,
            shard,
            set,
            out: dir,
            threads,
            quiet,
        } => {
            let s = scenario::find(scenario.as_deref().unwrap_or_default())?;
            let set = settings(&set)?;
            let axes = grid
                .iter()
                .map(|g| parse_axis(g))
                .collect::<Result<Vec<_>, _>>()?;
            check_keys(&set, &axes)?;
            if list_only {
                // The points are checked as a run would, so a listing
                // never shows a point that cannot run.
                for k in 0..count(&axes)? {
                    let mut p = set.clone();
                    p.extend(point(&axes, k));
                    s.check(&p)?;
                }
                for line in list(&axes)? {
                    writeln!(out, "{line}").map_err(io)?;
                }
                return Ok(());
            }
            let select = match (one, shard) {
                (Some(i), _) => Selection::Point(i),
                (None, Some(sh)) => Selection::parse_shard(&sh)?,
                (None, None) => Selection::All,
            };
            // More workers than cores only share them (each run is
            // single-threaded), and each costs a stack: bounded by the machine.
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            if let Some(t) = threads.filter(|&t| t == 0 || t > cores) {
                return Err(CompareError::BadValue {
                    key: "--threads".into(),
                    value: t.to_string(),
                    expected: format!("a whole number in [1, {cores}] (this machine's cores)"),
                });
            }
            let dir =
                dir.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", s.name())));
            let n = select.indices(count(&axes)?)?.len();
            let bar = Bar::new(quiet);
            bar.bar.set_length(n as u64);
            bar.bar.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points")
                    .expect("the template is valid")
                    .progress_chars("=> "),
            );
            let started = Instant::now();
            let r = run_sweep(s.as_ref(), &set, &axes, &dir, threads, select, &|_| {
                bar.bar.inc(1)
            });
            bar.bar.finish_and_clear();
            let report = r?;
            let what = match report.summary.as_deref() {
                Some(p) => format!("summary in {}", p.display()),
                None => format!(
                    "results in {}/NNN_*/sweep_point.toml; `compare sweep merge {}` builds the summary",
                    dir.display(),
                    dir.display()
                ),
            };
            writeln!(
                out,
                "sweep {}: {} of {} points in {:.1} s wall time ({:.1} s of runs), {} failed; {what}",
                s.name(),
                report.ran,
                report.points,
                started.elapsed().as_secs_f64(),
                report.run_wall_s,
                report.failed.len(),
            )
            .map_err(io)?;
            for (k, e) in &report.failed {
                writeln!(out, "point {k}: {e}").map_err(io)?;
            }
            if let Some((_, e)) = report.failed.first() {
                return Err(CompareError::SweepFailed {
                    failed: report.failed.len(),
                    points: report.ran,
                    first: e.clone(),
                });
            }
        }
    }
    Ok(())
}
