//! Frames and minimum image: free flight from a disk's own time to now
//! (the delayed state update, docs/model.md section 2), positions kept in
//! the frame of their cell, the minimum-image separation along periodic
//! axes, and the 3 x 3 stencil of cells with their image shifts
//! (docs/ed.md "Cells").

use scene::Vec2;

use super::state::{Engine, Kin};
use crate::cells::Grid;

impl Engine {
    /// Position and velocity of `i` at the current time, without storing.
    #[inline]
    pub(super) fn state_at(&self, i: usize) -> (Vec2, Vec2) {
        self.extrapolate::<true>(&self.kin[i])
    }

    /// Free flight from the particle's own time to now (docs/model.md section
    /// 2); `G = false` skips the gravity terms (only used when `g = 0`).
    #[inline(always)]
    pub(super) fn extrapolate<const G: bool>(&self, k: &Kin) -> (Vec2, Vec2) {
        fly::<G>(k, self.now, self.g, self.half_g)
    }

    /// The record of `j` without a bounds check, for the neighbour scan
    /// (its x86-64 lanes; the portable scan reads checked).
    ///
    /// # Safety
    ///
    /// `j < kin.len()`: true of every cell member (a disk index) and of
    /// every unused slot (the ghost, the last record); checked in debug
    /// builds.
    #[cfg_attr(
        not(all(target_arch = "x86_64", not(feature = "portable"))),
        allow(dead_code)
    )]
    #[inline(always)]
    pub(super) unsafe fn kin_at(&self, j: u32) -> &Kin {
        debug_assert!((j as usize) < self.kin.len(), "member {j} is no record");
        // SAFETY: the caller's precondition.
        unsafe { self.kin.get_unchecked(j as usize) }
    }

    /// Brings `i` up to date (delayed update).
    #[inline]
    pub(super) fn advance(&mut self, i: usize) {
        let (p, v) = self.state_at(i);
        let k = &mut self.kin[i];
        k.pos = p;
        k.vel = v;
        k.t = self.now;
    }

    /// Minimum-image separation along periodic axes (positions are wrapped
    /// to within round-off, so one period at most is off).
    #[inline]
    pub(super) fn min_image(&self, d: Vec2) -> Vec2 {
        min_image(&self.grid, d)
    }

    /// The cell of `i` as (column, row).
    #[inline]
    pub(super) fn coords(&self, i: usize) -> [usize; 2] {
        self.sched[i].coords.map(|x| x as usize)
    }

    /// The 3 x 3 cells around `c` with their image shifts (fewer at open
    /// edges): the array and how many of it are used.
    pub(super) fn stencil(&self, c: [usize; 2]) -> ([(usize, Vec2); 9], usize) {
        let mut out = [(0, Vec2::ZERO); 9];
        let mut m = 0;
        let cols = [-1, 0, 1].map(|d| self.grid.offset(0, c[0], d));
        for dy in [-1, 0, 1] {
            let Some((cy, sy)) = self.grid.offset(1, c[1], dy) else {
                continue;
            };
            for &(cx, sx) in cols.iter().flatten() {
                out[m] = (self.grid.index([cx, cy]), Vec2::new(sx, sy));
                m += 1;
            }
        }
        (out, m)
    }
}

/// Free flight of `k` from its own time to `now` (docs/model.md section 2):
/// position and velocity; `G = false` skips the gravity terms (only used
/// when `g = 0`).
#[inline(always)]
pub(super) fn fly<const G: bool>(k: &Kin, now: f64, g: Vec2, half_g: Vec2) -> (Vec2, Vec2) {
    let dt = now - k.t;
    if G {
        (k.pos + k.vel * dt + half_g * (dt * dt), k.vel + g * dt)
    } else {
        (k.pos + k.vel * dt, k.vel)
    }
}

/// Minimum-image separation along the periodic axes of `grid`
/// (positions are wrapped to within round-off, so one period at most is
/// off).
#[inline]
pub(super) fn min_image(grid: &Grid, mut d: Vec2) -> Vec2 {
    for a in 0..2 {
        if grid.is_periodic(a) {
            let p = grid.period(a);
            if d[a] > 0.5 * p {
                d[a] -= p;
            } else if d[a] < -0.5 * p {
                d[a] += p;
            }
        }
    }
    d
}
