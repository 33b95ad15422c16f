//! The checkpoint's bytes against golden copies
//! (`compare/tests/golden/checkpoint_*.bin`, docs/checkpoints.md, "File
//! format"): the order and encoding of what a pipe-fall checkpoint saves
//! (the engine's checkpoint, the run state of every observable, the CSV
//! tables so far) must not change without a new format version. Three
//! tiny runs: a geometric one with rough walls and VTK frames stopped in
//! its fall, a dynamic one stopped in its preparation, and the same one
//! resumed until its first checkpoint of the fall (with the preparation's
//! report and the stress at `t = 0` in its state).
//!
//! What differs between two runs of the same build is set to fixed values
//! before the comparison: the wall time of the earlier sessions
//! (`RunState::wall_s`) and the version of `compare`. Setting
//! `COMPARE_BLESS=1` writes the golden copies anew (after a deliberate
//! change of the format, with [`crate::checkpoint::FORMAT_VERSION`]).

use super::{params, resume, run_with, PipeFallParams, RunEnd, RunOptions, RunState};
use crate::checkpoint::{self, CheckpointData};
use std::path::{Path, PathBuf};

fn golden(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name)
}

/// The run state and tables of a checkpoint's `state` bytes.
fn decode(bytes: &[u8]) -> (RunState, Vec<Vec<u8>>) {
    checkpoint::decode(bytes, Path::new("checkpoint.bin")).unwrap()
}

/// The checkpoint in `dir`, its wall time and `compare` version fixed.
fn normalized(dir: &Path) -> CheckpointData {
    let mut data = CheckpointData::read(dir).unwrap();
    let (mut state, csv) = decode(&data.state);
    state.wall_s = 0.0;
    data.state = checkpoint::encode(&(&state, &csv)).unwrap();
    data.compare_version = "golden".into();
    data
}

/// The first byte at which `a` and `b` differ (or the shorter length).
fn first_difference(a: &[u8], b: &[u8]) -> usize {
    a.iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()))
}

/// Compares the checkpoint in `dir` with the golden copy `name`, saying
/// which part differs first.
fn check(name: &str, dir: &Path) {
    let data = normalized(dir);
    let bytes = data.to_bytes().unwrap();
    let path = golden(name);
    if std::env::var_os("COMPARE_BLESS").is_some() {
        std::fs::write(&path, &bytes).unwrap();
    }
    let want = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let g = CheckpointData::from_bytes(&want, &path).unwrap();
    assert_eq!(data.scenario, g.scenario);
    assert_eq!(data.params_toml, g.params_toml, "{name}: parameters");
    assert_eq!(
        (data.seed, data.t_ms, data.checkpoint_every_ms),
        (g.seed, g.t_ms, g.checkpoint_every_ms)
    );
    assert_eq!((data.vtk, data.dump), (g.vtk, g.dump));
    assert!(
        data.engine == g.engine,
        "{name}: the engine's checkpoint differs from byte {} on ({} bytes, golden {})",
        first_difference(&data.engine, &g.engine),
        data.engine.len(),
        g.engine.len()
    );
    assert!(
        data.state == g.state,
        "{name}: the run state differs from byte {} on ({} bytes, golden {})",
        first_difference(&data.state, &g.state),
        data.state.len(),
        g.state.len()
    );
    assert!(bytes == want, "{name}: the file differs");
    // The golden state decodes and encodes to the same bytes: a checkpoint
    // of the build that wrote it resumes.
    let (state, csv) = decode(&g.state);
    assert_eq!(csv.len(), 11, "{name}: the eleven CSV tables");
    assert!(checkpoint::encode(&(&state, &csv)).unwrap() == g.state);
}

/// Runs `p` from the start to its first checkpoint (every `every` ms).
fn first_checkpoint(p: &PipeFallParams, dir: &Path, every: f64, vtk: bool) -> RunEnd {
    let opts = RunOptions {
        vtk,
        checkpoint_every_ms: Some(every),
        stop_after_checkpoints: Some(1),
        ..RunOptions::default()
    };
    run_with(p, dir, &(), &opts).unwrap()
}

#[test]
fn a_checkpoint_in_the_fall_keeps_its_bytes() {
    // 100 disks, rough walls, no preparation: at 1 ms the samples of 0,
    // 0.5 and 1 ms and the Fig. 1 panels of 1/3 and 1 ms are in the state.
    let p = PipeFallParams {
        n: 100,
        prep: params::Prep::Geometric,
        wall: params::WallKind::Rough,
        t_end_ms: 3.0,
        seed: 3,
        ..PipeFallParams::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let end = first_checkpoint(&p, dir.path(), 1.0, true);
    assert!(
        matches!(end, RunEnd::Stopped { t_ms, in_prep: false, .. } if t_ms == 1.0),
        "{end:?}"
    );
    check("checkpoint_geometric_rough.bin", dir.path());
}

#[test]
fn checkpoints_in_and_after_the_preparation_keep_their_bytes() {
    // A narrow pile that prepares in 160 ms (8 windows of 20 ms): the
    // first checkpoint falls at the end of the first window.
    let p = PipeFallParams {
        n: 200,
        width_mm: 5.2,
        t_end_ms: 1.0,
        seed: 1,
        ..PipeFallParams::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let end = first_checkpoint(&p, dir.path(), 0.5, false);
    assert!(
        matches!(end, RunEnd::Stopped { t_ms, in_prep: true, .. } if t_ms == 20.0),
        "{end:?}"
    );
    check("checkpoint_prep.bin", dir.path());
    // Resumed from checkpoint to checkpoint (one per window) until the
    // first one of the fall, at 0.5 ms.
    let opts = RunOptions {
        stop_after_checkpoints: Some(1),
        ..RunOptions::default()
    };
    for _ in 0..100 {
        match resume(dir.path(), &(), &opts).unwrap().1 {
            RunEnd::Stopped { in_prep: true, .. } => continue,
            RunEnd::Stopped { t_ms, .. } => {
                assert_eq!(t_ms, 0.5);
                return check("checkpoint_prepared.bin", dir.path());
            }
            RunEnd::Done(r) => panic!("the run ended without a checkpoint in its fall: {r:?}"),
        }
    }
    panic!("no checkpoint of the fall after 100 resumes");
}
