//! A granular gas of smooth inelastic disks cooling in a periodic box, in
//! the event-driven engine (docs/model.md sections 2 and 3).
//!
//! 400 disks start on a square lattice (area fraction 0.2) with random
//! velocities from a seeded generator. With `eps < 1` every collision takes
//! energy, and a homogeneous gas cools by Haff's law,
//! `T(t) = T0 / (1 + t / t0)^2`: `sqrt(T0 / T)` grows linearly in time,
//! which the printed last column shows. (The `cooling` scenario of
//! `compare` measures this against mean-field theory and the DEM.)
//!
//! ```sh
//! cargo run --release --example cooling_gas
//! ```

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Rect, Scene, Vec2};
use std::f64::consts::{PI, TAU};

/// The granular temperature `<m v^2> / 2` per disk (2 degrees of freedom), J/m.
fn temperature(s: &scene::Snapshot) -> f64 {
    let e: f64 = (0..s.len())
        .map(|k| 0.5 * s.mass[k] * s.vel[k].length_squared())
        .sum();
    e / s.len() as f64
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (side, a, phi) = (20usize, 0.5e-3, 0.2);
    let n = side * side;
    let box_len = (n as f64 * PI * a * a / phi).sqrt();
    let mut scene = Scene::new(Rect::new(Vec2::ZERO, Vec2::splat(box_len)));
    scene.periodic.x = true;
    scene.periodic.y = true;
    scene.gravity = Vec2::ZERO;
    // Smooth (mu = 0): only the normal restitution dissipates.
    scene.material = Material::new(0.9, 0.0, -1.0);
    let mut rng = Pcg64::seed_from_u64(7);
    let spacing = box_len / side as f64;
    let mut vel: Vec<Vec2> = (0..n)
        .map(|_| Vec2::from_angle(TAU * rng.random::<f64>()))
        .collect();
    let mean = vel.iter().copied().sum::<Vec2>() / n as f64;
    for v in &mut vel {
        *v -= mean; // no net momentum
    }
    for (k, v) in vel.into_iter().enumerate() {
        let p = Vec2::new((k % side) as f64 + 0.5, (k / side) as f64 + 0.5) * spacing;
        scene.add_disk(Disk::with_density(p, a, 2500.0).with_vel(v));
    }

    let mut engine = ed::Engine::new(&scene, ed::EdParams::default())?;
    let t0 = temperature(&engine.snapshot());
    println!("   t (ms)     T/T0   collisions/disk   sqrt(T0/T)");
    for k in 0..=10 {
        let t = 2e-3 * k as f64;
        engine.run_until(t, &mut ())?;
        let temp = temperature(&engine.snapshot());
        println!(
            "{:9.1} {:8.4} {:17.2} {:12.4}",
            t * 1e3,
            temp / t0,
            2.0 * engine.stats().pair_collisions as f64 / n as f64,
            (t0 / temp).sqrt()
        );
    }
    Ok(())
}
