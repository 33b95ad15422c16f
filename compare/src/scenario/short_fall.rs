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
//! The realizations advance in step, sample by sample (`member`: one
//! realization in progress); [`run_with`] writes checkpoints between
//! samples and stops early as its options say, and [`resume`] goes on from
//! a checkpoint to the uninterrupted run's bytes (docs/checkpoints.md,
//! "Ensemble runs").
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

mod comparison;
mod member;
pub mod params;
mod records;

pub use params::ShortFallParams;
pub use records::{EngineRun, Realization, Sample, ShortFallRun};

pub use super::ensemble::mean_sem;
use super::ensemble::{self, Checkpoints, Ensemble, EnsembleState};

use super::{Capabilities, ComparisonScenario, Progress, RunOptions, Steps};
use crate::checkpoint::CheckpointData;
use crate::error::CompareError;
use crate::harness::Comparison;
use crate::observables::profile::Slices;
use crate::observables::Pipe;
use crate::params::ScenarioParams;
use member::{Frame, InProgress, Pile};
use scene::packing::Packing;
use scene::Snapshot;
use std::path::Path;

/// The short-fall scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct ShortFall;

impl ComparisonScenario for ShortFall {
    type Params = ShortFallParams;
    const NAME: &'static str = "short-fall";
    const ABOUT: &'static str =
        "a small polydisperse pile released in a narrow pipe for 10 ms: centre of mass, energies, wall slip, packing, ED vs DEM";
    const DEM_T_C_KEY: &'static str = "dem_t_c";
    ensemble::checkpointed_ensemble!();

    fn compute(p: &ShortFallParams, progress: &dyn Progress) -> Result<Comparison, CompareError> {
        run(p, progress)?.comparison()
    }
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

/// Sample times, s: every `sample` from 0 to `t_end` (included).
pub fn schedule(p: &ShortFallParams) -> Vec<f64> {
    let n = (p.t_end_ms / p.sample_ms + 1e-9).floor() as usize;
    let mut t: Vec<f64> = (0..=n).map(|k| k as f64 * p.sample_ms * 1e-3).collect();
    if (p.t_end_ms * 1e-3 - t[n]).abs() > 1e-12 {
        t.push(p.t_end_ms * 1e-3);
    }
    t
}

/// The realizations' packings (protocol step 1, the seeds `seed .. seed +
/// runs`) and the frame their samples share: the pipe, and slices from
/// below the deepest free fall (plus the initial spread of velocities) to
/// above the highest pile.
fn setup(p: &ShortFallParams) -> Result<(Vec<Packing>, Frame), CompareError> {
    let packings = ensemble::seeds(p.seed, p.runs)
        .iter()
        .map(|&seed| scene::packing::pipe_packing(&ShortFallParams { seed, ..p.clone() }.packing()))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = &packings[0].scene;
    let pipe = Pipe::from_scene(scene).ok_or_else(|| {
        CompareError::Inconsistent("the packing has no pair of side walls".into())
    })?;
    let t_end = *schedule(p).last().expect("at least t = 0");
    let d0 = p.d0_mm * 1e-3;
    let g = scene.gravity;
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
    Ok((packings, frame))
}

/// Both engines of the realizations `ks` at `t = 0` (protocol step 2,
/// seeds `seed + k`, their `packings`), in parallel.
fn start(
    p: &ShortFallParams,
    packings: &[Packing],
    frame: &Frame,
    ks: std::ops::Range<usize>,
) -> Result<Vec<InProgress>, CompareError> {
    let items: Vec<(u64, &Packing)> = ks
        .map(|k| (p.seed.wrapping_add(k as u64), &packings[k]))
        .collect();
    ensemble::realize(&items, |&(seed, packing)| {
        InProgress::new(p, seed, packing, frame)
    })
}

/// The progress counter of the DEM runs of `p`.
fn steps<'a>(p: &ShortFallParams, progress: &'a dyn Progress) -> Steps<'a> {
    let t_end = *schedule(p).last().expect("at least t = 0");
    ensemble::dem_steps(t_end, p.dem_dt_fraction, p.dem_t_c_s, p.runs, progress)
}

/// The ensemble means of the finished realizations.
fn finish(p: &ShortFallParams, frame: &Frame, realizations: Vec<Realization>) -> ShortFallRun {
    let ed = EngineRun::mean(&realizations.iter().map(|r| &r.ed).collect::<Vec<_>>());
    let dem = EngineRun::mean(&realizations.iter().map(|r| &r.dem).collect::<Vec<_>>());
    ShortFallRun {
        params: p.clone(),
        slices: frame.slices,
        mass: realizations.iter().map(|r| r.mass).sum::<f64>() / realizations.len() as f64,
        g_y: frame.g.y,
        ed,
        dem,
        realizations,
    }
}

/// Runs the protocol (module docs) for the seeds `seed .. seed + runs`, in
/// parallel, and averages.
pub fn run(p: &ShortFallParams, progress: &dyn Progress) -> Result<ShortFallRun, CompareError> {
    p.validate()?;
    let (packings, frame) = setup(p)?;
    let start = |ks| start(p, &packings, &frame, ks);
    let mut e = Ensemble::new();
    let times = schedule(p);
    ensemble::drive(&mut e, p.runs, &start, &times, &steps(p, progress), None)?;
    Ok(finish(p, &frame, e.done))
}

/// Where a run of `p` into `out` writes its checkpoints.
fn checkpoints<'a>(p: &ShortFallParams, out: &'a Path) -> Result<Checkpoints<'a>, CompareError> {
    Checkpoints::of(ShortFall::NAME, p, p.seed, out)
}

/// Runs like [`run`] and writes the comparison's outputs and the packing
/// profiles into `out`, with the checkpoints and early stops of `opts`
/// (docs/checkpoints.md, "Ensemble runs"): a checkpoint
/// `out/checkpoint.bin` at the first sample at or after every
/// `checkpoint_every_ms`; a stop with a final checkpoint at the next sample
/// once `opts.stop` is set, or after `opts.stop_after_checkpoints`
/// checkpoints, is [`CompareError::Interrupted`]. [`resume`] goes on from
/// the checkpoint.
pub fn run_with(
    p: &ShortFallParams,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    p.validate()?;
    let ck = checkpoints(p, out)?;
    ck.start_fresh()?;
    let (packings, frame) = setup(p)?;
    go(
        p,
        (&packings, &frame),
        Ensemble::new(),
        true,
        &ck,
        progress,
        opts,
    )
}

/// Goes on with the run whose checkpoint `data` was read from `out`, with
/// its checkpoint interval, to `t_end` or the next early stop of `opts`
/// (its `stop` and `stop_after_checkpoints`); the outputs are those of the
/// uninterrupted run, byte for byte. The checkpoint's parameters go through
/// the checks of a fresh run, and its run state must fit them and the
/// packings they give (docs/checkpoints.md, "Ensemble runs"); nothing is
/// written before.
pub fn resume(
    data: &CheckpointData,
    out: &Path,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    let (p, state): (ShortFallParams, EnsembleState<member::Saved, Realization>) =
        ensemble::resumed(data, out, ShortFall::NAME, |p| (p.seed, p.runs), schedule)?;
    let (packings, frame) = setup(&p)?;
    let run = restored(&p, state, &packings, &frame).map_err(ensemble::unfit(out))?;
    let opts = ensemble::resumed_options(data, opts);
    let ck = checkpoints(&p, out)?;
    ck.write_params()?;
    go(&p, (&packings, &frame), run, false, &ck, progress, &opts)
}

/// The run of a checkpoint's `state` (its shape checked by
/// [`ensemble::resumed`]) with the `packings` and `frame` of its
/// parameters `p`: its finished realizations checked, those in progress
/// rebuilt from their engines' states; else what is wrong.
fn restored(
    p: &ShortFallParams,
    state: EnsembleState<member::Saved, Realization>,
    packings: &[Packing],
    frame: &Frame,
) -> Result<Ensemble<InProgress>, String> {
    let times = schedule(p);
    let seed = |k: usize| p.seed.wrapping_add(k as u64);
    for (k, r) in state.done.iter().enumerate() {
        member::check_record(r, seed(k), times.len(), &frame.slices)
            .map_err(|m| format!("its realization {k}: {m}"))?;
    }
    let (k0, next) = (state.done.len(), state.next);
    let t = next.checked_sub(1).map_or(0.0, |k| times[k]);
    let batch = (k0..)
        .zip(state.members)
        .map(|(k, s)| {
            let of = (seed(k), Pile::of(&packings[k]), frame);
            InProgress::restore(p, s, of, next, t).map_err(|m| format!("its realization {k}: {m}"))
        })
        .collect::<Result<Vec<_>, String>>()?;
    Ok(Ensemble {
        done: state.done,
        batch,
        next,
    })
}

/// Runs what is left of `run` (a `fresh` run: all of it) on the packings
/// and frame of `p`, then writes the outputs and removes the checkpoint.
fn go(
    p: &ShortFallParams,
    (packings, frame): (&[Packing], &Frame),
    mut run: Ensemble<InProgress>,
    fresh: bool,
    ck: &Checkpoints<'_>,
    progress: &dyn Progress,
    opts: &RunOptions<'_>,
) -> Result<Comparison, CompareError> {
    let times = schedule(p);
    let steps = ensemble::count_done(steps(p, progress), &run);
    let start = |ks| start(p, packings, frame, ks);
    let how = Some((ck, opts, fresh));
    let ends = ensemble::drive(&mut run, p.runs, &start, &times, &steps, how)?;
    if let Some((t_ms, path)) = ends {
        return Err(ensemble::interrupted(t_ms, path, ck.out));
    }
    let r = finish(p, frame, run.done);
    let c = r.comparison()?;
    c.write_outputs(ck.out)?;
    r.write_profiles(ck.out, &c.scenario_file())?;
    ensemble::remove_checkpoint(ck.out)?;
    Ok(c)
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
