//! `compare converge`: the ED/DEM discrepancy as the DEM contact duration
//! shrinks.
//!
//! Hard-disk behaviour is the limit `t_c -> 0` of the soft-sphere model
//! (physics.md section 6), so every DEM-vs-ED metric should shrink with
//! `t_c`. The scenario is run once per `t_c` (its parameter
//! [`crate::scenario::Scenario::dem_t_c_key`], in s) and for every metric of
//! DEM against ED the order `p` of `d ~ C t_c^p` is fitted by least squares
//! on `ln d = ln C + p ln t_c` over the runs where `d` is finite and
//! positive (a zero discrepancy has no logarithm; fewer than two such runs
//! give no order). A metric that does not shrink has `p <= 0`; a
//! discrepancy that stops at a floor shows as a falling local order
//! between the smaller `t_c`.

use super::comparison::Comparison;
use super::metrics::MetricKind;
use super::series::Source;
use super::table::cell;
use crate::error::CompareError;
use crate::output::{create_dir, num, CsvOut};
use crate::scenario::{Progress, Scenario};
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
            let mut s: Vec<(String, String)> =
                settings.iter().filter(|(k, _)| k != key).cloned().collect();
            s.push((key.to_string(), format!("{tc:e}")));
            scenario.check(&s)?;
            let dir = out.join(format!("tc_{tc:e}"));
            runs.push(scenario.run_comparison(&s, &dir, progress)?);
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
            orders.push(Order {
                series: m.series.clone(),
                observable: m.observable.clone(),
                kind: m.kind,
                order: fit_order(t_c, &values).unwrap_or(f64::NAN),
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
        header.push("order");
        let mut w = CsvOut::create(out, "converge.csv", &params, &header)?;
        for o in &self.orders {
            let mut row = vec![o.series.clone(), o.observable.clone(), o.kind.name().into()];
            row.extend(o.values.iter().map(|&v| num(v)));
            row.push(num(o.order));
            w.row(row)?;
        }
        w.finish()
    }

    /// Lines for people: for `kind`, each observable's DEM-vs-ED value at
    /// each `t_c` and the fitted order.
    pub fn table(&self, kind: MetricKind) -> Vec<String> {
        let mut rows = vec![{
            let mut h = vec!["observable".to_string()];
            h.extend(self.t_c.iter().map(|t| format!("t_c={t:e}")));
            h.push("order".into());
            h
        }];
        for o in self.orders.iter().filter(|o| o.kind == kind) {
            let mut r = vec![format!("{}/{}", o.series, o.observable)];
            r.extend(o.values.iter().map(|&v| cell(v)));
            r.push(if o.order.is_nan() {
                "-".into()
            } else {
                format!("{:.2}", o.order)
            });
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
        lines
    }

    /// One JSON object: scenario, key, `t_c`, the orders, and each run's
    /// own object.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::json!({
            "scenario": self.scenario,
            "key": self.key,
            "t_c": self.t_c,
            "orders": self.orders,
            "runs": self.runs.iter().map(Comparison::to_json).collect::<Vec<_>>(),
        })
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
}
