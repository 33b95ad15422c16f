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
//!
//! ```
//! use scene::packing::{pipe_packing, PipePacking};
//!
//! // 100 disks in a 5 mm pipe; the rest of the paper's parameters.
//! let p = PipePacking { n: 100, width_m: 5e-3, ..PipePacking::default() };
//! let k = pipe_packing(&p).expect("valid parameters");
//! assert_eq!(k.scene.disks.len(), 100);
//! assert!(k.whole_fraction > 0.7 && k.top_m > 0.0);
//! // The same parameters (seed included) give the same bits.
//! assert_eq!(pipe_packing(&p).unwrap().scene.disks[7].pos, k.scene.disks[7].pos);
//! ```

mod deposit;
mod dilate;
mod lattice;
mod lift;
mod relax;
mod validate;

pub use crate::error::PackingError;
pub use relax::{Relaxation, SETTLE_FORCE_TOL, SETTLE_MAX_STEPS, SETTLE_STIFFNESS, UNLOAD_OVERLAP};

use crate::rough_wall::RoughWall;
use crate::{Disk, Material, Rect, Scene, Vec2, Wall, WallDisk, GLASS_DENSITY};
use deposit::deposit;
use dilate::dilate;
use lattice::triangular;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use relax::settle;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use validate::param;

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

/// Builds the pipe packing of `p`: validated parameters in, a valid scene and
/// its packing fractions out. Deterministic: the same parameters give the
/// same bits.
pub fn pipe_packing(p: &PipePacking) -> Result<Packing, PackingError> {
    p.validate()?;
    let mut rng = Pcg64::seed_from_u64(p.seed);
    let radii: Vec<f64> = (0..p.n)
        .map(|_| 0.5 * (p.d0_m - p.w0_m + 2.0 * p.w0_m * rng.random::<f64>()))
        .collect();
    let (mut positions, relaxation) = if p.w0_m == 0.0 {
        (lattice_positions(p)?, None)
    } else {
        let (pos, relaxation) = deposited_positions(p, &radii)?;
        (pos, Some(relaxation))
    };
    let bands = Bands { p, radii: &radii };
    let (mut relaxed_bulk_fraction, mut dilation) = (None, None);
    if let Some(phi0) = p.phi0 {
        let (out, relaxed, factor) = dilated_to(phi0, &positions, &bands)?;
        positions = out;
        relaxed_bulk_fraction = Some(relaxed);
        dilation = Some(factor);
    }
    let mut disks = bands.disks_at(&positions);
    set_velocities(&mut disks, p.v_rms_m_s, &mut rng)?;
    let (top_m, bulk_band_m, bulk_fraction) = bands.of(&disks);
    let whole_fraction = band_fraction(&disks, p.width_m, 0.0, top_m);
    Ok(Packing {
        scene: pipe_scene(p, disks, top_m)?,
        top_m,
        bulk_band_m,
        bulk_fraction,
        whole_fraction,
        relaxation,
        relaxed_bulk_fraction,
        dilation,
    })
}

/// A monodisperse pile: the triangular lattice. Against rough walls it
/// fills the pipe between the inner edges of the rows (the largest wall
/// disk's reach into the pipe), so its edge disks touch the rows' tips at
/// most.
fn lattice_positions(p: &PipePacking) -> Result<Vec<Vec2>, PackingError> {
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
    Ok(triangular(p.n, p.d0_m, p.width_m - 2.0 * inset)
        .into_iter()
        .map(|q| q + Vec2::new(inset, 0.0))
        .collect())
}

/// A polydisperse pile: deposited, then relaxed. The wall rows reach up to
/// an estimate of the pile's height (area over width at a packing fraction
/// of 0.7, plus a margin), doubled until the deposit stays below them with
/// room to spare: the deposition must see every wall disk a disk on top of
/// the pile can reach.
fn deposited_positions(
    p: &PipePacking,
    radii: &[f64],
) -> Result<(Vec<Vec2>, Relaxation), PackingError> {
    let a_max = radii.iter().copied().fold(0.0, f64::max);
    let r_w = p.rough.as_ref().map_or(0.0, |r| r.max_radius());
    let area: f64 = radii.iter().map(|a| PI * a * a).sum();
    let reach = 2.0 * (a_max + r_w) * (1.0 + CONTACT_GAP) + 2.0 * a_max;
    let mut height = area / (0.7 * p.width_m) + 4.0 * a_max + reach;
    let (mut pos, fixed) = loop {
        let fixed: Vec<WallDisk> = wall_rows(p, height)?
            .into_iter()
            .filter(|w| w.pos.y + w.radius() > -2.0 * a_max)
            .collect();
        let pos = deposit(radii, p.width_m, &fixed)?;
        let top = pos
            .iter()
            .zip(radii)
            .map(|(q, a)| q.y + a)
            .fold(0.0, f64::max);
        if p.rough.is_none() || top + reach <= height {
            break (pos, fixed);
        }
        height *= 2.0;
    };
    let relaxation = settle(radii, &mut pos, p.width_m, p.d0_m, &fixed)?;
    Ok((pos, relaxation))
}

/// The disks of a pile at given positions and its bulk band.
struct Bands<'a> {
    p: &'a PipePacking,
    radii: &'a [f64],
}

impl Bands<'_> {
    fn disks_at(&self, positions: &[Vec2]) -> Vec<Disk> {
        positions
            .iter()
            .zip(self.radii)
            .map(|(&pos, &a)| Disk::with_density(pos, a, self.p.density_kg_m3))
            .collect()
    }

    /// The pile's top, its bulk band (clear of the bottom and top margins)
    /// and the band's packing fraction.
    fn of(&self, disks: &[Disk]) -> (f64, Option<(f64, f64)>, Option<f64>) {
        let p = self.p;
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
    }
}

/// The relaxed pile at `positions` dilated to the bulk fraction `phi0`:
/// the positions, the relaxed fraction and the dilation factor.
fn dilated_to(
    phi0: f64,
    positions: &[Vec2],
    bands: &Bands<'_>,
) -> Result<(Vec<Vec2>, f64, f64), PackingError> {
    let p = bands.p;
    let (_, _, relaxed) = bands.of(&bands.disks_at(positions));
    let relaxed = relaxed.ok_or(PackingError::Phi0Unreached {
        phi0,
        reached: f64::NAN,
        iterations: 0,
        tol: PHI0_TOL,
    })?;
    if phi0 > relaxed {
        return Err(PackingError::Phi0TooDense { phi0, relaxed });
    }
    let top = bands.of(&bands.disks_at(positions)).0 + 2.0 * p.d0_m;
    let fixed = wall_rows(p, 1.2 * top * relaxed / PHI0_MIN + 4.0 * p.d0_m)?;
    let (out, factor, reached) = dilate(bands.radii, positions, p, &fixed, phi0, relaxed, |q| {
        bands.of(&bands.disks_at(q)).2
    })?;
    debug_assert!((reached - phi0).abs() <= PHI0_TOL);
    Ok((out, relaxed, factor))
}

/// The pipe's scene: the domain from the outflow depth to the headroom
/// above the pile's top `top_m`, the side walls and the floor, the rough
/// walls' disks, and `disks`.
fn pipe_scene(p: &PipePacking, disks: Vec<Disk>, top_m: f64) -> Result<Scene, PackingError> {
    let (left, right) = side_walls(p);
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
    scene.wall_disks = wall_rows(p, top_m + p.headroom_m)?;
    scene.disks = disks;
    scene.validate()?;
    Ok(scene)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::HashGrid;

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

    /// Area fraction of the rectangle `[x0, x1] x [y0, y1]` covered by disks,
    /// sampled on a grid of 500 x 3000 points (for the report only).
    fn sampled_fraction(disks: &[Disk], x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
        let a_max = disks.iter().map(|d| d.radius()).fold(0.0, f64::max);
        let mut grid = HashGrid::new(2.0 * a_max);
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
