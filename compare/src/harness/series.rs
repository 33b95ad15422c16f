//! Observables against an x variable, one curve per source.
//!
//! A [`Series`] has one x variable (name and unit: `t` in ms, `psi` in deg)
//! and any number of [`Observable`]s; each observable has at most one
//! [`Curve`] per [`Source`]. Curves carry their own x values, so sources
//! sampled at different x (ED at collision counts, DEM at steps) fit in one
//! series; metrics interpolate the reference linearly
//! ([`Curve::at`]). A `NaN` y is a missing value (a plot gap, skipped by
//! the metrics).
//!
//! CSV layout ([`Series::write_csv`]): the run's parameters as `# ` lines
//! ([`crate::output::CsvOut`]), then one column for x (`psi_deg`) and one
//! per observable and source, named observable, source and unit suffix
//! ([`Observable::column`]: `eps_eff_ED`, `spin1_DEM_rad_s`, ...), one row
//! per distinct x of any curve, `NaN` where a curve has no value at that x.

use crate::error::CompareError;
use crate::output::{num, provenance, CsvOut};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Where a curve comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Source {
    /// The event-driven hard-disk engine (`ed`).
    #[serde(rename = "ED")]
    Ed,
    /// The soft-sphere reference in its spring-dashpot mode (`dem`,
    /// docs/model.md section 6).
    #[serde(rename = "DEM")]
    Dem,
    /// rapier2d's own impulse solver (`dem`'s rapier-native mode,
    /// docs/model.md section 7).
    #[serde(rename = "rapier-native")]
    RapierNative,
    /// A closed form (Walton's rule, free fall, static overlaps, ...).
    #[serde(rename = "analytic")]
    Analytic,
}

impl Source {
    /// Every source, in display order.
    pub const ALL: [Source; 4] = [
        Source::Ed,
        Source::Dem,
        Source::RapierNative,
        Source::Analytic,
    ];

    /// The name in tables, CSV headers, plots and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Source::Ed => "ED",
            Source::Dem => "DEM",
            Source::RapierNative => "rapier-native",
            Source::Analytic => "analytic",
        }
    }
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One source's values of an observable: points `(x[k], y[k])`, x
/// ascending (as sampled; [`Curve::at`] needs ascending x).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Where the values come from.
    pub source: Source,
    /// x values, in the series' x unit, ascending.
    pub x: Vec<f64>,
    /// y values, in the observable's unit (`NaN`: missing).
    pub y: Vec<f64>,
}

impl Curve {
    /// A curve from its points (`x` and `y` of equal length).
    pub fn new(source: Source, x: Vec<f64>, y: Vec<f64>) -> Self {
        debug_assert_eq!(x.len(), y.len(), "a curve needs one y per x");
        Self { source, x, y }
    }

    /// An empty curve.
    pub fn empty(source: Source) -> Self {
        Self::new(source, Vec::new(), Vec::new())
    }

    /// Appends a point.
    pub fn push(&mut self, x: f64, y: f64) {
        self.x.push(x);
        self.y.push(y);
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True without points.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The last point with a finite y.
    pub fn last(&self) -> Option<(f64, f64)> {
        self.x
            .iter()
            .zip(&self.y)
            .rev()
            .find(|(_, y)| y.is_finite())
            .map(|(&x, &y)| (x, y))
    }

    /// The value at `x` by linear interpolation between the neighbouring
    /// points (exact at a point); `None` outside `[x_first, x_last]` or
    /// next to a missing value.
    pub fn at(&self, x: f64) -> Option<f64> {
        let n = self.x.len();
        if n == 0 || !x.is_finite() {
            return None;
        }
        // First index with self.x[k] >= x.
        let k = self.x.partition_point(|&xi| xi < x);
        if k == n {
            return None;
        }
        if self.x[k] == x {
            return self.y[k].is_finite().then_some(self.y[k]);
        }
        if k == 0 {
            return None;
        }
        let (x0, x1, y0, y1) = (self.x[k - 1], self.x[k], self.y[k - 1], self.y[k]);
        let y = y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        y.is_finite().then_some(y)
    }
}

/// One measured quantity, with a curve per source.
#[derive(Debug, Clone, PartialEq)]
pub struct Observable {
    /// Name (a CSV column stem: letters, digits, `_`), e.g. `eps_eff`.
    pub name: String,
    /// Unit ("" for dimensionless), e.g. `rad/s`.
    pub unit: String,
    /// One line saying what it is.
    pub about: String,
    /// Magnitude below which relative errors are taken against this value
    /// instead of the reference's own (0: points where the reference is
    /// exactly 0 are left out of relative errors). Default 0.
    pub scale: f64,
    /// The curves, at most one per source.
    pub curves: Vec<Curve>,
}

impl Observable {
    /// An observable without curves.
    pub fn new(name: impl Into<String>, unit: impl Into<String>, about: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            about: about.into(),
            scale: 0.0,
            curves: Vec::new(),
        }
    }

    /// The name of `source`'s column in a series' CSV and of its final
    /// value in a summary: the observable's name, the source's and the
    /// unit suffix (`spin1_DEM_rad_s`; `eps_ED` for a dimensionless one).
    pub fn column(&self, source: Source) -> String {
        format!(
            "{}_{}{}",
            self.name,
            source.name(),
            provenance::unit_suffix(&self.unit)
        )
    }

    /// The same observable with the relative-error floor `scale`.
    pub fn with_scale(mut self, scale: f64) -> Self {
        self.scale = scale;
        self
    }

    /// The same observable with `curve` added (replacing a curve of the
    /// same source).
    pub fn with(mut self, curve: Curve) -> Self {
        self.set(curve);
        self
    }

    /// Adds `curve`, replacing a curve of the same source.
    pub fn set(&mut self, curve: Curve) {
        match self.curves.iter_mut().find(|c| c.source == curve.source) {
            Some(c) => *c = curve,
            None => self.curves.push(curve),
        }
    }

    /// Appends a point to the curve of `source` (created if needed).
    pub fn push(&mut self, source: Source, x: f64, y: f64) {
        if let Some(c) = self.curves.iter_mut().find(|c| c.source == source) {
            c.push(x, y);
        } else {
            self.curves.push(Curve::new(source, vec![x], vec![y]));
        }
    }

    /// The curve of `source`.
    pub fn curve(&self, source: Source) -> Option<&Curve> {
        self.curves.iter().find(|c| c.source == source)
    }

    /// The label of plots and tables: `name [unit]`, or the name alone.
    pub fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }
}

/// Observables against one x variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Name (the CSV file stem and plot-name prefix), e.g. `sweep`.
    pub name: String,
    /// One line saying what it shows.
    pub about: String,
    /// Name of the x variable, e.g. `psi`, `t`.
    pub x_name: String,
    /// Unit of x, e.g. `deg`, `ms`.
    pub x_unit: String,
    /// The observables.
    pub observables: Vec<Observable>,
    /// Closed forms sampled densely, by observable name, for the plots
    /// only (so a kink between two sample points is drawn): never in the
    /// CSV or the metrics, which use the samples.
    pub dense: Vec<(String, Curve)>,
}

impl Series {
    /// A series without observables.
    pub fn new(
        name: impl Into<String>,
        about: impl Into<String>,
        x_name: impl Into<String>,
        x_unit: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            about: about.into(),
            x_name: x_name.into(),
            x_unit: x_unit.into(),
            observables: Vec::new(),
            dense: Vec::new(),
        }
    }

    /// The dense closed-form curve of observable `name`, if there is one.
    pub fn dense_for(&self, name: &str) -> Option<&Curve> {
        self.dense.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// Adds an observable (replacing one of the same name) and returns it.
    pub fn add(&mut self, obs: Observable) -> &mut Observable {
        let k = match self.observables.iter().position(|o| o.name == obs.name) {
            Some(k) => {
                self.observables[k] = obs;
                k
            }
            None => {
                self.observables.push(obs);
                self.observables.len() - 1
            }
        };
        &mut self.observables[k]
    }

    /// The observable called `name`.
    pub fn observable(&self, name: &str) -> Option<&Observable> {
        self.observables.iter().find(|o| o.name == name)
    }

    /// The observable called `name`, mutable.
    pub fn observable_mut(&mut self, name: &str) -> Option<&mut Observable> {
        self.observables.iter_mut().find(|o| o.name == name)
    }

    /// The x column's header: the name and its unit suffix (`psi_deg`,
    /// `v_n_m_s`), or `x_name` alone without a unit
    /// ([`provenance::unit_suffix`]).
    pub fn x_header(&self) -> String {
        format!("{}{}", self.x_name, provenance::unit_suffix(&self.x_unit))
    }

    /// The x axis label: `psi [deg]`.
    pub fn x_label(&self) -> String {
        if self.x_unit.is_empty() {
            self.x_name.clone()
        } else {
            format!("{} [{}]", self.x_name, self.x_unit)
        }
    }

    /// Every distinct x of every curve, ascending.
    pub fn all_x(&self) -> Vec<f64> {
        let mut xs: Vec<f64> = self
            .observables
            .iter()
            .flat_map(|o| o.curves.iter().flat_map(|c| c.x.iter().copied()))
            .filter(|x| !x.is_nan())
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs
    }

    /// Writes `dir/<name>.csv` (layout in the module docs) headed by
    /// `params` (a TOML document) and returns its path.
    pub fn write_csv(&self, dir: &Path, params: &str) -> Result<PathBuf, CompareError> {
        let file = format!("{}.csv", self.name);
        let mut header = vec![self.x_header()];
        let mut cols: Vec<&Curve> = Vec::new();
        for o in &self.observables {
            for s in Source::ALL {
                if let Some(c) = o.curve(s) {
                    header.push(o.column(s));
                    cols.push(c);
                }
            }
        }
        let refs: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut w = CsvOut::create(dir, &file, params, &refs)?;
        // Each curve's points in x order: a cursor per column.
        let mut cursor = vec![0usize; cols.len()];
        for x in self.all_x() {
            let mut row = vec![num(x)];
            for (c, k) in cols.iter().zip(cursor.iter_mut()) {
                while *k < c.x.len() && c.x[*k] < x {
                    *k += 1;
                }
                if *k < c.x.len() && c.x[*k] == x {
                    row.push(num(c.y[*k]));
                    *k += 1;
                } else {
                    row.push(num(f64::NAN));
                }
            }
            w.row(row)?;
        }
        w.finish()?;
        Ok(dir.join(file))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::read_csv;

    #[test]
    fn interpolation_inside_and_outside() {
        let c = Curve::new(Source::Ed, vec![0.0, 1.0, 3.0], vec![0.0, 2.0, 6.0]);
        assert_eq!(c.at(0.0), Some(0.0));
        assert_eq!(c.at(0.5), Some(1.0));
        assert_eq!(c.at(2.0), Some(4.0));
        assert_eq!(c.at(3.0), Some(6.0));
        assert_eq!(c.at(-0.1), None);
        assert_eq!(c.at(3.1), None);
        assert_eq!(c.last(), Some((3.0, 6.0)));
        let gap = Curve::new(Source::Dem, vec![0.0, 1.0], vec![1.0, f64::NAN]);
        assert_eq!(gap.at(0.5), None);
        assert_eq!(gap.last(), Some((0.0, 1.0)));
    }

    #[test]
    fn csv_has_union_of_x_and_nan_for_missing() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Series::new("demo", "a demo", "t", "ms");
        s.add(Observable::new("e", "J", "energy")).set(Curve::new(
            Source::Ed,
            vec![0.0, 1.0],
            vec![1.0, 2.0],
        ));
        s.observable_mut("e").unwrap().push(Source::Dem, 0.5, 1.5);
        let path = s.write_csv(dir.path(), "seed = 3").unwrap();
        let t = read_csv(&path).unwrap();
        assert_eq!(t.params, "seed = 3");
        assert_eq!(t.header, vec!["t_ms", "e_ED_J", "e_DEM_J"]);
        assert_eq!(
            t.rows,
            vec![
                vec!["0", "1", "NaN"],
                vec!["0.5", "NaN", "1.5"],
                vec!["1", "2", "NaN"]
            ]
        );
    }
}
