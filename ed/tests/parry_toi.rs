//! Pair contact times from `ed::predict::pair_time` against parry2d-f64's
//! time-of-impact query (`query::cast_shapes` with two balls), the shared
//! geometry used as the oracle, on seeded random pairs.

use parry2d_f64::query::{cast_shapes, ShapeCastOptions};
use parry2d_f64::shape::Ball;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Pose, Vec2};

#[test]
fn pair_times_agree_with_parry_time_of_impact() {
    let mut rng = Pcg64::seed_from_u64(2024);
    let (mut hits, mut misses, mut grazing) = (0, 0, 0);
    for _ in 0..50_000 {
        let (ra, rb) = (rng.random_range(0.1..2.0), rng.random_range(0.1..2.0));
        let pa = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let pb = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let va = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let vb = Vec2::new(rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
        let (dr, dv, s) = (pa - pb, va - vb, ra + rb);
        if dr.length() <= s {
            continue; // parry reports time 0 for any overlap; covered in unit tests
        }
        let b = dr.dot(dv);
        let disc = b * b - dv.length_squared() * (dr.length_squared() - s * s);
        if b < 0.0 && disc.abs() < 1e-6 * b * b {
            // Grazing: the contact time is ill-conditioned for any formula
            // (it moves by ~sqrt of the round-off); skip.
            grazing += 1;
            continue;
        }
        let ours = ed::predict::pair_time(dr, dv, s);
        let theirs = cast_shapes(
            &Pose::from_translation(pa),
            va,
            &Ball::new(ra),
            &Pose::from_translation(pb),
            vb,
            &Ball::new(rb),
            ShapeCastOptions::default(),
        )
        .unwrap()
        .map(|hit| hit.time_of_impact);
        match (ours, theirs) {
            (None, None) => misses += 1,
            (Some(t), Some(u)) => {
                hits += 1;
                // Tolerance: 1e-10 of the time to cross the separation,
                // |dr| / |dv|. parry uses the textbook root, whose error is
                // an ulp of that time scale amplified by at most
                // |b| / sqrt(disc) <= 1e3 for non-grazing pairs.
                let scale = dr.length() / dv.length();
                assert!(
                    (t - u).abs() < 1e-10 * scale,
                    "ours {t} parry {u} scale {scale}"
                );
                // Our root lands on contact: | |dr + dv t| - s | tiny.
                let miss = ((dr + dv * t).length() - s).abs();
                assert!(miss < 1e-12 * s.max(dr.length()), "residual {miss:e}");
            }
            (o, p) => panic!("disagree: ours {o:?}, parry {p:?}, dr {dr:?} dv {dv:?} s {s}"),
        }
    }
    eprintln!("{hits} hits, {misses} misses, {grazing} grazing skipped");
    // The sample must exercise both outcomes (in this box about one pair in
    // seven collides) and skip only a sliver as grazing.
    assert!(
        hits > 4_000 && misses > 4_000 && grazing < 100,
        "{hits} {misses} {grazing}"
    );
}
