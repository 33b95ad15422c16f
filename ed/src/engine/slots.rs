//! The members of each cell in a fixed number of slots per cell.
//!
//! A neighbour scan reads the 3 x 3 cells around a disk. With one linked
//! list per cell it has to walk each list, and an empty cell (more than
//! half of them at packing fraction 0.5 with cells one diameter wide: the
//! mean occupancy is `4 phi / pi = 0.64`, so `exp(-0.64) = 0.53` are
//! empty) still costs a step. Here every cell owns `cap` consecutive
//! slots (a multiple of four, so a cell is copied as whole 16-byte
//! chunks) and a count: a scan copies the 3 x 3 cells' slots into one
//! buffer without a branch, advancing by each count, and then evaluates
//! exactly the members, in one loop.
//!
//! The capacity starts at Oler's bound (N. Oler, Acta Math. 105, 19
//! (1961); J. H. Folkman and R. L. Graham, Canad. Math. Bull. 12, 745
//! (1969)) on the points with mutual distances at least `delta` in a convex
//! region of area `A` and perimeter `P`, `N <= 2 A / (sqrt(3) delta^2) +
//! P / (2 delta) + 1`, for a cell of the grid and `delta` the smallest
//! distance two members' reference points can have: for cell lists the
//! smallest contact distance; for the grid of shell centres that less
//! the `2 sqrt(2) delta_shell` by which two centres may be closer than
//! their disks. (One diameter wide cells: 4 for equal disks.) It is
//! limited to 16 (cells much wider than the disks, as in a dilute scene
//! on a capped grid), and a full cell doubles every cell's slots: a
//! rare copy that keeps each cell's order, so the physics never depends
//! on the capacity. Doubling stops at [`SLOTS_PER_CELL`] slots a cell on
//! average plus [`SLOTS_EXTRA`] in all (about 256 bytes a cell and
//! 4 MB), so a crowded cell of a very wide grid cannot take the memory of
//! the whole grid many times over; a cell that would need more refuses
//! its new member (the engine's `CellFull` error). Only a scene so dilute
//! that its capped grid has cells many diameters wide, with its disks
//! crowding into one of them, gets there.
//!
//! Order inside a cell: a new member goes last; a removed one is
//! replaced by the last. The order decides only exact ties between
//! candidates' times (the earlier in scan order wins); checkpoints keep
//! it.

use super::prefetch::prefetch;
use crate::mem::huge_vec;

/// The most members a cell can hold.
pub(super) const MAX_MEMBERS: usize = u16::MAX as usize;

/// Slots a cell may have on average when the capacity doubles.
const SLOTS_PER_CELL: usize = 64;

/// Slots beyond [`SLOTS_PER_CELL`] a cell that the capacity may reach in all.
const SLOTS_EXTRA: usize = 1 << 20;

/// The most slots a cell starts with (see the module docs).
const START_MAX: usize = 16;

/// Fixed-capacity member arrays for every cell of a grid.
#[derive(Debug, Clone)]
pub(super) struct CellSlots {
    /// Chunks of four slots per cell.
    chunks: usize,
    /// `chunks` chunks per cell, cell after cell; unused slots hold `fill`.
    slot: Vec<[u32; 4]>,
    /// Members per cell (at most [`MAX_MEMBERS`]).
    count: Vec<u16>,
    /// The value of unused slots (the ghost index: any valid record).
    fill: u32,
}

/// Oler's bound on the number of points at mutual distances of at least
/// `delta` in a `w` x `h` rectangle (`usize::MAX` for `delta <= 0` or an
/// unbounded rectangle).
pub(super) fn oler_bound(w: f64, h: f64, delta: f64) -> usize {
    if !(delta > 0.0 && w.is_finite() && h.is_finite()) {
        return usize::MAX;
    }
    let n = 2.0 * w * h / (3f64.sqrt() * delta * delta) + 2.0 * (w + h) / (2.0 * delta) + 1.0;
    if n < 1e9 {
        n.floor() as usize
    } else {
        usize::MAX
    }
}

impl CellSlots {
    /// `n_cells` empty cells of at least `cap` slots (rounded up to a
    /// multiple of four, at most [`START_MAX`] to start with).
    pub fn new(n_cells: usize, cap: usize, fill: u32) -> Self {
        let chunks = cap.clamp(1, START_MAX).div_ceil(4);
        Self {
            chunks,
            slot: huge_vec(n_cells * chunks, [fill; 4]),
            count: huge_vec(n_cells, 0),
            fill,
        }
    }

    /// Slots per cell.
    pub fn capacity(&self) -> usize {
        4 * self.chunks
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.count.len()
    }

    /// The members of cell `c`, in order.
    #[inline(always)]
    pub fn members(&self, c: usize) -> &[u32] {
        let n = self.count[c] as usize;
        &self.slot[c * self.chunks..(c + 1) * self.chunks].as_flattened()[..n]
    }

    /// Copies the slots of `cells` into `buf`, each cell's after the
    /// previous cell's members, and returns the number of members: every
    /// cell is copied whole (four slots at a time), so there is no branch
    /// on the counts. `buf` must hold `cells.len() * capacity()` entries.
    #[inline(always)]
    pub fn gather(&self, cells: &[usize], buf: &mut [u32]) -> usize {
        let chunks = self.chunks;
        assert!(
            buf.len() >= cells.len() * 4 * chunks && self.slot.len() == self.count.len() * chunks
        );
        let dst = buf.as_mut_ptr();
        let mut n = 0;
        if chunks == 1 {
            // The usual case (one chunk a cell): one 16-byte copy a cell.
            // One range check for all the cells instead of two per cell
            // (`count[c]`, `slot[c]`): the largest index, found with
            // conditional moves, against the number of cells.
            let top = cells.iter().fold(0, |a, &c| a.max(c));
            assert!(cells.is_empty() || top < self.count.len());
            let (count, slot) = (self.count.as_ptr(), self.slot.as_ptr());
            for &c in cells {
                // SAFETY: `c <= top < count.len() = slot.len()` (asserted,
                // `chunks = 1`), so both reads are in bounds; the write
                // ends by `4 * cells.len() <= buf.len()` (asserted): before
                // cell number `q`, `n <= 4 q` (counts are at most 4).
                unsafe {
                    let (m, s) = (*count.add(c) as usize, *slot.add(c));
                    dst.add(n).cast::<[u32; 4]>().write_unaligned(s);
                    n += m;
                }
            }
            return n;
        }
        let src = self.slot.as_ptr().cast::<u32>();
        for &c in cells {
            let m = self.count[c] as usize;
            for k in 0..chunks {
                // SAFETY: `self.count[c]` checked `c < len`, so the chunk
                // `c * chunks + k` is inside `slot` (asserted length). Each
                // count is at most `4 * chunks` (`insert` grows first), so
                // before cell number `q` of `cells` `n <= 4 * chunks * q`
                // and the write ends by `4 * chunks * cells.len()`, inside
                // `buf` (asserted). The regions are distinct allocations.
                unsafe {
                    std::ptr::copy_nonoverlapping(
                        src.add(4 * (c * chunks + k)),
                        dst.add(n + 4 * k),
                        4,
                    );
                }
            }
            n += m;
        }
        n
    }

    /// [`CellSlots::gather`] of the `R` x `C` block of cells `first + r *
    /// stride + k` (`r < R`, `k < C`, row by row; at most nine cells), as
    /// [`crate::cells::Grid::interior_block`] gives a 3 x 3 stencil: one
    /// range check for the whole block (its last cell) and no array of
    /// cells. `buf` must hold `R * C * capacity()` entries.
    #[inline(always)]
    pub fn gather_block<const R: usize, const C: usize>(
        &self,
        first: usize,
        stride: usize,
        buf: &mut [u32],
    ) -> usize {
        const { assert!(R * C <= 9 && R > 0 && C > 0) };
        if self.chunks != 1 {
            let mut cells = [0; 9];
            for (q, c) in cells[..R * C].iter_mut().enumerate() {
                *c = first + (q / C) * stride + q % C;
            }
            return self.gather(&cells[..R * C], buf);
        }
        let last = stride
            .checked_mul(R - 1)
            .and_then(|s| s.checked_add(first))
            .and_then(|s| s.checked_add(C - 1));
        assert!(
            last.is_some_and(|l| l < self.count.len())
                && self.slot.len() == self.count.len()
                && buf.len() >= 4 * R * C
        );
        let (count, slot, dst) = (self.count.as_ptr(), self.slot.as_ptr(), buf.as_mut_ptr());
        let mut n = 0;
        for r in 0..R {
            for k in 0..C {
                let c = first + r * stride + k;
                // SAFETY: `c <= first + (R - 1) stride + C - 1 < count.len()
                // = slot.len()` (asserted, without overflow), so both reads
                // are in bounds; with one chunk a cell every count is at
                // most 4, so before the `q`-th cell `n <= 4 q` and the
                // write ends by `4 R C <= buf.len()` (asserted).
                unsafe {
                    let (m, s) = (*count.add(c) as usize, *slot.add(c));
                    dst.add(n).cast::<[u32; 4]>().write_unaligned(s);
                    n += m;
                }
            }
        }
        n
    }

    /// Asks the cache for cell `c`'s count and first slots (a hint; any
    /// `c` is allowed).
    #[inline(always)]
    pub fn prefetch(&self, c: usize) {
        if let (Some(n), Some(s)) = (self.count.get(c), self.slot.get(c * self.chunks)) {
            prefetch(n);
            prefetch(s);
        }
    }

    /// Puts `i` last in cell `c` (doubling every cell's slots if `c` is
    /// full). Returns false, changing nothing, if the cell already holds
    /// [`MAX_MEMBERS`] or would need more slots than the memory bound
    /// allows (see the module docs).
    #[must_use]
    pub fn insert(&mut self, c: usize, i: u32) -> bool {
        let n = self.count[c] as usize;
        if n == MAX_MEMBERS {
            return false;
        }
        if n == self.capacity() {
            let doubled = 2 * self.slot.len() * 4;
            if doubled > SLOTS_PER_CELL * self.len() + SLOTS_EXTRA {
                return false;
            }
            self.grow();
        }
        self.slot[c * self.chunks..(c + 1) * self.chunks].as_flattened_mut()[n] = i;
        self.count[c] += 1;
        true
    }

    /// Takes `i` out of cell `c` (the last member fills its slot).
    /// Returns false if `i` is not there.
    pub fn remove(&mut self, c: usize, i: u32) -> bool {
        let n = self.count[c] as usize;
        let fill = self.fill;
        let s = self.slot[c * self.chunks..(c + 1) * self.chunks].as_flattened_mut();
        let Some(k) = s[..n].iter().position(|&j| j == i) else {
            return false;
        };
        s[k] = s[n - 1];
        s[n - 1] = fill;
        self.count[c] -= 1;
        true
    }

    /// Doubles every cell's slots, keeping each cell's members in order.
    #[cold]
    fn grow(&mut self) {
        let chunks = 2 * self.chunks;
        let mut slot = huge_vec(self.len() * chunks, [self.fill; 4]);
        for c in 0..self.len() {
            slot[c * chunks..c * chunks + self.chunks]
                .copy_from_slice(&self.slot[c * self.chunks..(c + 1) * self.chunks]);
        }
        self.slot = slot;
        self.chunks = chunks;
    }

    /// Every cell's members, cell after cell (for checkpoints).
    pub fn to_lists(&self) -> Vec<Vec<u32>> {
        (0..self.len()).map(|c| self.members(c).to_vec()).collect()
    }

    /// Cells holding `lists` in order, with room for `cap` slots each (at
    /// least the longest list); `None` if a list is longer than
    /// [`CellSlots::insert`] allows.
    pub fn from_lists(lists: &[Vec<u32>], cap: usize, fill: u32) -> Option<Self> {
        let mut s = Self::new(lists.len(), cap, fill);
        for (c, l) in lists.iter().enumerate() {
            for &i in l {
                if !s.insert(c, i) {
                    return None;
                }
            }
        }
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn oler_bound_for_unit_cells() {
        // Equal disks in cells one diameter wide (a little more, as the
        // grid makes them): at most 4 centres (the corners), and Oler's
        // bound gives 4.
        assert_eq!(oler_bound(1.0027, 1.0027, 1.0 - 1e-6), 4);
        // Half as close: more room, a larger bound.
        assert!(oler_bound(1.0, 1.0, 0.5) > 4);
        assert_eq!(oler_bound(f64::INFINITY, 1.0, 1.0), usize::MAX);
        assert_eq!(oler_bound(1.0, 1.0, 0.0), usize::MAX);
    }

    #[test]
    fn insert_remove_gather_and_grow() {
        let fill = 99;
        let mut s = CellSlots::new(3, 4, fill);
        for i in 0..4 {
            assert!(s.insert(1, i));
        }
        assert_eq!(s.members(1), &[0, 1, 2, 3]);
        // One chunk a cell: the gather's fast path.
        let mut buf = [0u32; 12];
        assert_eq!(s.gather(&[1, 0, 2], &mut buf), 4);
        assert_eq!(&buf[..4], &[0, 1, 2, 3]);
        // A fifth member doubles the slots and keeps the order.
        assert!(s.insert(1, 4));
        assert_eq!(s.capacity(), 8);
        assert_eq!(s.members(1), &[0, 1, 2, 3, 4]);
        assert!(s.remove(1, 1));
        assert_eq!(s.members(1), &[0, 4, 2, 3]);
        assert!(!s.remove(1, 1));
        assert!(s.insert(2, 7));
        let mut buf = [0u32; 24];
        let n = s.gather(&[0, 1, 2], &mut buf);
        assert_eq!(&buf[..n], &[0, 4, 2, 3, 7]);
        // The block form gathers the same as the list of its cells.
        let mut grid = CellSlots::new(16, 4, fill);
        for (c, i) in [
            (0, 1),
            (1, 2),
            (1, 3),
            (5, 4),
            (6, 5),
            (9, 6),
            (10, 7),
            (10, 8),
        ] {
            assert!(grid.insert(c, i));
        }
        let (mut a, mut b) = ([0u32; 36], [0u32; 36]);
        let na = grid.gather_block::<3, 3>(1, 4, &mut a);
        let nb = grid.gather(&[1, 2, 3, 5, 6, 7, 9, 10, 11], &mut b);
        assert_eq!((na, &a[..na]), (nb, &b[..nb]));
        assert_eq!(&a[..na], &[2, 3, 4, 5, 6, 7, 8]);
        // A column (cells 2, 6, 10) and a row (cells 9, 10, 11).
        let n = grid.gather_block::<3, 1>(2, 4, &mut a);
        assert_eq!(&a[..n], &[5, 7, 8]);
        let n = grid.gather_block::<1, 3>(9, 4, &mut a);
        assert_eq!(&a[..n], &[6, 7, 8]);
        // The unused slots hold the fill value.
        assert_eq!(s.slot[2 * s.chunks], [7, fill, fill, fill]);
        let back = CellSlots::from_lists(&s.to_lists(), 4, fill).unwrap();
        assert_eq!(back.to_lists(), s.to_lists());
        assert_eq!(back.capacity(), 4);
        // A full cell refuses a member and stays as it was.
        let mut full =
            CellSlots::from_lists(&[(0..MAX_MEMBERS as u32).collect()], 4, fill).unwrap();
        assert!(!full.insert(0, 7));
        assert_eq!(full.members(0).len(), MAX_MEMBERS);
        assert!(CellSlots::from_lists(&[(0..=MAX_MEMBERS as u32).collect()], 4, fill).is_none());
        // The memory bound: 10 000 cells may grow to 64 slots a cell on
        // average plus 2^20 in all, i.e. about 169 slots a cell, which
        // doubling reaches as 128: one cell takes 128 members and refuses
        // the 129th, unchanged.
        let mut wide = CellSlots::new(10_000, 4, fill);
        for i in 0..128 {
            assert!(wide.insert(3, i), "member {i}");
        }
        assert_eq!(wide.capacity(), 128);
        assert!(!wide.insert(3, 128));
        assert_eq!(wide.members(3).len(), 128);
    }
}
