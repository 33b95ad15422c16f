//! Units and provenance on every output (docs/output-formats.md, "Column
//! names" and "Provenance"): a tiny run of every scenario (the scenario
//! files of `tests/config/good/`) writes CSVs whose every column follows
//! the naming rule and whose comment block carries the schema version and
//! the source revision; its `params.toml` carries them too and reruns the
//! run; the JSON objects the CLI prints carry them and a unit for every
//! parameter.

use compare::output::provenance::{OUTPUT_SCHEMA, SOURCE_REVISION};
use compare::output::read_csv;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The unit suffixes a dimensional column may end with (the units with
/// `/` written `_`), as docs/output-formats.md lists them.
const UNIT_SUFFIXES: [&str; 15] = [
    "s", "ms", "us", "m", "mm", "nm", "m_s", "rad_s", "J", "J_m", "Pa", "N", "deg", "Hz", "T0",
];

/// The dimensionless columns (no unit suffix), as docs/output-formats.md
/// lists them: counts, fractions, ratios, identifiers, words, and the
/// long-format `value`, whose unit is in its row's `unit` column.
const DIMENSIONLESS: [&str; 81] = [
    // fractions, coefficients, ratios, correlations
    "phi",
    "phi_bulk",
    "phi_whole",
    "phi_core",
    "phi_end",
    "phi_start",
    "profile_diff",
    "eps",
    "eps_in",
    "beta",
    "size_ratio",
    "tau",
    "Z",
    "balance_rel",
    "max_balance_rel",
    "max_overlap_rel",
    "hydrostatic_max_rel_err",
    "hydrostatic_max_z",
    "prep_chi2",
    "c_neighbour",
    "c_active",
    "spin_neighbour",
    "spin_active",
    "arch_spin",
    // counts, activities, identifiers
    "n",
    "n_present",
    "id",
    "track",
    "collisions",
    "collisions_window",
    "activity",
    "activity_mean",
    "activity_max",
    "activity_median",
    "active_pairs",
    "disks_above",
    "disks_below",
    "cracks",
    "bands",
    "arch",
    "counted",
    "samples",
    "events",
    "exits",
    "prep_windows",
    "prep_collisions",
    "hydrostatic_slices",
    "arch_samples",
    "points",
    "front_reached",
    "runs",
    "ed_events",
    "dem_steps",
    "ed_exits",
    "dem_exits",
    // summary values of the ensembles: ratios, collision factors
    "ed_balance_rel",
    "ed_max_overlap_rel",
    "e_diss_end_dem_over_ed",
    "e_diss_end_dem_over_ed_sem",
    "t_tr_end_dem_over_ed",
    "t_tr_end_dem_over_ed_sem",
    "collisions_end_dem_over_ed",
    "collisions_end_dem_over_ed_sem",
    "z_enskog",
    "z_mean_ed",
    "z_mean_ed_sem",
    "z_mean_dem",
    "z_mean_dem_minus_ed",
    "z_mean_dem_minus_ed_sem",
    // words and the long format of metrics.csv
    "phase",
    "series",
    "observable",
    "unit",
    "source",
    "reference",
    "metric",
    "value",
    "point",
    "folder",
    "status",
    "plateau",
];

/// The sources a comparison's column names end with before the unit.
const SOURCES: [&str; 4] = ["ED", "DEM", "rapier-native", "analytic"];

/// `name` without a trailing sample-time tag `_<t>ms` (summary values at
/// a panel time, `activity_2ms`), if it has one.
fn without_time_tag(name: &str) -> &str {
    if let Some(body) = name.strip_suffix("ms") {
        if let Some(k) = body.rfind('_') {
            let t = &body[k + 1..];
            if !t.is_empty() && t.parse::<f64>().is_ok() && !t.contains('e') {
                return &body[..k];
            }
        }
    }
    name
}

/// Whether a column name follows the rule: it ends in a unit suffix, or
/// it is dimensionless, alone or followed by a source.
fn follows_rule(name: &str) -> bool {
    let base = without_time_tag(name);
    let has_unit = UNIT_SUFFIXES.iter().any(|u| {
        base.strip_suffix(u)
            .and_then(|b| b.strip_suffix('_'))
            .is_some_and(|b| !b.is_empty())
    });
    let dimensionless = |b: &str| DIMENSIONLESS.contains(&b);
    has_unit
        || dimensionless(base)
        || SOURCES.iter().any(|s| {
            base.strip_suffix(s)
                .and_then(|b| b.strip_suffix('_'))
                .is_some_and(dimensionless)
        })
}

fn good_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/config/good");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Every CSV under `dir`.
fn csvs(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(csvs(&p));
        } else if p.extension().is_some_and(|x| x == "csv") {
            out.push(p);
        }
    }
    out
}

fn provenance_of_toml(text: &str) -> (i64, String) {
    let t: toml::Table = text.parse().unwrap();
    let p = t["provenance"].as_table().unwrap();
    (
        p["schema_version"].as_integer().unwrap(),
        p["source_revision"].as_str().unwrap().to_string(),
    )
}

#[test]
fn the_rule_accepts_units_and_listed_names_only() {
    for ok in [
        "t_ms",
        "vy_com_m_s",
        "spin1_DEM_rad_s",
        "eps_rapier-native",
        "activity_0.222222ms",
        "vy_wall_m_s_2ms",
        "cracks_1ms",
        "T_tr_ED_T0",
    ] {
        assert!(follows_rule(ok), "{ok}");
    }
    for bad in ["vy", "vy_cm", "spin_ED", "vy_wall_2ms", "_mm", "x_ms_ED"] {
        assert!(!follows_rule(bad), "{bad}");
    }
}

#[test]
fn every_scenario_writes_units_and_provenance_and_reruns_from_params_toml() {
    let root = tempfile::tempdir().unwrap();
    let want = (OUTPUT_SCHEMA, SOURCE_REVISION.to_string());
    let mut wrong = Vec::new();
    let mut scenarios = Vec::new();
    for file in good_files() {
        let (s, set) = compare::cli::resolve(file.to_str().unwrap(), &[]).unwrap();
        let out = root.path().join(file.file_stem().unwrap());
        let c = s.run_comparison(&set, &out, &()).unwrap();
        scenarios.push(s.name().to_string());
        let files = csvs(&out);
        assert!(!files.is_empty(), "{}: no CSV", file.display());
        for csv in files {
            let t = read_csv(&csv).unwrap();
            if t.provenance.as_ref() != Some(&want) {
                wrong.push(format!("{}: provenance {:?}", csv.display(), t.provenance));
            }
            for h in t.header.iter().filter(|h| !follows_rule(h)) {
                wrong.push(format!("{}: column {h}", csv.display()));
            }
        }
        // params.toml: the provenance table, and a scenario file that gives
        // the same parameters again.
        let params = out.join("params.toml");
        let text = std::fs::read_to_string(&params).unwrap();
        let (v, r) = provenance_of_toml(&text);
        assert_eq!((v as u32, r), want, "{}", params.display());
        let (again, set_again) = compare::cli::resolve(params.to_str().unwrap(), &[]).unwrap();
        assert_eq!(again.name(), s.name());
        assert_eq!(
            again.resolved(&set_again).unwrap(),
            s.resolved(&set).unwrap(),
            "{}: params.toml does not rerun its run",
            params.display()
        );
        // The JSON object `compare run --json` prints.
        let j = c.to_json();
        assert_eq!(j["schema_version"], OUTPUT_SCHEMA);
        assert_eq!(j["source_revision"], SOURCE_REVISION);
        for (k, v) in j["parameters"].as_object().unwrap() {
            let unit = &j["units"][k];
            let ok = if v.is_number() {
                unit.as_str().is_some_and(|u| !u.is_empty())
            } else {
                unit == ""
            };
            assert!(ok, "{}: parameter {k} has unit {unit}", s.name());
        }
        // Its summary fields (the columns of a sweep's summary.csv): the
        // final values and metrics with their units, the others by the
        // rule.
        let fields: std::collections::BTreeMap<String, String> =
            c.summary().fields.into_iter().collect();
        let suffix = |u: &serde_json::Value| match u.as_str().unwrap() {
            "" => String::new(),
            u => format!("_{}", u.replace('/', "_")),
        };
        for f in j["final_values"].as_array().unwrap() {
            let name = format!(
                "{}.{}.{}{}",
                f["series"].as_str().unwrap(),
                f["observable"].as_str().unwrap(),
                f["source"].as_str().unwrap(),
                suffix(&f["unit"])
            );
            if !fields.contains_key(&name) {
                wrong.push(format!("{}: no field {name}", s.name()));
            }
        }
        for m in j["metrics"].as_array().unwrap() {
            let kind = m["kind"].as_str().unwrap();
            let unit = if kind.contains("rel") {
                String::new()
            } else {
                suffix(&m["unit"])
            };
            let name = format!(
                "{}.{}.{}_vs_{}.{kind}{unit}",
                m["series"].as_str().unwrap(),
                m["observable"].as_str().unwrap(),
                m["source"].as_str().unwrap(),
                m["reference"].as_str().unwrap(),
            );
            if !fields.contains_key(&name) {
                wrong.push(format!("{}: no field {name}", s.name()));
            }
        }
        for k in fields
            .keys()
            .filter(|k| !k.contains('.') && !follows_rule(k))
        {
            wrong.push(format!("{}: summary field {k}", s.name()));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    for s in compare::scenario::all() {
        assert!(
            scenarios.iter().any(|n| n == s.name()),
            "{} not run",
            s.name()
        );
    }
}

#[test]
fn a_rerun_from_params_toml_writes_the_same_tables() {
    let dir = tempfile::tempdir().unwrap();
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/config/good/pipe_fall_tiny.toml");
    let bin = env!("CARGO_BIN_EXE_compare");
    let run = |arg: &Path, out: &Path| {
        let o = Command::new(bin)
            .args(["run", arg.to_str().unwrap(), "--quiet", "--out"])
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run(&file, &a);
    run(&a.join("params.toml"), &b);
    for name in ["params.toml", "centre.csv", "snapshots.csv", "summary.csv"] {
        assert!(
            std::fs::read(a.join(name)).unwrap() == std::fs::read(b.join(name)).unwrap(),
            "{name} differs after a rerun from params.toml"
        );
    }
}

#[test]
fn the_cli_s_json_objects_carry_the_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_compare");
    let json = |args: &[&str]| -> serde_json::Value {
        let o = Command::new(bin).args(args).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let out = dir.path().join("run");
    let run = json(&[
        "run",
        "free-fall",
        "--set",
        "t_end=2",
        "--set",
        "samples=4",
        "--set",
        "native=false",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let out = dir.path().join("converge");
    let converge = json(&[
        "converge",
        "free-fall",
        "--tc",
        "1e-5,1e-6",
        "--set",
        "t_end=2",
        "--set",
        "samples=4",
        "--set",
        "native=false",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    for j in [&run, &converge, &converge["runs"][0]] {
        assert_eq!(j["schema_version"], OUTPUT_SCHEMA, "{j}");
        assert_eq!(j["source_revision"], SOURCE_REVISION, "{j}");
    }
    assert_eq!(run["units"]["t_end"], "ms", "{run}");
    assert_eq!(run["units"]["native"], "", "{run}");
}
