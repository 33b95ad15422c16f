//! The short-fall scenario: a small polydisperse pile released in a narrow
//! pipe, in both engines side by side (issue "the comparison harness").
//!
//! Protocol (the pipe-fall protocol of docs/model.md section 5 at a small
//! size):
//! 1. Build the pile with `scene::packing::pipe_packing` (seeded): `N`
//!    disks of diameters uniform in `[d0 - w0, d0 + w0]` resting on a
//!    bottom between two flat side walls `L` apart, velocities of
//!    `sqrt(<v^2>) = v_rms`, all materials elastic and smooth.
//! 2. At `t = 0` remove the bottom and switch the Fig. 1 materials on:
//!    disk-disk `(eps, mu, beta0)`, side walls `(eps_w, mu_w, beta0_w)`.
//! 3. Run the event-driven engine (TC model with contact duration `t_c`,
//!    docs/model.md section 4) and the DEM reference (spring-dashpot with
//!    contact duration `dem_t_c`, docs/model.md section 6) from the same
//!    scene to `t_end`, sampling both at the same times.
//! 4. Repeat for `runs` packings of consecutive seeds (in parallel) and
//!    average the samples: one small pile's fall is chaotic, the ensemble
//!    mean is not. ED/DEM differences of the final values are also given
//!    paired, as the mean and standard error over the realizations of the
//!    per-seed difference, which scatters far less than either engine.
//!
//! Observables at each sample (engine-independent, on the snapshots):
//!
//! - centre of mass `y_cm = sum m y / sum m` and its velocity, against the
//!   free fall `y_cm(0) + v_cm(0) t - g t^2 / 2` (the analytic curve);
//! - translational and rotational kinetic energy, `sum m v^2 / 2` and
//!   `sum q m a^2 w^2 / 2`, and the energy dissipated by collisions (ED:
//!   the records' `energy_lost`; DEM: the same, counted when a contact
//!   ends). The analytic curve of the translational energy is the
//!   dissipation-free free fall `E_tr(0) + M g^2 t^2 / 2` (the initial
//!   velocities have zero total momentum), an upper bound;
//! - the wall slip velocity: the mean vertical velocity of the contact
//!   point of the disks in the wall layer (gap to a side wall below
//!   `wall_gap`), `v_y - a w` at the left wall (normal `+x`) and
//!   `v_y + a w` at the right one (normal `-x`): the contact point is
//!   `r - a n` and moves with `v + w z x (-a n)`; 0 for a disk rolling
//!   down the wall, negative when it slides down;
//! - the mean vertical velocity of the wall layer and of the centre layer
//!   (`crate::observables::velocity::layer_velocities`, one `d0`);
//! - the packing fraction of the pile's core (10th to 90th height
//!   percentile) and the packing-fraction profile in horizontal slices
//!   (`crate::observables::profile`), whose ED/DEM difference is
//!   summarised as the mean absolute difference over the slices the pile
//!   occupies.

pub mod params;

pub use params::ShortFallParams;

pub use super::ensemble::mean_sem;
use super::ensemble::{self, Dissipated};
use super::{ComparisonScenario, Progress, Steps};
use crate::error::CompareError;
use crate::harness::{Comparison, Curve, Observable, Series, Source};
use crate::observables::energy::Energies;
use crate::observables::profile::{core_fraction, packing_profile, Slices};
use crate::observables::velocity::{centre_of_mass, free_fall, layer_velocities};
use crate::observables::Pipe;
use crate::output::{num, CsvOut};
use crate::params::ScenarioParams;
use scene::{CollisionRecord, Snapshot, WallRole};
use std::path::Path;
use std::time::Instant;

/// The short-fall scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShortFall;

impl ComparisonScenario for ShortFall {
    type Params = ShortFallParams;
    const NAME: &'static str = "short-fall";
    const ABOUT: &'static str =
        "a small polydisperse pile released in a narrow pipe for 10 ms: centre of mass, energies, wall slip, packing, ED vs DEM";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(p: &ShortFallParams, progress: &dyn Progress) -> Result<Comparison, CompareError> {
        run(p, progress)?.comparison()
    }

    /// Also writes the packing-fraction profiles ([`ShortFallRun::write_profiles`]).
    fn compute_into(
        p: &ShortFallParams,
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        let r = run(p, progress)?;
        let c = r.comparison()?;
        c.write_outputs(out)?;
        r.write_profiles(out, &c.scenario_file())?;
        Ok(c)
    }
}

/// The observables of one snapshot.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Centre of mass height, m.
    pub y_cm: f64,
    /// Centre of mass vertical velocity, m/s.
    pub vy_cm: f64,
    /// Translational kinetic energy, J/m.
    pub e_tr: f64,
    /// Rotational kinetic energy, J/m.
    pub e_rot: f64,
    /// Potential energy from the removed bottom, J/m.
    pub e_pot: f64,
    /// Energy dissipated by collisions so far, J/m.
    pub e_diss: f64,
    /// Mean vertical velocity of the wall-layer disks' contact points, m/s
    /// (NaN if the layer is empty).
    pub slip: f64,
    /// Disks in the wall layer (a mean over runs need not be whole).
    pub n_wall: f64,
    /// Mean vertical velocity of the wall layer (one `d0`), m/s.
    pub vy_wall: f64,
    /// Mean vertical velocity of the centre layer (one `d0`), m/s.
    pub vy_centre: f64,
    /// Packing fraction of the core.
    pub phi_core: f64,
    /// Packing fraction of each slice.
    pub profile: Vec<f64>,
    /// Collisions per particle so far, `2 C / N` (DEM: contacts begun;
    /// wall collisions count once).
    pub collisions: f64,
}

/// Mean vertical velocity of the contact point of the disks whose gap to
/// a side wall of `pipe` is below `gap` (module docs), and their number;
/// NaN for none.
pub fn wall_slip(snap: &Snapshot, pipe: &Pipe, gap: f64) -> (f64, usize) {
    let (mut sum, mut n) = (0.0, 0usize);
    for k in 0..snap.len() {
        let (x, a) = (snap.pos[k].x, snap.radius[k]);
        let (v, w) = (snap.vel[k].y, snap.spin[k]);
        if x - pipe.x_left - a < gap {
            sum += v - a * w;
            n += 1;
        }
        if pipe.x_right - x - a < gap {
            sum += v + a * w;
            n += 1;
        }
    }
    (if n > 0 { sum / n as f64 } else { f64::NAN }, n)
}

/// What both engines' runs share: the frame of the profiles and the pipe.
struct Frame {
    pipe: Pipe,
    slices: Slices,
    d0: f64,
    gap: f64,
    g: scene::Vec2,
}

impl Frame {
    fn sample(&self, snap: &Snapshot, e_diss: f64, collisions: u64, n: f64) -> Sample {
        let (y_cm, vy_cm) = centre_of_mass(snap);
        let e = Energies::of(snap, self.g);
        let (slip, n_wall) = wall_slip(snap, &self.pipe, self.gap);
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

/// One engine's samples.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EngineRun {
    /// The samples, in time order.
    pub samples: Vec<Sample>,
    /// Events (ED: collisions, crossings; DEM: steps).
    pub events: u64,
    /// Disks that left through the outflow.
    pub exits: u64,
    /// Wall time, s.
    pub wall_s: f64,
}

impl EngineRun {
    /// The values of one observable over the samples.
    pub fn values(&self, f: impl Fn(&Sample) -> f64) -> Vec<f64> {
        self.samples.iter().map(f).collect()
    }

    /// Sample times, ms.
    pub fn t_ms(&self) -> Vec<f64> {
        self.values(|s| s.t * 1e3)
    }

    /// The ensemble mean of runs sampled at the same times: every field
    /// averaged sample by sample (the slip over the runs whose wall layer
    /// is not empty), events and exits summed.
    pub fn mean(runs: &[&EngineRun]) -> EngineRun {
        let Some(first) = runs.first() else {
            return EngineRun::default();
        };
        let n = runs.len() as f64;
        let samples = (0..first.samples.len())
            .map(|k| {
                let at: Vec<&Sample> = runs.iter().map(|r| &r.samples[k]).collect();
                let avg = |f: &dyn Fn(&Sample) -> f64| at.iter().map(|s| f(s)).sum::<f64>() / n;
                let slips: Vec<f64> = at
                    .iter()
                    .map(|s| s.slip)
                    .filter(|x| x.is_finite())
                    .collect();
                let slip = if slips.is_empty() {
                    f64::NAN
                } else {
                    slips.iter().sum::<f64>() / slips.len() as f64
                };
                Sample {
                    t: at[0].t,
                    y_cm: avg(&|s| s.y_cm),
                    vy_cm: avg(&|s| s.vy_cm),
                    e_tr: avg(&|s| s.e_tr),
                    e_rot: avg(&|s| s.e_rot),
                    e_pot: avg(&|s| s.e_pot),
                    e_diss: avg(&|s| s.e_diss),
                    slip,
                    n_wall: avg(&|s| s.n_wall),
                    vy_wall: avg(&|s| s.vy_wall),
                    vy_centre: avg(&|s| s.vy_centre),
                    phi_core: avg(&|s| s.phi_core),
                    profile: (0..at[0].profile.len())
                        .map(|j| at.iter().map(|s| s.profile[j]).sum::<f64>() / n)
                        .collect(),
                    collisions: avg(&|s| s.collisions),
                }
            })
            .collect();
        EngineRun {
            samples,
            events: runs.iter().map(|r| r.events).sum(),
            exits: runs.iter().map(|r| r.exits).sum(),
            wall_s: runs.iter().map(|r| r.wall_s).sum(),
        }
    }
}

/// One realization of the protocol: one seed, both engines.
#[derive(Debug, Clone, PartialEq)]
pub struct Realization {
    /// The packing's seed.
    pub seed: u64,
    /// The event-driven run.
    pub ed: EngineRun,
    /// The DEM run.
    pub dem: EngineRun,
    /// Total mass, kg/m.
    pub mass: f64,
    /// Packing fraction of the initial bulk band, if the pile has one.
    pub phi_bulk: Option<f64>,
    /// Largest `|E_kin + E_pot + E_diss - E(0)|` of the ED run over the
    /// samples, relative to the kinetic plus dissipated energy (NaN once a
    /// disk has left).
    pub ed_balance_rel: f64,
    /// Largest relative overlap the ED engine's check found at a sample.
    pub ed_max_overlap_rel: f64,
}

/// The result of a short-fall run: the ensemble means over the
/// realizations and the realizations themselves.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortFallRun {
    /// The parameters.
    pub params: ShortFallParams,
    /// The slices of the packing profiles.
    pub slices: Slices,
    /// Mean total mass, kg/m.
    pub mass: f64,
    /// Vertical gravity, m/s^2 (negative).
    pub g_y: f64,
    /// The event-driven runs' ensemble mean.
    pub ed: EngineRun,
    /// The DEM runs' ensemble mean.
    pub dem: EngineRun,
    /// Every realization, in seed order.
    pub realizations: Vec<Realization>,
}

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

/// Sample times, s: every `sample` from 0 to `t_end` (included).
pub fn schedule(p: &ShortFallParams) -> Vec<f64> {
    let n = (p.t_end_ms / p.sample_ms + 1e-9).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 * p.sample_ms * 1e-3).collect();
    if (p.t_end_ms * 1e-3 - t[n]).abs() > 1e-12 {
        t.push(p.t_end_ms * 1e-3);
    }
    t
}

/// Runs both engines on one packing (protocol steps 2 and 3).
fn run_realization(
    p: &ShortFallParams,
    seed: u64,
    packing: &scene::packing::Packing,
    frame: &Frame,
    steps: &Steps<'_>,
) -> Result<Realization, CompareError> {
    let scene = &packing.scene;
    let bottom = scene
        .wall_with_role(WallRole::Bottom)
        .ok_or_else(|| CompareError::Inconsistent("the packing has no bottom wall".into()))?;
    let times = schedule(p);
    let walls = scene.materials_with_sides(p.wall_material());
    let n = scene.disks.len() as f64;

    // Event-driven run.
    let started = Instant::now();
    let mut ed_engine = ed::Engine::new(
        scene,
        ed::EdParams {
            t_c: p.ed_t_c_s,
            ..ed::EdParams::default()
        },
    )?;
    ed_engine.remove_wall(bottom)?;
    ed_engine.set_materials(p.disk_material(), &walls)?;
    let mut tally = EdTally {
        dissipated: 0.0,
        collisions: 0,
    };
    let mut ed_run = EngineRun::default();
    let mut max_overlap: f64 = 0.0;
    let mut balance: f64 = 0.0;
    let mut e0 = None;
    for &t in &times {
        let overlap = ensemble::ed_to(&mut ed_engine, t, &mut tally, p.ed_t_c_s, p.dem_t_c_s)?;
        max_overlap = max_overlap.max(overlap);
        let s = frame.sample(&ed_engine.snapshot(), tally.dissipated, tally.collisions, n);
        let e = s.e_tr + s.e_rot + s.e_pot + s.e_diss;
        let (e_start, k0) = *e0.get_or_insert((e, s.e_tr + s.e_rot));
        if ed_engine.stats().exits > 0 {
            balance = f64::NAN;
        } else if !balance.is_nan() {
            balance = balance.max((e - e_start).abs() / (k0 + s.e_diss).max(f64::MIN_POSITIVE));
        }
        ed_run.samples.push(s);
    }
    ed_run.events = ed_engine.stats().events;
    ed_run.exits = ed_engine.stats().exits;
    ed_run.wall_s = started.elapsed().as_secs_f64();

    // DEM run.
    let started = Instant::now();
    let mut dem_engine = dem::Engine::new(
        scene,
        dem::DemParams {
            t_c: p.dem_t_c_s,
            dt_fraction: p.dem_dt_fraction,
            ..dem::DemParams::default()
        },
    )?;
    dem_engine.remove_wall(bottom)?;
    dem_engine.set_materials(p.disk_material(), &walls)?;
    let mut dtally = Dissipated::default();
    let mut dem_run = EngineRun::default();
    for &t in &times {
        ensemble::dem_to(&mut dem_engine, t, &mut dtally, steps, |_| ())?;
        let s = frame.sample(
            &dem_engine.snapshot(),
            dtally.0,
            dem_engine.stats().contacts_begun,
            n,
        );
        dem_run.samples.push(s);
    }
    dem_run.events = dem_engine.stats().steps;
    dem_run.exits = dem_engine.stats().exits;
    dem_run.wall_s = started.elapsed().as_secs_f64();

    Ok(Realization {
        seed,
        ed: ed_run,
        dem: dem_run,
        mass: scene.disks.iter().map(|d| d.mass).sum(),
        phi_bulk: packing.bulk_fraction,
        ed_balance_rel: balance,
        ed_max_overlap_rel: max_overlap,
    })
}

/// Runs the protocol (module docs) for the seeds `seed .. seed + runs`, in
/// parallel, and averages.
pub fn run(p: &ShortFallParams, progress: &dyn Progress) -> Result<ShortFallRun, CompareError> {
    p.validate()?;
    let seeds = ensemble::seeds(p.seed, p.runs);
    let packings = seeds
        .iter()
        .map(|&seed| scene::packing::pipe_packing(&ShortFallParams { seed, ..p.clone() }.packing()))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = &packings[0].scene;
    let pipe = Pipe::from_scene(scene).ok_or_else(|| {
        CompareError::Inconsistent("the packing has no pair of side walls".into())
    })?;
    let times = schedule(p);
    let t_end = *times.last().expect("at least t = 0");
    let d0 = p.d0_mm * 1e-3;
    let g = scene.gravity;
    // Profiles from below the deepest free fall (plus the initial spread of
    // velocities) to above the highest pile.
    let slice = p.slice_mm * 1e-3;
    let fall = 0.5 * g.length() * t_end * t_end + 3.0 * p.v_rms_m_s * t_end;
    let y_lo = ((-fall - 2.0 * d0) / slice).floor() * slice;
    let top = packings
        .iter()
        .map(|k| k.top_m)
        .fold(f64::NEG_INFINITY, f64::max);
    let y_hi = top + 2.0 * d0;
    let slices = Slices {
        y0: y_lo,
        dy: slice,
        n: ((y_hi - y_lo) / slice).ceil() as usize,
    };
    let frame = Frame {
        pipe,
        slices,
        d0,
        gap: p.wall_gap_mm * 1e-3,
        g,
    };
    let steps = ensemble::dem_steps(t_end, p.dem_dt_fraction, p.dem_t_c_s, p.runs, progress);
    let items: Vec<_> = seeds.iter().zip(&packings).collect();
    let realizations = ensemble::realize(&items, |&(&seed, packing)| {
        run_realization(p, seed, packing, &frame, &steps)
    })?;
    let ed = EngineRun::mean(&realizations.iter().map(|r| &r.ed).collect::<Vec<_>>());
    let dem = EngineRun::mean(&realizations.iter().map(|r| &r.dem).collect::<Vec<_>>());
    Ok(ShortFallRun {
        params: p.clone(),
        slices,
        mass: realizations.iter().map(|r| r.mass).sum::<f64>() / realizations.len() as f64,
        g_y: g.y,
        ed,
        dem,
        realizations,
    })
}

impl ShortFallRun {
    /// The slices the pile occupies in either engine at sample `k`: those
    /// with a packing fraction above 0.05 in one of them.
    fn occupied(&self, k: usize) -> Vec<usize> {
        let (a, b) = (&self.ed.samples[k].profile, &self.dem.samples[k].profile);
        (0..a.len())
            .filter(|&j| a[j] > 0.05 || b[j] > 0.05)
            .collect()
    }

    /// Mean absolute difference of the ED and DEM packing-fraction profiles
    /// over the occupied slices at each sample (NaN if none).
    pub fn profile_difference(&self) -> Vec<f64> {
        (0..self.ed.samples.len().min(self.dem.samples.len()))
            .map(|k| {
                let occ = self.occupied(k);
                let (a, b) = (&self.ed.samples[k].profile, &self.dem.samples[k].profile);
                if occ.is_empty() {
                    f64::NAN
                } else {
                    occ.iter().map(|&j| (a[j] - b[j]).abs()).sum::<f64>() / occ.len() as f64
                }
            })
            .collect()
    }

    /// The series, metrics and summary of the run.
    pub fn comparison(&self) -> Result<Comparison, CompareError> {
        let p = &self.params;
        let mut c = Comparison::new("short-fall", p.to_toml()?);
        let (ed, dem) = (&self.ed, &self.dem);
        let (t_ed, t_dem) = (ed.t_ms(), dem.t_ms());
        let s0 = &ed.samples[0];
        let free: Vec<(f64, f64)> = ed
            .samples
            .iter()
            .map(|s| free_fall(s0.y_cm, s0.vy_cm, self.g_y, s.t))
            .collect();
        let mut s = Series::new("time", "the falling pile against time", "t", "ms");
        let mut add = |o: Observable, f: &dyn Fn(&Sample) -> f64, analytic: Option<Vec<f64>>| {
            let mut o = o
                .with(Curve::new(Source::Ed, t_ed.clone(), ed.values(f)))
                .with(Curve::new(Source::Dem, t_dem.clone(), dem.values(f)));
            if let Some(y) = analytic {
                o = o.with(Curve::new(Source::Analytic, t_ed.clone(), y));
            }
            s.add(o);
        };
        let e_scale = ed
            .samples
            .last()
            .map_or(0.0, |l| l.e_tr + l.e_rot + l.e_diss);
        // Relative errors of the centre-of-mass height against at least one
        // d0 (it starts near 10 mm and falls by 0.5 mm), of velocities
        // against the free-fall speed reached at the end, of energies
        // against the energy in play at the end.
        let v_end = (self.g_y * p.t_end_ms * 1e-3).abs();
        add(
            Observable::new("y_cm", "mm", "centre-of-mass height (analytic: free fall)")
                .with_scale(p.d0_mm),
            &|s| s.y_cm * 1e3,
            Some(free.iter().map(|f| f.0 * 1e3).collect()),
        );
        add(
            Observable::new("lag", "mm", "centre-of-mass height above the free fall")
                .with_scale(0.01 * p.d0_mm),
            &|s| (s.y_cm - free_fall(s0.y_cm, s0.vy_cm, self.g_y, s.t).0) * 1e3,
            None,
        );
        add(
            Observable::new(
                "vy_cm",
                "m/s",
                "centre-of-mass vertical velocity (analytic: free fall)",
            )
            .with_scale(v_end),
            &|s| s.vy_cm,
            Some(free.iter().map(|f| f.1).collect()),
        );
        add(
            Observable::new(
                "E_tr",
                "J/m",
                "translational kinetic energy (analytic: free fall without dissipation)",
            )
            .with_scale(e_scale),
            &|s| s.e_tr,
            Some(
                ed.samples
                    .iter()
                    .map(|s| s0.e_tr + 0.5 * self.mass * (self.g_y * s.t).powi(2))
                    .collect(),
            ),
        );
        add(
            Observable::new("E_rot", "J/m", "rotational kinetic energy").with_scale(e_scale),
            &|s| s.e_rot,
            None,
        );
        add(
            Observable::new("E_diss", "J/m", "energy dissipated by collisions").with_scale(e_scale),
            &|s| s.e_diss,
            None,
        );
        add(
            Observable::new(
                "slip",
                "m/s",
                "mean vertical velocity of the wall-layer contact points",
            )
            .with_scale(v_end),
            &|s| s.slip,
            None,
        );
        add(
            Observable::new(
                "vy_wall",
                "m/s",
                "mean vertical velocity of the wall layer (one d0)",
            )
            .with_scale(v_end),
            &|s| s.vy_wall,
            None,
        );
        add(
            Observable::new(
                "vy_centre",
                "m/s",
                "mean vertical velocity of the centre layer (one d0)",
            )
            .with_scale(v_end),
            &|s| s.vy_centre,
            None,
        );
        add(
            Observable::new(
                "phi_core",
                "",
                "packing fraction of the core (10th to 90th height percentile)",
            ),
            &|s| s.phi_core,
            None,
        );
        add(
            Observable::new(
                "collisions",
                "",
                "collisions per particle 2 C / N (DEM: contacts begun)",
            ),
            &|s| s.collisions,
            None,
        );
        s.add(
            Observable::new(
                "profile_diff",
                "",
                "mean |phi_DEM - phi_ED| over the slices the pile occupies",
            )
            .with(Curve::new(
                Source::Dem,
                t_dem.clone(),
                self.profile_difference(),
            )),
        );
        c.add_series(s);

        // The packing profile at the start and at the end, against height,
        // over the slices the pile occupies at either time (and one empty
        // slice on each side).
        let mut s = Series::new(
            "profile",
            "packing fraction against height at the start and at the end",
            "y",
            "mm",
        );
        let end = |r: &EngineRun| {
            r.samples
                .last()
                .map(|s| s.profile.clone())
                .unwrap_or_default()
        };
        let (pe, pd) = (end(ed), end(dem));
        let full = |j: usize| s0.profile[j] > 0.0 || pe[j] > 0.0 || pd[j] > 0.0;
        let lo = (0..self.slices.n)
            .find(|&j| full(j))
            .unwrap_or(0)
            .saturating_sub(1);
        let hi = (0..self.slices.n)
            .rev()
            .find(|&j| full(j))
            .map_or(0, |j| (j + 1).min(self.slices.n - 1));
        let ys: Vec<f64> = (lo..=hi).map(|k| self.slices.centre(k) * 1e3).collect();
        // Relative errors against at least 0.1, a tenth of a full slice:
        // the dilute slices at the edges of the pile carry a few disks.
        s.add(
            Observable::new("phi_end", "", "packing fraction of each slice at t_end")
                .with_scale(0.1)
                .with(Curve::new(Source::Ed, ys.clone(), pe[lo..=hi].to_vec()))
                .with(Curve::new(Source::Dem, ys.clone(), pd[lo..=hi].to_vec())),
        );
        s.add(
            Observable::new("phi_start", "", "packing fraction of each slice at t = 0").with(
                Curve::new(Source::Ed, ys.clone(), s0.profile[lo..=hi].to_vec()),
            ),
        );
        c.add_series(s);
        c.compare(Source::Dem, Source::Ed);
        c.compare(Source::Ed, Source::Analytic);
        c.compare(Source::Dem, Source::Analytic);

        let lag = |s: &Sample| (s.y_cm - free_fall(s0.y_cm, s0.vy_cm, self.g_y, s.t).0) * 1e3;
        let rs = &self.realizations;
        let stat =
            |f: &dyn Fn(&Realization) -> f64| mean_sem(&rs.iter().map(f).collect::<Vec<_>>());
        let last = |r: &EngineRun| r.samples.last().cloned().expect("samples");
        let own_lag = |r: &EngineRun| {
            let (a, b) = (&r.samples[0], last(r));
            (b.y_cm - free_fall(a.y_cm, a.vy_cm, self.g_y, b.t).0) * 1e3
        };
        let lag_ed = stat(&|r| own_lag(&r.ed));
        let lag_dem = stat(&|r| own_lag(&r.dem));
        let diss_ed = stat(&|r| last(&r.ed).e_diss);
        let diss_dem = stat(&|r| last(&r.dem).e_diss);
        // Paired over the realizations (both engines start from the same
        // state, so their difference scatters far less than either).
        let lag_diff = stat(&|r| own_lag(&r.dem) - own_lag(&r.ed));
        let diss_ratio = stat(&|r| last(&r.dem).e_diss / last(&r.ed).e_diss);
        let balance = rs.iter().map(|r| r.ed_balance_rel).fold(0.0, |a: f64, b| {
            if b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        });
        let overlap = rs.iter().map(|r| r.ed_max_overlap_rel).fold(0.0, f64::max);
        let phi_bulk: Vec<f64> = rs.iter().filter_map(|r| r.phi_bulk).collect();
        let (le, ld) = (last(ed), last(dem));
        c.fields = vec![
            ("runs".into(), rs.len().to_string()),
            (
                "phi_bulk".into(),
                if phi_bulk.is_empty() {
                    "NaN".into()
                } else {
                    num(mean_sem(&phi_bulk).0)
                },
            ),
            ("ed_events".into(), ed.events.to_string()),
            ("dem_steps".into(), dem.events.to_string()),
            ("ed_exits".into(), ed.exits.to_string()),
            ("dem_exits".into(), dem.exits.to_string()),
            ("ed_balance_rel".into(), num(balance)),
            ("ed_max_overlap_rel".into(), num(overlap)),
            ("lag_end_mm_ed".into(), num(lag_ed.0)),
            ("lag_end_mm_ed_sem".into(), num(lag_ed.1)),
            ("lag_end_mm_dem".into(), num(lag_dem.0)),
            ("lag_end_mm_dem_sem".into(), num(lag_dem.1)),
            ("e_diss_end_ed".into(), num(diss_ed.0)),
            ("e_diss_end_ed_sem".into(), num(diss_ed.1)),
            ("e_diss_end_dem".into(), num(diss_dem.0)),
            ("e_diss_end_dem_sem".into(), num(diss_dem.1)),
            ("lag_end_mm_dem_minus_ed".into(), num(lag_diff.0)),
            ("lag_end_mm_dem_minus_ed_sem".into(), num(lag_diff.1)),
            ("e_diss_end_dem_over_ed".into(), num(diss_ratio.0)),
            ("e_diss_end_dem_over_ed_sem".into(), num(diss_ratio.1)),
        ];
        c.text = vec![
            format!(
                "short-fall: {} realizations of {} disks (w0 = {} mm) in a pipe {} mm wide, {} ms; ED t_c = {:e} s, DEM t_c = {:e} s",
                rs.len(), p.n, p.w0_mm, p.width_mm, p.t_end_ms, p.ed_t_c_s, p.dem_t_c_s
            ),
            format!(
                "at {} ms (mean +- standard error over the realizations): centre of mass {:.4} +- {:.4} mm (ED) and {:.4} +- {:.4} mm (DEM) above free fall",
                p.t_end_ms, lag_ed.0, lag_ed.1, lag_dem.0, lag_dem.1
            ),
            format!(
                "dissipated {:.4e} +- {:.1e} J/m (ED) and {:.4e} +- {:.1e} J/m (DEM)",
                diss_ed.0, diss_ed.1, diss_dem.0, diss_dem.1
            ),
            format!(
                "paired over the realizations: DEM lag - ED lag {:.4} +- {:.4} mm, DEM / ED dissipation {:.4} +- {:.4}",
                lag_diff.0, lag_diff.1, diss_ratio.0, diss_ratio.1
            ),
            format!(
                "collisions per particle: ED {:.1}, DEM {:.1} (contacts begun); wall slip ED {:.4} m/s, DEM {:.4} m/s; centre-of-mass lag of the mean {:.4} / {:.4} mm",
                le.collisions, ld.collisions, le.slip, ld.slip, lag(&le), lag(&ld)
            ),
            format!(
                "wall time: ED {:.2} s ({} events), DEM {:.2} s ({} steps), summed over the realizations",
                ed.wall_s, ed.events, dem.wall_s, dem.events
            ),
        ];
        c.wall_s = ed.wall_s + dem.wall_s;
        Ok(c)
    }

    /// Writes `packing.csv`: the packing fraction of every slice at every
    /// sample, both engines, headed by `params`.
    pub fn write_profiles(&self, dir: &Path, params: &str) -> Result<(), CompareError> {
        let mut w = CsvOut::create(
            dir,
            "packing.csv",
            params,
            &["t_ms", "y_mm", "phi_ED", "phi_DEM"],
        )?;
        for (a, b) in self.ed.samples.iter().zip(&self.dem.samples) {
            for k in 0..self.slices.n {
                w.row([
                    num(a.t * 1e3),
                    num(self.slices.centre(k) * 1e3),
                    num(a.profile[k]),
                    num(b.profile[k]),
                ])?;
            }
        }
        w.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scene::Vec2;

    #[test]
    fn slip_is_zero_for_rolling_and_the_sliding_speed_otherwise() {
        // A disk of radius a at each wall, moving down at v. Rolling down
        // the left wall (normal +x) means the contact point at -a x rests:
        // v_y - a w = 0, so w = v_y / a (negative: clockwise). At the right
        // wall the contact point is at +a x: v_y + a w = 0.
        let pipe = Pipe::new(0.0, 5e-3);
        let a = 0.5e-3;
        let v = -0.1;
        let snap = |w_left: f64, w_right: f64| Snapshot {
            time: 0.0,
            id: vec![0, 1, 2],
            pos: vec![
                Vec2::new(a, 1e-3),
                Vec2::new(5e-3 - a, 2e-3),
                Vec2::new(2.5e-3, 1e-3),
            ],
            vel: vec![Vec2::new(0.0, v); 3],
            spin: vec![w_left, w_right, 123.0],
            radius: vec![a; 3],
            mass: vec![1.0; 3],
        };
        let (s, n) = wall_slip(&snap(v / a, -v / a), &pipe, 1e-5);
        assert_eq!(n, 2);
        assert!(s.abs() < 1e-15, "{s}");
        // Without spin the contact points slide at the disks' speed; the
        // middle disk is not in the layer.
        let (s, _) = wall_slip(&snap(0.0, 0.0), &pipe, 1e-5);
        assert!((s - v).abs() < 1e-15);
        let mut far = snap(0.0, 0.0);
        far.pos[0].x += 1e-4;
        far.pos[1].x -= 1e-4;
        assert!(wall_slip(&far, &pipe, 1e-5).0.is_nan());
    }
}
