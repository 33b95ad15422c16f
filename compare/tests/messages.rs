//! Extreme but allowed values and bad command lines, through the `compare`
//! binary: each either runs to its end or stops with one line on stderr
//! (no debug dump of a Rust value, no number printed in hundreds of
//! digits, clap's usage text folded into the line), and a sweep point that
//! fails leaves its message in the summary while the other points run.

use std::path::Path;
use std::process::{Command, Output};

fn compare(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_compare"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit status `code` and exactly one line on stderr, starting
/// with `error: `, without a panic or a debug dump; the line.
fn one_line(o: &Output, code: i32) -> String {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with("error: "), "{e}");
    for dump in ["panicked", " { ", "Impact", "Disk {", "Material {"] {
        assert!(!e.contains(dump), "{dump:?} in {e}");
    }
    // No number printed whole: 1e300 has 301 digits written out.
    assert!(!e.contains("0000000000"), "{e}");
    e
}

fn ok(o: &Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

fn out_arg(dir: &Path) -> String {
    dir.to_str().unwrap().to_string()
}

/// A small pipe (200 disks, geometric preparation) to 5 ms.
const SMALL_PIPE: [&str; 12] = [
    "--set",
    "prep=geometric",
    "--set",
    "n=200",
    "--set",
    "seed=3",
    "--set",
    "sample=0.5",
    "--set",
    "t_end=5",
    "--quiet",
    "--set",
];

fn pipe(out: &Path, last: &str) -> Output {
    let o = out_arg(out);
    let mut args = vec!["run", "pipe-fall"];
    args.extend(SMALL_PIPE);
    args.extend([last, "--out", &o]);
    compare(&args)
}

#[test]
fn a_huge_impact_speed_is_one_short_line() {
    let dir = tempfile::tempdir().unwrap();
    for scenario in ["binary-collision", "wall-friction"] {
        let out = out_arg(&dir.path().join(scenario));
        let o = compare(&[
            "run",
            scenario,
            "--quiet",
            "--set",
            "v_n=1e300",
            "--out",
            &out,
        ]);
        // Refused up front by the parameter range (a speed that high
        // gives no finite contact), in short form.
        let e = one_line(&o, 2);
        assert!(e.contains("bad value '1e300' for parameter 'v_n'"), "{e}");
        assert!(
            e.contains("expected a number in [0.000001, 100] m/s"),
            "{e}"
        );
    }
}

#[test]
fn parse_errors_are_one_line_with_a_hint() {
    let o = compare(&["run", "binary-collision", "--sett", "x"]);
    let e = one_line(&o, 2);
    assert!(e.contains("unexpected argument '--sett'"), "{e}");
    assert!(e.contains("a similar argument exists: '--set'"), "{e}");
    assert!(e.trim_end().ends_with("see 'compare run --help'"), "{e}");

    let e = one_line(&compare(&["run"]), 2);
    assert!(e.contains("not provided: <SCENARIO>"), "{e}");

    let e = one_line(&compare(&["runn"]), 2);
    assert!(e.contains("a similar subcommand exists: 'run'"), "{e}");
    assert!(e.trim_end().ends_with("see 'compare --help'"), "{e}");

    let e = one_line(&compare(&["run", "binary-collision", "--at", "abc"]), 2);
    assert!(e.contains("invalid value 'abc' for '--at <X>'"), "{e}");
}

#[test]
fn help_is_still_printed_whole() {
    let o = compare(&["run", "--help"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("Usage: compare run"));
}

#[test]
fn sweep_threads_beyond_the_machine_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = out_arg(&dir.path().join("s"));
    let o = compare(&[
        "sweep",
        "binary-collision",
        "--grid",
        "eps=0.5,0.6",
        "--threads",
        "100000",
        "--quiet",
        "--out",
        &out,
    ]);
    let e = one_line(&o, 2);
    assert!(e.contains("'--threads'"), "{e}");
}

#[test]
fn a_collapse_with_tc_on_says_to_lengthen_ed_t_c() {
    // eps = 0: every contact sticks; the TC model of the default ed_t_c is
    // too short for the pile, which collapses within nanoseconds.
    let dir = tempfile::tempdir().unwrap();
    let e = one_line(&pipe(&dir.path().join("c"), "eps=0"), 1);
    assert!(
        e.starts_with("error: the run collapsed (ed_t_c = 1e-8 s): "),
        "{e}"
    );
    assert!(
        e.trim_end()
            .ends_with("rerun with --set ed_t_c=1e-7 for a longer TC contact time"),
        "{e}"
    );
    // The engine's own advice names its Rust parameters, not the keys.
    assert!(!e.contains("EdParams"), "{e}");
}

#[test]
fn a_huge_slice_draws_its_pictures() {
    // One slice far taller than the pile: the space-time pictures have a
    // single row and their tick loops must still end.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p");
    ok(&pipe(&out, "slice=1e300"));
    for f in ["packing.png", "stress.png", "summary.csv"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}

#[test]
fn an_extremely_dilute_cooling_run_ends() {
    // phi = 1e-6: the relaxation's last collision left its pair touching,
    // which the round-off of a 20 m box made an overlap; phi = 1e-12: a
    // collision takes millions of cell crossings, so the relaxation stops
    // at its event budget.
    let dir = tempfile::tempdir().unwrap();
    for phi in ["1e-6", "1e-12"] {
        let out = out_arg(&dir.path().join(phi));
        let set = format!("phi={phi}");
        let o = compare(&[
            "run", "cooling", "--quiet", "--set", &set, "--set", "n=100", "--set", "runs=1",
            "--set", "t_end=1", "--out", &out,
        ]);
        ok(&o);
    }
}

#[test]
fn a_failing_sweep_point_is_in_the_summary_and_the_others_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    // Both points pass the parameter checks; the second collapses when it
    // runs (strong dissipation without the TC model).
    let o = compare(&[
        "sweep",
        "pipe-fall",
        "--set",
        "eps=0.3",
        "--set",
        "n=200",
        "--set",
        "prep=geometric",
        "--set",
        "t_end=1",
        "--grid",
        "ed_t_c=1e-5,0",
        "--quiet",
        "--out",
        &out_arg(&out),
    ]);
    let e = one_line(&o, 1);
    assert!(e.contains("1 of 2 sweep points failed"), "{e}");
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().filter(|l| !l.starts_with('#')).collect();
    // Header and one row per point.
    assert_eq!(rows.len(), 3, "{summary}");
    assert!(
        rows[1].starts_with("0,000_ed_t_c=1e-5,1e-5,ok,"),
        "{}",
        rows[1]
    );
    assert!(
        rows[2].starts_with("1,001_ed_t_c=0,0,\"the run collapsed (ed_t_c = 0 s)"),
        "{}",
        rows[2]
    );
}
