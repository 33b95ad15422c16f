//! `Engine::scale_velocities`: kinetic energy scales by the factor squared,
//! the run goes on without overlaps (every disk re-predicted), and a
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
