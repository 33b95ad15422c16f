//! Fuzzing scenario parsing through the entry points of `compare run`:
//! `compare::cli::resolve_text` (a scenario file's text, what
//! `compare run FILE.toml` reads) and `compare::cli::resolve` (a scenario
//! name with `--set key=value` arguments).
//!
//! Inputs: arbitrary strings, TOML-like lines, and `key = value` pairs whose
//! keys are mostly real ones of a real scenario and whose values are
//! numbers, edge cases (NaN, inf, 1e309, huge integers, unit suffixes of
//! either dimension) or arbitrary text. No input may panic; every refusal
//! is bad input (exit status 2) with a one-line message; every accepted
//! setting gives parameters that can be written out (`Scenario::resolved`).
//!
//! Bounded: a few hundred cases of parsing only (nothing runs), well
//! under a second in release.

use compare::cli::{resolve, resolve_text};
use compare::CompareError;
use proptest::prelude::*;
use std::path::Path;

fn names() -> Vec<&'static str> {
    compare::scenario::all().iter().map(|s| s.name()).collect()
}

/// The `--set` keys of every scenario, with a few that no scenario has.
fn keys() -> Vec<String> {
    let mut k: Vec<String> = compare::scenario::all()
        .iter()
        .flat_map(|s| s.params().into_iter().map(|p| p.key.to_string()))
        .collect();
    k.sort();
    k.dedup();
    k.extend(["scenario", "", "eps ", "n.x", "\u{e9}ps"].map(String::from));
    k
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e3..1e3f64).prop_map(|x| x.to_string()),
        (0u64..2_000_000).prop_map(|n| n.to_string()),
        any::<i64>().prop_map(|n| n.to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        prop::sample::select(vec![
            "nan",
            "NaN",
            "inf",
            "-inf",
            "1e309",
            "-0",
            "99999999999999999999999",
            "1e-5s",
            "3mm",
            "45ms",
            "2um",
            "1h",
            "s",
            "e",
            "1e",
            "true",
            "false",
            "log",
            "linear",
            "binary_heap",
            "calendar",
            " 0.5 ",
        ])
        .prop_map(String::from),
        ".{0,12}",
    ]
}

/// A bad-input error: exit status 2, one line.
fn check_refusal(e: &CompareError) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert_eq!(e.exit_code(), 2, "not bad input: {}", msg);
    prop_assert!(!msg.is_empty());
    prop_assert!(!msg.contains('\n'), "message spans lines: {}", msg);
    Ok(())
}

/// Accepted settings must give parameters the run can write out.
fn check_accepted(r: &compare::cli::Resolved) -> Result<(), TestCaseError> {
    let (s, set) = r;
    prop_assert!(s.check(set).is_ok());
    let toml = s.resolved(set);
    prop_assert!(toml.is_ok(), "{:?}", set);
    // The parameters written out are a scenario file that gives the same
    // parameters again (docs/output-formats.md, "Bounds and round trips").
    let toml = toml.unwrap();
    let text = format!("scenario = \"{}\"\n{toml}", s.name());
    let again = resolve_text(&text, Path::new("params.toml"), &[]);
    prop_assert!(again.is_ok(), "{:?} -> {}: {:?}", set, toml, again.err());
    let (s2, set2) = again.unwrap();
    prop_assert_eq!(s2.resolved(&set2).ok(), Some(toml));
    Ok(())
}

fn toml_quote(v: &str) -> String {
    format!("{v:?}")
}

/// `cases` cases from a fixed seed (the same inputs on every run, so CI is
/// reproducible), without regression files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0xC0F16),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn arbitrary_text_never_panics(text in any::<String>()) {
        match resolve_text(&text, Path::new("fuzz.toml"), &[]) {
            Ok(r) => check_accepted(&r)?,
            Err(e) => check_refusal(&e)?,
        }
    }

    #[test]
    fn toml_like_lines_never_panic(
        lines in prop::collection::vec("[a-z_\"= .\\[\\]{}0-9#\\-]{0,24}", 0..6),
        name in prop::sample::select(names()),
    ) {
        let text = format!("scenario = \"{name}\"\n{}", lines.join("\n"));
        match resolve_text(&text, Path::new("fuzz.toml"), &[]) {
            Ok(r) => check_accepted(&r)?,
            Err(e) => check_refusal(&e)?,
        }
    }

    #[test]
    fn key_value_pairs_never_panic(
        name in prop::sample::select(names()),
        pairs in prop::collection::vec((prop::sample::select(keys()), value()), 0..5),
        quoted in any::<bool>(),
    ) {
        // As --set arguments.
        let set: Vec<String> = pairs.iter().map(|(k, v)| format!("{k}={v}")).collect();
        match resolve(name, &set) {
            Ok(r) => check_accepted(&r)?,
            Err(e) => check_refusal(&e)?,
        }
        // As a scenario file: values quoted (strings pass through as on the
        // command line) or bare (TOML numbers, words: maybe not TOML).
        let mut text = format!("scenario = \"{name}\"\n");
        for (k, v) in &pairs {
            let v = if quoted { toml_quote(v) } else { v.clone() };
            text.push_str(&format!("{} = {v}\n", toml_quote(k)));
        }
        match resolve_text(&text, Path::new("fuzz.toml"), &[]) {
            Ok(r) => check_accepted(&r)?,
            Err(e) => check_refusal(&e)?,
        }
    }

    #[test]
    fn malformed_set_arguments_never_panic(arg in ".{0,24}", name in prop::sample::select(names())) {
        match resolve(name, &[arg]) {
            Ok(r) => check_accepted(&r)?,
            Err(e) => check_refusal(&e)?,
        }
    }
}
