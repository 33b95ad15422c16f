//! The engine's API contract and its errors: each bad input gives its
//! error with a message that says what was wrong and what was expected.

mod common;

use ed::{EdError, EdParams, Engine};
use scene::{Disk, Material, Periodic, Rect, Scene, Vec2, Wall};

fn one_disk_box() -> Scene {
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(1.0, 1.0)));
    s.add_disk(Disk::new(Vec2::new(0.5, 0.5), 0.05, 0.1));
    s.add_wall(Wall::floor("floor", 0.0, Material::ELASTIC_SMOOTH));
    s
}

#[test]
fn an_empty_scene_has_nothing_to_do() {
    let s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(1.0, 1.0)));
    for queue in [
        ed::QueueKind::BinaryHeap,
        ed::QueueKind::Tournament,
        ed::QueueKind::Calendar,
    ] {
        let mut e = Engine::new(
            &s,
            EdParams {
                queue,
                ..EdParams::default()
            },
        )
        .unwrap();
        assert_eq!(e.step(&mut ()).unwrap(), None);
        e.run_until(2.5, &mut ()).unwrap();
        assert_eq!(e.time(), 2.5);
        assert!(e.snapshot().is_empty() && e.check().is_empty());
        assert_eq!(e.n_active(), 0);
    }
}

#[test]
fn run_until_refuses_the_past_and_non_finite_targets() {
    let mut e = Engine::new(&one_disk_box(), EdParams::default()).unwrap();
    e.run_until(0.5, &mut ()).unwrap();
    let err = e.run_until(0.25, &mut ()).unwrap_err();
    assert!(matches!(err, EdError::TargetTime { .. }));
    assert_eq!(
        err.to_string(),
        "cannot run until t = 0.25 s from t = 0.5 s, expected a finite time not before the current one"
    );
    assert!(matches!(
        e.run_until(f64::NAN, &mut ()),
        Err(EdError::TargetTime { .. })
    ));
}

#[test]
fn bad_wall_index_and_materials_are_errors() {
    let mut e = Engine::new(&one_disk_box(), EdParams::default()).unwrap();
    let err = e.remove_wall(3).unwrap_err();
    assert_eq!(
        err.to_string(),
        "wall index 3 is out of range, expected an index below 1"
    );
    let err = e.set_materials(Material::default(), &[]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "0 wall materials given, expected one per wall (1)"
    );
    let err = e
        .set_materials(Material::new(1.5, 0.5, 0.5), &[Material::FIG1_WALL])
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "disk-disk material: eps = 1.5 is out of range, expected 0 <= eps <= 1"
    );
    let err = e
        .set_materials(Material::default(), &[Material::new(0.9, -1.0, 0.5)])
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "wall 0: mu = -1 is out of range, expected a finite mu >= 0"
    );
    // A good call goes through and changes the next collision.
    e.set_materials(Material::default(), &[Material::new(0.5, 0.0, -1.0)])
        .unwrap();
    let mut rec = ed::Recorder::default();
    // First bounce at 0.303 s (the bounces then collapse, see collapse.rs).
    e.run_until(0.5, &mut rec).unwrap();
    assert_eq!(rec.collisions.len(), 1);
    let c = rec.collisions[0];
    // eps_w = 0.5 keeps 1 - eps^2 = 3/4 of the normal kinetic energy as loss.
    let v = (2.0 * 9.81 * 0.45f64).sqrt();
    let loss = 0.75 * 0.5 * 0.1 * v * v;
    assert!(
        (c.energy_lost - loss).abs() < 1e-12 * loss,
        "{} vs {loss}",
        c.energy_lost
    );
}

#[test]
fn bad_parameters_are_errors() {
    let s = one_disk_box();
    let err = Engine::new(
        &s,
        EdParams {
            t_c: -1.0,
            ..EdParams::default()
        },
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "engine parameter t_c = -1 is out of range, expected a finite t_c >= 0 s"
    );
    let mut p = EdParams::default();
    p.collapse_guard.window_events_per_particle = 0.0;
    assert!(matches!(
        Engine::new(&s, p),
        Err(EdError::Param {
            param: "collapse_guard.window_events_per_particle",
            ..
        })
    ));
    let mut p = EdParams::default();
    p.collapse_guard.max_event_rate_hz = f64::NAN;
    assert!(matches!(
        Engine::new(&s, p),
        Err(EdError::Param {
            param: "collapse_guard.max_event_rate_hz",
            ..
        })
    ));
}

#[test]
fn invalid_scenes_are_refused_with_the_scene_error() {
    let mut s = one_disk_box();
    s.disks[0].mass = 0.0;
    let err = Engine::new(&s, EdParams::default()).unwrap_err();
    assert!(
        matches!(err, EdError::Scene(scene::SceneError::Mass { disk: 0, .. })),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .starts_with("invalid scene: disk 0 has mass"),
        "{err}"
    );
    // An outflow level in a scene periodic in y makes no sense.
    let mut s = common::gas(10, 10, 0.5, 1);
    s.outflow_y = Some(-1.0);
    let err = Engine::new(&s, EdParams::default()).unwrap_err();
    assert!(matches!(err, EdError::OutflowPeriodicY { .. }), "{err:?}");
    let _ = Periodic::default();
}

#[test]
fn unknown_ids_answer_without_panicking() {
    let e = Engine::new(&one_disk_box(), EdParams::default()).unwrap();
    assert_eq!(e.collision_count(99), 0);
    assert_eq!(e.last_collision_time(99), None);
    assert!(!e.is_active(99));
    assert!(e.is_active(0));
}

#[test]
fn snapshot_reports_state_at_the_engine_time() {
    // A disk dropped from rest: at t = 0.2 s (before it lands) the snapshot
    // is the parabola, and taking it twice gives the same thing.
    let mut e = Engine::new(&one_disk_box(), EdParams::default()).unwrap();
    e.run_until(0.2, &mut ()).unwrap();
    let (a, b) = (e.snapshot(), e.snapshot());
    assert_eq!(a, b);
    assert_eq!(a.time, 0.2);
    // Round-off of one parabola evaluation.
    assert!((a.pos[0].y - (0.5 - 0.5 * 9.81 * 0.04)).abs() < 1e-15);
    assert!((a.vel[0].y + 9.81 * 0.2).abs() < 1e-15);
    assert_eq!((a.radius[0], a.mass[0], a.id[0]), (0.05, 0.1, 0));
}

#[test]
fn a_crowded_cell_of_a_very_dilute_scene_is_an_error_not_a_memory_blow_up() {
    // 1000 disks in a 32 x 32 block in a corner of a 10^5 m box: the grid,
    // capped at about 4 N + 4096 cells, has cells some 1100 m wide, so
    // the whole block falls into one cell; its slots may grow to 128
    // (the bound of 64 slots a cell on average plus 2^20 in all, with
    // 8 100 cells), so the 129th disk is refused with the error.
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(1e5, 1e5)));
    for k in 0..1000 {
        let (x, y) = ((k % 32) as f64, (k / 32) as f64);
        s.add_disk(Disk::new(Vec2::new(1.0 + x, 1.0 + y), 0.4, 1.0));
    }
    let err = Engine::new(&s, EdParams::default()).unwrap_err();
    assert!(matches!(err, EdError::CellFull { max: 128, .. }), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains("more than 128 disks") && msg.contains("give it a smaller domain"),
        "{msg}"
    );
}
