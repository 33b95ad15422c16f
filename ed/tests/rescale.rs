//! `Engine::scale_velocities` and `Engine::scale_fluctuations`: kinetic
//! energy (of the fluctuations) scales by the factor squared, the momentum
//! is kept by the second, the run goes on without overlaps (every disk re-predicted), and a
//! factor that is not finite and positive is refused.

mod common;

use ed::{EdError, EdParams, Engine};

#[test]
fn scaling_multiplies_the_energy_and_the_run_goes_on() {
    let mut e = Engine::new(&common::gas(20, 20, 0.6, 9), EdParams::default()).unwrap();
    e.run_until(1.0, &mut ()).unwrap();
    let before = common::energy(&e.snapshot());
    e.scale_velocities(2.0).unwrap();
    let after = common::energy(&e.snapshot());
    // Exact factor 4 up to the sum's round-off (400 terms): 1e-13.
    assert!((after / before - 4.0).abs() < 1e-13, "{}", after / before);
    let collisions = e.stats().pair_collisions;
    e.run_until(2.0, &mut ()).unwrap();
    assert!(e.stats().pair_collisions > collisions + 1_000);
    // Elastic gas: the scaled energy is kept (round-off over ~1e4
    // collisions, 1e-12), and nothing overlaps (1e-9 as in collapse.rs).
    let later = common::energy(&e.snapshot());
    assert!((later / after - 1.0).abs() < 1e-12);
    let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn bad_factors_are_refused() {
    let mut e = Engine::new(&common::gas(4, 4, 0.5, 1), EdParams::default()).unwrap();
    for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            e.scale_velocities(f),
            Err(EdError::Param {
                param: "velocity scale factor",
                ..
            })
        ));
    }
}

#[test]
fn scaling_the_fluctuations_keeps_the_momentum() {
    // Disks falling onto a floor under gravity: a momentum far from zero,
    // so that keeping it means something.
    let mut e = Engine::new(&common::pipe_box(10, 10, 3), EdParams::default()).unwrap();
    e.run_until(0.01, &mut ()).unwrap();
    let s0 = e.snapshot();
    let mass: f64 = s0.mass.iter().sum();
    let p0 = s0
        .vel
        .iter()
        .zip(&s0.mass)
        .fold(scene::Vec2::ZERO, |p, (v, &m)| p + m * *v);
    let u0 = p0 / mass;
    let fluct = |s: &scene::Snapshot, u: scene::Vec2| {
        s.vel
            .iter()
            .zip(&s.mass)
            .map(|(v, &m)| m * (*v - u).length_squared())
            .sum::<f64>()
    };
    let u = e.scale_fluctuations(0.5).unwrap();
    assert!((u - u0).length() <= 1e-15 * (1.0 + u0.length()), "{u} {u0}");
    let s1 = e.snapshot();
    let p1 = s1
        .vel
        .iter()
        .zip(&s1.mass)
        .fold(scene::Vec2::ZERO, |p, (v, &m)| p + m * *v);
    // Momentum to the sum's round-off (100 terms); the fluctuation energy
    // by 0.25 exactly up to the same.
    let scale = s0.vel.iter().map(|v| v.length()).fold(0.0, f64::max) * mass;
    assert!((p1 - p0).length() < 1e-13 * scale, "{p0} {p1}");
    let r = fluct(&s1, u0) / fluct(&s0, u0);
    assert!((r - 0.25).abs() < 1e-12, "{r}");
    assert!(e.scale_fluctuations(f64::NAN).is_err());
    assert!(u0.length() > 1e-3, "the pile moves: {u0}");
    e.run_until(0.02, &mut ()).unwrap();
    let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
}
