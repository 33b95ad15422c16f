//! Scenario files as users write them, through the entry point of
//! `compare run FILE.toml` (`compare::cli::resolve`).
//!
//! - `tests/config/bad/*.toml`: one file per kind of error (unknown key or
//!   scenario, malformed TOML, wrong type, out-of-range values, inconsistent
//!   combinations). Each starts with `# expect: MESSAGE`, where `{path}`
//!   stands for the file's path; resolving the file must fail with exactly
//!   that message and with a bad-input exit status (2).
//! - `tests/config/good/*.toml`: tiny runs (a few disks, a few ms) of each
//!   scenario; each must resolve and run to the end.

use std::path::{Path, PathBuf};

fn files(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("config")
        .join(kind);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// The `# expect: ` line of a bad file, with `{path}` filled in.
fn expected(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let first = text.lines().next().unwrap_or("");
    let msg = first
        .strip_prefix("# expect: ")
        .unwrap_or_else(|| panic!("{} has no first line '# expect: ...'", path.display()));
    msg.replace("{path}", &path.display().to_string())
}

#[test]
fn every_bad_file_fails_with_its_message() {
    let bad = files("bad");
    // One file per kind of error listed in the module docs: fewer means
    // the folder was not found or lost files.
    assert!(bad.len() >= 25, "only {} bad files", bad.len());
    let mut wrong = Vec::new();
    for path in &bad {
        let want = expected(path);
        match compare::cli::resolve(path.to_str().unwrap(), &[]) {
            Ok(_) => wrong.push(format!("{}: accepted", path.display())),
            Err(e) => {
                let got = e.to_string();
                if got != want {
                    wrong.push(format!(
                        "{}:\n  expected: {want}\n  got:      {got}",
                        path.display()
                    ));
                }
                if e.exit_code() != 2 {
                    wrong.push(format!(
                        "{}: exit status {}, expected 2 (bad input)",
                        path.display(),
                        e.exit_code()
                    ));
                }
                // The CLI prints the message as one line.
                if got.contains('\n') {
                    wrong.push(format!("{}: message spans lines", path.display()));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn every_good_file_runs() {
    let good = files("good");
    let names: Vec<String> = compare::scenario::all()
        .iter()
        .map(|s| s.name().to_string())
        .collect();
    let mut covered = Vec::new();
    let root = std::env::temp_dir().join(format!("config-files-good-{}", std::process::id()));
    for path in &good {
        let (s, set) = compare::cli::resolve(path.to_str().unwrap(), &[])
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let out = root.join(path.file_stem().unwrap());
        let c = s
            .run_comparison(&set, &out, &())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        // A run that ends has written its parameters and reports itself.
        assert!(
            out.join("params.toml").is_file(),
            "{}: no params.toml",
            path.display()
        );
        assert_eq!(c.to_json()["scenario"], s.name());
        covered.push(s.name().to_string());
    }
    let _ = std::fs::remove_dir_all(&root);
    for n in &names {
        assert!(covered.contains(n), "no good scenario file runs {n}");
    }
}

/// The parameters a run writes (`params.toml`: `scenario` and the resolved
/// parameters) are a scenario file that gives the same parameters again,
/// with the largest seed too, and a `--set` value overrides the file's
/// setting of its parameter in the file's spelling (`t_end_ms` by
/// `t_end`) instead of being refused as a second spelling.
#[test]
fn params_toml_reruns_its_run() {
    let max_seed = [("seed".to_string(), "9223372036854775807".to_string())];
    for s in compare::scenario::all() {
        let set: &[(String, String)] = if s.params().iter().any(|p| p.key == "seed") {
            &max_seed
        } else {
            &[]
        };
        let toml = s.resolved(set).unwrap();
        let text = format!("scenario = \"{}\"\n{toml}", s.name());
        let (again, set2) = compare::cli::resolve_text(&text, Path::new("params.toml"), &[])
            .unwrap_or_else(|e| panic!("{}: {e}", s.name()));
        assert_eq!(again.resolved(&set2).unwrap(), toml, "{}", s.name());
    }
    let pipe = compare::scenario::find("pipe-fall").unwrap();
    let text = format!("scenario = \"pipe-fall\"\n{}", pipe.resolved(&[]).unwrap());
    let over = [("t_end".to_string(), "10".to_string())];
    let (s, set) = compare::cli::resolve_text(&text, Path::new("params.toml"), &over).unwrap();
    assert!(s.resolved(&set).unwrap().contains("t_end_ms = 10.0"));
}
