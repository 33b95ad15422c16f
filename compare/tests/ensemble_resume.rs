//! Checkpoints and resume of the ensemble scenarios (short-fall, cooling),
//! through the library: a run stopped at a checkpoint and resumed writes
//! the bytes of the uninterrupted run in every file; a checkpoint whose
//! parameters were changed is refused with one line; damaged run states
//! are refused or resume, and never panic (docs/checkpoints.md, "Ensemble
//! runs").

mod common;

use compare::checkpoint::{self, CheckpointData};
use compare::error::CompareError;
use compare::harness::Comparison;
use compare::params::ScenarioParams;
use compare::scenario::cooling::{self, CoolingParams};
use compare::scenario::pipe_fall::RunOptions;
use compare::scenario::short_fall::{self, ShortFallParams};
use compare::scenario::Progress;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// One of the two scenarios, by its library calls.
trait Ensemble {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError>;
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError>;
}

/// A small short-fall: 30 disks, 3 realizations, 2 ms in 9 samples.
struct SmallFall;

fn small_fall() -> ShortFallParams {
    ShortFallParams {
        n: 30,
        runs: 3,
        t_end_ms: 2.0,
        seed: 5,
        ..ShortFallParams::default()
    }
}

impl Ensemble for SmallFall {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError> {
        short_fall::run_with(&small_fall(), out, &(), opts)
    }
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError> {
        short_fall::resume(data, out, &(), &RunOptions::default())
    }
}

/// The default short-fall (100 disks, 8 realizations, 10 ms).
struct DefaultFall;

impl Ensemble for DefaultFall {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError> {
        short_fall::run_with(&ShortFallParams::default(), out, &(), opts)
    }
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError> {
        short_fall::resume(data, out, &(), &RunOptions::default())
    }
}

/// A small cooling: 60 disks at phi = 0.2, 3 realizations, 6 ms in 7
/// samples.
struct SmallGas;

fn small_gas() -> CoolingParams {
    CoolingParams {
        n: 60,
        phi: 0.2,
        runs: 3,
        t_end_ms: 6.0,
        seed: 3,
        ..CoolingParams::default()
    }
}

impl Ensemble for SmallGas {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError> {
        cooling::run_with(&small_gas(), out, &(), opts)
    }
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError> {
        cooling::resume(data, out, &(), &RunOptions::default())
    }
}

/// The default cooling (400 disks, 4 realizations, 60 ms).
struct DefaultGas;

impl Ensemble for DefaultGas {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError> {
        cooling::run_with(&CoolingParams::default(), out, &(), opts)
    }
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError> {
        cooling::resume(data, out, &(), &RunOptions::default())
    }
}

/// A short-fall of more realizations than run at once (18, in batches of
/// 16): 20 disks, 1 ms in 5 samples.
struct ManyFalls;

impl Ensemble for ManyFalls {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError> {
        let p = ShortFallParams {
            n: 20,
            runs: 18,
            t_end_ms: 1.0,
            ..ShortFallParams::default()
        };
        short_fall::run_with(&p, out, &(), opts)
    }
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError> {
        short_fall::resume(data, out, &(), &RunOptions::default())
    }
}

/// A cooling of more realizations than run at once (17, in batches of
/// 16): 20 disks, 2 ms in 3 samples.
struct ManyGases;

impl Ensemble for ManyGases {
    fn run_with(out: &Path, opts: &RunOptions<'_>) -> Result<Comparison, CompareError> {
        let p = CoolingParams {
            n: 20,
            phi: 0.2,
            runs: 17,
            t_end_ms: 2.0,
            ..CoolingParams::default()
        };
        cooling::run_with(&p, out, &(), opts)
    }
    fn resume(data: &CheckpointData, out: &Path) -> Result<Comparison, CompareError> {
        cooling::resume(data, out, &(), &RunOptions::default())
    }
}

/// The runs' checkpoint interval, ms: a checkpoint at every other sample
/// of the short falls (0.25 ms apart), at every sample of the cooling runs
/// (1 ms apart).
const EVERY_MS: f64 = 0.5;

/// Stops `E`'s run into `out` after its `k`-th checkpoint; its time, ms.
fn stop_after<E: Ensemble>(out: &Path, k: usize) -> f64 {
    let opts = RunOptions {
        checkpoint_every_ms: Some(EVERY_MS),
        stop_after_checkpoints: Some(k),
        ..RunOptions::default()
    };
    match E::run_with(out, &opts) {
        Err(CompareError::Interrupted {
            t_ms,
            phase,
            checkpoint,
            tables,
            dir,
        }) => {
            assert_eq!(phase, "");
            assert_eq!(tables, compare::error::TABLES_AT_END);
            assert_eq!(checkpoint, checkpoint::path_in(out));
            assert_eq!(dir, out);
            assert!(checkpoint.exists());
            t_ms
        }
        other => panic!("expected a stop after {k} checkpoints, got {other:?}"),
    }
}

/// The uninterrupted run against runs stopped after the first and the
/// `middle`-th checkpoint and resumed: every file byte for byte (there is
/// no `timing.toml` in these runs' outputs), no checkpoint left.
fn resumes_to_the_same_bytes<E: Ensemble>(middle: usize) {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    E::run_with(&whole, &RunOptions::default()).unwrap();
    let want = common::files(&whole);
    assert!(want.len() > 10, "{:?}", want.keys());
    assert!(!checkpoint::path_in(&whole).exists());
    let mut times = Vec::new();
    for k in [1, middle] {
        let dir = tmp.path().join(format!("stopped_{k}"));
        times.push(stop_after::<E>(&dir, k));
        let data = CheckpointData::read(&dir).unwrap();
        E::resume(&data, &dir).unwrap();
        assert!(!checkpoint::path_in(&dir).exists());
        let got = common::files(&dir);
        assert_eq!(
            got.keys().collect::<Vec<_>>(),
            want.keys().collect::<Vec<_>>()
        );
        for (name, bytes) in &want {
            assert!(
                got[name] == *bytes,
                "{} differs after k = {k}",
                name.display()
            );
        }
    }
    // The first checkpoint is at the first sample at or after EVERY_MS
    // (1e-9 ms: the round-off of a sample time in ms), the middle one later
    // (or, in the next batch of realizations, at the same time of its own
    // run).
    assert!(
        times[0] >= EVERY_MS - 1e-9 && times[1] >= times[0],
        "{times:?}"
    );
}

#[test]
fn short_fall_resumes_to_the_same_bytes() {
    // 2 ms: checkpoints at 0.5, 1 and 1.5 ms; the 2nd is the middle.
    resumes_to_the_same_bytes::<SmallFall>(2);
}

#[test]
fn default_short_fall_resumes_to_the_same_bytes() {
    // 10 ms: checkpoints at 0.5, 1, ..., 9.5 ms; the 10th is the middle.
    resumes_to_the_same_bytes::<DefaultFall>(10);
}

#[test]
fn cooling_resumes_to_the_same_bytes() {
    // 6 ms, a sample every 1 ms: checkpoints at 1 to 5 ms; the 3rd is the
    // middle.
    resumes_to_the_same_bytes::<SmallGas>(3);
}

#[test]
fn runs_of_several_batches_resume_to_the_same_bytes() {
    // One checkpoint per batch (0.5 ms of the short falls' 1 ms, 1 ms of
    // the gases' 2 ms): the 2nd is in the second batch, after 16
    // finished realizations.
    resumes_to_the_same_bytes::<ManyFalls>(2);
    resumes_to_the_same_bytes::<ManyGases>(2);
}

#[test]
#[ignore = "the default cooling run three times over, longer than a few seconds"]
fn default_cooling_resumes_to_the_same_bytes() {
    // 60 ms: checkpoints at 1, 2, ..., 59 ms; the 30th is the middle.
    resumes_to_the_same_bytes::<DefaultGas>(30);
}

/// A stop asked for before the run starts (Ctrl-C at once) stops at the
/// first sample, with a checkpoint the resume goes on from.
fn stop_flag_stops_at_the_first_sample<E: Ensemble>() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, dir) = (tmp.path().join("whole"), tmp.path().join("stopped"));
    E::run_with(&whole, &RunOptions::default()).unwrap();
    let stop = AtomicBool::new(true);
    let opts = RunOptions {
        stop: Some(&stop),
        ..RunOptions::default()
    };
    match E::run_with(&dir, &opts) {
        Err(e @ CompareError::Interrupted { .. }) => {
            assert_eq!(e.exit_code(), 130);
            assert!(e.to_string().starts_with("interrupted at t = 0 ms"), "{e}");
        }
        other => panic!("expected a stop, got {other:?}"),
    }
    let data = CheckpointData::read(&dir).unwrap();
    assert_eq!((data.t_ms, data.checkpoint_every_ms), (0.0, None));
    E::resume(&data, &dir).unwrap();
    assert_eq!(common::files(&dir), common::files(&whole));
}

#[test]
fn a_stop_request_stops_at_the_next_sample() {
    stop_flag_stops_at_the_first_sample::<SmallFall>();
    stop_flag_stops_at_the_first_sample::<SmallGas>();
}

/// Sets `stop` once the progress passes `at_s` of simulated time: a Ctrl-C
/// during the run.
struct StopAt<'a> {
    stop: &'a AtomicBool,
    at_s: f64,
}

impl Progress for StopAt<'_> {
    fn update(&self, t_s: f64, _: f64, _: u64) {
        if t_s >= self.at_s {
            self.stop.store(true, Ordering::SeqCst);
        }
    }
}

#[test]
fn a_stop_during_a_cooling_run_stops_at_the_next_sample() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, dir) = (tmp.path().join("whole"), tmp.path().join("stopped"));
    let p = small_gas();
    cooling::run_with(&p, &whole, &(), &RunOptions::default()).unwrap();
    let stop = AtomicBool::new(false);
    let opts = RunOptions {
        stop: Some(&stop),
        ..RunOptions::default()
    };
    // The progress is the fraction of all DEM steps done, reported as each
    // realization reaches a sample: after the 2 ms sample it shows 2 ms of
    // 6, and 2.5 ms is passed while the 3 realizations go to 3 ms (by the
    // second of them, 2/6 + 2/18 of the way). The run stops there.
    let at = StopAt {
        stop: &stop,
        at_s: 2.5e-3,
    };
    match cooling::run_with(&p, &dir, &at, &opts) {
        Err(CompareError::Interrupted { t_ms, .. }) => assert_eq!(t_ms, 3.0),
        other => panic!("expected a stop, got {other:?}"),
    }
    let data = CheckpointData::read(&dir).unwrap();
    cooling::resume(&data, &dir, &(), &RunOptions::default()).unwrap();
    assert_eq!(common::files(&dir), common::files(&whole));
}

/// `E`'s checkpoint after its first, with the parameter line `from`
/// replaced by `to` and the checksum recomputed, is refused with one line
/// saying `says` (exit status 2), and `params.toml` is not touched.
fn changed_parameter_is_refused<E: Ensemble>(from: &str, to: &str, says: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    stop_after::<E>(&dir, 1);
    let params = std::fs::read(dir.join("params.toml")).unwrap();
    let mut data = CheckpointData::read(&dir).unwrap();
    assert!(data.params_toml.contains(from), "{}", data.params_toml);
    data.params_toml = data.params_toml.replace(from, to);
    let sealed = checkpoint::seal(&checkpoint::encode(&data).unwrap());
    std::fs::write(checkpoint::path_in(&dir), sealed).unwrap();
    let data = CheckpointData::read(&dir).unwrap();
    let e = E::resume(&data, &dir).unwrap_err();
    let msg = e.to_string();
    assert_eq!(e.exit_code(), 2, "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
    assert!(msg.starts_with("cannot resume from"), "{msg}");
    assert!(msg.contains(says), "{to}: {msg}");
    assert_eq!(std::fs::read(dir.join("params.toml")).unwrap(), params);
}

#[test]
fn changed_parameters_are_refused_with_one_line() {
    // Out of range for a fresh run.
    changed_parameter_is_refused::<SmallFall>(
        "eps = 0.98",
        "eps = 1.98",
        "bad value '1.98' for parameter 'eps'",
    );
    changed_parameter_is_refused::<SmallGas>(
        "eps = 0.9",
        "eps = 1.9",
        "bad value '1.9' for parameter 'eps'",
    );
    // Valid, but not the run its realizations' states are of.
    let other = "its run state was written with other parameters than those it holds";
    changed_parameter_is_refused::<SmallFall>("n = 30", "n = 31", other);
    changed_parameter_is_refused::<SmallFall>("runs = 3", "runs = 2", other);
    changed_parameter_is_refused::<SmallGas>("dem_t_c = 0.00001", "dem_t_c = 0.00002", other);
    // A shorter run would resume to the shorter run's outputs, but the
    // state is another run's: refused too.
    changed_parameter_is_refused::<SmallGas>("t_end = 6.0", "t_end = 5.0", other);
    changed_parameter_is_refused::<SmallGas>("seed = 3", "seed = 4", "written for seed 3");
}

/// The checkpoint of a tiny run, stopped at its first: 20 disks, 2
/// realizations, 1 ms.
fn tiny_checkpoint(dir: &Path) -> CheckpointData {
    let p = ShortFallParams {
        n: 20,
        runs: 2,
        t_end_ms: 1.0,
        sample_ms: 0.5,
        ..ShortFallParams::default()
    };
    let opts = RunOptions {
        checkpoint_every_ms: Some(0.5),
        stop_after_checkpoints: Some(1),
        ..RunOptions::default()
    };
    let e = short_fall::run_with(&p, dir, &(), &opts).unwrap_err();
    assert!(matches!(e, CompareError::Interrupted { .. }), "{e}");
    assert_eq!(
        p.to_toml().unwrap(),
        CheckpointData::read(dir).unwrap().params_toml
    );
    CheckpointData::read(dir).unwrap()
}

#[test]
fn damaged_run_states_are_refused_or_resume_and_never_panic() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let good = tiny_checkpoint(&dir);
    let n = good.state.len();
    let (mut refused, mut resumed) = (0, 0);
    // Bytes overwritten at 40 places spread over the run state (its
    // counts, lengths, engine states and samples), and the state cut short.
    let cuts = (0..40)
        .map(|k| (k * n / 40, Some(0xa5u8)))
        .chain([(n / 2, None), (1, None)]);
    for (at, byte) in cuts {
        let mut bad = good.clone();
        match byte {
            Some(b) => bad.state[at] ^= b,
            None => bad.state.truncate(at),
        }
        std::fs::write(checkpoint::path_in(&dir), bad.to_bytes().unwrap()).unwrap();
        match short_fall::resume(&bad, &dir, &(), &RunOptions::default()) {
            Ok(_) => resumed += 1,
            Err(e) => {
                assert_eq!(e.exit_code(), 2, "{e}");
                assert!(!e.to_string().contains('\n'), "{e}");
                refused += 1;
            }
        }
    }
    // Most changes land in the engines' checksummed states or in lengths
    // and are refused; a change inside a sample's number resumes.
    assert!(refused > 0, "{refused} refused, {resumed} resumed");
    // A checkpoint of the other scenario is refused by name.
    let e = cooling::resume(&good, &dir, &(), &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("scenario 'short-fall'"), "{e}");
}
