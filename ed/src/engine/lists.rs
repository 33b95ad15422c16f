//! Neighbour lists, the engine's side ([`crate::Neighbours::List`],
//! Smallenburg 2022; docs/ed.md "Neighbour search"): linking a disk into
//! the symmetric lists around its shell centre, unlinking it, and the
//! shell exit, which rebuilds its list and evaluates only the new entries.
//! The lists' storage is `list_store.rs`.

use scene::Vec2;

use super::list_store::{shift_code, NB_BITS, NB_MASK};
use super::scan::Best;
use super::state::Engine;
use crate::EdError;

/// Old entries a rebuild remembers to tell the new ones apart (larger
/// lists are scanned whole).
pub(super) const OLD_MAX: usize = 32;

/// A rebuild's old entries and the new ones found.
pub(super) struct Fresh {
    pub(super) old: [u32; OLD_MAX],
    pub(super) n_old: usize,
    pub(super) new: [u32; OLD_MAX],
    pub(super) n_new: usize,
    pub(super) overflow: bool,
}

impl Fresh {
    #[inline]
    pub(super) fn note(&mut self, e: u32) {
        if !self.old[..self.n_old].contains(&e) {
            if self.n_new < OLD_MAX {
                self.new[self.n_new] = e;
                self.n_new += 1;
            } else {
                self.overflow = true;
            }
        }
    }
}

impl Engine {
    /// A shell exit: `i` leaves its old neighbours' lists, takes its
    /// position now (brought into the periodic cell) as its new shell
    /// centre, moves in the shell-centre grid, builds its new list and is
    /// fully re-predicted over it.
    ///
    /// Like a cell crossing, a rebuild keeps the best trajectory event and
    /// evaluates only the disks new to the list: every pair that stays
    /// listed was scanned by whichever of the two was predicted last. (When
    /// the centre wraps across a periodic boundary the image codes change
    /// and the whole list is scanned.)
    pub(super) fn rebuild(&mut self, i: usize) -> Result<(), EdError> {
        let mut old = [0u32; OLD_MAX];
        let n_old = self.nb.list(i).len();
        let keep = n_old <= OLD_MAX;
        if keep {
            old[..n_old].copy_from_slice(self.nb.list(i));
        }
        self.unlink(i);
        let shift = self.grid.image_shift(self.state_at(i).0);
        let keep = keep && shift == Vec2::ZERO;
        self.kin[i].pos -= shift;
        let (r, v) = self.state_at(i);
        let c = self.grid.coords_of(r);
        let cell = self.grid.index(c);
        if cell != self.kin[i].cell as usize {
            self.cell_remove(i);
            self.cell_insert(cell, i)?;
        }
        self.nb.centre[i] = r;
        self.sched[i].coords = c.map(|x| x as u32);
        if !keep {
            self.link(i, r, c, 0, None)?;
            return self.predict(i);
        }
        let mut fresh = Fresh {
            old,
            n_old,
            new: [0; OLD_MAX],
            n_new: 0,
            overflow: false,
        };
        self.link(i, r, c, 0, Some(&mut fresh))?;
        if fresh.overflow {
            return self.predict(i);
        }
        let mut best = Best::keeping(self.sched[i].pend);
        let entries = &fresh.new[..fresh.n_new];
        let a = self.kin[i].radius;
        if self.has_gravity {
            self.scan_entries::<true>(i, r, v, entries, &mut best);
            self.scan_wall_disks_around::<true>(r, v, a, c, &mut best);
        } else {
            self.scan_entries::<false>(i, r, v, entries, &mut best);
            self.scan_wall_disks_around::<false>(r, v, a, c, &mut best);
        }
        self.schedule(i, r, v, &best)
    }

    /// Adds to `i`'s list (and `i` to theirs) every disk `j >= min_j`,
    /// `j != i`, of the shell-centre grid around cell `c` that meets the
    /// list criterion with `i`'s centre `r`.
    /// With `fresh`, the entries not among `fresh.old` are also collected in
    /// `fresh.new`.
    pub(super) fn link(
        &mut self,
        i: usize,
        r: Vec2,
        c: [usize; 2],
        min_j: usize,
        mut fresh: Option<&mut Fresh>,
    ) -> Result<(), EdError> {
        let ai = self.kin[i].radius;
        let reach = Vec2::splat(self.nb.reach);
        let (stencil, m) = self.stencil(c);
        for &(cell, s) in &stencil[..m] {
            let code = shift_code(s);
            for &j in self.cells.members(cell) {
                let ju = j as usize;
                let k = &self.kin[ju];
                if ju != i && ju >= min_j {
                    let d = r - (self.nb.centre[ju] + s);
                    let out = (d.abs() - reach).max(Vec2::ZERO);
                    let contact = ai + k.radius;
                    if out.length_squared() < contact * contact {
                        let e = j | code << NB_BITS;
                        if let Some(f) = fresh.as_deref_mut() {
                            f.note(e);
                        }
                        let full = !self.nb.push(i, e)
                            || !self.nb.push(ju, i as u32 | (8 - code) << NB_BITS);
                        if full {
                            return Err(EdError::NeighbourListFull {
                                particle: self.id(i),
                                capacity: self.nb.cap,
                                time: self.now,
                            });
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Takes `i` out of its neighbours' lists and empties its own.
    pub(super) fn unlink(&mut self, i: usize) {
        let (base, n) = (i * self.nb.lines * 16, self.nb.list(i).len());
        for k in 0..n {
            let j = self.nb.flat()[base + 1 + k] & NB_MASK;
            self.nb.remove_all(j as usize, i as u32);
        }
        self.nb.clear(i);
    }
}
