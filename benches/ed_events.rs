//! Event throughput of the event-driven engine (criterion).
//!
//! - `ed::events/gas_phi0.5_n10000` and `ed::collisions/gas_phi0.5_n10000`:
//!   an elastic smooth gas (eps = 1, beta0 = -1) of 10^4 unit disks at
//!   packing fraction 0.5, periodic both ways, no gravity, seeded,
//!   equilibrated (20 collisions per disk) before timing. The same run
//!   measured in events (collisions + cell crossings) and in collisions.
//! - `ed::collisions/gas_phi0.5_n{1024,99856,1000000}`: the same gas at
//!   other sizes (the scaling series), and `ed::collisions/gas_phi0.7_n10000`:
//!   the dense gas.
//! - `ed::events/pipe_n1600_5ms`: the seed paper's pipe (physics.md section
//!   5): 1600 disks from `scene::packing` (width 20.2 d0, d0 = 1 mm,
//!   w0 = 0.2 mm, Fig. 1 materials), the first 5 ms after the bottom is
//!   removed, TC off (the run does not collapse in that time). Each sample
//!   restarts from the same initial state.
//!
//! Quick run: `cargo bench --bench ed_events -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ed::{EdParams, Engine};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::packing::{pipe_packing, PipePacking};
use scene::{Disk, Material, Periodic, Rect, Scene, Vec2, WallRole};

/// Events (or collisions) per benchmark iteration for the gas.
const BATCH: u64 = 100_000;

/// An elastic smooth gas of `side^2` unit-diameter, unit-mass disks on a
/// square lattice at packing fraction `phi`, velocities uniform in
/// [-1, 1]^2 minus their mean.
fn gas(side: usize, phi: f64, seed: u64) -> Scene {
    let r = 0.5;
    let spacing = (std::f64::consts::PI * r * r / phi).sqrt();
    let len = side as f64 * spacing;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(len, len)));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    s.material = Material::ELASTIC_SMOOTH;
    let mut rng = Pcg64::seed_from_u64(seed);
    let vels: Vec<Vec2> = (0..side * side)
        .map(|_| Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
        .collect();
    let mean = vels.iter().copied().sum::<Vec2>() / vels.len() as f64;
    for (k, v) in vels.into_iter().enumerate() {
        let pos = Vec2::new(
            ((k % side) as f64 + 0.5) * spacing,
            ((k / side) as f64 + 0.5) * spacing,
        );
        s.add_disk(Disk::new(pos, r, 1.0).with_vel(v - mean));
    }
    s
}

/// A gas of `side^2` disks at packing fraction `phi`, equilibrated for
/// `equil` collisions per disk.
fn equilibrated(side: usize, phi: f64, equil: u64) -> Engine {
    let n = (side * side) as u64;
    let mut engine = Engine::new(&gas(side, phi, 42), EdParams::default()).expect("valid gas");
    while engine.stats().pair_collisions < equil * n {
        engine.step(&mut ()).expect("elastic gas runs");
    }
    engine
}

/// Prints the event mix of a gas run between two counters.
fn report_mix(name: &str, before: &ed::Stats, after: &ed::Stats) {
    let d = |f: fn(&ed::Stats) -> u64| f(after) - f(before);
    let collisions = d(|s| s.pair_collisions);
    eprintln!(
        "{name}: {} events = {} collisions + {} cell crossings ({:.3} crossings per collision), {} stale ({:.3} per collision)",
        d(|s| s.events),
        collisions,
        d(|s| s.cell_crossings),
        d(|s| s.cell_crossings) as f64 / collisions as f64,
        d(|s| s.stale_events),
        d(|s| s.stale_events) as f64 / collisions as f64,
    );
}

/// One benchmark of [`BATCH`] pair collisions per iteration.
fn bench_collisions(c: &mut Criterion, name: &str, mut engine: Engine, samples: usize) {
    let before = engine.stats();
    let mut group = c.benchmark_group("ed::collisions");
    group.sample_size(samples);
    group.throughput(Throughput::Elements(BATCH));
    group.bench_function(name, |b| {
        b.iter(|| {
            let target = engine.stats().pair_collisions + BATCH;
            while engine.stats().pair_collisions < target {
                engine.step(&mut ()).expect("elastic gas runs");
            }
        })
    });
    group.finish();
    report_mix(name, &before, &engine.stats());
}

fn bench_gas(c: &mut Criterion) {
    let mut engine = equilibrated(100, 0.5, 20);
    let before = engine.stats();
    let mut group = c.benchmark_group("ed::events");
    group.throughput(Throughput::Elements(BATCH));
    group.bench_function("gas_phi0.5_n10000", |b| {
        b.iter(|| {
            for _ in 0..BATCH {
                engine.step(&mut ()).expect("elastic gas runs");
            }
        })
    });
    group.finish();
    report_mix("events gas_phi0.5_n10000", &before, &engine.stats());
    bench_collisions(c, "gas_phi0.5_n10000", engine, 100);
}

/// The scaling series: phi = 0.5 at N = 32^2, 316^2 and 1000^2 (N = 10^4
/// is [`bench_gas`]). The largest is equilibrated for 5 collisions per disk
/// instead of 20 (its set-up would otherwise take longer than the whole
/// rest) and sampled 10 times.
fn bench_scaling(c: &mut Criterion) {
    bench_collisions(c, "gas_phi0.5_n1024", equilibrated(32, 0.5, 20), 100);
    bench_collisions(c, "gas_phi0.5_n99856", equilibrated(316, 0.5, 20), 30);
    bench_collisions(c, "gas_phi0.5_n1000000", equilibrated(1000, 0.5, 5), 10);
}

/// The dense gas: phi = 0.7 (near the liquid-hexatic region), N = 10^4.
fn bench_dense(c: &mut Criterion) {
    bench_collisions(c, "gas_phi0.7_n10000", equilibrated(100, 0.7, 20), 100);
}

fn bench_pipe(c: &mut Criterion) {
    let packing = pipe_packing(&PipePacking::default()).expect("default packing");
    let bottom = packing
        .scene
        .wall_with_role(WallRole::Bottom)
        .expect("the packing has a bottom");
    let mut start = Engine::new(&packing.scene, EdParams::default()).expect("valid pipe");
    start.remove_wall(bottom).expect("bottom exists");
    // One dry run gives the (deterministic) event count of a sample.
    let mut dry = start.clone();
    dry.run_until(5e-3, &mut ()).expect("no collapse in 5 ms");
    let st = dry.stats();
    eprintln!(
        "pipe: {} events in 5 ms = {} pair + {} wall collisions + {} cell crossings, {} stale",
        st.events, st.pair_collisions, st.wall_collisions, st.cell_crossings, st.stale_events
    );

    let mut group = c.benchmark_group("ed::events");
    group.sample_size(10);
    group.throughput(Throughput::Elements(st.events));
    group.bench_function("pipe_n1600_5ms", |b| {
        b.iter(|| {
            let mut e = start.clone();
            e.run_until(5e-3, &mut ()).expect("no collapse in 5 ms");
            e.stats().events
        })
    });
    group.finish();
}

criterion_group!(benches, bench_gas, bench_dense, bench_scaling, bench_pipe);
criterion_main!(benches);
