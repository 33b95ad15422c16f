//! Throughput probes (`#[ignore]`d; for profiling, e.g. under `perf`):
//! run with `cargo test -p ed --release --test throughput -- --ignored --nocapture`.

mod common;

use ed::{EdParams, Engine, Neighbours, QueueKind};
use std::time::Instant;

/// Side of the square lattice: `GAS_SIDE` from the environment, default 100
/// (N = 10^4).
fn side() -> usize {
    std::env::var("GAS_SIDE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100)
}

/// Packing fraction: `GAS_PHI` from the environment, default 0.5.
fn phi() -> f64 {
    std::env::var("GAS_PHI")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.5)
}

/// CPU time this thread has run, s (`/proc/thread-self/schedstat`, Linux;
/// `None` elsewhere). On a shared machine it is steadier than wall clock.
fn cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// The neighbour search: `GAS_NEIGHBOURS` = `cells` for the cell list or a
/// shell half-width in diameters (e.g. `0.1`) for neighbour lists; default
/// the engine's default.
fn neighbours() -> Neighbours {
    match std::env::var("GAS_NEIGHBOURS").ok().as_deref() {
        Some("cells") => Neighbours::CellList,
        Some(x) => Neighbours::List {
            shell: x.parse().expect("GAS_NEIGHBOURS: `cells` or a shell width"),
        },
        None => Neighbours::default(),
    }
}

/// Collisions timed: `GAS_COLLISIONS` from the environment, default 5e6.
fn measured() -> u64 {
    std::env::var("GAS_COLLISIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5_000_000)
}

fn gas_probe(queue: QueueKind) {
    let side = side();
    let n = (side * side) as u64;
    let mut e = Engine::new(
        &common::gas(side, side, phi(), 42),
        EdParams {
            queue,
            neighbours: neighbours(),
            // `GAS_RENUMBER=0`: the engine keeps the scene's numbering.
            renumber: std::env::var("GAS_RENUMBER").ok().as_deref() != Some("0"),
            ..EdParams::default()
        },
    )
    .unwrap();
    let equil: u64 = std::env::var("GAS_EQUIL")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    while e.stats().pair_collisions < equil * n {
        e.step(&mut ()).unwrap();
    }
    let before = e.stats();
    let target = before.pair_collisions + measured();
    let start = Instant::now();
    let cpu0 = cpu_s();
    while e.stats().pair_collisions < target {
        e.step(&mut ()).unwrap();
    }
    let dt = start.elapsed().as_secs_f64();
    let cpu = cpu_s().zip(cpu0).map(|(b, a)| b - a);
    let after = e.stats();
    let coll = (after.pair_collisions - before.pair_collisions) as f64;
    let ev = (after.events - before.events) as f64;
    eprintln!(
        "{queue:?}, {:?}, N = {n}, phi = {}: {:.3} M collisions/s, {:.3} M events/s (wall clock); \
         {:.3} M collisions/s (CPU time); stale per collision {:.3}, crossings per collision {:.3}, \
         shell exits per collision {:.3}",
        neighbours(),
        phi(),
        coll / dt / 1e6,
        ev / dt / 1e6,
        cpu.map_or(f64::NAN, |c| coll / c / 1e6),
        (after.stale_events - before.stale_events) as f64 / coll,
        (after.cell_crossings - before.cell_crossings) as f64 / coll,
        (after.shell_exits - before.shell_exits) as f64 / coll,
    );
    // The run did what it claims.
    assert!(coll >= measured() as f64);
}

#[test]
#[ignore]
fn gas_n10000_tournament() {
    gas_probe(QueueKind::Tournament);
}

#[test]
#[ignore]
fn gas_n10000_calendar() {
    gas_probe(QueueKind::Calendar);
}

#[test]
#[ignore]
fn gas_n10000_heap() {
    gas_probe(QueueKind::BinaryHeap);
}

/// The seed paper's pipe (as `benches/ed_events.rs`): 1600 disks from
/// `scene::packing`, bottom removed at t = 0, the first 5 ms with TC off,
/// with the neighbour search of `GAS_NEIGHBOURS`; best CPU time of three
/// runs from the same start.
#[test]
#[ignore]
fn pipe_n1600_5ms() {
    use scene::packing::{pipe_packing, PipePacking};
    let packing = pipe_packing(&PipePacking::default()).unwrap();
    let bottom = packing
        .scene
        .wall_with_role(scene::WallRole::Bottom)
        .unwrap();
    let params = EdParams {
        neighbours: neighbours(),
        ..EdParams::default()
    };
    let mut start = Engine::new(&packing.scene, params).unwrap();
    start.remove_wall(bottom).unwrap();
    let mut best = f64::INFINITY;
    let mut stats = start.stats();
    for _ in 0..3 {
        let mut e = start.clone();
        let cpu0 = cpu_s();
        e.run_until(5e-3, &mut ()).unwrap();
        let cpu = cpu_s().zip(cpu0).map_or(f64::NAN, |(b, a)| b - a);
        best = best.min(cpu);
        stats = e.stats();
    }
    eprintln!(
        "pipe, {:?}: {:.3} s CPU per run, {:.3} M events/s; {stats:?}",
        neighbours(),
        best,
        stats.events as f64 / best / 1e6
    );
    // The run did what it claims: the pile falls and collides.
    assert!(stats.pair_collisions > 100_000, "{stats:?}");
}
