//! `binary-collision`: two disks colliding at impact angles `psi` from 0
//! to near 90 degrees (docs/model.md sections 3 and 6-8).
//!
//! Protocol: for each `psi` in `psi_max * k / (n_psi - 1)`, `k = 0 ..
//! n_psi - 1`, two disks (diameter `d1`, the second `size_ratio` times as
//! large, spins `w1`, `w2`) meet at a normal contact speed `v_n` and a
//! tangential one `v_n tan psi`, without gravity and with zero total
//! momentum ([`crate::harness::impact`]). The same impact runs in the
//! event-driven engine, the DEM (spring-dashpot, contact duration `t_c`,
//! `t_c / dt_fraction` steps) and, with `native = true`, rapier's own
//! solver; Walton's closed form is the analytic curve.
//!
//! Observables against `psi` (deg), in the frame of the normal at first
//! touch: the effective `eps` and `beta`, the spins after, and the rebound
//! angle of the contact-point velocity. Walton: `eps` exactly,
//! `beta = min(beta0, -1 + mu (1 + eps) 3 / tan psi)`, sticking up to
//! `tan psi = mu (1 + eps) 3 / (1 + beta0)` (docs/model.md section 3).
//! Expected differences (docs/validation.md): the DEM's Coulomb cap acts
//! near the start and end of every contact, where the normal force is
//! small, so its `beta` departs from `beta0` even in stick and most near
//! the stick-slip transition; its normal turns during the contact by about
//! `v_t t_c / (a_1 + a_2)`, which moves `eps` at large `psi` (shrinking with
//! `t_c`); rapier-native sticks with `beta = 0`.

use super::{ComparisonScenario, Progress};
use crate::error::CompareError;
use crate::harness::impact::{impact_series, standard_metrics, Impact, Partner};
use crate::harness::Comparison;
use crate::params::groups::{
    self, material_fields, set_bool, DemRole, Side, DENSITY, DIAMETER_MM, EPS, MU_BOUNDED, SPEED,
};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::Material;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every parameter of a binary-collision sweep. Field names are the
/// `--set` keys; the unit of each is in its doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BinaryCollisionParams {
    /// Normal restitution `eps`. Default 0.98 (the seed paper's disks).
    pub eps: f64,
    /// Coulomb friction `mu`. Default 0.5.
    pub mu: f64,
    /// Maximum tangential restitution `beta0`. Default 0.5.
    pub beta0: f64,
    /// Diameter of disk 1, mm. Default 1.
    pub d1: f64,
    /// Radius of disk 2 over radius of disk 1. Default 1.
    pub size_ratio: f64,
    /// Density, kg/m^3. Default 2500 (glass).
    pub density: f64,
    /// Normal contact speed `v_n`, m/s. Default 0.03 (the pipe's
    /// `sqrt(<v^2>)`, docs/model.md section 5).
    pub v_n: f64,
    /// Initial spin of disk 1, rad/s. Default 0.
    pub w1: f64,
    /// Initial spin of disk 2, rad/s. Default 0.
    pub w2: f64,
    /// Largest impact angle, deg. Default 85.
    pub psi_max: f64,
    /// Number of impact angles (0 to `psi_max`). Default 18 (every 5 deg).
    pub n_psi: usize,
    /// DEM contact duration `t_c`, s. Default 1e-5 (the DEM's default).
    #[serde(rename = "dem_t_c", alias = "t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    #[serde(alias = "dt_fraction")]
    pub dem_dt_fraction: f64,
    /// DEM steps of free flight before the disks touch. Default 3.25 (the
    /// onset falls inside a step, as in a many-disk run).
    pub gap_steps: f64,
    /// Also run rapier's own solver. Default true.
    pub native: bool,
    /// What the DEM's tangential spring and dashpot are tuned to
    /// (`dem::TangentialMapping`, docs/dem.md "Tangential mapping"):
    /// `release`, the rebound `beta0` at the release time of the normal
    /// force, or `half-period`, the rebound after `t_c`. Default `release`.
    pub tangential_mapping: Mapping,
}

/// The words of `dem::TangentialMapping` for `--set tangential_mapping=`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mapping {
    /// `dem::TangentialMapping::Release` (the default).
    #[default]
    Release,
    /// `dem::TangentialMapping::HalfPeriod`.
    HalfPeriod,
}

crate::params::keyword_enum!(Mapping {
    Release => "release",
    HalfPeriod => "half-period",
});

impl Mapping {
    /// The DEM's setting.
    pub fn dem(self) -> dem::TangentialMapping {
        match self {
            Self::Release => dem::TangentialMapping::Release,
            Self::HalfPeriod => dem::TangentialMapping::HalfPeriod,
        }
    }
}

impl Default for BinaryCollisionParams {
    fn default() -> Self {
        Self {
            eps: 0.98,
            mu: 0.5,
            beta0: 0.5,
            d1: 1.0,
            size_ratio: 1.0,
            density: scene::GLASS_DENSITY,
            v_n: 0.03,
            w1: 0.0,
            w2: 0.0,
            psi_max: 85.0,
            n_psi: 18,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
            gap_steps: 3.25,
            native: true,
            tangential_mapping: Mapping::Release,
        }
    }
}

impl ScenarioParams for BinaryCollisionParams {
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            groups::material(Side::Single, EPS, MU_BOUNDED, material_fields!(eps, mu, beta0)),
            vec![
            p(
                "d1",
                Unit::Mm,
                "diameter of disk 1",
                F64(|p| &mut p.d1, DIAMETER_MM),
            ),
            p(
                "size_ratio",
                Unit::None,
                "radius of disk 2 over that of disk 1",
                F64(|p| &mut p.size_ratio, Range::closed(0.01, 100.0)),
            ),
            p(
                "density",
                Unit::KgPerM3,
                "density of the disks",
                F64(|p| &mut p.density, DENSITY),
            ),
            p(
                "v_n",
                Unit::MPerS,
                "normal contact speed",
                F64(|p| &mut p.v_n, SPEED),
            ),
            p(
                "w1",
                Unit::RadPerS,
                "initial spin of disk 1",
                F64(|p| &mut p.w1, Range::closed(-1e6, 1e6)),
            ),
            p(
                "w2",
                Unit::RadPerS,
                "initial spin of disk 2",
                F64(|p| &mut p.w2, Range::closed(-1e6, 1e6)),
            ),
            p(
                "psi_max",
                Unit::Deg,
                "largest impact angle",
                F64(|p| &mut p.psi_max, Range::closed(0.0, 89.9)),
            ),
            p(
                "n_psi",
                Unit::None,
                "number of impact angles from 0 to psi_max",
                Count(|p| &mut p.n_psi, 1, 1000),
            ),
        ],
            groups::dem_contact(DemRole::Impacts, |p| &mut p.dem_t_c_s, |p| &mut p.dem_dt_fraction),
            vec![
                groups::gap_steps("DEM steps of free flight before the touch", |p| &mut p.gap_steps),
                groups::native(|p, v| set_bool(&mut p.native, v)),
            ],
            vec![
            p(
                "tangential_mapping",
                Unit::None,
                "what the DEM's tangential spring is tuned to: release (beta0 when F_n returns to 0) or half-period (beta0 after t_c)",
                Choice(
                    |p, v| {
                        p.tangential_mapping = v.parse()?;
                        Ok(())
                    },
                    vec!["release", "half-period"],
                ),
            ),
        ],
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

impl BinaryCollisionParams {
    /// The impact angles, deg.
    pub fn angles(&self) -> Vec<f64> {
        if self.n_psi == 1 {
            return vec![self.psi_max];
        }
        (0..self.n_psi)
            .map(|k| self.psi_max * k as f64 / (self.n_psi - 1) as f64)
            .collect()
    }

    /// The impact at angle `psi` (deg).
    pub fn impact(&self, psi_deg: f64) -> Impact {
        let a1 = 0.5e-3 * self.d1;
        Impact {
            partner: Partner::Disk {
                radius: a1 * self.size_ratio,
                spin: self.w2,
            },
            radius: a1,
            spin: self.w1,
            density: self.density,
            material: Material::new(self.eps, self.mu, self.beta0),
            v_n: self.v_n,
            v_t: self.v_n * psi_deg.to_radians().tan(),
        }
    }

    /// The DEM parameters of a mode.
    pub fn dem(&self, mode: dem::DemMode) -> dem::DemParams {
        dem::DemParams {
            t_c: self.dem_t_c_s,
            dt_fraction: self.dem_dt_fraction,
            mode,
            tangential_mapping: self.tangential_mapping.dem(),
            ..dem::DemParams::default()
        }
    }
}

/// The binary-collision sweep, without writing anything.
pub fn compute(p: &BinaryCollisionParams) -> Result<Comparison, CompareError> {
    let started = Instant::now();
    let mut c = Comparison::new("binary-collision", p.to_toml()?);
    let s = impact_series(
        "sweep",
        "two disks against the impact angle",
        "psi",
        "deg",
        &p.angles(),
        |psi| p.impact(psi),
        p.dem(dem::DemMode::SpringDashpot),
        p.gap_steps,
        p.native,
    )?;
    c.add_series(s);
    standard_metrics(&mut c);
    let tan_stick = Material::new(p.eps, p.mu, p.beta0).stick_tan_psi();
    c.text.push(format!(
        "Walton: sticking up to psi = {:.2} deg (tan psi = mu (1 + eps) 3 / (1 + beta0) = {:.4}); DEM t_c = {:e} s, {} steps per contact",
        tan_stick.atan().to_degrees(),
        tan_stick,
        p.dem_t_c_s,
        p.dem_dt_fraction
    ));
    c.wall_s = started.elapsed().as_secs_f64();
    Ok(c)
}

/// The binary-collision scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct BinaryCollision;

impl ComparisonScenario for BinaryCollision {
    type Params = BinaryCollisionParams;
    const NAME: &'static str = "binary-collision";
    const ABOUT: &'static str =
        "two disks over impact angles 0-85 deg: eps, beta, spins, rebound angle; ED, DEM, rapier-native, Walton";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(
        p: &BinaryCollisionParams,
        _progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        compute(p)
    }
}
