//! Checkpoints are exact: run to `t1`, checkpoint, go through bytes,
//! resume, run to `t2`, and every bit (positions, velocities, spins, stats,
//! collision counts, the collision records an observer sees after `t1`)
//! equals an uninterrupted run's; whichever queue implementation the
//! resumed engine runs on. Bad bytes are an error, never a panic.

mod common;

use ed::{Checkpoint, EdError, EdParams, Engine, Neighbours, QueueKind, Recorder};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::{Material, Scene, Snapshot};

/// The pipe: gravity, the TC model, the bottom removed and dissipation
/// switched on at t = 0, an outflow below the pipe.
fn pipe() -> (Scene, Engine) {
    pipe_with(Neighbours::Auto)
}

/// [`pipe`] with a given neighbour search.
fn pipe_with(neighbours: Neighbours) -> (Scene, Engine) {
    let mut s = common::pipe_box(10, 12, 7);
    s.outflow_y = Some(-0.005);
    let params = EdParams {
        t_c: 1e-5,
        neighbours,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    let bottom = s.walls.iter().position(|w| w.name == "bottom").unwrap();
    e.remove_wall(bottom).unwrap();
    e.set_materials(
        Material::new(0.9, 0.5, 0.4),
        &[
            Material::FIG1_WALL,
            Material::new(0.95, 10.0, 0.5),
            Material::FIG1_WALL,
        ],
    )
    .unwrap();
    (s, e)
}

/// A dense dissipative periodic gas with the TC model, no gravity.
fn gas() -> Engine {
    gas_with(Neighbours::Auto)
}

/// [`gas`] with a given neighbour search.
fn gas_with(neighbours: Neighbours) -> Engine {
    let mut s = common::gas(30, 30, 0.6, 3);
    s.material = Material::new(0.8, 0.5, 0.4);
    let params = EdParams {
        t_c: 1e-3,
        neighbours,
        ..EdParams::default()
    };
    Engine::new(&s, params).unwrap()
}

fn assert_snapshots_bitwise(a: &Snapshot, b: &Snapshot) {
    assert_eq!(a.time.to_bits(), b.time.to_bits());
    assert_eq!(a.id, b.id);
    for k in 0..a.len() {
        for c in 0..2 {
            assert_eq!(
                a.pos[k][c].to_bits(),
                b.pos[k][c].to_bits(),
                "disk {}",
                a.id[k]
            );
            assert_eq!(
                a.vel[k][c].to_bits(),
                b.vel[k][c].to_bits(),
                "disk {}",
                a.id[k]
            );
        }
        assert_eq!(a.spin[k].to_bits(), b.spin[k].to_bits(), "disk {}", a.id[k]);
    }
}

/// `Debug` prints each `f64` in its shortest round-trip form, so equal
/// strings mean equal bits (no NaN appears in a record).
fn records(r: &Recorder) -> (String, String) {
    (format!("{:?}", r.collisions), format!("{:?}", r.exits))
}

/// Runs `e` to `t1`, checkpoints through bytes, then runs both the
/// original and the resumed engine (on `queue`) to `t2` and compares.
fn check_resume(mut e: Engine, t1: f64, t2: f64, queue: QueueKind) -> Engine {
    e.run_until(t1, &mut ()).unwrap();
    let cp = e.checkpoint();
    let bytes = cp.to_bytes();
    let back = Checkpoint::from_bytes(&bytes).unwrap();
    assert_eq!(back, cp, "the byte round trip must be lossless");
    let mut resumed = Engine::from_checkpoint(&back.with_queue(queue)).unwrap();
    assert_eq!(resumed.params().queue, queue);
    assert_snapshots_bitwise(&resumed.snapshot(), &e.snapshot());

    let (mut ra, mut rb) = (Recorder::default(), Recorder::default());
    e.run_until(t2, &mut ra).unwrap();
    resumed.run_until(t2, &mut rb).unwrap();
    assert!(
        ra.collisions.len() > 100,
        "the test must see collisions after t1: {}",
        ra.collisions.len()
    );
    assert_eq!(records(&ra), records(&rb));
    assert_snapshots_bitwise(&e.snapshot(), &resumed.snapshot());
    assert_eq!(e.stats(), resumed.stats());
    for id in 0..cp.n_disks() {
        assert_eq!(e.collision_count(id), resumed.collision_count(id));
        assert_eq!(
            e.last_collision_time(id).map(f64::to_bits),
            resumed.last_collision_time(id).map(f64::to_bits)
        );
        assert_eq!(e.is_active(id), resumed.is_active(id));
    }
    // And the two engines are in the same state, down to the pending events.
    let mut c2 = resumed.checkpoint().with_queue(e.params().queue);
    assert_eq!(c2, e.checkpoint());
    c2 = c2.with_queue(queue);
    assert_eq!(Engine::from_checkpoint(&c2).unwrap().checkpoint(), c2);
    e
}

#[test]
fn pipe_with_gravity_tc_removed_bottom_and_outflow_resumes_bit_identically() {
    let (_, e) = pipe();
    // 20 ms in, the column is falling and colliding; by 60 ms disks leave.
    let e = check_resume(e, 0.02, 0.06, QueueKind::Tournament);
    let st = e.stats();
    assert!(st.exits > 0 && st.wall_collisions > 0, "{st:?}");
}

#[test]
fn periodic_dissipative_gas_resumes_bit_identically() {
    check_resume(gas(), 2.0, 4.0, QueueKind::Tournament);
}

/// Both neighbour searches, explicitly (the tests above take the default,
/// which is the lists for these dense scenes).
#[test]
fn both_neighbour_searches_resume_bit_identically() {
    for nb in [Neighbours::CellList, Neighbours::List { shell: 0.05 }] {
        let (_, e) = pipe_with(nb);
        let e = check_resume(e, 0.02, 0.04, QueueKind::Tournament);
        assert_eq!(e.neighbours(), nb);
        let e = check_resume(gas_with(nb), 1.0, 2.0, QueueKind::Calendar);
        assert_eq!(e.neighbours(), nb);
    }
}

#[test]
fn resuming_on_another_queue_gives_the_same_bits() {
    for queue in [QueueKind::BinaryHeap, QueueKind::Calendar] {
        let (_, e) = pipe();
        check_resume(e, 0.02, 0.04, queue);
        check_resume(gas(), 1.0, 2.0, queue);
    }
}

#[test]
fn resuming_twice_chains() {
    // Checkpoint at 1, resume, checkpoint at 2, resume, run to 3: the same
    // bits as one run to 3.
    let mut a = gas();
    a.run_until(3.0, &mut ()).unwrap();
    let mut b = gas();
    for t in [1.0, 2.0] {
        b.run_until(t, &mut ()).unwrap();
        let bytes = b.checkpoint().to_bytes();
        b = Engine::from_checkpoint(&Checkpoint::from_bytes(&bytes).unwrap()).unwrap();
    }
    b.run_until(3.0, &mut ()).unwrap();
    assert_snapshots_bitwise(&a.snapshot(), &b.snapshot());
    assert_eq!(a.stats(), b.stats());
}

#[test]
fn pipe_lined_with_wall_disks_resumes_bit_identically() {
    // Rough walls, the TC model, the rough bottom (and its wall disks)
    // removed at 20 ms, an outflow; checkpoint at 30 ms, run to 60 ms.
    let mut s = common::lined_pipe(8, 10, 4);
    s.outflow_y = Some(-0.005);
    let params = EdParams {
        t_c: 1e-5,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, params).unwrap();
    e.run_until(0.02, &mut ()).unwrap();
    let bottom = s.walls.iter().position(|w| w.name == "bottom").unwrap();
    e.remove_wall(bottom).unwrap();
    let e = check_resume(e, 0.03, 0.06, QueueKind::Calendar);
    let st = e.stats();
    // The rows were hit (about a hundred times) and disks left.
    assert!(st.wall_disk_collisions > 50 && st.exits > 0, "{st:?}");
}

fn small_bytes() -> Vec<u8> {
    let (_, mut e) = pipe();
    e.run_until(0.005, &mut ()).unwrap();
    e.checkpoint().to_bytes()
}

fn reason(r: Result<Checkpoint, EdError>) -> String {
    match r {
        Err(EdError::Checkpoint(s)) => s,
        other => panic!("expected a checkpoint error, got {other:?}"),
    }
}

/// FNV-1a 64 (the checksum of the format in docs/ed.md), to craft bodies
/// that pass the checksum and must be caught by the consistency checks.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

#[test]
fn foreign_truncated_and_corrupted_bytes_are_errors() {
    let bytes = small_bytes();
    assert!(reason(Checkpoint::from_bytes(b"")).contains("magic header"));
    assert!(reason(Checkpoint::from_bytes(b"PNG\r\n\x1a\n....")).contains("magic header"));
    // Every truncation is an error, never a panic.
    for k in 0..bytes.len() {
        let r = reason(Checkpoint::from_bytes(&bytes[..k]));
        assert!(
            r.contains("magic") || r.contains("truncated") || r.contains("expected"),
            "{k}: {r}"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(reason(Checkpoint::from_bytes(&longer)).contains("bytes"));
    let mut v = bytes.clone();
    v[8] = 99;
    assert!(reason(Checkpoint::from_bytes(&v)).contains("format version 99"));
    for k in [40, bytes.len() / 2, bytes.len() - 1] {
        let mut c = bytes.clone();
        c[k] ^= 0x10;
        assert!(
            reason(Checkpoint::from_bytes(&c)).contains("checksum"),
            "{k}"
        );
    }
}

#[test]
fn damaged_bodies_with_a_valid_checksum_never_panic() {
    // Random byte changes anywhere in the body, checksum recomputed: each
    // is refused by from_bytes or from_checkpoint, or (a changed value
    // that is still consistent, e.g. a velocity) resumes; none panics.
    let bytes = small_bytes();
    let mut rng = Pcg64::seed_from_u64(5);
    let (mut refused, mut accepted) = (0, 0);
    for _ in 0..3000 {
        let mut c = bytes.clone();
        for _ in 0..rng.random_range(1..4) {
            let k = rng.random_range(28..c.len());
            c[k] = rng.random();
        }
        let sum = fnv1a(&c[28..]);
        c[20..28].copy_from_slice(&sum.to_le_bytes());
        match Checkpoint::from_bytes(&c).and_then(|cp| Engine::from_checkpoint(&cp)) {
            Ok(_) => accepted += 1,
            Err(_) => refused += 1,
        }
    }
    // Most bytes are float payloads, some are indices and links: both
    // outcomes must occur, or the test is not exercising the checks.
    assert!(refused > 100 && accepted > 100, "{refused} {accepted}");
}
