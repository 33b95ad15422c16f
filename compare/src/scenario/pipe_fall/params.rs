//! The parameters of the pipe-fall scenario, their defaults (the seed
//! paper's Fig. 1 run, docs/model.md section 5) and the `--set` table.
//!
//! Lengths are given in mm and times in ms (as in the paper), except the
//! TC-model contact duration `t_c`, in s; the conversion to SI happens once,
//! in [`PipeFallParams::packing`] and the scenario's engine set-up. Field
//! names carry their unit (`t_end_ms`); `--set` keys are the short names of
//! docs/model.md (`t_end`), and also accept an explicit unit suffix
//! (`t_end=0.045s`, `t_c=10us`).

mod kinds;
mod table;
mod validate;

pub use kinds::{parse_queue, queue_name, EngineKind, Prep, Search, WallKind};
pub use table::{param_key, set_key, table};
pub use validate::{MAX_COLUMNS, MAX_PIXELS, MAX_SLICES, MAX_TABLE_CELLS};

use crate::error::CompareError;
use crate::output::provenance;
use crate::render::fig1::GreyScale;
use scene::packing::PipePacking;
use scene::{Material, RoughWall};
use serde::{Deserialize, Serialize};

fn default_dem_t_c_s() -> f64 {
    1e-5
}

fn default_dem_dt_fraction() -> f64 {
    50.0
}

fn default_prep_window_ms() -> f64 {
    20.0
}

fn default_prep_rescale_ms() -> f64 {
    0.25
}

fn default_prep_max_ms() -> f64 {
    500.0
}

fn default_wall_d_mm() -> f64 {
    1.0
}

fn default_wall_spacing_mm() -> f64 {
    1.0
}

fn default_wall_seed() -> u64 {
    1
}

/// Every parameter of a pipe-fall run. Default: the paper's Fig. 1 run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipeFallParams {
    /// Number of disks `N`. Default 1600.
    pub n: usize,
    /// Mean diameter `d0`, mm. Default 1.
    pub d0_mm: f64,
    /// Half-width `w0` of the uniform diameter distribution
    /// `[d0 - w0, d0 + w0]`, mm; 0 is the monodisperse triangular packing.
    /// Default 0.2.
    pub w0_mm: f64,
    /// Pipe width `L`, mm. Default 20.2.
    pub width_mm: f64,
    /// Initial `sqrt(<v^2>)`, m/s. Default 0.03.
    pub v_rms_m_s: f64,
    /// Seed of the packing's random numbers (diameters, velocity directions).
    /// Default 1.
    pub seed: u64,
    /// Disk-disk normal restitution `eps`. Default 0.98.
    pub eps: f64,
    /// Disk-wall normal restitution `eps_w`. Default 0.99.
    pub eps_w: f64,
    /// Disk-disk Coulomb friction `mu`. Default 0.5.
    pub mu: f64,
    /// Disk-wall Coulomb friction `mu_w`. Default 10.
    pub mu_w: f64,
    /// Disk-disk maximum tangential restitution `beta0`. Default 0.5.
    pub beta0: f64,
    /// Disk-wall maximum tangential restitution `beta0_w`. Default 0.5.
    pub beta0_w: f64,
    /// End of the run after the bottom is removed, ms. Default 45.
    pub t_end_ms: f64,
    /// TC-model contact duration `t_c`, s (0: TC model off). Default 1e-8
    /// (see `docs/pipe-fall.md`, "The TC model"). Key `ed_t_c`, formerly
    /// `t_c`.
    #[serde(rename = "ed_t_c_s", alias = "t_c_s")]
    pub t_c_s: f64,
    /// Interval between samples of the observables, ms. Default 0.5.
    pub sample_ms: f64,
    /// Activity window, ms. Default 1 (the paper's).
    pub window_ms: f64,
    /// Grey interpolation of the Fig. 1 picture. Default log.
    pub grey: GreyScale,
    /// Resolution of the Fig. 1 picture, pixels per mm. Default 6 (a
    /// 1600-disk figure of some 350 kB).
    pub px_per_mm: f64,
    /// Height of the slices of the packing-fraction profile, mm. Default 1.
    pub slice_mm: f64,
    /// Width of the columns of the velocity profile and of the crack
    /// detector, mm. Default 0.505 (40 columns across 20.2 mm, half a
    /// diameter each).
    pub column_mm: f64,
    /// Smallest clearance of a crack, mm. Default 0.05 (`d0 / 20`).
    pub crack_gap_mm: f64,
    /// Minimum number of disk layers (of `round(L / d0)` disks each) above
    /// and below a crack. Default 2.
    pub crack_layers: usize,
    /// Neighbour distance tolerance of the spin correlation, relative to the
    /// contact distance `a_i + a_j`. Default 0.05.
    pub spin_tol: f64,
    /// Event queue of the engine (`binary_heap`, `tournament`, ...; all give
    /// the same events). Default: the engine's default.
    pub queue: ed::QueueKind,
    /// Side walls: `flat` or `rough` (rows of wall disks). Default flat.
    /// (Like every key added after the first release, it may be missing
    /// from a `params.toml`, which then means the default.)
    #[serde(default)]
    pub wall: WallKind,
    /// Mean diameter of the wall disks of rough walls, mm. Default 1.
    #[serde(default = "default_wall_d_mm")]
    pub wall_d_mm: f64,
    /// Centre spacing of the wall disks along the wall, mm. Default 1
    /// (touching, for monodisperse wall disks).
    #[serde(default = "default_wall_spacing_mm")]
    pub wall_spacing_mm: f64,
    /// Half-width of the wall disks' uniform diameter distribution, mm
    /// (0: monodisperse). Default 0.
    #[serde(default)]
    pub wall_w0_mm: f64,
    /// How far behind the wall line the wall disks' centres sit, mm.
    /// Default 0 (centres on the line).
    #[serde(default)]
    pub wall_recess_mm: f64,
    /// Seed of the wall disks' diameters. Default 1.
    #[serde(default = "default_wall_seed")]
    pub wall_seed: u64,
    /// Initial bulk packing fraction, reached by a uniform vertical
    /// dilation of the relaxed pile (`docs/packing.md`); 0 keeps the
    /// relaxed pile. Default 0.
    #[serde(default)]
    pub phi0: f64,
    /// The event-driven engine's neighbour search: `auto` (the engine's
    /// choice: lists for the dense pile), `cells` or `lists`. All give the
    /// same physics; the event order at exact ties may differ. Default
    /// auto.
    #[serde(default)]
    pub search: Search,
    /// How the pile is prepared: `dynamic` (the paper's, the default) or
    /// `geometric` (the packing as built, which carries no weight).
    #[serde(default)]
    pub prep: Prep,
    /// Length of a stationarity window of the dynamic preparation, ms
    /// (cut into ten blocks for the statistical error). Default 20.
    #[serde(default = "default_prep_window_ms")]
    pub prep_window_ms: f64,
    /// Interval of the velocity rescaling (and of the kinetic-stress
    /// samples) of the dynamic preparation, ms. Default 0.25.
    #[serde(default = "default_prep_rescale_ms")]
    pub prep_rescale_ms: f64,
    /// Cap on the dynamic preparation's simulated length, ms: a pile not
    /// stationary by then ends the run with an error. Default 500.
    #[serde(default = "default_prep_max_ms")]
    pub prep_max_ms: f64,
    /// Which engine runs the pipe: `ed` (the default), `dem` or `both`.
    #[serde(default)]
    pub engine: EngineKind,
    /// Contact duration of the DEM's spring-dashpot law, s. Default 1e-5
    /// (`docs/pipe-fall.md`, "The pipe in the DEM": the pile's weight
    /// then overlaps the lowest contacts by some 1e-5 diameters).
    #[serde(default = "default_dem_t_c_s")]
    pub dem_t_c_s: f64,
    /// DEM time steps per contact duration. Default 50.
    #[serde(default = "default_dem_dt_fraction")]
    pub dem_dt_fraction: f64,
}

impl Default for PipeFallParams {
    fn default() -> Self {
        Self {
            n: 1600,
            d0_mm: 1.0,
            w0_mm: 0.2,
            width_mm: 20.2,
            v_rms_m_s: 0.03,
            seed: 1,
            eps: 0.98,
            eps_w: 0.99,
            mu: 0.5,
            mu_w: 10.0,
            beta0: 0.5,
            beta0_w: 0.5,
            t_end_ms: 45.0,
            t_c_s: 1e-8,
            sample_ms: 0.5,
            window_ms: 1.0,
            grey: GreyScale::Log,
            px_per_mm: 6.0,
            slice_mm: 1.0,
            column_mm: 0.505,
            crack_gap_mm: 0.05,
            crack_layers: 2,
            spin_tol: 0.05,
            queue: ed::QueueKind::default(),
            wall: WallKind::Flat,
            wall_d_mm: 1.0,
            wall_spacing_mm: 1.0,
            wall_w0_mm: 0.0,
            wall_recess_mm: 0.0,
            wall_seed: 1,
            phi0: 0.0,
            search: Search::Auto,
            prep: Prep::Dynamic,
            prep_window_ms: default_prep_window_ms(),
            prep_rescale_ms: default_prep_rescale_ms(),
            prep_max_ms: default_prep_max_ms(),
            engine: EngineKind::Ed,
            dem_t_c_s: default_dem_t_c_s(),
            dem_dt_fraction: default_dem_dt_fraction(),
        }
    }
}

impl PipeFallParams {
    /// The parameters as a TOML document (what `params.toml` holds and every
    /// CSV repeats as comments).
    pub fn to_toml(&self) -> Result<String, CompareError> {
        toml::to_string(self).map_err(|e| CompareError::Toml(e.to_string()))
    }

    /// Parameters from a TOML document written by [`Self::to_toml`], or
    /// a run's `params.toml` (the same with `scenario = "pipe-fall"` and
    /// the `[provenance]` table, docs/output-formats.md, "Provenance").
    pub fn from_toml(text: &str) -> Result<Self, CompareError> {
        let err = |e: toml::de::Error| CompareError::Toml(e.to_string());
        let mut table: toml::Table = text.parse().map_err(err)?;
        if table.get("scenario").and_then(|v| v.as_str()) == Some("pipe-fall") {
            table.remove("scenario");
        }
        if table
            .get(provenance::TABLE)
            .is_some_and(toml::Value::is_table)
        {
            table.remove(provenance::TABLE);
        }
        table.try_into().map_err(err)
    }

    /// An upper estimate of the height of the pile at `t = 0`, mm, from
    /// the parameters alone (the packing is not built): the disks' mean
    /// area over the width the rows can fill (`floor(L / (d0 + w0))`
    /// largest disks, at most `L`) at a packing fraction of 0.75, below
    /// every relaxed pile's (some 0.8), or at `phi0` for a dilated pile; at
    /// least one largest diameter.
    pub fn pile_height_estimate_mm(&self) -> f64 {
        let d_max = self.d0_mm + self.w0_mm;
        let inner = self.width_mm - 2.0 * self.wall_inset_mm();
        let per_row = (inner / d_max).floor().max(1.0);
        let fill_width = inner.min(per_row * d_max).max(d_max);
        let mean_area =
            0.25 * std::f64::consts::PI * (self.d0_mm.powi(2) + self.w0_mm.powi(2) / 3.0);
        let phi = if self.phi0 > 0.0 {
            self.phi0.min(0.75)
        } else {
            0.75
        };
        (self.n as f64 * mean_area / (fill_width * phi)).max(d_max)
    }

    /// How far the pile may fall during the run, mm: `g t_end^2 / 2 + 3
    /// v_rms t_end`.
    pub fn fall_mm(&self) -> f64 {
        let t = self.t_end_ms * 1e-3;
        (0.5 * 9.81 * t * t + 3.0 * self.v_rms_m_s * t) * 1e3
    }

    /// How far below the bottom the height profiles reach, mm: the fall
    /// ([`Self::fall_mm`]) down to the outflow level at most, where disks
    /// leave (docs/pipe-fall.md, "Observables"), so that a long `t_end`
    /// does not frame an empty depth.
    pub fn framed_fall_mm(&self) -> f64 {
        self.fall_mm().min(self.packing().outflow_depth_m * 1e3)
    }

    /// How far the wall disks reach into the pipe from each wall line, mm:
    /// the largest wall-disk radius minus the recess (0 for flat walls).
    pub fn wall_inset_mm(&self) -> f64 {
        match self.wall {
            WallKind::Flat => 0.0,
            WallKind::Rough => 0.5 * (self.wall_d_mm + self.wall_w0_mm) - self.wall_recess_mm,
        }
    }

    /// The rough-wall rows these parameters describe (`None` for flat
    /// walls).
    pub fn rough_wall(&self) -> Option<RoughWall> {
        (self.wall == WallKind::Rough).then_some(RoughWall {
            diameter_m: self.wall_d_mm * 1e-3,
            spacing_m: self.wall_spacing_mm * 1e-3,
            w_m: self.wall_w0_mm * 1e-3,
            recess_m: self.wall_recess_mm * 1e-3,
            seed: self.wall_seed,
        })
    }

    /// The packing these parameters describe: disks prepared without
    /// dissipation or friction (docs/model.md section 5), so all three
    /// materials of the packing are elastic and smooth; the scenario
    /// switches the real ones on at t = 0.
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
            rough: self.rough_wall(),
            phi0: (self.phi0 > 0.0).then_some(self.phi0),
            ..PipePacking::default()
        }
    }

    /// Rescaling intervals per stationarity window of the dynamic
    /// preparation (`prep_window / prep_rescale`, a whole number by
    /// [`Self::validate`]).
    pub fn prep_window_steps(&self) -> usize {
        ((self.prep_window_ms / self.prep_rescale_ms).round() as usize).max(1)
    }

    /// The DEM's parameters (`engine = dem`): spring-dashpot contacts of
    /// duration `dem_t_c`, `dem_dt_fraction` steps each.
    pub fn dem_params(&self) -> dem::DemParams {
        dem::DemParams {
            t_c: self.dem_t_c_s,
            dt_fraction: self.dem_dt_fraction,
            ..dem::DemParams::default()
        }
    }

    /// The disk-disk material switched on at t = 0.
    pub fn disk_material(&self) -> Material {
        Material::new(self.eps, self.mu, self.beta0)
    }

    /// The side-wall material switched on at t = 0.
    pub fn wall_material(&self) -> Material {
        Material::new(self.eps_w, self.mu_w, self.beta0_w)
    }

    /// Snapshot times of the Fig. 1 panels, ms: `(2k + 1) t_end / 9` for
    /// `k = 0..4`, i.e. 5, 15, 25, 35 and 45 ms for the paper's 45 ms.
    pub fn panel_times_ms(&self) -> [f64; 5] {
        std::array::from_fn(|k| (2 * k + 1) as f64 * self.t_end_ms / 9.0)
    }
}

#[cfg(test)]
mod tests;
