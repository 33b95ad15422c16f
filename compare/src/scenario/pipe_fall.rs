//! The seed paper's experiment (docs/model.md section 5): a dense packing of
//! disks falling in a vertical pipe once its bottom is removed.
//!
//! Protocol:
//! 1. Build the packing (`scene::packing::pipe_packing`, seeded): `N` disks
//!    with diameters uniform in `[d0 - w0, d0 + w0]` resting on a bottom
//!    between two flat side walls, with velocities of `sqrt(<v^2>) = v_rms`,
//!    prepared without dissipation or friction (all materials elastic and
//!    smooth).
//! 2. At `t = 0`, remove the bottom and switch dissipation and friction on:
//!    disk-disk `(eps, mu, beta0)`, side walls `(eps_w, mu_w, beta0_w)`
//!    (docs/model.md section 3), with the TC model of contact duration `t_c`
//!    (docs/model.md section 4).
//! 3. Run the event-driven engine to `t_end`, sampling every `sample` (and
//!    at the five Fig. 1 panel times `(2k + 1) t_end / 9`): activity,
//!    energies, packing-fraction profile, velocity profile and layers,
//!    centre of mass, cracks and spin order (the observables of
//!    [`crate::observables`]), into CSV tables kept in memory and written
//!    whole, atomically, at each checkpoint and at the end. Optionally,
//!    every sample also goes to frame exporters ([`run_exporting`],
//!    [`run_with`]: VTK for ParaView, extended XYZ for OVITO,
//!    [`crate::export`]).
//!
//!    Checkpoints ([`run_with`] with [`RunOptions`], docs/checkpoints.md):
//!    at sample times, the engine's exact checkpoint and the run's
//!    accumulated state ([`RunState`]) go into `checkpoint.bin`
//!    ([`crate::checkpoint`]); a run asked to stop (Ctrl-C) stops at the
//!    next sample with one; [`resume`] goes on from it and writes the same
//!    bytes as an uninterrupted run.
//! 4. Draw Fig. 1 (`fig1.png`) and the space-time packing fraction
//!    (`packing.png`), write the crack tracks and the summary.
//!
//! Energy bookkeeping: potential energy is measured from the removed
//! bottom (`y = 0`); the balance `E_kin + E_pot + E_diss - E(0)` is exact up
//! to round-off while no disk leaves (the outflow level lies 50 mm below the
//! bottom, which a free fall reaches after 0.1 s, beyond the 45 ms run); once
//! a disk has left, the balance is no longer computed (NaN), since the
//! engine does not report the energy a leaving disk carries.
//!
//! The code: the run decides when to sample (`driver`: the preparation, the
//! schedule, the frames, the checkpoints), one recorder per observable
//! what is sampled (`recorders`, and `contrast` for the monodisperse
//! contrast's measures), `outputs` and `figures` write the files,
//! `summary` makes the result's summary, `state` holds what a checkpoint
//! saves, `setup` the run's fixed frame.

pub mod both;
mod columns;
mod driver;
pub mod engine;
mod figures;
mod outputs;
pub mod params;
pub mod prep;
mod recorders;
mod setup;
mod state;
mod summary;

#[cfg(test)]
mod golden;

pub use super::run::RunOptions;
pub use driver::RunEnd;
pub use params::PipeFallParams;
pub use state::RunState;
pub use summary::{PanelStats, PipeFallResult};

use super::{Configured, ParamInfo, Progress, Scenario};
use crate::checkpoint::CheckpointData;
use crate::error::CompareError;
use crate::export::Exporter;
use crate::harness::Comparison;
use crate::params::{apply_all, Access};
use driver::{FrameSeries, Run};
use std::path::Path;

/// Relative overlap (depth over contact distance) above which a run stops
/// as broken. Hard disks in contact overlap by round-off only (1e-16
/// relative per operation, some 1e-13 after many collisions); a micrometre
/// per metre is six orders of magnitude beyond that and still far below
/// anything visible, so crossing it means an engine bug.
pub const OVERLAP_BUG_REL: f64 = 1e-6;

/// The pipe-fall scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct PipeFall;

impl PipeFall {
    /// Parameters from `key=value` settings over the defaults, validated.
    ///
    /// A key may also be given by its name in `params.toml` (the `--set`
    /// key with its unit appended: `d0_mm`, `t_c_s`, `v_rms_m_s`), so the
    /// `params.toml` a run writes is a scenario file that reruns it.
    pub fn params_from(settings: &[(String, String)]) -> Result<PipeFallParams, CompareError> {
        let table = params::table();
        crate::params::check_spellings(settings, |k| params::param_key(&table, k))?;
        let settings: Vec<(String, String)> = settings
            .iter()
            .map(|(k, v)| (params::set_key(&table, k).to_string(), v.clone()))
            .collect();
        let mut p = PipeFallParams::default();
        apply_all(&table, "pipe-fall", &mut p, &settings)?;
        p.validate()?;
        Ok(p)
    }
}

impl Scenario for PipeFall {
    fn name(&self) -> &'static str {
        "pipe-fall"
    }

    fn about(&self) -> &'static str {
        "the seed paper's Fig. 1: a dense packing of disks falling in a vertical pipe (activity, cracks, spin order)"
    }

    fn capabilities(&self) -> super::Capabilities {
        super::Capabilities::ALL
    }

    fn params(&self) -> Vec<ParamInfo> {
        let mut d = PipeFallParams::default();
        params::table()
            .into_iter()
            .map(|q| {
                let default = match &q.access {
                    Access::F64(get, _) => format!("{}", get(&mut d)),
                    Access::Int(get, _, _) => format!("{}", get(&mut d)),
                    Access::Count(get, _, _) => format!("{}", get(&mut d)),
                    Access::Choice(..) => match q.key {
                        "grey" => d.grey.to_string(),
                        "queue" => params::queue_name(d.queue),
                        "wall" => d.wall.to_string(),
                        "search" => d.search.to_string(),
                        "prep" => d.prep.to_string(),
                        "engine" => d.engine.to_string(),
                        _ => String::new(),
                    },
                };
                ParamInfo {
                    key: q.key,
                    unit: q.unit.symbol(),
                    default,
                    expected: q.expected(),
                    help: q.help,
                }
            })
            .collect()
    }

    fn param_key(&self, key: &str) -> Option<&'static str> {
        params::param_key(&params::table(), key)
    }

    fn configure(
        &self,
        settings: &[(String, String)],
    ) -> Result<Box<dyn Configured>, CompareError> {
        Ok(Box::new(Set(Self::params_from(settings)?)))
    }

    /// Goes on from the checkpoint ([`resume_from`]); the comparison is
    /// the plain run's summary.
    fn resume(
        &self,
        data: CheckpointData,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        let (p, end) = resume_from(&data, out, progress, opts)?;
        comparison_of(&p, end, out)
    }

    /// `compare converge pipe-fall --tc ...` varies the DEM's contact
    /// duration; the runs compare both engines (`engine = both` is set
    /// for them).
    fn dem_t_c_key(&self) -> Option<&'static str> {
        Some("dem_t_c")
    }

    fn converge_settings(&self) -> Vec<(String, String)> {
        vec![("engine".into(), "both".into())]
    }
}

/// Pipe-fall's parameters, parsed and validated.
struct Set(PipeFallParams);

impl Configured for Set {
    fn to_toml(&self) -> Result<String, CompareError> {
        self.0.to_toml()
    }

    /// `engine = both` writes no frames and no checkpoints.
    fn check_options(&self, opts: &RunOptions<'_>) -> Result<(), CompareError> {
        if self.0.engine == params::EngineKind::Both && opts.asks_frames_or_checkpoints() {
            return Err(CompareError::Inconsistent(
                "engine = both writes no frames and no checkpoints (--vtk, --dump, --checkpoint-every); run engine = ed or dem for those".into(),
            ));
        }
        Ok(())
    }

    /// A run of one engine stops on request with a checkpoint; both
    /// engines together write none.
    fn stops_on_request(&self) -> bool {
        self.0.engine != params::EngineKind::Both
    }

    /// With `engine = both`, the comparison of the two engines (series
    /// and metrics); otherwise the plain run's summary ([`run_with`]).
    fn run(
        &self,
        out: &Path,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
    ) -> Result<Comparison, CompareError> {
        self.check_options(opts)?;
        if self.0.engine == params::EngineKind::Both {
            return both::run_both(&self.0, out, progress);
        }
        let end = run_with(&self.0, out, progress, opts)?;
        comparison_of(&self.0, end, out)
    }
}

/// What a run or resume of parameters `p` into `dir` ended with: its
/// comparison (the plain run's summary), or [`CompareError::Interrupted`]
/// for an early stop.
fn comparison_of(p: &PipeFallParams, end: RunEnd, dir: &Path) -> Result<Comparison, CompareError> {
    match end {
        RunEnd::Done(r) => Ok(Comparison::from_summary(
            PipeFall.name(),
            p.to_toml()?,
            r.summary(),
        )),
        RunEnd::Stopped {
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
            tables: crate::error::TABLES_SO_FAR,
            dir: dir.to_path_buf(),
        }),
    }
}

/// Runs the protocol (module docs) with parameters `p`, writing every
/// output into `out`.
pub fn run(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
) -> Result<PipeFallResult, CompareError> {
    run_exporting(p, out, progress, &mut [])
}

/// Runs like [`run`] and also hands every sample (every `sample` ms and the
/// panel times) to each of `exporters` as a [`Frame`](crate::export::Frame) (the snapshot with
/// each disk's activity and collision count), then finishes them.
pub fn run_exporting(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
    exporters: &mut [&mut dyn Exporter],
) -> Result<PipeFallResult, CompareError> {
    let mut run = Run::start(p, out)?;
    run.drive(progress, exporters, &RunOptions::default())?;
    run.finish(exporters)
}

/// Runs like [`run`] with the frames, checkpoints and early stops of
/// `opts` (`docs/checkpoints.md`): a checkpoint `out/checkpoint.bin` at
/// the first sample at or after every `checkpoint_every_ms`, each with the
/// CSV tables so far; a stop with a final checkpoint at the first sample
/// after `opts.stop` is set. [`resume`] goes on from the checkpoint.
pub fn run_with(
    p: &PipeFallParams,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<RunEnd, CompareError> {
    let run = Run::start(p, out)?;
    let frames = FrameSeries::open(out, p, opts, &[])?;
    go(run, frames, progress, opts)
}

/// Goes on with the run whose checkpoint is `out/checkpoint.bin`, with its
/// frames and checkpoint interval, to `t_end` or the next early stop of
/// `opts` (its `stop` and `stop_after_checkpoints`); the outputs are those
/// of the uninterrupted run, byte for byte (but `timing.toml`). Returns the
/// run's parameters and how it ended.
pub fn resume(
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<(PipeFallParams, RunEnd), CompareError> {
    resume_from(&CheckpointData::read(out)?, out, progress, opts)
}

/// Goes on like [`resume`] from `data`, the checkpoint already read from
/// `out`.
pub fn resume_from(
    data: &CheckpointData,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<(PipeFallParams, RunEnd), CompareError> {
    let run = Run::resume(data, out)?;
    let opts = RunOptions {
        vtk: data.vtk,
        dump: data.dump,
        checkpoint_every_ms: data.checkpoint_every_ms,
        ..*opts
    };
    let frames = FrameSeries::open(out, &run.p, &opts, &run.state.frame_times)?;
    let p = run.p.clone();
    Ok((p, go(run, frames, progress, &opts)?))
}

fn go(
    mut run: Run<'_>,
    mut frames: FrameSeries,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<RunEnd, CompareError> {
    let mut list = frames.list();
    if let Some((t_ms, checkpoint, in_prep)) = run.drive(progress, &mut list, opts)? {
        return Ok(RunEnd::Stopped {
            t_ms,
            checkpoint,
            in_prep,
        });
    }
    Ok(RunEnd::Done(Box::new(run.finish(&mut list)?)))
}
