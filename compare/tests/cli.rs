//! The `compare` command as a user meets it: listings, parameter errors
//! (exit status 2, one line naming the key, value and range), the collapse
//! error without the TC model (exit status 1, one line suggesting t_c), and
//! sweeps whose summary does not depend on the number of threads.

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

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn list_names_pipe_fall() {
    let o = compare(&["list"]);
    assert!(o.status.success());
    let s = stdout(&o);
    // One line per scenario, each "name  description".
    assert_eq!(s.lines().count(), compare::scenario::all().len(), "{s}");
    assert!(s.lines().any(|l| l.starts_with("pipe-fall ")), "{s}");
    assert!(s.lines().all(|l| l.split_whitespace().count() > 1), "{s}");
}

#[test]
fn params_lists_every_key_with_its_default() {
    let o = compare(&["params", "pipe-fall"]);
    assert!(o.status.success());
    let s = stdout(&o);
    for key in [
        "eps", "eps_w", "mu", "mu_w", "beta0", "beta0_w", "n", "w0", "width", "v_rms", "t_end",
        "ed_t_c", "seed", "sample",
    ] {
        assert!(
            s.lines().any(|l| l.split_whitespace().next() == Some(key)),
            "{key} missing:\n{s}"
        );
    }
    assert!(
        s.lines()
            .any(|l| l.starts_with("eps ") && l.contains("0.98")),
        "{s}"
    );
}

#[test]
fn unknown_key_is_exit_2_with_one_line() {
    let o = compare(&[
        "run",
        "pipe-fall",
        "--set",
        "epz=0.9",
        "--out",
        "/nonexistent/never",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.starts_with(
            "error: unknown parameter 'epz' for scenario pipe-fall; known parameters: n, "
        ),
        "{e}"
    );
}

#[test]
fn bad_values_are_exit_2_naming_key_value_and_range() {
    for (arg, msg) in [
        (
            "eps=1.5",
            "error: bad value '1.5' for parameter 'eps': expected a number in [0, 1]",
        ),
        (
            "n=lots",
            "error: bad value 'lots' for parameter 'n': expected a whole number in [1, 20000]",
        ),
        (
            "ed_t_c=-1",
            "error: bad value '-1' for parameter 'ed_t_c': expected a number in [0, 1] s",
        ),
        (
            "grey=pink",
            "error: bad value 'pink' for parameter 'grey': expected one of log, linear",
        ),
        ("eps", "error: malformed argument 'eps': expected key=value"),
        (
            "w0=0.6",
            "error: inconsistent parameters: w0 = 0.6 mm must be below d0 / 2 = 0.5 mm",
        ),
    ] {
        let o = compare(&[
            "run",
            "pipe-fall",
            "--set",
            arg,
            "--out",
            "/nonexistent/never",
        ]);
        assert_eq!(o.status.code(), Some(2), "{arg}");
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.starts_with(msg), "{arg}: {e}");
    }
    let o = compare(&["run", "pipe-flow"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.starts_with("error: unknown scenario 'pipe-flow'; known scenarios: ")
            && e.contains("pipe-fall"),
        "{e}"
    );
}

#[test]
fn collapse_without_tc_is_exit_1_suggesting_t_c() {
    // eps = 0.3 without the TC model: the dense packing collapses at once
    // (the event rate crosses the engine's guard within nanoseconds).
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let o = compare(&[
        "run",
        "pipe-fall",
        "--quiet",
        "--set",
        "n=200",
        "--set",
        "t_end=5",
        "--set",
        "eps=0.3",
        "--set",
        "ed_t_c=0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.starts_with("error: the run collapsed (ed_t_c = 0 s): inelastic collapse"),
        "{e}"
    );
    assert!(
        e.trim_end()
            .ends_with("rerun with --set ed_t_c=1e-8 to switch the TC model on"),
        "{e}"
    );
}

#[test]
fn a_small_run_prints_its_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = compare(&[
        "run",
        "pipe-fall",
        "--set",
        "n=100",
        "--set",
        "t_end=1ms",
        "--set",
        "sample=0.25",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(
        s.starts_with("pipe-fall: 100 disks (w0 = 0.2 mm) to 1 ms: "),
        "{s}"
    );
    for part in ["events", "wall time", "cracks", "broke along", "outputs in"] {
        assert!(s.contains(part), "{part} missing:\n{s}");
    }
    assert!(out.join("params.toml").exists());
}

#[test]
fn sweep_summary_does_not_depend_on_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut tables = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let o = compare(&[
            "sweep",
            "pipe-fall",
            "--quiet",
            "--grid",
            "eps=0.9,0.99",
            "--grid",
            "mu=0.2,5",
            "--set",
            "n=100",
            "--set",
            "t_end=1",
            "--threads",
            threads,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(
            stdout(&o).starts_with("sweep pipe-fall: 4 of 4 points"),
            "{}",
            stdout(&o)
        );
        let t = compare::output::read_csv(&out.join("summary.csv")).unwrap();
        assert_eq!(t.rows.len(), 4);
        assert_eq!(&t.header[..5], &["point", "folder", "eps", "mu", "status"]);
        assert!(t.rows.iter().all(|r| r[4] == "ok"));
        // The header carries the resolved base parameters and the grid.
        assert!(
            t.params.contains("n = 100") && t.params.contains("seed = 1"),
            "{}",
            t.params
        );
        assert!(
            t.params.contains("eps = [\"0.9\", \"0.99\"]"),
            "{}",
            t.params
        );
        // One folder per point, each with its own parameters.
        let folder = out.join(&t.rows[3][1]);
        let p = std::fs::read_to_string(folder.join("params.toml")).unwrap();
        assert!(p.contains("eps = 0.99") && p.contains("mu = 5.0"), "{p}");
        tables.push(std::fs::read_to_string(out.join("summary.csv")).unwrap());
    }
    assert_eq!(tables[0], tables[1]);
}

#[test]
fn sweep_with_a_bad_grid_value_runs_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = compare(&[
        "sweep",
        "pipe-fall",
        "--grid",
        "eps=0.9,2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).starts_with("error: bad value '2' for parameter 'eps'"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

#[test]
fn binary_collision_runs_on_defaults_and_prints_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bc");
    let started = std::time::Instant::now();
    let o = compare(&["run", "binary-collision", "--out", out.to_str().unwrap()]);
    let wall = started.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    // The side-by-side table: a values block with every source and a
    // discrepancy block with every metric.
    for needle in [
        "observable",
        "ED",
        "DEM",
        "rapier-native",
        "analytic",
        "DEM vs ED",
        "max_rel_err",
        "l2",
        "final_rel_err",
        "Walton: sticking up to psi = 63.20 deg",
    ] {
        assert!(s.contains(needle), "{needle} missing:\n{s}");
    }
    // 18 angles times three engines of one impact each: well under a
    // second of work (measured 0.05 s); 30 s would mean something hangs.
    assert!(wall < 30.0, "{wall} s");
    for f in ["params.toml", "sweep.csv", "metrics.csv", "sweep_beta.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
}

#[test]
fn json_is_one_object_with_metrics_parameters_seed_versions_finals() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("j");
    let o = compare(&[
        "run",
        "binary-collision",
        "--set",
        "n_psi=4",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert_eq!(s.lines().count(), 1, "{s}");
    let j: serde_json::Value = serde_json::from_str(&s).unwrap();
    assert_eq!(j["scenario"], "binary-collision");
    assert_eq!(j["parameters"]["n_psi"], 4);
    assert!(j["seed"].is_null(), "binary collisions have no randomness");
    assert!(j["versions"]["rapier2d-f64"]
        .as_str()
        .unwrap()
        .starts_with("0.35"));
    let metrics = j["metrics"].as_array().unwrap();
    assert!(metrics.iter().any(|m| m["source"] == "DEM"
        && m["reference"] == "ED"
        && m["observable"] == "eps"
        && m["kind"] == "max_abs_err"
        && m["value"].as_f64().unwrap() < 0.05));
    let finals = j["final_values"].as_array().unwrap();
    assert!(finals
        .iter()
        .any(|f| f["source"] == "analytic" && f["observable"] == "eps" && f["value"] == 0.98));
}

#[test]
fn scenario_files_run_and_reject_unknown_keys() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("case.toml");
    std::fs::write(
        &file,
        "scenario = \"binary-collision\"\nn_psi = 3\neps = 0.9\ndem_t_c = \"2us\"\n",
    )
    .unwrap();
    let out = dir.path().join("o");
    let o = compare(&[
        "run",
        file.to_str().unwrap(),
        "--set",
        "mu=0.3",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(j["parameters"]["eps"], 0.9);
    assert_eq!(j["parameters"]["mu"], 0.3);
    assert_eq!(j["parameters"]["dem_t_c"], 2e-6);
    // The params.toml a run writes is itself a scenario file.
    let again = compare(&[
        "run",
        out.join("params.toml").to_str().unwrap(),
        "--json",
        "--out",
        dir.path().join("o2").to_str().unwrap(),
    ]);
    assert!(again.status.success(), "{}", stderr(&again));
    let k: serde_json::Value = serde_json::from_str(&stdout(&again)).unwrap();
    assert_eq!(j["parameters"], k["parameters"]);
    assert_eq!(j["metrics"], k["metrics"]);

    std::fs::write(&file, "scenario = \"binary-collision\"\nepz = 0.9\n").unwrap();
    let o = compare(&["run", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.starts_with(&format!(
            "error: in scenario file {}: unknown parameter 'epz' for scenario binary-collision; known parameters: eps,",
            file.display()
        )),
        "{e}"
    );
    std::fs::write(&file, "eps = 0.9\n").unwrap();
    let o = compare(&["run", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no scenario key"), "{}", stderr(&o));
}

#[test]
fn converge_fits_the_order_of_the_discrepancy() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let o = compare(&[
        "converge",
        "binary-collision",
        "--tc",
        "1e-5,1e-6,1e-7",
        "--set",
        "native=false",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let order = |obs: &str| {
        j["orders"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["observable"] == obs && r["kind"] == "max_abs_err")
            .unwrap()["order"]
            .as_f64()
            .unwrap()
    };
    let field = |obs: &str, key: &str| {
        j["orders"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["observable"] == obs && r["kind"] == "max_abs_err")
            .unwrap()[key]
            .clone()
    };
    // The normal's turn v_t t_c / (a_1 + a_2) dominates eps: first order
    // (measured 0.97). The Coulomb cap's beta deviation is scale-free: no
    // convergence (measured 0.01), and flagged as a plateau (tail order
    // 0.00, below 1/4); eps is not (tail 0.96).
    assert!((order("eps") - 1.0).abs() < 0.15, "{}", order("eps"));
    assert!(order("beta").abs() < 0.1, "{}", order("beta"));
    assert_eq!(field("eps", "plateau"), serde_json::json!(false));
    assert_eq!(field("beta", "plateau"), serde_json::json!(true));
    assert!(field("beta", "tail_order").as_f64().unwrap().abs() < 0.1);
    assert_eq!(j["runs"].as_array().unwrap().len(), 3);
    let csv = std::fs::read_to_string(out.join("converge.csv")).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.starts_with("sweep,beta,max_abs_err,") && l.ends_with(",yes")),
        "{csv}"
    );
}

#[test]
fn a_pipe_fall_params_toml_reruns_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let o = compare(&[
        "run",
        "pipe-fall",
        "--set",
        "n=30",
        "--set",
        "width=5.2",
        "--set",
        "t_end=1",
        "--set",
        "sample=0.5",
        "--set",
        "seed=7",
        "--set",
        "wall=rough",
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let b = dir.path().join("b");
    let again = compare(&[
        "run",
        a.join("params.toml").to_str().unwrap(),
        "--quiet",
        "--out",
        b.to_str().unwrap(),
    ]);
    assert!(again.status.success(), "{}", stderr(&again));
    // The same parameters give the same bytes in every table and in the
    // parameters file (timing.toml holds wall-clock times).
    let mut compared = 0;
    for entry in std::fs::read_dir(&a).unwrap() {
        let name = entry.unwrap().file_name();
        let name = name.to_str().unwrap();
        if name.ends_with(".csv") || name == "params.toml" {
            let x = std::fs::read(a.join(name)).unwrap();
            let y = std::fs::read(b.join(name)).unwrap();
            assert!(x == y, "{name} differs");
            compared += 1;
        }
    }
    assert!(compared >= 3, "only {compared} files compared");
}

/// The value of `column` in a pipe-fall run's summary.csv.
fn pipe_summary(dir: &std::path::Path, column: &str) -> String {
    let t = compare::output::read_csv(&dir.join("summary.csv")).unwrap();
    let k = t.header.iter().position(|h| h == column).unwrap();
    t.rows[0][k].clone()
}

#[test]
fn the_neighbour_searches_give_the_same_pipe_fall() {
    let dir = tempfile::tempdir().unwrap();
    let mut out = Vec::new();
    for search in ["cells", "lists"] {
        let d = dir.path().join(search);
        let o = compare(&[
            "run",
            "pipe-fall",
            "--set",
            "n=200",
            "--set",
            "width=10.1",
            "--set",
            "t_end=5",
            // From the packing as built: a dynamic preparation's 1e5
            // collisions amplify the searches' round-off differences
            // (a hard-disk pile is chaotic) into different trajectories.
            "--set",
            "prep=geometric",
            "--set",
            &format!("search={search}"),
            "--quiet",
            "--out",
            d.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let params = std::fs::read_to_string(d.join("params.toml")).unwrap();
        assert!(
            params.contains(&format!("search = \"{search}\"")),
            "{params}"
        );
        out.push(d);
    }
    // Cell crossings and shell exits differ (they are bookkeeping), the
    // collisions do not: both searches find the same contacts, and the
    // trajectories differ only by when a disk is brought up to date
    // (round-off). Measured: 3947 collisions each, the same dissipated
    // energy to all 17 digits.
    assert_ne!(
        pipe_summary(&out[0], "events"),
        pipe_summary(&out[1], "events")
    );
    assert_eq!(
        pipe_summary(&out[0], "collisions"),
        pipe_summary(&out[1], "collisions")
    );
    let e: Vec<f64> = out
        .iter()
        .map(|d| pipe_summary(d, "e_diss_J_m").parse().unwrap())
        .collect();
    // Relative 1e-12: round-off accumulated over 4e3 collisions, far
    // below any physical difference.
    assert!((e[0] - e[1]).abs() < 1e-12 * e[0], "{e:?}");
}

#[test]
fn converge_pipe_fall_runs_both_engines_at_each_contact_duration() {
    // A small pipe (200 disks, 5.2 mm, 10 ms) at two DEM contact
    // durations; converge sets engine = both itself.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let o = compare(&[
        "converge",
        "pipe-fall",
        "--tc",
        "1e-4,3e-5",
        "--set",
        "n=200",
        "--set",
        "width=5.2",
        "--set",
        "t_end=10",
        "--quiet",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let order = |obs: &str| {
        j["orders"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["observable"] == obs && r["kind"] == "max_abs_err")
            .and_then(|r| r["order"].as_f64())
            .unwrap_or_else(|| panic!("no order for {obs}: {j}"))
    };
    // At dem_t_c = 1e-4 s a contact lasts a tenth of a millisecond, ten
    // times the ED's fastest collision intervals, and the DEM's pile lags
    // by 0.08 mm more than the ED's at 10 ms (six times the ED's own seed
    // spread, tests/pipe_fall_both.rs); at 3e-5 s that gap has closed to
    // the spread. So the lag's and the wall layer's discrepancies shrink:
    // a positive order (measured 3.5 and 1.3).
    assert!(order("com_lag") > 0.0, "{j}");
    assert!(order("vy_wall") > 0.0, "{j}");
    for t in ["tc_1e-4", "tc_3e-5"] {
        assert!(out.join(t).join("metrics.csv").exists(), "{t}");
        assert!(out.join(t).join("dem").join("summary.csv").exists(), "{t}");
    }
    assert!(out.join("converge.csv").exists());
}

/// The keys renamed so that one key means one quantity everywhere (the
/// event-driven TC duration `ed_t_c`, the DEM contact duration `dem_t_c`
/// and its steps `dem_dt_fraction`, free-fall's initial spin `spin0`):
/// the old spellings still work for one release and give the same
/// parameters as the new ones; a run given one warns once, in one line on
/// standard error that names the new key.
#[test]
fn old_key_spellings_work_with_a_deprecation_warning() {
    for (scenario, old, new, value) in [
        ("pipe-fall", "t_c", "ed_t_c", "2e-8"),
        ("short-fall", "t_c", "ed_t_c", "2e-8"),
        ("cooling", "t_c", "ed_t_c", "2e-8"),
        ("binary-collision", "t_c", "dem_t_c", "2e-6"),
        ("chung-ooi", "dt_fraction", "dem_dt_fraction", "60"),
        ("free-fall", "w0", "spin0", "3"),
        ("stack", "t_c", "dem_t_c", "2e-6"),
        ("wall-friction", "dt_fraction", "dem_dt_fraction", "60"),
    ] {
        let s = compare::scenario::find(scenario).unwrap();
        let resolved = |key: &str| s.resolved(&[(key.to_string(), value.to_string())]).unwrap();
        assert_eq!(resolved(old), resolved(new), "{scenario}: {old} and {new}");
        assert_ne!(
            resolved(new),
            s.resolved(&[]).unwrap(),
            "{scenario}: {new} unused"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let o = compare(&[
        "run",
        "free-fall",
        "--set",
        "w0=3",
        "--set",
        "samples=2",
        "--quiet",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "warning: parameter 'w0' is deprecated and will be removed in the next release; use 'spin0' (initial spin, rad/s)\n"
    );
}
