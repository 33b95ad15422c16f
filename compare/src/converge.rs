//! `compare converge`: the ED/DEM discrepancy as the DEM contact duration
//! shrinks.
//!
//! Hard-disk behaviour is the limit `t_c -> 0` of the soft-sphere model
//! (docs/model.md section 6), so every DEM-vs-ED metric should shrink with
//! `t_c`. The scenario is run once per `t_c` (its parameter
//! [`crate::scenario::Scenario::dem_t_c_key`], in s) and for every metric of
//! DEM against ED the order `p` of `d ~ C t_c^p` is fitted by least squares
//! on `ln d = ln C + p ln t_c` over the runs where `d` is finite and
//! positive (a zero discrepancy has no logarithm; fewer than two such runs
//! give no order). A metric that does not shrink has `p <= 0`.
//!
//! A fitted order can hide a floor: `1.08, 0.172, 0.172` fits `p = 0.40`
//! over three decades although the last decade gained nothing. So each
//! metric also gets its local orders at both ends, over the usable points
//! ordered by `t_c`: the head order between the two largest `t_c` and the
//! tail order between the two smallest, `ln(d_a / d_b) / ln(t_a / t_b)`.
//! With at least three usable points a metric is on a **plateau** when its
//! tail order is below [`PLATEAU_ORDER`] = 1/4: the two smallest contact
//! durations improve it by less than a factor `(t_a / t_b)^(1/4)` (1.78
//! per decade of `t_c`), so a smaller `t_c` no longer buys agreement and
//! what is left is a floor (a model difference, or the time-step error at
//! the fixed `t_c / dt`, which is scale-free too: docs/dem.md, "Tangential
//! mapping"). The flag goes to `converge.csv`, the terminal table and the
//! JSON.

use crate::error::CompareError;
use crate::harness::table::cell;
use crate::harness::{Comparison, MetricKind, Source};
use crate::output::{create_dir, num, CsvOut};
use crate::scenario::{Progress, RunOptions, Scenario};
use serde::Serialize;
use std::path::Path;

/// Least-squares slope of `ln d` against `ln t_c` over the points with
/// finite positive `t_c` and `d`; `None` with fewer than two such points or
/// a single distinct `t_c`.
pub fn fit_order(t_c: &[f64], d: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = t_c
        .iter()
        .zip(d)
        .filter(|(t, v)| t.is_finite() && **t > 0.0 && v.is_finite() && **v > 0.0)
        .map(|(t, v)| (t.ln(), v.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The tail order below which a metric is reported as a plateau: the two
/// smallest contact durations improve it by less than `(t_a / t_b)^(1/4)`.
pub const PLATEAU_ORDER: f64 = 0.25;

/// The usable points `(t_c, d)` (both finite and positive) ordered by
/// decreasing `t_c`.
fn usable(t_c: &[f64], d: &[f64]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = t_c
        .iter()
        .zip(d)
        .filter(|(t, v)| t.is_finite() && **t > 0.0 && v.is_finite() && **v > 0.0)
        .map(|(t, v)| (*t, *v))
        .collect();
    pts.sort_by(|a, b| b.0.total_cmp(&a.0));
    pts
}

/// The local order `ln(d_a / d_b) / ln(t_a / t_b)` of two points; `None`
/// for equal `t_c`.
fn local_order(a: (f64, f64), b: (f64, f64)) -> Option<f64> {
    (a.0 != b.0).then(|| (a.1 / b.1).ln() / (a.0 / b.0).ln())
}

/// How a discrepancy ends: the local orders over the two largest and the
/// two smallest usable `t_c`, and whether it sits on a plateau.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ends {
    /// Local order between the two largest `t_c`.
    pub head: f64,
    /// Local order between the two smallest `t_c`.
    pub tail: f64,
    /// `tail < PLATEAU_ORDER`; `None` with fewer than three usable points
    /// (the tail is then the whole study, and the fitted order says it).
    pub plateau: Option<bool>,
}

/// The [`Ends`] of a discrepancy `d` at `t_c` (points with a non-finite or
/// non-positive value are left out, as in [`fit_order`]); `None` with fewer
/// than two usable points of distinct `t_c`.
pub fn ends(t_c: &[f64], d: &[f64]) -> Option<Ends> {
    let pts = usable(t_c, d);
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let head = local_order(pts[0], pts[1])?;
    let tail = local_order(pts[n - 2], pts[n - 1])?;
    Some(Ends {
        head,
        tail,
        plateau: (n >= 3).then_some(tail < PLATEAU_ORDER),
    })
}

/// The fitted order of one DEM-vs-ED metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Order {
    /// The series' name.
    pub series: String,
    /// The observable's name.
    pub observable: String,
    /// The metric.
    pub kind: MetricKind,
    /// The metric's value at each `t_c` (NaN where not computed).
    pub values: Vec<f64>,
    /// The fitted order `p` of `d ~ t_c^p` (NaN if it could not be fitted).
    pub order: f64,
    /// Local order between the two largest `t_c` (NaN without two usable
    /// points).
    pub head_order: f64,
    /// Local order between the two smallest `t_c` (NaN without two usable
    /// points).
    pub tail_order: f64,
    /// True if the tail order is below [`PLATEAU_ORDER`]: the discrepancy
    /// has stopped shrinking. `None` (JSON `null`) with fewer than three
    /// usable points.
    pub plateau: Option<bool>,
}

/// A convergence study.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// The scenario's name.
    pub scenario: String,
    /// The parameter key that was varied.
    pub key: String,
    /// The contact durations, s, in the order run.
    pub t_c: Vec<f64>,
    /// The run at each `t_c`.
    pub runs: Vec<Comparison>,
    /// Every DEM-vs-ED metric with its fitted order.
    pub orders: Vec<Order>,
}

impl Convergence {
    /// Runs `scenario` with `settings` and `key = t_c` for each `t_c`, each
    /// into `out/tc_<t_c>`, and fits the orders; writes `out/converge.csv`.
    pub fn run(
        scenario: &dyn Scenario,
        settings: &[(String, String)],
        t_c: &[f64],
        out: &Path,
        progress: &dyn Progress,
    ) -> Result<Self, CompareError> {
        let Some(key) = scenario.dem_t_c_key() else {
            return Err(CompareError::Inconsistent(format!(
                "scenario {} has no DEM contact duration to vary; compare converge runs the comparison scenarios (see compare list)",
                scenario.name()
            )));
        };
        if t_c.is_empty() {
            return Err(CompareError::Malformed {
                arg: String::new(),
                expected: "--tc with at least one contact duration, e.g. --tc 1e-5,1e-6",
            });
        }
        let mut runs = Vec::new();
        for &tc in t_c {
            let mut s = scenario.converge_settings();
            s.extend(
                settings
                    .iter()
                    .filter(|(k, _)| k != key && scenario.param_key(k) != Some(key))
                    .cloned(),
            );
            s.push((key.to_string(), format!("{tc:e}")));
            let cfg = scenario.configure(&s)?;
            let dir = out.join(format!("tc_{tc:e}"));
            let c = cfg.run(&dir, progress, &RunOptions::default())?;
            runs.push(crate::scenario::with_units(scenario, c));
        }
        let mut orders: Vec<Order> = Vec::new();
        for m in runs[0]
            .metrics
            .iter()
            .filter(|m| m.source == Source::Dem && m.reference == Source::Ed)
        {
            let values: Vec<f64> = runs
                .iter()
                .map(|r| {
                    r.metric(&m.series, &m.observable, Source::Dem, Source::Ed, m.kind)
                        .unwrap_or(f64::NAN)
                })
                .collect();
            let e = ends(t_c, &values);
            orders.push(Order {
                series: m.series.clone(),
                observable: m.observable.clone(),
                kind: m.kind,
                order: fit_order(t_c, &values).unwrap_or(f64::NAN),
                head_order: e.map_or(f64::NAN, |e| e.head),
                tail_order: e.map_or(f64::NAN, |e| e.tail),
                plateau: e.and_then(|e| e.plateau),
                values,
            });
        }
        let c = Self {
            scenario: scenario.name().to_string(),
            key: key.to_string(),
            t_c: t_c.to_vec(),
            runs,
            orders,
        };
        c.write_csv(out)?;
        Ok(c)
    }

    fn write_csv(&self, out: &Path) -> Result<(), CompareError> {
        create_dir(out)?;
        let params = self
            .runs
            .first()
            .map(|r| r.scenario_file())
            .unwrap_or_default();
        let tcs: Vec<String> = self.t_c.iter().map(|t| format!("d_at_{t:e}")).collect();
        let mut header = vec!["series", "observable", "metric"];
        header.extend(tcs.iter().map(String::as_str));
        header.extend(["order", "head_order", "tail_order", "plateau"]);
        let mut w = CsvOut::create(out, "converge.csv", &params, &header)?;
        for o in &self.orders {
            let mut row = vec![o.series.clone(), o.observable.clone(), o.kind.name().into()];
            row.extend(o.values.iter().map(|&v| num(v)));
            row.extend([num(o.order), num(o.head_order), num(o.tail_order)]);
            row.push(plateau_word(o.plateau).into());
            w.row(row)?;
        }
        w.finish()
    }

    /// Lines for people: for `kind`, each observable's DEM-vs-ED value at
    /// each `t_c`, the fitted order, the head and tail orders and the
    /// plateau flag, then one line naming the metrics on a plateau.
    pub fn table(&self, kind: MetricKind) -> Vec<String> {
        let mut rows = vec![{
            let mut h = vec!["observable".to_string()];
            h.extend(self.t_c.iter().map(|t| format!("t_c={t:e}")));
            h.extend(["order", "head", "tail", "plateau"].map(String::from));
            h
        }];
        let order = |p: f64| {
            if p.is_nan() {
                "-".into()
            } else {
                format!("{p:.2}")
            }
        };
        let shown: Vec<&Order> = self.orders.iter().filter(|o| o.kind == kind).collect();
        for o in &shown {
            let mut r = vec![format!("{}/{}", o.series, o.observable)];
            r.extend(o.values.iter().map(|&v| cell(v)));
            r.extend([order(o.order), order(o.head_order), order(o.tail_order)]);
            r.push(plateau_word(o.plateau).into());
            rows.push(r);
        }
        let n = rows[0].len();
        let widths: Vec<usize> = (0..n)
            .map(|k| rows.iter().map(|r| r[k].chars().count()).max().unwrap_or(0))
            .collect();
        let mut lines = vec![format!(
            "{}: DEM vs ED {} ({}) against the DEM contact duration {}; order p of d ~ t_c^p",
            self.scenario,
            kind.name(),
            kind.about(),
            self.key
        )];
        for r in rows {
            let cells: Vec<String> = r
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(k, (c, w))| {
                    if k == 0 {
                        format!("{c:<w$}")
                    } else {
                        format!("{c:>w$}")
                    }
                })
                .collect();
            lines.push(format!("  {}", cells.join("  ").trim_end()));
        }
        let flat: Vec<String> = shown
            .iter()
            .filter(|o| o.plateau == Some(true))
            .map(|o| format!("{}/{}", o.series, o.observable))
            .collect();
        lines.push(format!(
            "  head, tail: local orders over the two largest and the two smallest t_c; plateau: tail < {PLATEAU_ORDER} (less than a factor 1.78 per decade of t_c)"
        ));
        if !flat.is_empty() {
            lines.push(format!(
                "  on a plateau (a smaller t_c no longer reduces the discrepancy): {}",
                flat.join(", ")
            ));
        }
        lines
    }

    /// One JSON object: the provenance (`schema_version`,
    /// `source_revision`), scenario, key, `t_c`, the orders, and each
    /// run's own object.
    pub fn to_json(&self) -> serde_json::Value {
        crate::output::provenance::json_fields(serde_json::json!({
            "scenario": self.scenario,
            "key": self.key,
            "t_c": self.t_c,
            "orders": self.orders,
            "runs": self.runs.iter().map(Comparison::to_json).collect::<Vec<_>>(),
        }))
    }
}

/// The CSV and table word of a plateau flag.
fn plateau_word(p: Option<bool>) -> &'static str {
    match p {
        Some(true) => "yes",
        Some(false) => "no",
        None => "-",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_of_a_power_law() {
        let t = [1e-5, 1e-6, 1e-7];
        let d: Vec<f64> = t.iter().map(|x: &f64| 3.0 * x.powi(2)).collect();
        assert!((fit_order(&t, &d).unwrap() - 2.0).abs() < 1e-9);
        // Zeros and NaN are left out; one point left gives no order.
        assert_eq!(fit_order(&t, &[0.0, f64::NAN, 1.0]), None);
        assert!((fit_order(&t, &[1e-3, 0.0, 1e-5]).unwrap() - 1.0).abs() < 1e-9);
        assert_eq!(fit_order(&[1.0, 1.0], &[1.0, 2.0]), None);
    }

    #[test]
    fn a_floor_is_a_plateau_that_the_fit_hides() {
        let t = [1e-5, 1e-6, 1e-7, 1e-8];
        // The spin1 before the release mapping: the fit says 0.24.
        let d = [1.07595, 0.172291, 0.172412, 0.172425];
        let e = ends(&t, &d).unwrap();
        assert!(fit_order(&t, &d).unwrap() > 0.2);
        assert!((e.head - 0.7956).abs() < 1e-3, "{e:?}");
        assert!(e.tail.abs() < 1e-3, "{e:?}");
        assert_eq!(e.plateau, Some(true));
        // A power law with a floor far below: no plateau yet. In any order.
        let d: Vec<f64> = t.iter().map(|x: &f64| x + 1e-12).collect();
        let e = ends(&[1e-7, 1e-5, 1e-8, 1e-6], &[d[2], d[0], d[3], d[1]]).unwrap();
        assert!((e.tail - 1.0).abs() < 1e-3 && (e.head - 1.0).abs() < 1e-3);
        assert_eq!(e.plateau, Some(false));
        // Tail order 0.25 exactly is shrinking; just below is a plateau.
        let at = |p: f64| ends(&[1.0, 0.1, 0.01], &[1.0, 0.1, 0.1 * 0.1f64.powf(p)]);
        assert_eq!(at(0.26).unwrap().plateau, Some(false));
        assert_eq!(at(0.24).unwrap().plateau, Some(true));
        // Growing is a plateau too; two points give orders but no flag; a
        // zero drops out.
        assert_eq!(ends(&t[..3], &[1.0, 0.5, 0.6]).unwrap().plateau, Some(true));
        assert_eq!(ends(&t[..2], &[1.0, 0.1]).unwrap().plateau, None);
        assert_eq!(ends(&t[..3], &[1.0, 0.0, 0.1]).unwrap().plateau, None);
        assert_eq!(ends(&t[..1], &[1.0]), None);
    }
}
