//! The initial packing fraction `phi0`: the relaxed pile dilated vertically
//! about the floor, the factor found by bisection (the module header of
//! `crate::packing`).

use super::relax::push_apart;
use super::{PipePacking, PHI0_TOL};
use crate::error::PackingError;
use crate::{Vec2, WallDisk};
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
pub(super) fn dilate(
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
