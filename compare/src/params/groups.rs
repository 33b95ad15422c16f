//! Parameter groups that several scenarios' `--set` tables share: the
//! packing of a pipe, the collision materials, the DEM contact and the
//! event-driven engine's numerics. A group gives its rows with the same
//! keys, units, order, ranges and help text wherever it is used (the
//! materials' help says which contact: disk-disk, disk-wall, wall); a
//! scenario composes its table from groups and its own rows, pointing each
//! row at the field of its parameter struct that stores it.

use super::{param, Access, Param, Range, Unit};
use crate::error::CompareError;

/// Where a field of the parameter struct `P` holding a real number is.
pub type F64Field<P> = fn(&mut P) -> &mut f64;

/// Normal restitution where the DEM runs: `eps = 0` would need an infinite
/// dashpot (docs/model.md section 6).
pub const EPS: Range = Range::left_open(0.0, 1.0);
/// Normal restitution of the event-driven engine alone: `[0, 1]`
/// (docs/model.md section 3).
pub const EPS_ED: Range = Range::closed(0.0, 1.0);
/// Coulomb friction, unbounded.
pub const MU: Range = Range::closed(0.0, f64::INFINITY);
/// Coulomb friction, up to 1e6 (far beyond sticking at every angle).
pub const MU_BOUNDED: Range = Range::closed(0.0, 1e6);
/// Disk diameters, mm: a micrometre to a metre (beyond, masses,
/// stiffnesses and the DEM's steps leave the range where they stay
/// finite and resolved; the same as the packing's `d0`).
pub const DIAMETER_MM: Range = Range::closed(1e-3, 1e3);
/// Material densities, kg/m^3: from a light foam to beyond osmium (a
/// density of 1e-300 gives disks of zero mass).
pub const DENSITY: Range = Range::closed(1.0, 1e5);
/// Impact speeds, m/s: a micrometre per second to 100 m/s (the packing's
/// `v_rms` bound; faster impacts overlap the DEM's disks by a sizeable
/// part of their radius).
pub const SPEED: Range = Range::closed(1e-6, 100.0);
/// Maximum tangential restitution (docs/model.md section 3).
pub const BETA0: Range = Range::closed(-1.0, 1.0);

/// Which contact a material group describes; it sets the keys and the
/// help text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// The only material of the scenario: `eps`, `mu`, `beta0`.
    Single,
    /// Disk-disk contacts beside a wall material: `eps`, `mu`, `beta0`.
    Disk,
    /// Disk-wall contacts beside a disk material: `eps_w`, `mu_w`, `beta0_w`.
    DiskWall,
    /// The only material, a wall's: `eps_w`, `mu_w`, `beta0_w`.
    Wall,
}

impl Side {
    /// The keys of `eps`, `mu` and `beta0`.
    fn keys(self) -> [&'static str; 3] {
        match self {
            Side::Single | Side::Disk => ["eps", "mu", "beta0"],
            Side::DiskWall | Side::Wall => ["eps_w", "mu_w", "beta0_w"],
        }
    }

    /// The help texts of `eps`, `mu` and `beta0`.
    fn helps(self) -> [&'static str; 3] {
        match self {
            Side::Single => [
                "normal restitution",
                "Coulomb friction",
                "maximum tangential restitution",
            ],
            Side::Disk => [
                "disk-disk normal restitution",
                "disk-disk Coulomb friction",
                "disk-disk maximum tangential restitution",
            ],
            Side::DiskWall => [
                "disk-wall normal restitution",
                "disk-wall Coulomb friction",
                "disk-wall maximum tangential restitution",
            ],
            Side::Wall => [
                "wall normal restitution",
                "wall Coulomb friction",
                "wall maximum tangential restitution",
            ],
        }
    }
}

/// The fields of one material `(eps, mu, beta0)` in `P`.
pub struct MaterialFields<P> {
    /// Normal restitution.
    pub eps: F64Field<P>,
    /// Coulomb friction.
    pub mu: F64Field<P>,
    /// Maximum tangential restitution.
    pub beta0: F64Field<P>,
}

/// The rows `eps`, `mu`, `beta0` of one material (keys and help by
/// `side`), restitution in `eps` and friction in `mu`.
pub fn material<P>(side: Side, eps: Range, mu: Range, f: MaterialFields<P>) -> Vec<Param<P>> {
    let [ke, km, kb] = side.keys();
    let [he, hm, hb] = side.helps();
    vec![
        param(ke, Unit::None, he, Access::F64(f.eps, eps)),
        param(km, Unit::None, hm, Access::F64(f.mu, mu)),
        param(kb, Unit::None, hb, Access::F64(f.beta0, BETA0)),
    ]
}

/// The disk-disk and disk-wall materials, interleaved: `eps`, `eps_w`,
/// `mu`, `mu_w`, `beta0`, `beta0_w`.
pub fn materials<P>(
    eps: Range,
    mu: Range,
    disk: MaterialFields<P>,
    wall: MaterialFields<P>,
) -> Vec<Param<P>> {
    let d = material(Side::Disk, eps, mu, disk);
    let w = material(Side::DiskWall, eps, mu, wall);
    d.into_iter().zip(w).flat_map(|(a, b)| [a, b]).collect()
}

/// The fields of a pipe packing in `P`.
pub struct PackingFields<P> {
    /// Number of disks.
    pub n: fn(&mut P) -> &mut usize,
    /// Mean diameter, mm.
    pub d0_mm: F64Field<P>,
    /// Polydispersity (half-width of the diameters), mm.
    pub w0_mm: F64Field<P>,
    /// Pipe width, mm.
    pub width_mm: F64Field<P>,
    /// Initial `sqrt(<v^2>)`, m/s.
    pub v_rms_m_s: F64Field<P>,
    /// Seed of the packing.
    pub seed: fn(&mut P) -> &mut u64,
}

/// The rows of a pipe packing (docs/packing.md): `n` (up to `n_max`),
/// `d0`, `w0`, `width`, `v_rms`, `seed` (`seed_help` says what the seed
/// seeds).
pub fn packing<P>(n_max: usize, seed_help: &'static str, f: PackingFields<P>) -> Vec<Param<P>> {
    use Access::*;
    vec![
        param("n", Unit::None, "number of disks N", Count(f.n, 1, n_max)),
        param(
            "d0",
            Unit::Mm,
            "mean diameter d0",
            F64(f.d0_mm, Range::closed(1e-3, 1e3)),
        ),
        param(
            "w0",
            Unit::Mm,
            "diameters uniform in [d0 - w0, d0 + w0] (0: monodisperse)",
            F64(f.w0_mm, Range::closed(0.0, 1e3)),
        ),
        param(
            "width",
            Unit::Mm,
            "pipe width L",
            F64(f.width_mm, Range::left_open(0.0, 1e6)),
        ),
        param(
            "v_rms",
            Unit::MPerS,
            "initial sqrt(<v^2>)",
            F64(f.v_rms_m_s, Range::closed(0.0, 100.0)),
        ),
        param(
            "seed",
            Unit::None,
            seed_help,
            Int(f.seed, 0, super::SEED_MAX),
        ),
    ]
}

/// How a scenario runs the DEM reference; it sets the keys, ranges and
/// help of the DEM contact group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DemRole {
    /// Single impacts and small scenes beside the event-driven engine:
    /// `dem_t_c` in `[1e-12, 1]` s, `dem_dt_fraction` in `[10, 1e5]`
    /// (formerly `t_c` and `dt_fraction`).
    Impacts,
    /// Many-disk runs: `dem_t_c` in `(0, 1]` s, `dem_dt_fraction` in
    /// `[10, 1e6]`.
    Piles,
}

/// The rows of the DEM contact (docs/model.md section 6): the contact
/// duration and the steps per contact duration.
pub fn dem_contact<P>(role: DemRole, t_c: F64Field<P>, dt_fraction: F64Field<P>) -> Vec<Param<P>> {
    use Access::F64;
    let fraction = "DEM steps per contact duration";
    match role {
        DemRole::Impacts => vec![
            param(
                "dem_t_c",
                Unit::S,
                "DEM contact duration",
                F64(t_c, Range::closed(1e-12, 1.0)),
            )
            .formerly(&["t_c"]),
            param(
                "dem_dt_fraction",
                Unit::None,
                fraction,
                F64(dt_fraction, Range::closed(10.0, 1e5)),
            )
            .formerly(&["dt_fraction"]),
        ],
        DemRole::Piles => vec![
            param(
                "dem_t_c",
                Unit::S,
                "DEM contact duration",
                F64(t_c, Range::left_open(0.0, 1.0)),
            ),
            param(
                "dem_dt_fraction",
                Unit::None,
                fraction,
                F64(dt_fraction, Range::closed(10.0, 1e6)),
            ),
        ],
    }
}

/// The row `gap_steps`: DEM steps of free flight before a contact starts.
pub fn gap_steps<P>(help: &'static str, f: F64Field<P>) -> Param<P> {
    param(
        "gap_steps",
        Unit::None,
        help,
        Access::F64(f, Range::closed(0.0, 1e3)),
    )
}

/// The row `native`: whether rapier's own solver runs too.
pub fn native<P>(set: fn(&mut P, &str) -> Result<(), String>) -> Param<P> {
    param(
        "native",
        Unit::None,
        "also run rapier's own solver",
        Access::Choice(set, vec!["true", "false"]),
    )
}

/// Sets a flag from `true` or `false`.
pub fn set_bool(slot: &mut bool, v: &str) -> Result<(), String> {
    match v {
        "true" => *slot = true,
        "false" => *slot = false,
        _ => return Err("expected true or false".into()),
    }
    Ok(())
}

/// The row `ed_t_c`, the event-driven engine's TC-model contact duration
/// (docs/model.md section 4): `[0, 1]` s (0: off), or
/// `(0, 1]` s where the scenario needs the TC model on.
pub fn ed_t_c<P>(required: bool, f: F64Field<P>) -> Param<P> {
    let range = if required {
        Range::left_open(0.0, 1.0)
    } else {
        Range::closed(0.0, 1.0)
    };
    let help = if required {
        "TC-model contact duration of the ED engine"
    } else {
        "TC-model contact duration of the ED engine (0: off)"
    };
    param("ed_t_c", Unit::S, help, Access::F64(f, range))
}

/// Positive numbers, unbounded.
pub const POSITIVE: Range = Range::left_open(0.0, f64::INFINITY);

/// [`MaterialFields`] of the fields `eps`, `mu`, `beta0` (or the three
/// named) of `Self` (or of the type named before a colon).
macro_rules! material_fields {
    ($eps:ident, $mu:ident, $beta0:ident) => {
        $crate::params::groups::material_fields!(Self: $eps, $mu, $beta0)
    };
    ($P:ty: $eps:ident, $mu:ident, $beta0:ident) => {
        $crate::params::groups::MaterialFields {
            eps: |p: &mut $P| &mut p.$eps,
            mu: |p: &mut $P| &mut p.$mu,
            beta0: |p: &mut $P| &mut p.$beta0,
        }
    };
}
pub(crate) use material_fields;

/// [`PackingFields`] of the fields `n`, `d0_mm`, `w0_mm`, `width_mm`,
/// `v_rms_m_s`, `seed` of `Self` (or of the type named).
macro_rules! packing_fields {
    () => {
        $crate::params::groups::packing_fields!(Self)
    };
    ($P:ty) => {
        $crate::params::groups::PackingFields {
            n: |p: &mut $P| &mut p.n,
            d0_mm: |p: &mut $P| &mut p.d0_mm,
            w0_mm: |p: &mut $P| &mut p.w0_mm,
            width_mm: |p: &mut $P| &mut p.width_mm,
            v_rms_m_s: |p: &mut $P| &mut p.v_rms_m_s,
            seed: |p: &mut $P| &mut p.seed,
        }
    };
}
pub(crate) use packing_fields;

/// The combinations of a polydisperse pile its `--set` ranges cannot
/// check: the spread `w0_mm` below half the mean diameter `d0_mm` (so
/// every diameter in `[d0 - w0, d0 + w0]` stays positive; `why` follows
/// the refusal, "" or " (...)"), and a pipe `width_mm` the largest disk
/// fits in.
pub fn check_pile(d0_mm: f64, w0_mm: f64, width_mm: f64, why: &str) -> Result<(), CompareError> {
    if w0_mm >= 0.5 * d0_mm {
        return Err(CompareError::Inconsistent(format!(
            "w0 = {w0_mm} mm must be below d0 / 2 = {} mm{why}",
            0.5 * d0_mm
        )));
    }
    if width_mm < d0_mm + w0_mm {
        return Err(CompareError::Inconsistent(format!(
            "width = {width_mm} mm must be at least the largest diameter d0 + w0 = {} mm",
            d0_mm + w0_mm
        )));
    }
    Ok(())
}

/// A sample interval `sample_ms` within the run's `t_end_ms`, and at most
/// `max_samples` samples (the tables' and series' length bound).
pub fn check_schedule(sample_ms: f64, t_end_ms: f64, max_samples: f64) -> Result<(), CompareError> {
    if sample_ms > t_end_ms {
        return Err(CompareError::Inconsistent(format!(
            "sample = {sample_ms} ms must not exceed t_end = {t_end_ms} ms"
        )));
    }
    if t_end_ms / sample_ms > max_samples {
        return Err(CompareError::Inconsistent(format!(
            "t_end / sample = {} samples, expected at most {max_samples:e}",
            t_end_ms / sample_ms
        )));
    }
    Ok(())
}
