//! Checkpoints that cannot lie and one run per folder (docs/checkpoints.md,
//! "What resume checks" and "One run per folder"), through the `compare`
//! binary: a checkpoint whose embedded parameters were changed (checksum
//! recomputed) is refused with exit status 2 and one line; a resume leaves
//! files it did not write alone; a second run into a busy folder is
//! refused; a stale lock is taken over; SIGTERM stops a run as SIGINT does;
//! a run killed before its first periodic checkpoint resumes to the
//! uninterrupted run's bytes; a second Ctrl-C leaves no lock.

mod common;

use compare::checkpoint::CheckpointData;
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn compare() -> Command {
    Command::new(env!("CARGO_BIN_EXE_compare"))
}

const LOCK: &str = ".compare.lock";

/// A small pipe (200 disks, geometric preparation, samples every 0.5 ms)
/// to `t_end_ms`, with VTK frames, into `out`.
fn run_args(out: &Path, t_end_ms: &str) -> Vec<String> {
    [
        "run",
        "pipe-fall",
        "--set",
        "prep=geometric",
        "--set",
        "n=200",
        "--set",
        "seed=3",
        "--set",
        "sample=0.5",
        "--set",
        &format!("t_end={t_end_ms}"),
        "--quiet",
        "--vtk",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Long enough (61 samples, about a second here) that a signal sent
/// within the first few samples lands mid-run.
const LONG_MS: &str = "30";

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "status {:?}\nstderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit status 2 and one line on stderr, no panic; the line.
fn refused(o: &Output) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn resume(dir: &Path) -> Output {
    compare()
        .args(["resume", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap()
}

/// Waits until `path` exists (60 s at most).
fn wait_for(path: &Path) {
    let started = Instant::now();
    while !path.exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no {} after 60 s",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn spawn(args: &[String]) -> Child {
    compare()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: &str) {
    let kill = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
}

/// Every file of `a` and `b` the same, `timing.toml` (wall time) aside.
fn assert_same_outputs(a: &Path, b: &Path) {
    let (mut fa, mut fb) = (common::files(a), common::files(b));
    assert!(fa.remove(Path::new("timing.toml")).is_some());
    assert!(fb.remove(Path::new("timing.toml")).is_some());
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{} differs", name.display());
    }
}

#[test]
fn changed_parameters_in_a_checkpoint_are_refused_and_foreign_files_stay() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = compare()
        .args(run_args(&dir, "1"))
        .args(["--checkpoint-every", "0.5", "--stop-after-checkpoint", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let ckpt = dir.join("checkpoint.bin");
    let good = CheckpointData::read(&dir).unwrap();
    let params = std::fs::read(dir.join("params.toml")).unwrap();
    for (from, to, says) in [
        // Out of range for a fresh run.
        (
            "eps = 0.98",
            "eps = 1.98",
            "bad value '1.98' for parameter 'eps'",
        ),
        // Valid, but not the run its tables and engine state are of.
        ("n = 200", "n = 201", "was written with other parameters"),
        (
            "column_mm = 0.505",
            "column_mm = 1.0",
            "was written with other parameters",
        ),
    ] {
        assert!(good.params_toml.contains(from), "{}", good.params_toml);
        let mut bad = good.clone();
        bad.params_toml = bad.params_toml.replace(from, to);
        // to_bytes recomputes the checksum: the change is not "damage".
        std::fs::write(&ckpt, bad.to_bytes().unwrap()).unwrap();
        let e = refused(&resume(&dir));
        assert!(e.contains("cannot resume from"), "{e}");
        assert!(e.contains(says), "{to}: {e}");
        assert_eq!(
            std::fs::read(dir.join("params.toml")).unwrap(),
            params,
            "{to}"
        );
    }
    // A user's files in the folder are not the run's: they stay.
    std::fs::write(dir.join("notes.tmp"), "mine").unwrap();
    std::fs::write(dir.join("vtk/draft.tmp"), "mine too").unwrap();
    std::fs::write(&ckpt, good.to_bytes().unwrap()).unwrap();
    ok(&resume(&dir));
    assert_eq!(std::fs::read(dir.join("notes.tmp")).unwrap(), b"mine");
    assert_eq!(
        std::fs::read(dir.join("vtk/draft.tmp")).unwrap(),
        b"mine too"
    );
    assert!(!dir.join(LOCK).exists());
}

#[test]
fn a_busy_folder_is_refused_and_sigterm_stops_a_run_with_a_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, parts) = (tmp.path().join("whole"), tmp.path().join("parts"));
    ok(&compare().args(run_args(&whole, LONG_MS)).output().unwrap());
    assert!(!whole.join(LOCK).exists(), "a complete run leaves no lock");

    let first = spawn(&run_args(&parts, LONG_MS));
    wait_for(&parts.join("vtk/disks_000001.vtu"));
    let lock = std::fs::read_to_string(parts.join(LOCK)).unwrap();
    assert!(
        lock.starts_with(&format!("pid = {}\n", first.id())),
        "{lock}"
    );
    // A second run and a resume into the same folder: refused, nothing of
    // the first run's touched.
    for o in [
        compare().args(run_args(&parts, "1")).output().unwrap(),
        resume(&parts),
    ] {
        let e = refused(&o);
        assert!(
            e.starts_with(&format!(
                "error: output folder {} is busy: compare process {} on host",
                parts.display(),
                first.id()
            )),
            "{e}"
        );
    }
    // SIGTERM, as Slurm and systemd send: a stop at the next sample with
    // a checkpoint, as for Ctrl-C.
    signal(&first, "-TERM");
    let o = first.wait_with_output().unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("continue with: compare resume"), "{err}");
    assert!(parts.join("checkpoint.bin").exists());
    assert!(!parts.join(LOCK).exists(), "the lock goes with its run");
    ok(&resume(&parts));
    assert_same_outputs(&whole, &parts);
}

#[test]
fn a_stale_lock_is_taken_over_with_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    std::fs::create_dir(&dir).unwrap();
    // The lock of a process that has ended: a pid above the kernel's
    // largest (`/proc/sys/kernel/pid_max` is at most 2^22).
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    std::fs::write(
        dir.join(LOCK),
        format!("pid = 4194305\nhost = \"{}\"\n", host.trim()),
    )
    .unwrap();
    let o = compare().args(run_args(&dir, "1")).output().unwrap();
    ok(&o);
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("warning: ") && err.contains("compare process 4194305"),
        "{err}"
    );
    assert!(!dir.join(LOCK).exists());
}

#[test]
fn a_run_killed_before_its_first_periodic_checkpoint_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, parts) = (tmp.path().join("whole"), tmp.path().join("parts"));
    ok(&compare().args(run_args(&whole, LONG_MS)).output().unwrap());
    // Checkpoints every 100 ms: none periodic in a 30 ms run. Killed once
    // its second frame is written, the run has only the checkpoint it
    // wrote before its first sample.
    let mut args = run_args(&parts, LONG_MS);
    args.extend(["--checkpoint-every".into(), "100".into()]);
    let child = spawn(&args);
    wait_for(&parts.join("vtk/disks_000001.vtu"));
    signal(&child, "-KILL");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), None, "killed, not ended: {o:?}");
    assert!(parts.join("checkpoint.bin").exists());
    let o = resume(&parts);
    ok(&o);
    // The dead run's lock was taken over, its temporaries removed: the
    // same files as the uninterrupted run, the same bytes.
    assert!(stderr(&o).contains("warning: "), "{}", stderr(&o));
    assert_same_outputs(&whole, &parts);
}

#[test]
fn a_second_ctrl_c_ends_at_once_and_leaves_no_lock() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let child = spawn(&run_args(&dir, LONG_MS));
    wait_for(&dir.join("vtk/disks_000001.vtu"));
    signal(&child, "-INT");
    signal(&child, "-INT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(!dir.join(LOCK).exists(), "{}", stderr(&o));
    let temporaries: Vec<_> = common::files(&dir)
        .into_keys()
        .filter(|p| p.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(temporaries.is_empty(), "{temporaries:?}");
}

/// The height profiles of `dir`'s `packing.csv`: the lowest slice centre,
/// mm.
fn lowest_slice_mm(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("packing.csv")).unwrap();
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(rows.next(), Some("t_ms,y_mm,phi"));
    rows.map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min)
}

/// A long `t_end` with the default slices: the free fall of 4 s (some
/// 78 m) was framed whole and refused for its 7.9e4 slices; framed down
/// to the outflow level (docs/pipe-fall.md, "Observables") it runs. Thirty
/// disks and a sample every 50 ms keep it short: they all leave within
/// some 0.2 s, and the rest is empty samples.
#[test]
fn a_long_fall_is_framed_down_to_the_outflow_level() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("long");
    let args = |slice: &str| {
        let mut a: Vec<String> = [
            "run",
            "pipe-fall",
            "--set",
            "prep=geometric",
            "--set",
            "n=30",
            "--set",
            "t_end=4000",
            "--set",
            "sample=50",
            "--set",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.push(format!("slice={slice}"));
        a.extend(["--quiet", "--out", dir.to_str().unwrap()].map(String::from));
        a
    };
    let o = compare().args(args("1")).output().unwrap();
    ok(&o);
    // Every disk has left by the panel times: the summary says so, the
    // activity is "n/a" (not a mean over no disks, once printed "-0.0"),
    // and no empty fig1.png is written.
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("fig1.png not drawn: no disk is left"),
        "{table}"
    );
    assert!(!table.contains("-0.0"), "{table}");
    assert!(!dir.join("fig1.png").exists());
    // The frame's floor: the outflow level 50 mm below the bottom, 2 d0
    // (2 mm) lower, rounded down to a whole slice (1 mm): slice centres
    // from -51.5 mm. Below -53 mm would be a frame past the outflow level;
    // above -50 mm one that misses it.
    let lowest = lowest_slice_mm(&dir);
    assert!(
        (-53.0..-50.0).contains(&lowest),
        "lowest slice at {lowest} mm"
    );
    // Slices that really are too many are still refused: 1 um slices over
    // the same frame (some 1e5 of them, above the bound 5e4).
    let o = compare().args(args("0.001")).output().unwrap();
    let err = refused(&o);
    assert!(err.contains("slice = 0.001 mm gives some"), "{err}");
    assert!(err.contains("expected at most 5e4"), "{err}");
}
