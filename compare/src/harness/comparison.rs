//! The result of a comparison run: scenario, parameters (a TOML document),
//! seed, versions, the series, the discrepancy metrics and the final
//! values; its outputs (CSV, PNG, `params.toml`, `metrics.csv`), its
//! terminal table and its JSON object.
//!
//! JSON layout (`compare run ... --json`, one object on stdout):
//!
//! ```text
//! { "schema_version": 1, "source_revision": "<commit>" | "unknown",
//!   "scenario": "binary-collision",
//!   "parameters": { ...the params TOML as an object... },
//!   "units": { key: unit, ... },   (each parameter's unit, "1" for a
//!                                   dimensionless number, "" for a word
//!                                   or true/false, null if undocumented)
//!   "seed": 1 | null,
//!   "versions": { "suite": "0.1.0", "rapier2d-f64": "0.35.0", "parry2d-f64": "0.30.2" },
//!   "metrics": [ { "series", "observable", "unit", "source", "reference",
//!                  "kind", "value", "points" }, ... ],
//!   "final_values": [ { "series", "observable", "unit", "source", "x", "value" }, ... ],
//!   "fields": { name: value, ... },        (the summary fields, as text)
//!   "wall_s": 1.23 }
//! ```
//!
//! Non-finite numbers (a metric nobody could compute) are `null`. The
//! provenance keys are [`crate::output::provenance`]'s
//! (docs/output-formats.md, "Provenance").

use super::metrics::{compare_curves, Metric, MetricKind};
use super::series::{Series, Source};
use super::{plot, table};
use crate::error::CompareError;
use crate::output::{num, provenance, write_text, CsvOut};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a run reports at the end: named values (one row of a sweep's
/// summary table, always the same names in the same order for a scenario)
/// and a few lines for people.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    /// `(name, value)` pairs; deterministic for given parameters.
    pub fields: Vec<(String, String)>,
    /// Human-readable lines (may include wall time).
    pub text: Vec<String>,
    /// Wall time of the run, s.
    pub wall_s: f64,
}

/// Versions of the suite and of the physics libraries it runs on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Versions {
    /// The suite's version (every crate of the workspace shares it).
    pub suite: &'static str,
    /// rapier2d-f64, as locked.
    #[serde(rename = "rapier2d-f64")]
    pub rapier2d: &'static str,
    /// parry2d-f64, as locked.
    #[serde(rename = "parry2d-f64")]
    pub parry2d: &'static str,
}

impl Versions {
    /// The versions this binary was built with.
    pub fn current() -> Self {
        Self {
            suite: env!("CARGO_PKG_VERSION"),
            rapier2d: env!("COMPARE_RAPIER2D_VERSION"),
            parry2d: env!("COMPARE_PARRY2D_VERSION"),
        }
    }
}

/// The last value of one curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FinalValue {
    /// The series' name.
    pub series: String,
    /// The observable's name.
    pub observable: String,
    /// The observable's unit.
    pub unit: String,
    /// The curve's source.
    pub source: Source,
    /// x of the last finite value, in the series' x unit.
    pub x: f64,
    /// The value.
    pub value: f64,
}

/// Everything a comparison run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// The scenario's name.
    pub scenario: String,
    /// Every parameter of the run, as a TOML document (without the
    /// `scenario` key).
    pub params_toml: String,
    /// The seed (the parameters' top-level `seed`), if the scenario has one.
    pub seed: Option<u64>,
    /// Versions of the suite and its physics libraries.
    pub versions: Versions,
    /// The measured series.
    pub series: Vec<Series>,
    /// The computed discrepancies.
    pub metrics: Vec<Metric>,
    /// Named values for sweep tables (deterministic for given parameters).
    pub fields: Vec<(String, String)>,
    /// Extra lines for people (after the table).
    pub text: Vec<String>,
    /// Wall time of the run, s.
    pub wall_s: f64,
    /// The unit of each parameter of `params_toml` that the scenario's
    /// table documents, by its key there (`"1"` for a dimensionless
    /// number); empty until [`Comparison::set_param_units`].
    pub param_units: BTreeMap<String, String>,
}

impl Comparison {
    /// An empty comparison of `scenario` with its parameters; the seed is
    /// read from the parameters' top-level `seed` key.
    pub fn new(scenario: impl Into<String>, params_toml: impl Into<String>) -> Self {
        let params_toml = params_toml.into();
        let seed = params_toml
            .parse::<toml::Table>()
            .ok()
            .and_then(|t| t.get("seed").and_then(toml::Value::as_integer))
            .and_then(|s| u64::try_from(s).ok());
        Self {
            scenario: scenario.into(),
            params_toml,
            seed,
            versions: Versions::current(),
            series: Vec::new(),
            metrics: Vec::new(),
            fields: Vec::new(),
            text: Vec::new(),
            param_units: BTreeMap::new(),
            wall_s: 0.0,
        }
    }

    /// A comparison holding a plain scenario run's summary (no series).
    pub fn from_summary(
        scenario: impl Into<String>,
        params_toml: impl Into<String>,
        summary: Summary,
    ) -> Self {
        let mut c = Self::new(scenario, params_toml);
        c.fields = summary.fields;
        c.text = summary.text;
        c.wall_s = summary.wall_s;
        c
    }

    /// Records the unit of each parameter of [`Comparison::params_toml`]
    /// from a scenario's parameter table `infos`; `key_of` gives the table
    /// key of a params.toml key (`d0_mm` is `d0`).
    pub fn set_param_units(
        &mut self,
        infos: &[crate::params::ParamInfo],
        key_of: impl Fn(&str) -> Option<&'static str>,
    ) {
        let Ok(table) = self.params_toml.parse::<toml::Table>() else {
            return;
        };
        for key in table.keys() {
            let set_key = key_of(key);
            if let Some(i) = infos.iter().find(|i| Some(i.key) == set_key) {
                let unit = if i.unit.is_empty() { "1" } else { i.unit };
                self.param_units.insert(key.clone(), unit.to_string());
            }
        }
    }

    /// Adds a series and returns it.
    pub fn add_series(&mut self, s: Series) -> &mut Series {
        self.series.push(s);
        self.series.last_mut().expect("just pushed")
    }

    /// The series called `name`.
    pub fn series(&self, name: &str) -> Option<&Series> {
        self.series.iter().find(|s| s.name == name)
    }

    /// Computes every metric of `source` against `reference` for every
    /// observable that has both curves (replacing earlier values of the
    /// same metrics).
    pub fn compare(&mut self, source: Source, reference: Source) -> &mut Self {
        self.metrics
            .retain(|m| !(m.source == source && m.reference == reference));
        for s in &self.series {
            for o in &s.observables {
                self.metrics
                    .extend(compare_curves(&s.name, o, source, reference));
            }
        }
        self
    }

    /// The value of one metric (`None` if it was not computed).
    pub fn metric(
        &self,
        series: &str,
        observable: &str,
        source: Source,
        reference: Source,
        kind: MetricKind,
    ) -> Option<f64> {
        self.metrics
            .iter()
            .find(|m| {
                m.series == series
                    && m.observable == observable
                    && m.source == source
                    && m.reference == reference
                    && m.kind == kind
            })
            .map(|m| m.value)
    }

    /// The last finite value of every curve.
    pub fn finals(&self) -> Vec<FinalValue> {
        let mut out = Vec::new();
        for s in &self.series {
            for o in &s.observables {
                for c in &o.curves {
                    if let Some((x, value)) = c.last() {
                        out.push(FinalValue {
                            series: s.name.clone(),
                            observable: o.name.clone(),
                            unit: o.unit.clone(),
                            source: c.source,
                            x,
                            value,
                        });
                    }
                }
            }
        }
        out
    }

    /// The parameters as a scenario file: `scenario = "name"` then the
    /// parameters (`compare run` reads it back).
    pub fn scenario_file(&self) -> String {
        format!(
            "scenario = \"{}\"\n{}",
            self.scenario,
            self.params_toml.trim_start()
        )
    }

    /// Writes `params.toml` (a scenario file), one CSV per series,
    /// `metrics.csv` and a PNG plot per observable into `dir` (created if
    /// needed); returns the files written.
    pub fn write_outputs(&self, dir: &Path) -> Result<Vec<PathBuf>, CompareError> {
        crate::output::create_dir(dir)?;
        let mut files = Vec::new();
        let params = self.scenario_file();
        let p = dir.join("params.toml");
        write_text(&p, &provenance::with_table(&params))?;
        files.push(p);
        for s in &self.series {
            files.push(s.write_csv(dir, &params)?);
            files.extend(plot::write_plots_with_dense(
                s,
                dir,
                &format!("{} ", self.scenario),
                &|o| s.dense_for(&o.name).cloned(),
            )?);
        }
        let mut w = CsvOut::create(
            dir,
            "metrics.csv",
            &params,
            &[
                "series",
                "observable",
                "unit",
                "source",
                "reference",
                "metric",
                "value",
                "points",
            ],
        )?;
        for m in &self.metrics {
            w.row([
                m.series.clone(),
                m.observable.clone(),
                m.unit.clone(),
                m.source.name().to_string(),
                m.reference.name().to_string(),
                m.kind.name().to_string(),
                num(m.value),
                m.points.to_string(),
            ])?;
        }
        w.finish()?;
        files.push(dir.join("metrics.csv"));
        Ok(files)
    }

    /// The side-by-side table followed by the extra lines.
    pub fn table(&self, at: Option<f64>) -> Vec<String> {
        let mut lines = table::render(&self.series, &self.metrics, at);
        lines.extend(self.text.iter().cloned());
        lines
    }

    /// The run's summary: the fields given plus every final value
    /// (`series.observable.source` and the observable's unit suffix,
    /// `time.vy_com.DEM_m_s`) and every metric
    /// (`series.observable.source_vs_reference.kind`, with the unit suffix
    /// for the kinds in the observable's unit: `max_abs_err`, `l2`,
    /// `final_abs_err`); text: the table.
    pub fn summary(&self) -> Summary {
        let mut fields = self.fields.clone();
        for f in self.finals() {
            fields.push((
                format!(
                    "{}.{}.{}{}",
                    f.series,
                    f.observable,
                    f.source,
                    provenance::unit_suffix(&f.unit)
                ),
                num(f.value),
            ));
        }
        for m in &self.metrics {
            fields.push((
                format!(
                    "{}.{}.{}_vs_{}.{}{}",
                    m.series,
                    m.observable,
                    m.source,
                    m.reference,
                    m.kind.name(),
                    provenance::unit_suffix(m.kind.unit(&m.unit))
                ),
                num(m.value),
            ));
        }
        Summary {
            fields,
            text: self.table(None),
            wall_s: self.wall_s,
        }
    }

    /// The JSON object (layout in the module docs).
    pub fn to_json(&self) -> serde_json::Value {
        let params = self
            .params_toml
            .parse::<toml::Table>()
            .ok()
            .and_then(|t| serde_json::to_value(t).ok())
            .unwrap_or(serde_json::Value::Null);
        let fields: serde_json::Map<String, serde_json::Value> = self
            .fields
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::Value::String(v.clone())))
            .collect();
        let units = param_units(&self.param_units, &params);
        provenance::json_fields(serde_json::json!({
            "scenario": self.scenario,
            "parameters": params,
            "units": units,
            "seed": self.seed,
            "versions": self.versions,
            "metrics": self.metrics,
            "final_values": self.finals(),
            "fields": fields,
            "wall_s": self.wall_s,
        }))
    }
}

/// The unit of each parameter of `params` (a JSON object of the params
/// TOML) from `units` ([`Comparison::param_units`]): its unit, `"1"` for
/// a dimensionless number, `""` for a word or true/false, `null` for a
/// key the scenario does not document.
fn param_units(units: &BTreeMap<String, String>, params: &serde_json::Value) -> serde_json::Value {
    let Some(object) = params.as_object() else {
        return serde_json::Value::Null;
    };
    let unit = |key: &str, value: &serde_json::Value| -> serde_json::Value {
        if !value.is_number() {
            return "".into();
        }
        units
            .get(key)
            .map_or(serde_json::Value::Null, |u| u.as_str().into())
    };
    object
        .iter()
        .map(|(k, v)| (k.clone(), unit(k, v)))
        .collect::<serde_json::Map<_, _>>()
        .into()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::series::{Curve, Observable};
    use crate::output::read_csv;

    fn demo() -> Comparison {
        let mut c = Comparison::new("demo", "seed = 5\neps = 0.9\n");
        let s = c.add_series(Series::new("sweep", "a sweep", "psi", "deg"));
        let o = s.add(Observable::new("eps_eff", "", "effective eps"));
        o.set(Curve::new(Source::Ed, vec![0.0, 45.0], vec![0.9, 0.9]));
        o.set(Curve::new(Source::Dem, vec![0.0, 45.0], vec![0.901, 0.899]));
        c.compare(Source::Dem, Source::Ed);
        c
    }

    #[test]
    fn seed_metrics_and_finals() {
        let c = demo();
        assert_eq!(c.seed, Some(5));
        let m = c
            .metric(
                "sweep",
                "eps_eff",
                Source::Dem,
                Source::Ed,
                MetricKind::MaxAbsErr,
            )
            .unwrap();
        assert!((m - 1e-3).abs() < 1e-12);
        assert_eq!(c.finals().len(), 2);
        let j = c.to_json();
        assert_eq!(j["seed"], 5);
        assert_eq!(j["parameters"]["eps"], 0.9);
        assert_eq!(j["metrics"][0]["source"], "DEM");
        assert_eq!(j["metrics"][0]["reference"], "ED");
        assert_eq!(j["metrics"][0]["kind"], "max_rel_err");
        assert_eq!(j["final_values"][1]["value"], 0.899);
        assert_eq!(j["versions"]["suite"], env!("CARGO_PKG_VERSION"));
        assert_eq!(j["schema_version"], provenance::OUTPUT_SCHEMA);
        assert_eq!(j["source_revision"], provenance::SOURCE_REVISION);
        // "demo" is no scenario: its parameters have no documented unit.
        assert_eq!(j["units"]["eps"], serde_json::Value::Null);
        let t = c.table(None).join("\n");
        assert!(t.contains("eps_eff") && t.contains("DEM vs ED"), "{t}");
        // The summary names each final value and metric.
        let f = c.summary().fields;
        assert!(f.iter().any(|(k, _)| k == "sweep.eps_eff.DEM"));
        assert!(f.iter().any(|(k, _)| k == "sweep.eps_eff.DEM_vs_ED.l2"));
    }

    #[test]
    fn outputs_carry_the_parameters() {
        let dir = tempfile::tempdir().unwrap();
        let files = demo().write_outputs(dir.path()).unwrap();
        let names: Vec<String> = files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "params.toml",
                "sweep.csv",
                "sweep_eps_eff.png",
                "metrics.csv"
            ]
        );
        let t = read_csv(&dir.path().join("metrics.csv")).unwrap();
        assert!(
            t.params.starts_with("scenario = \"demo\"\nseed = 5"),
            "{}",
            t.params
        );
        assert_eq!(t.rows.len(), MetricKind::ALL.len());
        let p = std::fs::read_to_string(dir.path().join("params.toml")).unwrap();
        assert!(p.contains("eps = 0.9"));
        assert!(p.ends_with(&provenance::toml_table()), "{p}");
        assert_eq!(
            t.provenance,
            Some((
                provenance::OUTPUT_SCHEMA,
                provenance::SOURCE_REVISION.into()
            ))
        );
    }
}
