//! The dynamic preparation of the pile (`prep = dynamic`,
//! `docs/pipe-fall.md`, "Protocol"): the seed paper's "the ED method is
//! dynamic, so that we first have to find a convenient initial condition as
//! close to a static packing as possible".
//!
//! The geometric packing (`scene::packing::pipe_packing`: every contact at
//! `(1 + 1e-9)` of its distance, random velocities) carries no weight. The
//! preparation runs the event-driven engine on it with every material
//! elastic and smooth (disk-disk, side walls, bottom), gravity on and the
//! bottom in place, and holds `sqrt(<v^2>)` at `v_rms` by rescaling the
//! velocities every `prep_rescale` of simulated time. `<v^2>` is the mean
//! over the disks of `|v - u|^2`, translation only, `u` the pile's
//! mass-weighted mean velocity (near zero on the bottom), and the rescaling
//! scales only the velocities about `u` ([`ed::Engine::scale_fluctuations`]
//! or [`dem::Engine::scale_fluctuations`]): it leaves the pile's momentum
//! alone, so that it does not hold the whole pile up or push it down with
//! a force no collision made (it still acts on parts of the pile: a
//! slice's momentum above changes with the factor, a small push of order
//! the top rows' share of the mass). A hard-disk pile in that state carries
//! its weight through its collisions, and its stress grows with depth.
//!
//! **Stationarity.** The stress ([`crate::observables::stress`]) is
//! measured in windows of `prep_window` (a whole number of rescaling
//! intervals, whose samples give the kinetic part and the statistical
//! error); a window's statistical error `e_k` is the stress module's
//! `yy_noise`, the scatter the momentum above the slice gives a window
//! mean. A window *agrees* with the one before when, over the counted
//! slices ([`counted`]), `chi2 = mean_k (s_k - s'_k)^2 / (2 e_k^2) <=
//! CHI2_MAX` (`s` the new window's profile, `s'` the previous one's, `e`
//! the new window's error: the first windows of a settling pile scatter
//! so much that their own errors would let anything agree with them). The
//! pile is stationary when the last three windows agree pairwise (a drift
//! below the noise of one window shows over two); the preparation then
//! ends, and the stress at `t = 0` is the mean of the last two windows. A preparation that is not stationary after `prep_max`
//! ends the run with [`CompareError::NotStationary`], never with a
//! half-prepared pile.

use super::engine::{PileEngine, PileObserver};
use super::PipeFallParams;
use crate::error::CompareError;
use crate::observables::profile::Slices;
use crate::observables::stress::{SliceStress, StressProfile};
use crate::output::{num, CsvOut};
use scene::{CollisionRecord, Snapshot};
use serde::{Deserialize, Serialize};

/// The largest `chi2` (per counted slice) of two successive windows that
/// counts as agreement. For a stationary pile `chi2` is about 1 (the
/// difference of two windows' means has twice the variance `e^2` of one);
/// 2 leaves room for the error estimate's own scatter and for the
/// correlation of neighbouring slices (the momentum above two neighbouring
/// lines is nearly the same); a pile still settling gives tens to
/// thousands (`docs/pipe-fall.md`, "The dynamic preparation").
pub const CHI2_MAX: f64 = 2.0;

/// Slices closer than this many mean diameters to the top of the pile are
/// not counted: the top layers are loose, their weight above is a few
/// disks, and their stress is dominated by the kinetic part and its noise.
pub const TOP_SKIP_D0: f64 = 3.0;

/// Which slices count for stationarity and the hydrostatic balance: those
/// lying wholly above the bottom (`y >= 0`) and wholly below `y_top - 3 d0`
/// ([`TOP_SKIP_D0`]), with `y_top` the top of the highest disk.
pub fn counted(slices: &Slices, y_top: f64, d0: f64) -> Vec<bool> {
    (0..slices.n)
        .map(|k| {
            let lo = slices.y0 + k as f64 * slices.dy;
            lo >= -1e-12 * slices.dy && lo + slices.dy <= y_top - TOP_SKIP_D0 * d0
        })
        .collect()
}

/// The top of the highest disk of `snap`, m (`-inf` for none).
pub fn pile_top(snap: &Snapshot) -> f64 {
    snap.pos
        .iter()
        .zip(&snap.radius)
        .map(|(p, a)| p.y + a)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// What the preparation reports once the pile is stationary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PrepReport {
    /// Simulated length of the preparation, ms.
    pub t_ms: f64,
    /// Stationarity windows run.
    pub windows: usize,
    /// Collisions during the preparation.
    pub collisions: u64,
    /// Velocity rescalings.
    pub rescales: u64,
    /// The largest `chi2` among the last three windows' profiles.
    pub chi2: f64,
    /// Largest `|sigma_yy L - W| / W` over the counted slices of the last
    /// window (`W` the weight above, per unit length).
    pub hydrostatic_max_rel_err: f64,
    /// Largest `|sigma_yy - W / L| / e` over the counted slices, `e` the
    /// statistical error of `sigma_yy`: below 2 to 3 the balance holds to
    /// the profile's own noise.
    pub hydrostatic_max_z: f64,
    /// Slices counted.
    pub slices_counted: usize,
    /// The stress profile at `t = 0` (the mean of the last two windows,
    /// its `yy_noise` the error of that mean) and whether each slice
    /// counted ([`counted`]).
    pub profile: Vec<(SliceStress, bool)>,
}

/// The preparation in progress; serializable, so a checkpoint taken during
/// it resumes it exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prep {
    /// Rescaling interval, s.
    rescale_s: f64,
    /// Rescalings per window.
    per_window: usize,
    /// Rescalings allowed in all (the cap `prep_max`).
    max_steps: usize,
    v_rms: f64,
    d0: f64,
    g_abs: f64,
    /// Rescalings done; the next one is at `(steps + 1) rescale_s`.
    steps: usize,
    window: StressProfile,
    /// The stress of the previous window.
    prev: Option<Vec<SliceStress>>,
    /// The window before `prev`.
    prev2: Option<Vec<SliceStress>>,
    windows: usize,
    collisions: u64,
    /// The last comparison of two windows agreed.
    agreed: bool,
}

/// What one call of [`Prep::advance`] reached.
#[derive(Debug, Clone, PartialEq)]
pub enum PrepStep {
    /// A window ended and the pile is not yet stationary; the time, ms.
    Window(f64),
    /// The pile is stationary: the preparation is over.
    Done(Box<PrepReport>),
}

/// The preparation's observer: every collision goes to the window's
/// accumulator.
struct Obs<'a> {
    window: &'a mut StressProfile,
    collisions: &'a mut u64,
}

impl Obs<'_> {
    fn collision(&mut self, rec: &CollisionRecord) {
        self.window.record(rec);
        *self.collisions += 1;
    }
}

impl ed::Observer for Obs<'_> {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collision(rec);
    }
}

impl dem::Observer for Obs<'_> {
    fn on_collision(&mut self, rec: &CollisionRecord) {
        self.collision(rec);
    }
}

impl PileObserver for Obs<'_> {
    fn contact_impulse(&mut self, y_i: f64, r: scene::Vec2, dp: scene::Vec2) {
        self.window.deposit(y_i, r, dp);
    }
}

impl Prep {
    /// A preparation for the run `p`, measuring the stress over the slices
    /// of `template` (an empty accumulator), under gravity of modulus
    /// `g_abs` (m/s^2).
    pub fn new(p: &PipeFallParams, template: &StressProfile, g_abs: f64) -> Self {
        let rescale_s = p.prep_rescale_ms * 1e-3;
        let per_window = p.prep_window_steps();
        let max_steps = ((p.prep_max_ms / p.prep_rescale_ms).round() as usize).max(per_window);
        let mut window = template.clone();
        window.restart(0.0);
        Self {
            rescale_s,
            per_window,
            max_steps,
            v_rms: p.v_rms_m_s,
            d0: p.d0_mm * 1e-3,
            g_abs,
            steps: 0,
            window,
            prev: None,
            prev2: None,
            windows: 0,
            collisions: 0,
            agreed: false,
        }
    }

    /// Simulated time prepared so far, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.rescale_s
    }

    /// Runs the engine to the end of the next window (rescaling on the
    /// way), writes the window's stress rows into `csv` (phase `prep`,
    /// time since the preparation began) and says whether the pile is
    /// stationary.
    pub fn advance(
        &mut self,
        engine: &mut PileEngine,
        csv: &mut CsvOut,
    ) -> Result<PrepStep, CompareError> {
        loop {
            self.steps += 1;
            let t = self.time();
            let mut obs = Obs {
                window: &mut self.window,
                collisions: &mut self.collisions,
            };
            engine.run_until(t, &mut obs, &|e| CompareError::Engine(e))?;
            let snap = engine.snapshot();
            self.window.sample(&snap, self.g_abs);
            let v2 = fluctuation_v2(&snap);
            if v2 > 0.0 && self.v_rms > 0.0 {
                engine.scale_fluctuations(self.v_rms / v2.sqrt())?;
            }
            if self.steps.is_multiple_of(self.per_window) {
                return self.end_window(t, &snap, csv);
            }
        }
    }

    fn end_window(
        &mut self,
        t: f64,
        snap: &Snapshot,
        csv: &mut CsvOut,
    ) -> Result<PrepStep, CompareError> {
        self.windows += 1;
        let stress = self.window.stress(t);
        let slices = self.window.slices();
        let use_k = counted(&slices, pile_top(snap), self.d0);
        let t_ms = t * 1e3;
        for (k, s) in stress.iter().enumerate() {
            if slices.y0 + (k as f64 + 1.0) * slices.dy <= 0.0 {
                continue;
            }
            csv.row(stress_row("prep", t_ms, s, s.yy_noise, use_k[k]))?;
        }
        let against = |w: &Option<Vec<SliceStress>>| {
            w.as_ref()
                .map_or(f64::INFINITY, |w| chi2(w, &stress, &use_k))
        };
        let (near, far) = (against(&self.prev), against(&self.prev2));
        // Stationary: this window agrees with the last and with the one
        // before, and those two agreed (three windows agree pairwise: a
        // drift smaller than the noise of one step shows over two).
        let agrees = near <= CHI2_MAX;
        let done = agrees && self.agreed && far <= CHI2_MAX;
        let chi2 = if done { near.max(far) } else { near };
        self.agreed = agrees;
        if !done && self.steps + self.per_window > self.max_steps {
            return Err(CompareError::NotStationary {
                t_ms,
                windows: self.windows,
                chi2,
                chi2_max: CHI2_MAX,
            });
        }
        let report = done.then(|| {
            // The stress at t = 0: the mean of the last two windows, which
            // agree, with the error of that mean.
            let prev = self.prev.as_deref().unwrap_or_default();
            let stress: Vec<SliceStress> = stress
                .iter()
                .zip(prev)
                .map(|(a, b)| mean_slice(a, b))
                .collect();
            let (max_err, n) = hydrostatic_error(&stress, &use_k);
            let max_z = stress
                .iter()
                .zip(&use_k)
                .filter(|(_, &u)| u)
                .map(|(s, _)| ((s.yy - s.weight) / s.yy_noise).abs())
                .fold(0.0, f64::max);
            PrepReport {
                t_ms,
                windows: self.windows,
                collisions: self.collisions,
                rescales: self.steps as u64,
                chi2,
                hydrostatic_max_rel_err: max_err,
                hydrostatic_max_z: max_z,
                slices_counted: n,
                profile: stress.into_iter().zip(use_k).collect(),
            }
        });
        self.prev2 = self.prev.replace(stress);
        self.window.restart(t);
        Ok(match report {
            Some(r) => PrepStep::Done(Box::new(r)),
            None => PrepStep::Window(t_ms),
        })
    }
}

/// The mean of two windows' stress in one slice (equal lengths and
/// sample counts).
fn mean_slice(a: &SliceStress, b: &SliceStress) -> SliceStress {
    let m = |x: f64, y: f64| 0.5 * (x + y);
    SliceStress {
        y: a.y,
        xx: m(a.xx, b.xx),
        yy: m(a.yy, b.yy),
        xy: m(a.xy, b.xy),
        yy_kinetic: m(a.yy_kinetic, b.yy_kinetic),
        weight: m(a.weight, b.weight),
        yy_noise: 0.5 * a.yy_noise.hypot(b.yy_noise),
        collisions: a.collisions + b.collisions,
    }
}

/// `<|v - u|^2>` over the disks of `snap`, `u` their mass-weighted mean
/// velocity, m^2/s^2 (0 for none).
fn fluctuation_v2(snap: &Snapshot) -> f64 {
    let m: f64 = snap.mass.iter().sum();
    if snap.is_empty() || m <= 0.0 {
        return 0.0;
    }
    let u = snap
        .vel
        .iter()
        .zip(&snap.mass)
        .fold(scene::Vec2::ZERO, |p, (v, &w)| p + w * *v)
        / m;
    snap.vel
        .iter()
        .map(|v| (*v - u).length_squared())
        .sum::<f64>()
        / snap.len() as f64
}

/// One row of `stress.csv` (its header is [`super::columns::STRESS`]).
pub fn stress_row(
    phase: &str,
    t_ms: f64,
    s: &SliceStress,
    yy_err: f64,
    counted: bool,
) -> [String; 11] {
    [
        phase.to_string(),
        num(t_ms),
        num(s.y * 1e3),
        num(s.xx),
        num(s.yy),
        num(s.xy),
        num(s.yy_kinetic),
        num(yy_err),
        num(s.weight),
        s.collisions.to_string(),
        u8::from(counted).to_string(),
    ]
}

/// `chi2` per counted slice of an earlier window's `sigma_yy` profile `a`
/// against the new one `b`, in `b`'s errors; infinite when no slice counts
/// or an error is zero where the profiles differ.
fn chi2(a: &[SliceStress], b: &[SliceStress], use_k: &[bool]) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for ((a, b), _) in a.iter().zip(b).zip(use_k).filter(|(_, &u)| u) {
        let d = a.yy - b.yy;
        let e2 = 2.0 * b.yy_noise.powi(2);
        sum += if d == 0.0 { 0.0 } else { d * d / e2 };
        n += 1;
    }
    if n == 0 || sum.is_nan() {
        f64::INFINITY
    } else {
        sum / n as f64
    }
}

/// The largest `|sigma_yy - W / L| / (W / L)` over the counted slices, and
/// how many slices counted (NaN and 0 for none).
pub fn hydrostatic_error(stress: &[SliceStress], use_k: &[bool]) -> (f64, usize) {
    let mut worst = f64::NAN;
    let mut n = 0;
    for (s, _) in stress.iter().zip(use_k).filter(|(_, &u)| u) {
        let e = ((s.yy - s.weight) / s.weight).abs();
        worst = if worst.is_nan() { e } else { worst.max(e) };
        n += 1;
    }
    (worst, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi2_of_equal_profiles_is_zero_and_of_distant_ones_large() {
        let slice = |yy| SliceStress {
            y: 0.0,
            xx: 0.0,
            yy,
            xy: 0.0,
            yy_kinetic: 0.0,
            weight: 0.0,
            yy_noise: 0.1,
            collisions: 0,
        };
        let a: Vec<SliceStress> = [1.0, 2.0, 3.0].map(slice).to_vec();
        let mut b = a.clone();
        assert_eq!(chi2(&a, &b, &[true, true, false]), 0.0);
        b[0].yy = 1.1;
        // (0.1)^2 / (2 * 0.01) = 0.5 in one of two counted slices.
        assert!((chi2(&a, &b, &[true, true, false]) - 0.25).abs() < 1e-12);
        assert_eq!(chi2(&a, &b, &[false, false, false]), f64::INFINITY);
    }

    #[test]
    fn counted_slices_leave_out_the_bottom_side_and_the_top() {
        let s = Slices {
            y0: -2e-3,
            dy: 1e-3,
            n: 8,
        };
        // Top at 6 mm, d0 = 1 mm: slices wholly in [0, 3 mm] count.
        let c = counted(&s, 6e-3, 1e-3);
        assert_eq!(c, vec![false, false, true, true, true, false, false, false]);
    }
}
