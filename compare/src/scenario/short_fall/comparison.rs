//! The short fall's comparison: the ED and DEM realizations' means as the
//! harness's series (centre of mass, energies, wall slip, layer velocities,
//! packing fractions), with their discrepancies, and the packing profiles
//! table (docs/validation-fall-cooling.md, "short-fall").

use super::*;
use crate::harness::{Curve, Observable, Series, Source};
use crate::observables::velocity::free_fall;
use crate::output::{num, CsvOut};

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
        let p = &self.params;
        let mut c = Comparison::new("short-fall", p.to_toml()?);
        let (ed, dem) = (&self.ed, &self.dem);
        let (t_ed, t_dem) = (ed.t_ms(), dem.t_ms());
        let s0 = &ed.samples[0];
        let free: Vec<(f64, f64)> = ed
            .samples
            .iter()
            .map(|s| free_fall(s0.y_cm, s0.vy_cm, self.g_y, s.t))
            .collect();
        let mut s = Series::new("time", "the falling pile against time", "t", "ms");
        let mut add = |o: Observable, f: &dyn Fn(&Sample) -> f64, analytic: Option<Vec<f64>>| {
            let mut o = o
                .with(Curve::new(Source::Ed, t_ed.clone(), ed.values(f)))
                .with(Curve::new(Source::Dem, t_dem.clone(), dem.values(f)));
            if let Some(y) = analytic {
                o = o.with(Curve::new(Source::Analytic, t_ed.clone(), y));
            }
            s.add(o);
        };
        let e_scale = ed
            .samples
            .last()
            .map_or(0.0, |l| l.e_tr + l.e_rot + l.e_diss);
        // Relative errors of the centre-of-mass height against at least one
        // d0 (it starts near 10 mm and falls by 0.5 mm), of velocities
        // against the free-fall speed reached at the end, of energies
        // against the energy in play at the end.
        let v_end = (self.g_y * p.t_end_ms * 1e-3).abs();
        add(
            Observable::new("y_cm", "mm", "centre-of-mass height (analytic: free fall)")
                .with_scale(p.d0_mm),
            &|s| s.y_cm * 1e3,
            Some(free.iter().map(|f| f.0 * 1e3).collect()),
        );
        add(
            Observable::new("lag", "mm", "centre-of-mass height above the free fall")
                .with_scale(0.01 * p.d0_mm),
            &|s| (s.y_cm - free_fall(s0.y_cm, s0.vy_cm, self.g_y, s.t).0) * 1e3,
            None,
        );
        add(
            Observable::new(
                "vy_cm",
                "m/s",
                "centre-of-mass vertical velocity (analytic: free fall)",
            )
            .with_scale(v_end),
            &|s| s.vy_cm,
            Some(free.iter().map(|f| f.1).collect()),
        );
        add(
            Observable::new(
                "E_tr",
                "J/m",
                "translational kinetic energy (analytic: free fall without dissipation)",
            )
            .with_scale(e_scale),
            &|s| s.e_tr,
            Some(
                ed.samples
                    .iter()
                    .map(|s| s0.e_tr + 0.5 * self.mass * (self.g_y * s.t).powi(2))
                    .collect(),
            ),
        );
        add(
            Observable::new("E_rot", "J/m", "rotational kinetic energy").with_scale(e_scale),
            &|s| s.e_rot,
            None,
        );
        add(
            Observable::new("E_diss", "J/m", "energy dissipated by collisions").with_scale(e_scale),
            &|s| s.e_diss,
            None,
        );
        add(
            Observable::new(
                "slip",
                "m/s",
                "mean vertical velocity of the wall-layer contact points",
            )
            .with_scale(v_end),
            &|s| s.slip,
            None,
        );
        add(
            Observable::new(
                "vy_wall",
                "m/s",
                "mean vertical velocity of the wall layer (one d0)",
            )
            .with_scale(v_end),
            &|s| s.vy_wall,
            None,
        );
        add(
            Observable::new(
                "vy_centre",
                "m/s",
                "mean vertical velocity of the centre layer (one d0)",
            )
            .with_scale(v_end),
            &|s| s.vy_centre,
            None,
        );
        add(
            Observable::new(
                "phi_core",
                "",
                "packing fraction of the core (10th to 90th height percentile)",
            ),
            &|s| s.phi_core,
            None,
        );
        add(
            Observable::new(
                "collisions",
                "",
                "collisions per particle 2 C / N (DEM: contacts begun)",
            ),
            &|s| s.collisions,
            None,
        );
        s.add(
            Observable::new(
                "profile_diff",
                "",
                "mean |phi_DEM - phi_ED| over the slices the pile occupies",
            )
            .with(Curve::new(
                Source::Dem,
                t_dem.clone(),
                self.profile_difference(),
            )),
        );
        c.add_series(s);

        // The packing profile at the start and at the end, against height,
        // over the slices the pile occupies at either time (and one empty
        // slice on each side).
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
        let (pe, pd) = (end(ed), end(dem));
        let full = |j: usize| s0.profile[j] > 0.0 || pe[j] > 0.0 || pd[j] > 0.0;
        let lo = (0..self.slices.n)
            .find(|&j| full(j))
            .unwrap_or(0)
            .saturating_sub(1);
        let hi = (0..self.slices.n)
            .rev()
            .find(|&j| full(j))
            .map_or(0, |j| (j + 1).min(self.slices.n - 1));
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
                Curve::new(Source::Ed, ys.clone(), s0.profile[lo..=hi].to_vec()),
            ),
        );
        c.add_series(s);
        c.compare(Source::Dem, Source::Ed);
        c.compare(Source::Ed, Source::Analytic);
        c.compare(Source::Dem, Source::Analytic);

        let lag = |s: &Sample| (s.y_cm - free_fall(s0.y_cm, s0.vy_cm, self.g_y, s.t).0) * 1e3;
        let rs = &self.realizations;
        let stat =
            |f: &dyn Fn(&Realization) -> f64| mean_sem(&rs.iter().map(f).collect::<Vec<_>>());
        let last = |r: &EngineRun| r.samples.last().cloned().expect("samples");
        let own_lag = |r: &EngineRun| {
            let (a, b) = (&r.samples[0], last(r));
            (b.y_cm - free_fall(a.y_cm, a.vy_cm, self.g_y, b.t).0) * 1e3
        };
        let lag_ed = stat(&|r| own_lag(&r.ed));
        let lag_dem = stat(&|r| own_lag(&r.dem));
        let diss_ed = stat(&|r| last(&r.ed).e_diss);
        let diss_dem = stat(&|r| last(&r.dem).e_diss);
        // Paired over the realizations (both engines start from the same
        // state, so their difference scatters far less than either).
        let lag_diff = stat(&|r| own_lag(&r.dem) - own_lag(&r.ed));
        let diss_ratio = stat(&|r| last(&r.dem).e_diss / last(&r.ed).e_diss);
        let balance = rs.iter().map(|r| r.ed_balance_rel).fold(0.0, |a: f64, b| {
            if b.is_nan() {
                f64::NAN
            } else {
                a.max(b)
            }
        });
        let overlap = rs.iter().map(|r| r.ed_max_overlap_rel).fold(0.0, f64::max);
        let phi_bulk: Vec<f64> = rs.iter().filter_map(|r| r.phi_bulk).collect();
        let (le, ld) = (last(ed), last(dem));
        c.fields = vec![
            ("runs".into(), rs.len().to_string()),
            (
                "phi_bulk".into(),
                if phi_bulk.is_empty() {
                    "NaN".into()
                } else {
                    num(mean_sem(&phi_bulk).0)
                },
            ),
            ("ed_events".into(), ed.events.to_string()),
            ("dem_steps".into(), dem.events.to_string()),
            ("ed_exits".into(), ed.exits.to_string()),
            ("dem_exits".into(), dem.exits.to_string()),
            ("ed_balance_rel".into(), num(balance)),
            ("ed_max_overlap_rel".into(), num(overlap)),
            ("lag_end_mm_ed".into(), num(lag_ed.0)),
            ("lag_end_mm_ed_sem".into(), num(lag_ed.1)),
            ("lag_end_mm_dem".into(), num(lag_dem.0)),
            ("lag_end_mm_dem_sem".into(), num(lag_dem.1)),
            ("e_diss_end_ed".into(), num(diss_ed.0)),
            ("e_diss_end_ed_sem".into(), num(diss_ed.1)),
            ("e_diss_end_dem".into(), num(diss_dem.0)),
            ("e_diss_end_dem_sem".into(), num(diss_dem.1)),
            ("lag_end_mm_dem_minus_ed".into(), num(lag_diff.0)),
            ("lag_end_mm_dem_minus_ed_sem".into(), num(lag_diff.1)),
            ("e_diss_end_dem_over_ed".into(), num(diss_ratio.0)),
            ("e_diss_end_dem_over_ed_sem".into(), num(diss_ratio.1)),
        ];
        c.text = vec![
            format!(
                "short-fall: {} realizations of {} disks (w0 = {} mm) in a pipe {} mm wide, {} ms; ED t_c = {:e} s, DEM t_c = {:e} s",
                rs.len(), p.n, p.w0_mm, p.width_mm, p.t_end_ms, p.ed_t_c_s, p.dem_t_c_s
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
                lag_diff.0, lag_diff.1, diss_ratio.0, diss_ratio.1
            ),
            format!(
                "collisions per particle: ED {:.1}, DEM {:.1} (contacts begun); wall slip ED {:.4} m/s, DEM {:.4} m/s; centre-of-mass lag of the mean {:.4} / {:.4} mm",
                le.collisions, ld.collisions, le.slip, ld.slip, lag(&le), lag(&ld)
            ),
            format!(
                "wall time: ED {:.2} s ({} events), DEM {:.2} s ({} steps), summed over the realizations",
                ed.wall_s, ed.events, dem.wall_s, dem.events
            ),
        ];
        c.wall_s = ed.wall_s + dem.wall_s;
        Ok(c)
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
