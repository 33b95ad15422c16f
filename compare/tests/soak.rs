//! A soak run of the `compare` binary (ignored by default): the pipe-fall
//! on rough walls with strong dissipation, long enough for some 10^8
//! events, with periodic checkpoints (docs/checkpoints.md) — and what must
//! hold after it: the energy balance of `energy.csv` (docs/pipe-fall.md,
//! "Observables"), every number of every CSV finite, and a resume from the
//! last checkpoint ending with the uninterrupted run's bytes.
//!
//! Run it with
//!
//! ```text
//! cargo test --release -p compare --test soak -- --ignored --nocapture
//! ```
//!
//! Measured once (2 shared cores, release build): 139 s of wall time for
//! the two runs side by side and the resume; 136 316 959 events (136 265 873
//! collisions) in the uninterrupted run; the energy balance closing to
//! 3.4e-13 relative; 235 702 finite numbers in its CSVs.

mod common;

use compare::checkpoint::CheckpointData;
use std::path::Path;
use std::process::{Command, Output, Stdio};

/// The run: 2000 disks (the paper's 1600 give some 7e7 events, their
/// collisions nearly stopping after 30 ms), rough walls, eps = eps_w = 0.5
/// and mu = 0.5 (disk-disk), to `T_END_MS`. The geometric preparation: the
/// dynamic one checkpoints at its windows too, so which checkpoint is the
/// fall's last would depend on the preparation's length.
const RUN: &[&str] = &[
    "run",
    "pipe-fall",
    "--set",
    "n=2000",
    "--set",
    "prep=geometric",
    "--set",
    "wall=rough",
    "--set",
    "eps=0.5",
    "--set",
    "eps_w=0.5",
    "--set",
    "mu=0.5",
    "--quiet",
];

/// Simulated time of the fall, ms (the paper's): some 10^8 events here
/// (the pile collides some 4 to 8 million times a ms in its first 15 ms,
/// ever less afterwards).
const T_END_MS: f64 = 45.0;

/// Checkpoint interval, ms: checkpoints at 10, 20, 30 and 40 ms (none at
/// `t_end`, docs/checkpoints.md).
const EVERY_MS: f64 = 10.0;

/// The checkpoints the run writes before its end (`EVERY_MS`).
const CHECKPOINTS: usize = 4;

fn compare() -> Command {
    Command::new(env!("CARGO_BIN_EXE_compare"))
}

fn run_into(out: &Path, extra: &[String]) -> std::process::Child {
    compare()
        .args(RUN)
        .args(["--set".to_string(), format!("t_end={T_END_MS}")])
        .args(["--checkpoint-every".to_string(), EVERY_MS.to_string()])
        .args(extra)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn status(o: &Output, code: i32) {
    assert_eq!(
        o.status.code(),
        Some(code),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The data rows of a CSV (comment lines and the column header aside),
/// split at commas, with the column names.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rows = text.lines().filter(|l| !l.starts_with('#'));
    let split = |l: &str| l.split(',').map(str::to_string).collect::<Vec<_>>();
    let header = split(rows.next().unwrap_or_default());
    (header, rows.map(split).collect())
}

/// The value of column `name` in `row`.
fn cell(header: &[String], row: &[String], name: &str) -> f64 {
    let k = header.iter().position(|h| h == name).unwrap();
    row[k].parse().unwrap()
}

/// Whether a `NaN` in column `col` of `row` of the CSV `file` is a missing
/// value the outputs document (docs/pipe-fall.md, "Outputs": `NaN` marks a
/// missing value): the stress's statistical error outside the preparation,
/// the stress of the `t = 0` rows after a geometric preparation, an arch's
/// measures while there is none, the spin correlation without active
/// pairs, and the summary's preparation statistics (none for a geometric
/// one), widest crack and widest band (none seen).
fn documented_missing(file: &str, header: &[String], row: &[String], col: usize) -> bool {
    let name = header[col].as_str();
    let at = |c: &str| row[header.iter().position(|h| h == c).unwrap()].as_str();
    match file {
        "stress.csv" => {
            name == "sigma_yy_err_Pa" && at("phase") == "fall"
                || name.starts_with("sigma_") && at("t_ms") == "0"
        }
        "arch.csv" => at("arch") == "0" && name != "t_ms" && name != "arch",
        "spin.csv" => at("active_pairs") == "0" && name.starts_with("c_"),
        "summary.csv" => ["prep_", "hydrostatic_", "widest_crack_", "band_widest_"]
            .iter()
            .any(|p| name.starts_with(p)),
        _ => false,
    }
}

/// Every number of every CSV under `dir` is finite, or a `NaN` that marks a
/// documented missing value ([`documented_missing`]); words (a phase's
/// name) are not numbers. The count of finite numbers.
fn assert_numbers_finite(dir: &Path) -> usize {
    let mut finite = 0usize;
    for (name, _) in common::files(dir) {
        if name.extension().is_none_or(|e| e != "csv") {
            continue;
        }
        let file = name.to_str().unwrap();
        let (header, rows) = table(&dir.join(&name));
        for (r, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), header.len(), "{file}: row {r}");
            for (c, field) in row.iter().enumerate() {
                match field.parse::<f64>() {
                    Ok(v) if v.is_finite() => finite += 1,
                    Ok(v) if v.is_nan() && documented_missing(file, &header, row, c) => {}
                    Ok(_) => panic!("{file}: row {r}, {}: {field}", header[c]),
                    Err(_) => {}
                }
            }
        }
    }
    finite
}

/// The energy balance: the energy at t = 0 equals the final kinetic,
/// rotational and potential energy plus what was dissipated, within
/// `BALANCE_REL`; the relative error.
fn energy_balance(dir: &Path) -> f64 {
    let (h, rows) = table(&dir.join("energy.csv"));
    let total = |row: &[String]| {
        ["e_trans_J_m", "e_rot_J_m", "e_pot_J_m", "e_diss_J_m"]
            .iter()
            .map(|c| cell(&h, row, c))
            .sum::<f64>()
    };
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    assert_eq!(cell(&h, first, "t_ms"), 0.0);
    assert_eq!(cell(&h, last, "t_ms"), T_END_MS);
    assert_eq!(cell(&h, first, "e_diss_J_m"), 0.0);
    let e0 = total(first);
    ((total(last) - e0) / e0).abs()
}

/// The bound of the energy balance, relative to the total (1.93 J/m, all
/// but 0.1 % potential at t = 0). A collision dissipates some 3.2e-10 J/m
/// here on average, 1.7e-10 of the total: one left out of the bookkeeping
/// breaks the bound 17 times over. Round-off stays far below it: each of
/// the two totals compared sums 2000 disks' energies, at most 2000
/// roundings of 2^-53 (2.2e-13) each, and the dissipated energy's running
/// sum is 2 orders of magnitude below the total; the balance measured here
/// (doc comment) is some 3.4e-13, 30 times below the bound.
const BALANCE_REL: f64 = 1e-11;

/// ~10^8 events, checkpoints every 2 ms, the balance, finite numbers, and
/// a resume from the last checkpoint to the uninterrupted run's bytes.
#[test]
#[ignore = "soak: some 2.5 minutes; cargo test --release -p compare --test soak -- --ignored --nocapture"]
fn dissipative_rough_pipe_soak() {
    let tmp = tempfile::tempdir().unwrap();
    let (whole, cut) = (tmp.path().join("whole"), tmp.path().join("cut"));
    // The uninterrupted run and the one stopped at its last checkpoint, at
    // once (two processes, one core each).
    let stop = [
        "--stop-after-checkpoint".to_string(),
        CHECKPOINTS.to_string(),
    ];
    let started = std::time::Instant::now();
    let a = run_into(&whole, &[]);
    let b = run_into(&cut, &stop);
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    status(&a, 0);
    status(&b, 130);
    let last = CheckpointData::read(&cut).unwrap();
    assert_eq!(
        last.t_ms,
        EVERY_MS * CHECKPOINTS as f64,
        "the last checkpoint"
    );
    let o = compare()
        .args(["resume", cut.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    status(&o, 0);
    println!("wall time {:.0} s", started.elapsed().as_secs_f64());

    let (h, rows) = table(&whole.join("summary.csv"));
    let events = cell(&h, &rows[0], "events");
    println!(
        "{events} events, {} collisions",
        cell(&h, &rows[0], "collisions")
    );
    // About 10^8: within a factor 3 of it, so that a change of the engine
    // that makes this run much shorter (or longer) shows.
    assert!((3e7..3e8).contains(&events), "{events} events");
    // No disk leaves in 45 ms (the outflow level is 50 mm down, 0.1 s of
    // free fall), so the balance holds over the whole pile.
    assert_eq!(cell(&h, &rows[0], "exits"), 0.0);

    let rel = energy_balance(&whole);
    println!("energy balance closes to {rel:.3e} relative");
    assert!(rel <= BALANCE_REL, "energy balance off by {rel:e}");
    let finite = assert_numbers_finite(&whole);
    println!("{finite} numbers finite, the rest documented missing values or words");
    assert!(finite > 0, "no numbers in the CSVs");

    let (mut fa, mut fb) = (common::files(&whole), common::files(&cut));
    assert!(fa.remove(Path::new("timing.toml")).is_some());
    assert!(fb.remove(Path::new("timing.toml")).is_some());
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>());
    for (name, bytes) in &fa {
        assert!(
            bytes == &fb[name],
            "{} differs after resume",
            name.display()
        );
    }
}
