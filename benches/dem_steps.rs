//! DEM step throughput: `dem::steps/dense_n1600`, particle-steps per second
//! (throughput in elements = N per step) for 1600 disks in a dense packing
//! under gravity: a pipe 20.2 d0 wide (d0 = 1 mm), resting on its bottom,
//! the seed paper's Fig. 1 materials, default parameters (t_c = 1e-5 s,
//! dt = t_c / 50, Verlet skin 0.2 of the smallest radius).
//!
//! `dem::steps/dense_n1600_detect_every_step` is the same with the skin set
//! to zero, so that rapier's broad and narrow phase run at every step.
//! `dem::steps/pipe_fig1_n1600` is the seed paper's pile from
//! `scene::packing` (polydisperse, 0.03 m/s) on its bottom, and
//! `dem::steps/pipe_fall_n1600` the same pile falling after the bottom was
//! removed (the first milliseconds of the fall, as long as the measurement
//! lasts).
//!
//! Instruction counts: with `DEM_STEPS_COUNT=n` the binary runs no
//! benchmark but `n` steps of the settled `dense_n1600` pile, resumed from
//! the checkpoint file `DEM_STEPS_CHECKPOINT` (written by the first such run
//! after settling), so that `valgrind --tool=callgrind` counts the steps and
//! little else; two counts `n` and `m` give the instructions per step as
//! their difference over `m - n` (docs/performance.md, "Soft-sphere
//! reference").
//!
//! The packing is a seeded triangular array (rows of 20 and 19 disks, lattice
//! spacing d0, radii uniform in [0.499, 0.5] mm so that it is not a perfect
//! crystal), settled for 25000 steps (5 ms, long enough for the disks to close the
//! lattice gaps and rest on each other) before measuring.

use criterion::{criterion_group, BenchmarkId, Criterion, Throughput};
use dem::{DemParams, Engine};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::packing::{pipe_packing, PipePacking};
use scene::{Disk, Material, Rect, Scene, Vec2, Wall, WallRole, GLASS_DENSITY};

/// The dense pipe packing: `n` disks of diameter about `d0` in a pipe
/// `20.2 d0` wide.
fn dense_pipe(n: usize, seed: u64) -> Scene {
    let d0 = 1e-3;
    let width = 20.2 * d0;
    let mut rng = Pcg64::seed_from_u64(seed);
    let rows = n / 39 * 2 + 3;
    let height = rows as f64 * d0;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(width, height)));
    s.material = Material::new(0.98, 0.5, 0.5);
    s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    s.add_wall(Wall::vertical("right", width, false, Material::FIG1_WALL));
    s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
    let dy = d0 * 3f64.sqrt() / 2.0;
    let mut row = 0;
    while s.disks.len() < n {
        let (count, x0) = if row % 2 == 0 {
            (20, 0.6 * d0)
        } else {
            (19, 1.1 * d0)
        };
        for k in 0..count {
            if s.disks.len() == n {
                break;
            }
            let r = d0 / 2.0 * (1.0 - 2e-3 * rng.random::<f64>());
            let pos = Vec2::new(x0 + k as f64 * d0, d0 / 2.0 + row as f64 * dy);
            s.add_disk(Disk::with_density(pos, r, GLASS_DENSITY));
        }
        row += 1;
    }
    s
}

fn steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("dem::steps");
    let n = 1600;
    let scene = dense_pipe(n, 7);
    let mut engine = Engine::new(&scene, DemParams::default()).expect("valid scene");
    for _ in 0..25_000 {
        engine.step(&mut ()).expect("finite state");
    }
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function(BenchmarkId::from_parameter("dense_n1600"), |b| {
        b.iter(|| engine.step(&mut ()).expect("finite state"))
    });
    let st = engine.stats();
    eprintln!(
        "dense_n1600: {} steps, {} detections, {} live contacts",
        st.steps,
        st.detections,
        engine.contacts().count()
    );

    // The same packing with rapier's detection run at every step (no
    // skin): what the Verlet list saves.
    let params = DemParams {
        skin_fraction: 0.0,
        ..DemParams::default()
    };
    let mut every = Engine::new(&scene, params).expect("valid scene");
    for _ in 0..500 {
        every.step(&mut ()).expect("finite state");
    }
    group.bench_function(
        BenchmarkId::from_parameter("dense_n1600_detect_every_step"),
        |b| b.iter(|| every.step(&mut ()).expect("finite state")),
    );

    // The seed paper's pile (scene::packing, Fig. 1 parameters: polydisperse,
    // 0.03 m/s), at rest on its bottom and then falling once it is removed.
    let pile = pipe_packing(&PipePacking::default()).expect("the default pile");
    let mut rest = Engine::new(&pile.scene, DemParams::default()).expect("valid scene");
    for _ in 0..2000 {
        rest.step(&mut ()).expect("finite state");
    }
    group.bench_function(BenchmarkId::from_parameter("pipe_fig1_n1600"), |b| {
        b.iter(|| rest.step(&mut ()).expect("finite state"))
    });
    let mut fall = Engine::new(&pile.scene, DemParams::default()).expect("valid scene");
    let bottom = pile
        .scene
        .wall_with_role(WallRole::Bottom)
        .expect("the pile has a bottom");
    fall.remove_wall(bottom).expect("the bottom exists");
    group.bench_function(BenchmarkId::from_parameter("pipe_fall_n1600"), |b| {
        b.iter(|| fall.step(&mut ()).expect("finite state"))
    });
    group.finish();
    eprintln!(
        "pipe_fall_n1600: fell for {:.2} ms, {} detections, {} live contacts",
        fall.time() * 1e3,
        fall.stats().detections,
        fall.contacts().count()
    );
}

/// `DEM_STEPS_COUNT` steps of the settled dense pile (see the header).
fn count(n: u64) {
    let path = std::env::var("DEM_STEPS_CHECKPOINT").expect("DEM_STEPS_CHECKPOINT names a file");
    let mut engine = match std::fs::read(&path) {
        Ok(bytes) => {
            let cp = dem::Checkpoint::from_bytes(&bytes).expect("a checkpoint written here");
            Engine::from_checkpoint(&cp).expect("a valid checkpoint")
        }
        Err(_) => {
            let mut e = Engine::new(&dense_pipe(1600, 7), DemParams::default()).expect("valid");
            for _ in 0..25_000 {
                e.step(&mut ()).expect("finite state");
            }
            let cp = e.checkpoint().expect("spring-dashpot");
            std::fs::write(&path, cp.to_bytes()).expect("the checkpoint file is writable");
            e
        }
    };
    for _ in 0..n {
        engine.step(&mut ()).expect("finite state");
    }
    eprintln!(
        "{n} steps from the settled pile; {} live contacts",
        engine.contacts().count()
    );
}

criterion_group!(benches, steps);

fn main() {
    match std::env::var("DEM_STEPS_COUNT") {
        Ok(n) => count(n.parse().expect("DEM_STEPS_COUNT is a number of steps")),
        Err(_) => {
            benches();
            Criterion::default().configure_from_args().final_summary();
        }
    }
}
