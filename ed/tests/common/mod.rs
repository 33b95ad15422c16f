//! Seeded fixtures shared by the integration tests.
#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Periodic, Rect, Scene, Vec2, Wall, WallDisk};

/// An elastic smooth gas of `nx * ny` unit-diameter disks of unit mass on a
/// square lattice at packing fraction `phi` (<= pi/4), periodic both ways,
/// no gravity, velocities uniform in [-1, 1]^2 minus their mean.
pub fn gas(nx: usize, ny: usize, phi: f64, seed: u64) -> Scene {
    let r = 0.5;
    let spacing = (std::f64::consts::PI * r * r / phi).sqrt();
    let mut s = Scene::new(Rect::new(
        Vec2::ZERO,
        Vec2::new(nx as f64 * spacing, ny as f64 * spacing),
    ));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    s.material = Material::ELASTIC_SMOOTH;
    let mut rng = Pcg64::seed_from_u64(seed);
    let mut vels = Vec::new();
    for _ in 0..nx * ny {
        vels.push(Vec2::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ));
    }
    let mean = vels.iter().copied().sum::<Vec2>() / vels.len() as f64;
    for (k, v) in vels.into_iter().enumerate() {
        let (ix, iy) = (k % nx, k / nx);
        let pos = Vec2::new((ix as f64 + 0.5) * spacing, (iy as f64 + 0.5) * spacing);
        s.add_disk(Disk::new(pos, r, 1.0).with_vel(v - mean));
    }
    s
}

/// A small pipe-like box with gravity: side walls at x = 0 and x = width, a
/// floor at y = 0, polydisperse disks (diameters in [0.8, 1.2] mm) on a
/// lattice with random velocities and spins, dissipative rough material.
pub fn pipe_box(nx: usize, ny: usize, seed: u64) -> Scene {
    let d0 = 1e-3;
    let spacing = 1.3 * d0;
    let width = nx as f64 * spacing;
    let height = ny as f64 * spacing;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, 2.0 * height)));
    s.material = Material::new(0.9, 0.5, 0.4);
    s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    s.add_wall(Wall::vertical("right", width, false, Material::FIG1_WALL));
    s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    let mut rng = Pcg64::seed_from_u64(seed);
    for iy in 0..ny {
        for ix in 0..nx {
            let pos = Vec2::new((ix as f64 + 0.5) * spacing, (iy as f64 + 0.5) * spacing);
            let radius = 0.5 * d0 * rng.random_range(0.8..1.2);
            let v = Vec2::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
            let spin = rng.random_range(-50.0..50.0);
            s.add_disk(
                Disk::with_density(pos, radius, scene::GLASS_DENSITY)
                    .with_vel(v)
                    .with_spin(spin),
            );
        }
    }
    s
}

/// Total kinetic energy (translation and rotation) of a snapshot, J.
pub fn energy(s: &scene::Snapshot) -> f64 {
    (0..s.len())
        .map(|k| {
            0.5 * s.mass[k] * s.vel[k].length_squared()
                + 0.5
                    * scene::Q_DISK
                    * s.mass[k]
                    * s.radius[k]
                    * s.radius[k]
                    * s.spin[k]
                    * s.spin[k]
        })
        .sum()
}

/// Total linear momentum of a snapshot, kg m/s.
pub fn momentum(s: &scene::Snapshot) -> Vec2 {
    (0..s.len()).map(|k| s.mass[k] * s.vel[k]).sum()
}

/// A pipe of `nx` columns lined on both sides and at the bottom with
/// touching wall disks of radius 0.5 mm centred on the flat walls, filled
/// with polydisperse glass disks (diameters in [0.8, 1.2] mm) clear of the
/// rows, dissipative and rough, with the paper's rough wall material.
pub fn lined_pipe(nx: usize, ny: usize, seed: u64) -> Scene {
    let b = 0.5e-3;
    let spacing = 1.3e-3;
    let x0 = b + 0.6e-3 + 0.05e-3;
    let width = 2.0 * x0 + (nx - 1) as f64 * spacing;
    let height = ny as f64 * spacing + 2.0 * x0;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, 2.0 * height)));
    s.material = Material::new(0.8, 0.5, 0.4);
    let left = s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    let right = s.add_wall(Wall::vertical("right", width, false, Material::FIG1_WALL));
    let floor = s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    let rows = (2.0 * height / (2.0 * b)).ceil() as usize;
    for k in 0..rows {
        let y = (k as f64 + 0.5) * 2.0 * b;
        s.add_wall_disk(WallDisk::new(Vec2::new(0.0, y), b, left));
        s.add_wall_disk(WallDisk::new(Vec2::new(width, y), b, right));
    }
    let cols = (width / (2.0 * b)).ceil() as usize;
    for k in 0..=cols {
        let x = k as f64 * width / cols as f64;
        s.add_wall_disk(WallDisk::new(Vec2::new(x, 0.0), b, floor));
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    for iy in 0..ny {
        for ix in 0..nx {
            let pos = Vec2::new(x0 + ix as f64 * spacing, x0 + iy as f64 * spacing);
            let radius = 0.5e-3 * rng.random_range(0.8..1.2);
            let v = Vec2::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
            s.add_disk(
                Disk::with_density(pos, radius, scene::GLASS_DENSITY)
                    .with_vel(v)
                    .with_spin(rng.random_range(-50.0..50.0)),
            );
        }
    }
    s
}
