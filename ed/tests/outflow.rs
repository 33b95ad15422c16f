//! Outflow: disks whose centre falls below `scene.outflow_y` leave the
//! simulation, are counted in the stats and reported to the observer,
//! never lost silently.

mod common;

use ed::{EdParams, Engine, EventKind, Recorder};
use scene::{Disk, Material, Rect, Scene, Vec2, Wall};

/// An open pipe: side walls, no bottom, outflow 10 mm below the domain.
fn pipe(free_fall: bool) -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.02, 0.05)));
    s.outflow_y = Some(-0.01);
    s.add_wall(Wall::vertical("left", 0.0, true, Material::FIG1_WALL));
    s.add_wall(Wall::vertical("right", 0.02, false, Material::FIG1_WALL));
    let mut k = 0;
    for iy in 0..10 {
        for ix in 0..8 {
            let pos = Vec2::new(0.0015 + ix as f64 * 0.0024, 0.002 + iy as f64 * 0.0024);
            let v = if free_fall {
                Vec2::ZERO
            } else {
                // Seedless but irregular: a deterministic pattern of kicks.
                let a = (k as f64 * 2.399).sin();
                Vec2::new(0.2 * a, 0.2 * (k as f64 * 1.7).cos())
            };
            s.add_disk(Disk::with_density(pos, 0.001, scene::GLASS_DENSITY).with_vel(v));
            k += 1;
        }
    }
    s
}

#[test]
fn free_falling_disks_exit_at_the_analytic_times() {
    let s = pipe(true);
    let mut e = Engine::new(&s, EdParams::default()).unwrap();
    let mut rec = Recorder::default();
    while e.step(&mut rec).unwrap().is_some() {}
    assert_eq!(e.n_active(), 0);
    assert_eq!(e.stats().exits, 80);
    assert!(e.snapshot().is_empty());
    assert_eq!(rec.exits.len(), 80);
    // All start at rest and fall together: no collisions at all, and each
    // leaves when its centre has fallen to the outflow level.
    assert_eq!(e.stats().collisions(), 0);
    for &(id, t) in &rec.exits {
        let drop = s.disks[id].pos.y + 0.01;
        let expect = (2.0 * drop / 9.81).sqrt();
        // A stable quadratic root: ~1e-16 relative.
        assert!(
            (t - expect).abs() < 1e-14,
            "disk {id} left at {t}, expected {expect}"
        );
        assert!(!e.is_active(id));
    }
}

#[test]
fn colliding_disks_all_leave_and_are_all_reported() {
    let s = pipe(false);
    let mut e = Engine::new(
        &s,
        EdParams {
            t_c: 1e-5,
            ..EdParams::default()
        },
    )
    .unwrap();
    let mut rec = Recorder::default();
    let mut outflow_events = 0;
    while let Some(ev) = e.step(&mut rec).unwrap() {
        if ev.kind == EventKind::Outflow {
            outflow_events += 1;
        }
        assert_eq!(e.n_active() as u64 + e.stats().exits, 80);
    }
    assert!(
        e.stats().collisions() > 100,
        "the kicks must make them collide: {:?}",
        e.stats()
    );
    assert_eq!(outflow_events, 80);
    let mut ids: Vec<usize> = rec.exits.iter().map(|x| x.0).collect();
    ids.sort_unstable();
    assert_eq!(
        ids,
        (0..80).collect::<Vec<_>>(),
        "every disk reported exactly once"
    );
}
