//! Prediction and scheduling: a disk's full prediction (walls, outflow,
//! the 3 x 3 cells or its neighbour list, wall disks), its next cell
//! crossing or shell exit (docs/model.md section 2), and the slot set to
//! the earlier of the two, with the cache hints for the event most likely
//! next (docs/ed.md "Prediction" and "Events and the queue").

use scene::Vec2;

use super::prefetch::prefetch;
use super::scan::Best;
use super::state::{Crossing, Engine, Pend, PendKind, Pending};
use crate::predict::{self, PairScan};
use crate::queue::EventQueue;
use crate::EdError;

impl Engine {
    /// Full prediction of `i`'s next events from its state now.
    pub(super) fn predict(&mut self, i: usize) -> Result<(), EdError> {
        match (self.lists, self.has_gravity) {
            (true, true) => self.predict_list::<true>(i),
            (true, false) => self.predict_list::<false>(i),
            (false, true) => self.predict_with::<true>(i),
            (false, false) => self.predict_with::<false>(i),
        }
    }

    /// The earliest wall hit and outflow of `i` (at `r`, `v` now).
    #[inline(always)]
    pub(super) fn best_trajectory(&self, r: Vec2, v: Vec2, a: f64) -> Best {
        let mut best = Best::keeping(Pending::NONE);
        for (w, wall) in self.walls.iter().enumerate() {
            if wall.active {
                let gap = wall.normal.dot(r) - wall.offset - a;
                if let Some(dt) =
                    predict::wall_time(gap, wall.normal.dot(v), wall.normal.dot(self.g))
                {
                    best.consider(self.now + dt, Pend::Wall(w as u32));
                }
            }
        }
        if let Some(level) = self.outflow_y {
            if let Some(dt) = predict::outflow_time(r.y, v.y, self.g.y, level) {
                best.consider(self.now + dt, Pend::Outflow);
            }
        }
        best
    }

    /// Full prediction over the neighbour list ([`crate::Neighbours::List`]).
    #[inline(always)]
    pub(super) fn predict_list<const G: bool>(&mut self, i: usize) -> Result<(), EdError> {
        let (r, v) = self.extrapolate::<G>(&self.kin[i]);
        let a = self.kin[i].radius;
        let mut best = self.best_trajectory(r, v, a);
        self.scan_entries::<G>(i, r, v, self.nb.list(i), &mut best);
        self.scan_wall_disks_around::<G>(r, v, a, self.coords(i), &mut best);
        self.schedule(i, r, v, &best)
    }

    /// Full prediction over the 3 x 3 cells ([`crate::Neighbours::CellList`]).
    ///
    /// Away from periodic edges the cells' slots are gathered into one
    /// buffer first ([`super::slots::CellSlots::gather`]), so the scan is one loop over
    /// exactly the members, whatever the cells' occupancies.
    #[inline(always)]
    pub(super) fn predict_with<const G: bool>(&mut self, i: usize) -> Result<(), EdError> {
        let (r, v) = self.extrapolate::<G>(&self.kin[i]);
        let a = self.kin[i].radius;
        let mut best = self.best_trajectory(r, v, a);
        let mut pairs = PairScan::new(self.now, best.pend.time);
        let c = self.coords(i);
        if let Some((first, stride)) = self.grid.interior_block(c) {
            self.fit_scratch(9);
            let n = self
                .cells
                .gather_block::<3, 3>(first, stride, &mut self.scratch);
            let members = &self.scratch[..n];
            self.scan::<G, false>(i, r, v, members, Vec2::ZERO, &mut pairs, &mut best);
            if self.wall_disks.any() {
                for q in 0..9 {
                    let cell = first + (q / 3) * stride + q % 3;
                    self.scan_wall_disks::<G>(r, v, a, cell, Vec2::ZERO, &mut best);
                }
            }
        } else {
            let (stencil, m) = self.stencil(c);
            for &(cell, s) in &stencil[..m] {
                let members = self.cells.members(cell);
                self.scan::<G, true>(i, r, v, members, s, &mut pairs, &mut best);
                if self.wall_disks.any() {
                    self.scan_wall_disks::<G>(r, v, a, cell, s, &mut best);
                }
            }
        }
        self.schedule(i, r, v, &best)
    }

    /// Stores the best trajectory event, predicts the next crossing, and
    /// sets the slot to the earlier of the two.
    #[inline(always)]
    pub(super) fn schedule(
        &mut self,
        i: usize,
        r: Vec2,
        v: Vec2,
        best: &Best,
    ) -> Result<(), EdError> {
        let ((dx, fx), (dy, fy)) = if self.has_gravity {
            (self.exit_time(i, 0, r, v), self.exit_time(i, 1, r, v))
        } else {
            let ([lo_x, hi_x], [lo_y, hi_y]) = if self.lists {
                (self.exit_bounds(i, 0), self.exit_bounds(i, 1))
            } else {
                // The cell read once for both axes.
                let [cx, cy] = self.sched[i].coords;
                let ((lx, hx), (ly, hy)) = (
                    self.grid.bounds(0, cx as usize),
                    self.grid.bounds(1, cy as usize),
                );
                ([lx, hx], [ly, hy])
            };
            predict::linear_exits(r, v, Vec2::new(lo_x, lo_y), Vec2::new(hi_x, hi_y))
        };
        let (tx, ty) = (self.now + dx, self.now + dy);
        // The earlier axis (x on ties), chosen by selects.
        let use_y = ty < tx;
        let cross = Crossing {
            time: if use_y { ty } else { tx },
            axis: u8::from(use_y),
            forward: if use_y { fy } else { fx },
        };
        let nan = best.nan | tx.is_nan() | ty.is_nan();
        if nan {
            return Err(EdError::NonFinite {
                what: "predicted event time",
                particle: self.id(i),
                time: self.now,
            });
        }
        let sc = &mut self.sched[i];
        sc.pend = best.pend;
        sc.cross = cross;
        self.queue.set_hot(i, best.pend.time.min(cross.time));
        self.prefetch_next();
        Ok(())
    }

    /// The bounds of `i`'s cell (or shell) along axis `a`.
    #[inline(always)]
    pub(super) fn exit_bounds(&self, i: usize, a: usize) -> [f64; 2] {
        if self.lists {
            let (x, d) = (self.nb.centre[i][a], self.nb.delta);
            [x - d, x + d]
        } else {
            let (lo, hi) = self.grid.bounds(a, self.sched[i].coords[a] as usize);
            [lo, hi]
        }
    }

    /// Time until `i` (at `r`, `v` now, under gravity) leaves its cell (or
    /// shell) along axis `a`, and whether forwards.
    #[inline(always)]
    pub(super) fn exit_time(&self, i: usize, a: usize, r: Vec2, v: Vec2) -> (f64, bool) {
        let [lo, hi] = self.exit_bounds(i, a);
        if self.g[a] == 0.0 {
            predict::linear_exit_or_inf(r[a], v[a], lo, hi)
        } else {
            predict::interval_exit(r[a], v[a], self.g[a], lo, hi).unwrap_or((f64::INFINITY, false))
        }
    }

    /// Asks the cache for the records of the particle the queue will most
    /// likely pop next (its root): a pure hint, results do not depend on it.
    /// Called after every reschedule, so after the first of a pair
    /// collision's two predictions the fetch overlaps the second.
    #[inline(always)]
    pub(super) fn prefetch_next(&self) {
        if let Some(s) = self.queue.peek_hint() {
            if let (Some(sc), Some(k), Some(p)) =
                (self.sched.get(s), self.kin.get(s), self.props.get(s))
            {
                prefetch(sc);
                prefetch(k);
                prefetch(p);
                if self.lists {
                    if let Some(l) = self.nb.data.get(s * self.nb.lines) {
                        prefetch(l);
                    }
                }
            }
        }
    }

    /// The second stage: the partner of the next particle's pair event
    /// (reads the next particle's record, fetched by [`Self::prefetch_next`]).
    #[inline(always)]
    pub(super) fn prefetch_partner(&self) {
        if let Some(s) = self.queue.peek_hint() {
            if let Some(sc) = self.sched.get(s) {
                if sc.pend.kind == PendKind::Pair {
                    let j = sc.pend.a as usize;
                    if let (Some(k), Some(p)) = (self.kin.get(j), self.props.get(j)) {
                        prefetch(k);
                        prefetch(p);
                    }
                }
                if self.lists {
                    return;
                }
                // The slots of the next particle's 3 x 3 stencil, the
                // middle cell of each row (wrapped rows; at an open edge a
                // wrong row is a wasted hint, nothing more).
                let [nx, ny] = self.grid.n;
                let [cx, cy] = sc.coords.map(|x| x as usize);
                // The rows below and above, wrapped by selects (no
                // division: the coordinates are already inside the grid).
                let below = if cy == 0 { ny - 1 } else { cy - 1 };
                let above = if cy + 1 >= ny { 0 } else { cy + 1 };
                for y in [below, cy, above] {
                    self.cells.prefetch(y * nx + cx);
                }
            }
        }
    }
}
