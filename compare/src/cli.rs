//! The `compare` command line: clap-derived arguments, turned into
//! validated settings and dispatched to a scenario run (by name or from a
//! scenario file, as a table or `--json`), a convergence study, a sweep or
//! a listing. `main.rs` only parses, calls [`execute`] and maps errors to exit
//! statuses ([`CompareError::exit_code`]: 2 for bad input, 1 for a failed
//! run).

use crate::error::CompareError;
use crate::export::{vtk::VtkSeries, xyz::XyzSeries, Exporter};
use crate::harness::{file, Comparison, Convergence, MetricKind, ScenarioFile};
use crate::params::split_assignment;
use crate::scenario::pipe_fall::{self, PipeFall};
use crate::scenario::{self, Progress, Scenario as _};
use crate::sweep::{parse_axis, run_sweep};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};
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
        /// and one .vtp per frame (pipe-fall only).
        #[arg(long)]
        vtk: bool,
        /// Also write every sample as extended XYZ for OVITO:
        /// OUT/xyz/disks_NNNNNN.xyz (pipe-fall only).
        #[arg(long)]
        dump: bool,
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
    Sweep {
        /// Scenario name (see `compare list`).
        scenario: String,
        /// A grid axis KEY=V1,V2,... (repeatable; the grid is their product).
        #[arg(long = "grid", value_name = "KEY=V1,V2,...", required = true)]
        grid: Vec<String>,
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

/// A progress bar on stderr: simulated time and events per second.
struct Bar {
    bar: ProgressBar,
    /// Wall time of the first report (the run's t = 0, after set-up).
    start: OnceLock<Instant>,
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
        let start = self.start.get_or_init(Instant::now);
        let rate = events as f64 / start.elapsed().as_secs_f64().max(1e-9);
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
    let mut all = f.settings;
    all.extend(set.iter().cloned());
    s.check(&all)?;
    Ok((s, all))
}

/// A `run` with frame exporters (`--vtk`, `--dump`): only the pipe-fall
/// scenario samples frames of disks; its comparison is the plain run's
/// summary, as without the flags.
fn run_with_frames(
    s: &dyn scenario::Scenario,
    set: &[(String, String)],
    dir: &Path,
    bar: &Bar,
    vtk: bool,
    dump: bool,
) -> Result<Comparison, CompareError> {
    if s.name() != PipeFall.name() {
        return Err(CompareError::BadValue {
            key: if vtk { "--vtk" } else { "--dump" }.into(),
            value: s.name().into(),
            expected: "the pipe-fall scenario (the only one that writes frames)".into(),
        });
    }
    let p = PipeFall::params_from(set)?;
    let mut vtk_out = if vtk {
        Some(VtkSeries::create(&dir.join("vtk"), "disks")?)
    } else {
        None
    };
    let mut xyz_out = if dump {
        Some(XyzSeries::create(&dir.join("xyz"), "disks")?)
    } else {
        None
    };
    let mut exporters: Vec<&mut dyn Exporter> = Vec::new();
    if let Some(v) = vtk_out.as_mut() {
        exporters.push(v);
    }
    if let Some(x) = xyz_out.as_mut() {
        exporters.push(x);
    }
    let r = pipe_fall::run_exporting(&p, dir, bar, &mut exporters)?;
    Ok(Comparison::from_summary(
        s.name(),
        p.to_toml()?,
        r.summary(),
    ))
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
        } => {
            let (s, set) = resolve(&scenario, &set)?;
            let dir = dir.unwrap_or_else(|| PathBuf::from("out").join(s.name()));
            let bar = Bar::new(quiet || json);
            let r = if vtk || dump {
                run_with_frames(s.as_ref(), &set, &dir, &bar, vtk, dump)
            } else {
                s.run_comparison(&set, &dir, &bar)
            };
            bar.bar.finish_and_clear();
            let c = r?;
            if json {
                writeln!(out, "{}", c.to_json()).map_err(io)?;
            } else {
                for line in c.table(at) {
                    writeln!(out, "{line}").map_err(io)?;
                }
                writeln!(out, "outputs in {}", dir.display()).map_err(io)?;
            }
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
            scenario,
            grid,
            set,
            out: dir,
            threads,
            quiet,
        } => {
            let s = scenario::find(&scenario)?;
            let set = settings(&set)?;
            let axes = grid
                .iter()
                .map(|g| parse_axis(g))
                .collect::<Result<Vec<_>, _>>()?;
            if threads == Some(0) {
                return Err(CompareError::BadValue {
                    key: "--threads".into(),
                    value: "0".into(),
                    expected: "a whole number >= 1".into(),
                });
            }
            let dir =
                dir.unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", s.name())));
            let n: usize = axes.iter().map(|a| a.values.len()).product();
            let bar = Bar::new(quiet);
            bar.bar.set_length(n as u64);
            bar.bar.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points")
                    .expect("the template is valid")
                    .progress_chars("=> "),
            );
            let started = Instant::now();
            let r = run_sweep(s.as_ref(), &set, &axes, &dir, threads, &|_| bar.bar.inc(1));
            bar.bar.finish_and_clear();
            let report = r?;
            writeln!(
                out,
                "sweep {}: {} points in {:.1} s wall time ({:.1} s of runs), {} failed; summary in {}",
                s.name(),
                report.points,
                started.elapsed().as_secs_f64(),
                report.run_wall_s,
                report.failed.len(),
                report.summary.display()
            )
            .map_err(io)?;
            for (k, e) in &report.failed {
                writeln!(out, "point {k}: {e}").map_err(io)?;
            }
            if let Some((_, e)) = report.failed.first() {
                return Err(CompareError::SweepFailed {
                    failed: report.failed.len(),
                    points: report.points,
                    first: e.clone(),
                });
            }
        }
    }
    Ok(())
}
