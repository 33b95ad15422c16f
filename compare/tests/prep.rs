//! The paper's protocol (issue "The paper's protocol, whole"): the dynamic
//! preparation makes a pile that carries its weight, the geometric one is
//! today's state byte for byte, a run interrupted during the preparation
//! resumes bit-identical, and a preparation that cannot become stationary
//! ends with a clear error.

mod common;

use compare::error::CompareError;
use compare::output::read_csv;
use compare::scenario::pipe_fall::params::Prep;
use compare::scenario::pipe_fall::{resume, run, run_with, PipeFallParams, RunEnd, RunOptions};
use std::path::Path;

/// A narrow, tall pile that prepares in a third of a second: 200 disks in a
/// 5.2 mm pipe, about 40 rows.
fn tall_small(seed: u64) -> PipeFallParams {
    PipeFallParams {
        n: 200,
        width_mm: 5.2,
        t_end_ms: 1.0,
        seed,
        ..PipeFallParams::default()
    }
}

#[test]
fn the_prepared_pile_carries_its_weight() {
    for seed in [1, 2, 3] {
        let dir = tempfile::tempdir().unwrap();
        let r = run(&tall_small(seed), dir.path(), &()).unwrap();
        let prep = r.prep.as_ref().expect("dynamic is the default");
        // Stationary means three windows agreeing pairwise.
        assert!(prep.windows >= 3, "{prep:?}");
        // Hydrostatic balance, sigma_yy L = weight above, in every counted
        // slice to 5 % (the bound). The statistical error of a slice
        // over the 40 ms the profile is averaged on is about
        // v_rms / (g T sqrt(n_above)), some 2 % for the 17 or so disks under
        // the skipped top; 5 % leaves room for the largest of ~35 slices and
        // still catches a pile still settling (20 to 60 % early on).
        // In the run's own standard errors (the momentum above each slice,
        // docs/pipe-fall.md): the largest of ~35 correlated slices within
        // 3.5 (a normal variable exceeds 3.5 once in 2000).
        assert!(
            prep.hydrostatic_max_z < 3.5,
            "seed {seed}: z {}",
            prep.hydrostatic_max_z
        );
        assert!(prep.slices_counted >= 30, "{}", prep.slices_counted);
        assert!(
            prep.hydrostatic_max_rel_err < 0.05,
            "seed {seed}: {}",
            prep.hydrostatic_max_rel_err
        );
        // The stress.csv rows at t = 0 are that profile, and the lowest
        // counted slice carries nearly the whole pile: its weight above is
        // the pile's weight less at most the half slice it sits in.
        let t = read_csv(&dir.path().join("stress.csv")).unwrap();
        let phase = words(&t, "phase");
        let t_ms = t.numbers("t_ms").unwrap();
        let yy = t.numbers("sigma_yy_Pa").unwrap();
        let w = t.numbers("weight_above_Pa").unwrap();
        let counted = t.numbers("counted").unwrap();
        let k = (0..phase.len())
            .find(|&k| phase[k] == "fall" && t_ms[k] == 0.0 && counted[k] == 1.0)
            .expect("a counted slice at t = 0");
        assert!(((yy[k] - w[k]) / w[k]).abs() < 0.05);
        let d = 2500.0 * std::f64::consts::PI * 0.25e-6 * (1.0 + 0.04 / 3.0);
        let weight = 200.0 * d * 9.81 / 5.2e-3;
        // The mean disk mass (diameters uniform in [0.8, 1.2] mm, mean
        // square 1 + w0^2 / 3 mm^2) gives the pile's weight to the
        // sampling error of 200 diameters, about 1 %; the lowest counted
        // slice lies within its first millimetre.
        assert!((w[k] / weight - 1.0).abs() < 0.05, "{} {}", w[k], weight);
    }
}

#[test]
fn a_preparation_that_cannot_settle_ends_with_a_clear_error() {
    // Three windows of 2.5 ms right after the geometric start: the pile is
    // still settling, so no two comparisons in a row agree.
    let p = PipeFallParams {
        prep_window_ms: 2.5,
        prep_max_ms: 7.5,
        ..tall_small(1)
    };
    let dir = tempfile::tempdir().unwrap();
    let e = run(&p, dir.path(), &()).unwrap_err();
    assert!(matches!(e, CompareError::NotStationary { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.starts_with(
            "the pile's preparation did not become stationary within 7.5 ms (3 windows)"
        ),
        "{msg}"
    );
    assert!(msg.contains("raise prep_max"), "{msg}");
    assert_eq!(e.exit_code(), 1);
    // Too short a cap for three windows is refused up front.
    let p = PipeFallParams {
        prep_max_ms: 50.0,
        ..tall_small(1)
    };
    let e = p.validate().unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert!(e
        .to_string()
        .contains("prep_max = 50 ms must be at least 3 prep_window = 60 ms"));
}

/// A column of a table as text.
fn words(t: &compare::output::CsvTable, name: &str) -> Vec<String> {
    let k = t.column(name).unwrap_or_else(|| panic!("no column {name}"));
    t.rows.iter().map(|r| r[k].clone()).collect()
}

/// The data rows of a CSV (its `# ` parameter lines dropped).
fn data(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect()
}

#[test]
fn geometric_preparation_reproduces_the_outputs_of_before() {
    // Golden data recorded before the dynamic preparation existed, with
    // `compare run pipe-fall --set n=200 --set t_end=5 --set seed=7` (poly,
    // flat walls) and `... --set seed=3 --set w0=0 --set wall=rough`.
    let cases = [
        (
            "geometric_poly",
            PipeFallParams {
                n: 200,
                t_end_ms: 5.0,
                seed: 7,
                prep: Prep::Geometric,
                ..PipeFallParams::default()
            },
        ),
        (
            "geometric_mono_rough",
            PipeFallParams {
                n: 200,
                t_end_ms: 5.0,
                seed: 3,
                w0_mm: 0.0,
                wall: compare::scenario::pipe_fall::params::WallKind::Rough,
                prep: Prep::Geometric,
                ..PipeFallParams::default()
            },
        ),
    ];
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    for (name, p) in cases {
        let dir = tempfile::tempdir().unwrap();
        run(&p, dir.path(), &()).unwrap();
        let g = golden.join(name);
        for f in [
            "energy.csv",
            "centre.csv",
            "velocity.csv",
            "packing.csv",
            "cracks.csv",
            "crack_tracks.csv",
            "spin.csv",
            "snapshots.csv",
        ] {
            assert!(
                data(&dir.path().join(f)) == data(&g.join(f)),
                "{name}/{f} differs from the golden data"
            );
        }
        // The summary gained columns (the preparation's); every old one
        // keeps its value.
        let new = read_csv(&dir.path().join("summary.csv")).unwrap();
        let old = read_csv(&g.join("summary.csv")).unwrap();
        for col in &old.header {
            assert_eq!(
                words(&new, col),
                words(&old, col),
                "{name}: summary column {col}"
            );
        }
        assert_eq!(words(&new, "prep_ms"), vec!["NaN"]);
    }
}

#[test]
fn a_run_interrupted_during_the_preparation_resumes_bit_identical() {
    interrupted_and_resumed(tall_small(4));
}

#[test]
fn a_dem_run_interrupted_during_the_preparation_resumes_bit_identical() {
    // The soft-sphere reference through the same protocol: its exact
    // checkpoint, the preparation's state and the fall's.
    interrupted_and_resumed(PipeFallParams {
        engine: compare::scenario::pipe_fall::params::EngineKind::Dem,
        ..tall_small(2)
    });
}

/// Runs `p` whole, and again stopped at its first checkpoint (during the
/// preparation) and resumed checkpoint by checkpoint; the outputs must be
/// the same bytes.
fn interrupted_and_resumed(p: PipeFallParams) {
    let whole = tempfile::tempdir().unwrap();
    run(&p, whole.path(), &()).unwrap();
    let cut = tempfile::tempdir().unwrap();
    // A checkpoint at the first window's end (20 ms), then stop.
    let opts = RunOptions {
        checkpoint_every_ms: Some(0.5),
        stop_after_checkpoints: Some(1),
        ..RunOptions::default()
    };
    match run_with(&p, cut.path(), &(), &opts).unwrap() {
        RunEnd::Stopped { t_ms, in_prep, .. } => {
            assert!(in_prep);
            assert_eq!(t_ms, 20.0);
        }
        e => panic!("expected a stop during the preparation, got {e:?}"),
    }
    // Resumed checkpoint by checkpoint: through the rest of the
    // preparation's windows, then once in the fall (at 0.5 ms, the
    // interval's next multiple), then to the end.
    let once = RunOptions {
        stop_after_checkpoints: Some(1),
        ..RunOptions::default()
    };
    let mut stops = Vec::new();
    while let RunEnd::Stopped { t_ms, in_prep, .. } = resume(cut.path(), &(), &once).unwrap().1 {
        stops.push((in_prep, t_ms));
        assert!(stops.len() < 100, "{stops:?}");
    }
    assert_eq!(stops.last(), Some(&(false, 0.5)), "{stops:?}");
    assert!(
        stops.iter().all(|&(p, t)| !p || t % 20.0 == 0.0),
        "{stops:?}"
    );
    let (mut a, mut b) = (common::files(whole.path()), common::files(cut.path()));
    a.remove(Path::new("timing.toml"));
    b.remove(Path::new("timing.toml"));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "different sets of files"
    );
    for (name, bytes) in &a {
        assert!(
            bytes == &b[name],
            "{} differs after the resume",
            name.display()
        );
    }
}
