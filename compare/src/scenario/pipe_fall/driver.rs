//! When a pipe-fall run samples: the run in progress ([`Run`]) builds the
//! packing and the engine, drives the dynamic preparation window by window
//! and the fall sample by sample along the schedule, hands every sample to
//! the recorders ([`super::recorders`]: what is sampled) and the frame
//! exporters, writes checkpoints and stops where its [`RunOptions`] say,
//! and at the end has the recorders, then the summary, finish.

use super::outputs::{write_params, write_summary, Tables};
use super::recorders::{End, Sample};
use super::setup::{FallStart, Geometry, Setup};
use super::state::RunState;
use super::summary::PipeFallResult;
use super::{engine, params, prep, state, PipeFall, PipeFallParams, OVERLAP_BUG_REL};
use crate::checkpoint::{self, CheckpointData};
use crate::error::CompareError;
use crate::export::{vtk::VtkSeries, xyz::XyzSeries, Boundary, Exporter, Frame};
use crate::observables::Pipe;
use crate::output::create_dir;
use crate::scenario::{Progress, RunOptions, Scenario};
use scene::{Snapshot, WallRole};
use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::time::Instant;

/// How a checkpointed run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunEnd {
    /// It reached `t_end`; every output is written and the checkpoint is
    /// removed.
    Done(Box<PipeFallResult>),
    /// It stopped early at a sample time, with a checkpoint and the CSV
    /// tables complete up to that time.
    Stopped {
        /// The sample time, ms (during the preparation: the time since it
        /// began).
        t_ms: f64,
        /// The checkpoint written.
        checkpoint: PathBuf,
        /// True if the run stopped during the dynamic preparation.
        in_prep: bool,
    },
}

/// Removes the checkpoint of `out`, if there is one: a complete run does
/// not need it, and a new run must not leave an older run's checkpoint
/// beside its outputs.
fn remove_checkpoint(out: &Path) -> Result<(), CompareError> {
    let path = checkpoint::path_in(out);
    match std::fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(CompareError::io(&path, e)),
        _ => Ok(()),
    }
}

/// The frame series of a run with `--vtk` / `--dump`, going on after the
/// frames at `times` (s) already written (none for a new run).
pub struct FrameSeries {
    vtk: Option<VtkSeries>,
    xyz: Option<XyzSeries>,
}

impl FrameSeries {
    /// Opens the series `opts` asks for. Their fixed geometry (the box of
    /// the XYZ `Lattice`, the walls and wall disks of the VTK boundary
    /// files) comes from the packing of `p`, built again here: it is
    /// deterministic, and a resumed run has no scene of its own.
    pub fn open(
        out: &Path,
        p: &PipeFallParams,
        opts: &RunOptions<'_>,
        times: &[f64],
    ) -> Result<Self, CompareError> {
        if !(opts.vtk || opts.dump) {
            return Ok(Self {
                vtk: None,
                xyz: None,
            });
        }
        let boundary = Boundary::of(&scene::packing::pipe_packing(&p.packing())?.scene);
        Ok(Self {
            vtk: if opts.vtk {
                let v = VtkSeries::resume(&out.join("vtk"), "disks", times)?;
                v.write_boundary(&boundary)?;
                Some(v)
            } else {
                None
            },
            xyz: if opts.dump {
                Some(XyzSeries::resume(&out.join("xyz"), "disks", times.len())?.in_box(&boundary))
            } else {
                None
            },
        })
    }

    pub fn list(&mut self) -> Vec<&mut dyn Exporter> {
        let mut v: Vec<&mut dyn Exporter> = Vec::new();
        if let Some(x) = self.vtk.as_mut() {
            v.push(x);
        }
        if let Some(x) = self.xyz.as_mut() {
            v.push(x);
        }
        v
    }
}

/// A run in progress: parameters, frames, engine, state and tables.
pub struct Run<'a> {
    pub p: PipeFallParams,
    out: &'a Path,
    setup: Setup,
    engine: engine::PileEngine,
    pub state: RunState,
    tables: Tables,
    started: Instant,
    /// True for a run that has taken no step yet (not a resumed one).
    fresh: bool,
}

impl<'a> Run<'a> {
    /// Builds the packing and the engine at t = 0 (protocol steps 1 and 2).
    pub fn start(p: &PipeFallParams, out: &'a Path) -> Result<Self, CompareError> {
        p.validate()?;
        if p.engine == params::EngineKind::Both {
            return Err(CompareError::Inconsistent(
                "engine = both runs the two engines and compares them (pipe_fall::both::run_both); one run takes engine = ed or dem".into(),
            ));
        }
        create_dir(out)?;
        remove_checkpoint(out)?;
        let toml = p.to_toml()?;
        write_params(out, &toml)?;

        let packing = scene::packing::pipe_packing(&p.packing())?;
        let scene = &packing.scene;
        let pipe = Pipe::from_scene(scene).ok_or_else(|| {
            CompareError::Inconsistent("the packing has no pair of side walls".into())
        })?;
        let bottom = scene
            .wall_with_role(WallRole::Bottom)
            .ok_or_else(|| CompareError::Inconsistent("the packing has no bottom wall".into()))?;
        let started = Instant::now();

        let engine = engine::PileEngine::new(
            scene,
            (p.engine != params::EngineKind::Dem).then_some(ed::EdParams {
                t_c: p.t_c_s,
                queue: p.queue,
                neighbours: p.search.neighbours(),
                ..ed::EdParams::default()
            }),
            p.dem_params(),
        )?;
        let geometry = Geometry {
            x_left: pipe.x_left,
            x_right: pipe.x_right,
            top_m: packing.top_m,
            phi_bulk: packing.bulk_fraction,
            phi_whole: packing.whole_fraction,
            gravity: [scene.gravity.x, scene.gravity.y],
        };
        let setup = Setup::new(p, &geometry)?;
        let fall_start = FallStart {
            bottom,
            disk: p.disk_material(),
            walls: scene.materials_with_sides(p.wall_material()),
        };
        let state = RunState::new(p, scene, geometry, &setup, fall_start);
        let tables = Tables::create(out, &toml)?;
        let mut run = Self {
            p: p.clone(),
            out,
            setup,
            engine,
            state,
            tables,
            started,
            fresh: true,
        };
        if run.state.prep.is_none() {
            run.begin_fall()?;
        }
        Ok(run)
    }

    /// Protocol step 2, `t = 0`: the bottom goes, dissipation and friction
    /// come on, and the fall's clock starts at the engine's current time.
    fn begin_fall(&mut self) -> Result<(), CompareError> {
        let fs = &self.state.fall_start;
        self.engine.remove_wall(fs.bottom)?;
        self.engine.set_materials(fs.disk, &fs.walls)?;
        self.state.events.t0 = self.engine.time();
        // The activity front's slices: the pile as it is at t = 0.
        let top = prep::pile_top(&self.engine.snapshot());
        self.state.recorders.begin_fall(&self.setup, top);
        Ok(())
    }

    /// Rebuilds a run from the checkpoint `data` read from `out`, after
    /// checking everything it embeds (docs/checkpoints.md, "What resume
    /// checks"): its parameters go through the checks of a fresh run (as
    /// `compare run OUT/params.toml` would) and must be the parameters its
    /// CSV tables were written with; the engine's state must hold the
    /// run's disks; the run state must fit the schedule, the frames, the
    /// slices and the columns its parameters and geometry give. A state
    /// that fails any check is refused, and nothing in `out` is written.
    pub fn resume(data: &CheckpointData, out: &'a Path) -> Result<Self, CompareError> {
        let path = checkpoint::path_in(out);
        let bad = |message: String| CompareError::Checkpoint {
            path: path.clone(),
            message,
        };
        if data.scenario != PipeFall.name() {
            return Err(bad(format!(
                "it is a checkpoint of scenario '{}', not of pipe-fall",
                data.scenario
            )));
        }
        let p = checked_params(&data.params_toml).map_err(|e| {
            bad(format!(
                "its parameters are refused ({e}); expected those of a run that compare starts"
            ))
        })?;
        if p.seed != data.seed {
            return Err(bad(format!(
                "its parameters have seed {} but it was written for seed {}",
                p.seed, data.seed
            )));
        }
        if p.engine == params::EngineKind::Both {
            return Err(bad(
                "its parameters say engine = both, which writes no checkpoints".into(),
            ));
        }
        if let Some(dt) = data.checkpoint_every_ms {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(bad(format!(
                    "its checkpoint interval is {dt} ms; expected a simulated time > 0 ms"
                )));
            }
        }
        let engine =
            engine::PileEngine::from_checkpoint(p.engine == params::EngineKind::Dem, &data.engine)
                .map_err(bad)?;
        let (state, csv): (RunState, Vec<Vec<u8>>) = checkpoint::decode(&data.state, &path)?;
        let mut tables = Tables::resume(out, csv).map_err(bad)?;
        // (`checked_params` made sure the text is the parameters'.)
        let header = super::outputs::header(&data.params_toml);
        if let Some(k) = tables.headed_otherwise(&header) {
            return Err(bad(format!(
                "its table {} was written with other parameters than those it holds; expected a checkpoint as it was written",
                Tables::NAMES[k]
            )));
        }
        let setup = state::checked_setup(&p, &state, &engine, data).map_err(bad)?;
        create_dir(out)?;
        write_params(out, &setup.toml)?;
        Ok(Self {
            p,
            out,
            setup,
            engine,
            state,
            tables,
            started: Instant::now(),
            fresh: false,
        })
    }

    /// True once every sample is taken.
    fn done(&self) -> bool {
        self.state.next >= self.setup.schedule.len()
    }

    /// Runs the engine to the next sample time and hands the sample to the
    /// frame exporters and the recorders (protocol step 3); returns the
    /// time, ms.
    fn sample(&mut self, exporters: &mut [&mut dyn Exporter]) -> Result<f64, CompareError> {
        let tm = self.setup.schedule[self.state.next];
        let t = tm * 1e-3;
        let snap = self.run_to(t)?;
        let st = &mut self.state;
        let activity = st.events.activity.activity(t);
        let window_events = st.events.activity.events_in_window(t);
        for x in exporters.iter_mut() {
            x.frame(&Frame {
                snap: &snap,
                activity: &activity,
                collisions: &st.events.counts,
            })?;
        }
        if !exporters.is_empty() {
            st.frame_times.push(snap.time);
        }
        let sample = Sample {
            t,
            tm,
            snap: &snap,
            activity: &activity,
            window_events,
            events: &st.events,
            p: &self.p,
            setup: &self.setup,
            prep: st.prep_report.as_ref(),
        };
        st.recorders.sample(&sample, &mut self.tables)?;
        st.next += 1;
        Ok(tm)
    }

    /// Runs the engine to `t` (s) on the fall's clock, the recorders
    /// listening, and checks it: the disks there, or the error of an
    /// overlap beyond [`OVERLAP_BUG_REL`].
    fn run_to(&mut self, t: f64) -> Result<Snapshot, CompareError> {
        let Self {
            p, engine, state, ..
        } = self;
        let t_engine = state.events.t0 + t;
        let mut listener = state.recorders.listener(&mut state.events);
        engine.run_until(t_engine, &mut listener, &|e| collapse(e, p))?;
        let mut snap = engine.snapshot();
        // The fall's clock (the engine's less t0 would round).
        snap.time = t;
        for (rel, what) in engine.overlaps() {
            state.max_overlap = state.max_overlap.max(rel);
            if rel > OVERLAP_BUG_REL {
                return Err(CompareError::Overlap { time_s: t, what });
            }
        }
        Ok(snap)
    }

    /// Wall time of the simulation and its sampling so far, over every
    /// session of the run, s.
    fn wall_s(&self) -> f64 {
        self.state.wall_s + self.started.elapsed().as_secs_f64()
    }

    /// Writes the CSV tables so far and then the checkpoint, each
    /// atomically; `t_ms` is the sample just taken.
    fn checkpoint(&mut self, t_ms: f64, opts: &RunOptions<'_>) -> Result<PathBuf, CompareError> {
        self.tables.save()?;
        let prior = self.state.wall_s;
        self.state.wall_s = self.wall_s();
        let csv = self.tables.bytes()?;
        let state = checkpoint::encode(&(&self.state, &csv));
        self.state.wall_s = prior;
        let data = CheckpointData {
            scenario: PipeFall.name().into(),
            compare_version: env!("CARGO_PKG_VERSION").into(),
            params_toml: self.setup.toml.clone(),
            seed: self.p.seed,
            t_ms,
            checkpoint_every_ms: opts.checkpoint_every_ms,
            vtk: opts.vtk,
            dump: opts.dump,
            engine: self.engine.checkpoint_bytes()?,
            state: state?,
        };
        data.write(self.out)
    }

    /// Takes the samples left, with checkpoints and early stops as `opts`
    /// says; `None` once the last sample is taken, else the time and the
    /// checkpoint of the early stop and whether it fell in the preparation.
    pub fn drive(
        &mut self,
        progress: &dyn Progress,
        exporters: &mut [&mut dyn Exporter],
        opts: &RunOptions<'_>,
    ) -> Result<Option<(f64, PathBuf, bool)>, CompareError> {
        // A run that can be resumed writes its first checkpoint before any
        // step, table row or frame: whenever it is stopped or killed
        // after writing anything, a checkpoint is there to go on from. It
        // is not counted in `stop_after_checkpoints`.
        if std::mem::take(&mut self.fresh)
            && (opts.stop.is_some() || opts.checkpoint_every_ms.is_some())
        {
            self.checkpoint(0.0, opts)?;
        }
        let mut written = 0;
        if let Some((tm, path)) = self.drive_prep(progress, opts, &mut written)? {
            return Ok(Some((tm, path, true)));
        }
        let mut next_checkpoint = match self.state.next {
            0 => opts.checkpoint_every_ms,
            k => next_after(opts.checkpoint_every_ms, self.setup.schedule[k - 1]),
        };
        while !self.done() {
            let tm = self.sample(exporters)?;
            progress.update(tm * 1e-3, self.setup.t_end, self.engine.events());
            if self.done() {
                break;
            }
            if let Some(path) =
                self.checkpoint_point(tm, opts, &mut next_checkpoint, &mut written)?
            {
                return Ok(Some((tm, path, false)));
            }
        }
        Ok(None)
    }

    /// The dynamic preparation, if it is not over, window by window, with
    /// checkpoints at window ends on the preparation's own clock (counted
    /// in `written`); then `t = 0`. The time and checkpoint of an early
    /// stop, if there is one.
    fn drive_prep(
        &mut self,
        progress: &dyn Progress,
        opts: &RunOptions<'_>,
        written: &mut usize,
    ) -> Result<Option<(f64, PathBuf)>, CompareError> {
        let Some(prep) = &self.state.prep else {
            return Ok(None);
        };
        let every = opts.checkpoint_every_ms;
        let mut next_checkpoint = match prep.time() {
            0.0 => every,
            t => next_after(every, t * 1e3),
        };
        loop {
            let Self {
                engine,
                state,
                tables,
                ..
            } = self;
            let Some(prep) = state.prep.as_mut() else {
                return Ok(None);
            };
            match prep.advance(engine, &mut tables.stress)? {
                prep::PrepStep::Window(tm) => {
                    // The fall has not begun: its clock shows 0, the
                    // events counter moves.
                    progress.update(0.0, self.setup.t_end, self.engine.events());
                    if let Some(path) =
                        self.checkpoint_point(tm, opts, &mut next_checkpoint, written)?
                    {
                        return Ok(Some((tm, path)));
                    }
                }
                prep::PrepStep::Done(report) => {
                    state.prep = None;
                    state.prep_report = Some(*report);
                    self.begin_fall()?;
                }
            }
        }
    }

    /// At a sample or window end `tm` (ms): writes a checkpoint if one is
    /// due (`next`, moved on to the following one) or a stop was asked
    /// for, counting it in `written`; returns its path if the run must
    /// stop now.
    fn checkpoint_point(
        &mut self,
        tm: f64,
        opts: &RunOptions<'_>,
        next: &mut Option<f64>,
        written: &mut usize,
    ) -> Result<Option<PathBuf>, CompareError> {
        let stop = opts.stop.is_some_and(|s| s.load(Ordering::SeqCst));
        let due = next.is_some_and(|tc| tm + 1e-9 >= tc);
        if !(stop || due) {
            return Ok(None);
        }
        let path = self.checkpoint(tm, opts)?;
        *written += 1;
        *next = next_after(opts.checkpoint_every_ms, tm);
        let enough = opts.stop_after_checkpoints.is_some_and(|n| *written >= n);
        Ok((stop || enough).then_some(path))
    }

    /// Protocol step 4: the tables, the frames, every recorder's end
    /// outputs (crack tracks, figures), the summary and timing; removes the
    /// checkpoint, which a complete run no longer needs.
    pub fn finish(
        self,
        exporters: &mut [&mut dyn Exporter],
    ) -> Result<PipeFallResult, CompareError> {
        let wall_s = self.wall_s();
        let Self {
            p,
            out,
            setup,
            engine,
            state: mut st,
            tables,
            ..
        } = self;
        tables.finish()?;
        for x in exporters.iter_mut() {
            x.finish()?;
        }
        let mut result = PipeFallResult {
            params: p.clone(),
            phi_bulk: st.geometry.phi_bulk,
            phi_whole: st.geometry.phi_whole,
            events: engine.events(),
            collisions: st.events.activity.total(),
            wall_s,
            e_diss: st.events.dissipated,
            exits: st.events.exits,
            max_overlap_rel: st.max_overlap,
            prep: st.prep_report.clone(),
            ..PipeFallResult::blank()
        };
        let end = End {
            out,
            p: &p,
            setup: &setup,
            prep: st.prep_report.as_ref(),
        };
        st.recorders.finish(&end, &mut result)?;
        write_summary(out, &setup.toml, &result)?;
        remove_checkpoint(out)?;
        Ok(result)
    }
}

/// The first multiple of the checkpoint interval `every` (ms) after `tm`
/// (ms; times within a picosecond of a multiple count as on it); `None`
/// without an interval.
fn next_after(every: Option<f64>, tm: f64) -> Option<f64> {
    every.map(|dt| ((tm + 1e-9) / dt).floor() * dt + dt)
}

/// Wraps an engine error; a collapse suggests the TC model.
fn collapse(e: ed::EdError, p: &PipeFallParams) -> CompareError {
    CompareError::from_ed(e, p.t_c_s, PipeFallParams::default().t_c_s)
}

/// The parameters of a checkpoint's TOML `text`, through the checks of a
/// fresh run: read as the scenario file `params.toml` is (its ranges, then
/// [`PipeFallParams::validate`]), and written back to the same text.
fn checked_params(text: &str) -> Result<PipeFallParams, CompareError> {
    let file = format!("scenario = \"pipe-fall\"\n{text}");
    let f = crate::harness::ScenarioFile::parse(&file, Path::new("params.toml"))?;
    if f.scenario != PipeFall.name() {
        return Err(CompareError::Inconsistent(format!(
            "they name scenario '{}'",
            f.scenario
        )));
    }
    let p = PipeFall::params_from(&f.settings)?;
    if p.to_toml()? != text {
        return Err(CompareError::Inconsistent(
            "they are not written as compare writes them".into(),
        ));
    }
    Ok(p)
}
