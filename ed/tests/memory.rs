//! Memory per particle at N = 10^6 (issue 6: at most 300 bytes, peak
//! resident set). `#[ignore]`d (a few seconds and about 0.3 GB): run with
//! `cargo test -p ed --release --test memory -- --ignored --nocapture`.
//!
//! Two figures, both the process's peak resident set (`VmHWM` in
//! `/proc/self/status`, Linux) divided by N, so the test harness and
//! everything else the process holds count too:
//!
//! - **build**: the peak while the scene is made, validated (the scene's
//!   overlap check bins the disks in a hash map of vectors) and the engine
//!   built from it; reported, not asserted (transient, and mostly the
//!   scene crate's: it holds the overall peak);
//! - **run**: the peak over 10^6 collisions after the scene description is
//!   dropped and the peak reset (`5` written to `/proc/self/clear_refs`),
//!   i.e. what a long simulation holds.
//!
//! Both are asserted against the 300 bytes.

mod common;

use ed::{EdParams, Engine, QueueKind};

/// A `/proc/self/status` field in bytes (`None` off Linux).
fn status_bytes(field: &str) -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with(field))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn peak_bytes_per_particle(queue: QueueKind) -> Option<(f64, f64)> {
    let side = 1000;
    let n = side * side;
    let scene = common::gas(side, side, 0.5, 42);
    let mut e = Engine::new(
        &scene,
        EdParams {
            queue,
            ..EdParams::default()
        },
    )
    .unwrap();
    let build = status_bytes("VmHWM:")?;
    drop(scene);
    // Reset the peak to the current resident set (Linux >= 4.0).
    std::fs::write("/proc/self/clear_refs", "5").ok()?;
    while e.stats().pair_collisions < n as u64 {
        e.step(&mut ()).unwrap();
    }
    let run = status_bytes("VmHWM:")?;
    let per = |b: u64| b as f64 / n as f64;
    eprintln!(
        "{queue:?}, N = {n}: peak resident while building {:.1} MB = {:.0} B/particle; \
         over 10^6 collisions {:.1} MB = {:.0} B/particle",
        build as f64 / 1e6,
        per(build),
        run as f64 / 1e6,
        per(run),
    );
    Some((per(build), per(run)))
}

#[test]
#[ignore]
fn gas_n1e6_peak_rss_per_particle() {
    let Some((build, run)) = peak_bytes_per_particle(QueueKind::Tournament) else {
        eprintln!("no /proc/self/status: nothing measured");
        return;
    };
    // The ceiling: 300 bytes per particle of peak resident set.
    assert!(
        build <= 300.0,
        "{build:.0} bytes per particle at N = 10^6 (build)"
    );
    assert!(
        run <= 300.0,
        "{run:.0} bytes per particle at N = 10^6 (run)"
    );
}

/// Resident growth per particle at one N (for the plot in
/// docs/performance.md): the peak over building the engine and running N
/// collisions, minus the resident set before the scene was made, over N.
/// One N per process (the allocator keeps freed memory, so a second run in
/// the same process would reuse it): `MEM_SIDE` from the environment,
/// default 1000 (N = 10^6).
#[test]
#[ignore]
fn resident_growth_per_particle() {
    let side: usize = std::env::var("MEM_SIDE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    let n = side * side;
    let Some(base) = status_bytes("VmRSS:") else {
        eprintln!("no /proc/self/status: nothing measured");
        return;
    };
    let mut e = Engine::new(&common::gas(side, side, 0.5, 42), EdParams::default()).unwrap();
    while e.stats().pair_collisions < n as u64 {
        e.step(&mut ()).unwrap();
    }
    let peak = status_bytes("VmHWM:").unwrap();
    let per = peak.saturating_sub(base) as f64 / n as f64;
    eprintln!("N = {n}: peak resident growth {per:.0} B/particle");
    // The 300 bytes, once N is large enough (>= 10^4) for the
    // 4 KiB pages and the allocator's arenas not to dominate.
    if n >= 10_000 {
        assert!(per <= 300.0, "{per:.0} B/particle at N = {n}");
    }
}
