//! A short-fall realization in progress: one packing in both engines, the
//! bottom removed and the materials on (protocol step 2), sampled one
//! sample time at a time (step 3), with what a checkpoint keeps of it
//! ([`Saved`]: each engine's own checkpoint bytes and the samples so far)
//! and the checks of a resume.

use super::{EngineRun, Realization, Sample, ShortFallParams};
use crate::error::CompareError;
use crate::observables::energy::Energies;
use crate::observables::profile::{core_fraction, packing_profile, Slices};
use crate::observables::velocity::{centre_of_mass, layer_velocities};
use crate::observables::Pipe;
use crate::scenario::ensemble::{self, Dissipated, Member};
use crate::scenario::Steps;
use scene::packing::Packing;
use scene::{CollisionRecord, Snapshot, WallRole};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What both engines' runs share: the frame of the profiles and the pipe.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frame {
    pub pipe: Pipe,
    pub slices: Slices,
    pub d0: f64,
    pub gap: f64,
    pub g: scene::Vec2,
}

impl Frame {
    /// The observables of `snap` after `collisions` collisions that
    /// dissipated `e_diss` J/m, for `n` disks.
    fn sample(&self, snap: &Snapshot, e_diss: f64, collisions: u64, n: f64) -> Sample {
        let (y_cm, vy_cm) = centre_of_mass(snap);
        let e = Energies::of(snap, self.g);
        let (slip, n_wall) = super::wall_slip(snap, &self.pipe, self.gap);
        let (vy_wall, vy_centre) = layer_velocities(snap, &self.pipe, self.d0);
        Sample {
            t: snap.time,
            y_cm,
            vy_cm,
            e_tr: e.translational,
            e_rot: e.rotational,
            e_pot: e.potential,
            e_diss,
            slip,
            n_wall: n_wall as f64,
            vy_wall,
            vy_centre,
            phi_core: core_fraction(snap, &self.pipe),
            profile: packing_profile(snap, &self.pipe, &self.slices),
            collisions: 2.0 * collisions as f64 / n,
        }
    }
}

/// What the event-driven engine's observer has counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct EdTally {
    dissipated: f64,
    collisions: u64,
}

impl ed::Observer for EdTally {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.dissipated += rec.energy_lost;
        self.collisions += 1;
    }
}

/// What a realization keeps of its packing.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pile {
    /// Disks.
    pub n: usize,
    /// Total mass, kg/m.
    pub mass: f64,
    /// Packing fraction of the initial bulk band, if the pile has one.
    pub phi_bulk: Option<f64>,
}

impl Pile {
    pub(super) fn of(packing: &Packing) -> Self {
        let disks = &packing.scene.disks;
        Self {
            n: disks.len(),
            mass: disks.iter().map(|d| d.mass).sum(),
            phi_bulk: packing.bulk_fraction,
        }
    }
}

/// The event-driven engine's running checks: the largest relative overlap
/// at a sample, the energy balance (module docs of `short_fall`) and its
/// reference `(E(0), E_kin(0))`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct EdChecks {
    max_overlap: f64,
    balance: f64,
    e0: Option<(f64, f64)>,
}

impl EdChecks {
    /// Takes the ED sample `s` into the balance (NaN once a disk has
    /// left: `exited`).
    fn add(&mut self, s: &Sample, exited: bool) {
        let e = s.e_tr + s.e_rot + s.e_pot + s.e_diss;
        let (e_start, k0) = *self.e0.get_or_insert((e, s.e_tr + s.e_rot));
        if exited {
            self.balance = f64::NAN;
        } else if !self.balance.is_nan() {
            self.balance = self
                .balance
                .max((e - e_start).abs() / (k0 + s.e_diss).max(f64::MIN_POSITIVE));
        }
    }
}

/// One realization in progress: one seed, both engines.
pub(super) struct InProgress {
    seed: u64,
    frame: Frame,
    pile: Pile,
    t_c: (f64, f64),
    ed: ed::Engine,
    ed_tally: EdTally,
    ed_checks: EdChecks,
    ed_run: EngineRun,
    dem: dem::Engine,
    dem_tally: Dissipated,
    dem_run: EngineRun,
}

/// What a checkpoint keeps of a realization at a sample: each engine's own
/// checkpoint and what was sampled and counted so far.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct Saved {
    seed: u64,
    ed_engine: Vec<u8>,
    ed_tally: EdTally,
    ed_checks: EdChecks,
    ed: EngineRun,
    dem_engine: Vec<u8>,
    dem_dissipated: f64,
    dem: EngineRun,
}

/// The DEM engine's parameters for `p`.
fn dem_params(p: &ShortFallParams) -> dem::DemParams {
    dem::DemParams {
        t_c: p.dem_t_c_s,
        dt_fraction: p.dem_dt_fraction,
        ..dem::DemParams::default()
    }
}

/// Whether `r` holds `k` samples, each with a profile over `slices`.
fn sampled(r: &EngineRun, k: usize, slices: &Slices) -> bool {
    r.samples.len() == k && r.samples.iter().all(|s| s.profile.len() == slices.n)
}

impl InProgress {
    /// Both engines on `packing` (of seed `seed`), its bottom removed and
    /// the materials of `p` switched on (protocol step 2).
    pub(super) fn new(
        p: &ShortFallParams,
        seed: u64,
        packing: &Packing,
        frame: &Frame,
    ) -> Result<Self, CompareError> {
        let scene = &packing.scene;
        let bottom = scene
            .wall_with_role(WallRole::Bottom)
            .ok_or_else(|| CompareError::Inconsistent("the packing has no bottom wall".into()))?;
        let walls = scene.materials_with_sides(p.wall_material());
        let mut ed = ed::Engine::new(
            scene,
            ed::EdParams {
                t_c: p.ed_t_c_s,
                ..ed::EdParams::default()
            },
        )?;
        ed.remove_wall(bottom)?;
        ed.set_materials(p.disk_material(), &walls)?;
        let mut dem = dem::Engine::new(scene, dem_params(p))?;
        dem.remove_wall(bottom)?;
        dem.set_materials(p.disk_material(), &walls)?;
        Ok(Self {
            seed,
            frame: *frame,
            pile: Pile::of(packing),
            t_c: (p.ed_t_c_s, p.dem_t_c_s),
            ed,
            ed_tally: EdTally::default(),
            ed_checks: EdChecks::default(),
            ed_run: EngineRun::default(),
            dem,
            dem_tally: Dissipated::default(),
            dem_run: EngineRun::default(),
        })
    }

    /// The realization `s` of seed `seed` with the pile `pile`, saved after
    /// `next` samples, the last at `t` s (0 before the first), checked
    /// against the run's parameters `p` and `frame`; the message says what
    /// does not fit.
    pub(super) fn restore(
        p: &ShortFallParams,
        s: Saved,
        (seed, pile, frame): (u64, Pile, &Frame),
        next: usize,
        t: f64,
    ) -> Result<Self, String> {
        if s.seed != seed {
            return Err(format!("it is of seed {}, expected {seed}", s.seed));
        }
        let shapes = sampled(&s.ed, next, &frame.slices)
            && sampled(&s.dem, next, &frame.slices)
            && s.ed_checks.e0.is_some() == (next > 0);
        if !shapes {
            return Err(format!(
                "its samples do not fit its {next} sample times and {} profile slices; expected a checkpoint as it was written",
                frame.slices.n
            ));
        }
        Ok(Self {
            seed,
            frame: *frame,
            pile,
            t_c: (p.ed_t_c_s, p.dem_t_c_s),
            ed: ensemble::ed_from(&s.ed_engine, pile.n, t, p.ed_t_c_s)?,
            ed_tally: s.ed_tally,
            ed_checks: s.ed_checks,
            ed_run: s.ed,
            dem: ensemble::dem_from(&s.dem_engine, pile.n, t, &dem_params(p))?,
            dem_tally: Dissipated(s.dem_dissipated),
            dem_run: s.dem,
        })
    }

    /// Runs the event-driven engine to `t` s and samples it.
    fn sample_ed(&mut self, t: f64) -> Result<(), CompareError> {
        let started = Instant::now();
        let (t_c, fallback) = self.t_c;
        let overlap = ensemble::ed_to(&mut self.ed, t, &mut self.ed_tally, t_c, fallback)?;
        let c = &mut self.ed_checks;
        c.max_overlap = c.max_overlap.max(overlap);
        let n = self.pile.n as f64;
        let (diss, hits) = (self.ed_tally.dissipated, self.ed_tally.collisions);
        let s = self.frame.sample(&self.ed.snapshot(), diss, hits, n);
        c.add(&s, self.ed.stats().exits > 0);
        self.ed_run.samples.push(s);
        self.ed_run.wall_s += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// Steps the DEM engine to the step nearest `t` s and samples it.
    fn sample_dem(&mut self, t: f64, steps: &Steps<'_>) -> Result<(), CompareError> {
        let started = Instant::now();
        ensemble::dem_to(&mut self.dem, t, &mut self.dem_tally, steps, |_| ())?;
        let s = self.frame.sample(
            &self.dem.snapshot(),
            self.dem_tally.0,
            self.dem.stats().contacts_begun,
            self.pile.n as f64,
        );
        self.dem_run.samples.push(s);
        self.dem_run.wall_s += started.elapsed().as_secs_f64();
        Ok(())
    }
}

/// Whether the finished realization `r` of a checkpoint is of seed `seed`
/// with `samples` samples in both engines, each profile over `slices`;
/// else what is wrong.
pub(super) fn check_record(
    r: &Realization,
    seed: u64,
    samples: usize,
    slices: &Slices,
) -> Result<(), String> {
    if r.seed != seed || !sampled(&r.ed, samples, slices) || !sampled(&r.dem, samples, slices) {
        return Err(format!(
            "its record (seed {}) is not a finished realization of seed {seed} with {samples} samples of {} slices; expected a checkpoint as it was written",
            r.seed, slices.n
        ));
    }
    Ok(())
}

impl Member for InProgress {
    type Saved = Saved;
    type Record = Realization;

    fn finish(self) -> Realization {
        let (mut ed, mut dem) = (self.ed_run, self.dem_run);
        ed.events = self.ed.stats().events;
        ed.exits = self.ed.stats().exits;
        dem.events = self.dem.stats().steps;
        dem.exits = self.dem.stats().exits;
        Realization {
            seed: self.seed,
            ed,
            dem,
            mass: self.pile.mass,
            phi_bulk: self.pile.phi_bulk,
            ed_balance_rel: self.ed_checks.balance,
            ed_max_overlap_rel: self.ed_checks.max_overlap,
        }
    }

    fn record_steps(r: &Realization) -> u64 {
        r.dem.events
    }

    fn sample(&mut self, t: f64, steps: &Steps<'_>) -> Result<(), CompareError> {
        self.sample_ed(t)?;
        self.sample_dem(t, steps)
    }

    fn save(&self) -> Result<Saved, CompareError> {
        Ok(Saved {
            seed: self.seed,
            ed_engine: self.ed.checkpoint().to_bytes(),
            ed_tally: self.ed_tally,
            ed_checks: self.ed_checks,
            ed: self.ed_run.clone(),
            dem_engine: self.dem.checkpoint()?.to_bytes(),
            dem_dissipated: self.dem_tally.0,
            dem: self.dem_run.clone(),
        })
    }

    fn dem_steps(&self) -> u64 {
        self.dem.stats().steps
    }
}
