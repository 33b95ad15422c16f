//! Never lose a run (issue "Trustworthy runs", "Never lose a run"): a
//! pipe-fall run stopped at a checkpoint, by the test hook or by Ctrl-C
//! (SIGINT), and resumed with `compare resume DIR` writes the same bytes
//! as an uninterrupted run, in every output file but `timing.toml` (wall
//! time); an unusable checkpoint is refused with exit status 2 and one
//! line. Everything runs through the `compare` binary.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn compare() -> Command {
    Command::new(env!("CARGO_BIN_EXE_compare"))
}

/// A small pipe: 200 disks, sampled every 0.5 ms, with VTK and XYZ frames
/// so that the frame series is resumed too. The geometric preparation, so
/// that checkpoints fall at the samples of the fall from the first one on
/// (checkpoints during the dynamic preparation, and after it, are
/// `tests/prep.rs`'s).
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
        "--dump",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn ok(o: &Output) -> &Output {
    assert!(
        o.status.success(),
        "status {:?}\nstdout: {}\nstderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// The only file allowed to differ: the wall-clock timings.
const WALL_CLOCK: &str = "timing.toml";

/// Asserts that two output folders hold the same files with the same
/// bytes, `timing.toml` excepted (it must exist in both).
fn assert_same_outputs(a: &Path, b: &Path) {
    let (mut fa, mut fb) = (common::files(a), common::files(b));
    assert!(fa.remove(Path::new(WALL_CLOCK)).is_some());
    assert!(fb.remove(Path::new(WALL_CLOCK)).is_some());
    let names = |m: &BTreeMap<PathBuf, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(&fa), names(&fb), "different sets of files");
    // The frames and every table of a run: enough files to mean something.
    assert!(fa.len() > 20, "{:?}", names(&fa));
    for (name, bytes) in &fa {
        assert!(
            bytes == &fb[name],
            "{} differs between the uninterrupted and the resumed run",
            name.display()
        );
    }
}

/// Last `t_ms` of a CSV table on disk.
fn last_time(path: &Path) -> f64 {
    let t = compare::output::read_csv(path).unwrap();
    t.numbers("t_ms").unwrap().last().copied().unwrap()
}

#[test]
fn a_run_stopped_at_checkpoints_and_resumed_twice_writes_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, parts) = (tmp.path().join("whole"), tmp.path().join("parts"));
    ok(&compare().args(run_args(&whole, "3")).output().unwrap());
    assert!(!whole.join("checkpoint.bin").exists());

    // Stopped after its first checkpoint (at 1 ms).
    let o = compare()
        .args(run_args(&parts, "3"))
        .args(["--checkpoint-every", "1", "--stop-after-checkpoint", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("compare resume {}", parts.display())),
        "{err}"
    );
    assert!(parts.join("checkpoint.bin").exists());
    // The tables on disk are complete up to the checkpoint's sample.
    assert_eq!(last_time(&parts.join("energy.csv")), 1.0);
    assert!(!parts.join("summary.csv").exists());

    // Resumed, and stopped again at its next checkpoint (2 ms): a
    // checkpoint of a resumed run.
    let o = compare()
        .args(["resume", parts.to_str().unwrap(), "--quiet"])
        .args(["--stop-after-checkpoint", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    assert_eq!(last_time(&parts.join("energy.csv")), 2.0);

    // Resumed to the end: the checkpoint goes, the outputs are the
    // uninterrupted run's.
    let o = ok(&compare()
        .args(["resume", parts.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap())
    .clone();
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("outputs in"), "{table}");
    assert!(!parts.join("checkpoint.bin").exists());
    assert_same_outputs(&whole, &parts);
    assert_eq!(last_time(&parts.join("energy.csv")), 3.0);
}

/// Starts `run_args(parts, t_end)` with checkpoints every 0.5 ms, waits
/// until the file `parts/wait_for` exists (the run is that far), sends it
/// `signal` with `kill` and returns what it printed and its status.
fn signalled(parts: &Path, t_end: &str, wait_for: &str, signal: &str) -> Output {
    let child = compare()
        .args(run_args(parts, t_end))
        .args(["--checkpoint-every", "0.5"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !parts.join(wait_for).exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no {wait_for} after 60 s"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let kill = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    child.wait_with_output().unwrap()
}

/// Long enough (61 samples and more, about a second here) that a signal
/// sent within the first four samples lands mid-run.
const LONG_MS: &str = "30";

#[test]
fn ctrl_c_stops_at_a_sample_with_a_checkpoint_and_resume_completes_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, parts) = (tmp.path().join("whole"), tmp.path().join("parts"));
    ok(&compare().args(run_args(&whole, LONG_MS)).output().unwrap());

    // Ctrl-C once the first checkpoint (0.5 ms, the second sample) is there.
    let o = signalled(&parts, LONG_MS, "checkpoint.bin", "-INT");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupt: stopping at the next sample"),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "continue with: compare resume {}",
            parts.display()
        )),
        "{err}"
    );
    // It stopped before the end, with a checkpoint and complete tables.
    assert!(parts.join("checkpoint.bin").exists());
    let t_stop = last_time(&parts.join("energy.csv"));
    assert!(t_stop < 30.0, "the run ended before the interrupt: {err}");
    assert_eq!(last_time(&parts.join("spin.csv")), t_stop);

    ok(&compare()
        .args(["resume", parts.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap());
    assert_same_outputs(&whole, &parts);
}

#[test]
fn a_killed_run_resumes_from_its_last_checkpoint_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, parts) = (tmp.path().join("whole"), tmp.path().join("parts"));
    ok(&compare().args(run_args(&whole, LONG_MS)).output().unwrap());

    // SIGKILL: no handler, no final checkpoint. Once the fourth frame (1.5
    // ms) is there, the run has written frames past its first checkpoint
    // (0.5 ms); it may die in the middle of any write.
    let o = signalled(&parts, LONG_MS, "vtk/disks_000003.vtu", "-KILL");
    assert_eq!(o.status.code(), None, "it was killed, not ended: {o:?}");
    assert!(parts.join("checkpoint.bin").exists());
    assert!(
        !parts.join("summary.csv").exists(),
        "it ended before the kill"
    );

    ok(&compare()
        .args(["resume", parts.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap());
    // Same files (no temporary left), same bytes.
    assert_same_outputs(&whole, &parts);
}

/// Runs `compare resume dir` and returns its stderr, asserting exit status
/// 2 and a single line.
fn refused(dir: &Path) -> String {
    let o = compare()
        .args(["resume", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn missing_truncated_and_foreign_checkpoints_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let o = compare()
        .args(run_args(&dir, "1"))
        .args(["--checkpoint-every", "0.5", "--stop-after-checkpoint", "1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    let ckpt = dir.join("checkpoint.bin");
    let good = std::fs::read(&ckpt).unwrap();

    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let e = refused(&empty);
    assert!(e.contains("no checkpoint"), "{e}");

    std::fs::write(&ckpt, &good[..good.len() / 2]).unwrap();
    let e = refused(&dir);
    assert!(e.contains("the file is truncated"), "{e}");

    std::fs::write(&ckpt, b"\x89PNG\r\n\x1a\n not a checkpoint").unwrap();
    let e = refused(&dir);
    assert!(e.contains("not a checkpoint of compare"), "{e}");

    let mut flipped = good.clone();
    let k = flipped.len() - 10;
    flipped[k] ^= 0x40;
    std::fs::write(&ckpt, &flipped).unwrap();
    let e = refused(&dir);
    assert!(e.contains("damaged"), "{e}");

    // Intact, but of a scenario that writes no checkpoints, or of none
    // that compare knows: the scenario named in it is asked to resume,
    // and refuses (naming the scenarios whose runs resume).
    std::fs::write(&ckpt, &good).unwrap();
    let intact = compare::checkpoint::CheckpointData::read(&dir).unwrap();
    for name in ["free-fall", "no-such-scenario"] {
        let mut foreign = intact.clone();
        foreign.scenario = name.into();
        // to_bytes recomputes the checksum: the change is not "damage".
        std::fs::write(&ckpt, foreign.to_bytes().unwrap()).unwrap();
        let e = refused(&dir);
        assert!(
            e.contains(&format!(
                "it is a checkpoint of scenario '{name}'; only pipe-fall, short-fall and cooling"
            )),
            "{e}"
        );
        assert!(e.trim_end().ends_with("runs resume"), "{e}");
    }

    // The intact checkpoint still resumes.
    std::fs::write(&ckpt, &good).unwrap();
    ok(&compare()
        .args(["resume", dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap());
}

#[test]
fn checkpoint_flags_are_checked() {
    for (args, msg) in [
        (
            vec!["run", "free-fall", "--checkpoint-every", "1"],
            "error: bad value 'free-fall' for parameter '--checkpoint-every': expected one of the scenarios that writes checkpoints: pipe-fall, short-fall, cooling",
        ),
        (
            vec!["run", "pipe-fall", "--checkpoint-every", "0"],
            "error: bad value '0' for parameter '--checkpoint-every': expected a simulated time > 0 ms",
        ),
    ] {
        let o = compare().args(&args).arg("--quiet").output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_eq!(String::from_utf8_lossy(&o.stderr).trim_end(), msg);
    }
    // Allowed for the scenario, refused by its parameters: before anything
    // is written, so the output folder is not even created.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("both");
    for flag in ["--vtk", "--dump", "--checkpoint-every=1"] {
        let o = compare()
            .args(["run", "pipe-fall", "--set", "engine=both", flag, "--quiet"])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{flag}");
        assert_eq!(
            String::from_utf8_lossy(&o.stderr).trim_end(),
            "error: inconsistent parameters: engine = both writes no frames and no checkpoints (--vtk, --dump, --checkpoint-every); run engine = ed or dem for those",
            "{flag}"
        );
        assert!(!out.exists(), "{flag}: {} created", out.display());
    }
}

/// The ensemble scenarios through the command line: a short-fall run of
/// two realizations stopped after its second checkpoint (exit 130, only
/// `params.toml` and the checkpoint in the folder: its tables are written
/// at the end), then `compare resume`: every file as in the uninterrupted
/// run, and the checkpoint gone.
#[test]
fn a_short_fall_run_stopped_at_a_checkpoint_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, parts) = (tmp.path().join("whole"), tmp.path().join("parts"));
    let small = [
        "--set", "runs=2", "--set", "n=40", "--set", "t_end=4", "--quiet",
    ];
    ok(&compare()
        .args(["run", "short-fall"])
        .args(small)
        .arg("--out")
        .arg(&whole)
        .output()
        .unwrap());
    let o = compare()
        .args(["run", "short-fall"])
        .args(small)
        .args(["--checkpoint-every", "1", "--stop-after-checkpoint", "2"])
        .arg("--out")
        .arg(&parts)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(
        e.contains("tables written when the resumed run ends; continue with: compare resume"),
        "{e}"
    );
    let names = |d: &Path| common::files(d).into_keys().collect::<Vec<_>>();
    assert_eq!(
        names(&parts),
        [
            PathBuf::from("checkpoint.bin"),
            PathBuf::from("params.toml")
        ]
    );
    ok(&compare()
        .arg("resume")
        .arg(&parts)
        .arg("--quiet")
        .output()
        .unwrap());
    let (a, b) = (common::files(&whole), common::files(&parts));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "different sets of files (the checkpoint is removed at the end)"
    );
    // The tables, figures and parameters of a run of two realizations.
    assert!(a.len() > 10, "{:?}", a.keys());
    for (name, bytes) in &a {
        assert!(
            bytes == &b[name],
            "{} differs after the resume",
            name.display()
        );
    }
}
