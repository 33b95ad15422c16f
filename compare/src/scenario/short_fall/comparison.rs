//! The short fall's comparison: the ED and DEM realizations' means as the
//! harness's series (centre of mass, energies, wall slip, layer velocities,
//! packing fractions), with their discrepancies, and the packing profiles
//! table (docs/validation-fall-cooling.md, "short-fall").

use super::*;
use crate::harness::{Curve, Observable, Series, Source};
use crate::observables::velocity::free_fall;
use crate::output::{num, CsvOut};

/// An observable of a sample.
type Of<'a> = Box<dyn Fn(&Sample) -> f64 + 'a>;

/// An observable of the time series: its ED and DEM values from `f`, and
/// its analytic curve if it has one.
struct Row<'a> {
    o: Observable,
    f: Of<'a>,
    analytic: Option<Vec<f64>>,
}

impl<'a> Row<'a> {
    fn new(o: Observable, f: Of<'a>) -> Self {
        Self {
            o,
            f,
            analytic: None,
        }
    }

    fn analytic(self, y: Vec<f64>) -> Self {
        Self {
            analytic: Some(y),
            ..self
        }
    }
}

/// The final values of the summary: means and standard errors over the
/// realizations (the lag at the end behind each run's own free fall, mm,
/// and the energy dissipated, J/m), the largest ED balance error and
/// overlap, the mean initial bulk packing fraction.
struct FinalStats {
    lag_ed: (f64, f64),
    lag_dem: (f64, f64),
    diss_ed: (f64, f64),
    diss_dem: (f64, f64),
    lag_diff: (f64, f64),
    diss_ratio: (f64, f64),
    balance: f64,
    overlap: f64,
    phi_bulk: String,
}

impl ShortFallRun {
    /// The slices the pile occupies in either engine at sample `k`: those
    /// with a packing fraction above 0.05 in one of them.
    fn occupied(&self, k: usize) -> Vec<usize> {
        let (a, b) = (&self.ed.samples[k].profile, &self.dem.samples[k].profile);
        (0..a.len())
            .filter(|&j| a[j] > 0.05 || b[j] > 0.05)
            .collect()
    }

    /// Mean absolute difference of the ED and DEM packing-fraction profiles
    /// over the occupied slices at each sample (NaN if none).
    pub fn profile_difference(&self) -> Vec<f64> {
        (0..self.ed.samples.len().min(self.dem.samples.len()))
            .map(|k| {
                let occ = self.occupied(k);
                let (a, b) = (&self.ed.samples[k].profile, &self.dem.samples[k].profile);
                if occ.is_empty() {
                    f64::NAN
                } else {
                    occ.iter().map(|&j| (a[j] - b[j]).abs()).sum::<f64>() / occ.len() as f64
                }
            })
            .collect()
    }

    /// The series, metrics and summary of the run.
    pub fn comparison(&self) -> Result<Comparison, CompareError> {
        let mut c = Comparison::new("short-fall", self.params.to_toml()?);
        c.add_series(self.time_series());
        c.add_series(self.profile_series());
        c.compare(Source::Dem, Source::Ed);
        c.compare(Source::Ed, Source::Analytic);
        c.compare(Source::Dem, Source::Analytic);
        let st = self.final_stats();
        c.fields = self.fields(&st);
        c.text = self.text(&st);
        c.wall_s = self.ed.wall_s + self.dem.wall_s;
        Ok(c)
    }

    /// The first ED sample (the mean state at `t = 0`).
    fn s0(&self) -> &Sample {
        &self.ed.samples[0]
    }

    /// The centre of mass's free fall from its state at `t = 0`, `(y, v)`
    /// at time `t` s.
    fn free_at(&self, t: f64) -> (f64, f64) {
        let s0 = self.s0();
        free_fall(s0.y_cm, s0.vy_cm, self.g_y, t)
    }

    /// The centre of mass's height above its free fall at sample `s`, mm.
    fn lag_mm(&self, s: &Sample) -> f64 {
        (s.y_cm - self.free_at(s.t).0) * 1e3
    }

    /// The free-fall speed reached at the end, m/s: the scale of the
    /// velocities' relative errors.
    fn v_end(&self) -> f64 {
        (self.g_y * self.params.t_end_ms * 1e-3).abs()
    }

    /// The observables against time, each with its ED and DEM curves (and
    /// the analytic one where there is one), and the profiles' difference.
    fn time_series(&self) -> Series {
        let (ed, dem) = (&self.ed, &self.dem);
        let (t_ed, t_dem) = (ed.t_ms(), dem.t_ms());
        let mut s = Series::new("time", "the falling pile against time", "t", "ms");
        let rows = self.fall_rows().into_iter();
        for r in rows.chain(self.energy_rows()).chain(self.layer_rows()) {
            let mut o =
                r.o.with(Curve::new(Source::Ed, t_ed.clone(), ed.values(&r.f)))
                    .with(Curve::new(Source::Dem, t_dem.clone(), dem.values(&r.f)));
            if let Some(y) = r.analytic {
                o = o.with(Curve::new(Source::Analytic, t_ed.clone(), y));
            }
            s.add(o);
        }
        s.add(
            Observable::new(
                "profile_diff",
                "",
                "mean |phi_DEM - phi_ED| over the slices the pile occupies",
            )
            .with(Curve::new(Source::Dem, t_dem, self.profile_difference())),
        );
        s
    }

    /// The centre of mass: height, lag behind the free fall, velocity.
    /// Relative errors of the height against at least one d0 (it starts
    /// near 10 mm and falls by 0.5 mm), of the velocity against the
    /// free-fall speed reached at the end.
    fn fall_rows(&self) -> Vec<Row<'_>> {
        let p = &self.params;
        let free: Vec<(f64, f64)> = self.ed.samples.iter().map(|s| self.free_at(s.t)).collect();
        vec![
            Row::new(
                Observable::new("y_com", "mm", "centre-of-mass height (analytic: free fall)")
                    .with_scale(p.d0_mm),
                Box::new(|s| s.y_cm * 1e3),
            )
            .analytic(free.iter().map(|f| f.0 * 1e3).collect()),
            Row::new(
                Observable::new("lag", "mm", "centre-of-mass height above the free fall")
                    .with_scale(0.01 * p.d0_mm),
                Box::new(|s| self.lag_mm(s)),
            ),
            Row::new(
                Observable::new(
                    "vy_com",
                    "m/s",
                    "centre-of-mass vertical velocity (analytic: free fall)",
                )
                .with_scale(self.v_end()),
                Box::new(|s| s.vy_cm),
            )
            .analytic(free.iter().map(|f| f.1).collect()),
        ]
    }

    /// The energies, with relative errors against the energy in play at
    /// the end; the translational one against the dissipation-free free
    /// fall.
    fn energy_rows(&self) -> Vec<Row<'_>> {
        let e_scale = self
            .ed
            .samples
            .last()
            .map_or(0.0, |l| l.e_tr + l.e_rot + l.e_diss);
        let e_tr0 = self.s0().e_tr;
        let free = |s: &Sample| e_tr0 + 0.5 * self.mass * (self.g_y * s.t).powi(2);
        vec![
            Row::new(
                Observable::new(
                    "E_tr",
                    "J/m",
                    "translational kinetic energy (analytic: free fall without dissipation)",
                )
                .with_scale(e_scale),
                Box::new(|s| s.e_tr),
            )
            .analytic(self.ed.values(free)),
            Row::new(
                Observable::new("E_rot", "J/m", "rotational kinetic energy").with_scale(e_scale),
                Box::new(|s| s.e_rot),
            ),
            Row::new(
                Observable::new("E_diss", "J/m", "energy dissipated by collisions")
                    .with_scale(e_scale),
                Box::new(|s| s.e_diss),
            ),
        ]
    }

    /// The wall layer's slip, the layers' velocities (relative errors
    /// against the free-fall speed at the end), the core's packing
    /// fraction and the collisions.
    fn layer_rows(&self) -> Vec<Row<'_>> {
        let v_end = self.v_end();
        let velocity = |name: &'static str, about: &'static str, f: Of<'static>| {
            Row::new(Observable::new(name, "m/s", about).with_scale(v_end), f)
        };
        vec![
            velocity(
                "slip",
                "mean vertical velocity of the wall-layer contact points",
                Box::new(|s| s.slip),
            ),
            velocity(
                "vy_wall",
                "mean vertical velocity of the wall layer (one d0)",
                Box::new(|s| s.vy_wall),
            ),
            velocity(
                "vy_centre",
                "mean vertical velocity of the centre layer (one d0)",
                Box::new(|s| s.vy_centre),
            ),
            Row::new(
                Observable::new(
                    "phi_core",
                    "",
                    "packing fraction of the core (10th to 90th height percentile)",
                ),
                Box::new(|s| s.phi_core),
            ),
            Row::new(
                Observable::new(
                    "collisions",
                    "",
                    "collisions per particle 2 C / N (DEM: contacts begun)",
                ),
                Box::new(|s| s.collisions),
            ),
        ]
    }

    /// The first and last slice of the profiles at the start and at the
    /// end (`pe`, `pd`: the ED and DEM ones) that the pile occupies at
    /// either time, with one empty slice on each side.
    fn profile_span(&self, pe: &[f64], pd: &[f64]) -> (usize, usize) {
        let s0 = self.s0();
        let n = self.slices.n;
        let full = |j: usize| s0.profile[j] > 0.0 || pe[j] > 0.0 || pd[j] > 0.0;
        let lo = (0..n).find(|&j| full(j)).unwrap_or(0).saturating_sub(1);
        let hi = (0..n)
            .rev()
            .find(|&j| full(j))
            .map_or(0, |j| (j + 1).min(n - 1));
        (lo, hi)
    }

    /// The packing profile at the start and at the end, against height,
    /// over the slices of [`ShortFallRun::profile_span`].
    fn profile_series(&self) -> Series {
        let mut s = Series::new(
            "profile",
            "packing fraction against height at the start and at the end",
            "y",
            "mm",
        );
        let end = |r: &EngineRun| {
            r.samples
                .last()
                .map(|s| s.profile.clone())
                .unwrap_or_default()
        };
        let (pe, pd) = (end(&self.ed), end(&self.dem));
        let (lo, hi) = self.profile_span(&pe, &pd);
        let ys: Vec<f64> = (lo..=hi).map(|k| self.slices.centre(k) * 1e3).collect();
        // Relative errors against at least 0.1, a tenth of a full slice:
        // the dilute slices at the edges of the pile carry a few disks.
        s.add(
            Observable::new("phi_end", "", "packing fraction of each slice at t_end")
                .with_scale(0.1)
                .with(Curve::new(Source::Ed, ys.clone(), pe[lo..=hi].to_vec()))
                .with(Curve::new(Source::Dem, ys.clone(), pd[lo..=hi].to_vec())),
        );
        s.add(
            Observable::new("phi_start", "", "packing fraction of each slice at t = 0").with(
                Curve::new(Source::Ed, ys, self.s0().profile[lo..=hi].to_vec()),
            ),
        );
        s
    }

    /// The final values over the realizations, each engine's and paired.
    fn final_stats(&self) -> FinalStats {
        let rs = &self.realizations;
        let stat =
            |f: &dyn Fn(&Realization) -> f64| mean_sem(&rs.iter().map(f).collect::<Vec<_>>());
        let last = |r: &EngineRun| r.samples.last().cloned().expect("samples");
        let own_lag = |r: &EngineRun| {
            let (a, b) = (&r.samples[0], last(r));
            (b.y_cm - free_fall(a.y_cm, a.vy_cm, self.g_y, b.t).0) * 1e3
        };
        let balance = rs.iter().map(|r| r.ed_balance_rel).fold(0.0, |a: f64, b| {
            if b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        });
        let phi_bulk: Vec<f64> = rs.iter().filter_map(|r| r.phi_bulk).collect();
        // Paired over the realizations (both engines start from the same
        // state, so their difference scatters far less than either).
        FinalStats {
            lag_ed: stat(&|r| own_lag(&r.ed)),
            lag_dem: stat(&|r| own_lag(&r.dem)),
            diss_ed: stat(&|r| last(&r.ed).e_diss),
            diss_dem: stat(&|r| last(&r.dem).e_diss),
            lag_diff: stat(&|r| own_lag(&r.dem) - own_lag(&r.ed)),
            diss_ratio: stat(&|r| last(&r.dem).e_diss / last(&r.ed).e_diss),
            balance,
            overlap: rs.iter().map(|r| r.ed_max_overlap_rel).fold(0.0, f64::max),
            phi_bulk: if phi_bulk.is_empty() {
                "NaN".into()
            } else {
                num(mean_sem(&phi_bulk).0)
            },
        }
    }

    /// The summary's fields.
    fn fields(&self, st: &FinalStats) -> Vec<(String, String)> {
        let (ed, dem) = (&self.ed, &self.dem);
        // A mean and its standard error, the unit last:
        // `lag_end_ed_mm`, `lag_end_ed_sem_mm`.
        let pair = |(key, unit): (&str, &str), v: (f64, f64)| {
            [
                (format!("{key}{unit}"), num(v.0)),
                (format!("{key}_sem{unit}"), num(v.1)),
            ]
        };
        let mut f = vec![
            ("runs".into(), self.realizations.len().to_string()),
            ("phi_bulk".into(), st.phi_bulk.clone()),
            ("ed_events".into(), ed.events.to_string()),
            ("dem_steps".into(), dem.events.to_string()),
            ("ed_exits".into(), ed.exits.to_string()),
            ("dem_exits".into(), dem.exits.to_string()),
            ("ed_balance_rel".into(), num(st.balance)),
            ("ed_max_overlap_rel".into(), num(st.overlap)),
        ];
        for (key, v) in [
            (("lag_end_ed", "_mm"), st.lag_ed),
            (("lag_end_dem", "_mm"), st.lag_dem),
            (("e_diss_end_ed", "_J_m"), st.diss_ed),
            (("e_diss_end_dem", "_J_m"), st.diss_dem),
            (("lag_end_dem_minus_ed", "_mm"), st.lag_diff),
            (("e_diss_end_dem_over_ed", ""), st.diss_ratio),
        ] {
            f.extend(pair(key, v));
        }
        f
    }

    /// The summary's lines of text.
    fn text(&self, st: &FinalStats) -> Vec<String> {
        let (p, ed, dem) = (&self.params, &self.ed, &self.dem);
        let last = |r: &EngineRun| r.samples.last().cloned().expect("samples");
        let (le, ld) = (last(ed), last(dem));
        let (lag_ed, lag_dem) = (st.lag_ed, st.lag_dem);
        let (diss_ed, diss_dem) = (st.diss_ed, st.diss_dem);
        vec![
            format!(
                "short-fall: {} realizations of {} disks (w0 = {} mm) in a pipe {} mm wide, {} ms; ED t_c = {:e} s, DEM t_c = {:e} s",
                self.realizations.len(), p.n, p.w0_mm, p.width_mm, p.t_end_ms, p.ed_t_c_s, p.dem_t_c_s
            ),
            format!(
                "at {} ms (mean +- standard error over the realizations): centre of mass {:.4} +- {:.4} mm (ED) and {:.4} +- {:.4} mm (DEM) above free fall",
                p.t_end_ms, lag_ed.0, lag_ed.1, lag_dem.0, lag_dem.1
            ),
            format!(
                "dissipated {:.4e} +- {:.1e} J/m (ED) and {:.4e} +- {:.1e} J/m (DEM)",
                diss_ed.0, diss_ed.1, diss_dem.0, diss_dem.1
            ),
            format!(
                "paired over the realizations: DEM lag - ED lag {:.4} +- {:.4} mm, DEM / ED dissipation {:.4} +- {:.4}",
                st.lag_diff.0, st.lag_diff.1, st.diss_ratio.0, st.diss_ratio.1
            ),
            format!(
                "collisions per particle: ED {:.1}, DEM {:.1} (contacts begun); wall slip ED {:.4} m/s, DEM {:.4} m/s; centre-of-mass lag of the mean {:.4} / {:.4} mm",
                le.collisions, ld.collisions, le.slip, ld.slip, self.lag_mm(&le), self.lag_mm(&ld)
            ),
            format!(
                "wall time: ED {:.2} s ({} events), DEM {:.2} s ({} steps), summed over the realizations",
                ed.wall_s, ed.events, dem.wall_s, dem.events
            ),
        ]
    }

    /// Writes `packing.csv`: the packing fraction of every slice at every
    /// sample, both engines, headed by `params`.
    pub fn write_profiles(&self, dir: &Path, params: &str) -> Result<(), CompareError> {
        let mut w = CsvOut::create(
            dir,
            "packing.csv",
            params,
            &["t_ms", "y_mm", "phi_ED", "phi_DEM"],
        )?;
        for (a, b) in self.ed.samples.iter().zip(&self.dem.samples) {
            for k in 0..self.slices.n {
                w.row([
                    num(a.t * 1e3),
                    num(self.slices.centre(k) * 1e3),
                    num(a.profile[k]),
                    num(b.profile[k]),
                ])?;
            }
        }
        w.finish()
    }
}
