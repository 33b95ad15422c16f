//! Cell crossings (cell list, docs/ed.md "Neighbour search"): a disk moves
//! to the next cell, its position shifts into the new cell's frame, and
//! only the three newly adjacent cells are scanned; its best trajectory
//! event is kept.

use scene::Vec2;

use super::scan::Best;
use super::state::{Crossing, Engine};
use crate::predict::PairScan;
use crate::EdError;

impl Engine {
    /// A cell crossing: move lists, shift into the new cell's frame, scan
    /// only the newly adjacent cells, keep the best trajectory event.
    pub(super) fn cross(&mut self, i: usize, c: Crossing) -> Result<(), EdError> {
        self.stats.cell_crossings += 1;
        let a = c.axis as usize;
        let b = 1 - a;
        let old = self.coords(i);
        let Some((k, shift)) = self.grid.step(a, old[a], c.forward) else {
            // Never predicted through an open edge; be defensive anyway.
            return self.predict(i);
        };
        self.kin[i].pos[a] -= shift;
        let mut coords = old;
        coords[a] = k;
        let cell = self.grid.index(coords);
        self.cell_remove(i);
        self.cell_insert(cell, i)?;
        self.sched[i].coords = coords.map(|x| x as u32);

        let (r, v) = self.state_at(i);
        let mut best = Best::keeping(self.sched[i].pend);
        let mut pairs = PairScan::new(self.now, best.pend.time);
        let [n_a, n_b] = [self.grid.n[a], self.grid.n[b]];
        let next = if c.forward { k + 1 } else { k.wrapping_sub(1) };
        if next < n_a && coords[b] >= 1 && coords[b] + 1 < n_b && !self.wall_disks.any() {
            self.scan_new_line(i, (r, v), a, next, coords[b], &mut pairs, &mut best);
        } else if let Some((ka, sa)) = self.grid.step(a, k, c.forward) {
            self.scan_new_row(i, (r, v), a, (ka, sa), coords[b], &mut pairs, &mut best);
        }
        self.schedule(i, r, v, &best)
    }

    /// The crossing's scan away from the edges (no wrap, no image shift,
    /// no wall disks: the usual case): the newly adjacent cells are three
    /// in a line, `next` along axis `a` and `cb - 1 ..= cb + 1` along the
    /// other, gathered as one block, in the order of [`Self::scan_new_row`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn scan_new_line(
        &mut self,
        i: usize,
        (r, v): (Vec2, Vec2),
        a: usize,
        next: usize,
        cb: usize,
        pairs: &mut PairScan,
        best: &mut Best,
    ) {
        let mut cc = [0; 2];
        cc[a] = next;
        cc[1 - a] = cb - 1;
        let first = self.grid.index(cc);
        self.fit_scratch(3);
        let n = if a == 0 {
            // A column: one grid row apart.
            self.cells
                .gather_block::<3, 1>(first, self.grid.n[0], &mut self.scratch)
        } else {
            self.cells.gather_block::<1, 3>(first, 1, &mut self.scratch)
        };
        let members = &self.scratch[..n];
        if self.has_gravity {
            self.scan::<true, false>(i, r, v, members, Vec2::ZERO, pairs, best);
        } else {
            self.scan::<false, false>(i, r, v, members, Vec2::ZERO, pairs, best);
        }
    }

    /// The crossing's scan in general: the newly adjacent row (or column)
    /// of up to three cells, at index `ka` along axis `a` with image shift
    /// `sa`, around `cb` along the other axis; gathered when the cells
    /// share one image shift (away from periodic corners), and their wall
    /// disks.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn scan_new_row(
        &mut self,
        i: usize,
        (r, v): (Vec2, Vec2),
        a: usize,
        (ka, sa): (usize, f64),
        cb: usize,
        pairs: &mut PairScan,
        best: &mut Best,
    ) {
        let b = 1 - a;
        let mut row = [(0, Vec2::ZERO); 3];
        let mut m = 0;
        for d in [-1, 0, 1] {
            let Some((kb, sb)) = self.grid.offset(b, cb, d) else {
                continue;
            };
            let mut cc = [0; 2];
            cc[a] = ka;
            cc[b] = kb;
            let mut s = Vec2::ZERO;
            s[a] = sa;
            s[b] = sb;
            row[m] = (self.grid.index(cc), s);
            m += 1;
        }
        let row = &row[..m];
        if row.iter().all(|&(_, s)| s == row[0].1) {
            self.fit_scratch(row.len());
            let mut cells = [0; 3];
            for (k, &(cell, _)) in row.iter().enumerate() {
                cells[k] = cell;
            }
            let n = self.cells.gather(&cells[..m], &mut self.scratch);
            let (members, s) = (&self.scratch[..n], row[0].1);
            if self.has_gravity {
                self.scan::<true, true>(i, r, v, members, s, pairs, best);
            } else {
                self.scan::<false, true>(i, r, v, members, s, pairs, best);
            }
        } else {
            for &(cell, s) in row {
                let members = self.cells.members(cell);
                if self.has_gravity {
                    self.scan::<true, true>(i, r, v, members, s, pairs, best);
                } else {
                    self.scan::<false, true>(i, r, v, members, s, pairs, best);
                }
            }
        }
        for &(cell, s) in row {
            if self.wall_disks.any() {
                let a = self.kin[i].radius;
                if self.has_gravity {
                    self.scan_wall_disks::<true>(r, v, a, cell, s, best);
                } else {
                    self.scan_wall_disks::<false>(r, v, a, cell, s, best);
                }
            }
        }
    }

    /// Puts `i` last in cell `c`.
    pub(super) fn cell_insert(&mut self, c: usize, i: usize) -> Result<(), EdError> {
        if !self.cells.insert(c, i as u32) {
            return Err(EdError::CellFull {
                cell: c,
                max: self.cells.members(c).len(),
                particle: self.id(i),
                time: self.now,
            });
        }
        self.kin[i].cell = c as u32;
        Ok(())
    }

    /// Takes `i` out of its cell.
    pub(super) fn cell_remove(&mut self, i: usize) {
        let found = self.cells.remove(self.kin[i].cell as usize, i as u32);
        debug_assert!(found, "disk {i} missing from its cell {}", self.kin[i].cell);
    }
}
