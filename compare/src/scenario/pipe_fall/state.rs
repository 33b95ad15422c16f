//! What a pipe-fall run has accumulated besides the engine and the CSV
//! tables ([`RunState`]), and its encoding in a checkpoint
//! ([`crate::checkpoint`], docs/checkpoints.md).
//!
//! `postcard` writes a struct as its fields one after the other, with
//! neither names nor lengths, so the order of the fields is the format.
//! The run state keeps each observable's state in its recorder, but the
//! checkpoint keeps the order of format version 2, fixed in one place
//! ([`Layout`]): the run's frame and schedule position, the shared event
//! counts with the stress accumulator, the crack tracker, the space-time
//! packing series, the velocity-profile sums, the energy reference and the
//! centre of mass at t = 0, the running maxima, the panels, the frames
//! exported, the wall time, the preparation, the change at t = 0, the
//! stress series and the contrast measures. A change of what is saved goes
//! with a new [`crate::checkpoint::FORMAT_VERSION`].

use super::prep::{Prep, PrepReport};
use super::recorders::contrast::Contrast;
use super::recorders::panels::{PanelRecorder, SavedSnapshot};
use super::recorders::{
    centre::CentreRecorder, cracks::CrackRecorder, energy::EnergyRecorder,
    packing::PackingRecorder, pile::PileRecorder, spin::SpinRecorder, stress::StressRecorder,
    velocity::VelocityRecorder, Events, Recorders,
};
use super::setup::{FallStart, Geometry, Setup};
use super::summary::PanelStats;
use super::{params, PipeFallParams};
use crate::observables::activity::ActivityCounter;
use crate::observables::cracks::CrackTracker;
use crate::observables::stress::StressProfile;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;

/// Everything a pipe-fall run has accumulated between samples, besides the
/// engine and the CSV tables: the event counts, every recorder's state
/// (activity counters, crack tracker, energies, velocity-profile sums, the
/// space-time series, the Fig. 1 panels taken so far), the frames exported
/// so far and the schedule position. Serializable (module docs), so that a
/// checkpoint carries it and a resumed run goes on exactly as an
/// uninterrupted one.
#[derive(Debug, Clone)]
pub struct RunState {
    pub(super) geometry: Geometry,
    /// Index in the schedule of the next sample.
    pub(super) next: usize,
    pub(super) events: Events,
    pub(super) recorders: Recorders,
    /// Largest overlap the engine's check found at the samples, relative
    /// to the contact distance.
    pub(super) max_overlap: f64,
    /// Times, s, of the frames handed to exporters so far.
    pub(super) frame_times: Vec<f64>,
    /// Wall time of the sessions before this one (a resumed run), s.
    pub(super) wall_s: f64,
    /// The dynamic preparation while it runs (`None` once it is over, and
    /// for the geometric one).
    pub(super) prep: Option<Prep>,
    /// What the dynamic preparation reported once over.
    pub(super) prep_report: Option<PrepReport>,
    /// What `t = 0` does to the engine.
    pub(super) fall_start: FallStart,
}

impl RunState {
    /// The state of a new run of `p` in `setup`, on the packing `scene`
    /// (its `geometry`) as built: at the start of the dynamic preparation,
    /// or at `t = 0` for the geometric one.
    pub(super) fn new(
        p: &PipeFallParams,
        scene: &scene::Scene,
        geometry: Geometry,
        setup: &Setup,
        fall_start: FallStart,
    ) -> Self {
        let radii: Vec<f64> = scene.disks.iter().map(|d| d.radius()).collect();
        let recorders = Recorders::new(setup, radii, geometry.top_m);
        let prep = (p.prep == params::Prep::Dynamic)
            .then(|| Prep::new(p, &recorders.stress.profile, setup.g.length()));
        Self {
            geometry,
            next: 0,
            events: Events::new(scene.disks.len(), p.window_ms * 1e-3),
            recorders,
            max_overlap: 0.0,
            frame_times: Vec::new(),
            wall_s: 0.0,
            prep,
            prep_report: None,
            fall_start,
        }
    }
}

/// The run state as a checkpoint holds it (format version 2, module
/// docs): borrowed from a [`RunState`] to save it, owned when read back.
#[derive(Serialize, Deserialize)]
struct Layout<'a> {
    geometry: Geometry,
    next: usize,
    activity: Cow<'a, ActivityCounter>,
    dissipated: f64,
    exits: usize,
    counts: Cow<'a, [u64]>,
    t0: f64,
    stress: Cow<'a, StressProfile>,
    tracker: Cow<'a, CrackTracker>,
    space_time_times: Cow<'a, [f64]>,
    space_time_values: Cow<'a, [Vec<f64>]>,
    vprof_sum: Cow<'a, [f64]>,
    vprof_samples: Cow<'a, [usize]>,
    /// `(E(0), E_kin(0))`, J/m.
    e0: Option<(f64, f64)>,
    cm0: (f64, f64),
    max_rel: f64,
    max_abs: f64,
    max_overlap: f64,
    panel_stats: Cow<'a, [PanelStats]>,
    panels: Cow<'a, [(SavedSnapshot, Vec<u32>)]>,
    frame_times: Cow<'a, [f64]>,
    wall_s: f64,
    prep: Cow<'a, Option<Prep>>,
    prep_report: Cow<'a, Option<PrepReport>>,
    fall_start: Cow<'a, FallStart>,
    stress_times: Cow<'a, [f64]>,
    stress_values: Cow<'a, [Vec<f64>]>,
    contrast: Cow<'a, Contrast>,
}

impl Serialize for RunState {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let (ev, r) = (&self.events, &self.recorders);
        Layout {
            geometry: self.geometry,
            next: self.next,
            activity: Cow::Borrowed(&ev.activity),
            dissipated: ev.dissipated,
            exits: ev.exits,
            counts: Cow::Borrowed(&ev.counts),
            t0: ev.t0,
            stress: Cow::Borrowed(&r.stress.profile),
            tracker: Cow::Borrowed(&r.cracks.tracker),
            space_time_times: Cow::Borrowed(&r.packing.times),
            space_time_values: Cow::Borrowed(&r.packing.values),
            vprof_sum: Cow::Borrowed(&r.velocity.sum),
            vprof_samples: Cow::Borrowed(&r.velocity.samples),
            e0: r.energy.e0,
            cm0: r.centre.cm0,
            max_rel: r.energy.max_rel,
            max_abs: r.energy.max_abs,
            max_overlap: self.max_overlap,
            panel_stats: Cow::Borrowed(&r.panels.stats),
            panels: Cow::Borrowed(&r.panels.panels),
            frame_times: Cow::Borrowed(&self.frame_times),
            wall_s: self.wall_s,
            prep: Cow::Borrowed(&self.prep),
            prep_report: Cow::Borrowed(&self.prep_report),
            fall_start: Cow::Borrowed(&self.fall_start),
            stress_times: Cow::Borrowed(&r.stress.times),
            stress_values: Cow::Borrowed(&r.stress.values),
            contrast: Cow::Borrowed(&r.contrast),
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for RunState {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let l = Layout::deserialize(deserializer)?;
        Ok(Self {
            geometry: l.geometry,
            next: l.next,
            events: Events {
                activity: l.activity.into_owned(),
                dissipated: l.dissipated,
                exits: l.exits,
                counts: l.counts.into_owned(),
                t0: l.t0,
            },
            recorders: Recorders {
                energy: EnergyRecorder {
                    e0: l.e0,
                    max_rel: l.max_rel,
                    max_abs: l.max_abs,
                },
                centre: CentreRecorder { cm0: l.cm0 },
                velocity: VelocityRecorder {
                    sum: l.vprof_sum.into_owned(),
                    samples: l.vprof_samples.into_owned(),
                },
                packing: PackingRecorder {
                    times: l.space_time_times.into_owned(),
                    values: l.space_time_values.into_owned(),
                },
                cracks: CrackRecorder {
                    tracker: l.tracker.into_owned(),
                },
                spin: SpinRecorder::default(),
                stress: StressRecorder {
                    profile: l.stress.into_owned(),
                    times: l.stress_times.into_owned(),
                    values: l.stress_values.into_owned(),
                },
                contrast: l.contrast.into_owned(),
                pile: PileRecorder,
                panels: PanelRecorder {
                    stats: l.panel_stats.into_owned(),
                    panels: l.panels.into_owned(),
                },
            },
            max_overlap: l.max_overlap,
            frame_times: l.frame_times.into_owned(),
            wall_s: l.wall_s,
            prep: l.prep.into_owned(),
            prep_report: l.prep_report.into_owned(),
            fall_start: l.fall_start.into_owned(),
        })
    }
}

/// The largest number of height slices or velocity columns a resumed run
/// accepts: the paper's pile has some 300 slices and 20 columns; a million
/// is far beyond any pipe that fits in memory with its disks, and keeps a
/// damaged geometry from asking for unbounded tables or canvases.
const MAX_CELLS: usize = 1_000_000;

/// The fixed frame of a resumed run of `p` from `state`, `engine` and the
/// checkpoint `data`, after checking that they fit together (the checks of
/// `driver::Run::resume`): the geometry is finite and gives bounded
/// slices and columns, every array of the run state has the length its
/// parameters and geometry give, the engine's disks are the run's, the
/// schedule position and the time agree, and the frames written so far
/// are the samples taken. The message says what does not fit.
pub(super) fn checked_setup(
    p: &PipeFallParams,
    state: &RunState,
    engine: &super::engine::PileEngine,
    data: &crate::checkpoint::CheckpointData,
) -> Result<Setup, String> {
    let setup = checked_geometry(p, state)?;
    check_shapes(p, state, engine, &setup)?;
    check_clock(p, state, engine, data, &setup)?;
    check_frames(state, data, &setup)?;
    Ok(setup)
}

/// The set-up of the checkpoint's pipe geometry: finite, and giving
/// bounded slices and columns.
fn checked_geometry(p: &PipeFallParams, state: &RunState) -> Result<Setup, String> {
    let g = &state.geometry;
    let finite = [
        g.x_left,
        g.x_right,
        g.top_m,
        g.phi_whole,
        g.gravity[0],
        g.gravity[1],
    ]
    .into_iter()
    .chain(g.phi_bulk)
    .all(f64::is_finite);
    if !finite || g.x_left >= g.x_right || g.top_m <= 0.0 {
        return Err(format!("its pipe geometry is impossible ({g:?})"));
    }
    let setup = Setup::new(p, g).map_err(|e| e.to_string())?;
    let pipe_ok = setup.pipe.width() > 0.0 && setup.pipe.width().is_finite();
    if !pipe_ok || setup.slices.n > MAX_CELLS || setup.n_cols > MAX_CELLS {
        return Err(format!(
            "its pipe geometry gives {} slices and {} columns (at most {MAX_CELLS} expected)",
            setup.slices.n, setup.n_cols
        ));
    }
    Ok(setup)
}

/// Every array of the run state has the length its parameters and
/// geometry give, and the engine's disks are the run's.
fn check_shapes(
    p: &PipeFallParams,
    state: &RunState,
    engine: &super::engine::PileEngine,
    setup: &Setup,
) -> Result<(), String> {
    let ev = &state.events;
    let r = &state.recorders;
    let n = ev.counts.len();
    let snap = engine.snapshot();
    let mut shapes = vec![
        (
            "disks of the engine's state",
            snap.len() <= n && snap.id.iter().all(|&i| i < n),
        ),
        (
            "activity counters",
            ev.activity.clone().activity(f64::NEG_INFINITY).len() == n,
        ),
        (
            "velocity-profile columns",
            r.velocity.sum.len() == setup.n_cols,
        ),
        (
            "velocity-profile counts",
            r.velocity.samples.len() == setup.n_cols,
        ),
        ("stress slices", r.stress.profile.slices() == setup.slices),
        (
            "stress series",
            r.stress.times.len() == r.stress.values.len(),
        ),
        (
            "packing series",
            r.packing.times.len() == r.packing.values.len(),
        ),
        (
            "wall materials",
            state.fall_start.walls.len() > state.fall_start.bottom,
        ),
    ];
    let rows = |v: &[Vec<f64>]| v.iter().all(|row| row.len() == setup.slices.n);
    shapes.push(("packing profiles", rows(&r.packing.values)));
    shapes.push(("stress profiles", rows(&r.stress.values)));
    // Each disk's collision count: the disks of the packing (and the wall
    // disks of rough walls), never fewer than n.
    shapes.push(("collision counts", n >= p.n));
    if let Some((what, _)) = shapes.iter().find(|(_, ok)| !ok) {
        return Err(format!(
            "its {what} do not fit its parameters and geometry; expected a checkpoint as it was written"
        ));
    }
    Ok(())
}

/// The schedule position, the checkpoint's time, the engine's clock and
/// the activity window agree.
fn check_clock(
    p: &PipeFallParams,
    state: &RunState,
    engine: &super::engine::PileEngine,
    data: &crate::checkpoint::CheckpointData,
    setup: &Setup,
) -> Result<(), String> {
    let ev = &state.events;
    let next = state.next;
    let t_ok = match &state.prep {
        Some(prep) => next == 0 && prep.time() * 1e3 == data.t_ms,
        None => match next.checked_sub(1) {
            // The checkpoint written before the first sample.
            None => data.t_ms == 0.0,
            Some(k) => setup.schedule.get(k) == Some(&data.t_ms),
        },
    };
    // In the fall, the engine stands at the fall's clock plus `t0` (to
    // within a microsecond, more than the DEM's time step and far less
    // than a sample interval); its activity window is the run's.
    let clock_ok =
        state.prep.is_some() || (engine.time() - (ev.t0 + data.t_ms * 1e-3)).abs() <= 1e-6;
    if !clock_ok || ev.activity.window() != p.window_ms * 1e-3 {
        return Err(format!(
            "its fall's clock (t0 = {} s, activity window {} s) does not fit its engine's time {} s at t = {} ms",
            ev.t0,
            ev.activity.window(),
            engine.time(),
            data.t_ms
        ));
    }
    if !t_ok || next >= setup.schedule.len() {
        return Err(format!(
            "its run state (sample {next} at {} ms) does not fit the schedule of its parameters ({} samples)",
            data.t_ms,
            setup.schedule.len()
        ));
    }
    Ok(())
}

/// The frames written so far are the samples taken.
fn check_frames(
    state: &RunState,
    data: &crate::checkpoint::CheckpointData,
    setup: &Setup,
) -> Result<(), String> {
    let next = state.next;
    let frames: &[f64] = if data.vtk || data.dump {
        &setup.schedule[..next]
    } else {
        &[]
    };
    let frames_ok = state.frame_times.len() == frames.len()
        && state
            .frame_times
            .iter()
            .zip(frames)
            .all(|(&t, &tm)| t == tm * 1e-3);
    if !frames_ok {
        return Err(format!(
            "its {} frame times do not match the {} samples taken with frames {}",
            state.frame_times.len(),
            frames.len(),
            if data.vtk || data.dump { "on" } else { "off" }
        ));
    }
    Ok(())
}
