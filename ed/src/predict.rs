//! Event-time prediction: pure functions of the free-flight state.
//!
//! Between events a disk moves on a parabola, `r(t) = r0 + v0 t + g t^2/2`
//! (docs/model.md section 2). Every function here returns the time *from now*
//! (`>= 0`) until the event, or `None` if it never happens.
//!
//! - **Pairs.** All disks feel the same `g`, so the relative motion is a
//!   straight line and contact solves `|dr + dv t|^2 = s^2`. We use the
//!   cancellation-free root of docs/model.md section 2,
//!   `t = (|dr|^2 - s^2) / (-b + sqrt(b^2 - |dv|^2 (|dr|^2 - s^2)))`,
//!   `b = dr.dv`, and its round-off rule (Bannerman, Strobl, Formella and
//!   Pöschel, Comp. Part. Mech. 1, 191 (2014)): a pair found overlapping
//!   and approaching collides at once, one overlapping and separating gets
//!   no event.
//! - **Levels.** Walls `n.(r - p0) = a`, cell boundaries and the outflow
//!   level are all "a coordinate reaches a level" problems for
//!   `x(t) = x0 + v t + a t^2 / 2`, solved once in [`exit_up`] with the
//!   stable root of each case (linear when the acceleration along the
//!   direction is zero, quadratic otherwise). Mirroring (`x -> -x`) turns a
//!   downward crossing into an upward one, so one function serves both.
//!   The same round-off rule holds: a disk already past a level and moving
//!   outwards crosses at once; one past it and moving back gets the later
//!   root (or none).
//! - **Fixed disks** (wall disks of rough walls): a disk on its parabola
//!   against an immobile disk is a quartic in time, solved in
//!   [`fixed_disk_time`] (its module docs give the method).

use scene::Vec2;

mod fixed_disk;
pub use fixed_disk::{fixed_disk_time, fixed_disk_time_within};

/// Time until two disks touch.
///
/// `dr = r_i - r_j`, `dv = v_i - v_j` (now), `s = a_i + a_j`. Returns
/// `Some(0.0)` for an overlapping, approaching pair and `None` for a
/// separating one (overlapping or not) or one that misses.
#[inline]
pub fn pair_time(dr: Vec2, dv: Vec2, s: f64) -> Option<f64> {
    pair_time_within(dr, dv, s, f64::INFINITY)
}

/// [`pair_time`] restricted to contacts before `horizon` (s from now):
/// returns `None` for later ones, and rejects most of them before the
/// square root with the lower bound `t >= c / (-2 b)` (because
/// `sqrt(b^2 - |dv|^2 c) <= -b` for `c >= 0`).
#[inline]
pub fn pair_time_within(dr: Vec2, dv: Vec2, s: f64, horizon: f64) -> Option<f64> {
    let b = dr.dot(dv);
    if b >= 0.0 {
        // Separating (or sliding past at constant distance): never, whether
        // or not the pair overlaps (the round-off rule).
        return None;
    }
    let c = dr.length_squared() - s * s;
    if c <= 0.0 {
        // Overlapping (by round-off) and approaching: collide at once.
        return Some(0.0);
    }
    if c >= -2.0 * b * horizon {
        return None;
    }
    let disc = b * b - dv.length_squared() * c;
    if disc <= 0.0 {
        return None;
    }
    let t = c / (disc.sqrt() - b);
    (t < horizon).then_some(t)
}

/// [`pair_time`] as a branch-free kernel for neighbour scans: the same
/// root, bit for bit, or `f64::INFINITY` for no contact.
///
/// For `b = dr.dv < 0` the denominator `sqrt(disc) - b` is positive, and
/// for an overlapping pair (`c <= 0`) `disc >= b^2 > 0` and the quotient is
/// `<= 0`, which the `max` turns into the "collide at once" zero. So one
/// expression serves every approaching pair, and the only condition left,
/// `b < 0 && disc > 0`, becomes a select: no unpredictable branch in the
/// scan loop. (A separating pair may produce NaN or infinities in the
/// discarded arm; they never leave it.)
#[inline(always)]
pub fn pair_time_or_inf(dr: Vec2, dv: Vec2, s: f64) -> f64 {
    let b = dr.dot(dv);
    let c = dr.length_squared() - s * s;
    let disc = b * b - dv.length_squared() * c;
    let t = (c / (disc.sqrt() - b)).max(0.0);
    if b < 0.0 && disc > 0.0 {
        t
    } else {
        f64::INFINITY
    }
}

/// Relative margin of the division-free pre-test of [`PairScan`]: many
/// rounding errors (each at most `2^-53`, about `1.1e-16`) wide, so the
/// pre-test never rejects a contact that would win, and narrow enough that
/// it lets through only candidates within `1e-12` of the best time.
const PRETEST_MARGIN: f64 = 1e-12;

/// The earliest pair contact among a scan's candidates, bit for bit what
/// `now + pair_time_or_inf(dr, dv, s) < best` over each candidate gives,
/// but with the division done only for the few candidates that can win.
///
/// With `q = sqrt(disc) - b > 0` the contact is `now + max(c / q, 0)`; it
/// cannot beat the best time `T` unless `c <= q (T - now)`. The test runs
/// with the reach `(T - now) (1 + 1e-12)`, which covers the rounding of
/// the subtraction, the product and the quotient, so a rejected candidate
/// always has `fl(now + c / q) >= T` (rounding is monotone and `T` is a
/// float). Every other candidate (including every NaN or infinite case,
/// for which the comparison is false) takes the exact path: the same
/// expression as [`pair_time_or_inf`]. Per candidate that leaves one
/// square root and no division on the usual path, and one branch that is
/// rarely taken.
#[derive(Debug, Clone, Copy)]
pub struct PairScan {
    now: f64,
    reach: f64,
}

impl PairScan {
    /// A scan at time `now` against the best time so far `best`.
    #[inline(always)]
    pub fn new(now: f64, best: f64) -> Self {
        Self {
            now,
            reach: (best - now) * (1.0 + PRETEST_MARGIN),
        }
    }

    /// The candidate's contact time if it may beat the best (`None` if it
    /// certainly does not); the caller compares it with the best exactly
    /// and, if it wins, calls [`PairScan::improved`].
    #[inline(always)]
    pub fn time(&self, dr: Vec2, dv: Vec2, s: f64) -> Option<f64> {
        let b = dr.dot(dv);
        let c = dr.length_squared() - s * s;
        let disc = b * b - dv.length_squared() * c;
        let q = disc.sqrt() - b;
        // One branch, rarely taken, instead of three unpredictable ones:
        // `u < 0` iff `b < 0` and `disc > 0`, `w < 0` iff `c < q reach`
        // (the sign of a difference of two floats is exact). A NaN makes
        // the test false only where the exact path would reject too.
        let u = max_sel(b, -disc);
        let w = c - q * self.reach;
        if max_sel(u, w) < 0.0 {
            let dt = if b < 0.0 && disc > 0.0 {
                (c / q).max(0.0)
            } else {
                f64::INFINITY
            };
            Some(self.now + dt)
        } else {
            None
        }
    }

    /// The best time is now `best`.
    #[inline(always)]
    pub fn improved(&mut self, best: f64) {
        self.reach = (best - self.now) * (1.0 + PRETEST_MARGIN);
    }

    /// The contact times of two candidates at once, one per SSE2 lane:
    /// each exactly `now + pair_time_or_inf(dr, dv, s)` of its candidate
    /// (`a`'s, then `b`'s), bit for bit. Each lane does the scalar
    /// operations in the scalar order, from the candidate's free flight to
    /// the root (IEEE arithmetic is the same in a lane; `maxpd(x, y)` is
    /// `if x > y { x } else { y }`, the `maxsd` of the scalar code). The
    /// division is done for both lanes: with the times taken by
    /// conditional moves, the scan has no branch per candidate.
    ///
    /// `r`, `v`: the scanning disk now, radius `ai`; `shift`: the
    /// candidates' periodic image; each candidate as (position, velocity,
    /// own time, radius); with `G` also gravity `g` (`half_g = g / 2`).
    ///
    /// With `S = false` the shift must be zero and is not added: the same
    /// bits. Adding `+0` changes only a `-0` coordinate into `+0`, and
    /// `r - (-0)` differs from `r - (+0)` only in the sign of a zero
    /// result; that `dr` component enters only `|dr|^2` (the same `+0`)
    /// and `dr.dv`, where a zero term either vanishes into a non-zero sum
    /// or leaves `b = +-0`, and then `b < 0` is false both ways and the
    /// lane's time is `inf` both ways (a NaN term is the same NaN).
    #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn times_two<const G: bool, const S: bool>(
        &self,
        r: Vec2,
        v: Vec2,
        ai: f64,
        shift: Vec2,
        a: (Vec2, Vec2, f64, f64),
        b: (Vec2, Vec2, f64, f64),
        g: Vec2,
        half_g: Vec2,
    ) -> [f64; 2] {
        use std::arch::x86_64::*;
        // SAFETY: these intrinsics need only SSE2, which every x86-64
        // processor has (it is part of the architecture's baseline, and
        // enabled in every x86-64 build); they read and write no memory.
        unsafe {
            // `_mm_set_pd(hi, lo)`: lane 0 is `a`.
            let two = |x: f64, y: f64| _mm_set_pd(y, x);
            let now = _mm_set1_pd(self.now);
            let dt = _mm_sub_pd(now, two(a.2, b.2));
            let (vx, vy) = (two(a.1.x, b.1.x), two(a.1.y, b.1.y));
            // extrapolate: pos + vel dt (+ half_g dt^2), vel (+ g dt).
            let mut xj = _mm_add_pd(two(a.0.x, b.0.x), _mm_mul_pd(vx, dt));
            let mut yj = _mm_add_pd(two(a.0.y, b.0.y), _mm_mul_pd(vy, dt));
            let (mut vxj, mut vyj) = (vx, vy);
            if G {
                let dt2 = _mm_mul_pd(dt, dt);
                xj = _mm_add_pd(xj, _mm_mul_pd(_mm_set1_pd(half_g.x), dt2));
                yj = _mm_add_pd(yj, _mm_mul_pd(_mm_set1_pd(half_g.y), dt2));
                vxj = _mm_add_pd(vxj, _mm_mul_pd(_mm_set1_pd(g.x), dt));
                vyj = _mm_add_pd(vyj, _mm_mul_pd(_mm_set1_pd(g.y), dt));
            }
            // dr = r - (rj + shift), dv = v - vj.
            if S {
                xj = _mm_add_pd(xj, _mm_set1_pd(shift.x));
                yj = _mm_add_pd(yj, _mm_set1_pd(shift.y));
            }
            let dx = _mm_sub_pd(_mm_set1_pd(r.x), xj);
            let dy = _mm_sub_pd(_mm_set1_pd(r.y), yj);
            let dvx = _mm_sub_pd(_mm_set1_pd(v.x), vxj);
            let dvy = _mm_sub_pd(_mm_set1_pd(v.y), vyj);
            let s = _mm_add_pd(_mm_set1_pd(ai), two(a.3, b.3));
            // `time`, lane by lane.
            let bb = _mm_add_pd(_mm_mul_pd(dx, dvx), _mm_mul_pd(dy, dvy));
            let c = _mm_sub_pd(
                _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)),
                _mm_mul_pd(s, s),
            );
            let dv2 = _mm_add_pd(_mm_mul_pd(dvx, dvx), _mm_mul_pd(dvy, dvy));
            let disc = _mm_sub_pd(_mm_mul_pd(bb, bb), _mm_mul_pd(dv2, c));
            let q = _mm_sub_pd(_mm_sqrt_pd(disc), bb);
            let zero = _mm_setzero_pd();
            // now + (if b < 0 && disc > 0 { max(c / q, 0) } else { inf }).
            let hit = _mm_and_pd(_mm_cmplt_pd(bb, zero), _mm_cmpgt_pd(disc, zero));
            let root = _mm_max_pd(_mm_div_pd(c, q), zero);
            let dt = blend(hit, root, _mm_set1_pd(f64::INFINITY));
            let t = _mm_add_pd(now, dt);
            [_mm_cvtsd_f64(t), _mm_cvtsd_f64(_mm_unpackhi_pd(t, t))]
        }
    }
}

/// Each lane of `yes` where `mask` is all ones and of `no` where it is
/// zero, as a compare leaves it: and, and-not, or (SSE2 has no blend
/// instruction; `blendvpd` is SSE4.1).
#[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
#[inline(always)]
fn blend(
    mask: std::arch::x86_64::__m128d,
    yes: std::arch::x86_64::__m128d,
    no: std::arch::x86_64::__m128d,
) -> std::arch::x86_64::__m128d {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 only (part of every x86-64 processor); no memory.
    unsafe { _mm_or_pd(_mm_and_pd(mask, yes), _mm_andnot_pd(mask, no)) }
}

/// `if v > 0 { pos } else { neg }` without a branch: the sign of a
/// velocity is a coin flip, and the compiler turns a plain select (even
/// `select_unpredictable`) into a branch here, so on x86-64 it is a
/// compare mask and a blend.
#[inline(always)]
fn if_positive(v: f64, pos: f64, neg: f64) -> f64 {
    #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
    // SAFETY: SSE2 only (part of every x86-64 processor); no memory.
    unsafe {
        use std::arch::x86_64::*;
        let m = _mm_cmpgt_sd(_mm_set_sd(v), _mm_setzero_pd());
        _mm_cvtsd_f64(blend(m, _mm_set_sd(pos), _mm_set_sd(neg)))
    }
    #[cfg(not(all(target_arch = "x86_64", not(feature = "portable"))))]
    if v > 0.0 {
        pos
    } else {
        neg
    }
}

/// `max(a, b)` as one `maxsd` (`b` if either is NaN), unlike `f64::max`.
#[inline(always)]
fn max_sel(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// First time `t >= 0` at which `x(t) = v t + a t^2 / 2` reaches the level
/// `h` moving upwards (`x' > 0` there), or `0` if the level is already
/// passed (`h <= 0`) and `v > 0`. `None` if it never does.
///
/// Roots of `a t^2 / 2 + v t - h = 0`, each case with its
/// cancellation-free form (the product of the roots is `-2 h / a`):
///
/// - `a = 0`: `t = h / v` for `v > 0`.
/// - `a < 0` (decelerating): only for `v > 0` and `D = v^2 + 2 a h >= 0`;
///   the smaller root `2 h / (v + sqrt(D))`.
/// - `a > 0`: always eventually; for `h >= 0` the positive root,
///   `2 h / (v + sqrt(D))` if `v >= 0`, `(-v + sqrt(D)) / a` if `v < 0`;
///   for `h < 0` and `v <= 0` (past the level, moving back) the later root
///   `(-v + sqrt(max(D, 0))) / a`, where it comes back up through the level
///   (with `D < 0` it turns before reaching it and is at once past it again,
///   moving out: the turning time `-v / a`).
#[inline]
pub fn exit_up(h: f64, v: f64, a: f64) -> Option<f64> {
    if h <= 0.0 && v > 0.0 {
        return Some(0.0);
    }
    if a == 0.0 {
        return (v > 0.0).then(|| h / v);
    }
    let d = v * v + 2.0 * a * h;
    if a < 0.0 {
        if v <= 0.0 || d < 0.0 {
            return None;
        }
        // h > 0 here (h <= 0 with v > 0 returned above).
        return Some(2.0 * h / (v + d.sqrt()));
    }
    // a > 0
    if h >= 0.0 {
        if v >= 0.0 {
            let denom = v + d.sqrt();
            Some(if denom > 0.0 { 2.0 * h / denom } else { 0.0 })
        } else {
            Some((d.sqrt() - v) / a)
        }
    } else {
        // h < 0 and v <= 0.
        Some((d.max(0.0).sqrt() - v) / a)
    }
}

/// Time until a disk hits a wall `n.(r - p0) = radius` from the domain side.
///
/// `gap = n.(r - p0) - radius` (negative when overlapping), `vn = n.v`,
/// `gn = n.g`. The gap `gap + vn t + gn t^2 / 2` must reach zero while
/// decreasing: mirrored, that is [`exit_up`]`(gap, -vn, -gn)`. Linear for a
/// wall parallel to gravity (`gn = 0`), quadratic otherwise.
#[inline]
pub fn wall_time(gap: f64, vn: f64, gn: f64) -> Option<f64> {
    exit_up(gap, -vn, -gn)
}

/// Time until a coordinate `x` (velocity `v`, acceleration `a`) leaves the
/// interval `[lo, hi)`, and whether it leaves through `hi` (`true`) or `lo`.
/// Infinite bounds are never crossed. Quadratic when `a != 0`.
#[inline]
pub fn interval_exit(x: f64, v: f64, a: f64, lo: f64, hi: f64) -> Option<(f64, bool)> {
    let up = if hi < f64::INFINITY {
        exit_up(hi - x, v, a)
    } else {
        None
    };
    let down = if lo > f64::NEG_INFINITY {
        exit_up(x - lo, -v, -a)
    } else {
        None
    };
    match (up, down) {
        (Some(u), Some(d)) => Some(if u <= d { (u, true) } else { (d, false) }),
        (Some(u), None) => Some((u, true)),
        (None, Some(d)) => Some((d, false)),
        (None, None) => None,
    }
}

/// [`interval_exit`] for `a = 0` as a branch-free kernel: the same time,
/// bit for bit, or `f64::INFINITY` for never, and whether the exit is
/// through `hi`. The side is picked by the sign of `v` with a select (a
/// coin flip for a branch predictor); an infinite bound gives an infinite
/// time by itself; `v = 0` is never.
#[inline(always)]
pub fn linear_exit_or_inf(x: f64, v: f64, lo: f64, hi: f64) -> (f64, bool) {
    let forward = v > 0.0;
    let bound = if_positive(v, hi, lo);
    let dt = ((bound - x) / v).max(0.0);
    (if v == 0.0 { f64::INFINITY } else { dt }, forward)
}

/// [`linear_exit_or_inf`] along x and y at once: `((dt_x, forward_x),
/// (dt_y, forward_y))` for the box `[lo, hi]`, bit for bit the per-axis
/// results (on x86-64 one SSE2 lane per axis, the same operations in the
/// same order, one division for both).
#[inline(always)]
pub fn linear_exits(x: Vec2, v: Vec2, lo: Vec2, hi: Vec2) -> ((f64, bool), (f64, bool)) {
    #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
    // SAFETY: SSE2 only (part of every x86-64 processor); no memory.
    unsafe {
        use std::arch::x86_64::*;
        let two = |p: Vec2| _mm_set_pd(p.y, p.x);
        let (xv, vv, zero) = (two(x), two(v), _mm_setzero_pd());
        let fwd = _mm_cmpgt_pd(vv, zero);
        let bound = blend(fwd, two(hi), two(lo));
        // `max(q, 0)` as the scalar `maxsd` (a NaN, from v = 0 only, is
        // replaced below anyway).
        let dt = _mm_max_pd(_mm_div_pd(_mm_sub_pd(bound, xv), vv), zero);
        let still = _mm_cmpeq_pd(vv, zero);
        let dt = blend(still, _mm_set1_pd(f64::INFINITY), dt);
        let f = _mm_movemask_pd(fwd);
        (
            (_mm_cvtsd_f64(dt), f & 1 != 0),
            (_mm_cvtsd_f64(_mm_unpackhi_pd(dt, dt)), f & 2 != 0),
        )
    }
    #[cfg(not(all(target_arch = "x86_64", not(feature = "portable"))))]
    (
        linear_exit_or_inf(x.x, v.x, lo.x, hi.x),
        linear_exit_or_inf(x.y, v.y, lo.y, hi.y),
    )
}

/// Time until a centre at height `y` (velocity `vy`, acceleration `gy`)
/// falls below `level` (the outflow): [`exit_up`] mirrored.
#[inline]
pub fn outflow_time(y: f64, vy: f64, gy: f64, level: f64) -> Option<f64> {
    exit_up(y - level, -vy, -gy)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Position on the parabola after `t`.
    fn at(v: f64, a: f64, t: f64) -> f64 {
        v * t + 0.5 * a * t * t
    }

    #[test]
    fn head_on_pair() {
        // Two unit disks 4 apart closing at 2: the gap of 2 closes in 1 s.
        let t = pair_time(Vec2::new(4.0, 0.0), Vec2::new(-2.0, 0.0), 2.0).unwrap();
        // Exact arithmetic on small integers: no round-off at all.
        assert_eq!(t, 1.0);
    }

    #[test]
    fn miss_separating_and_overlap_rules() {
        // Impact parameter 3 > contact distance 2: a miss.
        assert_eq!(
            pair_time(Vec2::new(10.0, 3.0), Vec2::new(-1.0, 0.0), 2.0),
            None
        );
        // Separating.
        assert_eq!(
            pair_time(Vec2::new(3.0, 0.0), Vec2::new(1.0, 0.0), 2.0),
            None
        );
        // Overlapping by round-off and approaching: at once.
        assert_eq!(
            pair_time(Vec2::new(2.0 - 1e-15, 0.0), Vec2::new(-1.0, 0.0), 2.0),
            Some(0.0)
        );
        // Overlapping and separating: never.
        assert_eq!(
            pair_time(Vec2::new(2.0 - 1e-15, 0.0), Vec2::new(1.0, 0.0), 2.0),
            None
        );
    }

    #[test]
    fn stable_root_near_contact() {
        // An oblique approach from a gap of 2^-40 (c = |dr|^2 - s^2 is then
        // computed to 2^-42 relative). The textbook root (-b - sqrt(disc))/|dv|^2
        // subtracts two numbers near 2, and its error is an ulp of 2, up to
        // 2.4e-4 of this 1e-12 result; the stable root divides exactly.
        let delta = 2f64.powi(-40);
        let x = 2.0 + delta;
        let (dr, dv) = (Vec2::new(x, 0.0), Vec2::new(-1.0, 0.5));
        let c = 4.0 * delta + delta * delta; // exactly |dr|^2 - 4
        let exact = c / (x + (x * x - 1.25 * c).sqrt()); // the same root, no cancellation
        let t = pair_time(dr, dv, 2.0).unwrap();
        // 1e-12 relative: |dr|^2 rounds off the delta^2 = 2^-80 term, an error
        // of 2^-42 = 2.3e-13 relative to c; the stable form adds only ulps.
        assert!(
            ((t - exact) / exact).abs() < 1e-12,
            "stable t = {t:e}, exact {exact:e}"
        );
    }

    #[test]
    fn branch_free_kernel_matches_pair_time() {
        // Bitwise agreement on a spread of cases: hits, misses, grazing,
        // overlapping (approaching and separating), separating, at rest.
        let cases = [
            (Vec2::new(4.0, 0.0), Vec2::new(-2.0, 0.0), 2.0),
            (Vec2::new(10.0, 3.0), Vec2::new(-1.0, 0.0), 2.0),
            (Vec2::new(10.0, 2.0), Vec2::new(-1.0, 0.0), 2.0),
            (Vec2::new(3.0, 1.0), Vec2::new(-1.0, -0.2), 2.5),
            (Vec2::new(2.0 - 1e-15, 0.0), Vec2::new(-1.0, 0.0), 2.0),
            (Vec2::new(2.0 - 1e-15, 0.0), Vec2::new(1.0, 0.0), 2.0),
            (Vec2::new(3.0, 0.0), Vec2::new(1.0, 0.0), 2.0),
            (Vec2::new(3.0, 0.0), Vec2::ZERO, 2.0),
            (Vec2::ZERO, Vec2::ZERO, 2.0),
            (Vec2::new(0.3, -7.0), Vec2::new(0.01, 3.0), 1.1),
        ];
        for (dr, dv, s) in cases {
            let a = pair_time(dr, dv, s).unwrap_or(f64::INFINITY);
            let b = pair_time_or_inf(dr, dv, s);
            assert_eq!(a.to_bits(), b.to_bits(), "dr {dr:?} dv {dv:?} s {s}");
        }
    }

    /// The decision and the time the scan takes from [`PairScan`] against
    /// the plain kernel: `Some(t)` with `t < best` exactly when
    /// `now + pair_time_or_inf < best`, with the same bits.
    fn scan_agrees(now: f64, best: f64, dr: Vec2, dv: Vec2, s: f64) {
        let plain = now + pair_time_or_inf(dr, dv, s);
        let wins = plain < best;
        let scanned = PairScan::new(now, best).time(dr, dv, s);
        let scan_wins = scanned.is_some_and(|t| t < best);
        assert_eq!(
            wins, scan_wins,
            "now {now:e} best {best:e} dr {dr:?} dv {dv:?} s {s}: plain {plain:e}, scan {scanned:?}"
        );
        if wins {
            assert_eq!(scanned.unwrap().to_bits(), plain.to_bits());
        }
    }

    #[test]
    fn pretest_never_drops_a_winner() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let ulp = |t: f64, k: i64| f64::from_bits((t.to_bits() as i64 + k) as u64);
        for _ in 0..200_000 {
            let now = if rng.random_bool(0.5) {
                0.0
            } else {
                rng.random_range(0.0..1e4)
            };
            let s = rng.random_range(0.5..2.0);
            let dr = Vec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let dv = Vec2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
            let plain = now + pair_time_or_inf(dr, dv, s);
            // Best times at and around this contact (the ties and the
            // neighbouring floats are where a pre-test could go wrong),
            // far off, at `now`, and none yet.
            let mut bests = vec![now, f64::INFINITY, now + rng.random_range(0.0..5.0)];
            if plain.is_finite() {
                bests.extend((-3..=3).map(|k| ulp(plain, k)));
                bests.push(plain * (1.0 + 1e-13));
                bests.push(plain * (1.0 - 1e-13));
            }
            for best in bests.into_iter().filter(|&b| b >= now) {
                scan_agrees(now, best, dr, dv, s);
            }
        }
        // Overlaps (approaching: contact at once) and the just-collided
        // pair (overlapping by round-off, separating: never).
        for (dr, dv) in [
            (Vec2::new(2.0 - 1e-15, 0.0), Vec2::new(-1.0, 0.0)),
            (Vec2::new(2.0 - 1e-15, 0.0), Vec2::new(1.0, 0.0)),
            (Vec2::ZERO, Vec2::ZERO),
            (Vec2::new(3.0, 0.0), Vec2::ZERO),
        ] {
            for best in [1.0, 1.0 + 1e-15, f64::INFINITY] {
                scan_agrees(1.0, best, dr, dv, 2.0);
            }
        }
    }

    /// The two-lane form against the scalar kernel: each lane is
    /// `now + pair_time_or_inf` of its candidate, bit for bit, after the
    /// same free flight.
    #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
    #[test]
    fn two_lanes_match_the_scalar_kernel() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut hits = 0;
        for case in 0..100_000 {
            let gravity = case % 2 == 1;
            let (g, half_g) = if gravity {
                (Vec2::new(0.3, -9.81), Vec2::new(0.15, -4.905))
            } else {
                (Vec2::ZERO, Vec2::ZERO)
            };
            let now = rng.random_range(0.0..10.0);
            fn vec(rng: &mut rand_pcg::Pcg64, a: f64) -> Vec2 {
                Vec2::new(rng.random_range(-a..a), rng.random_range(-a..a))
            }
            let (r, v) = (vec(&mut rng, 3.0), vec(&mut rng, 2.0));
            let shift = if case % 3 == 0 {
                vec(&mut rng, 5.0)
            } else {
                Vec2::ZERO
            };
            let mut cand = || {
                let t = now - rng.random_range(0.0..0.5);
                let (p, u) = (vec(&mut rng, 3.0), vec(&mut rng, 2.0));
                (p, u, t, rng.random_range(0.3..1.0))
            };
            let (a, b) = (cand(), cand());
            let ai = rng.random_range(0.3..1.0);
            let scan = PairScan::new(now, f64::INFINITY);
            // The scalar path: `extrapolate`, then the kernel.
            let scalar = |(p, u, t, s): (Vec2, Vec2, f64, f64)| {
                let dt = now - t;
                let (rj, vj) = if gravity {
                    (p + u * dt + half_g * (dt * dt), u + g * dt)
                } else {
                    (p + u * dt, u)
                };
                now + pair_time_or_inf(r - (rj + shift), v - vj, ai + s)
            };
            let two = if gravity {
                scan.times_two::<true, true>(r, v, ai, shift, a, b, g, half_g)
            } else {
                scan.times_two::<false, true>(r, v, ai, shift, a, b, g, half_g)
            };
            // Without the shift (zero here in two cases of three): the
            // same bits.
            let unshifted = if gravity {
                scan.times_two::<true, false>(r, v, ai, shift, a, b, g, half_g)
            } else {
                scan.times_two::<false, false>(r, v, ai, shift, a, b, g, half_g)
            };
            for (lane, c) in [a, b].into_iter().enumerate() {
                let t = scalar(c);
                assert_eq!(t.to_bits(), two[lane].to_bits(), "case {case} lane {lane}");
                if shift == Vec2::ZERO {
                    assert_eq!(
                        t.to_bits(),
                        unshifted[lane].to_bits(),
                        "case {case} lane {lane}"
                    );
                }
                hits += usize::from(t.is_finite());
            }
        }
        // Enough contacts for the bitwise comparison to mean something
        // (about a third of the random candidates hit at these ranges).
        assert!(hits > 10_000, "only {hits} contacts");
    }

    /// The unshifted lanes against the shifted ones with a zero shift
    /// where signed zeros meet: positions, velocities and the scanning
    /// disk at `+-0` in every combination, now and later.
    #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
    #[test]
    fn unshifted_lanes_keep_signed_zeros() {
        let zs = [0.0, -0.0, 1.5, -2.0];
        let (g, half_g) = (Vec2::new(0.0, -9.81), Vec2::new(0.0, -4.905));
        let mut compared = 0;
        for &x in &zs {
            for &y in &zs {
                for &u in &zs {
                    for &w in &zs {
                        let r = Vec2::new(x, y);
                        let v = Vec2::new(u, w);
                        for now in [0.0, 0.25] {
                            let scan = PairScan::new(now, f64::INFINITY);
                            let a = (Vec2::new(-0.0, y), Vec2::new(w, -0.0), 0.0, 0.5);
                            let b = (Vec2::new(w, -0.0), Vec2::new(-0.0, x), 0.0, 0.5);
                            let z = Vec2::ZERO;
                            let pairs = [
                                (
                                    scan.times_two::<false, true>(r, v, 0.5, z, a, b, g, half_g),
                                    scan.times_two::<false, false>(r, v, 0.5, z, a, b, g, half_g),
                                ),
                                (
                                    scan.times_two::<true, true>(r, v, 0.5, z, a, b, g, half_g),
                                    scan.times_two::<true, false>(r, v, 0.5, z, a, b, g, half_g),
                                ),
                            ];
                            for (with, without) in pairs {
                                for lane in 0..2 {
                                    assert_eq!(with[lane].to_bits(), without[lane].to_bits());
                                    compared += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
        // Every combination compared (4^4 states, 2 times, 2 kernels, 2 lanes).
        assert_eq!(compared, 256 * 8);
    }

    #[test]
    fn both_axes_match_the_per_axis_exit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let edges = [f64::NEG_INFINITY, -1.0, 0.0, 0.25, 3.0, f64::INFINITY];
        for _ in 0..100_000 {
            let pick = |rng: &mut rand_pcg::Pcg64| {
                let k = rng.random_range(0..edges.len() - 1);
                let (lo, hi) = (edges[k], edges[k + 1]);
                let x = if lo.is_finite() && hi.is_finite() && rng.random_bool(0.9) {
                    rng.random_range(lo..=hi)
                } else {
                    rng.random_range(-2.0..4.0)
                };
                let v = match rng.random_range(0..6) {
                    0 => 0.0,
                    1 => -0.0,
                    _ => rng.random_range(-3.0..3.0),
                };
                (x, v, lo, hi)
            };
            let (a, b) = (pick(&mut rng), pick(&mut rng));
            let ((tx, fx), (ty, fy)) = linear_exits(
                Vec2::new(a.0, b.0),
                Vec2::new(a.1, b.1),
                Vec2::new(a.2, b.2),
                Vec2::new(a.3, b.3),
            );
            let (ex, gx) = linear_exit_or_inf(a.0, a.1, a.2, a.3);
            let (ey, gy) = linear_exit_or_inf(b.0, b.1, b.2, b.3);
            assert_eq!((tx.to_bits(), fx), (ex.to_bits(), gx), "x: {a:?}");
            assert_eq!((ty.to_bits(), fy), (ey.to_bits(), gy), "y: {b:?}");
        }
    }

    #[test]
    fn horizon_rejects_late_contacts() {
        let (dr, dv) = (Vec2::new(4.0, 0.0), Vec2::new(-2.0, 0.0));
        assert_eq!(pair_time_within(dr, dv, 2.0, 0.5), None);
        assert_eq!(pair_time_within(dr, dv, 2.0, 1.5), Some(1.0));
    }

    #[test]
    fn exit_up_cases() {
        // Linear.
        assert_eq!(exit_up(2.0, 4.0, 0.0), Some(0.5));
        assert_eq!(exit_up(2.0, -4.0, 0.0), None);
        // Thrown up at 10 against g = -10: reaches 5 at t = 1 (apex) exactly.
        let t = exit_up(5.0, 10.0, -10.0).unwrap();
        assert!((t - 1.0).abs() < 1e-7, "apex t = {t}"); // D = 0 up to round-off: sqrt amplifies to ~1e-8
                                                         // ... but never 5.1.
        assert_eq!(exit_up(5.1, 10.0, -10.0), None);
        // Reaches 3.75 first at t = 0.5.
        let t = exit_up(3.75, 10.0, -10.0).unwrap();
        assert!((t - 0.5).abs() < 1e-15);
        // Pushed up (a > 0) from rest: h = a t^2 / 2.
        let t = exit_up(2.0, 0.0, 4.0).unwrap();
        assert!((t - 1.0).abs() < 1e-15);
        // Moving down first, then pushed back up through h = 1.
        let t = exit_up(1.0, -2.0, 2.0).unwrap();
        assert!((at(-2.0, 2.0, t) - 1.0).abs() < 1e-14 && t > 0.0);
        // Past the level, moving out: at once.
        assert_eq!(exit_up(-1e-16, 1.0, -5.0), Some(0.0));
        // Past the level, moving back, pushed out again: the later root.
        let t = exit_up(-0.1, -1.0, 2.0).unwrap();
        assert!((at(-1.0, 2.0, t) + 0.1).abs() < 1e-15 && -1.0 + 2.0 * t > 0.0);
        // ... and if it turns before getting back to the level, at the turn.
        assert_eq!(exit_up(-0.5, -1.0, 2.0), Some(0.5));
        // At rest exactly on the level with a > 0: at once (not NaN).
        assert_eq!(exit_up(0.0, 0.0, 1.0), Some(0.0));
    }

    #[test]
    fn floor_bounce_time() {
        // A disk 1 above the floor contact level, at rest, g = -2: falls 1 in 1 s.
        let t = wall_time(1.0, 0.0, -2.0).unwrap();
        assert!((t - 1.0).abs() < 1e-15);
        // Just bounced (gap -1e-17, moving up at 2): back after 2 v / g = 2 s.
        let t = wall_time(-1e-17, 2.0, -2.0).unwrap();
        assert!((t - 2.0).abs() < 1e-14);
        // A side wall parallel to gravity, moving away: never.
        assert_eq!(wall_time(0.1, 1.0, 0.0), None);
    }

    #[test]
    fn linear_kernel_matches_interval_exit() {
        let inf = f64::INFINITY;
        for (x, v, lo, hi) in [
            (3.0, -1.0, 0.0, 10.0),
            (3.0, 1.0, 0.0, 10.0),
            (3.0, 0.0, 0.0, 10.0),
            (3.0, -1.0, -inf, 10.0),
            (3.0, 1.0, 0.0, inf),
            (-1e-17, -2.0, 0.0, 1.0),
            (1.0 + 1e-16, 0.5, 0.0, 1.0),
            (0.3, 7.1, -inf, inf),
        ] {
            let a = interval_exit(x, v, 0.0, lo, hi).map_or(inf, |e| e.0);
            let (b, fwd) = linear_exit_or_inf(x, v, lo, hi);
            assert_eq!(a.to_bits(), b.to_bits(), "x {x} v {v} [{lo}, {hi})");
            if let Some((_, f)) = interval_exit(x, v, 0.0, lo, hi) {
                assert_eq!(f, fwd);
            }
        }
    }

    #[test]
    fn interval_exit_picks_the_first_side() {
        // Moving left at 1 in [0, 10) from 3: leaves through 0 after 3 s.
        assert_eq!(interval_exit(3.0, -1.0, 0.0, 0.0, 10.0), Some((3.0, false)));
        // Unbounded below: never.
        assert_eq!(interval_exit(3.0, -1.0, 0.0, f64::NEG_INFINITY, 10.0), None);
        // Thrown up, does not reach the top, comes back through the bottom.
        let (t, up) = interval_exit(0.5, 1.0, -1.0, 0.0, 10.0).unwrap();
        assert!(!up && (0.5 + at(1.0, -1.0, t)).abs() < 1e-14);
    }
}
