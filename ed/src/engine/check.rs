//! Checks: the overlaps of [`Engine::check`], found by binning the current
//! positions afresh (not through the engine's own cells), the finiteness
//! of a state after a collision, and the collapse guard (docs/ed.md
//! "The collapse guard").

use scene::{Partner, Vec2};

use super::state::{Engine, GuardState, Overlap};
use crate::cells::{Lists, NONE};
use crate::EdError;

impl Engine {
    /// Every overlapping disk pair and disk-wall pair at [`Engine::time`],
    /// with its depth. The search bins the current positions afresh, so it
    /// does not rely on the engine's own cell bookkeeping.
    pub fn check(&self) -> Vec<Overlap> {
        let mut out = Vec::new();
        let n = self.props.len();
        let mut lists = Lists::new(self.grid.len(), n);
        let mut pos = vec![Vec2::ZERO; n];
        let mut coords = vec![[0usize; 2]; n];
        for i in (0..n).filter(|&i| self.active[i]) {
            pos[i] = self.grid.wrap(self.state_at(i).0);
            coords[i] = self.grid.coords_of(pos[i]);
            lists.insert(self.grid.index(coords[i]), i);
            let a = self.kin[i].radius;
            for (w, wall) in self.walls.iter().enumerate().filter(|(_, w)| w.active) {
                let depth = a - (wall.normal.dot(pos[i]) - wall.offset);
                if depth > 0.0 {
                    out.push(Overlap {
                        i,
                        partner: Partner::Wall(w),
                        depth,
                        contact: a,
                    });
                }
            }
        }
        for i in (0..n).filter(|&i| self.active[i]) {
            for dy in -1..=1 {
                let Some((cy, sy)) = self.grid.offset(1, coords[i][1], dy) else {
                    continue;
                };
                for dx in -1..=1 {
                    let Some((cx, sx)) = self.grid.offset(0, coords[i][0], dx) else {
                        continue;
                    };
                    let shift = Vec2::new(sx, sy);
                    let mut j = lists.head[self.grid.index([cx, cy])];
                    while j != NONE {
                        let ju = j as usize;
                        if ju > i {
                            let s = self.kin[i].radius + self.kin[ju].radius;
                            let depth = s - (pos[i] - pos[ju] - shift).length();
                            if depth > 0.0 {
                                out.push(Overlap {
                                    i,
                                    partner: Partner::Disk(ju),
                                    depth,
                                    contact: s,
                                });
                            }
                        }
                        j = lists.next[ju];
                    }
                }
            }
        }
        self.check_wall_disks(&pos, &coords, &mut out);
        // Scene ids, the lower first for pairs, in order of the first disk.
        for o in &mut out {
            o.i = self.id(o.i);
            if let Partner::Disk(j) = o.partner {
                let j = self.id(j);
                (o.i, o.partner) = (o.i.min(j), Partner::Disk(o.i.max(j)));
            }
        }
        out.sort_by_key(|o| o.i);
        out
    }

    #[inline]
    pub(super) fn check_finite(&self, i: usize) -> Result<(), EdError> {
        let k = &self.kin[i];
        if k.pos.is_finite() && k.vel.is_finite() && self.props[i].spin.is_finite() {
            Ok(())
        } else {
            Err(EdError::NonFinite {
                what: "state after a collision",
                particle: self.id(i),
                time: self.now,
            })
        }
    }

    pub(super) fn guard_window(&self) -> u64 {
        let k = self.params.collapse_guard.window_events_per_particle;
        ((k * self.n_active as f64).ceil() as u64).max(64)
    }

    #[inline]
    pub(super) fn tick_guard(&mut self) -> Result<(), EdError> {
        let g = self.params.collapse_guard;
        if !g.enabled {
            return Ok(());
        }
        self.guard.events += 1;
        if self.guard.events < self.guard.window {
            return Ok(());
        }
        let window_s = self.now - self.guard.start;
        let n = self.n_active.max(1);
        let rate_hz = self.guard.events as f64 / (n as f64 * window_s);
        if rate_hz > g.max_event_rate_hz || rate_hz.is_nan() {
            return Err(EdError::InelasticCollapse {
                time: self.now,
                events: self.guard.events,
                n_active: n,
                window_s,
                rate_hz,
                max_rate_hz: g.max_event_rate_hz,
            });
        }
        self.guard = GuardState {
            start: self.now,
            events: 0,
            window: self.guard_window(),
        };
        Ok(())
    }

    /// Adds every disk overlapping a wall disk of an active wall to `out`
    /// (`pos`, `coords`: the fresh binning of [`Engine::check`]).
    pub(super) fn check_wall_disks(
        &self,
        pos: &[Vec2],
        coords: &[[usize; 2]],
        out: &mut Vec<Overlap>,
    ) {
        if !self.wall_disks.any() {
            return;
        }
        for i in (0..self.props.len()).filter(|&i| self.active[i]) {
            for dy in -1..=1 {
                let Some((cy, sy)) = self.grid.offset(1, coords[i][1], dy) else {
                    continue;
                };
                for dx in -1..=1 {
                    let Some((cx, sx)) = self.grid.offset(0, coords[i][0], dx) else {
                        continue;
                    };
                    let shift = Vec2::new(sx, sy);
                    for &k in self.wall_disks.in_cell(self.grid.index([cx, cy])) {
                        let wd = &self.wall_disks.disks[k as usize];
                        let s = self.kin[i].radius + wd.radius();
                        let depth = s - (pos[i] - wd.pos - shift).length();
                        if depth > 0.0 {
                            out.push(Overlap {
                                i,
                                partner: Partner::Wall(wd.wall),
                                depth,
                                contact: s,
                            });
                        }
                    }
                }
            }
        }
    }
}
