//! All queue implementations (the reference heap, the tournament tree,
//! the calendar queue) must give the identical event sequence
//! (times, kinds, partners) on one seed: the order is total (time, then
//! particle index), so any difference is a queue bug.

mod common;

use ed::{EdParams, Engine, Event, Neighbours, QueueKind, Recorder};
use scene::Scene;

fn sequence(
    scene: &Scene,
    params: EdParams,
    queue: QueueKind,
    n: usize,
) -> (Vec<Event>, Recorder, Engine) {
    let mut e = Engine::new(scene, EdParams { queue, ..params }).unwrap();
    let mut rec = Recorder::default();
    let mut events = Vec::with_capacity(n);
    for _ in 0..n {
        match e.step(&mut rec).unwrap() {
            Some(ev) => events.push(ev),
            None => break,
        }
    }
    (events, rec, e)
}

fn assert_same(scene: &Scene, params: EdParams, n: usize) {
    let (ea, ra, a) = sequence(scene, params, QueueKind::BinaryHeap, n);
    assert_eq!(ea.len(), n, "the run must not end early");
    for queue in [QueueKind::Tournament, QueueKind::Calendar] {
        let (eb, rb, b) = sequence(scene, params, queue, n);
        assert_eq!(eb.len(), n);
        for (k, (x, y)) in ea.iter().zip(&eb).enumerate() {
            // Bitwise equality of times: same arithmetic, same order.
            assert!(
                x.time.to_bits() == y.time.to_bits()
                    && x.particle == y.particle
                    && x.kind == y.kind,
                "event {k} differs: heap {x:?}, {queue:?} {y:?}"
            );
        }
        assert_eq!(ra.collisions, rb.collisions);
        assert_eq!(a.stats(), b.stats());
        assert_eq!(a.snapshot(), b.snapshot());
    }
    let st = a.stats();
    let bookkeeping = match a.neighbours() {
        Neighbours::List { .. } => st.shell_exits,
        _ => st.cell_crossings,
    };
    assert!(
        st.pair_collisions > 0 && bookkeeping > 0 && st.stale_events > 0,
        "{st:?}"
    );
}

#[test]
fn identical_sequences_on_a_seeded_gas() {
    assert_same(&common::gas(40, 25, 0.5, 11), EdParams::default(), 200_000);
}

#[test]
fn identical_sequences_on_a_seeded_gas_with_neighbour_lists() {
    let params = EdParams {
        neighbours: Neighbours::List { shell: 0.2 },
        ..EdParams::default()
    };
    assert_same(&common::gas(40, 25, 0.5, 11), params, 200_000);
}

#[test]
fn identical_sequences_on_a_pipe_with_gravity() {
    let scene = common::pipe_box(12, 20, 5);
    // TC on, so this dissipative box under gravity cannot collapse within
    // the 100 000 events (it settles towards the floor meanwhile).
    let params = EdParams {
        t_c: 1e-5,
        ..EdParams::default()
    };
    assert_same(&scene, params, 100_000);
    for neighbours in [Neighbours::CellList, Neighbours::List { shell: 0.1 }] {
        assert_same(
            &scene,
            EdParams {
                neighbours,
                ..params
            },
            100_000,
        );
    }
    let (_, _, e) = sequence(&scene, params, QueueKind::Tournament, 100_000);
    assert!(
        e.stats().wall_collisions > 0,
        "the walls must take part: {:?}",
        e.stats()
    );
}
