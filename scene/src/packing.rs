//! Initial packings: the seed paper's pipe experiment, disks resting on a
//! bottom between two flat side walls (docs/model.md section 5).
//!
//! The paper starts from "a rather compact array" of `N = 1600` disks with
//! diameters uniform in `[d0 - w0, d0 + w0]`, volume fraction about 0.84,
//! "prepared without dissipation or friction, resting on a bottom", with
//! `sqrt(<v^2>) = 0.03 m/s`. It prepared it dynamically; this module builds
//! it geometrically and deterministically (the scene crate knows no engine):
//!
//! - **Polydisperse (`w0 > 0`)**, in three steps.
//!   1. *Lowest-stable-site deposition* (the Bennett / Visscher-Bolsterli
//!      family of sequential packings: C. H. Bennett, J. Appl. Phys. 43,
//!      2727 (1972); W. M. Visscher and M. Bolsterli, Nature 239, 504
//!      (1972)). Disks are placed one at a time, in the order their
//!      diameters were drawn, each at the lowest position (ties: smallest
//!      `x`) where it touches two supports (disks, a side wall or the
//!      floor), overlaps nothing, and is stable under gravity without
//!      friction: the upward vector lies in the cone of the two contact
//!      normals, `y_hat = l1 n1 + l2 n2` with `l1, l2 >= 0` (a floor contact
//!      alone is stable). Stable rest points can only be such two-contact
//!      points or the floor: along a single disk's contact circle the free
//!      side is outside it, so its lowest free point hangs underneath.
//!      Candidate sites are the intersections of the contact circles
//!      `|p - p_a| = (a_a + r)(1 + CONTACT_GAP)` of pairs of disks, and of a
//!      contact circle with the lines `x = r`, `x = L - r`, `y = r`. Only
//!      "active" disks are searched: those with free room left on their
//!      contact circle for the smallest disk still to come (a disk whose
//!      circle is covered by the blocked arcs of its neighbours and the
//!      walls never becomes free again). A hash grid of cell `2 a_max`
//!      finds neighbours, so a placement costs O(surface). This reaches a
//!      packing fraction of about 0.81 in the bulk: each disk is stable on
//!      its own supports, but the pile as a whole is not in frictionless
//!      equilibrium.
//!   2. *Frictionless relaxation*: soft disks (repulsion `k delta`, `k`
//!      proportional to the weight of the pile, [`SETTLE_STIFFNESS`]) brought to rest under gravity by FIRE
//!      (Bitzek et al., PRL 97, 170201 (2006)), so the pile rearranges and
//!      compacts as a frictionless pile resting on a bottom would; then
//!      unloaded (gravity off) by FIRE until the overlaps, which carried the
//!      weight, are below [`UNLOAD_OVERLAP`].
//!   3. *Lift and drop*: disks in order of height are lifted straight up
//!      clear of the ones below, which removes the last overlaps exactly (a
//!      few tens of micrometres at most for the default pile), then, again
//!      in order of height, dropped straight down onto the floor or the
//!      first disk below, which closes the small gaps left by disks that
//!      sprang off their contacts during unloading: every disk rests on
//!      something.
//! - **Monodisperse (`w0 = 0`): the triangular lattice**, rows of touching
//!   disks bottom-up from the left, odd rows offset by half a spacing, row
//!   height `sqrt(3)/2` spacing. With `L = 20.2 d0` the even rows hold 20
//!   disks and the odd rows 19 (20 offset by `d0/2` would need `20.5 d0`).
//!
//! **Rough walls** ([`PipePacking::rough`], `crate::rough_wall`; the
//! paper's open problem, docs/model.md section 3): both side walls are lined
//! with rows of immobile wall disks from the outflow level to the top of
//! the domain ([`wall_rows`]). They are fixed obstacles in every step: a
//! support in the deposition (active once the pile is within reach of it),
//! a repelling fixed disk in the relaxation (whose unloading then works on
//! contacts inflated by `2 UNLOAD_OVERLAP`, so what it leaves are gaps), an
//! obstacle that the lift projects disks out of (nearest free place along
//! the lines of centres) and that the drop stops on. The monodisperse pile
//! is the triangular lattice between the rows' tips (equal disks defeat the
//! deposition's bookkeeping of free room).
//!
//! **Initial packing fraction** ([`PipePacking::phi0`]): the relaxed pile
//! is dilated vertically, `y -> f y` about the floor, which moves no two
//! disks closer (`dx^2 + f^2 dy^2 >= dx^2 + dy^2`); `f` is found by
//! bisection until the bulk fraction is within [`PHI0_TOL`] of the target.
//! Against rough walls the overlaps with wall disks the dilation makes are
//! pushed apart by the soft unloading and the lift. Targets above the
//! relaxed fraction are refused.
//!
//! No two disks come closer than `(a_i + a_j)(1 + CONTACT_GAP)` (touching
//! disks sit at exactly that distance), so round-off can never make two of
//! them overlap; a disk touching a wall has its centre at exactly `a` from
//! the line.
//!
//! Velocities (docs/model.md section 5): a random direction per disk with unit
//! speed, minus the mass-weighted mean (zero total momentum), times the one
//! factor that makes the number-averaged `sqrt(<v^2>)` equal `v_rms`. Spins
//! are zero. Everything comes from one `Pcg64` seeded with the `u64` seed:
//! first `n` diameters, then `n` directions.
//!
//! Packing fractions: the area of the disks inside a horizontal band of the
//! pipe (each disk clipped exactly by the band's lines, circular segments)
//! over the band's area `L (y1 - y0)`. The *bulk* band runs from
//! [`BULK_BOTTOM_MARGIN_D0`] `d0` above the bottom to [`BULK_TOP_MARGIN_D0`]
//! `d0` below the top of the pile (the highest point of any disk); the
//! *whole* pile is the band from the bottom to that top.

use crate::error::validate_material;
use crate::rough_wall::RoughWall;
use crate::{Disk, Material, Rect, Scene, SceneError, Vec2, Wall, WallDisk, GLASS_DENSITY};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// The bulk band starts this many `d0` above the bottom (it leaves out the
/// first layers, ordered by the flat floor).
pub const BULK_BOTTOM_MARGIN_D0: f64 = 2.0;

/// The bulk band ends this many `d0` below the top of the pile (it leaves out
/// the loose, partly filled top layers).
pub const BULK_TOP_MARGIN_D0: f64 = 3.0;

/// Relative gap between disks in contact: centres sit at
/// `(a_i + a_j)(1 + CONTACT_GAP)`. About a picometre for millimetre disks:
/// nothing a simulation can notice, but far above round-off (1e-16), so no
/// pair overlaps even by a rounding error.
pub const CONTACT_GAP: f64 = 1e-9;

/// The largest number of disks a packing accepts. The relaxation costs about
/// N^2 (steps grow with the height of the pile): 1600 disks take a few tenths
/// of a second, 10 000 about 20 s, this many over a minute.
pub const MAX_DISKS: usize = 20_000;

/// The largest pipe width in units of `d0` (beyond it positions in the pipe
/// lose the precision that resolves `CONTACT_GAP`).
pub const MAX_WIDTH_D0: f64 = 1e6;

/// The smallest target bulk packing fraction `phi0` accepted: a dilation
/// to it moves layers apart by up to 1.8 times their relaxed distance.
pub const PHI0_MIN: f64 = 0.3;

/// The largest target bulk packing fraction `phi0` accepted (the relaxed
/// piles lie below it; each pile refuses a target above its own fraction).
pub const PHI0_MAX: f64 = 0.91;

/// A dilated pile's bulk packing fraction lies within this of `phi0`.
pub const PHI0_TOL: f64 = 5e-4;

/// Relative tolerance of the construction's own overlap and stability tests.
/// Far below [`CONTACT_GAP`], so a site accepted with it still has a gap.
const TOL: f64 = 1e-12;

/// The parameters of the pipe packing. Default: the seed paper's Fig. 1 set
/// (docs/model.md section 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PipePacking {
    /// Number of disks, `1 ..= MAX_DISKS` (at least 2 when `v_rms_m_s > 0`).
    /// Default 1600.
    pub n: usize,
    /// Mean diameter `d0`, m, positive. Default 1e-3 (1 mm).
    pub d0_m: f64,
    /// Half-width `w0` of the diameter distribution, m: diameters are uniform
    /// in `[d0 - w0, d0 + w0]`; `0 <= w0 < d0 / 2`; 0 gives the monodisperse
    /// triangular lattice. Default 2e-4 (0.2 mm).
    pub w0_m: f64,
    /// Pipe width `L`, m, at least the largest diameter `d0 + w0` and at most
    /// `1e6 d0`. Default 20.2e-3 (20.2 mm).
    pub width_m: f64,
    /// Initial `sqrt(<v^2>)` (number average over disks), m/s, `>= 0`.
    /// Default 0.03.
    pub v_rms_m_s: f64,
    /// Seed of the `Pcg64` generator that draws diameters and velocity
    /// directions. Default 1.
    pub seed: u64,
    /// Material density, kg/m^3, positive; masses are those of cylinders of
    /// unit length, `rho pi a^2` (kg/m). Default 2500 (glass).
    pub density_kg_m3: f64,
    /// Disk-disk material. Default the Fig. 1 values `eps = 0.98`,
    /// `mu = 0.5`, `beta0 = 0.5`.
    pub disk_material: Material,
    /// Material of the two side walls. Default the Fig. 1 values
    /// `eps_w = 0.99`, `mu_w = 10`, `beta0_w = 0.5`.
    pub wall_material: Material,
    /// Material of the bottom (removed when the fall starts). Default the
    /// side walls' Fig. 1 values.
    pub bottom_material: Material,
    /// How far below the bottom the outflow level lies, m, positive: disks
    /// whose centre falls below `-outflow_depth_m` leave the simulation.
    /// Default 0.05 (50 mm): a free fall from rest takes 0.1 s to get there,
    /// twice the paper's 45 ms run, so no disk leaves during it.
    pub outflow_depth_m: f64,
    /// Room above the top of the pile in the scene's domain, m, `>= 0`.
    /// Default 0.01 (10 mm).
    pub headroom_m: f64,
    /// Rough side walls: each side wall lined with a row of wall disks from
    /// the outflow level to the top of the domain (`crate::rough_wall`),
    /// which the deposition and the relaxation treat as fixed obstacles.
    /// Default `None` (flat walls).
    pub rough: Option<RoughWall>,
    /// Target bulk packing fraction, reached by a uniform vertical dilation
    /// of the relaxed pile (module docs), in `[PHI0_MIN, 0.91]` and at most
    /// the relaxed pile's own. Default `None` (the relaxed pile).
    pub phi0: Option<f64>,
}

impl Default for PipePacking {
    fn default() -> Self {
        Self {
            n: 1600,
            d0_m: 1e-3,
            w0_m: 0.2e-3,
            width_m: 20.2e-3,
            v_rms_m_s: 0.03,
            seed: 1,
            density_kg_m3: GLASS_DENSITY,
            disk_material: Material::default(),
            wall_material: Material::FIG1_WALL,
            bottom_material: Material::FIG1_WALL,
            outflow_depth_m: 0.05,
            headroom_m: 0.01,
            rough: None,
            phi0: None,
        }
    }
}

/// What is wrong with a [`PipePacking`], or (never expected) with what it
/// produced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PackingError {
    /// A parameter out of its range.
    #[error("packing parameter {key} = {value} is out of range, expected {expected}")]
    Param {
        /// The parameter's field name, e.g. "w0_m".
        key: &'static str,
        /// The value found.
        value: String,
        /// The allowed range.
        expected: String,
    },
    /// A material parameter out of its range.
    #[error("{source}")]
    Material {
        /// The field holding the material, e.g. "wall_material".
        key: &'static str,
        /// The range violation, naming the field and the parameter.
        source: SceneError,
    },
    /// The random directions left nothing once the net momentum was removed.
    #[error("the {n} random velocities are all equal, so removing the net momentum leaves no motion to scale to v_rms_m_s = {v_rms}; expected a seed that draws different directions")]
    NoMotion {
        /// Number of disks.
        n: usize,
        /// The requested `sqrt(<v^2>)`, m/s.
        v_rms: f64,
    },
    /// No stable site was found for a disk: a bug in this module.
    #[error("the packing generator found no stable site for disk {disk}; expected one always (a disk dropped from above lands on one), this is a bug")]
    NoSite {
        /// Index of the disk being placed.
        disk: usize,
    },
    /// The target packing fraction is above what the relaxed pile has.
    #[error("phi0 = {phi0} is above the bulk packing fraction {relaxed:.4} of the relaxed pile; expected phi0 <= {relaxed:.4} (the initial packing fraction is set by dilating the relaxed pile, which can only lower it)")]
    Phi0TooDense {
        /// The requested bulk packing fraction.
        phi0: f64,
        /// The relaxed pile's bulk packing fraction.
        relaxed: f64,
    },
    /// The dilation did not reach the target packing fraction.
    #[error("phi0 = {phi0} was not reached: the dilated pile's bulk packing fraction is {reached:.5} after {iterations} adjustments, expected it within {tol} of phi0 (the pile may be too low for a bulk band)")]
    Phi0Unreached {
        /// The requested bulk packing fraction.
        phi0: f64,
        /// The closest fraction reached (NaN without a bulk band).
        reached: f64,
        /// Adjustments of the dilation factor made.
        iterations: usize,
        /// The tolerance, [`PHI0_TOL`].
        tol: f64,
    },
    /// The final clearing of overlaps did not settle: a bug in this module.
    #[error("the packing generator could not clear the overlaps of disk {disk} in {passes} passes; expected a few, this is a bug")]
    Stuck {
        /// Index of the disk.
        disk: usize,
        /// Passes made.
        passes: usize,
    },
    /// The generator produced something invalid: a bug in this module.
    #[error("the packing generator produced an invalid scene ({0}); expected a valid one, this is a bug")]
    Scene(#[from] SceneError),
}

/// A pipe packing and its packing fractions.
#[derive(Debug, Clone)]
pub struct Packing {
    /// The scene: disks, the side walls `left` (x = 0) and `right` (x = L),
    /// the `bottom` (y = 0, role `Bottom`), gravity `(0, -9.81)`, the outflow
    /// level `-outflow_depth_m`, the domain `[0, L] x [-outflow_depth_m,
    /// top + headroom_m]`.
    pub scene: Scene,
    /// The top of the pile: the highest point of any disk, m.
    pub top_m: f64,
    /// The bulk band `(y0, y1)`, m: `BULK_BOTTOM_MARGIN_D0 d0` above the
    /// bottom to `BULK_TOP_MARGIN_D0 d0` below the top; `None` when the pile
    /// is too low to have one.
    pub bulk_band_m: Option<(f64, f64)>,
    /// Packing fraction in the bulk band; `None` without a bulk band.
    pub bulk_fraction: Option<f64>,
    /// Packing fraction of the whole pile: disk area over `L top_m`.
    pub whole_fraction: f64,
    /// What the frictionless relaxation did (deposited packings only;
    /// `None` for the monodisperse lattice).
    pub relaxation: Option<Relaxation>,
    /// The bulk packing fraction before the dilation to `phi0` (`None`
    /// without a `phi0` or without a bulk band).
    pub relaxed_bulk_fraction: Option<f64>,
    /// The vertical dilation factor applied for `phi0` (`None` without one).
    pub dilation: Option<f64>,
}

fn param(key: &'static str, value: impl ToString, expected: impl Into<String>) -> PackingError {
    PackingError::Param {
        key,
        value: value.to_string(),
        expected: expected.into(),
    }
}

impl PipePacking {
    /// Checks every parameter and returns the first one out of range, naming
    /// the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), PackingError> {
        if self.n == 0 || self.n > MAX_DISKS {
            return Err(param("n", self.n, format!("1 <= n <= {MAX_DISKS}")));
        }
        if !(self.d0_m.is_finite() && self.d0_m > 0.0) {
            return Err(param("d0_m", self.d0_m, "a finite d0_m > 0"));
        }
        if !(self.w0_m.is_finite() && self.w0_m >= 0.0 && self.w0_m < 0.5 * self.d0_m) {
            return Err(param(
                "w0_m",
                self.w0_m,
                format!("0 <= w0_m < d0_m / 2 = {}", 0.5 * self.d0_m),
            ));
        }
        let d_max = self.d0_m + self.w0_m;
        if !(self.width_m.is_finite() && self.width_m >= d_max) {
            return Err(param(
                "width_m",
                self.width_m,
                format!("width_m >= d0_m + w0_m = {d_max} (the largest diameter)"),
            ));
        }
        if self.width_m > MAX_WIDTH_D0 * self.d0_m {
            return Err(param(
                "width_m",
                self.width_m,
                format!(
                    "width_m <= {MAX_WIDTH_D0:e} d0_m = {}",
                    MAX_WIDTH_D0 * self.d0_m
                ),
            ));
        }
        if !(self.v_rms_m_s.is_finite() && self.v_rms_m_s >= 0.0) {
            return Err(param(
                "v_rms_m_s",
                self.v_rms_m_s,
                "a finite v_rms_m_s >= 0",
            ));
        }
        if self.v_rms_m_s > 0.0 && self.n < 2 {
            return Err(param(
                "n",
                self.n,
                "n >= 2 when v_rms_m_s > 0 (one disk cannot move with zero total momentum)",
            ));
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 > 0.0) {
            return Err(param(
                "density_kg_m3",
                self.density_kg_m3,
                "a finite density_kg_m3 > 0",
            ));
        }
        if !(self.outflow_depth_m.is_finite() && self.outflow_depth_m > 0.0) {
            return Err(param(
                "outflow_depth_m",
                self.outflow_depth_m,
                "a finite outflow_depth_m > 0",
            ));
        }
        if !(self.headroom_m.is_finite() && self.headroom_m >= 0.0) {
            return Err(param(
                "headroom_m",
                self.headroom_m,
                "a finite headroom_m >= 0",
            ));
        }
        if let Some(r) = &self.rough {
            r.validate()?;
        }
        if let Some(phi0) = self.phi0 {
            if !(phi0.is_finite() && (PHI0_MIN..=PHI0_MAX).contains(&phi0)) {
                return Err(param(
                    "phi0",
                    phi0,
                    format!("{PHI0_MIN} <= phi0 <= {PHI0_MAX}"),
                ));
            }
        }
        for (key, m) in [
            ("disk_material", &self.disk_material),
            ("wall_material", &self.wall_material),
            ("bottom_material", &self.bottom_material),
        ] {
            validate_material(&|| format!("packing parameter {key}"), m)
                .map_err(|source| PackingError::Material { key, source })?;
        }
        Ok(())
    }
}

/// Builds the pipe packing of `p`: validated parameters in, a valid scene and
/// its packing fractions out. Deterministic: the same parameters give the
/// same bits.
pub fn pipe_packing(p: &PipePacking) -> Result<Packing, PackingError> {
    p.validate()?;
    let mut rng = Pcg64::seed_from_u64(p.seed);
    let radii: Vec<f64> = (0..p.n)
        .map(|_| 0.5 * (p.d0_m - p.w0_m + 2.0 * p.w0_m * rng.random::<f64>()))
        .collect();
    let (left, right) = side_walls(p);
    let rows = |y_end: f64| wall_rows(p, y_end);
    let mut relaxation = None;
    let mut positions = if p.w0_m == 0.0 {
        // Against rough walls the lattice fills the pipe between the inner
        // edges of the rows (the largest wall disk's reach into the pipe),
        // so its edge disks touch the rows' tips at most.
        let inset = p
            .rough
            .as_ref()
            .map_or(0.0, |r| r.max_radius() - r.recess_m);
        if 2.0 * inset + p.d0_m > p.width_m {
            return Err(param(
                "width_m",
                p.width_m,
                format!(
                    "width_m >= d0_m + 2 (largest wall-disk radius - recess) = {} for a monodisperse pile between rough walls",
                    2.0 * inset + p.d0_m
                ),
            ));
        }
        triangular(p.n, p.d0_m, p.width_m - 2.0 * inset)
            .into_iter()
            .map(|q| q + Vec2::new(inset, 0.0))
            .collect()
    } else {
        // Rows up to an estimate of the pile's height (area over width at a
        // packing fraction of 0.7, plus a margin), doubled until the
        // deposit stays below them with room to spare: the deposition must
        // see every wall disk a disk on top of the pile can reach.
        let a_max = radii.iter().copied().fold(0.0, f64::max);
        let r_w = p.rough.as_ref().map_or(0.0, |r| r.max_radius());
        let area: f64 = radii.iter().map(|a| PI * a * a).sum();
        let reach = 2.0 * (a_max + r_w) * (1.0 + CONTACT_GAP) + 2.0 * a_max;
        let mut height = area / (0.7 * p.width_m) + 4.0 * a_max + reach;
        let (pos, fixed) = loop {
            let fixed: Vec<WallDisk> = rows(height)?
                .into_iter()
                .filter(|w| w.pos.y + w.radius() > -2.0 * a_max)
                .collect();
            let pos = deposit(&radii, p.width_m, &fixed)?;
            let top = pos
                .iter()
                .zip(&radii)
                .map(|(q, a)| q.y + a)
                .fold(0.0, f64::max);
            if p.rough.is_none() || top + reach <= height {
                break (pos, fixed);
            }
            height *= 2.0;
        };
        let mut pos = pos;
        relaxation = Some(settle(&radii, &mut pos, p.width_m, p.d0_m, &fixed)?);
        pos
    };

    let disks_at = |positions: &[Vec2]| -> Vec<Disk> {
        positions
            .iter()
            .zip(&radii)
            .map(|(&pos, &a)| Disk::with_density(pos, a, p.density_kg_m3))
            .collect()
    };
    let bands = |disks: &[Disk]| {
        let top_m = disks
            .iter()
            .map(|d| d.pos.y + d.radius())
            .fold(0.0, f64::max);
        let (y0, y1) = (
            BULK_BOTTOM_MARGIN_D0 * p.d0_m,
            top_m - BULK_TOP_MARGIN_D0 * p.d0_m,
        );
        let band = (y1 > y0).then_some((y0, y1));
        let bulk = band.map(|(y0, y1)| band_fraction(disks, p.width_m, y0, y1));
        (top_m, band, bulk)
    };

    let (mut relaxed_bulk_fraction, mut dilation) = (None, None);
    if let Some(phi0) = p.phi0 {
        let (_, _, relaxed) = bands(&disks_at(&positions));
        let relaxed = relaxed.ok_or(PackingError::Phi0Unreached {
            phi0,
            reached: f64::NAN,
            iterations: 0,
            tol: PHI0_TOL,
        })?;
        if phi0 > relaxed {
            return Err(PackingError::Phi0TooDense { phi0, relaxed });
        }
        let top = bands(&disks_at(&positions)).0 + 2.0 * p.d0_m;
        let fixed = rows(1.2 * top * relaxed / PHI0_MIN + 4.0 * p.d0_m)?;
        let (out, factor, reached) = dilate(&radii, &positions, p, &fixed, phi0, relaxed, |q| {
            bands(&disks_at(q)).2
        })?;
        positions = out;
        relaxed_bulk_fraction = Some(relaxed);
        dilation = Some(factor);
        debug_assert!((reached - phi0).abs() <= PHI0_TOL);
    }

    let mut disks = disks_at(&positions);
    set_velocities(&mut disks, p.v_rms_m_s, &mut rng)?;
    let (top_m, bulk_band_m, bulk_fraction) = bands(&disks);
    let whole_fraction = band_fraction(&disks, p.width_m, 0.0, top_m);

    let domain = Rect::new(
        Vec2::new(0.0, -p.outflow_depth_m),
        Vec2::new(p.width_m, top_m + p.headroom_m),
    );
    let mut scene = Scene::new(domain);
    scene.material = p.disk_material;
    scene.outflow_y = Some(-p.outflow_depth_m);
    scene.add_wall(left);
    scene.add_wall(right);
    scene.add_wall(Wall::floor("bottom", 0.0, p.bottom_material));
    scene.wall_disks = rows(top_m + p.headroom_m)?;
    scene.disks = disks;
    scene.validate()?;

    Ok(Packing {
        scene,
        top_m,
        bulk_band_m,
        bulk_fraction,
        whole_fraction,
        relaxation,
        relaxed_bulk_fraction,
        dilation,
    })
}

/// The side walls of the pipe of `p`: `left` at `x = 0` (wall 0) and
/// `right` at `x = L` (wall 1), with the wall material.
fn side_walls(p: &PipePacking) -> (Wall, Wall) {
    (
        Wall::vertical("left", 0.0, true, p.wall_material),
        Wall::vertical("right", p.width_m, false, p.wall_material),
    )
}

/// The wall disks of the rough walls of `p` (none for flat walls): the rows
/// along the left (wall 0) and the right (wall 1) wall, from the outflow
/// level `-outflow_depth_m` up to the first centre at or above `y_end`
/// (m). The scene of [`pipe_packing`] holds exactly these rows up to the top
/// of its domain; a row built to another height starts with the same disks
/// (`crate::rough_wall`), so a figure can redraw them from the parameters.
pub fn wall_rows(p: &PipePacking, y_end: f64) -> Result<Vec<WallDisk>, PackingError> {
    let mut out = Vec::new();
    if let Some(r) = &p.rough {
        let (left, right) = side_walls(p);
        let y_start = -p.outflow_depth_m;
        out.extend(r.row(&left, 0, y_start, y_end.max(y_start))?);
        out.extend(r.row(&right, 1, y_start, y_end.max(y_start))?);
    }
    Ok(out)
}

/// The most adjustments of the dilation factor [`dilate`] makes.
const DILATE_MAX_ITER: usize = 50;

/// Dilates the relaxed pile `relaxed_pos` vertically, `y -> f y` about the
/// floor, to the bulk packing fraction `phi0` (measured by `bulk`): a
/// uniform vertical dilation moves no two disks closer
/// (`dx^2 + f^2 dy^2 >= dx^2 + dy^2` for `f >= 1`) and none across a flat
/// wall, so it only opens contacts; against rough walls it moves disks
/// along the immobile wall disks, and the overlaps with wall disks it makes
/// (up to a seventh of a contact for a disk lifted out of its pocket) are
/// pushed apart by [`push_apart`] (soft repulsion without gravity, then the
/// lift), which spreads them over the gaps the dilation opened. (Clearing
/// them with the lift alone shifts whole columns and makes `phi(f)` jump
/// by more than the tolerance.) The factor is found by bisection on
/// `phi(f) - phi0` over `[1, f_hi]`, `f_hi` starting at
/// `phi_relaxed / phi0` and doubled until `phi(f_hi) < phi0`, until the
/// fraction is within [`PHI0_TOL`]. Returns the positions, the factor and
/// the fraction reached.
fn dilate(
    radii: &[f64],
    relaxed_pos: &[Vec2],
    p: &PipePacking,
    fixed: &[WallDisk],
    phi0: f64,
    relaxed: f64,
    bulk: impl Fn(&[Vec2]) -> Option<f64>,
) -> Result<(Vec<Vec2>, f64, f64), PackingError> {
    let unreached = |reached: f64, iterations: usize| PackingError::Phi0Unreached {
        phi0,
        reached,
        iterations,
        tol: PHI0_TOL,
    };
    let at = |f: f64| -> Result<(Vec<Vec2>, f64), PackingError> {
        let mut q: Vec<Vec2> = relaxed_pos
            .iter()
            .map(|x| Vec2::new(x.x, f * x.y))
            .collect();
        if !fixed.is_empty() {
            push_apart(radii, &mut q, p.width_m, p.d0_m, fixed)?;
        }
        let phi = bulk(&q).ok_or_else(|| unreached(f64::NAN, 0))?;
        Ok((q, phi))
    };
    let (mut lo, mut hi) = (1.0, relaxed / phi0);
    let mut best = f64::NAN;
    for it in 0..DILATE_MAX_ITER {
        let f = if it == 0 { hi } else { 0.5 * (lo + hi) };
        let (q, phi) = at(f)?;
        if best.is_nan() || (phi - phi0).abs() < (best - phi0).abs() {
            best = phi;
        }
        if (phi - phi0).abs() <= PHI0_TOL {
            return Ok((q, f, phi));
        }
        if phi > phi0 {
            lo = f;
            if it == 0 || lo >= hi {
                hi = 2.0 * f;
            }
        } else {
            hi = f;
        }
    }
    Err(unreached(best, DILATE_MAX_ITER))
}

/// Packing fraction of the horizontal band `y0 <= y <= y1` of a pipe of
/// width `width` (m): the area of the disks inside the band, each clipped
/// exactly by the two lines, over `width (y1 - y0)`. `y1 > y0` expected; an
/// empty band gives NaN.
pub fn band_fraction(disks: &[Disk], width: f64, y0: f64, y1: f64) -> f64 {
    let area: f64 = disks
        .iter()
        .map(|d| {
            let (a, bottom) = (d.radius(), d.pos.y - d.radius());
            cap_area(a, y1 - bottom) - cap_area(a, y0 - bottom)
        })
        .sum();
    area / (width * (y1 - y0))
}

/// Area of the part of a disk of radius `a` below a horizontal chord at
/// height `h` above the disk's lowest point (a circular segment):
/// `a^2 acos((a - h)/a) - (a - h) sqrt(2 a h - h^2)`, `h` clamped to `[0, 2a]`.
fn cap_area(a: f64, h: f64) -> f64 {
    let u = a - h.clamp(0.0, 2.0 * a);
    a * a * (u / a).clamp(-1.0, 1.0).acos() - u * (a * a - u * u).max(0.0).sqrt()
}

/// Random unit directions, minus the mass-weighted mean, scaled to the
/// number-averaged `sqrt(<v^2>) = v_rms`.
fn set_velocities(disks: &mut [Disk], v_rms: f64, rng: &mut Pcg64) -> Result<(), PackingError> {
    let dirs: Vec<Vec2> = disks
        .iter()
        .map(|_| Vec2::from_angle(TAU * rng.random::<f64>()))
        .collect();
    if v_rms == 0.0 {
        return Ok(());
    }
    let mass: f64 = disks.iter().map(|d| d.mass).sum();
    let mean = disks
        .iter()
        .zip(&dirs)
        .fold(Vec2::ZERO, |acc, (d, &u)| acc + d.mass * u)
        / mass;
    let rel: Vec<Vec2> = dirs.iter().map(|&u| u - mean).collect();
    let ms = rel.iter().map(|v| v.length_squared()).sum::<f64>() / disks.len() as f64;
    if ms.is_nan() || ms <= 0.0 {
        return Err(PackingError::NoMotion {
            n: disks.len(),
            v_rms,
        });
    }
    let scale = v_rms / ms.sqrt();
    for (d, v) in disks.iter_mut().zip(rel) {
        d.vel = scale * v;
    }
    Ok(())
}

/// The monodisperse triangular lattice: rows of touching disks of diameter
/// `d` (centre spacing `s = d (1 + CONTACT_GAP)`), filled bottom-up from the
/// left wall; odd rows offset by `s/2`, rows `s sqrt(3)/2` apart. A pipe
/// narrower than `1.5 d` holds no offset row: the disks then stack in one
/// column, `s` apart.
fn triangular(n: usize, d: f64, width: f64) -> Vec<Vec2> {
    let s = d * (1.0 + CONTACT_GAP);
    let a = 0.5 * d;
    // Centres a + k s <= width - a (disks touch the left wall exactly).
    let per_row = |offset: f64| -> usize {
        let room = width - d - offset;
        if room < 0.0 {
            0
        } else {
            (room / s).floor() as usize + 1
        }
    };
    let (even, odd) = (per_row(0.0), per_row(0.5 * s));
    let (odd, offset, dy) = if odd == 0 {
        (even, 0.0, s)
    } else {
        (odd, 0.5 * s, 0.5 * 3f64.sqrt() * s)
    };
    let mut out = Vec::with_capacity(n);
    let mut row = 0usize;
    while out.len() < n {
        let (count, x0) = if row.is_multiple_of(2) {
            (even, a)
        } else {
            (odd, a + offset)
        };
        let y = a + row as f64 * dy;
        for k in 0..count.min(n - out.len()) {
            out.push(Vec2::new(x0 + k as f64 * s, y));
        }
        row += 1;
    }
    out
}

/// What a candidate site rests on.
#[derive(Debug, Clone, Copy)]
enum Support {
    Disk(usize),
    Left,
    Right,
    Floor,
}

/// A hash grid of square cells over the placed disks; only looked up, never
/// iterated, so hash order cannot leak into the result.
struct Grid {
    cell: f64,
    cells: HashMap<(i64, i64), Vec<usize>>,
}

impl Grid {
    fn key(&self, p: Vec2) -> (i64, i64) {
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    fn insert(&mut self, k: usize, p: Vec2) {
        let key = self.key(p);
        self.cells.entry(key).or_default().push(k);
    }

    /// The disks in the `(2 reach + 1)^2` cells around `p`, in a fixed order.
    fn near(&self, p: Vec2, reach: i64, out: &mut Vec<usize>) {
        out.clear();
        let (cx, cy) = self.key(p);
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                if let Some(m) = self.cells.get(&(cx + dx, cy + dy)) {
                    out.extend_from_slice(m);
                }
            }
        }
    }
}

/// The state of a lowest-stable-site deposition.
struct Deposit<'a> {
    radii: &'a [f64],
    width: f64,
    /// `1 + CONTACT_GAP`.
    g: f64,
    pos: Vec<Vec2>,
    grid: Grid,
    /// Placed disks that still have free room on their contact circle.
    active: Vec<usize>,
    is_active: Vec<bool>,
    scratch: Vec<usize>,
}

/// Lowest-stable-site deposition of disks of radii `radii` (placed in that
/// order) into a pipe of width `width` above a floor at `y = 0`, around the
/// immobile disks `fixed` (the wall disks of rough walls; none for flat
/// walls). The fixed disks are placed first (indices `0..m` of the
/// deposition, the moving disks follow) and serve as supports like any
/// other; one becomes a candidate support ("active") once the pile has
/// grown to within reach of it (its centre at most `2 (a_max + r_max)` above
/// the top of the pile, the highest a disk resting on the pile can touch),
/// so the rows above the pile cost nothing. The caller must pass every
/// fixed disk up to that height above the final top.
fn deposit(radii: &[f64], width: f64, fixed: &[WallDisk]) -> Result<Vec<Vec2>, PackingError> {
    let n = radii.len();
    let m = fixed.len();
    let all: Vec<f64> = fixed
        .iter()
        .map(|w| w.radius())
        .chain(radii.iter().copied())
        .collect();
    let a_max = all.iter().copied().fold(0.0, f64::max);
    let a_move_max = radii.iter().copied().fold(0.0, f64::max);
    let r_fixed_max = fixed.iter().map(|w| w.radius()).fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&i, &j| fixed[i].pos.y.total_cmp(&fixed[j].pos.y).then(i.cmp(&j)));
    let g = 1.0 + CONTACT_GAP;
    // Smallest radius still to come after disk k: the probe of "free room".
    let mut suffix_min = vec![f64::INFINITY; n + 1];
    for k in (0..n).rev() {
        suffix_min[k] = suffix_min[k + 1].min(radii[k]);
    }
    let mut st = Deposit {
        radii: &all,
        width,
        g,
        pos: Vec::with_capacity(m + n),
        // A cell of 2 a_max (1 + gap): contacts of a new disk lie within one
        // cell, pairs that a new disk can touch both of within two.
        grid: Grid {
            cell: 2.0 * a_max * g,
            cells: HashMap::new(),
        },
        active: Vec::new(),
        is_active: vec![false; m + n],
        scratch: Vec::new(),
    };
    for (j, w) in fixed.iter().enumerate() {
        st.pos.push(w.pos);
        st.grid.insert(j, w.pos);
    }
    let (mut next_fixed, mut top) = (0usize, 0.0f64);
    let mut around = Vec::new();
    for k in 0..n {
        let reach = top + 2.0 * (a_move_max + r_fixed_max) * g;
        while next_fixed < m && fixed[order[next_fixed]].pos.y <= reach {
            let j = order[next_fixed];
            if !st.covered(j, suffix_min[k], &mut around) {
                st.is_active[j] = true;
                st.active.push(j);
            }
            next_fixed += 1;
        }
        let site = st
            .lowest_site(radii[k])
            .ok_or(PackingError::NoSite { disk: k })?;
        let idx = m + k;
        st.pos.push(site);
        st.grid.insert(idx, site);
        st.is_active[idx] = true;
        st.active.push(idx);
        top = top.max(site.y + radii[k]);
        let probe = suffix_min[k + 1];
        if probe.is_finite() {
            st.bury_near(idx, probe);
        }
    }
    Ok(st.pos.split_off(m))
}

impl Deposit<'_> {
    /// The lowest stable non-overlapping site for a disk of radius `r`
    /// (ties: smallest x). One always exists: a disk dropped from above and
    /// rolled downhill ends at one, resting on supports with free room.
    fn lowest_site(&mut self, r: f64) -> Option<Vec2> {
        let mut best: Option<Vec2> = None;
        let mut near = std::mem::take(&mut self.scratch);
        let mut consider =
            |st: &Deposit, p: Vec2, s1: Support, s2: Support, near: &mut Vec<usize>| {
                let better = match best {
                    None => true,
                    Some(b) => p.y < b.y || (p.y == b.y && p.x < b.x),
                };
                if better && st.fits(p, r, near) && st.stable(p, s1, s2) {
                    best = Some(p);
                }
            };
        consider(
            self,
            Vec2::new(r, r),
            Support::Floor,
            Support::Left,
            &mut near,
        );
        consider(
            self,
            Vec2::new(self.width - r, r),
            Support::Floor,
            Support::Right,
            &mut near,
        );
        let mut partners = Vec::new();
        for idx in 0..self.active.len() {
            let i = self.active[idx];
            let (pi, big_r) = (self.pos[i], (self.radii[i] + r) * self.g);
            // Contact circle and the floor line y = r.
            let dy = r - pi.y;
            if dy.abs() <= big_r {
                let dx = (big_r * big_r - dy * dy).sqrt();
                for x in [pi.x - dx, pi.x + dx] {
                    consider(
                        self,
                        Vec2::new(x, r),
                        Support::Disk(i),
                        Support::Floor,
                        &mut near,
                    );
                }
            }
            // Contact circle and the wall lines x = r, x = L - r.
            for (x, wall) in [(r, Support::Left), (self.width - r, Support::Right)] {
                let dx = x - pi.x;
                if dx.abs() <= big_r {
                    let dy = (big_r * big_r - dx * dx).sqrt();
                    for y in [pi.y - dy, pi.y + dy] {
                        consider(self, Vec2::new(x, y), Support::Disk(i), wall, &mut near);
                    }
                }
            }
            // Contact circles of pairs of active disks.
            self.grid.near(pi, 2, &mut partners);
            for &j in &partners {
                if j <= i || !self.is_active[j] {
                    continue;
                }
                let (pj, rj) = (self.pos[j], (self.radii[j] + r) * self.g);
                let e = pj - pi;
                let dist = e.length();
                if dist == 0.0 || dist > big_r + rj || dist < (big_r - rj).abs() {
                    continue;
                }
                let along = (big_r * big_r - rj * rj + dist * dist) / (2.0 * dist);
                let h = (big_r * big_r - along * along).max(0.0).sqrt();
                let (u, perp) = (e / dist, Vec2::new(-e.y, e.x) / dist);
                for side in [-1.0, 1.0] {
                    let p = pi + along * u + side * h * perp;
                    consider(self, p, Support::Disk(i), Support::Disk(j), &mut near);
                }
            }
        }
        self.scratch = near;
        best
    }

    /// Whether a disk of radius `r` at `p` stays inside the pipe and clear of
    /// every placed disk (contacts at the construction distance allowed).
    fn fits(&self, p: Vec2, r: f64, near: &mut Vec<usize>) -> bool {
        if p.x < r * (1.0 - TOL) || p.x > self.width - r * (1.0 - TOL) || p.y < r * (1.0 - TOL) {
            return false;
        }
        self.grid.near(p, 1, near);
        near.iter().all(|&c| {
            let s = (r + self.radii[c]) * self.g;
            (p - self.pos[c]).length_squared() >= s * s * (1.0 - TOL)
        })
    }

    /// Whether a frictionless disk at `p` resting on `s1` and `s2` is held
    /// against gravity: `y_hat = l1 n1 + l2 n2` with `l1, l2 >= 0`.
    fn stable(&self, p: Vec2, s1: Support, s2: Support) -> bool {
        let normal = |s: Support| match s {
            Support::Disk(i) => (p - self.pos[i]).normalize(),
            Support::Left => Vec2::X,
            Support::Right => Vec2::NEG_X,
            Support::Floor => Vec2::Y,
        };
        let (n1, n2) = (normal(s1), normal(s2));
        if n1.y >= 1.0 - TOL || n2.y >= 1.0 - TOL {
            return true;
        }
        let cross = n1.perp_dot(n2);
        if cross.abs() < TOL {
            return false;
        }
        // Cramer's rule for l1 n1 + l2 n2 = (0, 1).
        let (l1, l2) = (-n2.x / cross, n1.x / cross);
        l1 >= -TOL && l2 >= -TOL
    }

    /// Re-examines the active disks a new disk `k` may have covered
    /// (including `k`), with the smallest radius still to come as the probe.
    fn bury_near(&mut self, k: usize, probe: f64) {
        let mut near = std::mem::take(&mut self.scratch);
        // A disk i is affected if k is within (a_i + a_k + 2 probe)(1 + gap)
        // <= 4 a_max (1 + gap) = two cells.
        self.grid.near(self.pos[k], 2, &mut near);
        let mut buried = false;
        let mut around = Vec::new();
        for &i in &near {
            if self.is_active[i] && self.covered(i, probe, &mut around) {
                self.is_active[i] = false;
                buried = true;
            }
        }
        self.scratch = near;
        if buried {
            let is_active = &self.is_active;
            self.active.retain(|&i| is_active[i]);
        }
    }

    /// Whether the contact circle of disk `i` for a disk of radius `r` is
    /// entirely blocked by its neighbours and the walls. The blocked arcs are
    /// open, so arcs that only touch leave a free point of zero width: that
    /// point is counted as covered, as it holds a disk only in exact
    /// arithmetic.
    fn covered(&self, i: usize, r: f64, around: &mut Vec<usize>) -> bool {
        let (pi, big_r) = (self.pos[i], (self.radii[i] + r) * self.g);
        let mut arcs: Vec<(f64, f64)> = Vec::new();
        // A point p_i + R (cos t, sin t) is blocked by disk j when
        // cos(t - phi) > c = (R^2 + D^2 - S^2) / (2 R D) (law of cosines).
        self.grid.near(pi, 2, around);
        for &j in around.iter() {
            if j == i {
                continue;
            }
            let e = self.pos[j] - pi;
            let dist = e.length();
            let s = (self.radii[j] + r) * self.g;
            let c = (big_r * big_r + dist * dist - s * s) / (2.0 * big_r * dist);
            if c < 1.0 {
                let half = c.max(-1.0).acos();
                let phi = e.y.atan2(e.x);
                arcs.push((phi - half, phi + half));
            }
        }
        // Walls and floor: x >= r, x <= L - r, y >= r on the circle.
        let c_left = (r - pi.x) / big_r; // blocked where cos t < c_left
        if c_left > -1.0 {
            let half = PI - c_left.min(1.0).acos();
            arcs.push((PI - half, PI + half));
        }
        let c_right = (self.width - r - pi.x) / big_r; // blocked where cos t > c_right
        if c_right < 1.0 {
            let half = c_right.max(-1.0).acos();
            arcs.push((-half, half));
        }
        let c_floor = (r - pi.y) / big_r; // blocked where sin t < c_floor
        if c_floor > -1.0 {
            let half = (-c_floor).min(1.0).acos();
            arcs.push((-0.5 * PI - half, -0.5 * PI + half));
        }
        circle_covered(&arcs)
    }
}

/// Whether open arcs `(lo, hi)` (radians, `hi - lo` their length) cover the
/// whole circle, counting gaps of zero width as covered.
fn circle_covered(arcs: &[(f64, f64)]) -> bool {
    let mut pieces: Vec<(f64, f64)> = Vec::with_capacity(arcs.len() + 2);
    for &(lo, hi) in arcs.iter() {
        if hi - lo >= TAU {
            return true;
        }
        let start = lo.rem_euclid(TAU);
        let end = start + (hi - lo);
        if end > TAU {
            pieces.push((start, TAU));
            pieces.push((0.0, end - TAU));
        } else {
            pieces.push((start, end));
        }
    }
    pieces.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut reach = 0.0;
    for (lo, hi) in pieces {
        if lo > reach {
            return false;
        }
        reach = f64::max(reach, hi);
    }
    reach >= TAU
}

/// What the frictionless relaxation of a polydisperse packing did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relaxation {
    /// FIRE steps of the loaded stage (full gravity).
    pub load_steps: usize,
    /// Largest net force on any disk at the end of the loaded stage, in units
    /// of the weight `m0 g` of a disk of diameter `d0`.
    pub residual_force: f64,
    /// Largest overlap at the end of the loaded stage, relative to the
    /// contact distance (sum of radii; radius for a wall).
    pub loaded_overlap: f64,
    /// FIRE steps of the unloading stage (no gravity).
    pub unload_steps: usize,
    /// Largest overlap at the end of the unloading stage, relative.
    pub unloaded_overlap: f64,
    /// Whether both stages met their criteria ([`SETTLE_FORCE_TOL`],
    /// [`UNLOAD_OVERLAP`]) within [`SETTLE_MAX_STEPS`] each. If not, the
    /// packing is still valid (the final lift removes every overlap), only
    /// looser.
    pub converged: bool,
    /// Largest distance a disk was lifted to clear the last overlaps, m.
    pub max_lift_m: f64,
    /// Largest distance a disk then dropped to rest on what is below it, m.
    pub max_drop_m: f64,
}

/// Stiffness of the soft contacts of the relaxation per unit of column
/// weight: `k = SETTLE_STIFFNESS W`, `W = sum m_i / (L / d0)` the weight of
/// the pile per diameter of pipe width (in `m0 g`, `m0` the mass of a disk of
/// diameter `d0`; at least 1), `k` in `m0 g / d0`. Overlaps at the bottom
/// then scale as `W / k` whatever the height of the pile: for the default
/// pile (`W` about 80, `k` about 3e3) the largest reach 10-15 % of a
/// contact distance, in the strongest force chains (seeds 1-10). Soft enough
/// for the pile to rearrange and compact (slightly denser, by 0.001-0.003,
/// than with 3x stiffer contacts); stiff enough to keep its structure.
pub const SETTLE_STIFFNESS: f64 = 40.0;

/// The loaded stage has converged when no disk feels a net force above this,
/// in units of `m0 g`.
pub const SETTLE_FORCE_TOL: f64 = 1e-2;

/// The unloading stage stops when no overlap exceeds this fraction of its
/// contact distance. The final lift then moves disks by about this fraction
/// of a diameter per layer.
pub const UNLOAD_OVERLAP: f64 = 1e-4;

/// Each relaxation stage stops after this many steps even if not converged.
pub const SETTLE_MAX_STEPS: usize = 100_000;

/// Verlet-list skin of the relaxation, in units of `d0`.
const SKIN: f64 = 0.1;

/// When a FIRE stage stops.
#[derive(Clone, Copy)]
enum Stop {
    /// No net force above this (units of `m0 g`).
    Force(f64),
    /// No relative overlap above this.
    Overlap(f64),
}

/// Soft frictionless disks in the pipe, in units of `d0`, `m0` and `m0 g`.
struct SoftPile {
    /// Radii, `d0`.
    a: Vec<f64>,
    /// Masses, `m0`.
    m: Vec<f64>,
    /// Pipe width, `d0`.
    w: f64,
    /// Contact stiffness, `m0 g / d0`.
    k: f64,
    pairs: NeighbourPairs,
    /// The immobile wall disks (positions in `d0`, sorted by height).
    fixed: Vec<Vec2>,
    /// Their radii, `d0`.
    fixed_a: Vec<f64>,
    /// Largest of `fixed_a` (0 without wall disks).
    fixed_a_max: f64,
    /// A disk can touch a wall disk of the left half only if its left edge
    /// is below this (`max x + a` over those wall disks), `d0`.
    left_reach: f64,
    /// ... of the right half only if its right edge is above this, `d0`.
    right_reach: f64,
    /// Contact distances (sums of radii; radii for walls and floor) are
    /// multiplied by this: 1, or `1 + 2 UNLOAD_OVERLAP` while unloading a
    /// pile between rough walls (see [`settle`]).
    inflate: f64,
}

/// Frictionless relaxation of a deposited packing: soft disks (repulsion
/// `k delta` per overlap `delta` with a disk, a side wall or the floor) are
/// brought to rest under gravity by FIRE (Bitzek, Koskinen, Gähler, Moseler,
/// Gumbsch, PRL 97, 170201 (2006); with the half step back on uphill moves of
/// FIRE 2.0, Guénolé et al., Comput. Mater. Sci. 175, 109584 (2020)), then
/// unloaded (gravity off) until the overlaps are below [`UNLOAD_OVERLAP`],
/// then every disk still overlapping is lifted clear ([`lift`]).
fn settle(
    radii: &[f64],
    pos: &mut [Vec2],
    width: f64,
    d0: f64,
    fixed: &[WallDisk],
) -> Result<Relaxation, PackingError> {
    let mut pile = SoftPile::new(radii, width, d0, fixed);
    let mut x: Vec<Vec2> = pos.iter().map(|p| *p / d0).collect();
    pile.pairs.build(&x, &pile.a, pile.w);
    let load = pile.fire(&mut x, 1.0, Stop::Force(SETTLE_FORCE_TOL));
    // Between rough walls the unloading works on contacts inflated by
    // 2 UNLOAD_OVERLAP, so the overlaps it leaves are gaps at the true
    // contact distances: the lift then has nothing to clear. (Lifting a disk
    // out of an overlap with a wall disk above it can need a detour of a
    // quarter diameter around a neighbour.)
    if !fixed.is_empty() {
        pile.inflate = 1.0 + 2.0 * UNLOAD_OVERLAP;
    }
    let unload = pile.fire(&mut x, 0.0, Stop::Overlap(UNLOAD_OVERLAP));
    for (p, x) in pos.iter_mut().zip(&x) {
        *p = *x * d0;
    }
    let max_lift_m = lift(radii, pos, width, fixed)?;
    let max_drop_m = drop_down(radii, pos, fixed);
    Ok(Relaxation {
        load_steps: load.steps,
        residual_force: load.force,
        loaded_overlap: load.overlap,
        unload_steps: unload.steps,
        unloaded_overlap: unload.overlap,
        converged: load.converged && unload.converged,
        max_lift_m,
        max_drop_m,
    })
}

/// Pushes apart what overlaps in `pos` without gravity (the unloading
/// stage of [`settle`] alone, contacts inflated by `2 UNLOAD_OVERLAP`),
/// then clears what is left with [`lift`]: for a dilated pile between
/// rough walls, whose disks the dilation pushed into wall disks.
fn push_apart(
    radii: &[f64],
    pos: &mut [Vec2],
    width: f64,
    d0: f64,
    fixed: &[WallDisk],
) -> Result<(), PackingError> {
    let mut pile = SoftPile::new(radii, width, d0, fixed);
    pile.inflate = 1.0 + 2.0 * UNLOAD_OVERLAP;
    let mut x: Vec<Vec2> = pos.iter().map(|p| *p / d0).collect();
    pile.pairs.build(&x, &pile.a, pile.w);
    pile.fire(&mut x, 0.0, Stop::Overlap(UNLOAD_OVERLAP));
    for (p, x) in pos.iter_mut().zip(&x) {
        *p = *x * d0;
    }
    lift(radii, pos, width, fixed)?;
    Ok(())
}

impl SoftPile {
    /// The soft pile of disks of radii `radii` in a pipe of width `width`
    /// with the wall disks `fixed`, in units of `d0`; stiffness
    /// [`SETTLE_STIFFNESS`] times the column weight.
    fn new(radii: &[f64], width: f64, d0: f64, fixed: &[WallDisk]) -> Self {
        let a: Vec<f64> = radii.iter().map(|r| r / d0).collect();
        let a_max = a.iter().copied().fold(0.0, f64::max);
        let mut sorted: Vec<&WallDisk> = fixed.iter().collect();
        sorted.sort_by(|p, q| p.pos.y.total_cmp(&q.pos.y));
        let w = width / d0;
        let (mut left_reach, mut right_reach) = (f64::NEG_INFINITY, f64::INFINITY);
        for f in &sorted {
            let (x, r) = (f.pos.x / d0, f.radius() / d0);
            if x < 0.5 * w {
                left_reach = left_reach.max(x + r);
            } else {
                right_reach = right_reach.min(x - r);
            }
        }
        let mut pile = Self {
            m: a.iter().map(|r| 4.0 * r * r).collect(),
            a,
            w,
            k: 0.0,
            pairs: NeighbourPairs::new(2.0 * a_max + SKIN),
            fixed: sorted.iter().map(|f| f.pos / d0).collect(),
            fixed_a: sorted.iter().map(|f| f.radius() / d0).collect(),
            fixed_a_max: sorted.iter().map(|f| f.radius() / d0).fold(0.0, f64::max),
            left_reach,
            right_reach,
            inflate: 1.0,
        };
        let column_weight = pile.m.iter().sum::<f64>() / pile.w;
        pile.k = SETTLE_STIFFNESS * column_weight.max(1.0);
        pile
    }
}

/// How a FIRE stage ended.
struct StageEnd {
    steps: usize,
    force: f64,
    overlap: f64,
    converged: bool,
}

impl SoftPile {
    /// Net force on each disk into `f` (its weight `-gravity m_i y_hat` and
    /// `k delta` from each overlap); returns the largest relative overlap.
    fn forces(&self, x: &[Vec2], gravity: f64, f: &mut [Vec2]) -> f64 {
        let (k, w) = (self.k, self.w);
        let mut worst = 0.0f64;
        for (i, fi) in f.iter_mut().enumerate() {
            let (p, r) = (x[i], self.a[i] * self.inflate);
            let (left, right, floor) = (
                (r - p.x).max(0.0),
                (p.x - (w - r)).max(0.0),
                (r - p.y).max(0.0),
            );
            worst = worst.max(left.max(right).max(floor) / r);
            *fi = Vec2::new(k * (left - right), k * floor - gravity * self.m[i]);
            if p.x - r < self.left_reach || p.x + r > self.right_reach {
                let reach = r + self.fixed_a_max;
                let lo = self.fixed.partition_point(|q| q.y < p.y - reach);
                for (q, &rq) in self.fixed[lo..].iter().zip(&self.fixed_a[lo..]) {
                    if q.y > p.y + reach {
                        break;
                    }
                    let d = p - *q;
                    let s = (self.a[i] + rq) * self.inflate;
                    let r2 = d.length_squared();
                    if r2 < s * s {
                        let dist = r2.sqrt();
                        worst = worst.max((s - dist) / s);
                        *fi += (k * (s - dist) / dist) * d;
                    }
                }
            }
        }
        for &(i, j) in &self.pairs.list {
            let d = x[i] - x[j];
            let s = (self.a[i] + self.a[j]) * self.inflate;
            let r2 = d.length_squared();
            if r2 < s * s {
                let r = r2.sqrt();
                worst = worst.max((s - r) / s);
                let fij = (k * (s - r) / r) * d;
                f[i] += fij;
                f[j] -= fij;
            }
        }
        worst
    }

    /// One FIRE minimisation from rest until `stop` (or
    /// [`SETTLE_MAX_STEPS`]). Standard parameters (Bitzek et al. 2006):
    /// `N_min = 5`, `f_inc = 1.1`, `f_dec = 0.5`, `alpha_start = 0.1`,
    /// `f_alpha = 0.99`; `dt_max` a tenth of the period of the lightest disk
    /// on one contact, semi-implicit Euler steps.
    fn fire(&mut self, x: &mut [Vec2], gravity: f64, stop: Stop) -> StageEnd {
        let n = x.len();
        let m_min = self.m.iter().copied().fold(f64::INFINITY, f64::min);
        let period = TAU * (m_min / self.k).sqrt();
        let (dt_max, n_min, f_inc, f_dec, alpha_start, f_alpha) =
            (0.1 * period, 5, 1.1, 0.5, 0.1, 0.99);
        let (mut dt, mut alpha, mut n_pos) = (0.2 * dt_max, alpha_start, 0usize);
        let mut v = vec![Vec2::ZERO; n];
        let mut f = vec![Vec2::ZERO; n];
        let mut steps = 0;
        loop {
            self.pairs.refresh(x, &self.a, self.w);
            let overlap = self.forces(x, gravity, &mut f);
            // One pass for the largest force, the power F.v and the norms.
            let (mut f_max2, mut power, mut v2, mut f2) = (0.0f64, 0.0, 0.0, 0.0);
            for (f, v) in f.iter().zip(&v) {
                let fl = f.length_squared();
                f_max2 = f_max2.max(fl);
                f2 += fl;
                v2 += v.length_squared();
                power += f.dot(*v);
            }
            let force = f_max2.sqrt();
            let converged = match stop {
                Stop::Force(tol) => force < tol,
                Stop::Overlap(tol) => overlap < tol,
            };
            if converged || steps >= SETTLE_MAX_STEPS {
                return StageEnd {
                    steps,
                    force,
                    overlap,
                    converged,
                };
            }
            steps += 1;
            if power > 0.0 {
                let mix = alpha * (v2 / f2).sqrt();
                for (v, f) in v.iter_mut().zip(&f) {
                    *v = (1.0 - alpha) * *v + mix * *f;
                }
                n_pos += 1;
                if n_pos > n_min {
                    dt = (dt * f_inc).min(dt_max);
                    alpha *= f_alpha;
                }
            } else {
                n_pos = 0;
                dt *= f_dec;
                alpha = alpha_start;
                for (x, v) in x.iter_mut().zip(v.iter_mut()) {
                    *x -= 0.5 * dt * *v;
                    *v = Vec2::ZERO;
                }
            }
            for i in 0..n {
                v[i] += (dt / self.m[i]) * f[i];
                x[i] += dt * v[i];
            }
        }
    }
}

/// A Verlet list: the pairs closer than their contact distance plus
/// [`SKIN`], rebuilt through a linked-cell list whenever a disk has moved
/// half a skin since the last build.
struct NeighbourPairs {
    cell: f64,
    list: Vec<(usize, usize)>,
    at_build: Vec<Vec2>,
    head: Vec<usize>,
    next: Vec<usize>,
}

impl NeighbourPairs {
    fn new(cell: f64) -> Self {
        Self {
            cell,
            list: Vec::new(),
            at_build: Vec::new(),
            head: Vec::new(),
            next: Vec::new(),
        }
    }

    fn refresh(&mut self, x: &[Vec2], a: &[f64], w: f64) {
        let limit = 0.25 * SKIN * SKIN;
        if x.iter()
            .zip(&self.at_build)
            .any(|(p, q)| (*p - *q).length_squared() > limit)
        {
            self.build(x, a, w);
        }
    }

    fn build(&mut self, x: &[Vec2], a: &[f64], w: f64) {
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p.y), hi.max(p.y))
            });
        let nx = ((w / self.cell).ceil() as usize).max(1);
        let ny = ((hi - lo) / self.cell).floor() as usize + 1;
        let cell = self.cell;
        let coords = |p: Vec2| -> (usize, usize) {
            let cx = ((p.x / cell).floor().max(0.0) as usize).min(nx - 1);
            let cy = (((p.y - lo) / cell).floor().max(0.0) as usize).min(ny - 1);
            (cx, cy)
        };
        self.head.clear();
        self.head.resize(nx * ny, usize::MAX);
        self.next.clear();
        self.next.resize(x.len(), usize::MAX);
        for (i, p) in x.iter().enumerate() {
            let (cx, cy) = coords(*p);
            self.next[i] = self.head[cy * nx + cx];
            self.head[cy * nx + cx] = i;
        }
        self.list.clear();
        for (i, p) in x.iter().enumerate() {
            let (cx, cy) = coords(*p);
            for cy2 in cy.saturating_sub(1)..=(cy + 1).min(ny - 1) {
                for cx2 in cx.saturating_sub(1)..=(cx + 1).min(nx - 1) {
                    let mut j = self.head[cy2 * nx + cx2];
                    while j != usize::MAX {
                        let s = a[i] + a[j] + SKIN;
                        if j > i && (*p - x[j]).length_squared() < s * s {
                            self.list.push((i, j));
                        }
                        j = self.next[j];
                    }
                }
            }
        }
        self.at_build.clear();
        self.at_build.extend_from_slice(x);
    }
}

/// The relative overshoot of [`lift`]'s moves from its third pass over a
/// disk on: 1e-7 of a contact distance, a tenth of a nanometre for
/// millimetre disks.
const LIFT_OVERSHOOT: f64 = 1e-7;

/// The most passes [`lift`] makes over one disk before it gives up.
const LIFT_MAX_PASSES: usize = 10_000;

/// Clears the last overlaps of the relaxation: disks, in order of height
/// (ties: x, then index), are pulled inside the walls, pushed straight away
/// from the wall line (along x, into the pipe) out of any wall disk of
/// `fixed` they overlap, and lifted straight up to the lowest height where
/// they clear every disk already done, at the construction distance
/// `(a_i + a_j)(1 + CONTACT_GAP)`; pushes and lifts alternate until the disk
/// overlaps nothing. A push away from the wall only moves a disk farther
/// from every wall disk of that wall (their centres lie on or behind the
/// wall line). Returns the largest displacement, m.
fn lift(
    radii: &[f64],
    pos: &mut [Vec2],
    width: f64,
    fixed: &[WallDisk],
) -> Result<f64, PackingError> {
    let g = 1.0 + CONTACT_GAP;
    let a_max = radii
        .iter()
        .copied()
        .chain(fixed.iter().map(|w| w.radius()))
        .fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by(|&i, &j| {
        pos[i]
            .y
            .total_cmp(&pos[j].y)
            .then(pos[i].x.total_cmp(&pos[j].x))
            .then(i.cmp(&j))
    });
    let cell = 2.0 * a_max * g;
    let mut grid = Grid {
        cell,
        cells: HashMap::new(),
    };
    let mut walls = Grid {
        cell,
        cells: HashMap::new(),
    };
    for (k, w) in fixed.iter().enumerate() {
        walls.insert(k, w.pos);
    }
    let mut near = Vec::new();
    let mut max_move = 0.0f64;
    // Against rough walls the disk-disk test admits what [`project`]
    // leaves (round-off, TOL relative in the squared distance, far below
    // the contact gap); for flat walls it is exact.
    let tol = if fixed.is_empty() { 0.0 } else { TOL };
    for &i in &order {
        let a = radii[i];
        let mut p = Vec2::new(pos[i].x.clamp(a, width - a), pos[i].y.max(a));
        if !fixed.is_empty() {
            // Against wall disks, first the nearest free place (module
            // docs): plain pushes and lifts would make a disk wedged
            // between a wall disk above and a disk below climb over the
            // latter.
            let mut obstacles: Vec<(Vec2, f64)> = Vec::new();
            walls.near(p, 1, &mut near);
            obstacles.extend(
                near.iter()
                    .map(|&k| (fixed[k].pos, (a + fixed[k].radius()) * g)),
            );
            grid.near(p, 1, &mut near);
            obstacles.extend(near.iter().map(|&j| (pos[j], (a + radii[j]) * g)));
            p = project(p, a, width, &obstacles);
        }
        // Each pass pushes p out of the wall disks it overlaps, then raises
        // it above every disk it overlaps; the next pass looks again from
        // the new place, until nothing moves.
        let mut passes = 0;
        loop {
            // A disk wedged between a wall disk and a disk below would
            // approach the wedge point only asymptotically by alternating
            // exact moves; from the third pass on each move overshoots by
            // LIFT_OVERSHOOT of the contact distance, which ends it.
            let g = if passes >= 2 { g + LIFT_OVERSHOOT } else { g };
            let mut pushed = false;
            walls.near(p, 1, &mut near);
            for &k in &near {
                let (q, s) = (fixed[k].pos, (a + fixed[k].radius()) * g);
                let d = p - q;
                // TOL: the push cannot resolve an overlap below the
                // round-off of x (1e-16 relative to the pipe's width), and
                // the contact gap, 1e-9, keeps what remains a gap.
                if d.length_squared() < s * s * (1.0 - TOL) {
                    let dx = (s * s - d.y * d.y).max(0.0).sqrt();
                    p.x = if q.x < 0.5 * width {
                        p.x.max(q.x + dx)
                    } else {
                        p.x.min(q.x - dx)
                    };
                    pushed = true;
                }
            }
            grid.near(p, 1, &mut near);
            let mut y = p.y;
            for &j in &near {
                let s = (a + radii[j]) * g;
                let d = p - pos[j];
                if d.length_squared() < s * s * (1.0 - tol) {
                    y = y.max(pos[j].y + (s * s - d.x * d.x).max(0.0).sqrt());
                }
            }
            if y == p.y && !pushed {
                break;
            }
            p.y = y;
            passes += 1;
            if passes > LIFT_MAX_PASSES || !p.is_finite() {
                return Err(PackingError::Stuck {
                    disk: i,
                    passes: LIFT_MAX_PASSES,
                });
            }
        }
        max_move = max_move.max((p - pos[i]).length());
        pos[i] = p;
        grid.insert(i, p);
    }
    Ok(max_move)
}

/// The most passes of [`project`].
const PROJECT_PASSES: usize = 200;

/// Moves a disk of radius `a` at `p` to a nearby place clear of the
/// `obstacles` (centre, contact distance) and inside the pipe of width
/// `width` above the floor, by repeated projections: out of each obstacle
/// it overlaps, along the line of centres, to contact; into the pipe. For
/// overlaps as small as the relaxation leaves (1e-4 of a contact distance)
/// this converges to the nearest free point; from the third pass on the
/// projections overshoot by [`LIFT_OVERSHOOT`] so a wedge ends in a finite
/// number of passes. After [`PROJECT_PASSES`] it returns what it has (the
/// caller clears what is left).
fn project(mut p: Vec2, a: f64, width: f64, obstacles: &[(Vec2, f64)]) -> Vec2 {
    for pass in 0..PROJECT_PASSES {
        let extra = if pass >= 2 { 1.0 + LIFT_OVERSHOOT } else { 1.0 };
        let mut moved = false;
        for &(q, s) in obstacles {
            let s = s * extra;
            let d = p - q;
            let r2 = d.length_squared();
            if r2 < s * s * (1.0 - TOL) && r2 > 0.0 {
                p = q + d * (s / r2.sqrt());
                moved = true;
            }
        }
        let c = Vec2::new(p.x.clamp(a, width - a), p.y.max(a));
        if c != p {
            p = c;
            moved = true;
        }
        if !moved {
            break;
        }
    }
    p
}

/// Lets every disk down onto what is below it: disks in order of height
/// (ties: x, then index) drop straight down until they touch, at the
/// construction distance, the floor, a wall disk of `fixed` or a disk
/// already done. Undoes the small gaps that unloading (disks springing up
/// off their contacts) and the lift leave, so every disk rests on
/// something. Moving down only increases the distance to the disks not yet
/// done (they are higher) and to the wall disks above, and stops at the
/// first contact with one done or a wall disk below, so nothing comes to
/// overlap. Returns the largest drop, m.
fn drop_down(radii: &[f64], pos: &mut [Vec2], fixed: &[WallDisk]) -> f64 {
    let g = 1.0 + CONTACT_GAP;
    let n = pos.len();
    let a_max = radii
        .iter()
        .copied()
        .chain(fixed.iter().map(|w| w.radius()))
        .fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| {
        pos[i]
            .y
            .total_cmp(&pos[j].y)
            .then(pos[i].x.total_cmp(&pos[j].x))
            .then(i.cmp(&j))
    });
    let mut grid = Grid {
        cell: 2.0 * a_max * g,
        cells: HashMap::new(),
    };
    // Wall disks carry the indices n.. in the grid.
    for (k, w) in fixed.iter().enumerate() {
        grid.insert(n + k, w.pos);
    }
    let mut near = Vec::new();
    let mut max_drop = 0.0f64;
    for &i in &order {
        let a = radii[i];
        let mut p = pos[i];
        // Two cells around p hold every disk done that can stop a drop of up
        // to one cell (a stopper sits at most a contact distance <= one cell
        // below its contact height). If the drop is longer, go down a cell
        // (nothing is in the way there) and look again.
        loop {
            grid.near(p, 2, &mut near);
            let mut stop = a;
            for &j in &near {
                let (q, rj) = if j < n {
                    (pos[j], radii[j])
                } else {
                    (fixed[j - n].pos, fixed[j - n].radius())
                };
                let s = (a + rj) * g;
                let dx = p.x - q.x;
                if dx.abs() < s && q.y <= p.y {
                    stop = stop.max(q.y + (s * s - dx * dx).sqrt());
                }
            }
            let stop = stop.min(p.y);
            if stop >= p.y - grid.cell {
                p.y = stop;
                break;
            }
            p.y -= grid.cell;
        }
        max_drop = max_drop.max(pos[i].y - p.y);
        pos[i] = p;
        grid.insert(i, p);
    }
    max_drop
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cap_area_is_a_circular_segment() {
        let a = 2.0;
        // Exact values: nothing, half and all of the disk; the cap of height
        // a/2 is a^2 (pi/3 - sqrt(3)/4). Round-off only (1e-12 relative).
        assert_eq!(cap_area(a, -1.0), 0.0);
        assert!((cap_area(a, a) - 0.5 * PI * a * a).abs() < 1e-12);
        assert!((cap_area(a, 9.0) - PI * a * a).abs() < 1e-12);
        let cap = a * a * (PI / 3.0 - 3f64.sqrt() / 4.0);
        assert!((cap_area(a, 0.5 * a) - cap).abs() < 1e-12);
    }

    #[test]
    fn arcs_covering_the_circle() {
        // Two half circles that overlap cover it; one that leaves a gap of
        // 0.1 rad does not; an arc wrapping through zero is split correctly.
        assert!(circle_covered(&[(-0.1, PI + 0.1), (PI, TAU)]));
        assert!(!circle_covered(&[(0.0, PI), (PI + 0.1, TAU)]));
        assert!(circle_covered(&[(-1.0, 1.0), (0.5, TAU - 0.5)]));
        assert!(!circle_covered(&[(-1.0, 1.0), (1.5, TAU - 1.5)]));
    }

    #[test]
    fn stability_cone() {
        let st = Deposit {
            radii: &[0.5, 0.5],
            width: 10.0,
            g: 1.0,
            pos: vec![Vec2::new(1.0, 0.5), Vec2::new(2.0, 0.5)],
            grid: Grid {
                cell: 1.0,
                cells: HashMap::new(),
            },
            active: vec![],
            is_active: vec![],
            scratch: vec![],
        };
        let pocket = Vec2::new(1.5, 0.5 + 0.75f64.sqrt());
        assert!(st.stable(pocket, Support::Disk(0), Support::Disk(1)));
        // Leaning on disk 1 from the right: a wall to its right holds it, a
        // wall to its left (pushing it off, to the right) does not.
        let right = Vec2::new(2.0 + 0.75f64.sqrt(), 1.0);
        assert!(st.stable(right, Support::Disk(1), Support::Right));
        assert!(!st.stable(right, Support::Disk(1), Support::Left));
        // Against the left wall on top of disk 0, to its left: held.
        let wall = Vec2::new(0.5, 0.5 + 0.75f64.sqrt());
        assert!(st.stable(wall, Support::Disk(0), Support::Left));
    }

    /// Area fraction of the rectangle `[x0, x1] x [y0, y1]` covered by disks,
    /// sampled on a grid of 500 x 3000 points (for the report only).
    fn sampled_fraction(disks: &[Disk], x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
        let a_max = disks.iter().map(|d| d.radius()).fold(0.0, f64::max);
        let mut grid = Grid {
            cell: 2.0 * a_max,
            cells: HashMap::new(),
        };
        for (i, d) in disks.iter().enumerate() {
            grid.insert(i, d.pos);
        }
        let (nx, ny) = (500, 3000);
        let mut near = Vec::new();
        let mut hits = 0usize;
        for ix in 0..nx {
            for iy in 0..ny {
                let q = Vec2::new(
                    x0 + (ix as f64 + 0.5) / nx as f64 * (x1 - x0),
                    y0 + (iy as f64 + 0.5) / ny as f64 * (y1 - y0),
                );
                grid.near(q, 1, &mut near);
                if near
                    .iter()
                    .any(|&j| (disks[j].pos - q).length() < disks[j].radius())
                {
                    hits += 1;
                }
            }
        }
        hits as f64 / (nx * ny) as f64
    }

    /// Timings and packing fractions for docs/packing.md (run by hand:
    /// `cargo test -p scene --release --lib -- --ignored --nocapture`).
    #[test]
    #[ignore]
    fn report_timings() {
        use std::time::Instant;
        for w0 in [0.2e-3, 0.1e-3, 0.0] {
            for seed in 1..=10u64 {
                let p = PipePacking {
                    w0_m: w0,
                    seed,
                    ..PipePacking::default()
                };
                let t = Instant::now();
                let k = pipe_packing(&p).unwrap();
                let total = t.elapsed();
                let mut rng = Pcg64::seed_from_u64(seed);
                let radii: Vec<f64> = (0..p.n)
                    .map(|_| 0.5 * (p.d0_m - w0 + 2.0 * w0 * rng.random::<f64>()))
                    .collect();
                let t = Instant::now();
                let dep = if w0 > 0.0 {
                    deposit(&radii, p.width_m, &[]).unwrap()
                } else {
                    triangular(p.n, p.d0_m, p.width_m)
                };
                let t_dep = t.elapsed();
                let disks: Vec<Disk> = dep
                    .iter()
                    .zip(&radii)
                    .map(|(&q, &a)| Disk::with_density(q, a, 2500.0))
                    .collect();
                let top = disks
                    .iter()
                    .map(|d| d.pos.y + d.radius())
                    .fold(0.0, f64::max);
                let dep_bulk = band_fraction(&disks, p.width_m, 2.0 * p.d0_m, top - 3.0 * p.d0_m);
                let (y0, y1) = k.bulk_band_m.unwrap();
                let core = sampled_fraction(&k.scene.disks, p.d0_m, p.width_m - p.d0_m, y0, y1);
                println!(
                    "w0 {w0:e} seed {seed}: bulk {:.4} core {core:.4} whole {:.4} top {:.2} mm | deposit bulk {dep_bulk:.4} in {t_dep:?} | total {total:?} | {:?}",
                    k.bulk_fraction.unwrap(),
                    k.whole_fraction,
                    k.top_m * 1e3,
                    k.relaxation
                );
            }
        }
    }
}
