//! `chung-ooi`: the particle-impact benchmarks of Chung & Ooi (Granular
//! Matter 13, 643 (2011)) carried over to disks (docs/model.md section 8),
//! with the glass values of Foerster et al. (Phys. Fluids 6, 1108 (1994)):
//! `eps = 0.97`, `mu = 0.092`, `beta0 = 0.44`, for disk-disk and wall
//! contacts alike. Every case is a sweep of binary impacts
//! ([`crate::harness::impact`]) in the event-driven engine, the DEM, rapier's
//! own solver and Walton's closed form, one series each:
//!
//! 1. `normal_pair`: normal impact of two equal disks against the speed
//!    `v_n` (m/s): `eps`, and the DEM's contact duration and largest
//!    overlap against the linear spring-dashpot's closed form (duration
//!    `t_c`; overlap `delta(t) = (v_n / w) e^(-eta t) sin(w t)` with
//!    `w = pi / t_c`, `eta = -ln(eps) / t_c`, largest at
//!    `tan(w t*) = w / eta`, docs/model.md section 6);
//! 2. `normal_wall`: the same against a wall;
//! 3. `restitution`: normal impact on a wall against the restitution
//!    coefficient `eps` itself;
//! 4. `oblique_speed`: oblique impact on a wall at constant speed `v` and
//!    impact angle `psi` from 0 to 85 deg (`v_n = v cos psi`,
//!    `v_t = v sin psi`);
//! 5. `oblique_tangential`: oblique impact on a wall at constant normal
//!    speed `v` and tangential speed from 0 to `10 v` (m/s);
//! 6. `spin_wall`: a disk moving normally onto a wall with initial spin
//!    `w0` (rad/s), from `-w_max` to `w_max` (its contact point slides at
//!    `-a w0`);
//! 7. `spin_pair`: two equal disks meeting head-on, both spinning at `w0`
//!    (their contact points rub at `-2 a w0`);
//! 8. `size_pair`: two disks of radius ratio `a2 / a1` from 1/4 to 8
//!    meeting at the impact angle `psi_pair`.
//!
//! Walton's sticking limit for glass is `tan psi = mu (1 + eps) 3 /
//! (1 + beta0) = 0.3776` (20.7 deg).

use super::{ComparisonScenario, Progress};
use crate::error::CompareError;
use crate::harness::impact::{impact_series, standard_metrics, Impact, Partner};
use crate::harness::{Comparison, Observable, Series, Source};
use crate::params::groups::{
    self, material_fields, set_bool, DemRole, Side, DENSITY, DIAMETER_MM, EPS, MU_BOUNDED, SPEED,
};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::Material;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every parameter of the Chung & Ooi benchmarks. Field names are the
/// `--set` keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChungOoiParams {
    /// Normal restitution. Default 0.97 (glass).
    pub eps: f64,
    /// Coulomb friction. Default 0.092 (glass).
    pub mu: f64,
    /// Maximum tangential restitution. Default 0.44 (glass).
    pub beta0: f64,
    /// Diameter of disk 1, mm. Default 1.
    pub d: f64,
    /// Density, kg/m^3. Default 2500 (glass).
    pub density: f64,
    /// The impact speed of the oblique cases (normal speed of the normal
    /// and tangential cases), m/s. Default 0.1.
    pub v: f64,
    /// Largest spin of the spin cases, rad/s. Default 400 (a contact-point
    /// speed `a w` of 2 v for a 1 mm disk).
    pub w_max: f64,
    /// Impact angle of the `size_pair` case, deg. Default 30 (sliding).
    pub psi_pair: f64,
    /// Points per sweep. Default 12.
    pub points: usize,
    /// DEM contact duration `t_c`, s. Default 1e-5.
    #[serde(rename = "dem_t_c", alias = "t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    #[serde(alias = "dt_fraction")]
    pub dem_dt_fraction: f64,
    /// DEM steps of free flight before the touch. Default 3.25.
    pub gap_steps: f64,
    /// Also run rapier's own solver. Default true.
    pub native: bool,
}

impl Default for ChungOoiParams {
    fn default() -> Self {
        Self {
            eps: 0.97,
            mu: 0.092,
            beta0: 0.44,
            d: 1.0,
            density: scene::GLASS_DENSITY,
            v: 0.1,
            w_max: 400.0,
            psi_pair: 30.0,
            points: 12,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
            gap_steps: 3.25,
            native: true,
        }
    }
}

impl ScenarioParams for ChungOoiParams {
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            groups::material(
                Side::Single,
                EPS,
                MU_BOUNDED,
                material_fields!(eps, mu, beta0),
            ),
            vec![
                p(
                    "d",
                    Unit::Mm,
                    "diameter of disk 1",
                    F64(|p| &mut p.d, DIAMETER_MM),
                ),
                p(
                    "density",
                    Unit::KgPerM3,
                    "density",
                    F64(|p| &mut p.density, DENSITY),
                ),
                p(
                    "v",
                    Unit::MPerS,
                    "impact speed (normal speed of the normal and tangential cases)",
                    F64(|p| &mut p.v, SPEED),
                ),
                p(
                    "w_max",
                    Unit::RadPerS,
                    "largest spin of the spin cases",
                    F64(|p| &mut p.w_max, Range::left_open(0.0, 1e6)),
                ),
                p(
                    "psi_pair",
                    Unit::Deg,
                    "impact angle of the size_pair case",
                    F64(|p| &mut p.psi_pair, Range::closed(0.0, 89.0)),
                ),
                p(
                    "points",
                    Unit::None,
                    "points per sweep",
                    Count(|p| &mut p.points, 2, 1000),
                ),
            ],
            groups::dem_contact(
                DemRole::Impacts,
                |p| &mut p.dem_t_c_s,
                |p| &mut p.dem_dt_fraction,
            ),
            vec![
                groups::gap_steps("DEM steps of free flight before the touch", |p| {
                    &mut p.gap_steps
                }),
                groups::native(|p, v| set_bool(&mut p.native, v)),
            ],
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

impl ChungOoiParams {
    fn material(&self) -> Material {
        Material::new(self.eps, self.mu, self.beta0)
    }

    fn radius(&self) -> f64 {
        0.5e-3 * self.d
    }

    fn dem(&self) -> dem::DemParams {
        dem::DemParams {
            t_c: self.dem_t_c_s,
            dt_fraction: self.dem_dt_fraction,
            ..dem::DemParams::default()
        }
    }

    /// `points` values evenly spaced over `[lo, hi]`.
    fn span(&self, lo: f64, hi: f64) -> Vec<f64> {
        let n = self.points.max(2);
        (0..n)
            .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
            .collect()
    }

    /// `points` values spaced evenly in the logarithm over `[lo, hi]`.
    fn log_span(&self, lo: f64, hi: f64) -> Vec<f64> {
        self.span(lo.ln(), hi.ln())
            .into_iter()
            .map(f64::exp)
            .collect()
    }

    fn impact(&self, partner: Partner, v_n: f64, v_t: f64) -> Impact {
        Impact {
            partner,
            radius: self.radius(),
            spin: 0.0,
            density: self.density,
            material: self.material(),
            v_n,
            v_t,
        }
    }

    fn equal(&self) -> Partner {
        Partner::Disk {
            radius: self.radius(),
            spin: 0.0,
        }
    }
}

/// The linear spring-dashpot's largest overlap for approach speed `v_n`,
/// contact duration `t_c` and restitution `eps` (module docs), m.
pub fn max_overlap(v_n: f64, t_c: f64, eps: f64) -> f64 {
    let (w, eta) = dem::law::normal_oscillator(eps, t_c);
    let t_star = if eta > 0.0 {
        (w / eta).atan() / w
    } else {
        0.5 * t_c
    };
    v_n / w * (-eta * t_star).exp() * (w * t_star).sin()
}

/// A normal-impact series with the contact duration and largest overlap
/// added (DEM, rapier-native and closed form; the event-driven engine's
/// impacts last no time).
fn normal_series(
    p: &ChungOoiParams,
    name: &str,
    about: &str,
    partner: Partner,
) -> Result<Series, CompareError> {
    let speeds = p.log_span(0.01, 1.0);
    let imp = |v_n: f64| p.impact(partner, v_n, 0.0);
    let mut s = impact_series(
        name,
        about,
        "v_n",
        "m/s",
        &speeds,
        imp,
        p.dem(),
        p.gap_steps,
        p.native,
    )?;
    // beta, the rebound angle and vt1 say nothing without tangential motion.
    s.observables
        .retain(|o| !matches!(o.name.as_str(), "beta" | "rebound_angle" | "vt1"));
    let mut dur = Observable::new("duration", "us", "contact duration");
    let mut ovl = Observable::new("max_overlap", "nm", "largest overlap");
    let dem_native = [
        (Source::Dem, p.dem()),
        (
            Source::RapierNative,
            dem::DemParams {
                mode: dem::DemMode::RapierNative,
                ..p.dem()
            },
        ),
    ];
    for &v_n in &speeds {
        for (src, params) in dem_native {
            if src == Source::RapierNative && !p.native {
                continue;
            }
            let r = imp(v_n).run_dem(params, p.gap_steps)?;
            dur.push(src, v_n, r.duration * 1e6);
            ovl.push(src, v_n, r.max_overlap * 1e9);
        }
        dur.push(Source::Analytic, v_n, p.dem_t_c_s * 1e6);
        ovl.push(
            Source::Analytic,
            v_n,
            max_overlap(v_n, p.dem_t_c_s, p.eps) * 1e9,
        );
    }
    s.add(dur);
    s.add(ovl);
    Ok(s)
}

/// The benchmarks, without writing anything.
pub fn compute(p: &ChungOoiParams) -> Result<Comparison, CompareError> {
    let started = Instant::now();
    let mut c = Comparison::new("chung-ooi", p.to_toml()?);
    let tests = [normal_tests(p)?, oblique_tests(p)?, spin_tests(p)?];
    for s in tests.into_iter().flatten() {
        c.add_series(s);
    }
    c.add_series(size_test(p)?);
    standard_metrics(&mut c);
    c.compare(Source::Dem, Source::Analytic);
    keep_dem_vs_analytic_where_no_ed(&mut c);
    let tan_stick = Material::new(p.eps, p.mu, p.beta0).stick_tan_psi();
    c.text.push(format!(
        "Walton: sticking up to psi = {:.2} deg (tan psi = {:.4}); DEM t_c = {:e} s",
        tan_stick.atan().to_degrees(),
        tan_stick,
        p.dem_t_c_s
    ));
    c.wall_s = started.elapsed().as_secs_f64();
    Ok(c)
}

/// A series of impacts `impact(x)` over `xs` in every engine, with the
/// DEM settings of `p`.
fn sweep(
    p: &ChungOoiParams,
    (name, about): (&str, &str),
    (x_name, x_unit): (&str, &str),
    xs: &[f64],
    impact: impl Fn(f64) -> Impact,
) -> Result<Series, CompareError> {
    impact_series(
        name,
        about,
        x_name,
        x_unit,
        xs,
        impact,
        p.dem(),
        p.gap_steps,
        p.native,
    )
}

/// Tests 1 to 3: normal impacts of two disks and on a wall, and on a wall
/// at several restitution coefficients.
fn normal_tests(p: &ChungOoiParams) -> Result<Vec<Series>, CompareError> {
    let pair = normal_series(
        p,
        "normal_pair",
        "1: normal impact of two equal disks",
        p.equal(),
    )?;
    let wall = normal_series(
        p,
        "normal_wall",
        "2: normal impact on a wall",
        Partner::Wall,
    )?;
    // 3: restitution coefficients (DEM refuses eps = 0: infinite dashpot).
    let mut eps = sweep(
        p,
        (
            "restitution",
            "3: normal impact on a wall at several restitution coefficients",
        ),
        ("eps_in", ""),
        &p.span(0.1, 1.0),
        |e| Impact {
            material: Material::new(e, p.mu, p.beta0),
            ..p.impact(Partner::Wall, p.v, 0.0)
        },
    )?;
    eps.observables.retain(|o| o.name == "eps");
    Ok(vec![pair, wall, eps])
}

/// Tests 4 and 5: oblique impacts on a wall at constant speed and at
/// constant normal speed.
fn oblique_tests(p: &ChungOoiParams) -> Result<Vec<Series>, CompareError> {
    let speed = sweep(
        p,
        (
            "oblique_speed",
            "4: oblique impact on a wall at constant speed",
        ),
        ("psi", "deg"),
        &p.span(0.0, 85.0),
        |psi: f64| {
            let r = psi.to_radians();
            p.impact(Partner::Wall, p.v * r.cos(), p.v * r.sin())
        },
    )?;
    let tangential = sweep(
        p,
        (
            "oblique_tangential",
            "5: oblique impact on a wall at constant normal speed",
        ),
        ("v_t", "m/s"),
        &p.span(0.0, 10.0 * p.v),
        |v_t| p.impact(Partner::Wall, p.v, v_t),
    )?;
    Ok(vec![speed, tangential])
}

/// Tests 6 and 7: normal impacts with initial spin, on a wall and of two
/// equal disks head-on spinning alike.
fn spin_tests(p: &ChungOoiParams) -> Result<Vec<Series>, CompareError> {
    let a = p.radius();
    let wall = sweep(
        p,
        ("spin_wall", "6: normal impact on a wall with initial spin"),
        ("w0", "rad/s"),
        &p.span(-p.w_max, p.w_max),
        |w0| Impact {
            spin: w0,
            ..p.impact(Partner::Wall, p.v, -a * w0)
        },
    )?;
    let pair = sweep(
        p,
        (
            "spin_pair",
            "7: two equal disks head-on, both spinning at w0",
        ),
        ("w0", "rad/s"),
        &p.span(-p.w_max, p.w_max),
        |w0| Impact {
            spin: w0,
            partner: Partner::Disk {
                radius: a,
                spin: w0,
            },
            ..p.impact(p.equal(), p.v, -2.0 * a * w0)
        },
    )?;
    Ok(vec![wall, pair])
}

/// Test 8: two disks of different size at the impact angle `psi_pair`.
fn size_test(p: &ChungOoiParams) -> Result<Series, CompareError> {
    let a = p.radius();
    let tan_pair = p.psi_pair.to_radians().tan();
    sweep(
        p,
        (
            "size_pair",
            &format!("8: two disks of different size at psi = {} deg", p.psi_pair),
        ),
        ("size_ratio", ""),
        &p.log_span(0.25, 8.0),
        |ratio| {
            p.impact(
                Partner::Disk {
                    radius: a * ratio,
                    spin: 0.0,
                },
                p.v,
                p.v * tan_pair,
            )
        },
    )
}

/// DEM against the closed form only where ED has no curve (durations,
/// overlaps): drops the duplicates of DEM vs ED.
fn keep_dem_vs_analytic_where_no_ed(c: &mut Comparison) {
    let has_ed: Vec<(String, String)> = c
        .series
        .iter()
        .flat_map(|s| {
            s.observables
                .iter()
                .filter(|o| o.curve(Source::Ed).is_some())
                .map(move |o| (s.name.clone(), o.name.clone()))
        })
        .collect();
    c.metrics.retain(|m| {
        !(m.source == Source::Dem
            && m.reference == Source::Analytic
            && has_ed.contains(&(m.series.clone(), m.observable.clone())))
    });
}

/// The Chung & Ooi benchmarks.
#[derive(Debug, Clone, Copy, Default)]
pub struct ChungOoi;

impl ComparisonScenario for ChungOoi {
    type Params = ChungOoiParams;
    const NAME: &'static str = "chung-ooi";
    const ABOUT: &'static str =
        "Chung & Ooi's eight particle-impact benchmarks with glass disks: ED, DEM, rapier-native, Walton";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(p: &ChungOoiParams, _progress: &dyn Progress) -> Result<Comparison, CompareError> {
        compute(p)
    }
}
