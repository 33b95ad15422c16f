//! `Engine::scale_fluctuations`: the velocities about their mass-weighted
//! mean scale by the factor (their kinetic energy by its square), the total
//! momentum does not change, bad factors and the rapier-native mode are
//! refused.

use dem::{DemError, DemMode, DemParams, Engine};
use scene::{Disk, Material, Rect, Scene, Vec2, Wall, GLASS_DENSITY};

/// A column of disks dropped onto a floor: moving as a whole (a momentum
/// far from zero) and colliding.
fn falling_column() -> Scene {
    let mut sc = Scene::new(Rect::new(Vec2::new(-0.01, 0.0), Vec2::new(0.01, 0.02)));
    sc.add_wall(Wall::floor("bottom", 0.0, Material::ELASTIC_SMOOTH));
    for k in 0..6 {
        let x = if k % 2 == 0 { -0.3e-3 } else { 0.3e-3 };
        sc.add_disk(
            Disk::with_density(
                Vec2::new(x, 1.0e-3 + 1.2e-3 * k as f64),
                0.5e-3,
                GLASS_DENSITY,
            )
            .with_vel(Vec2::new(0.01 * k as f64 - 0.02, -0.05)),
        );
    }
    sc.material = Material::ELASTIC_SMOOTH;
    sc
}

fn momentum(s: &scene::Snapshot) -> Vec2 {
    s.vel
        .iter()
        .zip(&s.mass)
        .fold(Vec2::ZERO, |p, (v, &m)| p + m * *v)
}

#[test]
fn the_fluctuations_scale_and_the_momentum_stays() {
    let mut e = Engine::new(&falling_column(), DemParams::default()).unwrap();
    e.run_until(5e-3, &mut ()).unwrap();
    let s0 = e.snapshot();
    let mass: f64 = s0.mass.iter().sum();
    let p0 = momentum(&s0);
    assert!(p0.length() > 1e-3 * mass * 0.05, "the column moves: {p0}");
    let u = e.scale_fluctuations(2.0).unwrap();
    assert!((u - p0 / mass).length() < 1e-15, "{u}");
    let s1 = e.snapshot();
    // Momentum and the fluctuation energy (factor 4) to the round-off of
    // six terms.
    assert!((momentum(&s1) - p0).length() < 1e-14 * p0.length());
    let fl = |s: &scene::Snapshot| {
        s.vel
            .iter()
            .zip(&s.mass)
            .map(|(v, &m)| m * (*v - u).length_squared())
            .sum::<f64>()
    };
    assert!((fl(&s1) / fl(&s0) - 4.0).abs() < 1e-12);
    // The run goes on.
    e.run_until(6e-3, &mut ()).unwrap();
    for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            e.scale_fluctuations(f),
            Err(DemError::ScaleFactor { .. })
        ));
    }
    let mut native = Engine::new(
        &falling_column(),
        DemParams {
            mode: DemMode::RapierNative,
            ..DemParams::default()
        },
    )
    .unwrap();
    assert!(matches!(
        native.scale_fluctuations(1.5),
        Err(DemError::NoRescale { .. })
    ));
}
