//! The checkpoint bytes of a fixed small run are those of a golden file:
//! any change of the engine's arithmetic, of the order of its contacts or
//! of the checkpoint codec shows here as a byte that differs. A layout or
//! module change of the engine must keep this file as it is; a deliberate
//! change of the physics or of the format regenerates it
//! (`DEM_WRITE_GOLDEN=1 cargo test --release -p dem --test checkpoint_golden`,
//! which writes the file and then fails, so that a regenerated golden file
//! is never a passing run) and says why in its commit.
//!
//! The run: 21 disks stacked in a pipe whose left wall is lined with wall
//! disks, between a flat right wall and a floor, frictional, settled for
//! 24 ms (one more disk leaves through the outflow at the first step); the
//! first checkpoint is taken there, the second just after the floor was
//! removed. They hold disk-disk, disk-wall and disk-wall-disk contacts in
//! progress, a disk gone, a wall removed and contact reports not yet
//! delivered.

use dem::{DemParams, Engine};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Disk, Material, Partner, Rect, Scene, Vec2, Wall, WallDisk, GLASS_DENSITY};

/// The golden files, in `tests/golden/`: the settled stack, and the same
/// just after its floor was removed.
const GOLDEN: [&str; 2] = ["lined_pipe_settled.bin", "lined_pipe_floor_removed.bin"];

/// The pipe: rows of 6 and 5 disks (radii 0.45-0.5 mm, random velocities
/// of 0.03 m/s and spins) under gravity tilted towards the left wall, the left wall lined with wall disks of radius
/// 0.25 mm every 0.6 mm, eps 0.7 for quick settling (mu 0.5, beta0 0.5;
/// walls mu 10). The first disk of the bottom row is a smaller one (radius
/// 0.42 mm) whose centre starts below the outflow level (0.44 mm), so it
/// leaves at the first step while every other disk rests above it.
fn lined_pipe() -> Scene {
    let (n, cols, rw, pitch) = (22, 6, 0.25e-3, 0.6e-3);
    let d0 = 1.0e-3;
    let pitch_x = 1.02 * d0;
    let width = rw + cols as f64 * pitch_x + 0.05e-3;
    let height = 6.0 * d0;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, height)));
    s.material = Material::new(0.7, 0.5, 0.5);
    let wall = Material::new(0.7, 10.0, 0.5);
    let left = s.add_wall(Wall::vertical("left", 0.0, true, wall));
    s.add_wall(Wall::vertical("right", width, false, wall));
    s.add_wall(Wall::floor("bottom", 0.0, wall));
    s.outflow_y = Some(0.44e-3);
    // Tilted gravity leans the stack on the lined wall.
    s.gravity = Vec2::new(-2.0, -9.81);
    let mut y = -3e-3;
    while y <= height {
        s.add_wall_disk(WallDisk::new(Vec2::new(0.0, y), rw, left));
        y += pitch;
    }
    s.add_disk(Disk::with_density(
        Vec2::new(rw + 0.51e-3, 0.43e-3),
        0.42e-3,
        GLASS_DENSITY,
    ));
    let mut rng = Pcg64::seed_from_u64(11);
    let mut row = 0;
    while s.disks.len() < n {
        let (count, x0) = if row % 2 == 0 {
            (cols, 0.51e-3)
        } else {
            (cols - 1, 0.51e-3 + 0.5 * pitch_x)
        };
        for c in 0..count {
            if s.disks.len() == n {
                break;
            }
            if row == 0 && c == 0 {
                continue;
            }
            let a = 0.45e-3 + 0.05e-3 * rng.random::<f64>();
            let pos = Vec2::new(
                rw + x0 + c as f64 * pitch_x,
                0.51e-3 + row as f64 * pitch_x * 3f64.sqrt() / 2.0,
            );
            let angle = std::f64::consts::TAU * rng.random::<f64>();
            s.add_disk(
                Disk::with_density(pos, a, GLASS_DENSITY)
                    .with_vel(Vec2::new(angle.cos(), angle.sin()) * 0.03)
                    .with_spin(50.0 * (rng.random::<f64>() - 0.5)),
            );
        }
        row += 1;
    }
    s.validate().expect("the pipe is a valid scene");
    s
}

/// The engine of the run at the moment of its first checkpoint: 24 ms
/// (12000 steps of 2 us), by which the stack rests on the floor and
/// against the walls.
fn settled() -> Engine {
    let params = DemParams {
        t_c: 1e-4,
        ..DemParams::default()
    };
    let mut e = Engine::new(&lined_pipe(), params).expect("valid scene");
    for _ in 0..12_000 {
        e.step(&mut ()).expect("finite");
    }
    e
}

/// Compares `bytes` with golden file `name`, or writes it when
/// `DEM_WRITE_GOLDEN` is set (see the module's header).
fn check(name: &str, bytes: &[u8]) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    if std::env::var_os("DEM_WRITE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, bytes).unwrap();
        return;
    }
    let golden = std::fs::read(&path).expect("the golden checkpoint is committed");
    if let Some(at) = bytes.iter().zip(&golden).position(|(a, b)| a != b) {
        panic!(
            "{name}: the checkpoint differs from the golden one at byte {at} of {} ({} golden)",
            bytes.len(),
            golden.len()
        );
    }
    assert_eq!(bytes.len(), golden.len(), "{name}: the length differs");
    // The golden state resumes, and saves to the same bytes again.
    let back = Engine::from_checkpoint(&dem::Checkpoint::from_bytes(&golden).unwrap())
        .expect("the golden checkpoint resumes");
    assert!(back.checkpoint().unwrap().to_bytes() == golden);
}

#[test]
fn checkpoint_bytes_are_the_golden_ones() {
    let mut e = settled();
    // The state reaches what the golden files are meant to cover.
    assert!(e.stats().exits > 0, "no disk left through the outflow");
    let (mut disk, mut flat, mut lining) = (0, 0, 0);
    for c in e.contacts() {
        match c.partner {
            Partner::Disk(_) => disk += 1,
            // Wall disks are reported as their wall, the lined left one.
            Partner::Wall(0) => lining += 1,
            Partner::Wall(_) => flat += 1,
        }
    }
    assert!(
        disk > 0 && flat > 0 && lining > 0,
        "contacts in progress: {disk} disk-disk, {flat} flat wall, {lining} wall disk"
    );
    check(
        GOLDEN[0],
        &e.checkpoint().expect("spring-dashpot").to_bytes(),
    );
    // Removing the floor ends its contacts; their reports wait in the state
    // for the next step.
    let ended = e.stats().contacts_ended;
    e.remove_wall(2).expect("the floor exists");
    assert!(
        e.stats().contacts_ended > ended,
        "no contact with the floor ended"
    );
    check(
        GOLDEN[1],
        &e.checkpoint().expect("spring-dashpot").to_bytes(),
    );
    assert!(
        std::env::var_os("DEM_WRITE_GOLDEN").is_none(),
        "golden files written; rerun without DEM_WRITE_GOLDEN to compare"
    );
}
