//! `stack`: a column of equal disks at rest on a floor (docs/model.md
//! sections 4 and 6).
//!
//! Protocol: `n` disks of diameter `d` stacked on a horizontal floor, each
//! released a gap `gap0` (in diameters) above the one below (the lowest
//! above the floor), at rest, under gravity. A column exactly in contact
//! and at rest stalls the event-driven engine (collisions at zero speed
//! and zero time without end), hence the nanometre gaps.
//!
//! Hard disks (ED with the TC model, `ed_t_c`): the disks settle onto one
//! another through a cascade of ever smaller bounces; once they come
//! within `ed_t_c` of each other the collisions turn elastic and smooth
//! and the column keeps bouncing at an amplitude of order `g ed_t_c^2`. It
//! stays put: its offsets from the touching column stay of the order of
//! the initial gaps. Soft disks (DEM): the column sinks to its static
//! overlaps. Disk `k` (0 the lowest) carries the `n - k` disks at and
//! above it, so with `k_w = m (pi^2 + ln^2 eps_w) / t_c^2` against the
//! floor and `k_n = (m / 2) (pi^2 + ln^2 eps) / t_c^2` between two equal
//! disks (docs/model.md section 6, `m_ij = m / 2`), the floor overlap is
//! `n m g / k_w` and the overlap between disks `k` and `k + 1` is
//! `(n - 1 - k) m g / k_n`. The closed-form offset of disk `k` is minus the
//! sum of the overlaps below it; it vanishes as `t_c^2`, the hard-disk
//! limit.
//!
//! Observables against time (ms): the offsets of the lowest and the top
//! disk from the touching column (nm, analytic: the static overlaps) and
//! the kinetic energy (J/m, analytic: 0 at rest).

use super::{ComparisonScenario, Progress};
use crate::error::CompareError;
use crate::harness::sample::{sample_engines, times};
use crate::harness::{Comparison, Observable, Series, Source};
use crate::params::groups::{self, material_fields, set_bool, DemRole, Side, EPS};
use crate::params::{param, Access, Param, Range, ScenarioParams, Unit};
use scene::{Disk, Material, Rect, Scene, Snapshot, Vec2, Wall};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Every parameter of a stack run. Field names are the `--set` keys.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StackParams {
    /// Number of disks. Default 5.
    pub n: usize,
    /// Disk diameter, mm. Default 1.
    pub d: f64,
    /// Disk-disk normal restitution. Default 0.9.
    pub eps: f64,
    /// Disk-disk friction. Default 0.5.
    pub mu: f64,
    /// Disk-disk maximum tangential restitution. Default 0.5.
    pub beta0: f64,
    /// Floor normal restitution. Default 0.9.
    pub eps_w: f64,
    /// Floor friction. Default 0.5.
    pub mu_w: f64,
    /// Floor maximum tangential restitution. Default 0.5.
    pub beta0_w: f64,
    /// Initial gaps, in diameters. Default 1e-6.
    pub gap0: f64,
    /// Duration, ms. Default 10.
    #[serde(rename = "t_end")]
    pub t_end_ms: f64,
    /// Samples (plus the initial state). Default 50.
    pub samples: usize,
    /// DEM contact duration `t_c`, s. Default 1e-5.
    #[serde(rename = "dem_t_c", alias = "t_c")]
    pub dem_t_c_s: f64,
    /// DEM steps per contact duration. Default 50.
    #[serde(alias = "dt_fraction")]
    pub dem_dt_fraction: f64,
    /// TC-model contact duration of the event-driven engine, s. Default
    /// 1e-6.
    pub ed_t_c: f64,
    /// Also run rapier's own solver. Default true.
    pub native: bool,
}

impl Default for StackParams {
    fn default() -> Self {
        Self {
            n: 5,
            d: 1.0,
            eps: 0.9,
            mu: 0.5,
            beta0: 0.5,
            eps_w: 0.9,
            mu_w: 0.5,
            beta0_w: 0.5,
            gap0: 1e-6,
            t_end_ms: 10.0,
            samples: 50,
            dem_t_c_s: 1e-5,
            dem_dt_fraction: 50.0,
            ed_t_c: 1e-6,
            native: true,
        }
    }
}

impl ScenarioParams for StackParams {
    fn table() -> Vec<Param<Self>> {
        use Access::*;
        let p = param::<Self>;
        [
            vec![
                p(
                    "n",
                    Unit::None,
                    "number of disks",
                    Count(|p| &mut p.n, 1, 1000),
                ),
                p(
                    "d",
                    Unit::Mm,
                    "disk diameter",
                    F64(|p| &mut p.d, groups::DIAMETER_MM),
                ),
            ],
            groups::material(
                Side::Disk,
                EPS,
                groups::MU_BOUNDED,
                material_fields!(eps, mu, beta0),
            ),
            groups::material(
                Side::DiskWall,
                EPS,
                groups::MU_BOUNDED,
                material_fields!(eps_w, mu_w, beta0_w),
            ),
            vec![
                p(
                    "gap0",
                    Unit::None,
                    "initial gaps, in diameters",
                    F64(|p| &mut p.gap0, Range::left_open(0.0, 1.0)),
                ),
                p(
                    "t_end",
                    Unit::Ms,
                    "duration",
                    F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e4)),
                ),
                p(
                    "samples",
                    Unit::None,
                    "samples",
                    Count(|p| &mut p.samples, 1, 100_000),
                ),
            ],
            groups::dem_contact(
                DemRole::Impacts,
                |p| &mut p.dem_t_c_s,
                |p| &mut p.dem_dt_fraction,
            ),
            vec![
                groups::ed_t_c(true, |p| &mut p.ed_t_c),
                groups::native(|p, v| set_bool(&mut p.native, v)),
            ],
        ]
        .into_iter()
        .flatten()
        .collect()
    }
}

impl StackParams {
    fn radius(&self) -> f64 {
        0.5e-3 * self.d
    }

    /// The scene: the floor at `y = 0` and the column above it.
    pub fn scene(&self) -> Scene {
        let a = self.radius();
        let gap = self.gap0 * self.d * 1e-3;
        let h = self.n as f64 * (2.0 * a + gap) + 10.0 * a;
        let mut s = Scene::new(Rect::new(Vec2::new(-5.0 * a, -a), Vec2::new(5.0 * a, h)));
        s.material = Material::new(self.eps, self.mu, self.beta0);
        s.add_wall(Wall::floor(
            "floor",
            0.0,
            Material::new(self.eps_w, self.mu_w, self.beta0_w),
        ));
        for k in 0..self.n {
            let y = a + gap + k as f64 * (2.0 * a + gap);
            s.add_disk(Disk::with_density(
                Vec2::new(0.0, y),
                a,
                scene::GLASS_DENSITY,
            ));
        }
        s
    }

    /// The closed-form static offsets of every disk from the touching
    /// column, m (negative: below).
    pub fn static_offsets(&self) -> Vec<f64> {
        let a = self.radius();
        let m = scene::GLASS_DENSITY * std::f64::consts::PI * a * a;
        let g = scene::G_STANDARD;
        // The wall's pair mass is the disk's, two equal disks' is m / 2.
        let k_w = dem::law::normal_stiffness(m, self.eps_w, self.dem_t_c_s);
        let k_n = dem::law::normal_stiffness(0.5 * m, self.eps, self.dem_t_c_s);
        let n = self.n as f64;
        let mut off = vec![-n * m * g / k_w];
        for k in 1..self.n {
            let above = n - k as f64;
            off.push(off[k - 1] - above * m * g / k_n);
        }
        off
    }

    fn dem(&self, mode: dem::DemMode) -> dem::DemParams {
        dem::DemParams {
            t_c: self.dem_t_c_s,
            dt_fraction: self.dem_dt_fraction,
            mode,
            ..dem::DemParams::default()
        }
    }
}

/// The stack run, without writing anything.
pub fn compute(p: &StackParams) -> Result<Comparison, CompareError> {
    let started = Instant::now();
    let mut c = Comparison::new("stack", p.to_toml()?);
    let scene = p.scene();
    let a = p.radius();
    let touching: Vec<f64> = (0..p.n).map(|k| a + 2.0 * a * k as f64).collect();
    let statics = p.static_offsets();
    let top = p.n - 1;
    let mut s = Series::new(
        "column",
        format!("{} disks at rest on a floor", p.n),
        "t",
        "ms",
    );
    // Offsets are compared in absolute terms (they are of the order of
    // the gaps and overlaps); relative errors against the initial gap of
    // the top disk.
    let gap_nm = p.gap0 * p.d * 1e6 * p.n as f64;
    s.add(
        Observable::new(
            "bottom",
            "nm",
            "height of the lowest disk minus its touching height",
        )
        .with_scale(gap_nm),
    );
    s.add(
        Observable::new(
            "top",
            "nm",
            "height of the top disk minus its touching height",
        )
        .with_scale(gap_nm),
    );
    let m = scene.disks[0].mass;
    let fall_energy = m * scene::G_STANDARD * gap_nm * 1e-9 * p.n as f64;
    s.add(Observable::new("e_kin", "J/m", "kinetic energy of the column").with_scale(fall_energy));
    let push = |s: &mut Series, src: Source, snap: &Snapshot| {
        let t = snap.time * 1e3;
        let h = |k: usize| (snap.pos[k].y - touching[k]) * 1e9;
        let e: f64 = (0..snap.len())
            .map(|k| {
                0.5 * snap.mass[k] * snap.vel[k].length_squared()
                    + 0.25 * snap.mass[k] * snap.radius[k].powi(2) * snap.spin[k].powi(2)
            })
            .sum();
        for (key, y) in [("bottom", h(0)), ("top", h(top)), ("e_kin", e)] {
            s.observable_mut(key).expect("added above").push(src, t, y);
        }
    };
    let ts = times(p.t_end_ms * 1e-3, p.samples);
    for &t in &ts {
        let obs = s.observable_mut("bottom").expect("added above");
        obs.push(Source::Analytic, t * 1e3, statics[0] * 1e9);
        let obs = s.observable_mut("top").expect("added above");
        obs.push(Source::Analytic, t * 1e3, statics[top] * 1e9);
        let obs = s.observable_mut("e_kin").expect("added above");
        obs.push(Source::Analytic, t * 1e3, 0.0);
    }
    let ed_params = ed::EdParams {
        t_c: p.ed_t_c,
        ..ed::EdParams::default()
    };
    let stats = sample_engines(
        &scene,
        ed_params,
        p.dem(dem::DemMode::SpringDashpot),
        p.native,
        &ts,
        |src, snap| push(&mut s, src, snap),
    )?;
    c.add_series(s);
    c.compare(Source::Dem, Source::Analytic)
        .compare(Source::Dem, Source::Ed)
        .compare(Source::RapierNative, Source::Analytic)
        .compare(Source::Ed, Source::Analytic);
    c.text.push(format!(
        "closed-form static offsets (nm, lowest first): {}; event-driven engine: {} collisions",
        statics
            .iter()
            .map(|o| format!("{:.4}", o * 1e9))
            .collect::<Vec<_>>()
            .join(", "),
        stats.collisions()
    ));
    c.wall_s = started.elapsed().as_secs_f64();
    Ok(c)
}

/// The stack scenario.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stack;

impl ComparisonScenario for Stack {
    type Params = StackParams;
    const NAME: &'static str = "stack";
    const ABOUT: &'static str =
        "sanity: a column of disks at rest on a floor (ED with TC stays put, DEM sinks to m g / k_n sums)";
    const DEM_T_C_KEY: &'static str = "dem_t_c";

    fn compute(p: &StackParams, _progress: &dyn Progress) -> Result<Comparison, CompareError> {
        compute(p)
    }
}
