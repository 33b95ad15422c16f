//! The contact time of a disk under gravity with an immobile disk (the
//! quartic of `ed::predict::fixed_disk_time`) against a dense-sampling
//! oracle on seeded random cases, and against parry2d-f64's time of impact
//! (`query::cast_shapes`, two balls, one at rest) without gravity and with
//! a vanishing one.

use ed::predict::fixed_disk_time;
use parry2d_f64::query::{cast_shapes, ShapeCastOptions};
use parry2d_f64::shape::Ball;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Pose, Vec2};

fn gap2(d: Vec2, v: Vec2, g: Vec2, s: f64, t: f64) -> f64 {
    (d + v * t + 0.5 * g * (t * t)).length_squared() - s * s
}

#[test]
fn quartic_root_agrees_with_dense_sampling() {
    let mut rng = Pcg64::seed_from_u64(77);
    let (mut hits, mut misses, mut bounces) = (0, 0, 0);
    // Horizon of the oracle, and its samples: contacts within 4 s of flight
    // at speeds below 3 and gravity below 20 cover every shape of the
    // quartic (approach, fall-back, grazing dips).
    const T: f64 = 4.0;
    const M: usize = 8_000;
    for case in 0..3_000 {
        let s = rng.random_range(0.3..2.0);
        let d = loop {
            let d = Vec2::new(rng.random_range(-6.0..6.0), rng.random_range(-6.0..6.0));
            if d.length() > s * 1.000_001 {
                break d;
            }
        };
        let v = Vec2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let g = rng.random_range(0.1..20.0) * Vec2::new(ang.cos(), ang.sin());
        let ours = fixed_disk_time(d, v, g, s);
        // A sample counts as touching only if clearly inside (1e-9 of s^2),
        // so round-off at a grazing touch does not make the oracle flip.
        let tol = 1e-9 * s * s;
        let first = (0..=M)
            .map(|k| k as f64 * T / M as f64)
            .find(|&t| gap2(d, v, g, s, t) < -tol);
        match ours {
            Some(t) => {
                // The root is a contact: | |p(t)| - s | at round-off (1e-12
                // of the scale |d| + s, several ulps of the gap's terms).
                let p = d + v * t + 0.5 * g * (t * t);
                let miss = (p.length() - s).abs();
                assert!(
                    miss < 1e-12 * (d.length() + s),
                    "case {case}: residual {miss:e} at t = {t}"
                );
                // No earlier sample was clearly inside: not late.
                let dt = T / M as f64;
                let late = (0..=M)
                    .map(|k| k as f64 * dt)
                    .take_while(|&u| u < t)
                    .any(|u| gap2(d, v, g, s, u) < -tol);
                assert!(!late, "case {case}: root {t} after a sampled contact");
                if let Some(f) = first {
                    // Not early either: the sampled crossing comes at most
                    // one sample after the root.
                    assert!(t <= f, "case {case}: root {t} after sampled {f}");
                }
                if d.dot(v) > 0.0 {
                    bounces += 1;
                }
                hits += 1;
            }
            None => {
                assert!(
                    first.is_none(),
                    "case {case}: missed the contact sampled at {first:?} (d {d}, v {v}, g {g}, s {s})"
                );
                misses += 1;
            }
        }
    }
    // Both outcomes, and contacts of disks moving away at first (they fall
    // back), must occur, or the cases do not exercise the solver.
    assert!(
        hits > 300 && misses > 300 && bounces > 50,
        "{hits} {misses} {bounces}"
    );
}

#[test]
fn just_after_a_collision_the_next_contact_is_the_fall_back() {
    // A disk on top of a fixed disk, leaving at the contact distance (as
    // after a bounce) with a random upward velocity: the contact at t = 0
    // is the one just done; the next is where it falls back, if it does.
    let mut rng = Pcg64::seed_from_u64(8);
    let g = Vec2::new(0.0, -9.81);
    for case in 0..2_000 {
        let s = rng.random_range(0.5..2.0);
        let ang: f64 = rng.random_range(0.3..(std::f64::consts::PI - 0.3));
        let n = Vec2::new(ang.cos(), ang.sin());
        // Round-off either side of contact.
        let d = n * s * (1.0 + rng.random_range(-2e-16..2e-16));
        let vn = rng.random_range(0.01..2.0);
        let vt = rng.random_range(-2.0..2.0);
        let v = vn * n + vt * Vec2::new(-n.y, n.x);
        if let Some(t) = fixed_disk_time(d, v, g, s) {
            // Not the contact just processed: it comes back after a flight
            // of at least the time to reverse the normal speed against the
            // normal component of g ... which is >= 2 vn / g in the limit;
            // 1e-6 s is orders below it and far above round-off.
            assert!(t > 1e-6, "case {case}: immediate re-collision at {t}");
            let p = d + v * t + 0.5 * g * (t * t);
            assert!(((p.length() - s) / s).abs() < 1e-12, "case {case}");
        }
    }
}

#[test]
fn without_gravity_it_agrees_with_parry_time_of_impact() {
    let mut rng = Pcg64::seed_from_u64(2025);
    let mut hits = 0;
    for case in 0..20_000 {
        let (ra, rb) = (rng.random_range(0.1..2.0), rng.random_range(0.1..2.0));
        let pa = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let pb = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let va = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let (d, s) = (pa - pb, ra + rb);
        if d.length() <= s {
            continue; // parry reports 0 for any overlap
        }
        let b = d.dot(va);
        let disc = b * b - va.length_squared() * (d.length_squared() - s * s);
        if b < 0.0 && disc.abs() < 1e-6 * b * b {
            continue; // grazing: ill-conditioned for any formula
        }
        let theirs = cast_shapes(
            &Pose::from_translation(pa),
            va,
            &Ball::new(ra),
            &Pose::from_translation(pb),
            Vec2::ZERO,
            &Ball::new(rb),
            ShapeCastOptions::default(),
        )
        .unwrap()
        .map(|hit| hit.time_of_impact);
        let scale = d.length() / va.length();
        for g in [Vec2::ZERO, Vec2::new(3e-13, -1e-12)] {
            let ours = fixed_disk_time(d, va, g, s);
            match (ours, theirs) {
                (None, None) => {}
                (Some(t), Some(u)) => {
                    // 1e-10 of the crossing time (parry's textbook root
                    // amplified by at most 1e3 off grazing, as in
                    // parry_toi.rs), plus, with the vanishing gravity, the
                    // shift its displacement |g| u^2 / 2 causes at the
                    // contact's normal speed sqrt(disc) / s (twice, for
                    // margin).
                    let shift = g.length() * u * u / 2.0 * s / disc.sqrt();
                    assert!(
                        (t - u).abs() < 1e-10 * scale + 2.0 * shift,
                        "case {case}, g {g}: ours {t} parry {u}"
                    );
                    hits += 1;
                }
                // With the vanishing gravity a miss eventually falls back
                // onto the disk, after ~sqrt(|d| / g) ~ 1e6 s: far later
                // than any parry contact.
                (Some(t), None) if g != Vec2::ZERO => assert!(t > 1e4, "case {case}: {t}"),
                other => panic!("case {case}, g {g}: {other:?}"),
            }
        }
    }
    // Two gravities per case, about a quarter of the cases hit.
    assert!(hits > 3_000, "{hits}");
}
