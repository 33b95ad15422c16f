//! Golden checkpoints: the bytes an engine writes after a fixed number of
//! events on small fixed scenes are compared with files kept under
//! `tests/golden/`, so any change to the engine that changes a single bit
//! of its state, of its event sequence or of the checkpoint format fails
//! here (docs/ed.md "Checkpoints").
//!
//! Each scene is checkpointed twice: after its first events, and after a
//! run resumed from the first checkpoint's bytes ([`Engine::from_checkpoint`])
//! for more events, so construction, the step loop and restoration are all
//! covered. The scenes: a pipe lined with rough wall disks under gravity
//! with the TC model on (flat walls, wall disks, sustained contacts), with
//! the cell list and with neighbour lists, and a dense dissipative
//! periodic gas without gravity (the unshifted and shifted cell scans, the
//! linear crossings).
//!
//! The same files must come out of every build of the engine: with the
//! `portable` feature (the scans and selects without x86-64 SSE2 or
//! assembly) too, which is how the two paths are shown to give the same
//! bits. `ED_WRITE_GOLDEN=1` rewrites the files instead of comparing
//! (only for a deliberate format or model change).

mod common;

use ed::{Checkpoint, EdParams, Engine, Neighbours};
use scene::{Material, Scene};

/// Events before the first checkpoint and between the two.
const FIRST: usize = 3000;
const SECOND: usize = 2000;

fn golden(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.ckpt"))
}

/// The index and the bytes around the first difference, for the message.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    match a.iter().zip(b).position(|(x, y)| x != y) {
        Some(k) => format!("first difference at byte {k} of {} / {}", a.len(), b.len()),
        None => format!("lengths {} and {}", a.len(), b.len()),
    }
}

fn compare_with_golden(name: &str, bytes: &[u8]) {
    let path = golden(name);
    if std::env::var_os("ED_WRITE_GOLDEN").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, bytes).unwrap();
        return;
    }
    let want = std::fs::read(&path)
        .unwrap_or_else(|e| panic!("golden file {} unreadable: {e}", path.display()));
    assert!(
        want == bytes,
        "{name}: checkpoint bytes differ from {} ({})",
        path.display(),
        first_difference(&want, bytes)
    );
}

fn steps(e: &mut Engine, n: usize) {
    for _ in 0..n {
        assert!(e.step(&mut ()).unwrap().is_some(), "ran out of events");
    }
}

/// Runs `scene` for [`FIRST`] events, checkpoints, resumes from the bytes,
/// runs [`SECOND`] more and checkpoints again; both against their files.
fn check_scene(name: &str, scene: &Scene, params: EdParams) {
    let mut e = Engine::new(scene, params).unwrap();
    steps(&mut e, FIRST);
    let first = e.checkpoint().to_bytes();
    compare_with_golden(&format!("{name}-1"), &first);
    let mut resumed = Engine::from_checkpoint(&Checkpoint::from_bytes(&first).unwrap()).unwrap();
    steps(&mut resumed, SECOND);
    let second = resumed.checkpoint().to_bytes();
    compare_with_golden(&format!("{name}-2"), &second);
    // And the uninterrupted run agrees with the resumed one.
    steps(&mut e, SECOND);
    assert!(
        e.checkpoint().to_bytes() == second,
        "{name}: resumed run differs"
    );
}

/// The lined pipe with the TC model on (its `t_c` as in
/// `tests/wall_disks.rs`): the disks settle onto the floor's wall disks
/// within the first events, so the window holds flat-wall, wall-disk and
/// pair collisions (asserted from the stats by the tests below).
fn lined_pipe(neighbours: Neighbours) -> (Scene, EdParams) {
    let s = common::lined_pipe(5, 6, 21);
    let params = EdParams {
        t_c: 1e-5,
        neighbours,
        ..EdParams::default()
    };
    (s, params)
}

#[test]
fn lined_pipe_with_cells_matches_its_golden_checkpoints() {
    let (s, p) = lined_pipe(Neighbours::CellList);
    let mut e = Engine::new(&s, p).unwrap();
    steps(&mut e, FIRST);
    // The scene exercises what it is meant to: wall disks and flat walls.
    assert!(e.stats().wall_disk_collisions > 0 && e.stats().pair_collisions > 0);
    check_scene("lined-pipe-cells", &s, p);
}

#[test]
fn lined_pipe_with_lists_matches_its_golden_checkpoints() {
    let (s, p) = lined_pipe(Neighbours::List { shell: 0.1 });
    let mut e = Engine::new(&s, p).unwrap();
    steps(&mut e, FIRST);
    assert!(e.stats().wall_disk_collisions > 0 && e.stats().shell_exits > 0);
    check_scene("lined-pipe-lists", &s, p);
}

#[test]
fn dissipative_gas_matches_its_golden_checkpoints() {
    let mut s = common::gas(12, 12, 0.6, 5);
    s.material = Material::new(0.8, 0.5, 0.4);
    let p = EdParams {
        t_c: 1e-3,
        neighbours: Neighbours::CellList,
        ..EdParams::default()
    };
    let mut e = Engine::new(&s, p).unwrap();
    steps(&mut e, FIRST);
    assert!(e.stats().cell_crossings > 0 && e.stats().pair_collisions > 0);
    check_scene("gas-cells", &s, p);
}
