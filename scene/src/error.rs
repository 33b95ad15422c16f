//! Scene validation and its errors.

use crate::grid::HashGrid;
use crate::{Material, Scene, Vec2};

/// Relative tolerance for contacts: two disks (or a disk and a wall) count as
/// overlapping when they interpenetrate by more than this fraction of the
/// contact distance. It admits exact contacts computed in floating point
/// (packings built disk on disk) and nothing a simulation could notice.
pub const CONTACT_TOLERANCE: f64 = 1e-10;

/// What makes a scene ill-posed. Each message names the particle or wall, the
/// value found and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// A number that must be finite is NaN or infinite.
    #[error("{what} is {value}, expected a finite number")]
    NonFinite {
        /// Which quantity, e.g. "disk 3 velocity x".
        what: String,
        /// The value found.
        value: f64,
    },
    /// A disk radius that is zero or negative.
    #[error("disk {disk} has radius {value} m, expected a positive radius")]
    Radius {
        /// Disk index.
        disk: usize,
        /// The radius found, m.
        value: f64,
    },
    /// A disk mass that is zero or negative.
    #[error("disk {disk} has mass {value} kg, expected a positive mass")]
    Mass {
        /// Disk index.
        disk: usize,
        /// The mass found, kg.
        value: f64,
    },
    /// A material parameter out of its range.
    #[error("{owner}: {param} = {value} is out of range, expected {expected}")]
    MaterialRange {
        /// "disk-disk material" or "wall 'left'".
        owner: String,
        /// "eps", "mu" or "beta0".
        param: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range, e.g. "0 <= eps <= 1".
        expected: &'static str,
    },
    /// Two disks interpenetrate.
    #[error("disks {i} and {j} overlap by {overlap:.3e} m (centres {distance:.6e} m apart, radii sum {contact:.6e} m), expected no overlap")]
    Overlap {
        /// First disk.
        i: usize,
        /// Second disk.
        j: usize,
        /// Interpenetration depth, m.
        overlap: f64,
        /// Centre distance, m.
        distance: f64,
        /// Sum of radii, m.
        contact: f64,
    },
    /// A disk crosses a wall.
    #[error("disk {disk} crosses wall '{wall}' by {penetration:.3e} m (centre {distance:.6e} m from the wall, radius {radius:.6e} m), expected it inside the walls")]
    OutsideWall {
        /// Disk index.
        disk: usize,
        /// Wall name.
        wall: String,
        /// Depth of the crossing, m.
        penetration: f64,
        /// Signed distance of the centre from the wall line, m.
        distance: f64,
        /// The disk radius, m.
        radius: f64,
    },
    /// The domain is degenerate.
    #[error("domain is {width} m x {height} m, expected positive width and height")]
    Domain {
        /// Width, m.
        width: f64,
        /// Height, m.
        height: f64,
    },
    /// A periodic direction too short for the disks in it.
    #[error("periodic {axis} length {length} m is less than two largest diameters ({min} m), expected a longer periodic cell")]
    PeriodTooShort {
        /// "x" or "y".
        axis: &'static str,
        /// The periodic length, m.
        length: f64,
        /// The minimum, m.
        min: f64,
    },
    /// A wall across a periodic direction.
    #[error("wall '{wall}' cuts the periodic {axis} direction, expected walls only along non-periodic directions")]
    WallAcrossPeriodic {
        /// Wall name.
        wall: String,
        /// "x" or "y".
        axis: &'static str,
    },
    /// A wall disk names a wall that does not exist.
    #[error("wall disk {wall_disk} lines wall {wall}, but the scene has {walls} walls, expected an index below {walls}")]
    WallDiskWall {
        /// Wall disk index.
        wall_disk: usize,
        /// The wall index it names.
        wall: usize,
        /// Number of walls in the scene.
        walls: usize,
    },
    /// A wall disk's radius is zero or negative.
    #[error("wall disk {wall_disk} has radius {value} m, expected a positive radius")]
    WallDiskRadius {
        /// Wall disk index.
        wall_disk: usize,
        /// The offending radius, m.
        value: f64,
    },
    /// A disk overlaps a wall disk.
    #[error("disk {disk} overlaps wall disk {wall_disk} by {overlap:.3e} m (centres {distance:.6e} m apart, radii sum {contact:.6e} m), expected no overlap")]
    OverlapWallDisk {
        /// Disk index.
        disk: usize,
        /// Wall disk index.
        wall_disk: usize,
        /// Overlap depth, m.
        overlap: f64,
        /// Centre distance, m.
        distance: f64,
        /// Sum of radii, m.
        contact: f64,
    },
    /// A wall with a zero normal.
    #[error("wall '{wall}' has a zero normal, expected a unit normal")]
    WallNormal {
        /// Wall name.
        wall: String,
    },
}

fn finite(what: impl FnOnce() -> String, value: f64) -> Result<(), SceneError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(SceneError::NonFinite {
            what: what(),
            value,
        })
    }
}

fn finite_vec(what: &dyn Fn() -> String, v: Vec2) -> Result<(), SceneError> {
    finite(|| format!("{} x", what()), v.x)?;
    finite(|| format!("{} y", what()), v.y)
}

/// Checks a material's ranges; `owner` names it in the message.
pub(crate) fn validate_material(
    owner: &dyn Fn() -> String,
    m: &Material,
) -> Result<(), SceneError> {
    finite(|| format!("{} eps", owner()), m.eps)?;
    finite(|| format!("{} mu", owner()), m.mu)?;
    finite(|| format!("{} beta0", owner()), m.beta0)?;
    // The ranges are the material's own (Material::check).
    m.check().map_err(|f| SceneError::MaterialRange {
        owner: owner(),
        param: f.param,
        value: f.value,
        expected: f.expected,
    })
}

pub(crate) fn validate(scene: &Scene) -> Result<(), SceneError> {
    finite_vec(&|| "domain min".into(), scene.domain.min)?;
    finite_vec(&|| "domain max".into(), scene.domain.max)?;
    let size = scene.domain.size();
    if size.x <= 0.0 || size.y <= 0.0 {
        return Err(SceneError::Domain {
            width: size.x,
            height: size.y,
        });
    }
    finite_vec(&|| "gravity".into(), scene.gravity)?;
    if let Some(y) = scene.outflow_y {
        finite(|| "outflow level".into(), y)?;
    }
    validate_material(&|| "disk-disk material".into(), &scene.material)?;

    for (k, d) in scene.disks.iter().enumerate() {
        finite_vec(&|| format!("disk {k} position"), d.pos)?;
        finite_vec(&|| format!("disk {k} velocity"), d.vel)?;
        finite(|| format!("disk {k} spin"), d.spin)?;
        finite(|| format!("disk {k} radius"), d.radius())?;
        finite(|| format!("disk {k} mass"), d.mass)?;
        if d.radius() <= 0.0 {
            return Err(SceneError::Radius {
                disk: k,
                value: d.radius(),
            });
        }
        if d.mass <= 0.0 {
            return Err(SceneError::Mass {
                disk: k,
                value: d.mass,
            });
        }
    }

    for w in &scene.walls {
        finite_vec(&|| format!("wall '{}' point", w.name), w.point())?;
        finite_vec(&|| format!("wall '{}' normal", w.name), w.normal())?;
        if w.normal().length_squared() < 0.5 {
            return Err(SceneError::WallNormal {
                wall: w.name.clone(),
            });
        }
        validate_material(&|| format!("wall '{}'", w.name), &w.material)?;
        let n = w.normal();
        for (axis, periodic, comp) in [("x", scene.periodic.x, n.x), ("y", scene.periodic.y, n.y)] {
            if periodic && comp.abs() > 1e-12 {
                return Err(SceneError::WallAcrossPeriodic {
                    wall: w.name.clone(),
                    axis,
                });
            }
        }
        for (k, d) in scene.disks.iter().enumerate() {
            let dist = w.distance(d.pos);
            let pen = d.radius() - dist;
            if pen > CONTACT_TOLERANCE * d.radius() {
                return Err(SceneError::OutsideWall {
                    disk: k,
                    wall: w.name.clone(),
                    penetration: pen,
                    distance: dist,
                    radius: d.radius(),
                });
            }
        }
    }

    let a_max = scene.max_radius();
    for (axis, periodic, length) in [
        ("x", scene.periodic.x, size.x),
        ("y", scene.periodic.y, size.y),
    ] {
        if periodic && length < 4.0 * a_max {
            return Err(SceneError::PeriodTooShort {
                axis,
                length,
                min: 4.0 * a_max,
            });
        }
    }
    check_overlaps(scene, a_max)?;
    check_wall_disks(scene, a_max)
}

/// Checks the wall disks (finite, positive radius, an existing wall) and
/// that no disk overlaps one, with a hash grid of the wall disks whose cell
/// is the largest contact distance: O(N + N_w).
fn check_wall_disks(scene: &Scene, a_max: f64) -> Result<(), SceneError> {
    for (k, w) in scene.wall_disks.iter().enumerate() {
        finite_vec(&|| format!("wall disk {k} position"), w.pos)?;
        finite(|| format!("wall disk {k} radius"), w.radius())?;
        if w.radius() <= 0.0 {
            return Err(SceneError::WallDiskRadius {
                wall_disk: k,
                value: w.radius(),
            });
        }
        if w.wall >= scene.walls.len() {
            return Err(SceneError::WallDiskWall {
                wall_disk: k,
                wall: w.wall,
                walls: scene.walls.len(),
            });
        }
    }
    if scene.wall_disks.is_empty() || scene.disks.is_empty() {
        return Ok(());
    }
    let aw_max = scene
        .wall_disks
        .iter()
        .map(|w| w.radius())
        .fold(0.0, f64::max);
    let mut grid = HashGrid::over(scene, a_max + aw_max);
    for (k, w) in scene.wall_disks.iter().enumerate() {
        grid.insert(k, w.pos);
    }
    let mut near = Vec::new();
    for (i, d) in scene.disks.iter().enumerate() {
        let mut worst: Option<(usize, f64, f64, f64)> = None;
        grid.near(d.pos, 1, &mut near);
        for &k in &near {
            let w = &scene.wall_disks[k];
            let contact = d.radius() + w.radius();
            let distance = scene.separation(d.pos, w.pos).length();
            let overlap = contact - distance;
            if overlap > CONTACT_TOLERANCE * contact && worst.is_none_or(|(k0, ..)| k < k0) {
                worst = Some((k, overlap, distance, contact));
            }
        }
        // Disks in index order, the lowest wall disk for the first offender,
        // so the message does not depend on hash order.
        if let Some((wall_disk, overlap, distance, contact)) = worst {
            return Err(SceneError::OverlapWallDisk {
                disk: i,
                wall_disk,
                overlap,
                distance,
                contact,
            });
        }
    }
    Ok(())
}

/// Finds the first overlapping pair with a hash grid of cell size `2 a_max`:
/// O(N) for any packing.
fn check_overlaps(scene: &Scene, a_max: f64) -> Result<(), SceneError> {
    if scene.disks.len() < 2 {
        return Ok(());
    }
    let mut grid = HashGrid::over(scene, 2.0 * a_max);
    for (k, d) in scene.disks.iter().enumerate() {
        grid.insert(k, d.pos);
    }
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    let mut near = Vec::new();
    for (key, members) in grid.occupied() {
        grid.near_key(key, 1, &mut near);
        for &j in &near {
            for &i in members {
                if i < j {
                    let (a, b) = (&scene.disks[i], &scene.disks[j]);
                    let contact = a.radius() + b.radius();
                    let distance = scene.separation(a.pos, b.pos).length();
                    let overlap = contact - distance;
                    if overlap > CONTACT_TOLERANCE * contact {
                        pairs.push((i, j));
                    }
                }
            }
        }
    }
    // Report the lowest pair so the message does not depend on hash order.
    if let Some(&(i, j)) = pairs.iter().min() {
        let (a, b) = (&scene.disks[i], &scene.disks[j]);
        let contact = a.radius() + b.radius();
        let distance = scene.separation(a.pos, b.pos).length();
        return Err(SceneError::Overlap {
            i,
            j,
            overlap: contact - distance,
            distance,
            contact,
        });
    }
    Ok(())
}

/// What is wrong with a [`PipePacking`](crate::packing::PipePacking), or (never expected) with what it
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
    #[error("the packing generator found no stable site for disk {disk}; expected one always (a disk dropped from above lands on one): an assertion of the packing generator failed, please report it with the run's params.toml")]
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
        /// The tolerance, [`PHI0_TOL`](crate::packing::PHI0_TOL).
        tol: f64,
    },
    /// The final clearing of overlaps did not settle: a bug in this module.
    #[error("the packing generator could not clear the overlaps of disk {disk} in {passes} passes; expected a few: an assertion of the packing generator failed, please report it with the run's params.toml")]
    Stuck {
        /// Index of the disk.
        disk: usize,
        /// Passes made.
        passes: usize,
    },
    /// The generator produced something invalid: a bug in this module.
    #[error("the packing generator produced an invalid scene ({0}); expected a valid one: an assertion of the packing generator failed, please report it with the run's params.toml")]
    Scene(#[from] SceneError),
}
