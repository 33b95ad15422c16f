//! `key=value` parameters of a scenario: a table that names each settable
//! field of the scenario's parameter struct, its unit, its allowed range and
//! a one-line help, and applies textual values to it.
//!
//! Values are plain numbers in the key's unit (listed by `compare params
//! SCENARIO`), or numbers with an explicit unit suffix of the same
//! dimension: lengths in `m`, `mm` or `um`, times in `s`, `ms`, `us` or `ns`
//! (`t_end=0.045s` and `t_end=45ms` and `t_end=45` are the same when the
//! key's unit is ms). Out-of-range or unparsable values are refused with a
//! message naming the key, the value and the allowed range.

pub mod groups;

use crate::error::CompareError;
use std::fmt;

/// `FromStr` and `Display` for a parameter enum spelled as one word per
/// variant: `keyword_enum!(Kind { Flat => "flat", Rough => "rough" })`.
/// An unknown word is refused with "one of flat, rough".
macro_rules! keyword_enum {
    ($ty:ty { $($variant:ident => $word:literal),+ $(,)? }) => {
        impl std::str::FromStr for $ty {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($word => Ok(Self::$variant),)+
                    _ => Err(format!("one of {}", [$($word),+].join(", "))),
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(match self {
                    $(Self::$variant => $word,)+
                })
            }
        }
    };
}
pub(crate) use keyword_enum;

/// The unit a parameter is stored in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// No dimension.
    None,
    /// Millimetres.
    Mm,
    /// Milliseconds.
    Ms,
    /// Seconds.
    S,
    /// Metres per second.
    MPerS,
    /// Pixels per millimetre.
    PxPerMm,
    /// Degrees (angles).
    Deg,
    /// Radians per second (spins).
    RadPerS,
    /// Kilograms per cubic metre (densities).
    KgPerM3,
}

impl Unit {
    /// How the unit is written.
    pub fn symbol(&self) -> &'static str {
        match self {
            Unit::None => "",
            Unit::Mm => "mm",
            Unit::Ms => "ms",
            Unit::S => "s",
            Unit::MPerS => "m/s",
            Unit::PxPerMm => "px/mm",
            Unit::Deg => "deg",
            Unit::RadPerS => "rad/s",
            Unit::KgPerM3 => "kg/m^3",
        }
    }

    /// Splits an optional unit suffix off `text` and returns the number in
    /// this unit. `None` if the text does not parse or the suffix has the
    /// wrong dimension.
    fn parse(&self, text: &str) -> Option<f64> {
        let t = text.trim();
        let split = t
            .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
            .unwrap_or(t.len());
        // "1e-5s": 'e' belongs to the number; a trailing letter run is the suffix.
        let (num, suffix) = t.split_at(split);
        let x: f64 = num.trim().parse().ok()?;
        if suffix.is_empty() {
            return Some(x);
        }
        // Factor from the suffix to SI, and from this unit to SI.
        let (to_si, dim) = match suffix {
            "m" => (1.0, 'L'),
            "mm" => (1e-3, 'L'),
            "um" => (1e-6, 'L'),
            "s" => (1.0, 'T'),
            "ms" => (1e-3, 'T'),
            "us" => (1e-6, 'T'),
            "ns" => (1e-9, 'T'),
            _ => return None,
        };
        let (unit_si, unit_dim) = match self {
            Unit::Mm => (1e-3, 'L'),
            Unit::Ms => (1e-3, 'T'),
            Unit::S => (1.0, 'T'),
            _ => return None,
        };
        (dim == unit_dim).then_some(x * to_si / unit_si)
    }
}

/// The largest seed: a TOML integer is a signed 64-bit one, so larger
/// seeds could not be written to `params.toml` and read back
/// (docs/output-formats.md, "Bounds and round trips").
pub const SEED_MAX: u64 = i64::MAX as u64;

/// An interval of allowed values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Whether `lo` itself is allowed.
    pub lo_closed: bool,
    /// Upper end (may be infinite).
    pub hi: f64,
    /// Whether `hi` itself is allowed.
    pub hi_closed: bool,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            lo_closed: true,
            hi,
            hi_closed: true,
        }
    }

    /// `(lo, hi]`.
    pub const fn left_open(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            lo_closed: false,
            hi,
            hi_closed: true,
        }
    }

    /// Whether `x` is inside.
    pub fn contains(&self, x: f64) -> bool {
        let above = if self.lo_closed {
            x >= self.lo
        } else {
            x > self.lo
        };
        let below = if self.hi_closed {
            x <= self.hi
        } else {
            x < self.hi
        };
        above && below
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            // An infinite end is never a value (`inf` is refused), so it
            // reads open: "(0, inf)".
            if self.lo_closed && self.lo.is_finite() {
                "["
            } else {
                "("
            },
            self.lo,
            self.hi,
            if self.hi_closed && self.hi.is_finite() {
                "]"
            } else {
                ")"
            }
        )
    }
}

/// How a parameter reaches into the parameter struct `P`.
pub enum Access<P> {
    /// A real number in a range.
    F64(fn(&mut P) -> &mut f64, Range),
    /// A whole number in `[lo, hi]`.
    Int(fn(&mut P) -> &mut u64, u64, u64),
    /// A count in `[lo, hi]`.
    Count(fn(&mut P) -> &mut usize, usize, usize),
    /// One of a list of words; the setter parses it.
    Choice(fn(&mut P, &str) -> Result<(), String>, Vec<&'static str>),
}

/// One settable parameter.
pub struct Param<P> {
    /// The key used with `--set key=value`.
    pub key: &'static str,
    /// The unit of plain numbers.
    pub unit: Unit,
    /// One-line meaning.
    pub help: &'static str,
    /// Where it is stored and what is allowed.
    pub access: Access<P>,
    /// Former spellings of the key, still accepted for one release with a
    /// deprecation warning on standard error.
    pub formerly: &'static [&'static str],
}

impl<P> Param<P> {
    /// The parameter with former spellings of its key (deprecated).
    pub fn formerly(mut self, old: &'static [&'static str]) -> Self {
        self.formerly = old;
        self
    }

    /// The allowed values, as said in messages.
    pub fn expected(&self) -> String {
        let unit = match self.unit {
            Unit::None => String::new(),
            u => format!(" {}", u.symbol()),
        };
        match &self.access {
            Access::F64(_, r) => format!("a number in {r}{unit}"),
            Access::Int(_, lo, hi) => format!("a whole number in [{lo}, {hi}]"),
            Access::Count(_, lo, hi) => format!("a whole number in [{lo}, {hi}]"),
            Access::Choice(_, words) => format!("one of {}", words.join(", ")),
        }
    }

    /// Sets the parameter in `p` from `value`.
    pub fn apply(&self, p: &mut P, value: &str) -> Result<(), CompareError> {
        let bad = || CompareError::BadValue {
            key: self.key.into(),
            value: value.into(),
            expected: self.expected(),
        };
        match &self.access {
            Access::F64(get, range) => {
                let x = self.unit.parse(value).ok_or_else(bad)?;
                if !x.is_finite() || !range.contains(x) {
                    return Err(bad());
                }
                *get(p) = x;
            }
            Access::Int(get, lo, hi) => {
                let x: u64 = value.trim().parse().map_err(|_| bad())?;
                if x < *lo || x > *hi {
                    return Err(bad());
                }
                *get(p) = x;
            }
            Access::Count(get, lo, hi) => {
                let x: usize = value.trim().parse().map_err(|_| bad())?;
                if x < *lo || x > *hi {
                    return Err(bad());
                }
                *get(p) = x;
            }
            Access::Choice(set, _) => set(p, value.trim()).map_err(|_| bad())?,
        }
        Ok(())
    }
}

/// Splits `key=value`.
pub fn split_assignment(arg: &str) -> Result<(String, String), CompareError> {
    match arg.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() && !v.trim().is_empty() => {
            Ok((k.trim().to_string(), v.trim().to_string()))
        }
        _ => Err(CompareError::Malformed {
            arg: arg.into(),
            expected: "key=value",
        }),
    }
}

/// The parameter of `table` that `key` names: by its key, or by a former
/// spelling (then with a one-line deprecation warning on standard error,
/// once per scenario and spelling in a process).
pub fn find_param<'t, P>(table: &'t [Param<P>], scenario: &str, key: &str) -> Option<&'t Param<P>> {
    if let Some(q) = table.iter().find(|q| q.key == key) {
        return Some(q);
    }
    let q = table.iter().find(|q| q.formerly.contains(&key))?;
    warn_deprecated(scenario, key, q);
    Some(q)
}

/// The parameter of `table` that `key` names, by its key or a former
/// spelling, without a warning.
pub fn lookup<'t, P>(table: &'t [Param<P>], key: &str) -> Option<&'t Param<P>> {
    table
        .iter()
        .find(|q| q.key == key)
        .or_else(|| table.iter().find(|q| q.formerly.contains(&key)))
}

/// Refuses two different spellings of one parameter in one list of
/// settings (`t_end` and `t_end_ms`, `ed_t_c` and its former `t_c`): one
/// of them would silently win. `key_of` gives the parameter's key of a
/// spelling (`None` for unknown keys, left to the table to refuse). The
/// same spelling given twice is an override: the later one wins.
pub fn check_spellings(
    settings: &[(String, String)],
    key_of: impl Fn(&str) -> Option<&'static str>,
) -> Result<(), CompareError> {
    for (i, (a, _)) in settings.iter().enumerate() {
        let Some(ka) = key_of(a) else { continue };
        if let Some((b, _)) = settings[..i]
            .iter()
            .find(|(b, _)| b != a && key_of(b) == Some(ka))
        {
            return Err(CompareError::Inconsistent(format!(
                "'{b}' and '{a}' both set the parameter '{ka}'; give one of them"
            )));
        }
    }
    Ok(())
}

/// `base` settings overridden by `over`: the settings of `base` whose
/// parameter (`key_of`) `over` sets too are left out, whatever their
/// spelling (a `params.toml`'s `t_end_ms` by `--set t_end=...`), then
/// `over` follows.
pub fn overridden(
    base: &[(String, String)],
    over: &[(String, String)],
    key_of: impl Fn(&str) -> Option<&'static str>,
) -> Vec<(String, String)> {
    let set: Vec<&'static str> = over.iter().filter_map(|(k, _)| key_of(k)).collect();
    base.iter()
        .filter(|(k, _)| key_of(k).is_none_or(|q| !set.contains(&q)))
        .chain(over)
        .cloned()
        .collect()
}

/// The deprecation warning of the former spelling `old` of `q`'s key.
pub fn deprecation(old: &str, q: &Param<impl Sized>) -> String {
    let unit = match q.unit {
        Unit::None => String::new(),
        u => format!(", {}", u.symbol()),
    };
    format!(
        "warning: parameter '{old}' is deprecated and will be removed in the next release; use '{}' ({}{unit})",
        q.key, q.help
    )
}

fn warn_deprecated<P>(scenario: &str, old: &str, q: &Param<P>) {
    use std::collections::HashSet;
    use std::sync::{Mutex, OnceLock};
    static WARNED: OnceLock<Mutex<HashSet<String>>> = OnceLock::new();
    let first = WARNED
        .get_or_init(Default::default)
        .lock()
        .map(|mut w| w.insert(format!("{scenario} {old}")))
        .unwrap_or(true);
    if first {
        eprintln!("{}", deprecation(old, q));
    }
}

/// Applies `key=value` settings in order to `p` using `table`. A former
/// spelling of a key still works (with a warning) and errors name the key
/// as it was given.
pub fn apply_all<P>(
    table: &[Param<P>],
    scenario: &str,
    p: &mut P,
    settings: &[(String, String)],
) -> Result<(), CompareError> {
    check_spellings(settings, |k| lookup(table, k).map(|q| q.key))?;
    for (key, value) in settings {
        let Some(param) = find_param(table, scenario, key) else {
            return Err(CompareError::UnknownParam {
                key: key.clone(),
                scenario: scenario.into(),
                known: table.iter().map(|q| q.key).collect::<Vec<_>>().join(", "),
            });
        };
        param.apply(p, value).map_err(|e| match e {
            CompareError::BadValue {
                value, expected, ..
            } => CompareError::BadValue {
                key: key.clone(),
                value,
                expected,
            },
            e => e,
        })?;
    }
    Ok(())
}

/// One line of a scenario's parameter listing (`compare params`).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamInfo {
    /// The `--set` key.
    pub key: &'static str,
    /// Unit of plain numbers ("" if none).
    pub unit: &'static str,
    /// The default value, as text.
    pub default: String,
    /// What is allowed.
    pub expected: String,
    /// Meaning.
    pub help: &'static str,
}

/// One entry of a `--set` table: the key, the unit of plain numbers, the
/// one-line meaning and where the value is stored with what is allowed.
pub fn param<P>(key: &'static str, unit: Unit, help: &'static str, access: Access<P>) -> Param<P> {
    Param {
        key,
        unit,
        help,
        access,
        formerly: &[],
    }
}

/// The `compare params` listing of a `--set` table, with the defaults read
/// from `defaults`; `choice` gives the default of a [`Access::Choice`]
/// parameter by key (the table cannot read those back).
pub fn param_infos<P>(
    table: Vec<Param<P>>,
    mut defaults: P,
    choice: impl Fn(&str, &P) -> String,
) -> Vec<ParamInfo> {
    table
        .into_iter()
        .map(|q| {
            let default = match &q.access {
                Access::F64(get, _) => format!("{}", get(&mut defaults)),
                Access::Int(get, _, _) => format!("{}", get(&mut defaults)),
                Access::Count(get, _, _) => format!("{}", get(&mut defaults)),
                Access::Choice(..) => choice(q.key, &defaults),
            };
            ParamInfo {
                key: q.key,
                unit: q.unit.symbol(),
                default,
                expected: q.expected(),
                help: q.help,
            }
        })
        .collect()
}

/// The parameters of a comparison scenario: a serde struct with defaults
/// whose field names are its `--set` keys (so the `params.toml` a run
/// writes is a scenario file that reruns it), a `--set` table and the
/// checks the table's ranges cannot make.
pub trait ScenarioParams: Default + Clone + serde::Serialize {
    /// The `--set` table.
    fn table() -> Vec<Param<Self>>;

    /// Checks combinations of values. Default: nothing to check.
    fn validate(&self) -> Result<(), crate::CompareError> {
        Ok(())
    }

    /// The default of a [`Access::Choice`] parameter, as text. Default:
    /// the value written under `key` in the TOML of `self` (the field
    /// names are the `--set` keys), empty if there is none.
    fn choice_default(&self, key: &str) -> String {
        match toml::Table::try_from(self)
            .ok()
            .and_then(|t| t.get(key).cloned())
        {
            Some(toml::Value::String(s)) => s,
            Some(v) => v.to_string(),
            None => String::new(),
        }
    }

    /// Defaults overridden by `settings`, validated.
    fn from_settings(
        scenario: &str,
        settings: &[(String, String)],
    ) -> Result<Self, crate::CompareError> {
        let mut p = Self::default();
        crate::params::apply_all(&Self::table(), scenario, &mut p, settings)?;
        p.validate()?;
        Ok(p)
    }

    /// The parameters as a TOML document.
    fn to_toml(&self) -> Result<String, crate::CompareError> {
        toml::to_string(self).map_err(|e| crate::CompareError::Toml(e.to_string()))
    }

    /// The `compare params` listing.
    fn infos() -> Vec<ParamInfo> {
        param_infos(Self::table(), Self::default(), |k, p| p.choice_default(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default, Debug)]
    struct P {
        x: f64,
        t: f64,
        n: usize,
        s: u64,
        w: String,
    }

    fn table() -> Vec<Param<P>> {
        vec![
            Param {
                key: "x",
                unit: Unit::None,
                help: "",
                access: Access::F64(|p| &mut p.x, Range::closed(0.0, 1.0)),
                formerly: &[],
            },
            Param {
                key: "t",
                unit: Unit::Ms,
                help: "a time",
                access: Access::F64(|p| &mut p.t, Range::left_open(0.0, f64::INFINITY)),
                formerly: &["t_old"],
            },
            Param {
                key: "n",
                unit: Unit::None,
                help: "",
                access: Access::Count(|p| &mut p.n, 1, 100),
                formerly: &[],
            },
            Param {
                key: "s",
                unit: Unit::None,
                help: "",
                access: Access::Int(|p| &mut p.s, 0, u64::MAX),
                formerly: &[],
            },
            Param {
                key: "w",
                unit: Unit::None,
                help: "",
                access: Access::Choice(
                    |p, v| {
                        if v == "a" || v == "b" {
                            p.w = v.into();
                            Ok(())
                        } else {
                            Err("no".into())
                        }
                    },
                    vec!["a", "b"],
                ),
                formerly: &[],
            },
        ]
    }

    fn set(args: &[&str]) -> Result<P, CompareError> {
        let mut p = P::default();
        let s: Vec<_> = args
            .iter()
            .map(|a| split_assignment(a))
            .collect::<Result<_, _>>()?;
        apply_all(&table(), "demo", &mut p, &s)?;
        Ok(p)
    }

    #[test]
    fn values_and_unit_suffixes() {
        let p = set(&["x=0.25", "t=0.045s", "n=7", "s=123", "w=b"]).unwrap();
        assert_eq!(p.x, 0.25);
        assert!((p.t - 45.0).abs() < 1e-12);
        assert_eq!((p.n, p.s, p.w.as_str()), (7, 123, "b"));
        assert!((set(&["t=250us"]).unwrap().t - 0.25).abs() < 1e-12);
        // 1e-14 ms on 5e-3 ms: a few roundings of the two conversion factors.
        assert!((set(&["t=5000ns"]).unwrap().t - 5e-3).abs() < 1e-14);
        assert_eq!(set(&["t=1e-3ms"]).unwrap().t, 1e-3);
        assert_eq!(set(&["t=2e1"]).unwrap().t, 20.0);
    }

    #[test]
    fn bad_values_name_key_value_and_range() {
        let e = set(&["x=1.5"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "bad value '1.5' for parameter 'x': expected a number in [0, 1]"
        );
        assert_eq!(e.exit_code(), 2);
        let e = set(&["t=0"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "bad value '0' for parameter 't': expected a number in (0, inf) ms"
        );
        // The range says inf is not in it, and it is refused.
        assert_eq!(
            set(&["t=inf"]).unwrap_err().to_string(),
            "bad value 'inf' for parameter 't': expected a number in (0, inf) ms"
        );
        // A length suffix on a time is refused, as is an unknown suffix.
        assert!(set(&["t=3mm"]).is_err());
        assert!(set(&["t=3h"]).is_err());
        assert!(set(&["x=nan"]).is_err());
        assert!(set(&["x=2mm"]).is_err());
        assert_eq!(
            set(&["n=0"]).unwrap_err().to_string(),
            "bad value '0' for parameter 'n': expected a whole number in [1, 100]"
        );
        assert!(set(&["n=2.5"]).is_err());
        assert_eq!(
            set(&["w=c"]).unwrap_err().to_string(),
            "bad value 'c' for parameter 'w': expected one of a, b"
        );
    }

    #[test]
    fn unknown_keys_and_malformed_arguments() {
        let e = set(&["y=1"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown parameter 'y' for scenario demo; known parameters: x, t, n, s, w"
        );
        assert_eq!(e.exit_code(), 2);
        let e = set(&["x"]).unwrap_err();
        assert_eq!(e.to_string(), "malformed argument 'x': expected key=value");
        assert!(set(&["=3"]).is_err());
        assert!(set(&["x="]).is_err());
    }

    #[test]
    fn two_spellings_of_one_key_are_refused_and_overrides_replace() {
        let e = set(&["t_old=12", "x=0.5", "t=3"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "inconsistent parameters: 't_old' and 't' both set the parameter 't'; give one of them"
        );
        assert_eq!(e.exit_code(), 2);
        // The same spelling twice: the later wins.
        assert_eq!(set(&["t=12", "t=3"]).unwrap().t, 3.0);
        // An override replaces the base's setting of its parameter in any
        // spelling; unknown keys stay for the table to refuse.
        let table = table();
        let kv = |k: &str, v: &str| (k.to_string(), v.to_string());
        let all = overridden(
            &[kv("t_old", "12"), kv("x", "0.5"), kv("y", "1")],
            &[kv("t", "3")],
            |k| lookup(&table, k).map(|q| q.key),
        );
        assert_eq!(all, [kv("x", "0.5"), kv("y", "1"), kv("t", "3")]);
    }

    #[test]
    fn former_spellings_still_work_and_errors_name_the_given_key() {
        let p = set(&["t_old=45ms"]).unwrap();
        assert_eq!(p.t, 45.0);
        assert_eq!(
            set(&["t_old=0"]).unwrap_err().to_string(),
            "bad value '0' for parameter 't_old': expected a number in (0, inf) ms"
        );
        // The listing of known keys has the new spelling only.
        let e = set(&["t_older=1"]).unwrap_err().to_string();
        assert!(e.ends_with("known parameters: x, t, n, s, w"), "{e}");
        let table = table();
        assert_eq!(
            deprecation("t_old", &table[1]),
            "warning: parameter 't_old' is deprecated and will be removed in the next release; use 't' (a time, ms)"
        );
    }
}
