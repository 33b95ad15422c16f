//! The collapse guard: a dense dissipative system with `t_c = 0` must stop
//! with `InelasticCollapse` (in bounded wall time) instead of hanging; the
//! same system with the TC model on (`t_c > 0`) runs.
//!
//! The system: 240 polydisperse millimetre disks in a box with a floor,
//! under gravity, strongly dissipative (eps = 0.5). They settle within a
//! few tens of milliseconds; hard disks resting on a floor or on each other
//! collide infinitely often in finite time (McNamara and Young), unless the
//! TC model makes collisions following each other within `t_c` elastic.

mod common;

use ed::{EdError, EdParams, Engine};
use std::time::Instant;

fn settling_box() -> scene::Scene {
    let mut scene = common::pipe_box(12, 20, 3);
    scene.material = scene::Material::new(0.5, 0.5, 0.4);
    scene
}

#[test]
fn dissipative_pile_without_tc_stops_with_inelastic_collapse() {
    let mut e = Engine::new(&settling_box(), EdParams::default()).unwrap();
    let start = Instant::now();
    let err = e.run_until(1.0, &mut ()).unwrap_err();
    eprintln!("stopped after {:?}: {err}", start.elapsed());
    let EdError::InelasticCollapse {
        time,
        rate_hz,
        max_rate_hz,
        events,
        ..
    } = err
    else {
        panic!("expected InelasticCollapse, got {err:?}");
    };
    assert!(rate_hz > max_rate_hz);
    assert!(time > 0.0 && time < 1.0);
    // Bounded work: the guard looks at windows of 50 events per particle
    // (12 000 events here); a collapse drives the rate past the ceiling
    // within a window or two of starting, so the whole run is a few hundred
    // thousand events at most, whatever the wall clock.
    assert_eq!(events, 12_000);
    assert!(
        e.stats().events + e.stats().stale_events < 500_000,
        "{:?}",
        e.stats()
    );
    let msg = err.to_string();
    assert!(
        msg.contains("inelastic collapse") && msg.contains("t_c"),
        "{msg}"
    );
}

#[test]
fn the_same_pile_with_tc_runs() {
    let params = EdParams {
        t_c: 1e-3,
        ..EdParams::default()
    };
    let mut e = Engine::new(&settling_box(), params).unwrap();
    e.run_until(0.3, &mut ()).unwrap();
    assert_eq!(e.time(), 0.3);
    // It did settle through many collisions, and nothing overlaps (1e-9 of
    // the contact distance: round-off is ~1e-15, a missed event is ~1).
    assert!(e.stats().collisions() > 10_000, "{:?}", e.stats());
    let worst = e.check().iter().map(|o| o.relative()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "overlap {worst:e}");
}

#[test]
fn a_bouncing_ball_collapses_at_the_closed_form_time() {
    // A disk dropped from rest onto a floor with restitution e bounces
    // infinitely often before t_inf = t1 (1 + e) / (1 - e), t1 the first
    // fall time (a geometric series of flight times 2 t1 e^k). The guard
    // must stop it there, not hang, and not before.
    let (h, a, e) = (0.5, 0.05, 0.5);
    let mut s = scene::Scene::new(scene::Rect::new(
        scene::Vec2::ZERO,
        scene::Vec2::new(1.0, 1.0),
    ));
    s.add_disk(scene::Disk::new(scene::Vec2::new(0.5, h), a, 0.1));
    s.add_wall(scene::Wall::floor(
        "floor",
        0.0,
        scene::Material::new(e, 0.0, -1.0),
    ));
    let mut engine = Engine::new(&s, EdParams::default()).unwrap();
    let err = engine.run_until(2.0, &mut ()).unwrap_err();
    let EdError::InelasticCollapse { time, .. } = err else {
        panic!("expected InelasticCollapse, got {err:?}");
    };
    let t1 = (2.0 * (h - a) / 9.81).sqrt();
    let t_inf = t1 * (1.0 + e) / (1.0 - e);
    // The guard fires once 64 bounces fit in a window too short for the
    // rate ceiling (1e9 Hz): by then the remaining flight time is below
    // 64 ns, far below this 1e-6 relative tolerance (~1 microsecond).
    assert!(
        (time - t_inf).abs() < 1e-6 * t_inf,
        "stopped at {time}, t_inf = {t_inf}"
    );
    // ... and not past it, up to the round-off of ~50 bounce times.
    assert!(
        time <= t_inf * (1.0 + 1e-12),
        "stopped at {time} > t_inf = {t_inf}"
    );
}

#[test]
fn a_low_ceiling_fires_and_a_disabled_guard_does_not() {
    // A ceiling below the gas's natural rate (a few events per particle
    // per unit time) fires; switched off, the same run completes.
    let mut params = EdParams::default();
    params.collapse_guard.max_event_rate_hz = 1.0; // absurdly low ceiling
    let mut e = Engine::new(&common::gas(10, 10, 0.5, 1), params).unwrap();
    assert!(matches!(
        e.run_until(100.0, &mut ()),
        Err(EdError::InelasticCollapse { .. })
    ));
    params.collapse_guard.enabled = false;
    let mut e = Engine::new(&common::gas(10, 10, 0.5, 1), params).unwrap();
    e.run_until(100.0, &mut ()).unwrap();
}
