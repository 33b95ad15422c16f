//! The parameters of the pipe-fall scenario, their defaults (the seed
//! paper's Fig. 1 run, docs/model.md section 5) and the `--set` table.
//!
//! Lengths are given in mm and times in ms (as in the paper), except the
//! TC-model contact duration `t_c`, in s; the conversion to SI happens once,
//! in [`PipeFallParams::packing`] and the scenario's engine set-up. Field
//! names carry their unit (`t_end_ms`); `--set` keys are the short names of
//! docs/model.md (`t_end`), and also accept an explicit unit suffix
//! (`t_end=0.045s`, `t_c=10us`).

use crate::error::CompareError;
use crate::output::provenance;
use crate::params::groups::{self, material_fields, packing_fields, DemRole, EPS_ED, MU_BOUNDED};
use crate::params::{param, Access, Param, Range, Unit};
use crate::render::fig1::GreyScale;
use scene::packing::{PipePacking, MAX_WIDTH_D0, PHI0_MAX, PHI0_MIN};
use scene::{Material, RoughWall};
use serde::{Deserialize, Serialize};

/// The side walls of the pipe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WallKind {
    /// Flat walls (lines), the paper's (default).
    #[default]
    Flat,
    /// Rough walls: each side wall lined with a row of immobile wall disks
    /// (`scene::rough_wall`), taking the wall's material.
    Rough,
}

crate::params::keyword_enum!(WallKind { Flat => "flat", Rough => "rough" });

/// The event-driven engine's neighbour search (`ed::Neighbours`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Search {
    /// The engine's choice from the packing fraction (the default):
    /// neighbour lists for the dense pile.
    #[default]
    Auto,
    /// The cell list.
    Cells,
    /// Neighbour lists with the engine's default shell.
    Lists,
}

impl Search {
    /// The engine's setting.
    pub fn neighbours(self) -> ed::Neighbours {
        match self {
            Self::Auto => ed::Neighbours::Auto,
            Self::Cells => ed::Neighbours::CellList,
            Self::Lists => ed::Neighbours::List {
                shell: ed::Neighbours::DEFAULT_SHELL,
            },
        }
    }
}

/// How the pile is prepared before `t = 0` (`docs/pipe-fall.md`,
/// "Protocol").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Prep {
    /// The paper's: the geometric packing run elastic and frictionless on
    /// the bottom, `sqrt(<v^2>)` held at `v_rms`, until its stress profile
    /// is stationary (it then carries its weight). The default.
    #[default]
    Dynamic,
    /// The geometric packing as it is (every contact at `1 + 1e-9` of its
    /// distance, random velocities): it carries no weight.
    Geometric,
}

crate::params::keyword_enum!(Prep {
    Dynamic => "dynamic",
    Geometric => "geometric",
});

/// Which engine runs the pipe (`docs/pipe-fall.md`, "The pipe in the
/// DEM").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EngineKind {
    /// The event-driven hard-disk engine (the default).
    #[default]
    Ed,
    /// The soft-sphere reference (spring-dashpot contacts of duration
    /// `dem_t_c`).
    Dem,
    /// Both, into `OUT/ed` and `OUT/dem`, and their comparison into `OUT`.
    Both,
}

crate::params::keyword_enum!(EngineKind {
    Ed => "ed",
    Dem => "dem",
    Both => "both",
});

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

crate::params::keyword_enum!(Search {
    Auto => "auto",
    Cells => "cells",
    Lists => "lists",
});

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

/// Names the engine's queue kinds may have (the ones the engine knows are
/// offered).
const QUEUE_WORDS: [&str; 3] = ["binary_heap", "tournament", "calendar"];

/// A queue kind from its name (the engine's serde name).
pub fn parse_queue(word: &str) -> Option<ed::QueueKind> {
    toml::Value::String(word.to_string()).try_into().ok()
}

/// The name of a queue kind (the engine's serde name).
pub fn queue_name(q: ed::QueueKind) -> String {
    match toml::Value::try_from(q) {
        Ok(toml::Value::String(s)) => s,
        _ => format!("{q:?}"),
    }
}

const POSITIVE: Range = Range::left_open(0.0, f64::INFINITY);

/// The most slices a run's height profiles may have: the space-time
/// pictures draw a pixel row per slice at least, some 1 110 x 50 000
/// pixels at this bound (the paper's run has some 100 slices).
pub const MAX_SLICES: f64 = 5e4;

/// The most columns of the velocity profile and the crack detector (the
/// paper's run has 40).
pub const MAX_COLUMNS: f64 = 1e5;

/// The most values of one profile table (`packing.csv`, `stress.csv`):
/// samples times slices, some 200 MB of text (the paper's run has some
/// 1e4).
pub const MAX_TABLE_CELLS: f64 = 1e7;

/// The most pixels of a picture (Fig. 1): drawn supersampled 3 x 3, its
/// buffer holds 27 bytes a pixel, 2.7 GB at this bound (the paper's Fig. 1
/// has some 4.7e5 pixels).
pub const MAX_PIXELS: f64 = 1e8;

/// The `--set` key of `key`: itself, or, for a parameter's name in
/// `params.toml` (the key with its unit appended, `d0_mm`, `t_c_s`,
/// `v_rms_m_s`), the key it names. Unknown keys come back unchanged, for
/// the table to refuse.
pub fn set_key<'a>(table: &[Param<PipeFallParams>], key: &'a str) -> &'a str {
    if table.iter().any(|q| q.key == key) {
        return key;
    }
    for q in table {
        let suffix = match q.unit {
            Unit::Mm => "_mm",
            Unit::Ms => "_ms",
            Unit::S => "_s",
            Unit::MPerS => "_m_s",
            _ => continue,
        };
        if key.strip_suffix(suffix) == Some(q.key) {
            return &key[..q.key.len()];
        }
    }
    key
}

/// The `--set` key of the parameter `key` names: by its key, a former
/// spelling or its name in `params.toml` ([`set_key`]).
pub fn param_key(table: &[Param<PipeFallParams>], key: &str) -> Option<&'static str> {
    crate::params::lookup(table, set_key(table, key)).map(|q| q.key)
}

/// The `--set` table of the pipe-fall scenario.
pub fn table() -> Vec<Param<PipeFallParams>> {
    use Access::*;
    let p = param::<PipeFallParams>;
    [
        groups::packing(
            scene::packing::MAX_DISKS,
            "seed of the packing's random numbers",
            packing_fields!(PipeFallParams),
        ),
        groups::materials(
            EPS_ED,
            MU_BOUNDED,
            material_fields!(PipeFallParams: eps, mu, beta0),
            material_fields!(PipeFallParams: eps_w, mu_w, beta0_w),
        ),
        vec![
        p(
            "t_end",
            Unit::Ms,
            "end of the run",
            F64(|p| &mut p.t_end_ms, Range::left_open(0.0, 1e6)),
        ),
    ],
        vec![groups::ed_t_c(false, |p: &mut PipeFallParams| &mut p.t_c_s)
        .formerly(&["t_c", "t_c_s"])],
        vec![
        p(
            "sample",
            Unit::Ms,
            "interval between samples",
            F64(|p| &mut p.sample_ms, POSITIVE),
        ),
        p(
            "window",
            Unit::Ms,
            "activity window",
            F64(|p| &mut p.window_ms, POSITIVE),
        ),
        p(
            "grey",
            Unit::None,
            "grey interpolation of the Fig. 1 picture",
            Choice(
                |p, v| {
                    p.grey = v.parse()?;
                    Ok(())
                },
                vec!["log", "linear"],
            ),
        ),
        p(
            "px_per_mm",
            Unit::PxPerMm,
            "resolution of the Fig. 1 picture",
            F64(|p| &mut p.px_per_mm, Range::closed(1.0, 100.0)),
        ),
        p(
            "slice",
            Unit::Mm,
            "slice height of the packing-fraction profile",
            F64(|p| &mut p.slice_mm, POSITIVE),
        ),
        p(
            "column",
            Unit::Mm,
            "column width of the velocity profile and crack detector",
            F64(|p| &mut p.column_mm, POSITIVE),
        ),
        p(
            "crack_gap",
            Unit::Mm,
            "smallest clearance of a crack",
            F64(|p| &mut p.crack_gap_mm, POSITIVE),
        ),
        p(
            "crack_layers",
            Unit::None,
            "disk layers required above and below a crack",
            Count(|p| &mut p.crack_layers, 0, 1_000_000),
        ),
        p(
            "spin_tol",
            Unit::None,
            "neighbour tolerance of the spin correlation (relative)",
            F64(|p| &mut p.spin_tol, Range::closed(0.0, 1.0)),
        ),
        p(
            "queue",
            Unit::None,
            "event queue of the ED engine",
            Choice(
                |p, v| {
                    p.queue = parse_queue(v).ok_or_else(|| "a queue kind".to_string())?;
                    Ok(())
                },
                QUEUE_WORDS
                    .iter()
                    .copied()
                    .filter(|w| parse_queue(w).is_some())
                    .collect(),
            ),
        ),
        p(
            "search",
            Unit::None,
            "neighbour search of the ED engine: auto (lists for dense piles), cells, lists",
            Choice(
                |p, v| {
                    p.search = v.parse()?;
                    Ok(())
                },
                vec!["auto", "cells", "lists"],
            ),
        ),
        p(
            "wall",
            Unit::None,
            "side walls: flat, or rough (rows of immobile wall disks)",
            Choice(
                |p, v| {
                    p.wall = v.parse()?;
                    Ok(())
                },
                vec!["flat", "rough"],
            ),
        ),
        p(
            "wall_d",
            Unit::Mm,
            "mean diameter of the wall disks (rough walls)",
            F64(|p| &mut p.wall_d_mm, Range::closed(1e-3, 1e3)),
        ),
        p(
            "wall_spacing",
            Unit::Mm,
            "centre spacing of the wall disks along the wall (rough walls)",
            F64(|p| &mut p.wall_spacing_mm, Range::left_open(0.0, 1e5)),
        ),
        p(
            "wall_w0",
            Unit::Mm,
            "wall-disk diameters uniform in [wall_d - wall_w0, wall_d + wall_w0]",
            F64(|p| &mut p.wall_w0_mm, Range::closed(0.0, 1e3)),
        ),
        p(
            "wall_recess",
            Unit::Mm,
            "wall-disk centres this far behind the wall line (rough walls)",
            F64(|p| &mut p.wall_recess_mm, Range::closed(0.0, 1e3)),
        ),
        p(
            "wall_seed",
            Unit::None,
            "seed of the wall-disk diameters",
            Int(|p| &mut p.wall_seed, 0, crate::params::SEED_MAX),
        ),
        p(
            "phi0",
            Unit::None,
            "initial bulk packing fraction by vertical dilation (0: the relaxed pile)",
            F64(|p| &mut p.phi0, Range::closed(0.0, PHI0_MAX)),
        ),
        p(
            "prep",
            Unit::None,
            "preparation before t = 0: dynamic (elastic on the bottom until the stress is stationary) or geometric (the packing as built)",
            Choice(
                |p, v| {
                    p.prep = v.parse()?;
                    Ok(())
                },
                vec!["dynamic", "geometric"],
            ),
        ),
        p(
            "prep_window",
            Unit::Ms,
            "stationarity window of the dynamic preparation",
            F64(|p| &mut p.prep_window_ms, Range::closed(0.01, 1e4)),
        ),
        p(
            "prep_rescale",
            Unit::Ms,
            "velocity-rescaling interval of the dynamic preparation",
            F64(|p| &mut p.prep_rescale_ms, Range::closed(1e-3, 100.0)),
        ),
        p(
            "prep_max",
            Unit::Ms,
            "cap on the dynamic preparation's length",
            F64(|p| &mut p.prep_max_ms, Range::closed(0.01, 1e6)),
        ),
        p(
            "engine",
            Unit::None,
            "engine: ed (event-driven), dem (soft-sphere reference) or both (and their comparison)",
            Choice(
                |p, v| {
                    p.engine = v.parse()?;
                    Ok(())
                },
                vec!["ed", "dem", "both"],
            ),
        ),
    ],
        groups::dem_contact(DemRole::Piles, |p| &mut p.dem_t_c_s, |p| &mut p.dem_dt_fraction),
    ]
    .into_iter()
    .flatten()
    .collect()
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

    /// Checks what the `--set` ranges cannot: combinations.
    pub fn validate(&self) -> Result<(), CompareError> {
        let bad = |msg: String| Err(CompareError::Inconsistent(msg));
        if self.w0_mm >= 0.5 * self.d0_mm {
            return bad(format!(
                "w0 = {} mm must be below d0 / 2 = {} mm (diameters in [d0 - w0, d0 + w0] must stay positive and within a factor 3)",
                self.w0_mm,
                0.5 * self.d0_mm
            ));
        }
        if self.width_mm < self.d0_mm + self.w0_mm {
            return bad(format!(
                "width = {} mm must be at least the largest diameter d0 + w0 = {} mm",
                self.width_mm,
                self.d0_mm + self.w0_mm
            ));
        }
        if self.sample_ms > self.t_end_ms {
            return bad(format!(
                "sample = {} ms must not exceed t_end = {} ms",
                self.sample_ms, self.t_end_ms
            ));
        }
        if self.t_end_ms / self.sample_ms > 1e6 {
            return bad(format!(
                "t_end / sample = {} samples, expected at most 1e6",
                self.t_end_ms / self.sample_ms
            ));
        }
        if self.width_mm > MAX_WIDTH_D0 * self.d0_mm {
            return bad(format!(
                "width = {} mm must be at most {MAX_WIDTH_D0:e} d0 = {} mm (beyond, positions in the pipe cannot resolve the contact gap)",
                self.width_mm,
                MAX_WIDTH_D0 * self.d0_mm
            ));
        }
        self.check_sizes()?;
        if self.prep == Prep::Dynamic {
            if self.prep_window_ms < 10.0 * self.prep_rescale_ms {
                return bad(format!(
                    "prep_window = {} ms must be at least 10 prep_rescale = {} ms (a window's samples give its kinetic stress and its statistical error)",
                    self.prep_window_ms,
                    10.0 * self.prep_rescale_ms
                ));
            }
            let steps = self.prep_window_ms / self.prep_rescale_ms;
            if (steps - steps.round()).abs() > 1e-6 * steps {
                return bad(format!(
                    "prep_window = {} ms must be a whole number of prep_rescale = {} ms intervals",
                    self.prep_window_ms, self.prep_rescale_ms
                ));
            }
            if self.v_rms_m_s == 0.0 {
                return bad(
                    "prep = dynamic needs v_rms > 0 (the preparation holds sqrt(<v^2>) at v_rms); use prep = geometric for a pile at rest"
                        .into(),
                );
            }
            // A row holds floor(L / d0) disks (20 in the paper's 20.2 mm).
            let rows = self.n as f64 / (self.width_mm / self.d0_mm).floor().max(1.0);
            if rows < 5.0 {
                return bad(format!(
                    "prep = dynamic needs a pile of at least 5 rows (n = {} disks in rows of floor(width / d0) = {} make {rows:.2}), since the top 3 diameters are not counted and the rest must have slices to compare; use prep = geometric",
                    self.n,
                    (self.width_mm / self.d0_mm).floor().max(1.0)
                ));
            }
            if self.prep_max_ms < 3.0 * self.prep_window_ms {
                return bad(format!(
                    "prep_max = {} ms must be at least 3 prep_window = {} ms (stationarity is two agreeing comparisons of successive windows)",
                    self.prep_max_ms,
                    3.0 * self.prep_window_ms
                ));
            }
            if self.prep_max_ms / self.prep_rescale_ms > 1e7 {
                return bad(format!(
                    "prep_max / prep_rescale = {} rescalings, expected at most 1e7",
                    self.prep_max_ms / self.prep_rescale_ms
                ));
            }
        }
        if self.v_rms_m_s > 0.0 && self.n < 2 {
            return bad("v_rms > 0 needs n >= 2 (the net momentum is removed)".into());
        }
        if self.phi0 != 0.0 && self.phi0 < PHI0_MIN {
            return bad(format!(
                "phi0 = {} must be 0 (the relaxed pile) or in [{PHI0_MIN}, {PHI0_MAX}]",
                self.phi0
            ));
        }
        if self.wall == WallKind::Rough {
            if self.wall_w0_mm >= 0.5 * self.wall_d_mm {
                return bad(format!(
                    "wall_w0 = {} mm must be below wall_d / 2 = {} mm",
                    self.wall_w0_mm,
                    0.5 * self.wall_d_mm
                ));
            }
            let r_min = 0.5 * (self.wall_d_mm - self.wall_w0_mm);
            if self.wall_recess_mm >= r_min {
                return bad(format!(
                    "wall_recess = {} mm must be below the smallest wall-disk radius (wall_d - wall_w0) / 2 = {r_min} mm (every wall disk must stick out of the wall)",
                    self.wall_recess_mm
                ));
            }
            if self.wall_spacing_mm > 100.0 * self.wall_d_mm {
                return bad(format!(
                    "wall_spacing = {} mm must be at most 100 wall_d = {} mm",
                    self.wall_spacing_mm,
                    100.0 * self.wall_d_mm
                ));
            }
            let inset = self.wall_inset_mm();
            if self.width_mm < self.d0_mm + self.w0_mm + 2.0 * inset {
                return bad(format!(
                    "width = {} mm must be at least the largest diameter plus what the wall disks take, d0 + w0 + 2 (wall_d + wall_w0) / 2 - 2 wall_recess = {} mm",
                    self.width_mm,
                    self.d0_mm + self.w0_mm + 2.0 * inset
                ));
            }
        }
        Ok(())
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

    /// How far the pile may fall during the run, mm, as the height profiles
    /// frame it: `g t_end^2 / 2 + 3 v_rms t_end`.
    pub fn fall_mm(&self) -> f64 {
        let t = self.t_end_ms * 1e-3;
        (0.5 * 9.81 * t * t + 3.0 * self.v_rms_m_s * t) * 1e3
    }

    /// The sizes of the run's tables and pictures, from the parameters
    /// alone, against the bounds of docs/output-formats.md, "Bounds and
    /// round trips": refused before anything is built.
    fn check_sizes(&self) -> Result<(), CompareError> {
        let too_big = |keys: &[&str], what: String, limit: f64| {
            let given: Vec<String> = keys
                .iter()
                .map(|k| format!("{k} = {}", self.key_value(k)))
                .collect();
            let verb = if keys.len() == 1 { "gives" } else { "give" };
            Err(CompareError::Inconsistent(format!(
                "{} {verb} {what}, expected at most {limit:e}",
                given.join(" and ")
            )))
        };
        let height = self.pile_height_estimate_mm();
        // The height profiles span the fall and the pile, 2 d0 more at
        // each end (the frame of the run's slices).
        let span = height + self.fall_mm() + 4.0 * self.d0_mm;
        let slices = (span / self.slice_mm).ceil();
        if slices > MAX_SLICES {
            return too_big(
                &["slice"],
                format!(
                    "some {slices:.3e} slices over the {span:.1} mm of the pile's height and fall"
                ),
                MAX_SLICES,
            );
        }
        let columns = (self.width_mm / self.column_mm).round();
        if columns > MAX_COLUMNS {
            return too_big(
                &["column"],
                format!("{columns:.3e} columns across width = {} mm", self.width_mm),
                MAX_COLUMNS,
            );
        }
        // Samples: every `sample`, the five panel times and the end.
        let samples = (self.t_end_ms / self.sample_ms).floor() + 7.0;
        let cells = samples * slices;
        if cells > MAX_TABLE_CELLS {
            return too_big(
                &["sample", "slice"],
                format!(
                    "profile tables of {samples} samples x {slices} slices = {cells:.3e} values"
                ),
                MAX_TABLE_CELLS,
            );
        }
        // Fig. 1: five panels of the pipe's width side by side, as high as
        // the pile and its fall (at most to the outflow level 50 mm below
        // the bottom) and a diameter, with margins, labels and legend.
        let ppm = self.px_per_mm;
        let drop = self.fall_mm().min(50.0);
        let fig_w = (5.0 * self.width_mm * ppm).round() + 124.0;
        let fig_h = ((height + drop + 2.0 * (self.d0_mm + self.w0_mm)) * ppm).round() + 122.0;
        if fig_w * fig_h > MAX_PIXELS {
            return too_big(
                &["px_per_mm"],
                format!(
                    "a Fig. 1 picture of some {fig_w} x {fig_h} = {:.3e} pixels (width = {} mm, a pile some {height:.1} mm high)",
                    fig_w * fig_h,
                    self.width_mm
                ),
                MAX_PIXELS,
            );
        }
        Ok(())
    }

    /// The value of a size-setting key, as said in messages.
    fn key_value(&self, key: &str) -> String {
        match key {
            "slice" => format!("{} mm", self.slice_mm),
            "column" => format!("{} mm", self.column_mm),
            "sample" => format!("{} ms", self.sample_ms),
            _ => format!("{} px/mm", self.px_per_mm),
        }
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
mod tests {
    use super::*;
    use crate::params::{apply_all, split_assignment};

    #[test]
    fn defaults_are_the_papers_fig1_run() {
        let p = PipeFallParams::default();
        assert_eq!(
            (p.n, p.d0_mm, p.w0_mm, p.width_mm, p.v_rms_m_s),
            (1600, 1.0, 0.2, 20.2, 0.03)
        );
        assert_eq!(
            (p.eps, p.eps_w, p.mu, p.mu_w, p.beta0, p.beta0_w),
            (0.98, 0.99, 0.5, 10.0, 0.5, 0.5)
        );
        assert_eq!(p.t_end_ms, 45.0);
        let t = p.panel_times_ms();
        for (a, b) in t.iter().zip([5.0, 15.0, 25.0, 35.0, 45.0]) {
            assert!((a - b).abs() < 1e-12, "{t:?}");
        }
        p.validate().unwrap();
    }

    #[test]
    fn toml_round_trip() {
        let p = PipeFallParams {
            grey: GreyScale::Linear,
            queue: ed::QueueKind::BinaryHeap,
            seed: crate::params::SEED_MAX,
            ..PipeFallParams::default()
        };
        let text = p.to_toml().unwrap();
        assert!(text.contains("grey = \"linear\""), "{text}");
        assert_eq!(PipeFallParams::from_toml(&text).unwrap(), p);
        assert!(PipeFallParams::from_toml(&format!("{text}\nfoo = 1\n")).is_err());
    }

    #[test]
    fn every_key_sets_its_field() {
        let sets = [
            "n=10",
            "d0=2",
            "w0=0.1",
            "width=30",
            "v_rms=0.06",
            "seed=9",
            "eps=0.9",
            "eps_w=0.95",
            "mu=0.2",
            "mu_w=1",
            "beta0=-0.5",
            "beta0_w=0",
            "t_end=15",
            "t_c=1e-5",
            "sample=0.25",
            "window=2",
            "grey=linear",
            "px_per_mm=4",
            "slice=0.5",
            "column=1",
            "crack_gap=0.1",
            "crack_layers=3",
            "spin_tol=0.1",
            "queue=binary_heap",
            "wall=rough",
            "wall_d=1.2",
            "wall_spacing=0.9",
            "wall_w0=0.1",
            "wall_recess=0.05",
            "wall_seed=4",
            "phi0=0.7",
            "search=cells",
            "prep=geometric",
            "prep_window=20",
            "prep_rescale=0.5",
            "prep_max=100",
            "engine=dem",
            "dem_t_c=1e-6",
            "dem_dt_fraction=100",
        ];
        let table = table();
        assert_eq!(sets.len(), table.len(), "one example per key");
        let s: Vec<_> = sets.iter().map(|a| split_assignment(a).unwrap()).collect();
        let mut p = PipeFallParams::default();
        apply_all(&table, "pipe-fall", &mut p, &s).unwrap();
        let expect = PipeFallParams {
            n: 10,
            d0_mm: 2.0,
            w0_mm: 0.1,
            width_mm: 30.0,
            v_rms_m_s: 0.06,
            seed: 9,
            eps: 0.9,
            eps_w: 0.95,
            mu: 0.2,
            mu_w: 1.0,
            beta0: -0.5,
            beta0_w: 0.0,
            t_end_ms: 15.0,
            t_c_s: 1e-5,
            sample_ms: 0.25,
            window_ms: 2.0,
            grey: GreyScale::Linear,
            px_per_mm: 4.0,
            slice_mm: 0.5,
            column_mm: 1.0,
            crack_gap_mm: 0.1,
            crack_layers: 3,
            spin_tol: 0.1,
            queue: ed::QueueKind::BinaryHeap,
            wall: WallKind::Rough,
            wall_d_mm: 1.2,
            wall_spacing_mm: 0.9,
            wall_w0_mm: 0.1,
            wall_recess_mm: 0.05,
            wall_seed: 4,
            phi0: 0.7,
            search: Search::Cells,
            prep: Prep::Geometric,
            prep_window_ms: 20.0,
            prep_rescale_ms: 0.5,
            prep_max_ms: 100.0,
            engine: EngineKind::Dem,
            dem_t_c_s: 1e-6,
            dem_dt_fraction: 100.0,
        };
        assert_eq!(p, expect);
        p.validate().unwrap();
    }

    #[test]
    fn inconsistent_combinations_are_refused() {
        let bad = |f: fn(&mut PipeFallParams)| {
            let mut p = PipeFallParams::default();
            f(&mut p);
            let e = p.validate().unwrap_err();
            assert_eq!(e.exit_code(), 2);
            e.to_string()
        };
        assert!(bad(|p| p.w0_mm = 0.5).contains("w0 = 0.5 mm must be below d0 / 2"));
        assert!(bad(|p| p.width_mm = 1.0).contains("width = 1 mm must be at least"));
        assert!(
            bad(|p| p.sample_ms = 50.0).contains("sample = 50 ms must not exceed t_end = 45 ms")
        );
        assert_eq!(
            bad(|p| p.phi0 = 0.1),
            format!("inconsistent parameters: phi0 = 0.1 must be 0 (the relaxed pile) or in [{PHI0_MIN}, {PHI0_MAX}]")
        );
        let rough = |f: fn(&mut PipeFallParams)| {
            let mut p = PipeFallParams {
                wall: WallKind::Rough,
                ..PipeFallParams::default()
            };
            f(&mut p);
            let e = p.validate().unwrap_err();
            assert_eq!(e.exit_code(), 2);
            e.to_string()
        };
        assert!(rough(|p| p.wall_w0_mm = 0.5)
            .contains("wall_w0 = 0.5 mm must be below wall_d / 2 = 0.5 mm"));
        assert!(rough(|p| p.wall_recess_mm = 0.5)
            .contains("wall_recess = 0.5 mm must be below the smallest wall-disk radius"));
        assert!(rough(|p| p.wall_spacing_mm = 200.0)
            .contains("wall_spacing = 200 mm must be at most 100 wall_d = 100 mm"));
        assert!(rough(|p| p.width_mm = 2.0).contains(
            "width = 2 mm must be at least the largest diameter plus what the wall disks take"
        ));
        // Flat walls ignore the wall-disk keys.
        let mut p = PipeFallParams {
            wall_w0_mm: 0.5,
            ..PipeFallParams::default()
        };
        p.validate().unwrap();
        p.wall = WallKind::Rough;
        assert!(p.validate().is_err());
    }

    #[test]
    fn rough_walls_and_phi0_reach_the_packing() {
        let p = PipeFallParams {
            wall: WallKind::Rough,
            wall_d_mm: 1.2,
            wall_spacing_mm: 0.9,
            wall_w0_mm: 0.1,
            wall_recess_mm: 0.05,
            wall_seed: 4,
            phi0: 0.7,
            ..PipeFallParams::default()
        };
        let k = p.packing();
        assert_eq!(
            k.rough,
            Some(RoughWall {
                diameter_m: 1.2e-3,
                spacing_m: 0.9 * 1e-3,
                w_m: 0.1e-3,
                recess_m: 0.05e-3,
                seed: 4,
            })
        );
        assert_eq!(k.phi0, Some(0.7));
        // The defaults: flat walls, the relaxed pile.
        let d = PipeFallParams::default().packing();
        assert_eq!((d.rough, d.phi0), (None, None));
        // A params.toml written before the wall keys existed still reads,
        // with the defaults.
        let old = PipeFallParams::default().to_toml().unwrap();
        let old: String = old
            .lines()
            .filter(|l| {
                !l.starts_with("wall")
                    && !l.starts_with("phi0")
                    && !l.starts_with("prep")
                    && !l.starts_with("engine")
                    && !l.starts_with("dem_")
            })
            .map(|l| format!("{l}\n"))
            .collect();
        assert_eq!(
            PipeFallParams::from_toml(&old).unwrap(),
            PipeFallParams::default()
        );
        let text = p.to_toml().unwrap();
        assert!(text.contains("wall = \"rough\""), "{text}");
        assert_eq!(PipeFallParams::from_toml(&text).unwrap(), p);
    }
}
