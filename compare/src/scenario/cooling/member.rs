//! A cooling realization in progress: one seed's initial state in both
//! engines, sampled one sample time at a time (protocol step 3), with what
//! a checkpoint keeps of it ([`Saved`]: each engine's own checkpoint bytes
//! and the samples so far) and the checks of a resume.

use super::records::{pressures, EngineRun, Realization};
use super::{temperatures, CoolingParams};
use crate::error::CompareError;
use crate::scenario::ensemble::{self, Dissipated, Member};
use crate::scenario::Steps;
use scene::{CollisionRecord, Partner, Scene};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What the event-driven engine's observer has counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct EdCounts {
    /// Disk-disk collisions.
    collisions: u64,
    /// Collision virial since the last sample, J/m.
    virial: f64,
    /// Energy dissipated, J/m.
    dissipated: f64,
}

/// Collects what the event-driven engine reports.
struct EdTally<'a> {
    radius: &'a [f64],
    counts: &'a mut EdCounts,
}

impl ed::Observer for EdTally<'_> {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        let c = &mut *self.counts;
        if let Partner::Disk(j) = rec.partner {
            c.collisions += 1;
            c.virial += (self.radius[rec.i] + self.radius[j]) * rec.normal.dot(rec.impulse);
        }
        c.dissipated += rec.energy_lost;
    }
}

/// The box of a run: disks and area, m^2.
#[derive(Debug, Clone, Copy)]
struct Box2 {
    n: f64,
    area: f64,
}

impl Box2 {
    fn of(scene: &Scene) -> Self {
        Self {
            n: scene.disks.len() as f64,
            area: scene.domain.size().x * scene.domain.size().y,
        }
    }

    /// The box of the parameters, as [`super::initial_scene`] builds it
    /// (its domain from 0 to the side, so the same area bits).
    fn of_params(p: &CoolingParams) -> Self {
        let side = p.side_m();
        Self {
            n: p.n as f64,
            area: side * side,
        }
    }
}

/// The event-driven half of a realization in progress.
pub struct EdPart {
    engine: ed::Engine,
    /// Radius of each disk, by id, m.
    radius: Vec<f64>,
    counts: EdCounts,
    /// The samples so far (the pressure columns come at the end).
    run: EngineRun,
    /// The collision virial of each interval so far, J/m.
    w: Vec<f64>,
    max_overlap: f64,
    t_c: (f64, f64),
    space: Box2,
}

impl EdPart {
    /// The engine on `scene` at `t = 0` with the TC duration of `p`.
    pub fn new(p: &CoolingParams, scene: &Scene) -> Result<Self, CompareError> {
        let engine = ed::Engine::new(
            scene,
            ed::EdParams {
                t_c: p.ed_t_c_s,
                ..ed::EdParams::default()
            },
        )?;
        Ok(Self {
            engine,
            radius: scene.disks.iter().map(|d| d.radius()).collect(),
            counts: EdCounts::default(),
            run: EngineRun::default(),
            w: Vec::new(),
            max_overlap: 0.0,
            t_c: (p.ed_t_c_s, p.dem_t_c_s),
            space: Box2::of(scene),
        })
    }

    /// Runs the engine to `t` s and samples it.
    pub fn sample(&mut self, t: f64) -> Result<(), CompareError> {
        let started = Instant::now();
        let mut tally = EdTally {
            radius: &self.radius,
            counts: &mut self.counts,
        };
        let overlap = ensemble::ed_to(&mut self.engine, t, &mut tally, self.t_c.0, self.t_c.1)?;
        self.max_overlap = self.max_overlap.max(overlap);
        let (t_tr, t_rot) = temperatures(&self.engine.snapshot());
        let r = &mut self.run;
        r.t.push(t);
        r.t_tr.push(t_tr);
        r.t_rot.push(t_rot);
        r.tau
            .push(2.0 * self.counts.collisions as f64 / self.space.n);
        r.e_diss.push(self.counts.dissipated);
        if t > 0.0 {
            self.w.push(self.counts.virial);
        }
        self.counts.virial = 0.0;
        r.wall_s += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// The samples with their pressures, the events processed and the
    /// largest relative overlap the engine's check found at a sample.
    pub fn finish(mut self) -> (EngineRun, u64, f64) {
        let Box2 { n, area } = self.space;
        pressures(&mut self.run, &self.w, n / area, area);
        (self.run, self.engine.stats().events, self.max_overlap)
    }
}

/// The DEM half of a realization in progress.
struct DemPart {
    engine: dem::Engine,
    dissipated: Dissipated,
    run: EngineRun,
    /// The contact virial integrated over each interval so far, J/m.
    w: Vec<f64>,
    space: Box2,
}

impl DemPart {
    /// The spring-dashpot engine's parameters for `p`.
    fn params(p: &CoolingParams) -> dem::DemParams {
        dem::DemParams {
            t_c: p.dem_t_c_s,
            dt_fraction: p.dem_dt_fraction,
            ..dem::DemParams::default()
        }
    }

    /// Steps the engine to the step nearest `t` s and samples it there.
    fn sample(&mut self, t: f64, steps: &Steps<'_>) -> Result<(), CompareError> {
        let started = Instant::now();
        let dt = self.engine.dt();
        let mut virial = 0.0;
        ensemble::dem_to(&mut self.engine, t, &mut self.dissipated, steps, |e| {
            virial += dt * e.contacts().map(|c| c.branch.dot(c.force)).sum::<f64>();
        })?;
        let (t_tr, t_rot) = temperatures(&self.engine.snapshot());
        let r = &mut self.run;
        // Sample at the engine's own time (within half a step of t): the
        // virial integral covers exactly the steps since the last sample,
        // and `pressures` divides by the time between the two.
        r.t.push(self.engine.time());
        r.t_tr.push(t_tr);
        r.t_rot.push(t_rot);
        r.tau
            .push(2.0 * self.engine.stats().contacts_begun as f64 / self.space.n);
        r.e_diss.push(self.dissipated.0);
        if t > 0.0 {
            self.w.push(virial);
        }
        r.wall_s += started.elapsed().as_secs_f64();
        Ok(())
    }

    /// The samples with their pressures and the steps taken.
    fn finish(mut self) -> (EngineRun, u64) {
        let Box2 { n, area } = self.space;
        pressures(&mut self.run, &self.w, n / area, area);
        (self.run, self.engine.stats().steps)
    }
}

/// One realization in progress: one seed, both engines.
pub(super) struct InProgress {
    seed: u64,
    ed: EdPart,
    dem: DemPart,
}

/// What a checkpoint keeps of a realization at a sample: each engine's own
/// checkpoint and what was sampled and counted so far.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct Saved {
    seed: u64,
    ed_engine: Vec<u8>,
    ed_counts: EdCounts,
    ed: EngineRun,
    ed_w: Vec<f64>,
    ed_max_overlap: f64,
    dem_engine: Vec<u8>,
    dem_dissipated: f64,
    dem: EngineRun,
    dem_w: Vec<f64>,
}

/// Whether `r` holds `k` samples (and no pressure columns yet) and `w` the
/// virials of the intervals between them.
fn sampled(r: &EngineRun, w: &[f64], k: usize) -> bool {
    let columns = [&r.t, &r.t_tr, &r.t_rot, &r.tau, &r.e_diss];
    let none = [&r.t_mid, &r.t_tr_interval, &r.pressure, &r.z];
    columns.iter().all(|c| c.len() == k)
        && none.iter().all(|c| c.is_empty())
        && w.len() == k.saturating_sub(1)
}

impl InProgress {
    /// Both engines on the initial state `scene` of seed `seed`.
    pub(super) fn new(p: &CoolingParams, seed: u64, scene: &Scene) -> Result<Self, CompareError> {
        Ok(Self {
            seed,
            ed: EdPart::new(p, scene)?,
            dem: DemPart {
                engine: dem::Engine::new(scene, DemPart::params(p))?,
                dissipated: Dissipated::default(),
                run: EngineRun::default(),
                w: Vec::new(),
                space: Box2::of(scene),
            },
        })
    }

    /// The realization `s` of seed `seed` saved after `next` samples, the
    /// last at `t` s (0 before the first), checked against the run's
    /// parameters `p`; the message says what does not fit.
    pub(super) fn restore(
        p: &CoolingParams,
        s: Saved,
        seed: u64,
        next: usize,
        t: f64,
    ) -> Result<Self, String> {
        if s.seed != seed {
            return Err(format!("it is of seed {}, expected {seed}", s.seed));
        }
        if !sampled(&s.ed, &s.ed_w, next) || !sampled(&s.dem, &s.dem_w, next) {
            return Err(format!(
                "its samples do not fit its {next} sample times; expected a checkpoint as it was written"
            ));
        }
        let engine = ensemble::ed_from(&s.ed_engine, p.n, t, p.ed_t_c_s)?;
        let snap = engine.snapshot();
        let mut radius = vec![0.0; snap.id.iter().max().map_or(0, |&i| i + 1)];
        for (&id, &a) in snap.id.iter().zip(&snap.radius) {
            radius[id] = a;
        }
        let space = Box2::of_params(p);
        let ed = EdPart {
            engine,
            radius,
            counts: s.ed_counts,
            run: s.ed,
            w: s.ed_w,
            max_overlap: s.ed_max_overlap,
            t_c: (p.ed_t_c_s, p.dem_t_c_s),
            space,
        };
        let dem = DemPart {
            engine: ensemble::dem_from(&s.dem_engine, p.n, t, &DemPart::params(p))?,
            dissipated: Dissipated(s.dem_dissipated),
            run: s.dem,
            w: s.dem_w,
            space,
        };
        Ok(Self { seed, ed, dem })
    }
}

/// Whether the finished realization `r` of a checkpoint is of seed `seed`
/// with `samples` samples in both engines (the pressure columns between
/// them); else what is wrong.
pub(super) fn check_record(r: &Realization, seed: u64, samples: usize) -> Result<(), String> {
    let whole = |e: &EngineRun| {
        let columns = [&e.t, &e.t_tr, &e.t_rot, &e.tau, &e.e_diss];
        let intervals = [&e.t_mid, &e.t_tr_interval, &e.pressure, &e.z];
        columns.iter().all(|c| c.len() == samples)
            && intervals.iter().all(|c| c.len() + 1 == samples)
    };
    if r.seed != seed || !whole(&r.ed) || !whole(&r.dem) {
        return Err(format!(
            "its record (seed {}) is not a finished realization of seed {seed} with {samples} samples; expected a checkpoint as it was written",
            r.seed
        ));
    }
    Ok(())
}

impl Member for InProgress {
    type Saved = Saved;
    type Record = Realization;

    fn finish(self) -> Realization {
        let (ed, ed_events, ed_max_overlap_rel) = self.ed.finish();
        let (dem, dem_steps) = self.dem.finish();
        Realization {
            seed: self.seed,
            ed,
            dem,
            ed_events,
            dem_steps,
            ed_max_overlap_rel,
        }
    }

    fn record_steps(r: &Realization) -> u64 {
        r.dem_steps
    }

    fn sample(&mut self, t: f64, steps: &Steps<'_>) -> Result<(), CompareError> {
        self.ed.sample(t)?;
        self.dem.sample(t, steps)
    }

    fn save(&self) -> Result<Saved, CompareError> {
        Ok(Saved {
            seed: self.seed,
            ed_engine: self.ed.engine.checkpoint().to_bytes(),
            ed_counts: self.ed.counts,
            ed: self.ed.run.clone(),
            ed_w: self.ed.w.clone(),
            ed_max_overlap: self.ed.max_overlap,
            dem_engine: self.dem.engine.checkpoint()?.to_bytes(),
            dem_dissipated: self.dem.dissipated.0,
            dem: self.dem.run.clone(),
            dem_w: self.dem.w.clone(),
        })
    }

    fn dem_steps(&self) -> u64 {
        self.dem.engine.stats().steps
    }
}
