//! The parameters of the short-fall scenario, their defaults and the `--set`
//! table.
//!
//! Lengths in mm, times in ms, contact durations in s; field names carry the
//! unit; the TOML keys (`params.toml`, scenario files) are the `--set` keys, so
//! a written `params.toml` runs again as a scenario file. Defaults: the issue's
//! small pile, `N = 100` disks of the paper's polydispersity (`d0 = 1 mm`,
//! `w0 = 0.2 mm`) in a pipe 5.2 mm wide (about 5 disks across and 20 high),
//! the Fig. 1 materials and initial `sqrt(<v^2>) = 0.03 m/s` (docs/model.md
//! section 5), released for 10 ms.

use crate::error::CompareError;
use crate::params::groups::{
    self, material_fields, packing_fields, DemRole, EPS, MU_BOUNDED, POSITIVE,
};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::packing::PipePacking;
use scene::Material;
use serde::{Deserialize, Serialize};

/// Every parameter of a short-fall run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShortFallParams {
    /// Number of disks `N`. Default 100.
    pub n: usize,
    /// Mean diameter `d0`, mm. Default 1.
    #[serde(rename = "d0")]
    pub d0_mm: f64,
    /// Half-width `w0` of the uniform diameter distribution, mm (0:
    /// monodisperse lattice). Default 0.2.
    #[serde(rename = "w0")]
    pub w0_mm: f64,
    /// Pipe width `L`, mm. Default 5.2.
    #[serde(rename = "width")]
    pub width_mm: f64,
    /// Initial `sqrt(<v^2>)`, m/s. Default 0.03.
    #[serde(rename = "v_rms")]
    pub v_rms_m_s: f64,
    /// Seed of the packing (diameters, velocity directions) of the first
    /// realization; realization `k` uses `seed + k`. Default 1.
    pub seed: u64,
    /// Realizations (packings of consecutive seeds) run and averaged: the
    /// fall of one small pile is chaotic, its ensemble mean is not.
    /// Default 8.
    pub runs: usize,
    /// Disk-disk normal restitution. Default 0.98.
    pub eps: f64,
    /// Disk-wall normal restitution. Default 0.99.
    pub eps_w: f64,
    /// Disk-disk Coulomb friction. Default 0.5.
    pub mu: f64,
    /// Disk-wall Coulomb friction. Default 10.
    pub mu_w: f64,
    /// Disk-disk maximum tangential restitution. Default 0.5.
    pub beta0: f64,
    /// Disk-wall maximum tangential restitution. Default 0.5.
    pub beta0_w: f64,
    /// End of the run after the bottom is removed, ms. Default 10.
    #[serde(rename = "t_end")]
    pub t_end_ms: f64,
    /// Interval between samples, ms. Default 0.25.
    #[serde(rename = "sample")]
    pub sample_ms: f64,
    /// TC-model contact duration of the event-driven engine, s (0: off).
    /// Default 1e-8, as in the pipe-fall scenario: inside the hard-disk
    /// limit (docs/pipe-fall.md, "The TC model"), and still a guard
    /// against inelastic collapse. It is not the DEM contact duration:
    /// with `t_c = dem_t_c` the TC model makes the frequent collisions of
    /// the dense pile elastic and the pile dissipates about half as much
    /// (docs/validation-fall-cooling.md).
    #[serde(rename = "ed_t_c", alias = "t_c")]
    pub ed_t_c_s: f64,
    /// Contact duration `t_c` of the DEM reference, s. Default 1e-5.
    #[serde(rename = "dem_t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    pub dem_dt_fraction: f64,
    /// Height of the slices of the packing-fraction profile, mm. Default 1.
    #[serde(rename = "slice")]
    pub slice_mm: f64,
    /// A disk belongs to the wall layer (slip velocity) when its gap to a
    /// side wall is below this, mm. Default 0.05 (`d0 / 20`).
    #[serde(rename = "wall_gap")]
    pub wall_gap_mm: f64,
}

impl Default for ShortFallParams {
    fn default() -> Self {
        Self {
            n: 100,
            d0_mm: 1.0,
            w0_mm: 0.2,
            width_mm: 5.2,
            v_rms_m_s: 0.03,
            seed: 1,
            runs: 8,
            eps: 0.98,
            eps_w: 0.99,
            mu: 0.5,
            mu_w: 10.0,
            beta0: 0.5,
            beta0_w: 0.5,
            t_end_ms: 10.0,
            sample_ms: 0.25,
            ed_t_c_s: 1e-8,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
            slice_mm: 1.0,
            wall_gap_mm: 0.05,
        }
    }
}

impl ScenarioParams for ShortFallParams {
    /// The `--set` table of the short-fall scenario.
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            groups::packing(20_000, "seed of the first packing", packing_fields!()),
            vec![p(
                "runs",
                Unit::None,
                "realizations (seeds seed, seed + 1, ...) averaged",
                Count(|p| &mut p.runs, 1, 10_000),
            )],
            groups::materials(
                EPS,
                MU_BOUNDED,
                material_fields!(eps, mu, beta0),
                material_fields!(eps_w, mu_w, beta0_w),
            ),
            vec![
                p(
                    "t_end",
                    Unit::Ms,
                    "end of the run",
                    F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e4)),
                ),
                p(
                    "sample",
                    Unit::Ms,
                    "interval between samples",
                    F64(|p| &mut p.sample_ms, POSITIVE),
                ),
            ],
            vec![groups::ed_t_c(false, |p: &mut Self| &mut p.ed_t_c_s).formerly(&["t_c"])],
            groups::dem_contact(
                DemRole::Piles,
                |p| &mut p.dem_t_c_s,
                |p| &mut p.dem_dt_fraction,
            ),
            vec![
                p(
                    "slice",
                    Unit::Mm,
                    "slice height of the packing-fraction profile",
                    F64(|p| &mut p.slice_mm, POSITIVE),
                ),
                p(
                    "wall_gap",
                    Unit::Mm,
                    "largest gap to a side wall of a disk in the wall layer",
                    F64(|p| &mut p.wall_gap_mm, POSITIVE),
                ),
            ],
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// Checks what the `--set` ranges cannot: combinations.
    fn validate(&self) -> Result<(), CompareError> {
        let bad = |msg: String| Err(CompareError::Inconsistent(msg));
        groups::check_pile(self.d0_mm, self.w0_mm, self.width_mm, "")?;
        groups::check_schedule(self.sample_ms, self.t_end_ms, 1e5)?;
        if self.v_rms_m_s > 0.0 && self.n < 2 {
            return bad("v_rms > 0 needs n >= 2 (the net momentum is removed)".into());
        }
        // The slices of the packing profiles, as pipe-fall bounds them
        // (docs/output-formats.md, "Bounds and round trips"): the pile's
        // height estimated as pipe-fall's, its fall, 2 d0 at each end.
        use crate::scenario::pipe_fall::params::{MAX_SLICES, MAX_TABLE_CELLS};
        let pile = crate::scenario::pipe_fall::PipeFallParams {
            n: self.n,
            d0_mm: self.d0_mm,
            w0_mm: self.w0_mm,
            width_mm: self.width_mm,
            v_rms_m_s: self.v_rms_m_s,
            t_end_ms: self.t_end_ms,
            ..Default::default()
        };
        let span = pile.pile_height_estimate_mm() + pile.fall_mm() + 4.0 * self.d0_mm;
        let slices = (span / self.slice_mm).ceil();
        if slices > MAX_SLICES {
            return bad(format!(
                "slice = {} mm gives some {slices:.3e} slices over the {span:.1} mm of the pile's height and fall, expected at most {MAX_SLICES:e}",
                self.slice_mm
            ));
        }
        let samples = (self.t_end_ms / self.sample_ms).floor() + 2.0;
        if samples * slices > MAX_TABLE_CELLS {
            return bad(format!(
                "sample = {} ms and slice = {} mm give profiles of {samples} samples x {slices} slices = {:.3e} values, expected at most {MAX_TABLE_CELLS:e}",
                self.sample_ms,
                self.slice_mm,
                samples * slices
            ));
        }
        let steps = self.t_end_ms * 1e-3 * self.dem_dt_fraction / self.dem_t_c_s;
        if steps > 1e9 {
            return bad(format!(
                "t_end / (dem_t_c / dem_dt_fraction) = {steps:e} DEM steps, expected at most 1e9"
            ));
        }
        Ok(())
    }
}

impl ShortFallParams {
    /// The packing: prepared without dissipation or friction (docs/model.md
    /// section 5); the run switches the real materials on at `t = 0`.
    pub fn packing(&self) -> PipePacking {
        PipePacking {
            n: self.n,
            d0_m: self.d0_mm * 1e-3,
            w0_m: self.w0_mm * 1e-3,
            width_m: self.width_mm * 1e-3,
            v_rms_m_s: self.v_rms_m_s,
            seed: self.seed,
            disk_material: Material::ELASTIC_SMOOTH,
            wall_material: Material::ELASTIC_SMOOTH,
            bottom_material: Material::ELASTIC_SMOOTH,
            ..PipePacking::default()
        }
    }

    /// The disk-disk material switched on at `t = 0`.
    pub fn disk_material(&self) -> Material {
        Material::new(self.eps, self.mu, self.beta0)
    }

    /// The side-wall material switched on at `t = 0`.
    pub fn wall_material(&self) -> Material {
        Material::new(self.eps_w, self.mu_w, self.beta0_w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::ScenarioFile;
    use crate::params::apply_all;

    #[test]
    fn params_toml_runs_again_as_a_scenario_file() {
        let p = ShortFallParams {
            runs: 3,
            ed_t_c_s: 0.0,
            dem_t_c_s: 2e-6,
            width_mm: 7.0,
            ..ShortFallParams::default()
        };
        let text = format!("scenario = \"short-fall\"\n{}", p.to_toml().unwrap());
        let f = ScenarioFile::parse(&text, std::path::Path::new("params.toml")).unwrap();
        let mut q = ShortFallParams::default();
        apply_all(&ShortFallParams::table(), "short-fall", &mut q, &f.settings).unwrap();
        assert_eq!(q, p);
        let keys: Vec<&str> = f.settings.iter().map(|s| s.0.as_str()).collect();
        let table_keys: Vec<&str> = ShortFallParams::table().iter().map(|q| q.key).collect();
        assert_eq!(keys.len(), table_keys.len());
        assert!(keys.iter().all(|k| table_keys.contains(k)), "{keys:?}");
    }

    #[test]
    fn inconsistent_combinations_are_refused() {
        let bad = |f: fn(&mut ShortFallParams)| {
            let mut p = ShortFallParams::default();
            f(&mut p);
            let e = p.validate().unwrap_err();
            assert_eq!(e.exit_code(), 2);
            e.to_string()
        };
        assert!(bad(|p| p.w0_mm = 0.5).contains("w0 = 0.5 mm must be below d0 / 2"));
        assert!(bad(|p| p.width_mm = 1.0).contains("width = 1 mm must be at least"));
        assert!(bad(|p| p.sample_ms = 20.0).contains("must not exceed t_end = 10 ms"));
        assert!(bad(|p| p.dem_t_c_s = 1e-12).contains("DEM steps, expected at most 1e9"));
    }
}
