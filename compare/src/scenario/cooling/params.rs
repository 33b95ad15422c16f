//! The parameters of the cooling scenario, their defaults and the `--set`
//! table.
//!
//! Lengths in mm, times in ms (as in the pipe-fall scenario), contact durations
//! in s; field names carry the unit; the TOML keys (`params.toml`, scenario
//! files) are the `--set` keys, so a written `params.toml` runs again as a
//! scenario file. Defaults: 4 realizations of 400 glass disks of 1 mm at area
//! fraction 0.1, `eps = 0.9` with the Fig. 1 friction `mu = 0.5, beta0 = 0.5`
//! (docs/model.md section 5), `sqrt(<v^2>) = 1 m/s`, no initial spin, 60 ms: about
//! 11 collisions per particle, the translational temperature falls to a tenth,
//! and the Enskog collision time (2.7 ms at the start) stays far longer than
//! the DEM contact duration (10 us). At this density the mean-field theory
//! holds to a few per cent (docs/validation-fall-cooling.md).

use crate::error::CompareError;
use crate::params::groups::{self, material_fields, DemRole, Side, EPS, MU_BOUNDED, POSITIVE};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::Material;
use serde::{Deserialize, Serialize};

use super::init::MAX_FRACTION;

/// Every parameter of a cooling run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoolingParams {
    /// Number of disks `N`. Default 400.
    pub n: usize,
    /// Area fraction `nu = N pi a^2 / L^2` of the square periodic box.
    /// Default 0.1.
    pub phi: f64,
    /// Disk diameter `sigma`, mm (all equal). Default 1.
    #[serde(rename = "d")]
    pub d_mm: f64,
    /// Material density, kg/m^3 (masses per unit length of cylinder).
    /// Default 2500 (glass).
    #[serde(rename = "density")]
    pub density_kg_m3: f64,
    /// Normal restitution `eps`. Default 0.9.
    pub eps: f64,
    /// Coulomb friction `mu`. Default 0.5.
    pub mu: f64,
    /// Maximum tangential restitution `beta0`. Default 0.5.
    pub beta0: f64,
    /// Initial `sqrt(<v^2>)`, m/s: `T_tr(0) = m <v^2> / 2`. Default 1.
    #[serde(rename = "v_rms")]
    pub v_rms_m_s: f64,
    /// Initial `T_rot / T_tr`. Default 0 (no spin).
    pub rot_ratio: f64,
    /// Seed of the initial state (positions, velocities, spins) of the
    /// first realization; realization `k` uses `seed + k`. Default 1.
    pub seed: u64,
    /// Realizations (initial states of consecutive seeds) run and
    /// averaged. Default 4.
    pub runs: usize,
    /// Collisions per particle of the elastic, smooth event-driven run that
    /// relaxes the random placement into a hard-disk fluid before `t = 0`.
    /// Default 5.
    pub relax_collisions: f64,
    /// End of the run, ms. Default 60.
    #[serde(rename = "t_end")]
    pub t_end_ms: f64,
    /// Interval between samples, ms; the pressure is the average over each
    /// interval. Default 1.
    #[serde(rename = "sample")]
    pub sample_ms: f64,
    /// TC-model contact duration of the event-driven engine, s (0: off).
    /// Default 0: in a dilute gas no particle collides twice within any
    /// contact duration worth the name.
    #[serde(rename = "ed_t_c", alias = "t_c")]
    pub ed_t_c_s: f64,
    /// Contact duration `t_c` of the DEM reference, s. Default 1e-5.
    #[serde(rename = "dem_t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    pub dem_dt_fraction: f64,
}

impl Default for CoolingParams {
    fn default() -> Self {
        Self {
            n: 400,
            phi: 0.1,
            d_mm: 1.0,
            density_kg_m3: scene::GLASS_DENSITY,
            eps: 0.9,
            mu: 0.5,
            beta0: 0.5,
            v_rms_m_s: 1.0,
            rot_ratio: 0.0,
            seed: 1,
            runs: 4,
            relax_collisions: 5.0,
            t_end_ms: 60.0,
            sample_ms: 1.0,
            ed_t_c_s: 0.0,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
        }
    }
}

impl ScenarioParams for CoolingParams {
    /// The `--set` table of the cooling scenario.
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            vec![
                p(
                    "n",
                    Unit::None,
                    "number of disks N",
                    Count(|p| &mut p.n, 2, 100_000),
                ),
                p(
                    "phi",
                    Unit::None,
                    "area fraction of the periodic box",
                    F64(|p| &mut p.phi, Range::left_open(0.0, MAX_FRACTION)),
                ),
                p(
                    "d",
                    Unit::Mm,
                    "disk diameter",
                    F64(|p| &mut p.d_mm, Range::closed(1e-3, 1e3)),
                ),
                p(
                    "density",
                    Unit::KgPerM3,
                    "material density",
                    F64(|p| &mut p.density_kg_m3, groups::DENSITY),
                ),
            ],
            groups::material(
                Side::Single,
                EPS,
                MU_BOUNDED,
                material_fields!(eps, mu, beta0),
            ),
            vec![
                p(
                    "v_rms",
                    Unit::MPerS,
                    "initial sqrt(<v^2>)",
                    F64(|p| &mut p.v_rms_m_s, Range::left_open(0.0, 1e3)),
                ),
                p(
                    "rot_ratio",
                    Unit::None,
                    "initial T_rot / T_tr",
                    F64(|p| &mut p.rot_ratio, Range::closed(0.0, 1e3)),
                ),
                p(
                    "seed",
                    Unit::None,
                    "seed of the first initial state",
                    Int(|p| &mut p.seed, 0, crate::params::SEED_MAX),
                ),
                p(
                    "runs",
                    Unit::None,
                    "realizations (seeds seed, seed + 1, ...) averaged",
                    Count(|p| &mut p.runs, 1, 10_000),
                ),
                p(
                    "relax_collisions",
                    Unit::None,
                    "collisions per particle of the elastic relaxation before t = 0",
                    F64(|p| &mut p.relax_collisions, Range::closed(0.0, 1e4)),
                ),
                p(
                    "t_end",
                    Unit::Ms,
                    "end of the run",
                    F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e6)),
                ),
                p(
                    "sample",
                    Unit::Ms,
                    "interval between samples (pressure: average over it)",
                    F64(|p| &mut p.sample_ms, POSITIVE),
                ),
            ],
            vec![groups::ed_t_c(false, |p: &mut Self| &mut p.ed_t_c_s).formerly(&["t_c"])],
            groups::dem_contact(
                DemRole::Piles,
                |p| &mut p.dem_t_c_s,
                |p| &mut p.dem_dt_fraction,
            ),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    /// Checks what the `--set` ranges cannot: combinations.
    fn validate(&self) -> Result<(), CompareError> {
        let bad = |msg: String| Err(CompareError::Inconsistent(msg));
        groups::check_schedule(self.sample_ms, self.t_end_ms, 1e5)?;
        let side = self.side_m();
        if side < 2.0 * self.d_mm * 1e-3 {
            return bad(format!(
                "the box side {} mm (from n = {} and phi = {}) must be at least two diameters, 2 d = {} mm",
                side * 1e3,
                self.n,
                self.phi,
                2.0 * self.d_mm
            ));
        }
        let dt = self.dem_t_c_s / self.dem_dt_fraction;
        if self.t_end_ms * 1e-3 / dt > 1e9 {
            return bad(format!(
                "t_end / (dem_t_c / dem_dt_fraction) = {:e} DEM steps, expected at most 1e9",
                self.t_end_ms * 1e-3 / dt
            ));
        }
        Ok(())
    }
}

impl CoolingParams {
    /// Disk radius, m.
    pub fn radius_m(&self) -> f64 {
        0.5 * self.d_mm * 1e-3
    }

    /// Disk mass, kg per m of cylinder: `rho pi a^2`.
    pub fn mass(&self) -> f64 {
        self.density_kg_m3 * std::f64::consts::PI * self.radius_m().powi(2)
    }

    /// Side of the square periodic box, m: `sqrt(N pi a^2 / phi)`.
    pub fn side_m(&self) -> f64 {
        (self.n as f64 * std::f64::consts::PI * self.radius_m().powi(2) / self.phi).sqrt()
    }

    /// The disk-disk material of the cooling run.
    pub fn material(&self) -> Material {
        Material::new(self.eps, self.mu, self.beta0)
    }

    /// Initial translational temperature `m <v^2> / 2`, J/m.
    pub fn t_tr0(&self) -> f64 {
        0.5 * self.mass() * self.v_rms_m_s * self.v_rms_m_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::harness::ScenarioFile;
    use crate::params::apply_all;

    #[test]
    fn params_toml_runs_again_as_a_scenario_file() {
        let p = CoolingParams {
            n: 123,
            phi: 0.2,
            dem_t_c_s: 3e-6,
            seed: 9,
            ..CoolingParams::default()
        };
        let text = format!("scenario = \"cooling\"\n{}", p.to_toml().unwrap());
        let f = ScenarioFile::parse(&text, std::path::Path::new("params.toml")).unwrap();
        assert_eq!(f.scenario, "cooling");
        let mut q = CoolingParams::default();
        apply_all(&CoolingParams::table(), "cooling", &mut q, &f.settings).unwrap();
        assert_eq!(q, p);
        // Every key of the table is a TOML key and the reverse.
        let keys: Vec<&str> = f.settings.iter().map(|s| s.0.as_str()).collect();
        let table_keys: Vec<&str> = CoolingParams::table().iter().map(|q| q.key).collect();
        assert_eq!(keys.len(), table_keys.len());
        assert!(keys.iter().all(|k| table_keys.contains(k)), "{keys:?}");
    }
}
