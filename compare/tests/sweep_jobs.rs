//! Sweeps spread over a job array: `compare sweep --list`, `--point I`,
//! `--shard K/N` and `compare sweep merge DIR`, as a cluster's array jobs
//! would call them (docs/sweeps.md). The merged summary must be byte for
//! byte the one a single sweep writes; missing points are named; bad
//! selections and grids are refused with exit status 2 and one line.

use std::path::Path;
use std::process::{Command, Output};

fn compare(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_compare"))
        .args(args)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A grid of four cheap points (two impacts each).
const GRID: [&str; 7] = [
    "--grid",
    "eps=0.8,0.9",
    "--grid",
    "mu=0.1,0.5",
    "--set",
    "n_psi=2",
    "--quiet",
];

fn sweep(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["sweep", "binary-collision"];
    args.extend(GRID);
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    compare(&args)
}

#[test]
fn shards_and_points_merge_into_the_summary_of_one_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, jobs) = (dir.path().join("whole"), dir.path().join("jobs"));
    assert!(sweep(&whole, &[]).status.success());

    // Two of three shards, then a merge: the last shard's points are named.
    for k in ["0/3", "1/3"] {
        let o = sweep(&jobs, &["--shard", k]);
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(
            text(&o.stdout).contains("compare sweep merge"),
            "{}",
            text(&o.stdout)
        );
    }
    assert!(
        !jobs.join("summary.csv").exists(),
        "a shard writes no summary"
    );
    let o = compare(&["sweep", "merge", jobs.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    // Shard 2 of 3 holds point 2 alone (points 2, 5, ... of four).
    assert!(out.contains("1 missing"), "{out}");
    assert!(
        out.contains("missing: point 2 (002_eps=0.9_mu=0.1)"),
        "{out}"
    );
    let err = text(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    let partial = std::fs::read_to_string(jobs.join("summary.csv")).unwrap();
    assert!(partial.contains(",missing,"), "{partial}");

    // The missing point as its own job, then the merge is complete and
    // equal to the single sweep's summary, byte for byte.
    assert!(sweep(&jobs, &["--point", "2"]).status.success());
    let o = compare(&["sweep", "merge", jobs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(
        std::fs::read(jobs.join("summary.csv")).unwrap(),
        std::fs::read(whole.join("summary.csv")).unwrap()
    );
    // And a merge of the single sweep's folder rewrites its own summary.
    let before = std::fs::read(whole.join("summary.csv")).unwrap();
    assert!(compare(&["sweep", "merge", whole.to_str().unwrap()])
        .status
        .success());
    assert_eq!(std::fs::read(whole.join("summary.csv")).unwrap(), before);
}

#[test]
fn list_prints_every_point_with_its_folder() {
    let dir = tempfile::tempdir().unwrap();
    let o = sweep(dir.path(), &["--list"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(
        lines,
        [
            "0\t000_eps=0.8_mu=0.1\teps=0.8 mu=0.1",
            "1\t001_eps=0.8_mu=0.5\teps=0.8 mu=0.5",
            "2\t002_eps=0.9_mu=0.1\teps=0.9 mu=0.1",
            "3\t003_eps=0.9_mu=0.5\teps=0.9 mu=0.5",
        ]
    );
    // Nothing ran.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn bad_selections_and_grids_are_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let refused = |o: Output, want: &str| {
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
        let err = text(&o.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "{err} lacks {want}");
    };
    refused(
        sweep(&out, &["--point", "4"]),
        "expected a point of the grid, 0 to 3",
    );
    for bad in ["3/3", "1", "a/2", "0/0"] {
        refused(
            sweep(&out, &["--shard", bad]),
            "expected K/N with whole numbers 0 <= K < N",
        );
    }
    // A key on two axes: one value would win while the folders said the other.
    refused(
        compare(&[
            "sweep",
            "binary-collision",
            "--grid",
            "eps=0.9",
            "--grid",
            "eps=0.5",
            "--list",
        ]),
        "bad value 'given twice' for parameter '--grid eps'",
    );
    refused(
        compare(&[
            "sweep",
            "binary-collision",
            "--grid",
            "eps=0.9",
            "--set",
            "eps=0.5",
            "--list",
        ]),
        "a key either on a --grid axis or in --set, not both",
    );
    // More threads than cores, or none.
    for t in ["100000", "0"] {
        refused(
            sweep(&out, &["--threads", t]),
            "for parameter '--threads': expected a whole number in [1, ",
        );
    }
    // Another grid into a folder that holds a sweep.
    assert!(sweep(&out, &["--point", "0"]).status.success());
    refused(
        compare(&[
            "sweep",
            "binary-collision",
            "--grid",
            "eps=0.7",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]),
        "holds another sweep",
    );
    // A merge of a folder without a sweep.
    let o = compare(&["sweep", "merge", dir.path().to_str().unwrap()]);
    assert_ne!(o.status.code(), Some(0));
    assert!(
        text(&o.stderr).contains("sweep.toml"),
        "{}",
        text(&o.stderr)
    );
}
