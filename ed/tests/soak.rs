//! The soak test (`#[ignore]`d, about two minutes): 10^8 events in a dense
//! dissipative gas with the TC model, N = 10^4 disks at packing fraction
//! 0.7, `eps = 0.8`, `mu = 0.5`, `beta0 = 0.4`, periodic, no gravity.
//! Run with `cargo test -p ed --release --test soak -- --ignored --nocapture`.
//!
//! A freely cooling gas loses a fixed fraction of its energy per collision
//! and would underflow long before 10^8 events, so the granular
//! temperature is held by velocity rescaling (`Engine::scale_velocities`,
//! a system event) whenever the kinetic energy has fallen to half its
//! initial value. Sampled every 10^7 events: the largest overlap stays
//! below `1e-9` of the contact distance (round-off is ~1e-15; a missed or
//! mis-timed event grows to order one), every position, velocity and spin
//! is finite, and the resident memory (VmRSS) after the first sample does
//! not grow by more than 4 MiB (the engine allocates nothing per event,
//! `tests/no_alloc.rs`; the margin covers the samples' own transient
//! buffers returned to the allocator).

mod common;

use ed::{EdParams, Engine, Observer};
use scene::Material;
use std::time::Instant;

/// Counts collisions, and those that dissipated (the others were made
/// elastic and smooth by the TC model, or lost nothing).
#[derive(Default)]
struct Dissipation {
    collisions: u64,
    dissipative: u64,
}

impl Observer for Dissipation {
    fn on_collision(&mut self, rec: &scene::CollisionRecord) {
        self.collisions += 1;
        self.dissipative += u64::from(rec.energy_lost > 0.0);
    }
}

/// Resident set size, KiB, from `/proc/self/status` (Linux); `None`
/// elsewhere.
fn vm_rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
#[ignore = "long: 10^8 events, about two minutes"]
fn soak_1e8_events_dense_dissipative_gas_with_tc() {
    const EVENTS: u64 = 100_000_000;
    const SAMPLE: u64 = 10_000_000;
    let mut s = common::gas(100, 100, 0.7, 2026);
    s.material = Material::new(0.8, 0.5, 0.4);
    // t_c: 1e-3 of the initial mean free time (~0.1 in these units:
    // gap ~0.06 diameters at speeds ~0.5), short enough to leave almost
    // every collision dissipative, long enough to stop collapse.
    let params = EdParams {
        t_c: 1e-4,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    let e0 = common::energy(&e.snapshot());
    let start = Instant::now();
    let mut rss0 = None;
    let mut rescales = 0;
    let mut next_sample = SAMPLE;
    let mut last_check = 0;
    let mut obs = Dissipation::default();
    while e.stats().events < EVENTS {
        e.step(&mut obs)
            .unwrap()
            .expect("a periodic gas never runs out of events");
        let events = e.stats().events;
        // The thermostat, every 10^5 events at most.
        if events - last_check >= 100_000 {
            last_check = events;
            let en = common::energy(&e.snapshot());
            if en < 0.5 * e0 {
                e.scale_velocities((e0 / en).sqrt()).unwrap();
                rescales += 1;
            }
        }
        if events >= next_sample {
            next_sample += SAMPLE;
            let snap = e.snapshot();
            let finite = snap.pos.iter().all(|p| p.is_finite())
                && snap.vel.iter().all(|v| v.is_finite())
                && snap.spin.iter().all(|w| w.is_finite());
            assert!(finite, "a non-finite value at {events} events");
            let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
            let rss = vm_rss_kib();
            eprintln!(
                "{:>4.0} M events, t = {:.4e}, {:.1} s: max overlap {worst:.2e} of contact, \
                 energy {:.3} of initial, {rescales} rescalings, {:.3} of collisions dissipative, \
                 VmRSS {} KiB, {:?}",
                events as f64 / 1e6,
                e.time(),
                start.elapsed().as_secs_f64(),
                common::energy(&snap) / e0,
                obs.dissipative as f64 / obs.collisions as f64,
                rss.map_or("?".into(), |r| r.to_string()),
                e.stats()
            );
            assert!(worst < 1e-9, "overlap {worst:e} at {events} events");
            match (rss0, rss) {
                (None, Some(r)) => rss0 = Some(r),
                (Some(r0), Some(r)) => assert!(
                    r <= r0 + 4096,
                    "VmRSS grew from {r0} to {r} KiB by {events} events"
                ),
                _ => {}
            }
        }
    }
    // The run was dissipative, not elastic: it needed the thermostat, and
    // at least 1 % of its collisions dissipated (the rest were within t_c
    // of a partner's previous collision: the TC model at work).
    assert!(rescales > 0 && e.stats().pair_collisions > EVENTS / 2);
    assert!(
        obs.dissipative * 100 > obs.collisions,
        "{} of {}",
        obs.dissipative,
        obs.collisions
    );
}
