//! `wall-friction`: a disk against a flat wall with the wall's own
//! material `(eps_w, mu_w, beta0_w)` (docs/model.md section 3): impacts over
//! the impact angle, and a disk rolling or sliding down an inclined wall
//! under gravity.
//!
//! Impact sweeps (series `sweep` with `mu_w`, `sweep_low_mu` with
//! `mu_low`): a disk of diameter `d` hits the wall at normal speed `v_n`
//! and tangential speed `v_n tan psi`, no gravity, as in
//! `binary-collision` ([`crate::harness::impact`], Walton's rule with
//! `m_ij = m`). With the seed paper's wall (`mu_w = 10`) every impact up
//! to `psi = 88.6 deg` sticks; `mu_low = 0.2` puts the stick-slip
//! transition at `tan psi = mu (1 + eps_w) 3 / (1 + beta0_w)` (38.5 deg for
//! the defaults).
//!
//! Why an incline: a disk touching a vertical wall under gravity alone
//! presses on it with no force, so it feels no friction; the question of
//! "sliding and rolling along a wall" is only posed once the wall carries
//! a normal load. So the wall is tilted to `theta` from the horizontal
//! (default 60 deg, a steep wall), its normal `n = (sin theta, cos theta)`,
//! downhill `d = (cos theta, -sin theta)`, and a disk of radius `a` starts
//! at rest a gap `gap0` (in diameters, default 1e-6) above it (series `incline_roll` with `mu_w`, `incline_slide`
//! with `mu_low`). Closed form for a solid disk (`q = 1/2`; Newton for the
//! centre, the torque of the friction force at the contact point):
//!
//! - rolling without slip if `tan theta <= mu (1 + q) / q = 3 mu`: the
//!   downhill acceleration is `g sin theta / (1 + q) = (2/3) g sin theta`,
//!   the spin `w = -v / a` (the contact point at rest), the friction force
//!   `m g sin theta q / (1 + q)`;
//! - sliding otherwise: acceleration `g (sin theta - mu cos theta)`, spin
//!   `w = -mu g cos theta t / (q a)`, slip velocity of the contact point
//!   `v + a w = g (sin theta - 3 mu cos theta) t`.
//!
//! Observables against time (ms): the distance travelled downhill `s`
//! (mm), the downhill speed `v`, the spin, and the slip velocity `v + a w`.
//! The DEM carries the load by a sustained contact (its static overlap
//! `m g cos theta / k_n`) and the tangential spring sticks or slides by
//! Coulomb: it should follow the closed form. The event-driven engine has
//! no sustained contacts: the disk bounces on the wall, each bounce at
//! least `2 ed_t_c` long (the engine's TC lift on immobile partners,
//! docs/ed.md), with Walton's rule and friction at every bounce; it
//! follows the closed form too (docs/validation.md, `tests/wall_friction.rs`).

use super::{ComparisonScenario, Progress};
use crate::error::CompareError;
use crate::harness::impact::{impact_series, standard_metrics, Impact, Partner};
use crate::harness::sample::{sample_engines, times};
use crate::harness::{Comparison, Observable, Series, Source};
use crate::params::groups::{
    self, material_fields, set_bool, DemRole, Side, DENSITY, DIAMETER_MM, EPS, MU_BOUNDED, SPEED,
};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::{Disk, Material, Rect, Scene, Snapshot, Vec2, Wall, WallRole, Q_DISK};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every parameter of a wall-friction run. Field names are the `--set`
/// keys; the unit of each is in its doc.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallFrictionParams {
    /// Wall normal restitution `eps_w`. Default 0.99 (the seed paper's).
    pub eps_w: f64,
    /// Wall Coulomb friction `mu_w`. Default 10 (the seed paper's).
    pub mu_w: f64,
    /// Wall maximum tangential restitution `beta0_w`. Default 0.5.
    pub beta0_w: f64,
    /// The lower wall friction of the `_low_mu` / `_slide` series.
    /// Default 0.2 (the lower end of the paper's range).
    pub mu_low: f64,
    /// Disk diameter, mm. Default 1.
    pub d: f64,
    /// Density, kg/m^3. Default 2500 (glass).
    pub density: f64,
    /// Normal contact speed of the impacts, m/s. Default 0.03.
    pub v_n: f64,
    /// Largest impact angle, deg. Default 85.
    pub psi_max: f64,
    /// Number of impact angles. Default 18.
    pub n_psi: usize,
    /// Inclination of the wall from the horizontal, deg. Default 60.
    pub theta: f64,
    /// Duration of the incline runs, ms. Default 20.
    #[serde(rename = "t_end")]
    pub t_end_ms: f64,
    /// Samples of the incline runs (plus the initial state). Default 40.
    pub samples: usize,
    /// DEM contact duration `t_c`, s. Default 1e-5.
    #[serde(rename = "dem_t_c", alias = "t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    #[serde(alias = "dt_fraction")]
    pub dem_dt_fraction: f64,
    /// DEM steps of free flight before an impact. Default 3.25.
    pub gap_steps: f64,
    /// TC-model contact duration of the event-driven engine, s (0: off).
    /// Default 1e-6.
    pub ed_t_c: f64,
    /// Initial gap between the disk and the incline, in diameters. Default
    /// 1e-6: a disk exactly touching and at rest stalls the event-driven
    /// engine (an endless sequence of collisions at zero speed and zero
    /// time), so it is released a nanometre above the wall.
    pub gap0: f64,
    /// Also run rapier's own solver. Default true.
    pub native: bool,
}

impl Default for WallFrictionParams {
    fn default() -> Self {
        Self {
            eps_w: 0.99,
            mu_w: 10.0,
            beta0_w: 0.5,
            mu_low: 0.2,
            d: 1.0,
            density: scene::GLASS_DENSITY,
            v_n: 0.03,
            psi_max: 85.0,
            n_psi: 18,
            theta: 60.0,
            t_end_ms: 20.0,
            samples: 40,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
            gap_steps: 3.25,
            ed_t_c: 1e-6,
            gap0: 1e-6,
            native: true,
        }
    }
}

impl ScenarioParams for WallFrictionParams {
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            groups::material(
                Side::Wall,
                EPS,
                MU_BOUNDED,
                material_fields!(eps_w, mu_w, beta0_w),
            ),
            vec![
                p(
                    "mu_low",
                    Unit::None,
                    "wall friction of the _low_mu and _slide series",
                    F64(|p| &mut p.mu_low, MU_BOUNDED),
                ),
                p(
                    "d",
                    Unit::Mm,
                    "disk diameter",
                    F64(|p| &mut p.d, DIAMETER_MM),
                ),
                p(
                    "density",
                    Unit::KgPerM3,
                    "disk density",
                    F64(|p| &mut p.density, DENSITY),
                ),
                p(
                    "v_n",
                    Unit::MPerS,
                    "normal contact speed of the impacts",
                    F64(|p| &mut p.v_n, SPEED),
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
                    "number of impact angles",
                    Count(|p| &mut p.n_psi, 1, 1000),
                ),
                p(
                    "theta",
                    Unit::Deg,
                    "inclination of the wall from the horizontal",
                    F64(|p| &mut p.theta, Range::closed(1.0, 89.0)),
                ),
                p(
                    "t_end",
                    Unit::Ms,
                    "duration of the incline runs",
                    F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e4)),
                ),
                p(
                    "samples",
                    Unit::None,
                    "samples of the incline runs",
                    Count(|p| &mut p.samples, 1, 100_000),
                ),
            ],
            groups::dem_contact(
                DemRole::Impacts,
                |p| &mut p.dem_t_c_s,
                |p| &mut p.dem_dt_fraction,
            ),
            vec![
                groups::gap_steps("DEM steps of free flight before an impact", |p| {
                    &mut p.gap_steps
                }),
                groups::ed_t_c(false, |p| &mut p.ed_t_c),
            ],
            vec![p(
                "gap0",
                Unit::None,
                "initial gap to the incline, in diameters",
                F64(|p| &mut p.gap0, Range::left_open(0.0, 1.0)),
            )],
            vec![groups::native(|p, v| set_bool(&mut p.native, v))],
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

impl WallFrictionParams {
    /// The wall material with friction `mu`.
    pub fn wall(&self, mu: f64) -> Material {
        Material::new(self.eps_w, mu, self.beta0_w)
    }

    /// Disk radius, m.
    pub fn radius(&self) -> f64 {
        0.5e-3 * self.d
    }

    /// The impact at angle `psi` (deg) on a wall of friction `mu`.
    pub fn impact(&self, mu: f64, psi_deg: f64) -> Impact {
        Impact {
            partner: Partner::Wall,
            radius: self.radius(),
            spin: 0.0,
            density: self.density,
            material: self.wall(mu),
            v_n: self.v_n,
            v_t: self.v_n * psi_deg.to_radians().tan(),
        }
    }

    /// The impact angles, deg.
    pub fn angles(&self) -> Vec<f64> {
        if self.n_psi == 1 {
            return vec![self.psi_max];
        }
        (0..self.n_psi)
            .map(|k| self.psi_max * k as f64 / (self.n_psi - 1) as f64)
            .collect()
    }

    /// The DEM parameters of a mode.
    pub fn dem(&self, mode: dem::DemMode) -> dem::DemParams {
        dem::DemParams {
            t_c: self.dem_t_c_s,
            dt_fraction: self.dem_dt_fraction,
            mode,
            ..dem::DemParams::default()
        }
    }
}

/// The closed form of a disk released at rest on an incline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Incline {
    /// Inclination, rad.
    pub theta: f64,
    /// Wall friction.
    pub mu: f64,
    /// Disk radius, m.
    pub radius: f64,
    /// Gravity, m/s^2.
    pub g: f64,
}

impl Incline {
    /// Whether the disk rolls without slipping: `tan theta <= mu (1 + q) / q`.
    pub fn rolls(&self) -> bool {
        self.theta.tan() <= self.mu * (1.0 + Q_DISK) / Q_DISK
    }

    /// Downhill acceleration, m/s^2.
    pub fn acceleration(&self) -> f64 {
        let (s, c) = self.theta.sin_cos();
        if self.rolls() {
            self.g * s / (1.0 + Q_DISK)
        } else {
            self.g * (s - self.mu * c)
        }
    }

    /// Angular acceleration, rad/s^2 (negative: clockwise for a disk
    /// going down to the right).
    pub fn angular_acceleration(&self) -> f64 {
        if self.rolls() {
            -self.acceleration() / self.radius
        } else {
            -self.mu * self.g * self.theta.cos() / (Q_DISK * self.radius)
        }
    }

    /// Wall normal `n` and downhill direction `d`.
    pub fn frame(&self) -> (Vec2, Vec2) {
        let (s, c) = self.theta.sin_cos();
        (Vec2::new(s, c), Vec2::new(c, -s))
    }
}

fn incline_scene(p: &WallFrictionParams, mu: f64, inc: &Incline) -> Scene {
    let (n, _) = inc.frame();
    let size = 0.05f64.max(100.0 * p.radius());
    let mut s = Scene::new(Rect::new(Vec2::splat(-size), Vec2::splat(size)));
    s.material = p.wall(mu);
    s.add_wall(Wall::new(
        "incline",
        Vec2::ZERO,
        n,
        p.wall(mu),
        WallRole::Other,
    ));
    s.add_disk(Disk::with_density(
        (p.radius() + p.gap0 * p.d * 1e-3) * n,
        p.radius(),
        p.density,
    ));
    s
}

/// The incline series for friction `mu`: closed form, ED, DEM and
/// (optionally) rapier-native.
pub fn incline_series(p: &WallFrictionParams, name: &str, mu: f64) -> Result<Series, CompareError> {
    let inc = Incline {
        theta: p.theta.to_radians(),
        mu,
        radius: p.radius(),
        g: scene::G_STANDARD,
    };
    let (_, d) = inc.frame();
    let regime = if inc.rolls() { "rolls" } else { "slides" };
    let mut s = Series::new(
        name,
        format!(
            "a disk released on a wall inclined {} deg, mu_w = {mu}: {regime}",
            p.theta
        ),
        "t",
        "ms",
    );
    let a = p.radius();
    let v_scale = inc.acceleration() * p.t_end_ms * 1e-3;
    // Relative errors of quantities that start at 0 are taken against
    // their closed-form final values where they are smaller.
    let s_scale = 0.5 * inc.acceleration() * (p.t_end_ms * 1e-3).powi(2) * 1e3;
    s.add(Observable::new("s", "mm", "distance travelled downhill").with_scale(s_scale));
    s.add(Observable::new("v", "m/s", "downhill speed").with_scale(v_scale));
    s.add(Observable::new("spin", "rad/s", "spin").with_scale(v_scale / a));
    s.add(
        Observable::new("slip", "m/s", "slip velocity of the contact point v + a w")
            .with_scale(v_scale),
    );
    let scene = incline_scene(p, mu, &inc);
    let r0 = scene.disks[0].pos;
    let ts = times(p.t_end_ms * 1e-3, p.samples);
    let push = |s: &mut Series, src: Source, snap: &Snapshot| {
        let t_ms = snap.time * 1e3;
        let v = snap.vel[0].dot(d);
        let w = snap.spin[0];
        for (k, y) in [
            ("s", (snap.pos[0] - r0).dot(d) * 1e3),
            ("v", v),
            ("spin", w),
            ("slip", v + a * w),
        ] {
            s.observable_mut(k).expect("added above").push(src, t_ms, y);
        }
    };
    for &t in &ts {
        let (acc, alpha) = (inc.acceleration(), inc.angular_acceleration());
        let snap = Snapshot {
            time: t,
            id: vec![0],
            pos: vec![r0 + 0.5 * acc * t * t * d],
            vel: vec![acc * t * d],
            spin: vec![alpha * t],
            radius: vec![a],
            mass: vec![scene.disks[0].mass],
        };
        push(&mut s, Source::Analytic, &snap);
    }
    let ed_params = ed::EdParams {
        t_c: p.ed_t_c,
        ..ed::EdParams::default()
    };
    sample_engines(
        &scene,
        ed_params,
        p.dem(dem::DemMode::SpringDashpot),
        p.native,
        &ts,
        |src, snap| push(&mut s, src, snap),
    )?;
    Ok(s)
}

/// The wall-friction run, without writing anything.
pub fn compute(p: &WallFrictionParams) -> Result<Comparison, CompareError> {
    let started = Instant::now();
    let mut c = Comparison::new("wall-friction", p.to_toml()?);
    let angles = p.angles();
    for (name, mu) in [("sweep", p.mu_w), ("sweep_low_mu", p.mu_low)] {
        let s = impact_series(
            name,
            &format!("a disk against a wall (mu_w = {mu}) over the impact angle"),
            "psi",
            "deg",
            &angles,
            |psi| p.impact(mu, psi),
            p.dem(dem::DemMode::SpringDashpot),
            p.gap_steps,
            p.native,
        )?;
        c.add_series(s);
        let tan_stick = Material::new(p.eps_w, mu, p.beta0_w).stick_tan_psi();
        c.text.push(format!(
            "{name}: Walton sticks up to psi = {:.2} deg (tan psi = {:.4})",
            tan_stick.atan().to_degrees(),
            tan_stick
        ));
    }
    for (name, mu) in [("incline_roll", p.mu_w), ("incline_slide", p.mu_low)] {
        c.add_series(incline_series(p, name, mu)?);
    }
    standard_metrics(&mut c);
    c.compare(Source::Dem, Source::Analytic);
    c.wall_s = started.elapsed().as_secs_f64();
    Ok(c)
}

/// The wall-friction scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct WallFriction;

impl ComparisonScenario for WallFriction {
    type Params = WallFrictionParams;
    const NAME: &'static str = "wall-friction";
    const ABOUT: &'static str =
        "a disk against a wall (mu_w, beta0_w) over impact angles, and rolling or sliding down an inclined wall";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(
        p: &WallFrictionParams,
        _progress: &dyn Progress,
    ) -> Result<Comparison, CompareError> {
        compute(p)
    }
}
