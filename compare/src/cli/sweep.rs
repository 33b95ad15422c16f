//! `compare sweep` and `compare sweep merge`: a grid of points run in
//! parallel (all, one, or a share of them), and the summary of the points
//! that have run.

use super::run::Bar;
use super::{io, settings};
use crate::error::CompareError;
use crate::scenario;
use crate::sweep::{
    check_keys, count, folder_name, list, merge, parse_axis, point, run_sweep, Selection, SweepSpec,
};
use indicatif::ProgressStyle;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `compare sweep merge DIR`: builds the summary and names the missing
/// and failed points.
pub(super) fn sweep_merge(dir: &Path, out: &mut dyn Write) -> Result<(), CompareError> {
    let report = merge(dir)?;
    let summary = report.summary.as_deref().unwrap_or(dir);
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
    let spec = SweepSpec::read(dir)?;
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
    Ok(())
}

/// The arguments of `compare sweep` (not `merge`).
pub(super) struct SweepArgs {
    /// Scenario name.
    pub(super) scenario: Option<String>,
    /// The grid's axes, `KEY=V1,V2,...`.
    pub(super) grid: Vec<String>,
    /// Print the points, run nothing.
    pub(super) list_only: bool,
    /// Run this point alone.
    pub(super) one: Option<usize>,
    /// Run this share, `K/N`.
    pub(super) shard: Option<String>,
    /// `--set` values for every point.
    pub(super) set: Vec<String>,
    /// Output folder.
    pub(super) dir: Option<PathBuf>,
    /// Worker threads.
    pub(super) threads: Option<usize>,
    /// No progress bar.
    pub(super) quiet: bool,
}

/// `compare sweep`: lists the grid's points, or runs those selected.
pub(super) fn sweep(a: SweepArgs, out: &mut dyn Write) -> Result<(), CompareError> {
    let s = scenario::find(a.scenario.as_deref().unwrap_or_default())?;
    let set = settings(&a.set)?;
    let axes = a
        .grid
        .iter()
        .map(|g| parse_axis(g))
        .collect::<Result<Vec<_>, _>>()?;
    check_keys(&set, &axes)?;
    if a.list_only {
        // The points are checked as a run would, so a listing never shows
        // a point that cannot run.
        for k in 0..count(&axes)? {
            let mut p = set.clone();
            p.extend(point(&axes, k));
            s.configure(&p)?;
        }
        for line in list(&axes)? {
            writeln!(out, "{line}").map_err(io)?;
        }
        return Ok(());
    }
    let select = match (a.one, a.shard) {
        (Some(i), _) => Selection::Point(i),
        (None, Some(sh)) => Selection::parse_shard(&sh)?,
        (None, None) => Selection::All,
    };
    // More workers than cores only share them (each run is
    // single-threaded), and each costs a stack: bounded by the machine.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if let Some(t) = a.threads.filter(|&t| t == 0 || t > cores) {
        return Err(CompareError::BadValue {
            key: "--threads".into(),
            value: t.to_string(),
            expected: format!("a whole number in [1, {cores}] (this machine's cores)"),
        });
    }
    let dir = a
        .dir
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-sweep", s.name())));
    let n = select.indices(count(&axes)?)?.len();
    let bar = Bar::new(a.quiet);
    bar.bar.set_length(n as u64);
    bar.bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points")
            .expect("the template is valid")
            .progress_chars("=> "),
    );
    let started = Instant::now();
    let r = run_sweep(s.as_ref(), &set, &axes, &dir, a.threads, select, &|_| {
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
    Ok(())
}
