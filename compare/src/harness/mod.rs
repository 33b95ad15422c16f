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
//! The convergence study that runs scenarios through the harness is
//! [`crate::converge`]. [`file`](mod@file) reads
//! scenario TOML files (`scenario = "name"` plus parameters). [`impact`]
//! runs one binary impact in every engine and in Walton's closed form;
//! [`sample`] samples time series of a scene from either engine. The
//! parameter plumbing a comparison scenario shares is
//! [`crate::params::ScenarioParams`].

pub mod comparison;
pub mod file;
pub mod impact;
pub mod metrics;
pub mod plot;
pub mod sample;
pub mod series;
pub mod table;

pub use comparison::{Comparison, FinalValue, Summary, Versions};
pub use file::ScenarioFile;
pub use metrics::{Metric, MetricKind};
pub use series::{Curve, Observable, Series, Source};
