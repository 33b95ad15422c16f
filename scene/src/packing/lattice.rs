//! The monodisperse pile: the triangular lattice (the module header of
//! `crate::packing`).

use super::CONTACT_GAP;
use crate::Vec2;

/// The monodisperse triangular lattice: rows of touching disks of diameter
/// `d` (centre spacing `s = d (1 + CONTACT_GAP)`), filled bottom-up from the
/// left wall; odd rows offset by `s/2`, rows `s sqrt(3)/2` apart. A pipe
/// narrower than `1.5 d` holds no offset row: the disks then stack in one
/// column, `s` apart.
pub(super) fn triangular(n: usize, d: f64, width: f64) -> Vec<Vec2> {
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
