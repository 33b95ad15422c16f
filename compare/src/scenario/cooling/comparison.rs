//! The cooling run's comparison: the ED and DEM ensemble means against the
//! mean-field theory as the harness's series (temperatures, collisions and
//! pressure against time, temperatures against collisions), with the
//! paired ED/DEM statistics of the realizations
//! (docs/validation-fall-cooling.md, "cooling").

use super::records::{CoolingRun, EngineRun, Realization};
use super::theory;
use crate::error::CompareError;
use crate::harness::{Comparison, Curve, Observable, Series, Source};
use crate::output::num;
use crate::params::ScenarioParams;
use crate::scenario::ensemble::mean_sem;

/// The final-value statistics over the realizations, each a mean and its
/// standard error.
struct Paired {
    /// DEM - ED time-averaged `Z`, paired.
    z_diff: (f64, f64),
    /// DEM / ED `T_tr` at `t_end`, paired.
    ttr_ratio: (f64, f64),
    /// DEM / ED collisions per particle at `t_end`, paired.
    tau_ratio: (f64, f64),
    /// The ED runs' time-averaged `Z`.
    z_ed: (f64, f64),
}

/// An observable of the time series with its ED, DEM and analytic curves.
struct Triple<'a> {
    name: &'a str,
    unit: &'a str,
    about: &'a str,
    scale: f64,
    curves: [Curve; 3],
}

impl Triple<'_> {
    fn observable(self) -> Observable {
        let [ed, dem, th] = self.curves;
        Observable::new(self.name, self.unit, self.about)
            .with_scale(self.scale)
            .with(ed)
            .with(dem)
            .with(th)
    }
}

/// Times `t` (s) in ms.
fn ms(t: &[f64]) -> Vec<f64> {
    t.iter().map(|t| t * 1e3).collect()
}

impl CoolingRun {
    /// The theory's `(T_tr, T_rot, tau)` at times `t` (s).
    pub fn theory_in_time(&self, t: &[f64]) -> Vec<[f64; 3]> {
        self.gas.cool_in_time(self.start, t, 20)
    }

    /// The theory's `(T_tr, T_rot, t)` at collisions per particle `tau`.
    pub fn theory_in_collisions(&self, tau: &[f64]) -> Vec<[f64; 3]> {
        self.gas.cool_in_collisions(self.start, tau, 20)
    }

    /// The series, metrics and summary of the run.
    pub fn comparison(&self) -> Result<Comparison, CompareError> {
        let mut c = Comparison::new("cooling", self.params.to_toml()?);
        c.add_series(self.time_series());
        c.add_series(self.collision_series());
        c.compare(Source::Dem, Source::Ed);
        c.compare(Source::Ed, Source::Analytic);
        c.compare(Source::Dem, Source::Analytic);
        let paired = self.paired();
        c.fields = self.fields(&paired);
        c.text = self.text(&paired);
        c.wall_s = self.ed.wall_s + self.dem.wall_s;
        Ok(c)
    }

    /// `v` over the initial translational temperature.
    fn rel(&self, v: &[f64]) -> Vec<f64> {
        v.iter().map(|x| x / self.start.0).collect()
    }

    /// Temperatures, collisions and pressure against time.
    fn time_series(&self) -> Series {
        let mut s = Series::new(
            "time",
            "temperatures, collisions and pressure against time",
            "t",
            "ms",
        );
        for o in self.time_temperatures() {
            s.add(o.observable());
        }
        for o in self.time_pressures() {
            s.add(o.observable());
        }
        s
    }

    /// `T_tr`, `T_rot` and the collisions against time.
    fn time_temperatures(&self) -> [Triple<'static>; 3] {
        let (ed, dem, t0) = (&self.ed, &self.dem, self.start.0);
        let th = self.theory_in_time(&ed.t);
        let curve = |src, x: &[f64], y: Vec<f64>| Curve::new(src, ms(x), y);
        let theory = |k: usize, scale: f64| {
            curve(
                Source::Analytic,
                &ed.t,
                th.iter().map(|s| s[k] / scale).collect(),
            )
        };
        // Relative errors of T_rot are taken against at least 5% of T0: it
        // starts at 0 when the disks start without spin.
        [
            Triple {
                name: "T_tr",
                unit: "T0",
                about: "translational temperature m <v^2> / 2 over its initial value",
                scale: 0.0,
                curves: [
                    curve(Source::Ed, &ed.t, self.rel(&ed.t_tr)),
                    curve(Source::Dem, &dem.t, self.rel(&dem.t_tr)),
                    theory(0, t0),
                ],
            },
            Triple {
                name: "T_rot",
                unit: "T0",
                about: "rotational temperature I <w^2> over the initial translational one",
                scale: 0.05,
                curves: [
                    curve(Source::Ed, &ed.t, self.rel(&ed.t_rot)),
                    curve(Source::Dem, &dem.t, self.rel(&dem.t_rot)),
                    theory(1, t0),
                ],
            },
            Triple {
                name: "collisions",
                unit: "",
                about: "collisions per particle 2 C / N",
                scale: 1.0,
                curves: [
                    curve(Source::Ed, &ed.t, ed.tau.clone()),
                    curve(Source::Dem, &dem.t, dem.tau.clone()),
                    curve(Source::Analytic, &ed.t, th.iter().map(|s| s[2]).collect()),
                ],
            },
        ]
    }

    /// The pressure and `Z` over the sample intervals.
    fn time_pressures(&self) -> [Triple<'static>; 2] {
        let (ed, dem) = (&self.ed, &self.dem);
        let th_mid = self.theory_in_time(&ed.t_mid);
        let factor = theory::pressure_factor(self.gas.nu, self.gas.eps);
        let curve = |src, x: &[f64], y: Vec<f64>| Curve::new(src, ms(x), y);
        [
            Triple {
                name: "pressure",
                unit: "Pa",
                about: "pressure n <T_tr> + virial / (2 V), averaged over each sample interval",
                scale: 0.0,
                curves: [
                    curve(Source::Ed, &ed.t_mid, ed.pressure.clone()),
                    curve(Source::Dem, &dem.t_mid, dem.pressure.clone()),
                    curve(
                        Source::Analytic,
                        &ed.t_mid,
                        th_mid.iter().map(|s| self.gas.n * s[0] * factor).collect(),
                    ),
                ],
            },
            Triple {
                name: "Z",
                unit: "",
                about: "compressibility P / (n <T_tr>) over each sample interval",
                scale: 0.0,
                curves: [
                    curve(Source::Ed, &ed.t_mid, ed.z.clone()),
                    curve(Source::Dem, &dem.t_mid, dem.z.clone()),
                    curve(Source::Analytic, &ed.t_mid, vec![factor; ed.t_mid.len()]),
                ],
            },
        ]
    }

    /// Temperatures against collisions per particle, with one analytic
    /// curve at the union of both engines' `tau`.
    fn collision_series(&self) -> Series {
        let (ed, dem, t0) = (&self.ed, &self.dem, self.start.0);
        let mut s = Series::new(
            "collisions",
            "temperatures against collisions per particle",
            "tau",
            "",
        );
        let mut taus: Vec<f64> = ed.tau.iter().chain(&dem.tau).copied().collect();
        taus.sort_by(f64::total_cmp);
        taus.dedup();
        let th_all = self.theory_in_collisions(&taus);
        let engines = |f: fn(&EngineRun) -> &Vec<f64>, o: Observable| {
            o.with(Curve::new(Source::Ed, ed.tau.clone(), self.rel(f(ed))))
                .with(Curve::new(Source::Dem, dem.tau.clone(), self.rel(f(dem))))
        };
        s.add(
            engines(
                |r| &r.t_tr,
                Observable::new(
                    "T_tr",
                    "T0",
                    "translational temperature over its initial value",
                ),
            )
            .with(Curve::new(
                Source::Analytic,
                taus.clone(),
                th_all.iter().map(|s| s[0] / t0).collect(),
            )),
        );
        s.add(
            engines(
                |r| &r.t_rot,
                Observable::new(
                    "T_rot",
                    "T0",
                    "rotational temperature over the initial translational one",
                )
                .with_scale(0.05),
            )
            .with(Curve::new(
                Source::Analytic,
                taus,
                th_all.iter().map(|s| s[1] / t0).collect(),
            )),
        );
        s
    }

    /// The statistics over the realizations (both engines start from the
    /// same state, so the paired ones scatter less than either engine).
    fn paired(&self) -> Paired {
        let rs = &self.realizations;
        let stat =
            |f: &dyn Fn(&Realization) -> f64| mean_sem(&rs.iter().map(f).collect::<Vec<_>>());
        let end = |v: &Vec<f64>| *v.last().expect("samples");
        Paired {
            z_diff: stat(&|r| r.dem.z_mean - r.ed.z_mean),
            ttr_ratio: stat(&|r| end(&r.dem.t_tr) / end(&r.ed.t_tr)),
            tau_ratio: stat(&|r| end(&r.dem.tau) / end(&r.ed.tau)),
            z_ed: stat(&|r| r.ed.z_mean),
        }
    }

    /// ED events and DEM steps summed over the realizations.
    fn work(&self) -> (u64, u64) {
        let rs = &self.realizations;
        (
            rs.iter().map(|r| r.ed_events).sum(),
            rs.iter().map(|r| r.dem_steps).sum(),
        )
    }

    /// The summary's fields.
    fn fields(&self, q: &Paired) -> Vec<(String, String)> {
        let (p, rs) = (&self.params, &self.realizations);
        let factor = theory::pressure_factor(self.gas.nu, self.gas.eps);
        let haff_t0 = self.gas.haff_t0(self.start.0);
        let (ed_events, dem_steps) = self.work();
        let overlap = rs.iter().map(|r| r.ed_max_overlap_rel).fold(0.0, f64::max);
        vec![
            ("runs".into(), rs.len().to_string()),
            ("box_side_mm".into(), num(p.side_m() * 1e3)),
            ("enskog_frequency_Hz".into(), num(self.f0)),
            ("haff_t0_ms".into(), num(haff_t0 * 1e3)),
            ("z_enskog".into(), num(factor)),
            ("z_mean_ed".into(), num(self.ed.z_mean)),
            ("z_mean_ed_sem".into(), num(q.z_ed.1)),
            ("z_mean_dem".into(), num(self.dem.z_mean)),
            ("z_mean_dem_minus_ed".into(), num(q.z_diff.0)),
            ("z_mean_dem_minus_ed_sem".into(), num(q.z_diff.1)),
            ("t_tr_end_dem_over_ed".into(), num(q.ttr_ratio.0)),
            ("t_tr_end_dem_over_ed_sem".into(), num(q.ttr_ratio.1)),
            ("collisions_end_dem_over_ed".into(), num(q.tau_ratio.0)),
            ("collisions_end_dem_over_ed_sem".into(), num(q.tau_ratio.1)),
            ("ed_events".into(), ed_events.to_string()),
            ("dem_steps".into(), dem_steps.to_string()),
            ("ed_max_overlap_rel".into(), num(overlap)),
        ]
    }

    /// The summary's lines of text.
    fn text(&self, q: &Paired) -> Vec<String> {
        let (p, rs) = (&self.params, &self.realizations);
        let factor = theory::pressure_factor(self.gas.nu, self.gas.eps);
        let haff_t0 = self.gas.haff_t0(self.start.0);
        let (ed_events, dem_steps) = self.work();
        vec![
            format!(
                "cooling: {} realizations of {} disks, phi = {}, box {:.2} mm; eps = {}, mu = {}, beta0 = {}; Enskog collision frequency {:.1} /s at the start, Haff time {:.2} ms",
                rs.len(), p.n, p.phi, p.side_m() * 1e3, p.eps, p.mu, p.beta0, self.f0, haff_t0 * 1e3
            ),
            format!(
                "Z = P / (n T_tr) averaged over the run: ED {:.4} +- {:.4}, DEM {:.4}, Enskog {:.4}",
                self.ed.z_mean, q.z_ed.1, self.dem.z_mean, factor
            ),
            format!(
                "paired over the realizations: DEM - ED Z {:.4} +- {:.4}; at t_end DEM / ED T_tr {:.4} +- {:.4}, collisions {:.4} +- {:.4}",
                q.z_diff.0, q.z_diff.1, q.ttr_ratio.0, q.ttr_ratio.1, q.tau_ratio.0, q.tau_ratio.1
            ),
            format!(
                "wall time: ED {:.2} s ({} events), DEM {:.2} s ({} steps), summed over the realizations",
                self.ed.wall_s, ed_events, self.dem.wall_s, dem_steps
            ),
        ]
    }
}
