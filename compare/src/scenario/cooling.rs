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
//!    The realizations advance in step, sample by sample (`member`: one
//!    realization in progress); [`run_with`] writes checkpoints between
//!    samples and stops early as its options say, and [`resume`] goes on
//!    from a checkpoint to the uninterrupted run's bytes
//!    (docs/checkpoints.md, "Ensemble runs").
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

mod comparison;
pub mod init;
mod member;
pub mod params;
mod records;
pub mod theory;

pub use member::EdPart;
pub use params::CoolingParams;
pub use records::{CoolingRun, EngineRun, Realization};

use super::ensemble::{self, Checkpoints, Ensemble, EnsembleState};

use super::{Capabilities, ComparisonScenario, Progress, RunOptions, Steps};
use crate::checkpoint::CheckpointData;
use crate::error::CompareError;
use crate::harness::Comparison;
use crate::observables::energy::Energies;
use crate::params::ScenarioParams;
use init::Pcg32;
use member::InProgress;
use scene::{Disk, Material, Periodic, Rect, Scene, Snapshot, Vec2, Q_DISK};
use std::path::Path;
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
    ensemble::checkpointed_ensemble!();

    fn compute(p: &CoolingParams, progress: &dyn Progress) -> Result<Comparison, CompareError> {
        run(p, progress)?.comparison()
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

/// Protocol step 2: relaxes the placement `scene` with an elastic, smooth
/// event-driven run of `relax_collisions` collisions per particle, its
/// velocities rescaled to exactly `T_tr(0)`; the collisions done.
fn relax(p: &CoolingParams, scene: &mut Scene) -> Result<u64, CompareError> {
    let target = (p.relax_collisions * p.n as f64 / 2.0).ceil() as u64;
    // At extreme dilution (phi = 1e-12) a collision takes millions of cell
    // crossings: the relaxation stops after RELAX_EVENTS_PER_COLLISION
    // events per collision asked for (an RSA placement so dilute is already
    // the uniform ideal gas the relaxation aims at; the collisions done are
    // reported).
    let budget = RELAX_EVENTS_PER_COLLISION.saturating_mul(target.saturating_add(p.n as u64));
    if target == 0 {
        return Ok(0);
    }
    let mut e = ed::Engine::new(scene, ed::EdParams::default())?;
    while e.stats().pair_collisions < target && e.stats().events < budget {
        if e.step(&mut ())?.is_none() {
            break;
        }
    }
    // The last collision leaves its pair touching, which round-off at
    // the large coordinates of a dilute box can turn into an overlap of
    // a few ulps: then take the state a few events later, the pair apart.
    for _ in 0..RELAX_EXTRA_EVENTS {
        if valid_at(scene, &e.snapshot()) || e.step(&mut ())?.is_none() {
            break;
        }
    }
    let relaxed = e.stats().pair_collisions;
    let s = e.snapshot();
    // Elastic collisions keep the energy to round-off; rescale anyway so
    // T_tr(0) is exact.
    let (t_tr, _) = temperatures(&s);
    let k = (p.t_tr0() / t_tr).sqrt();
    for (d, (&x, &v)) in scene.disks.iter_mut().zip(s.pos.iter().zip(&s.vel)) {
        d.pos = x;
        d.vel = v * k;
    }
    Ok(relaxed)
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
    let relaxed = relax(p, &mut scene)?;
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

/// The event-driven half of a run: the engine on `scene` sampled at
/// `times` (s, from 0). Returns the samples, the events processed and the
/// largest relative overlap the engine's check found at a sample.
pub fn run_ed(
    p: &CoolingParams,
    scene: &Scene,
    times: &[f64],
) -> Result<(EngineRun, u64, f64), CompareError> {
    let mut part = EdPart::new(p, scene)?;
    for &t in times {
        part.sample(t)?;
    }
    Ok(part.finish())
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

/// Both engines of the realizations `ks` at `t = 0` (protocol steps 1
/// and 2, seeds `seed + k`, in parallel).
fn start(p: &CoolingParams, ks: std::ops::Range<usize>) -> Result<Vec<InProgress>, CompareError> {
    let seeds: Vec<u64> = ks.map(|k| p.seed.wrapping_add(k as u64)).collect();
    ensemble::realize(&seeds, |&seed| {
        let (scene, _) = initial_scene(&CoolingParams { seed, ..p.clone() })?;
        InProgress::new(p, seed, &scene)
    })
}

/// The progress counter of the DEM runs of `p` sampled at `times`.
fn steps<'a>(p: &CoolingParams, times: &[f64], progress: &'a dyn Progress) -> Steps<'a> {
    let t_end = *times.last().expect("at least t = 0");
    ensemble::dem_steps(t_end, p.dem_dt_fraction, p.dem_t_c_s, p.runs, progress)
}

/// The ensemble means of the finished realizations.
fn finish(p: &CoolingParams, realizations: Vec<Realization>) -> CoolingRun {
    let gas = gas(p);
    let ed = EngineRun::mean(
        &realizations.iter().map(|r| &r.ed).collect::<Vec<_>>(),
        gas.n,
    );
    let dem = EngineRun::mean(
        &realizations.iter().map(|r| &r.dem).collect::<Vec<_>>(),
        gas.n,
    );
    let start = (ed.t_tr[0], ed.t_rot[0]);
    CoolingRun {
        params: p.clone(),
        gas,
        start,
        f0: gas.collision_frequency(start.0),
        ed,
        dem,
        realizations,
    }
}

/// Runs the protocol (module docs) for the seeds `seed .. seed + runs`, in
/// parallel, and averages.
pub fn run(p: &CoolingParams, progress: &dyn Progress) -> Result<CoolingRun, CompareError> {
    p.validate()?;
    let times = schedule(p);
    let mut e = Ensemble::new();
    let steps = steps(p, &times, progress);
    ensemble::drive(&mut e, p.runs, &|ks| start(p, ks), &times, &steps, None)?;
    Ok(finish(p, e.done))
}

/// Where a run of `p` into `out` writes its checkpoints.
fn checkpoints<'a>(p: &CoolingParams, out: &'a Path) -> Result<Checkpoints<'a>, CompareError> {
    Checkpoints::of(Cooling::NAME, p, p.seed, out)
}

/// Runs like [`run`] and writes the comparison's outputs into `out`, with
/// the checkpoints and early stops of `opts` (docs/checkpoints.md,
/// "Ensemble runs"): a checkpoint `out/checkpoint.bin` at the first sample
/// at or after every `checkpoint_every_ms`; a stop with a final checkpoint
/// at the next sample once `opts.stop` is set, or after
/// `opts.stop_after_checkpoints` checkpoints, is
/// [`CompareError::Interrupted`]. [`resume`] goes on from the checkpoint.
pub fn run_with(
    p: &CoolingParams,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    p.validate()?;
    let ck = checkpoints(p, out)?;
    ck.start_fresh()?;
    go(p, Ensemble::new(), true, &ck, progress, opts)
}

/// Goes on with the run whose checkpoint `data` was read from `out`, with
/// its checkpoint interval, to `t_end` or the next early stop of `opts`
/// (its `stop` and `stop_after_checkpoints`); the outputs are those of the
/// uninterrupted run, byte for byte. The checkpoint's parameters go through
/// the checks of a fresh run, and its run state must fit them
/// (docs/checkpoints.md, "Ensemble runs"); nothing is written before.
pub fn resume(
    data: &CheckpointData,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    let (p, state): (CoolingParams, EnsembleState<member::Saved, Realization>) =
        ensemble::resumed(data, out, Cooling::NAME, |p| (p.seed, p.runs), schedule)?;
    let run = restored(&p, state).map_err(ensemble::unfit(out))?;
    let opts = ensemble::resumed_options(data, opts);
    let ck = checkpoints(&p, out)?;
    ck.write_params()?;
    go(&p, run, false, &ck, progress, &opts)
}

/// The run of a checkpoint's `state` (its shape checked by
/// [`ensemble::resumed`]): its finished realizations checked, those in
/// progress rebuilt from their engines' states; else what is wrong.
fn restored(
    p: &CoolingParams,
    state: EnsembleState<member::Saved, Realization>,
) -> Result<Ensemble<InProgress>, String> {
    let times = schedule(p);
    let seed = |k: usize| p.seed.wrapping_add(k as u64);
    for (k, r) in state.done.iter().enumerate() {
        member::check_record(r, seed(k), times.len())
            .map_err(|m| format!("its realization {k}: {m}"))?;
    }
    let (k0, next) = (state.done.len(), state.next);
    let t = next.checked_sub(1).map_or(0.0, |k| times[k]);
    let batch = (k0..)
        .zip(state.members)
        .map(|(k, s)| {
            InProgress::restore(p, s, seed(k), next, t)
                .map_err(|m| format!("its realization {k}: {m}"))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(Ensemble {
        done: state.done,
        batch,
        next,
    })
}

/// Runs what is left of `run` (a `fresh` run: all of it), then writes the
/// outputs and removes the checkpoint.
fn go(
    p: &CoolingParams,
    mut run: Ensemble<InProgress>,
    fresh: bool,
    ck: &Checkpoints<'_>,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    let times = schedule(p);
    let steps = ensemble::count_done(steps(p, &times, progress), &run);
    let start = |ks| start(p, ks);
    let how = Some((ck, opts, fresh));
    let ends = ensemble::drive(&mut run, p.runs, &start, &times, &steps, how)?;
    if let Some((t_ms, path)) = ends {
        return Err(ensemble::interrupted(t_ms, path, ck.out));
    }
    let c = finish(p, run.done).comparison()?;
    c.write_outputs(ck.out)?;
    ensemble::remove_checkpoint(ck.out)?;
    Ok(c)
}
