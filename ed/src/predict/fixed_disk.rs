//! Contact of a moving disk with an immobile disk (a wall disk of a rough
//! wall) under gravity.
//!
//! The moving disk flies on its parabola and the wall disk stays put, so
//! the relative motion is not a straight line: with `d` the separation now
//! (moving minus fixed), `v` the velocity and `g` gravity,
//! `p(t) = d + v t + g t^2 / 2` and contact solves the quartic
//!
//! ```text
//! F(t) = |p(t)|^2 - s^2 = 0,     s = a_i + b_k.
//! ```
//!
//! `F' = 2 H` with `H(t) = p(t) . u(t)`, `u = v + g t`, a cubic with
//! leading coefficient `|g|^2 / 2 > 0`: `H = A t^3 + B t^2 + C t + D`,
//! `A = |g|^2 / 2`, `B = 3 (v . g) / 2`, `C = |v|^2 + d . g`, `D = d . v`.
//! The real roots of `H` (found on the monotone pieces between the roots
//! of the quadratic `H'`, inside Cauchy's bound
//! `1 + max(|B|, |C|, |D|) / A`) cut `[0, inf)` into pieces on which `F` is
//! monotone; the last one increases (`F -> +inf`), so every piece where
//! the gap closes is bounded. The earliest decreasing piece on which `F`
//! reaches zero holds the contact, found by bracketed Newton steps with
//! bisection as the fallback, to round-off (the returned time is the last
//! one with `F > 0`: the disk touches without overlap).
//!
//! Round-off (docs/model.md section 2, after Bannerman et al. 2014): a disk
//! found touching or overlapping (`F <= 0`) at the start of a decreasing
//! piece collides at once (time zero, or at that piece's start); one
//! overlapping and separating (just after a collision, `D > 0`) gets no
//! event for that piece, and the next decreasing piece (the disk falling
//! back onto the wall disk) is solved as usual.
//!
//! Without gravity the quartic is the pair quadratic with `dv = v`, solved
//! by [`super::pair_time`].

use scene::Vec2;

/// Time from now until a disk at separation `d` (from the fixed disk's
/// centre) with velocity `v`, in gravity `g`, touches a fixed disk at
/// contact distance `s`; `None` if it never does. See the module docs.
pub fn fixed_disk_time(d: Vec2, v: Vec2, g: Vec2, s: f64) -> Option<f64> {
    fixed_disk_time_within(d, v, g, s, f64::INFINITY)
}

/// [`fixed_disk_time`] restricted to contacts before `horizon` (s from
/// now). A finite horizon rejects most candidates before any root is
/// sought: in time `T` the disk moves at most `|v| T + |g| T^2 / 2`.
pub fn fixed_disk_time_within(d: Vec2, v: Vec2, g: Vec2, s: f64, horizon: f64) -> Option<f64> {
    let gg = g.length_squared();
    if gg == 0.0 {
        return super::pair_time_within(d, v, s, horizon);
    }
    if horizon.is_finite() {
        let reach = v.length() * horizon + 0.5 * gg.sqrt() * horizon * horizon;
        if d.length() - s > reach {
            return None;
        }
    }
    let f = |t: f64| {
        let p = d + v * t + 0.5 * g * (t * t);
        let u = v + g * t;
        (p.length_squared() - s * s, 2.0 * p.dot(u))
    };
    let h = |t: f64| {
        let p = d + v * t + 0.5 * g * (t * t);
        let u = v + g * t;
        (p.dot(u), u.length_squared() + p.dot(g))
    };
    let a = 0.5 * gg;
    let b = 1.5 * v.dot(g);
    let c = v.length_squared() + d.dot(g);
    let dd = d.dot(v);
    let bound = 1.0 + b.abs().max(c.abs()).max(dd.abs()) / a;
    if !bound.is_finite() {
        return None;
    }
    // Pieces of H's monotonicity: roots of H' = 3 A t^2 + 2 B t + C.
    let mut knots_h = [0.0; 4];
    let mut nh = 1;
    for r in quadratic_roots(3.0 * a, 2.0 * b, c) {
        if r > 0.0 && r < bound {
            knots_h[nh] = r;
            nh += 1;
        }
    }
    knots_h[nh] = bound;
    nh += 1;
    // Roots of H in (0, bound): F's critical points.
    let mut knots = [0.0; 5];
    let mut n = 1;
    for w in knots_h[..nh].windows(2) {
        let (lo, hi) = (w[0], w[1]);
        let (hlo, hhi) = (h(lo).0, h(hi).0);
        if (hlo < 0.0) != (hhi < 0.0) && hi > lo {
            // Loose tolerance: an error `dt` in a critical point moves F
            // there by `F'' dt^2 / 2`, far below round-off at 1e-10.
            let (l, u) = refine(h, lo, hi, hlo >= 0.0, 1e-10);
            knots[n] = 0.5 * (l + u);
            n += 1;
        }
    }
    knots[n] = f64::INFINITY;
    n += 1;
    for w in knots[..n].windows(2) {
        let (lo, hi) = (w[0], w[1]);
        if lo >= horizon {
            return None;
        }
        // Decreasing piece? (H < 0 inside; the last piece has H > 0.)
        if !hi.is_finite() {
            break;
        }
        if h(0.5 * (lo + hi)).0 >= 0.0 {
            continue;
        }
        let flo = f(lo).0;
        if flo <= 0.0 {
            return Some(lo);
        }
        if f(hi).0 > 0.0 {
            continue;
        }
        let (t, _) = refine(f, lo, hi, true, 0.0);
        return (t < horizon).then_some(t);
    }
    None
}

/// Real roots of `a t^2 + b t + c` (`a != 0`), cancellation-free.
fn quadratic_roots(a: f64, b: f64, c: f64) -> impl Iterator<Item = f64> {
    let disc = b * b - 4.0 * a * c;
    let roots = if disc < 0.0 || a == 0.0 {
        [f64::NAN, f64::NAN]
    } else {
        let q = -0.5 * (b + b.signum() * disc.sqrt());
        if q == 0.0 {
            [0.0, f64::NAN]
        } else {
            [q / a, c / q]
        }
    };
    let (lo, hi) = (roots[0].min(roots[1]), roots[0].max(roots[1]));
    [lo, hi].into_iter().filter(|r| r.is_finite())
}

/// Narrows a bracket `[lo, hi]` around a sign change of `f` (`f(lo) > 0`
/// if `lo_positive`, else `f(hi) > 0`) by Newton steps that stay inside the
/// bracket, bisecting otherwise; stops when the bracket is `rel_tol * hi`
/// wide or its ends are adjacent floats. `f` returns the value and the
/// derivative.
fn refine(
    f: impl Fn(f64) -> (f64, f64),
    mut lo: f64,
    mut hi: f64,
    lo_positive: bool,
    rel_tol: f64,
) -> (f64, f64) {
    let mut t = lo + 0.5 * (hi - lo);
    for _ in 0..300 {
        let (y, dy) = f(t);
        if (y > 0.0) == lo_positive {
            lo = t;
        } else {
            hi = t;
        }
        let mid = lo + 0.5 * (hi - lo);
        if mid <= lo || mid >= hi || hi - lo <= rel_tol * hi {
            break;
        }
        let newton = t - y / dy;
        t = if newton > lo && newton < hi {
            newton
        } else {
            mid
        };
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: Vec2 = Vec2::new(0.0, -9.81);

    #[test]
    fn falling_onto_a_disk_below() {
        // Dropped from rest 1 m above contact: t = sqrt(2 / g).
        let t = fixed_disk_time(Vec2::new(0.0, 2.0), Vec2::ZERO, G, 1.0).unwrap();
        let expect = (2.0 / 9.81f64).sqrt();
        assert!((t - expect).abs() < 1e-15, "{t} {expect}");
    }

    #[test]
    fn thrown_up_from_contact_comes_back() {
        // Resting on top right after a bounce with v_y = 1: back after
        // 2 v / g (the root at t = 0 is the collision just done).
        let t = fixed_disk_time(Vec2::new(0.0, 1.0), Vec2::new(0.0, 1.0), G, 1.0).unwrap();
        let expect = 2.0 / 9.81;
        // Relative 1e-12: the root is refined to round-off of F near contact.
        assert!((t - expect).abs() < 1e-12 * expect, "{t} {expect}");
    }

    #[test]
    fn overlapping_and_approaching_collides_at_once() {
        let t = fixed_disk_time(Vec2::new(0.0, 0.999), Vec2::new(0.0, -1.0), G, 1.0);
        assert_eq!(t, Some(0.0));
    }

    #[test]
    fn thrown_past_never_touches() {
        // Below and beside the disk, moving away and falling away.
        let t = fixed_disk_time(Vec2::new(3.0, -2.0), Vec2::new(1.0, 0.0), G, 1.0);
        assert_eq!(t, None);
    }
}
