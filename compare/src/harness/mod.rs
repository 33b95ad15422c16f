//! The comparison harness: what every ED/DEM comparison scenario produces
//! and how it is shown.
//!
//! A scenario measures observables against an x variable (time, impact
//! angle, ...) from several [`Source`]s: the event-driven engine ("ED"),
//! the soft-sphere reference ("DEM", spring-dashpot mode, docs/model.md
//! section 6), rapier's own solver ("rapier-native", docs/model.md section 7)
//! and a closed form ("analytic", e.g. Walton's rule, docs/model.md section 3).
//! It collects them in [`Series`] and puts them in a [`Comparison`], which
//!
//! - computes named discrepancy [`metrics`] between pairs of sources
//!   (maximum relative and absolute error, L2 over x, relative and absolute
//!   error of the final value: [`MetricKind`] says what each is),
//! - writes one CSV per series (through [`crate::output::CsvOut`], so the
//!   parameters and the seed head every file), `metrics.csv`, `params.toml`
//!   (a scenario file that reruns the case) and a PNG line plot per
//!   observable with every source ([`plot`]),
//! - renders a side-by-side terminal table ([`table`]) and one JSON object
//!   (metrics, parameters, seed, versions, final values) for `--json`.
//!
//! [`converge`] runs a scenario at shrinking DEM contact durations and fits
//! the order of the ED/DEM discrepancy (`d ~ t_c^p`: the slope of
//! `ln d` against `ln t_c`, least squares); hard-disk behaviour is the limit
//! `t_c -> 0` of the soft model (docs/model.md section 6). [`file`](mod@file) reads
//! scenario TOML files (`scenario = "name"` plus parameters). [`impact`]
//! runs one binary impact in every engine and in Walton's closed form;
//! [`sample`] samples time series of a scene from either engine;
//! [`ScenarioParams`] is the parameter plumbing a comparison scenario
//! shares (defaults, `--set` table, checks, TOML, listing, with the
//! defaults of choice parameters read from the TOML) and [`param`] builds
//! one entry of a `--set` table.

pub mod comparison;
pub mod converge;
pub mod file;
pub mod impact;
pub mod metrics;
pub mod plot;
pub mod sample;
pub mod series;
pub mod table;

pub use comparison::{Comparison, FinalValue, Versions};
pub use converge::{ends, fit_order, Convergence, Ends, Order, PLATEAU_ORDER};
pub use file::ScenarioFile;
pub use metrics::{Metric, MetricKind};
pub use series::{Curve, Observable, Series, Source};

use crate::params::{Access, Param, Unit};
use crate::scenario::ParamInfo;

/// One entry of a `--set` table: the key, the unit of plain numbers, the
/// one-line meaning and where the value is stored with what is allowed.
pub fn param<P>(key: &'static str, unit: Unit, help: &'static str, access: Access<P>) -> Param<P> {
    Param {
        key,
        unit,
        help,
        access,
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
