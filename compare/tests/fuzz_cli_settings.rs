//! Fuzzing the settings of every scenario as `compare run FILE.toml --set
//! key=value ...` reads them, structured where `tests/fuzz_config.rs`
//! (arbitrary text, flat `key = value` lines, a file or `--set` alone) is
//! not: TOML documents built as values — known and unknown keys, numbers of
//! every magnitude and bit pattern (NaN, infinities, subnormals, the
//! largest floats and integers, negatives), words, booleans, arrays and
//! nested tables — together with `--set` strings that override them,
//! against each scenario in turn. Only parsing and validation run
//! (`compare::params::split_assignment`, `compare::cli::resolve_text`,
//! `Scenario::resolved`), never a simulation.
//!
//! Asserted: no input panics; every refusal is bad input (exit status 2)
//! in one line; accepted settings give a `params.toml` that reads back to
//! the same parameters, both as a scenario file and as `--set key=value`
//! arguments (each value as `params.toml` spells it; docs/output-formats.md,
//! "Bounds and round trips").

use compare::cli::{resolve, resolve_text, Resolved};
use compare::CompareError;
use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use std::cell::Cell;
use std::path::Path;
use toml::Value;

/// Every scenario's name.
fn names() -> Vec<&'static str> {
    compare::scenario::all().iter().map(|s| s.name()).collect()
}

/// Every scenario's `--set` keys and `params.toml` names.
fn known_keys() -> Vec<String> {
    let mut k: Vec<String> = Vec::new();
    for s in compare::scenario::all() {
        k.extend(s.params().into_iter().map(|p| p.key.to_string()));
        let toml: toml::Table = s.resolved(&[]).unwrap().parse().unwrap();
        k.extend(toml.keys().cloned());
    }
    k.sort();
    k.dedup();
    k
}

/// The known keys and some that no scenario has.
fn keys() -> Vec<String> {
    let mut k = known_keys();
    k.extend(["n_disks", "eps_", "T_END", "d0.mm", "vélocité", ""].map(String::from));
    k
}

/// A float of any magnitude: every bit pattern, and the edges by name.
fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<f64>(),
        2 => -1e3..1e3f64,
        2 => 0.0..1.0f64,
        1 => prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -0.0,
            1e300,
            -1e300,
            1e20,
        ]),
    ]
}

/// An integer of any magnitude.
fn integer() -> impl Strategy<Value = i64> {
    prop_oneof![
        2 => any::<i64>(),
        2 => -10i64..30_000,
        1 => prop::sample::select(vec![i64::MAX, i64::MIN, 0, 1, -1, 1 << 53, (1 << 53) + 1]),
    ]
}

/// A word: the scenarios' keywords, unit-suffixed numbers, and letters.
fn word() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "log",
            "linear",
            "tournament",
            "calendar",
            "rough",
            "flat",
            "dynamic",
            "geometric",
            "ed",
            "dem",
            "both",
            "auto",
            "lists",
            "1mm",
            "45ms",
            "1e-8s",
            "10us",
            "0.5m/s",
            "nan",
            "inf",
            "",
        ])
        .prop_map(String::from),
        "[a-z_]{1,8}",
    ]
}

/// A TOML value: a leaf, or arrays and tables of values (two levels).
fn value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        4 => float().prop_map(Value::Float),
        3 => integer().prop_map(Value::Integer),
        2 => word().prop_map(Value::String),
        1 => any::<bool>().prop_map(Value::Boolean),
    ];
    leaf.prop_recursive(2, 12, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::vec((prop::sample::select(keys()), inner), 0..4)
                .prop_map(|kv| Value::Table(kv.into_iter().collect())),
        ]
    })
}

/// A `--set` argument: a key and a number, word or unit-suffixed number,
/// or an arbitrary string.
fn set_arg() -> impl Strategy<Value = String> {
    let number = prop_oneof![
        float().prop_map(|x| x.to_string()),
        float().prop_map(|x| format!("{x:e}")),
        integer().prop_map(|n| n.to_string()),
    ];
    let unit = prop::sample::select(vec!["", "", "mm", "ms", "s", "us", "m/s", "px/mm", "m"]);
    prop_oneof![
        4 => (prop::sample::select(keys()), number, unit).prop_map(|(k, v, u)| format!("{k}={v}{u}")),
        2 => (prop::sample::select(keys()), word()).prop_map(|(k, w)| format!("{k}={w}")),
        1 => ".{0,16}",
    ]
}

/// A bad-input error: exit status 2, one non-empty line.
fn check_refusal(e: &CompareError) -> Result<(), TestCaseError> {
    let msg = e.to_string();
    prop_assert_eq!(e.exit_code(), 2, "not bad input: {}", msg);
    prop_assert!(!msg.is_empty());
    prop_assert!(!msg.contains('\n'), "message spans lines: {}", msg);
    Ok(())
}

/// A TOML value as a `--set` value: strings bare, the rest as TOML spells
/// them.
fn set_value(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Accepted settings: their `params.toml` reads back to the same
/// parameters, as a scenario file and as `--set` arguments.
fn check_accepted(r: &Resolved) -> Result<(), TestCaseError> {
    let (s, set) = r;
    let toml = s.resolved(set);
    prop_assert!(toml.is_ok(), "{:?}: {:?}", set, toml.err());
    let toml = toml.unwrap();
    let text = format!("scenario = \"{}\"\n{toml}", s.name());
    let again = resolve_text(&text, Path::new("params.toml"), &[]);
    prop_assert!(again.is_ok(), "{:?} -> {}: {:?}", set, toml, again.err());
    let (s2, set2) = again.unwrap();
    prop_assert_eq!(s2.resolved(&set2).ok(), Some(toml.clone()));
    let table: toml::Table = toml.parse().unwrap();
    let args: Vec<String> = table
        .iter()
        .map(|(k, v)| format!("{k}={}", set_value(v)))
        .collect();
    let by_set = resolve(s.name(), &args);
    prop_assert!(by_set.is_ok(), "{:?}: {:?}", args, by_set.err());
    let (s3, set3) = by_set.unwrap();
    prop_assert_eq!(s3.resolved(&set3).ok(), Some(toml));
    Ok(())
}

/// `document(name)` under each scenario's name, overridden by `set`: refused in
/// one line or accepted with a faithful `params.toml`; how many scenarios
/// accepted it.
fn check_every_scenario(
    document: impl Fn(&str) -> toml::Table,
    set: &[String],
) -> Result<usize, TestCaseError> {
    let pairs: Result<Vec<_>, _> = set
        .iter()
        .map(|a| compare::params::split_assignment(a))
        .collect();
    let pairs = match pairs {
        Ok(p) => p,
        Err(e) => return check_refusal(&e).map(|()| 0),
    };
    let mut accepted = 0;
    for name in names() {
        let mut doc = document(name);
        doc.insert("scenario".into(), Value::String(name.into()));
        // A document the toml crate cannot write (none are known) is no
        // input a user could give.
        let Ok(text) = toml::to_string(&doc) else {
            continue;
        };
        match resolve_text(&text, Path::new("fuzz.toml"), &pairs) {
            Ok(r) => {
                check_accepted(&r)?;
                accepted += 1;
            }
            Err(e) => check_refusal(&e)?,
        }
    }
    Ok(accepted)
}

/// `cases` cases from a fixed seed (the same inputs on every run, so CI is
/// reproducible), without regression files.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5e77_1265),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Runs `cases` cases of `strategy`'s documents and `--set` strings
/// through [`check_every_scenario`]; the number of accepted settings (a
/// failing case panics with the smallest input proptest finds).
fn fuzz<D: std::fmt::Debug>(
    cases: u32,
    strategy: impl Strategy<Value = (D, Vec<String>)>,
    document: impl Fn(&D, &str) -> toml::Table,
) -> usize {
    let accepted = Cell::new(0);
    let mut runner = TestRunner::new(config(cases));
    let result = runner.run(&strategy, |(d, set)| {
        accepted.set(accepted.get() + check_every_scenario(|name| document(&d, name), &set)?);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    accepted.get()
}

// Bounded: 256 cases a property, each against every scenario (8): some
// 2000 documents parsed, validated and written back twice, parsing only
// (no simulation), some 0.3 s in release here; even ten times slower on a
// loaded machine it stays far below 20 s, so it runs in the default
// `cargo test --workspace --release`.

#[test]
fn toml_documents_and_set_strings_never_panic() {
    let strategy = (
        prop::collection::vec((prop::sample::select(keys()), value()), 0..7),
        prop::collection::vec(set_arg(), 0..4),
    )
        .prop_map(|(entries, set)| (entries.into_iter().collect(), set));
    let accepted = fuzz(256, strategy, |d: &toml::Table, _| d.clone());
    println!("{accepted} accepted");
    // Most documents carry an unknown key or a wrong value somewhere, but
    // the empty and the lucky ones are accepted: the round trip is met.
    assert!(accepted > 0, "no case accepted");
}

/// The `--set` keys of scenario `name`.
fn own_keys(name: &str) -> Vec<&'static str> {
    let s = compare::scenario::find(name).unwrap();
    s.params().into_iter().map(|p| p.key).collect()
}

/// Documents of each scenario's own keys only, each with a number, and
/// fewer `--set` strings: these pass the key checks, so the ranges and
/// combinations are reached and settings are accepted.
#[test]
fn own_keys_with_numbers_of_every_magnitude() {
    let number = prop_oneof![
        float().prop_map(Value::Float),
        integer().prop_map(Value::Integer),
    ];
    let strategy = (
        prop::collection::vec((any::<prop::sample::Index>(), number), 1..4),
        prop::collection::vec(set_arg(), 0..2),
    );
    let keys: Vec<(&str, Vec<&str>)> = names().into_iter().map(|n| (n, own_keys(n))).collect();
    let document = |entries: &Vec<(prop::sample::Index, Value)>, name: &str| {
        let own = &keys.iter().find(|(n, _)| *n == name).unwrap().1;
        entries
            .iter()
            .map(|(i, v)| (i.get(own).to_string(), v.clone()))
            .collect()
    };
    let accepted = fuzz(256, strategy, document);
    println!("{accepted} accepted");
    // 113 of the 2048 scenario documents with this seed; under half of
    // that would mean the keys or values stopped reaching the scenarios'
    // ranges, and the round trip went mostly untested.
    assert!(accepted > 56, "{accepted} cases accepted");
}

/// The round trip of [`check_accepted`] holds for every scenario's
/// defaults (so a failing fuzz case is the input's doing).
#[test]
fn defaults_round_trip_through_params_toml() {
    for name in names() {
        let r = resolve(name, &[]).unwrap();
        check_accepted(&r).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
