//! The engine numbers disks in spatial (Morton) order inside
//! (`EdParams::renumber`); everything the API shows must still speak scene
//! indices. With and without renumbering the same scene gives the same
//! physics with the same arithmetic, so the collision records, events,
//! snapshots and per-disk counters agree exactly (only exactly
//! simultaneous events could be taken in another order).

mod common;

use ed::{EdParams, Engine, Event, EventKind, Neighbours, Recorder};
use scene::{Partner, Scene};

fn run(
    scene: &Scene,
    renumber: bool,
    neighbours: Neighbours,
    n: usize,
) -> (Vec<Event>, Recorder, Engine) {
    let params = EdParams {
        t_c: 1e-5,
        renumber,
        neighbours,
        ..EdParams::default()
    };
    let mut e = Engine::new(scene, params).unwrap();
    let mut rec = Recorder::default();
    let mut events = Vec::with_capacity(n);
    for _ in 0..n {
        events.push(e.step(&mut rec).unwrap().expect("the box keeps going"));
    }
    (events, rec, e)
}

#[test]
fn renumbering_changes_nothing_the_api_shows() {
    let mut scene = common::pipe_box(12, 20, 5);
    scene.outflow_y = Some(-0.002);
    for nb in [Neighbours::CellList, Neighbours::List { shell: 0.2 }] {
        let (ea, ra, a) = run(&scene, false, nb, 50_000);
        let (eb, rb, mut b) = run(&scene, true, nb, 50_000);
        // A pair predicted by both partners for the same instant is taken
        // from the lower engine slot, which renumbering may swap: compare
        // pairs unordered and the records of a swapped pair mirrored.
        let norm = |e: &Event| match e.kind {
            EventKind::Pair { partner } => (
                e.time.to_bits(),
                e.particle.min(partner),
                Some(e.particle.max(partner)),
            ),
            _ => (e.time.to_bits(), e.particle, None),
        };
        assert_eq!(ea.len(), eb.len());
        for (k, (x, y)) in ea.iter().zip(&eb).enumerate() {
            assert!(
                norm(x) == norm(y)
                    && std::mem::discriminant(&x.kind) == std::mem::discriminant(&y.kind),
                "{nb:?}: event {k}: {x:?} vs {y:?}"
            );
        }
        // Records name the lower scene index first: identical.
        assert_eq!(ra.collisions, rb.collisions);
        assert!(ra.collisions.iter().all(|c| match c.partner {
            Partner::Disk(j) => c.i < j,
            Partner::Wall(_) => true,
        }));
        assert_eq!(ra.exits, rb.exits);
        assert_eq!(a.snapshot(), b.snapshot());
        assert_eq!(a.stats(), b.stats());
        for id in 0..scene.disks.len() {
            assert_eq!(a.collision_count(id), b.collision_count(id));
            assert_eq!(a.last_collision_time(id), b.last_collision_time(id));
            assert_eq!(a.is_active(id), b.is_active(id));
        }
        assert_eq!(a.check(), b.check());
        // And through a checkpoint.
        let cp = b.checkpoint();
        let mut c =
            Engine::from_checkpoint(&ed::Checkpoint::from_bytes(&cp.to_bytes()).unwrap()).unwrap();
        b.run_until(b.time() + 1e-3, &mut ()).unwrap();
        c.run_until(c.time() + 1e-3, &mut ()).unwrap();
        assert_eq!(b.snapshot(), c.snapshot());
        assert!(a.stats().pair_collisions > 10_000, "{:?}", a.stats());
    }
}

#[test]
fn renumbered_ids_come_back_in_snapshots_in_scene_order() {
    let scene = common::gas(30, 20, 0.5, 9);
    let e = Engine::new(&scene, EdParams::default()).unwrap();
    let s = e.snapshot();
    assert_eq!(s.id, (0..scene.disks.len()).collect::<Vec<_>>());
    for (k, d) in scene.disks.iter().enumerate() {
        assert_eq!(s.pos[k], d.pos);
        assert_eq!(s.vel[k], d.vel);
    }
    assert_eq!(e.collision_count(scene.disks.len()), 0);
    assert!(!e.is_active(scene.disks.len()));
}
