//! An axis of a line chart: its mapping, range, ticks and labels, and
//! the plotters coordinate that draws the mesh at its ticks.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

use super::ticks::{
    finite_range, geometric_spacing, linear_ticks, log_tick_labels, log_ticks, tick_labels,
};
use super::{Scale, AUTO_LOG_RATIO};

/// One axis: its mapping, its range in plot coordinates (log10 of the
/// value on a log axis), ticks and labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Whether plot coordinates are log10 of the value.
    pub log: bool,
    /// Plot range.
    pub range: (f64, f64),
    /// Labelled ticks, values.
    pub ticks: Vec<f64>,
    /// Their labels.
    pub labels: Vec<String>,
    /// Unlabelled grid values.
    pub minor: Vec<f64>,
}

impl Axis {
    /// The axis of values `vs` with mapping `scale`; `pad` is the fraction
    /// of the range added on both sides of a linear axis (`n` ticks).
    pub fn fit(vs: &[f64], scale: Scale, pad: f64, n: usize) -> Option<Axis> {
        let all = finite_range(vs.iter().copied(), false)?;
        let log = match scale {
            Scale::Linear => false,
            Scale::Log => true,
            Scale::Auto => all.0 > 0.0 && all.1 >= AUTO_LOG_RATIO * all.0 && geometric_spacing(vs),
        };
        if log {
            let (lo, hi) = finite_range(vs.iter().copied(), true)?;
            let (lo, hi) = if hi > lo {
                (lo, hi)
            } else {
                (lo / 2.0, hi * 2.0)
            };
            let (l0, l1) = (lo.log10(), hi.log10());
            let p = pad * (l1 - l0);
            let range = (l0 - p, l1 + p);
            let (ticks, minor) = log_ticks(10f64.powf(range.0), 10f64.powf(range.1));
            let labels = log_tick_labels(&ticks);
            return Some(Axis {
                log,
                range,
                ticks,
                labels,
                minor,
            });
        }
        let (lo, hi) = all;
        let range = if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
            // A flat curve: a band of 10 % of its value, or +-1 around 0.
            let half = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
            (lo - half, hi + half)
        } else {
            let p = pad * (hi - lo);
            (lo - p, hi + p)
        };
        let ticks = linear_ticks(range.0, range.1, n);
        let labels = tick_labels(&ticks);
        Some(Axis {
            log,
            range,
            ticks,
            labels,
            minor: Vec::new(),
        })
    }

    /// A linear axis over exactly `[lo, hi]` with about `n` ticks.
    pub fn linear(lo: f64, hi: f64, n: usize) -> Axis {
        let ticks = linear_ticks(lo, hi, n);
        let labels = tick_labels(&ticks);
        Axis {
            log: false,
            range: (lo, hi),
            ticks,
            labels,
            minor: Vec::new(),
        }
    }

    /// A log axis over exactly `[lo, hi]` (positive values).
    pub fn log(lo: f64, hi: f64) -> Axis {
        let (ticks, minor) = log_ticks(lo, hi);
        let labels = log_tick_labels(&ticks);
        Axis {
            log: true,
            range: (lo.log10(), hi.log10()),
            ticks,
            labels,
            minor,
        }
    }

    /// The plot coordinate of value `v` (`None` for a non-positive value on
    /// a log axis, or a non-finite one).
    pub fn map(&self, v: f64) -> Option<f64> {
        if !v.is_finite() || (self.log && v <= 0.0) {
            return None;
        }
        Some(if self.log { v.log10() } else { v })
    }

    /// The plotters coordinate: the plot range with the ticks as bold key
    /// points and the minor values as light ones.
    pub fn coord(&self) -> Ticked {
        Ticked {
            inner: (self.range.0..self.range.1).into(),
            bold: self.ticks.iter().filter_map(|&v| self.map(v)).collect(),
            light: self.minor.iter().filter_map(|&v| self.map(v)).collect(),
        }
    }

    /// The label of the tick at plot coordinate `p`.
    pub fn label_at(&self, p: f64) -> String {
        self.ticks
            .iter()
            .zip(&self.labels)
            .filter_map(|(&v, l)| self.map(v).map(|m| ((m - p).abs(), l)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, l)| l.clone())
            .unwrap_or_default()
    }
}

/// A linear plotters coordinate whose key points are given: the ticks of
/// an [`Axis`] (mesh lines and labels at them, nowhere else).
#[derive(Clone)]
pub struct Ticked {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.inner.range()
    }
}
