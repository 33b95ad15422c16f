//! Throughput probes (`#[ignore]`d; for profiling, e.g. under `perf`):
//! run with `cargo test -p ed --release --test throughput -- --ignored --nocapture`.

mod common;

use ed::{EdParams, Engine, QueueKind};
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
        "{queue:?}, N = {n}, phi = {}: {:.3} M collisions/s, {:.3} M events/s (wall clock); \
         {:.3} M collisions/s (CPU time); stale per collision {:.3}, crossings per collision {:.3}",
        phi(),
        coll / dt / 1e6,
        ev / dt / 1e6,
        cpu.map_or(f64::NAN, |c| coll / c / 1e6),
        (after.stale_events - before.stale_events) as f64 / coll,
        (after.cell_crossings - before.cell_crossings) as f64 / coll,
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
