//! The cooling scenario: a granular gas of equal rough disks in a periodic
//! box without gravity, cooling freely, in both engines and in the
//! mean-field theory.
//!
//! Protocol:
//! 1. Place `N` disks at random (RSA, seeded; [`init`]) in a square periodic
//!    box of area fraction `phi`, with Maxwellian velocities of
//!    `sqrt(<v^2>) = v_rms` and zero total momentum.
//! 2. Relax the placement into a hard-disk fluid: an elastic, smooth
//!    event-driven run of `relax_collisions` collisions per particle (at
//!    most 1000 events per collision asked for: an extremely dilute box,
//!    whose collisions take millions of cell crossings, stops there, its
//!    placement already the uniform ideal gas). Its final positions and velocities (rescaled to exactly `T_tr(0)`), with
//!    Maxwellian spins of `T_rot(0) = rot_ratio T_tr(0)`, are the initial
//!    state of both engines at `t = 0`.
//! 3. Switch the material `(eps, mu, beta0)` on (docs/model.md section 3) and
//!    run the event-driven engine (TC model with `t_c`, docs/model.md section
//!    4) and the DEM reference (spring-dashpot, contact duration `dem_t_c`,
//!    docs/model.md section 6) to `t_end`, sampling every `sample`.
//! 4. Repeat for `runs` initial states of consecutive seeds (in parallel)
//!    and average the samples; final ED/DEM differences are also given
//!    paired over the realizations (mean and standard error of the per-seed
//!    difference).
//!
//! Observables (`T_tr = E_tr / N = m <v^2> / 2`, `T_rot = 2 E_rot / N =
//! I <w^2>`, both divided by `T_tr(0)` in the outputs):
//!
//! - translational and rotational temperature against time, and against the
//!   collisions per particle `tau = 2 C / N` (`C`: collisions so far; DEM
//!   counts contacts as they begin);
//! - the pressure, averaged over each sample interval `(t_{k-1}, t_k]` and
//!   shown at its centre: `P = n <T_tr> + W / (2 V)` with `<T_tr>` the mean
//!   of the interval's end values and `W` the virial rate. ED: the
//!   collision virial `W = sum (a_i + a_j) n . J / dt` over the interval's
//!   collisions (`J` the impulse on `i`, `n` from `j` to `i`). DEM: the
//!   contact virial `W = < sum_c b_c . F_c >`, the branch vector times the
//!   contact force summed over the live contacts of
//!   `dem::Engine::contacts()` and averaged over the interval's steps.
//!   Also as `Z = P / (n <T_tr>)`.
//!
//! The analytic curves are the mean-field theory of [`theory`]: Enskog's
//! collision frequency with Henderson's `g(sigma)`, Walton's rule with
//! Coulomb friction averaged over Maxwellian collisions, from the measured
//! initial temperatures. For smooth disks (`mu = 0`) it is Haff's law,
//! `T_tr = T0 / (1 + t / t0)^2`; for sticking contacts (`mu -> inf`) the
//! two-temperature form of Luding, Huthmann, McNamara and Zippelius,
//! PRE 58, 3416 (1998). The pressure's is Enskog's
//! `P = n T_tr [1 + (1 + eps) nu g(sigma)]`, Henderson's equation of state
//! when `eps = 1`. The theory holds while the gas stays homogeneous; at
//! larger `N`, density and dissipation the cooling gas clusters (Goldhirsch
//! and Zanetti, PRL 70, 1619 (1993)) and cools more slowly than it.

pub mod init;
pub mod params;
pub mod theory;

pub use params::CoolingParams;

use super::ensemble::{self, mean_sem, Dissipated};
use super::{ComparisonScenario, Progress, Steps};
use crate::error::CompareError;
use crate::harness::{Comparison, Curve, Observable, Series, Source};
use crate::observables::energy::Energies;
use crate::params::ScenarioParams;
use init::Pcg32;
use scene::{
    CollisionRecord, Disk, Material, Partner, Periodic, Rect, Scene, Snapshot, Vec2, Q_DISK,
};
use std::time::Instant;
use theory::Gas;

/// The cooling scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cooling;

impl ComparisonScenario for Cooling {
    type Params = CoolingParams;
    const NAME: &'static str = "cooling";
    const ABOUT: &'static str =
        "a granular gas of rough disks cooling in a periodic box: temperatures and pressure, ED vs DEM vs mean-field theory";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(p: &CoolingParams, progress: &dyn Progress) -> Result<Comparison, CompareError> {
        run(p, progress)?.comparison()
    }
}

/// One engine's samples.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EngineRun {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// Translational temperature `E_tr / N` at each sample, J/m.
    pub t_tr: Vec<f64>,
    /// Rotational temperature `2 E_rot / N` at each sample, J/m.
    pub t_rot: Vec<f64>,
    /// Collisions per particle `2 C / N` at each sample.
    pub tau: Vec<f64>,
    /// Energy dissipated by collisions up to each sample, J/m.
    pub e_diss: Vec<f64>,
    /// Centre of each pressure interval, s.
    pub t_mid: Vec<f64>,
    /// Mean translational temperature of each interval (the mean of its end
    /// values), J/m.
    pub t_tr_interval: Vec<f64>,
    /// Pressure over each interval, Pa (N/m^2 for cylinders of unit length).
    pub pressure: Vec<f64>,
    /// `P / (n <T_tr>)` over each interval.
    pub z: Vec<f64>,
    /// Time-averaged `Z` over the run: `sum P dt / (n sum <T_tr> dt)`.
    pub z_mean: f64,
    /// Wall time, s.
    pub wall_s: f64,
}

impl EngineRun {
    /// The ensemble mean of runs sampled at the same times: temperatures,
    /// collisions, dissipation, interval temperatures and pressures averaged
    /// point by point; `Z` recomputed from the mean pressure and
    /// temperature; wall times summed. `n_density`: `N / V`, 1/m^2.
    pub fn mean(runs: &[&EngineRun], n_density: f64) -> EngineRun {
        let Some(first) = runs.first() else {
            return EngineRun::default();
        };
        let n = runs.len() as f64;
        let avg = |f: &dyn Fn(&EngineRun) -> &Vec<f64>| -> Vec<f64> {
            (0..f(first).len())
                .map(|k| runs.iter().map(|r| f(r)[k]).sum::<f64>() / n)
                .collect()
        };
        let mut m = EngineRun {
            t: first.t.clone(),
            t_tr: avg(&|r| &r.t_tr),
            t_rot: avg(&|r| &r.t_rot),
            tau: avg(&|r| &r.tau),
            e_diss: avg(&|r| &r.e_diss),
            t_mid: first.t_mid.clone(),
            t_tr_interval: avg(&|r| &r.t_tr_interval),
            pressure: avg(&|r| &r.pressure),
            z: Vec::new(),
            z_mean: f64::NAN,
            wall_s: runs.iter().map(|r| r.wall_s).sum(),
        };
        m.set_z(n_density);
        m
    }

    /// Fills `z` and `z_mean` from the pressures and interval
    /// temperatures.
    fn set_z(&mut self, n_density: f64) {
        self.z = self
            .pressure
            .iter()
            .zip(&self.t_tr_interval)
            .map(|(p, t)| p / (n_density * t))
            .collect();
        let (mut p_sum, mut t_sum) = (0.0, 0.0);
        for k in 1..self.t.len() {
            let dt = self.t[k] - self.t[k - 1];
            p_sum += self.pressure[k - 1] * dt;
            t_sum += n_density * self.t_tr_interval[k - 1] * dt;
        }
        self.z_mean = if t_sum > 0.0 { p_sum / t_sum } else { f64::NAN };
    }
}

/// One realization: one seed's initial state in both engines.
#[derive(Debug, Clone, PartialEq)]
pub struct Realization {
    /// The seed of the initial state.
    pub seed: u64,
    /// The event-driven run.
    pub ed: EngineRun,
    /// The DEM run.
    pub dem: EngineRun,
    /// Events of the event-driven cooling run (collisions, crossings).
    pub ed_events: u64,
    /// Steps of the DEM run.
    pub dem_steps: u64,
    /// Largest relative overlap the event-driven engine's check found at a
    /// sample (round-off only).
    pub ed_max_overlap_rel: f64,
}

/// The result of a cooling run: ensemble means and the realizations.
#[derive(Debug, Clone, PartialEq)]
pub struct CoolingRun {
    /// The parameters.
    pub params: CoolingParams,
    /// The theory's gas (density, material).
    pub gas: Gas,
    /// Initial temperatures `(T_tr, T_rot)`, J/m (the same in every
    /// realization: each is rescaled to them exactly).
    pub start: (f64, f64),
    /// Enskog collision frequency at the start, 1/s.
    pub f0: f64,
    /// The event-driven runs' ensemble mean.
    pub ed: EngineRun,
    /// The DEM runs' ensemble mean.
    pub dem: EngineRun,
    /// Every realization, in seed order.
    pub realizations: Vec<Realization>,
}

/// Collects what the event-driven engine reports.
struct EdTally<'a> {
    radius: &'a [f64],
    collisions: u64,
    virial: f64,
    dissipated: f64,
}

impl ed::Observer for EdTally<'_> {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        if let Partner::Disk(j) = rec.partner {
            self.collisions += 1;
            self.virial += (self.radius[rec.i] + self.radius[j]) * rec.normal.dot(rec.impulse);
        }
        self.dissipated += rec.energy_lost;
    }
}

/// Temperatures `(E_tr / N, 2 E_rot / N)` of a snapshot, J/m.
pub fn temperatures(snap: &Snapshot) -> (f64, f64) {
    let e = Energies::of(snap, Vec2::ZERO);
    let n = snap.len().max(1) as f64;
    (e.translational / n, 2.0 * e.rotational / n)
}

/// Events the relaxation may take per collision it is asked for (plus one
/// per disk): far above the few crossings per collision of the scenario's
/// densities, so only an extremely dilute box reaches it.
const RELAX_EVENTS_PER_COLLISION: u64 = 1000;

/// Events the relaxation may go on for to leave a round-off overlap.
const RELAX_EXTRA_EVENTS: usize = 64;

/// Whether `scene` with its disks moved to the snapshot's positions is
/// valid (no overlap, minimum image in the periodic box).
fn valid_at(scene: &Scene, s: &Snapshot) -> bool {
    let mut moved = scene.clone();
    for (d, &x) in moved.disks.iter_mut().zip(&s.pos) {
        d.pos = x;
    }
    moved.validate().is_ok()
}

/// The initial state (protocol steps 1 and 2): the scene at `t = 0` with
/// the run's material, and the number of relaxation collisions.
pub fn initial_scene(p: &CoolingParams) -> Result<(Scene, u64), CompareError> {
    let mut rng = Pcg32::new(p.seed);
    let (a, m, side) = (p.radius_m(), p.mass(), p.side_m());
    let max_trials = 2000 * p.n as u64 + 1_000_000;
    let pos = init::random_positions(p.n, 2.0 * a, side, &mut rng, max_trials).ok_or_else(|| {
        CompareError::Inconsistent(format!(
            "random placement of n = {} disks at phi = {} gave up after {max_trials} trials; expected a lower phi (RSA jams near 0.547)",
            p.n, ed::Short(p.phi)
        ))
    })?;
    let vel = init::maxwell_velocities(p.n, m, p.t_tr0(), &mut rng);
    let mut scene = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(side, side)));
    scene.periodic = Periodic { x: true, y: true };
    scene.gravity = Vec2::ZERO;
    scene.material = Material::ELASTIC_SMOOTH;
    for (x, v) in pos.iter().zip(&vel) {
        scene.add_disk(Disk::new(Vec2::new(x[0], x[1]), a, m).with_vel(Vec2::new(v[0], v[1])));
    }
    let target = (p.relax_collisions * p.n as f64 / 2.0).ceil() as u64;
    // At extreme dilution (phi = 1e-12) a collision takes millions of cell
    // crossings: the relaxation stops after RELAX_EVENTS_PER_COLLISION
    // events per collision asked for (an RSA placement so dilute is already
    // the uniform ideal gas the relaxation aims at; the collisions done are
    // reported).
    let budget = RELAX_EVENTS_PER_COLLISION.saturating_mul(target.saturating_add(p.n as u64));
    let mut relaxed = 0;
    if target > 0 {
        let mut e = ed::Engine::new(&scene, ed::EdParams::default())?;
        while e.stats().pair_collisions < target && e.stats().events < budget {
            if e.step(&mut ())?.is_none() {
                break;
            }
        }
        // The last collision leaves its pair touching, which round-off at
        // the large coordinates of a dilute box can turn into an overlap of
        // a few ulps: then take the state a few events later, the pair apart.
        for _ in 0..RELAX_EXTRA_EVENTS {
            if valid_at(&scene, &e.snapshot()) || e.step(&mut ())?.is_none() {
                break;
            }
        }
        relaxed = e.stats().pair_collisions;
        let s = e.snapshot();
        // Elastic collisions keep the energy to round-off; rescale anyway so
        // T_tr(0) is exact.
        let (t_tr, _) = temperatures(&s);
        let k = (p.t_tr0() / t_tr).sqrt();
        for (d, (&x, &v)) in scene.disks.iter_mut().zip(s.pos.iter().zip(&s.vel)) {
            d.pos = x;
            d.vel = v * k;
        }
    }
    let spins = init::maxwell_spins(p.n, Q_DISK * m * a * a, p.rot_ratio * p.t_tr0(), &mut rng);
    for (d, w) in scene.disks.iter_mut().zip(spins) {
        d.spin = w;
    }
    scene.material = p.material();
    scene.validate().map_err(|e| {
        CompareError::Inconsistent(format!(
            "the relaxed initial state is invalid ({e}); expected a valid scene: an assertion on the relaxation failed, please report it with the run's params.toml"
        ))
    })?;
    Ok((scene, relaxed))
}

/// Sample times, s: `0, sample, 2 sample, ...` up to `t_end` (included).
pub fn schedule(p: &CoolingParams) -> Vec<f64> {
    let n = (p.t_end_ms / p.sample_ms + 1e-9).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 * p.sample_ms * 1e-3).collect();
    if (p.t_end_ms * 1e-3 - t[n]).abs() > 1e-12 {
        t.push(p.t_end_ms * 1e-3);
    }
    t
}

/// Fills the pressure columns of `r` from the interval virials `w` (the
/// virial integrated over each interval, J/m) and the box.
fn pressures(r: &mut EngineRun, w: &[f64], n_density: f64, area: f64) {
    for k in 1..r.t.len() {
        let dt = r.t[k] - r.t[k - 1];
        let t_mean = 0.5 * (r.t_tr[k] + r.t_tr[k - 1]);
        r.t_mid.push(0.5 * (r.t[k] + r.t[k - 1]));
        r.t_tr_interval.push(t_mean);
        r.pressure
            .push(n_density * t_mean + w[k - 1] / (2.0 * area * dt));
    }
    r.set_z(n_density);
}

/// The event-driven half of a run: the engine on `scene` sampled at
/// `times` (s, from 0). Returns the samples, the events processed and the
/// largest relative overlap the engine's check found at a sample.
pub fn run_ed(
    p: &CoolingParams,
    scene: &Scene,
    times: &[f64],
) -> Result<(EngineRun, u64, f64), CompareError> {
    let started = Instant::now();
    let n = scene.disks.len() as f64;
    let area = scene.domain.size().x * scene.domain.size().y;
    let radius: Vec<f64> = scene.disks.iter().map(|d| d.radius()).collect();
    let mut engine = ed::Engine::new(
        scene,
        ed::EdParams {
            t_c: p.ed_t_c_s,
            ..ed::EdParams::default()
        },
    )?;
    let mut tally = EdTally {
        radius: &radius,
        collisions: 0,
        virial: 0.0,
        dissipated: 0.0,
    };
    let mut r = EngineRun::default();
    let mut w = Vec::new();
    let mut max_overlap: f64 = 0.0;
    for &t in times {
        let overlap = ensemble::ed_to(&mut engine, t, &mut tally, p.ed_t_c_s, p.dem_t_c_s)?;
        max_overlap = max_overlap.max(overlap);
        let snap = engine.snapshot();
        let (t_tr, t_rot) = temperatures(&snap);
        r.t.push(t);
        r.t_tr.push(t_tr);
        r.t_rot.push(t_rot);
        r.tau.push(2.0 * tally.collisions as f64 / n);
        r.e_diss.push(tally.dissipated);
        if t > 0.0 {
            w.push(tally.virial);
        }
        tally.virial = 0.0;
    }
    r.wall_s = started.elapsed().as_secs_f64();
    pressures(&mut r, &w, n / area, area);
    Ok((r, engine.stats().events, max_overlap))
}

/// The DEM half of a run: the spring-dashpot engine on `scene` sampled at
/// `times` (s, from 0; each sample at the step nearest to it). Returns
/// the samples and the steps taken.
fn run_dem(
    p: &CoolingParams,
    scene: &Scene,
    times: &[f64],
    steps: &Steps<'_>,
) -> Result<(EngineRun, u64), CompareError> {
    let started = Instant::now();
    let n = scene.disks.len() as f64;
    let area = scene.domain.size().x * scene.domain.size().y;
    let mut engine = dem::Engine::new(
        scene,
        dem::DemParams {
            t_c: p.dem_t_c_s,
            dt_fraction: p.dem_dt_fraction,
            ..dem::DemParams::default()
        },
    )?;
    let dt = engine.dt();
    let mut tally = Dissipated::default();
    let mut r = EngineRun::default();
    let mut w = Vec::new();
    let mut virial = 0.0;
    for &t in times {
        ensemble::dem_to(&mut engine, t, &mut tally, steps, |e| {
            virial += dt * e.contacts().map(|c| c.branch.dot(c.force)).sum::<f64>();
        })?;
        let snap = engine.snapshot();
        let (t_tr, t_rot) = temperatures(&snap);
        // Sample at the engine's own time (within half a step of t): the
        // virial integral covers exactly the steps since the last sample,
        // and `pressures` divides by the time between the two.
        r.t.push(engine.time());
        r.t_tr.push(t_tr);
        r.t_rot.push(t_rot);
        r.tau.push(2.0 * engine.stats().contacts_begun as f64 / n);
        r.e_diss.push(tally.0);
        if t > 0.0 {
            w.push(virial);
        }
        virial = 0.0;
    }
    r.wall_s = started.elapsed().as_secs_f64();
    pressures(&mut r, &w, n / area, area);
    Ok((r, engine.stats().steps))
}

/// The theory's gas for the parameters `p`.
pub fn gas(p: &CoolingParams) -> Gas {
    Gas {
        n: p.n as f64 / p.side_m().powi(2),
        sigma: 2.0 * p.radius_m(),
        mass: p.mass(),
        nu: p.phi,
        q: Q_DISK,
        eps: p.eps,
        mu: p.mu,
        beta0: p.beta0,
    }
}

/// Runs the protocol (module docs) for the seeds `seed .. seed + runs`, in
/// parallel, and averages.
pub fn run(p: &CoolingParams, progress: &dyn Progress) -> Result<CoolingRun, CompareError> {
    p.validate()?;
    let times = schedule(p);
    let gas = gas(p);
    let seeds = ensemble::seeds(p.seed, p.runs);
    let t_end = *times.last().expect("at least t = 0");
    let steps = ensemble::dem_steps(t_end, p.dem_dt_fraction, p.dem_t_c_s, p.runs, progress);
    let realizations = ensemble::realize(&seeds, |&seed| -> Result<Realization, CompareError> {
        let (scene, _) = initial_scene(&CoolingParams { seed, ..p.clone() })?;
        let (ed, ed_events, ed_max_overlap_rel) = run_ed(p, &scene, &times)?;
        let (dem, dem_steps) = run_dem(p, &scene, &times, &steps)?;
        Ok(Realization {
            seed,
            ed,
            dem,
            ed_events,
            dem_steps,
            ed_max_overlap_rel,
        })
    })?;
    let ed = EngineRun::mean(
        &realizations.iter().map(|r| &r.ed).collect::<Vec<_>>(),
        gas.n,
    );
    let dem = EngineRun::mean(
        &realizations.iter().map(|r| &r.dem).collect::<Vec<_>>(),
        gas.n,
    );
    let start = (ed.t_tr[0], ed.t_rot[0]);
    Ok(CoolingRun {
        params: p.clone(),
        gas,
        start,
        f0: gas.collision_frequency(start.0),
        ed,
        dem,
        realizations,
    })
}

impl CoolingRun {
    /// The theory's `(T_tr, T_rot, tau)` at times `t` (s).
    pub fn theory_in_time(&self, t: &[f64]) -> Vec<[f64; 3]> {
        self.gas.cool_in_time(self.start, t, 20)
    }

    /// The theory's `(T_tr, T_rot, t)` at collisions per particle `tau`.
    pub fn theory_in_collisions(&self, tau: &[f64]) -> Vec<[f64; 3]> {
        self.gas.cool_in_collisions(self.start, tau, 20)
    }

    /// The series, metrics and summary of the run.
    pub fn comparison(&self) -> Result<Comparison, CompareError> {
        let p = &self.params;
        let mut c = Comparison::new("cooling", p.to_toml()?);
        let t0 = self.start.0;
        let ms = |v: &[f64]| v.iter().map(|t| t * 1e3).collect::<Vec<_>>();
        let rel = |v: &[f64]| v.iter().map(|x| x / t0).collect::<Vec<_>>();

        // Against time.
        let th = self.theory_in_time(&self.ed.t);
        let th_mid = self.theory_in_time(&self.ed.t_mid);
        let factor = theory::pressure_factor(self.gas.nu, self.gas.eps);
        let mut s = Series::new(
            "time",
            "temperatures, collisions and pressure against time",
            "t",
            "ms",
        );
        let mut add =
            |name: &str, unit: &str, about: &str, scale: f64, ed: Curve, dem: Curve, th: Curve| {
                s.add(
                    Observable::new(name, unit, about)
                        .with_scale(scale)
                        .with(ed)
                        .with(dem)
                        .with(th),
                );
            };
        let curve = |src, x: &[f64], y: Vec<f64>| Curve::new(src, ms(x), y);
        // Relative errors of T_rot are taken against at least 5% of T0: it
        // starts at 0 when the disks start without spin.
        add(
            "T_tr",
            "T0",
            "translational temperature m <v^2> / 2 over its initial value",
            0.0,
            curve(Source::Ed, &self.ed.t, rel(&self.ed.t_tr)),
            curve(Source::Dem, &self.dem.t, rel(&self.dem.t_tr)),
            curve(
                Source::Analytic,
                &self.ed.t,
                th.iter().map(|s| s[0] / t0).collect(),
            ),
        );
        add(
            "T_rot",
            "T0",
            "rotational temperature I <w^2> over the initial translational one",
            0.05,
            curve(Source::Ed, &self.ed.t, rel(&self.ed.t_rot)),
            curve(Source::Dem, &self.dem.t, rel(&self.dem.t_rot)),
            curve(
                Source::Analytic,
                &self.ed.t,
                th.iter().map(|s| s[1] / t0).collect(),
            ),
        );
        add(
            "collisions",
            "",
            "collisions per particle 2 C / N",
            1.0,
            curve(Source::Ed, &self.ed.t, self.ed.tau.clone()),
            curve(Source::Dem, &self.dem.t, self.dem.tau.clone()),
            curve(
                Source::Analytic,
                &self.ed.t,
                th.iter().map(|s| s[2]).collect(),
            ),
        );
        add(
            "pressure",
            "Pa",
            "pressure n <T_tr> + virial / (2 V), averaged over each sample interval",
            0.0,
            curve(Source::Ed, &self.ed.t_mid, self.ed.pressure.clone()),
            curve(Source::Dem, &self.dem.t_mid, self.dem.pressure.clone()),
            curve(
                Source::Analytic,
                &self.ed.t_mid,
                th_mid.iter().map(|s| self.gas.n * s[0] * factor).collect(),
            ),
        );
        add(
            "Z",
            "",
            "compressibility P / (n <T_tr>) over each sample interval",
            0.0,
            curve(Source::Ed, &self.ed.t_mid, self.ed.z.clone()),
            curve(Source::Dem, &self.dem.t_mid, self.dem.z.clone()),
            curve(
                Source::Analytic,
                &self.ed.t_mid,
                vec![factor; self.ed.t_mid.len()],
            ),
        );
        c.add_series(s);

        // Against collisions per particle.
        let mut s = Series::new(
            "collisions",
            "temperatures against collisions per particle",
            "tau",
            "",
        );
        // One analytic curve: at the union of both engines' tau.
        let mut taus: Vec<f64> = self.ed.tau.iter().chain(&self.dem.tau).copied().collect();
        taus.sort_by(f64::total_cmp);
        taus.dedup();
        let th_all = self.theory_in_collisions(&taus);
        s.add(
            Observable::new(
                "T_tr",
                "T0",
                "translational temperature over its initial value",
            )
            .with(Curve::new(
                Source::Ed,
                self.ed.tau.clone(),
                rel(&self.ed.t_tr),
            ))
            .with(Curve::new(
                Source::Dem,
                self.dem.tau.clone(),
                rel(&self.dem.t_tr),
            ))
            .with(Curve::new(
                Source::Analytic,
                taus.clone(),
                th_all.iter().map(|s| s[0] / t0).collect(),
            )),
        );
        s.add(
            Observable::new(
                "T_rot",
                "T0",
                "rotational temperature over the initial translational one",
            )
            .with_scale(0.05)
            .with(Curve::new(
                Source::Ed,
                self.ed.tau.clone(),
                rel(&self.ed.t_rot),
            ))
            .with(Curve::new(
                Source::Dem,
                self.dem.tau.clone(),
                rel(&self.dem.t_rot),
            ))
            .with(Curve::new(
                Source::Analytic,
                taus,
                th_all.iter().map(|s| s[1] / t0).collect(),
            )),
        );
        c.add_series(s);
        c.compare(Source::Dem, Source::Ed);
        c.compare(Source::Ed, Source::Analytic);
        c.compare(Source::Dem, Source::Analytic);

        let g = &self.gas;
        let haff_t0 = g.haff_t0(self.start.0);
        let rs = &self.realizations;
        let stat =
            |f: &dyn Fn(&Realization) -> f64| mean_sem(&rs.iter().map(f).collect::<Vec<_>>());
        let end = |v: &Vec<f64>| *v.last().expect("samples");
        // Paired over the realizations (both engines start from the same
        // state).
        let z_diff = stat(&|r| r.dem.z_mean - r.ed.z_mean);
        let ttr_ratio = stat(&|r| end(&r.dem.t_tr) / end(&r.ed.t_tr));
        let tau_ratio = stat(&|r| end(&r.dem.tau) / end(&r.ed.tau));
        let z_ed = stat(&|r| r.ed.z_mean);
        let ed_events: u64 = rs.iter().map(|r| r.ed_events).sum();
        let dem_steps: u64 = rs.iter().map(|r| r.dem_steps).sum();
        let overlap = rs.iter().map(|r| r.ed_max_overlap_rel).fold(0.0, f64::max);
        let f = crate::output::num;
        c.fields = vec![
            ("runs".into(), rs.len().to_string()),
            ("box_side_mm".into(), f(p.side_m() * 1e3)),
            ("enskog_frequency_Hz".into(), f(self.f0)),
            ("haff_t0_ms".into(), f(haff_t0 * 1e3)),
            ("z_enskog".into(), f(factor)),
            ("z_mean_ed".into(), f(self.ed.z_mean)),
            ("z_mean_ed_sem".into(), f(z_ed.1)),
            ("z_mean_dem".into(), f(self.dem.z_mean)),
            ("z_mean_dem_minus_ed".into(), f(z_diff.0)),
            ("z_mean_dem_minus_ed_sem".into(), f(z_diff.1)),
            ("t_tr_end_dem_over_ed".into(), f(ttr_ratio.0)),
            ("t_tr_end_dem_over_ed_sem".into(), f(ttr_ratio.1)),
            ("collisions_end_dem_over_ed".into(), f(tau_ratio.0)),
            ("collisions_end_dem_over_ed_sem".into(), f(tau_ratio.1)),
            ("ed_events".into(), ed_events.to_string()),
            ("dem_steps".into(), dem_steps.to_string()),
            ("ed_max_overlap_rel".into(), f(overlap)),
        ];
        c.text = vec![
            format!(
                "cooling: {} realizations of {} disks, phi = {}, box {:.2} mm; eps = {}, mu = {}, beta0 = {}; Enskog collision frequency {:.1} /s at the start, Haff time {:.2} ms",
                rs.len(), p.n, p.phi, p.side_m() * 1e3, p.eps, p.mu, p.beta0, self.f0, haff_t0 * 1e3
            ),
            format!(
                "Z = P / (n T_tr) averaged over the run: ED {:.4} +- {:.4}, DEM {:.4}, Enskog {:.4}",
                self.ed.z_mean, z_ed.1, self.dem.z_mean, factor
            ),
            format!(
                "paired over the realizations: DEM - ED Z {:.4} +- {:.4}; at t_end DEM / ED T_tr {:.4} +- {:.4}, collisions {:.4} +- {:.4}",
                z_diff.0, z_diff.1, ttr_ratio.0, ttr_ratio.1, tau_ratio.0, tau_ratio.1
            ),
            format!(
                "wall time: ED {:.2} s ({} events), DEM {:.2} s ({} steps), summed over the realizations",
                self.ed.wall_s, ed_events, self.dem.wall_s, dem_steps
            ),
        ];
        c.wall_s = self.ed.wall_s + self.dem.wall_s;
        Ok(c)
    }
}
