//! What a pipe-fall run samples: one recorder per observable, behind the
//! small [`Recorder`] trait (lumol's split of a simulation's outputs: the
//! run decides when to sample, the recorders what is sampled). At every
//! sample time the run hands each recorder, in the order of
//! [`Recorders::all`], the same [`Sample`] (the disks, their activity, the
//! events since the start, the run's frames); a recorder writes its rows
//! into its tables ([`super::outputs::Tables`]) and leaves in [`Measured`]
//! what a later one uses (the packing profile for the contrast measures,
//! `sigma_yy` for the arch, everything for the Fig. 1 panels' statistics).
//! At the end each writes its own end outputs (the crack tracks, the
//! figures) and fills its part of the [`PipeFallResult`].
//!
//! Between samples the engine reports collisions and contact impulses to a
//! [`Listener`]: the event counts every observable shares ([`Events`]:
//! activity, dissipated energy, exits, collisions per disk), the stress
//! recorder's accumulator and the spin recorder's pair counter.

pub mod centre;
pub mod contrast;
pub mod cracks;
pub mod energy;
pub mod packing;
pub mod panels;
pub mod pile;
pub mod spin;
pub mod stress;
pub mod velocity;

use super::outputs::Tables;
use super::prep::PrepReport;
use super::setup::Setup;
use super::summary::PipeFallResult;
use super::{engine, PipeFallParams};
use crate::error::CompareError;
use crate::observables::activity::ActivityCounter;
use crate::observables::cracks::CrackTracker;
use crate::observables::spin::PairCounter;
use crate::observables::stress::StressProfile;
use contrast::Contrast;
use scene::{CollisionRecord, Snapshot};
use std::path::Path;

/// One observable's recorder.
pub trait Recorder {
    /// Measures the sample `s`: writes its rows into `tables` and what
    /// later recorders use into `m`.
    fn sample(
        &mut self,
        s: &Sample<'_>,
        m: &mut Measured,
        tables: &mut Tables,
    ) -> Result<(), CompareError>;

    /// At the end of the run: writes what the observable writes once
    /// (tables, figures) and fills its part of `result`.
    fn finish(&self, _end: &End<'_>, _result: &mut PipeFallResult) -> Result<(), CompareError> {
        Ok(())
    }
}

/// What every recorder sees of one sample.
pub struct Sample<'a> {
    /// The sample time on the fall's clock, s.
    pub t: f64,
    /// The same as scheduled, ms (the tables' `t_ms`).
    pub tm: f64,
    /// The disks present, at time `t`.
    pub snap: &'a Snapshot,
    /// Collisions of every disk in the activity window ending at `t`, by
    /// scene index.
    pub activity: &'a [u32],
    /// Collisions in that window.
    pub window_events: u64,
    /// The events since `t = 0`.
    pub events: &'a Events,
    pub p: &'a PipeFallParams,
    pub setup: &'a Setup,
    /// What the dynamic preparation reported (`None` for the geometric
    /// one).
    pub prep: Option<&'a PrepReport>,
}

/// What the recorders measured at a sample that later ones use; each
/// field says whose it is.
#[derive(Debug, Default)]
pub struct Measured {
    /// Mean activity of the disks present (energy).
    pub activity_mean: f64,
    /// Centre of mass behind free fall, mm, and mean `v_y` of the wall and
    /// centre layers, m/s (centre).
    pub lag_mm: f64,
    pub vy_wall: f64,
    pub vy_centre: f64,
    /// Packing fraction per slice and of the pile's core (packing).
    pub phi: Vec<f64>,
    pub phi_core: f64,
    /// Cracks present (cracks).
    pub cracks: usize,
    /// Spin correlations of neighbours and of active contacts (spin).
    pub spin_neighbour: Option<f64>,
    pub spin_active: Option<f64>,
    /// `sigma_yy` per slice, Pa (stress).
    pub sigma_yy: Vec<f64>,
    /// Dilution bands present and whether there is an arch (contrast).
    pub bands: usize,
    pub arch: bool,
}

/// What the end of a run gives its recorders.
pub struct End<'a> {
    /// The output folder.
    pub out: &'a Path,
    pub p: &'a PipeFallParams,
    pub setup: &'a Setup,
    pub prep: Option<&'a PrepReport>,
}

/// The event counts the observables share, since `t = 0`.
#[derive(Debug, Clone)]
pub struct Events {
    pub activity: ActivityCounter,
    /// Energy dissipated, J/m.
    pub dissipated: f64,
    /// Disks that left through the outflow.
    pub exits: usize,
    /// Collisions of each disk (for the frame exporters).
    pub counts: Vec<u64>,
    /// Engine time of the fall's `t = 0` (the end of the preparation; 0
    /// for the geometric one), s: the records reach the observables in the
    /// fall's time.
    pub t0: f64,
}

impl Events {
    /// No events yet, for `n` disks and an activity window of `window_s`.
    pub fn new(n: usize, window_s: f64) -> Self {
        Self {
            activity: ActivityCounter::new(n, window_s),
            dissipated: 0.0,
            exits: 0,
            counts: vec![0; n],
            t0: 0.0,
        }
    }
}

/// The engine's observer during the fall (module docs).
pub struct Listener<'a> {
    events: &'a mut Events,
    stress: &'a mut StressProfile,
    pairs: &'a mut PairCounter,
}

impl Listener<'_> {
    /// A collision (ED) or a completed contact (DEM, reported at its end
    /// with the time it began).
    fn collision(&mut self, rec: &CollisionRecord) {
        let ev = &mut *self.events;
        let rec = &CollisionRecord {
            time: rec.time - ev.t0,
            ..*rec
        };
        ev.activity.record(rec);
        self.stress.record(rec);
        self.pairs.record(rec);
        ev.dissipated += rec.energy_lost;
        if let Some(c) = ev.counts.get_mut(rec.i) {
            *c += 1;
        }
        if let scene::Partner::Disk(j) = rec.partner {
            if let Some(c) = ev.counts.get_mut(j) {
                *c += 1;
            }
        }
    }
}

impl ed::Observer for Listener<'_> {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collision(rec);
    }

    fn on_exit(&mut self, _id: usize, _time: f64) {
        self.events.exits += 1;
    }
}

impl dem::Observer for Listener<'_> {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collision(rec);
    }

    fn on_exit(&mut self, _id: usize, _time: f64) {
        self.events.exits += 1;
    }
}

impl engine::PileObserver for Listener<'_> {
    fn contact_impulse(&mut self, y_i: f64, r: scene::Vec2, dp: scene::Vec2) {
        self.stress.deposit(y_i, r, dp);
    }
}

/// Every recorder of a run.
#[derive(Debug, Clone)]
pub struct Recorders {
    pub energy: energy::EnergyRecorder,
    pub centre: centre::CentreRecorder,
    pub velocity: velocity::VelocityRecorder,
    pub packing: packing::PackingRecorder,
    pub cracks: cracks::CrackRecorder,
    pub spin: spin::SpinRecorder,
    pub stress: stress::StressRecorder,
    pub contrast: Contrast,
    pub pile: pile::PileRecorder,
    pub panels: panels::PanelRecorder,
}

impl Recorders {
    /// The recorders of a run in `setup`, for a pile of disks of `radii`
    /// (m) reaching up to `y_top` (m).
    pub fn new(setup: &Setup, radii: Vec<f64>, y_top: f64) -> Self {
        Self {
            energy: energy::EnergyRecorder::default(),
            centre: centre::CentreRecorder::default(),
            velocity: velocity::VelocityRecorder::new(setup.n_cols),
            packing: packing::PackingRecorder::default(),
            cracks: cracks::CrackRecorder {
                tracker: CrackTracker::new(0.5 * setup.d0),
            },
            spin: spin::SpinRecorder::default(),
            stress: stress::StressRecorder::new(StressProfile::new(
                &setup.slices,
                setup.pipe.width(),
                radii,
                0.0,
            )),
            contrast: Contrast::new(&setup.slices, y_top, setup.d0),
            pile: pile::PileRecorder,
            panels: panels::PanelRecorder::default(),
        }
    }

    /// Protocol step 2, `t = 0`: the stress accumulates from now on, and
    /// the activity front's slices are those of the pile as it is, up to
    /// `y_top` (m).
    pub fn begin_fall(&mut self, setup: &Setup, y_top: f64) {
        self.stress.profile.restart(0.0);
        self.contrast = Contrast::new(&setup.slices, y_top, setup.d0);
    }

    /// The engine's observer until the next sample, counting into `events`.
    pub fn listener<'a>(&'a mut self, events: &'a mut Events) -> Listener<'a> {
        Listener {
            events,
            stress: &mut self.stress.profile,
            pairs: &mut self.spin.pairs,
        }
    }

    /// Every recorder, in sampling order: a recorder comes after those
    /// whose [`Measured`] values it uses.
    fn all(&mut self) -> [&mut dyn Recorder; 10] {
        [
            &mut self.energy,
            &mut self.centre,
            &mut self.velocity,
            &mut self.packing,
            &mut self.cracks,
            &mut self.spin,
            &mut self.stress,
            &mut self.contrast,
            &mut self.pile,
            &mut self.panels,
        ]
    }

    /// Hands the sample `s` to every recorder.
    pub fn sample(&mut self, s: &Sample<'_>, tables: &mut Tables) -> Result<(), CompareError> {
        let mut m = Measured::default();
        self.all()
            .into_iter()
            .try_for_each(|r| r.sample(s, &mut m, tables))
    }

    /// The end of the run for every recorder.
    pub fn finish(
        &mut self,
        end: &End<'_>,
        result: &mut PipeFallResult,
    ) -> Result<(), CompareError> {
        self.all()
            .into_iter()
            .try_for_each(|r| r.finish(end, result))
    }
}
