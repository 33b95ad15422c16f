//! The storage of the neighbour lists ([`crate::Neighbours::List`],
//! Smallenburg 2022; docs/ed.md "Neighbour search"): one run of cache lines
//! per disk, entries that carry the partner's index and its periodic image
//! code, and the image shift of each code. The engine's side of the lists
//! (linking, the shell exit) is `lists.rs`.

use scene::Vec2;

use crate::cells::Grid;
use crate::mem::huge_vec;

/// Bits of a neighbour entry holding the index; the image code sits above.
pub(super) const NB_BITS: u32 = 28;

/// Mask of the index part of a neighbour entry.
pub(super) const NB_MASK: u32 = (1 << NB_BITS) - 1;

/// The image code of a shift (each component `-period`, `0` or `+period`):
/// `(sx + 1) + 3 (sy + 1)` with `sx, sy` the signs; `8 - code` is the
/// opposite shift's.
#[inline]
pub(super) fn shift_code(s: Vec2) -> u32 {
    let sign = |x: f64| -> u32 {
        if x > 0.0 {
            2
        } else if x < 0.0 {
            0
        } else {
            1
        }
    };
    sign(s.x) + 3 * sign(s.y)
}

/// The largest neighbour-list capacity the engine accepts (entries per
/// disk; 64 cache lines): radii up to about 12 times apart at shell 0.1.
pub(super) const MAX_LIST_CAP: usize = 1023;

/// The image shift of each code of [`shift_code`] on `grid`.
pub(super) fn image_shifts(grid: &Grid) -> [Vec2; 9] {
    let mut shifts = [Vec2::ZERO; 9];
    for (code, s) in shifts.iter_mut().enumerate() {
        let (sx, sy) = ((code % 3) as f64 - 1.0, (code / 3) as f64 - 1.0);
        *s = Vec2::new(sx * grid.period(0), sy * grid.period(1));
    }
    shifts
}

/// One cache line of neighbour entries.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
pub(super) struct Line(pub(super) [u32; 16]);

/// Neighbour lists with a shell (Smallenburg 2022), [`crate::Neighbours::List`].
///
/// Disk `i`'s list holds every disk `j` (with its periodic image) that can
/// touch `i` while both stay in their square shells of half-width `delta`
/// around their centres `c`: the distance from `c_i - c_j` to the square
/// `[-2 delta, 2 delta]^2` is below `a_i + a_j`. The lists are symmetric;
/// a rebuild removes `i` from its old neighbours' lists and adds it to the
/// new ones'. Each list is `lines` cache lines: the length, then entries
/// `j | code << NB_BITS` (see [`shift_code`]).
#[derive(Debug, Clone, Default)]
pub(super) struct NbLists {
    /// Shell half-width, m.
    pub(super) delta: f64,
    /// Twice the shell half-width with a round-off margin, m: the criterion.
    pub(super) reach: f64,
    /// Lines per list.
    pub(super) lines: usize,
    /// Entries per list.
    pub(super) cap: usize,
    pub(super) data: Vec<Line>,
    /// Each disk's shell centre: its position at its last rebuild, in its
    /// own frame. (Its link in the shell-centre grid is `Kin::next`.)
    pub(super) centre: Vec<Vec2>,
    /// Image shift per code.
    pub(super) shifts: [Vec2; 9],
}

impl NbLists {
    /// Empty lists for `n` disks of capacity `cap` entries (rounded up to
    /// whole cache lines less the length word), shell half-width `delta`
    /// and criterion `reach`, on `grid`'s periodic images.
    pub(super) fn new(delta: f64, reach: f64, cap: usize, n: usize, grid: &Grid) -> Self {
        let lines = (cap + 1).div_ceil(16);
        NbLists {
            delta,
            reach,
            lines,
            cap: lines * 16 - 1,
            data: huge_vec(n * lines, Line([0; 16])),
            centre: huge_vec(n, Vec2::ZERO),
            shifts: image_shifts(grid),
        }
    }

    #[inline(always)]
    pub(super) fn flat(&self) -> &[u32] {
        // SAFETY: `Line` is `repr(C)` over `[u32; 16]` with size 64 and
        // alignment 64, so `len` lines are exactly `16 len` contiguous,
        // initialised `u32`s.
        unsafe {
            std::slice::from_raw_parts(self.data.as_ptr().cast::<u32>(), self.data.len() * 16)
        }
    }

    #[inline(always)]
    pub(super) fn flat_mut(&mut self) -> &mut [u32] {
        // SAFETY: as in `flat`, with the unique borrow of `data`.
        unsafe {
            std::slice::from_raw_parts_mut(
                self.data.as_mut_ptr().cast::<u32>(),
                self.data.len() * 16,
            )
        }
    }

    /// Disk `i`'s entries.
    #[inline(always)]
    pub(super) fn list(&self, i: usize) -> &[u32] {
        let base = i * self.lines * 16;
        let f = self.flat();
        let n = f[base] as usize;
        &f[base + 1..base + 1 + n]
    }

    /// Appends an entry to `i`'s list; `false` if it is full.
    #[inline]
    pub(super) fn push(&mut self, i: usize, e: u32) -> bool {
        let (base, cap) = (i * self.lines * 16, self.cap);
        let f = self.flat_mut();
        let n = f[base] as usize;
        if n >= cap {
            return false;
        }
        f[base + 1 + n] = e;
        f[base] = n as u32 + 1;
        true
    }

    /// Removes every entry naming `j` from `i`'s list (swap with the last).
    #[inline]
    pub(super) fn remove_all(&mut self, i: usize, j: u32) {
        let base = i * self.lines * 16;
        let f = self.flat_mut();
        let mut n = f[base] as usize;
        let mut k = 0;
        while k < n {
            if f[base + 1 + k] & NB_MASK == j {
                n -= 1;
                f[base + 1 + k] = f[base + 1 + n];
            } else {
                k += 1;
            }
        }
        f[base] = n as u32;
    }

    /// Empties `i`'s list.
    #[inline]
    pub(super) fn clear(&mut self, i: usize) {
        let base = i * self.lines * 16;
        self.flat_mut()[base] = 0;
    }
}
