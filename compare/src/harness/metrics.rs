//! Named discrepancy metrics between two curves of one observable.
//!
//! A metric compares a test curve `a` (e.g. DEM) with a reference curve
//! `b` (e.g. ED, or the analytic curve). The comparison points are the
//! test curve's x values inside the reference's x range; the reference is
//! taken there by linear interpolation ([`Curve::at`], exact where both
//! share their x, as in a sweep). Points with a missing value on either
//! side are left out. With `d_k = a(x_k) - b(x_k)`:
//!
//! - `max_rel_err`: `max_k |d_k| / max(|b_k|, s)` (`s`: the observable's
//!   [`Observable::scale`]; points with a zero denominator are left out);
//! - `max_abs_err`: `max_k |d_k|`, in the observable's unit;
//! - `l2`: `sqrt( integral (a - b)^2 dx / (x_last - x_first) )` by the
//!   trapezoid rule over the comparison points, the L2 norm over time (or
//!   angle) divided by the square root of the range: the root-mean-square
//!   difference, in the observable's unit (`|d|` for a single point);
//! - `final_rel_err`: `|d_last| / max(|b_last|, s)` at the last comparison
//!   point (NaN if that denominator is 0);
//! - `final_abs_err`: `|d_last|`.

use super::series::{Curve, Observable, Source};
use serde::Serialize;

/// Which discrepancy a [`Metric`] measures (formulas in the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MetricKind {
    /// Largest pointwise relative error.
    MaxRelErr,
    /// Largest pointwise absolute error.
    MaxAbsErr,
    /// Root-mean-square difference over the x range (L2 over x).
    L2,
    /// Relative error of the last compared value.
    FinalRelErr,
    /// Absolute error of the last compared value.
    FinalAbsErr,
}

impl MetricKind {
    /// Every kind, in display order.
    pub const ALL: [MetricKind; 5] = [
        MetricKind::MaxRelErr,
        MetricKind::MaxAbsErr,
        MetricKind::L2,
        MetricKind::FinalRelErr,
        MetricKind::FinalAbsErr,
    ];

    /// The unit of a metric of this kind for an observable in `unit`:
    /// none for the relative errors, the observable's for the others.
    pub fn unit(self, unit: &str) -> &str {
        match self {
            MetricKind::MaxRelErr | MetricKind::FinalRelErr => "",
            MetricKind::MaxAbsErr | MetricKind::L2 | MetricKind::FinalAbsErr => unit,
        }
    }

    /// The name in tables, CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            MetricKind::MaxRelErr => "max_rel_err",
            MetricKind::MaxAbsErr => "max_abs_err",
            MetricKind::L2 => "l2",
            MetricKind::FinalRelErr => "final_rel_err",
            MetricKind::FinalAbsErr => "final_abs_err",
        }
    }

    /// What it is, in one line.
    pub fn about(self) -> &'static str {
        match self {
            MetricKind::MaxRelErr => {
                "maximum over the points of |a - b| / max(|b|, scale) (b: the reference)"
            }
            MetricKind::MaxAbsErr => "maximum over the points of |a - b|, in the observable's unit",
            MetricKind::L2 => {
                "root-mean-square of a - b over the x range (trapezoid rule): L2 over x / sqrt(range)"
            }
            MetricKind::FinalRelErr => "|a - b| / max(|b|, scale) at the last compared point",
            MetricKind::FinalAbsErr => "|a - b| at the last compared point",
        }
    }

    /// The kind called `name` ([`MetricKind::name`]).
    pub fn from_name(name: &str) -> Option<MetricKind> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether the value carries the observable's unit (else it is a ratio).
    pub fn has_unit(self) -> bool {
        matches!(
            self,
            MetricKind::MaxAbsErr | MetricKind::L2 | MetricKind::FinalAbsErr
        )
    }
}

/// One discrepancy: `kind` of `source` against `reference` for an
/// observable of a series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metric {
    /// The series' name.
    pub series: String,
    /// The observable's name.
    pub observable: String,
    /// The observable's unit (the unit of absolute metrics).
    pub unit: String,
    /// The compared curve.
    pub source: Source,
    /// The curve it is compared with.
    pub reference: Source,
    /// What is measured.
    pub kind: MetricKind,
    /// The value (NaN when no point could be compared).
    pub value: f64,
    /// Points compared.
    pub points: usize,
}

/// The compared differences `(x, a - b, b)` of `a` against `b`.
pub fn differences(a: &Curve, b: &Curve) -> Vec<(f64, f64, f64)> {
    a.x.iter()
        .zip(&a.y)
        .filter_map(|(&x, &ya)| {
            let yb = b.at(x)?;
            ya.is_finite().then_some((x, ya - yb, yb))
        })
        .collect()
}

/// Every [`MetricKind`] of `source` against `reference` for `obs`; empty if
/// either curve is missing.
pub fn compare_curves(
    series: &str,
    obs: &Observable,
    source: Source,
    reference: Source,
) -> Vec<Metric> {
    let (Some(a), Some(b)) = (obs.curve(source), obs.curve(reference)) else {
        return Vec::new();
    };
    let d = differences(a, b);
    let s = obs.scale;
    let rel = |dk: f64, bk: f64| {
        let den = bk.abs().max(s);
        (den > 0.0).then(|| dk.abs() / den)
    };
    let value = |kind: MetricKind| -> f64 {
        if d.is_empty() {
            return f64::NAN;
        }
        match kind {
            MetricKind::MaxRelErr => d
                .iter()
                .filter_map(|&(_, dk, bk)| rel(dk, bk))
                .fold(f64::NAN, f64::max),
            MetricKind::MaxAbsErr => d.iter().map(|&(_, dk, _)| dk.abs()).fold(0.0, f64::max),
            MetricKind::L2 => l2(&d),
            MetricKind::FinalRelErr => {
                let &(_, dk, bk) = d.last().expect("not empty");
                rel(dk, bk).unwrap_or(f64::NAN)
            }
            MetricKind::FinalAbsErr => d.last().expect("not empty").1.abs(),
        }
    };
    MetricKind::ALL
        .into_iter()
        .map(|kind| Metric {
            series: series.to_string(),
            observable: obs.name.clone(),
            unit: obs.unit.clone(),
            source,
            reference,
            kind,
            value: value(kind),
            points: d.len(),
        })
        .collect()
}

/// Root-mean-square of the differences over their x range, trapezoid rule.
fn l2(d: &[(f64, f64, f64)]) -> f64 {
    if d.len() == 1 {
        return d[0].1.abs();
    }
    let range = d[d.len() - 1].0 - d[0].0;
    if range <= 0.0 {
        // All at one x: the plain root mean square.
        return (d.iter().map(|p| p.1 * p.1).sum::<f64>() / d.len() as f64).sqrt();
    }
    let integral: f64 = d
        .windows(2)
        .map(|w| 0.5 * (w[0].1 * w[0].1 + w[1].1 * w[1].1) * (w[1].0 - w[0].0))
        .sum();
    (integral / range).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(a: Vec<f64>, b: Vec<f64>, x: Vec<f64>) -> Observable {
        Observable::new("o", "m", "")
            .with(Curve::new(Source::Dem, x.clone(), a))
            .with(Curve::new(Source::Ed, x, b))
    }

    fn get(m: &[Metric], k: MetricKind) -> f64 {
        m.iter().find(|q| q.kind == k).unwrap().value
    }

    #[test]
    fn metrics_of_a_constant_offset() {
        // a = b + 0.1 over x in [0, 2]: every absolute metric is 0.1.
        let x = vec![0.0, 1.0, 2.0];
        let o = obs(vec![1.1, 2.1, 4.1], vec![1.0, 2.0, 4.0], x);
        let m = compare_curves("s", &o, Source::Dem, Source::Ed);
        assert_eq!(m.len(), MetricKind::ALL.len());
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(get(&m, MetricKind::MaxAbsErr), 0.1));
        assert!(close(get(&m, MetricKind::L2), 0.1));
        assert!(close(get(&m, MetricKind::MaxRelErr), 0.1));
        assert!(close(get(&m, MetricKind::FinalRelErr), 0.1 / 4.0));
        assert!(close(get(&m, MetricKind::FinalAbsErr), 0.1));
        assert_eq!(m[0].points, 3);
    }

    #[test]
    fn l2_is_the_rms_over_x() {
        // d = x on [0, 1] sampled at 0, 1: trapezoid gives (0 + 1)/2 = 0.5,
        // so l2 = sqrt(0.5).
        let o = obs(vec![0.0, 1.0], vec![0.0, 0.0], vec![0.0, 1.0]);
        let m = compare_curves("s", &o, Source::Dem, Source::Ed);
        assert!((get(&m, MetricKind::L2) - 0.5f64.sqrt()).abs() < 1e-12);
        // Relative errors against a zero reference: no point qualifies.
        assert!(get(&m, MetricKind::MaxRelErr).is_nan());
        // With a scale of 2 they do.
        let o = o.with_scale(2.0);
        let m = compare_curves("s", &o, Source::Dem, Source::Ed);
        assert!((get(&m, MetricKind::MaxRelErr) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn interpolates_the_reference_and_skips_outside() {
        let o = Observable::new("o", "", "")
            .with(Curve::new(
                Source::Dem,
                vec![0.5, 1.5, 3.0],
                vec![1.0, 3.0, 0.0],
            ))
            .with(Curve::new(Source::Analytic, vec![0.0, 2.0], vec![0.0, 4.0]));
        let m = compare_curves("s", &o, Source::Dem, Source::Analytic);
        // Reference 2x at 0.5 and 1.5: differences 0 and 0; x = 3 is outside.
        assert_eq!(m[0].points, 2);
        assert_eq!(get(&m, MetricKind::MaxAbsErr), 0.0);
        assert!(compare_curves("s", &o, Source::Ed, Source::Analytic).is_empty());
    }

    #[test]
    fn names_round_trip() {
        for k in MetricKind::ALL {
            assert_eq!(MetricKind::from_name(k.name()), Some(k));
            assert!(!k.about().is_empty());
        }
        assert_eq!(MetricKind::from_name("nope"), None);
    }
}
