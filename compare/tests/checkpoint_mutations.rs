//! A property test over mutated checkpoints (docs/checkpoints.md, "What
//! resume checks"): whatever bytes a checkpoint's payload holds, with its
//! checksum recomputed so that the decoder and the checks of `resume`, not
//! the checksum, meet the change, resuming from it never panics: it is
//! refused with an error (exit status 2 for a refused checkpoint, 1 for a
//! resumed run that then fails) or it runs to the end.
//!
//! Bounded for CI: a fixed number of cases over the checkpoint of a tiny
//! run (60 disks stopped at 0.5 ms of 1 ms), some seconds in all.

use compare::checkpoint::{self, CheckpointData};
use compare::scenario::pipe_fall::{self, params, PipeFallParams, RunEnd, RunOptions};
use proptest::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// The checkpoint file of the tiny run, written once.
fn original() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let p = PipeFallParams {
            n: 60,
            prep: params::Prep::Geometric,
            t_end_ms: 1.0,
            sample_ms: 0.5,
            seed: 5,
            ..PipeFallParams::default()
        };
        let dir = tempfile::tempdir().unwrap();
        let opts = RunOptions {
            checkpoint_every_ms: Some(0.5),
            stop_after_checkpoints: Some(1),
            ..RunOptions::default()
        };
        let end = pipe_fall::run_with(&p, dir.path(), &(), &opts).unwrap();
        assert!(
            matches!(end, RunEnd::Stopped { t_ms, .. } if t_ms == 0.5),
            "{end:?}"
        );
        std::fs::read(checkpoint::path_in(dir.path())).unwrap()
    })
}

/// A change of a payload: bytes overwritten, cut off, or inserted.
#[derive(Debug, Clone)]
enum Change {
    /// `(position, byte)` pairs, positions taken modulo the length.
    Set(Vec<(usize, u8)>),
    /// The payload cut at a position (modulo the length).
    Cut(usize),
    /// A byte inserted at a position (modulo the length + 1).
    Insert(usize, u8),
}

fn change() -> impl Strategy<Value = Change> {
    prop_oneof![
        6 => prop::collection::vec((any::<usize>(), any::<u8>()), 1..4).prop_map(Change::Set),
        1 => any::<usize>().prop_map(Change::Cut),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(k, b)| Change::Insert(k, b)),
    ]
}

fn apply(payload: &[u8], c: &Change) -> Vec<u8> {
    let mut v = payload.to_vec();
    match c {
        Change::Set(s) => {
            for &(k, b) in s {
                let n = v.len();
                v[k % n] = b;
            }
        }
        Change::Cut(k) => v.truncate(k % v.len()),
        Change::Insert(k, b) => v.insert(k % (v.len() + 1), *b),
    }
    v
}

/// Resumes from `bytes` in a new folder: the run's end, or its error's
/// exit status and message.
fn resume_from(bytes: &[u8]) -> Result<RunEnd, (i32, String)> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(checkpoint::path_in(dir.path()), bytes).unwrap();
    pipe_fall::resume(dir.path(), &(), &RunOptions::default())
        .map(|(_, end)| end)
        .map_err(|e| (e.exit_code(), e.to_string()))
}

#[test]
fn the_checkpoint_itself_resumes_to_the_end() {
    let end = resume_from(original()).unwrap();
    assert!(matches!(end, RunEnd::Done(_)), "{end:?}");
    // What the property test builds on: a payload resealed unchanged is
    // the same file.
    let payload = checkpoint::payload(original()).unwrap();
    assert_eq!(checkpoint::seal(payload), original());
    CheckpointData::from_bytes(original(), Path::new("checkpoint.bin")).unwrap();
}

proptest! {
    // 64 cases: each a resume of a 60-disk run, refused within
    // milliseconds or run to its end in some tens of ms; a few seconds in
    // all, the bound for CI. The seed of the cases is fixed, so CI runs
    // the same cases every time.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_218),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_mutated_checkpoint_is_refused_or_resumes_and_never_panics(c in change()) {
        let payload = checkpoint::payload(original()).unwrap();
        let bytes = checkpoint::seal(&apply(payload, &c));
        if std::env::var_os("MUT_DEBUG").is_some() {
            eprintln!("MUT {:?}", resume_from(&bytes).map(|_| ()));
        }
        check(&bytes)?;
    }

    #[test]
    fn a_mutated_run_state_is_refused_or_resumes_and_never_panics(c in change()) {
        // The run state (the observers' state and the CSV tables) only,
        // in a payload encoded anew: its decoder and the checks of its
        // shapes meet every change.
        let mut data = CheckpointData::from_bytes(original(), Path::new("checkpoint.bin")).unwrap();
        data.state = apply(&data.state, &c);
        let bytes = data.to_bytes().unwrap();
        if std::env::var_os("MUT_DEBUG").is_some() {
            eprintln!("MUT {:?}", resume_from(&bytes).map(|_| ()));
        }
        check(&bytes)?;
    }
}

/// Resumes from `bytes`: a run to the end, or an error of a refused
/// checkpoint or failed run in one line.
fn check(bytes: &[u8]) -> Result<(), TestCaseError> {
    {
        match resume_from(bytes) {
            Ok(end) => prop_assert!(matches!(end, RunEnd::Done(_)), "{end:?}"),
            Err((code, msg)) => {
                prop_assert!(code == 2 || code == 1, "exit status {code}: {msg}");
                prop_assert!(!msg.contains('\n'), "{msg}");
            }
        }
    }
    Ok(())
}
