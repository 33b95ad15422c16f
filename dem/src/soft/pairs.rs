//! The Verlet list and the contact histories it carries: its rebuild after
//! a detection, and the contacts that end when they separate (their last
//! kick's work), when a disk leaves through the outflow or when a wall is
//! removed.

use super::forces::{closing_work, pending_work};
use super::{report, summary, Pair, Soft};
use crate::detect::{key, Other};
use crate::DemError;
use scene::Vec2;

impl Soft {
    /// Runs rapier's detection at the current positions and rebuilds the
    /// Verlet list, carrying every live contact's history over.
    pub(super) fn redetect(&mut self) {
        for &k in &self.alive_ids {
            let p = self.wrap(self.kin[k].pos);
            self.kin[k].pos = p;
            self.body[k].disp = Vec2::ZERO;
        }
        let pos: Vec<Vec2> = self.kin.iter().map(|k| k.pos).collect();
        let mut keys = std::mem::take(&mut self.keys);
        self.detector.detect(&pos, &mut keys);
        let old_pairs = std::mem::take(&mut self.pairs);
        let old_hist = std::mem::take(&mut self.hist);
        let mut pairs = Vec::with_capacity(keys.len() + 8);
        let mut hist = Vec::with_capacity(keys.len() + 8);
        let mut o = old_pairs.iter().zip(&old_hist).peekable();
        for &(i, partner) in &keys {
            let k = key(i, partner);
            let mut contact = None;
            while let Some(&(p, c)) = o.peek() {
                let pk = key(p.i, p.partner);
                if pk < k {
                    // A live contact the detection no longer reports (only
                    // possible with a zero skin): keep it so its end is seen.
                    if p.live {
                        pairs.push(*p);
                        hist.push(*c);
                    }
                    o.next();
                } else {
                    if pk == k {
                        contact = p.live.then_some(*c);
                        o.next();
                    }
                    break;
                }
            }
            let present = match partner {
                Other::Disk(_) => true,
                Other::Wall(w) => self.walls[w].present,
                Other::WallDisk(k) => self.wall_disks[k].present,
            };
            if !present {
                continue;
            }
            let iu = i as usize;
            // Walls and wall disks: a partner of infinite mass, m_ij = m_i.
            let m_ij = match partner {
                Other::Disk(j) => self.mass[iu] * self.mass[j] / (self.mass[iu] + self.mass[j]),
                Other::Wall(_) | Other::WallDisk(_) => self.mass[iu],
            };
            pairs.push(Pair {
                i,
                live: contact.is_some(),
                partner,
                m_ij,
            });
            hist.push(contact.unwrap_or_default());
        }
        for (p, c) in o {
            if p.live {
                pairs.push(*p);
                hist.push(*c);
            }
        }
        // The merge of two lists in key order is in key order.
        debug_assert!(pairs
            .windows(2)
            .all(|w| key(w[0].i, w[0].partner) < key(w[1].i, w[1].partner)));
        self.pairs = pairs;
        self.hist = hist;
        self.keys = keys;
    }

    /// Adds the work of their last closing kick to the contacts that ended
    /// this step, now that the velocities after it are known, and reports
    /// them.
    pub(super) fn finish_ended(&mut self) {
        let half = 0.5 * self.dt;
        for (i, partner, mut c, t_end) in self.finishing.drain(..) {
            let iu = i as usize;
            c.work += closing_work(half, &self.body, &self.kin, iu, partner, c.close_prev);
            let partner = report(&self.wall_disks, partner);
            self.ended.push(summary(iu, partner, &c, t_end));
        }
    }

    /// Removes disk `k` (fell through the outflow) and ends its contacts.
    /// Called within a step, after the opening kick.
    pub(super) fn exit(&mut self, k: usize) {
        self.alive[k] = false;
        self.detector.remove_disk(k);
        let time = self.time;
        let half = 0.5 * self.dt;
        let (kin, sums, wall_disks) = (&self.kin, &self.sums, &self.wall_disks);
        let ended = &mut self.ended;
        let mut kept = 0;
        for idx in 0..self.pairs.len() {
            let p = self.pairs[idx];
            let involved = p.i as usize == k || p.partner == Other::Disk(k);
            if involved {
                if p.live {
                    let i = p.i as usize;
                    let mut c = self.hist[idx];
                    let other = match p.partner {
                        Other::Disk(j) => Some((kin[j].radius, &sums[j])),
                        Other::Wall(_) | Other::WallDisk(_) => None,
                    };
                    c.work += pending_work(half, &c, kin[i].radius, &sums[i], other);
                    ended.push(summary(i, report(wall_disks, p.partner), &c, time));
                }
            } else {
                self.pairs[kept] = p;
                self.hist[kept] = self.hist[idx];
                kept += 1;
            }
        }
        self.pairs.truncate(kept);
        self.hist.truncate(kept);
        self.alive_ids.retain(|&d| d != k);
        self.stats.exits += 1;
    }

    pub(crate) fn remove_wall(&mut self, w: usize) -> Result<(), DemError> {
        if w >= self.walls.len() || !self.walls[w].present {
            return Err(DemError::NoSuchWall {
                index: w,
                count: self.walls.len(),
            });
        }
        self.walls[w].present = false;
        self.detector.remove_wall(w);
        for (k, g) in self.wall_disks.iter_mut().enumerate() {
            if g.wall == w {
                g.present = false;
                self.detector.remove_wall_disk(k);
            }
        }
        let time = self.time;
        let half = 0.5 * self.dt;
        let mut ended = 0u64;
        let mut kept = 0;
        for idx in 0..self.pairs.len() {
            let p = self.pairs[idx];
            let of_wall = match p.partner {
                Other::Disk(_) => false,
                Other::Wall(v) => v == w,
                Other::WallDisk(k) => self.wall_disks[k].wall == w,
            };
            if !of_wall {
                self.pairs[kept] = p;
                self.hist[kept] = self.hist[idx];
                kept += 1;
                continue;
            }
            if p.live {
                let i = p.i as usize;
                let mut c = self.hist[idx];
                // Take the wall's force out of the pending opening kick.
                let a = &mut self.acc[i];
                a.force -= c.f_prev;
                let t = Vec2::new(-c.normal.y, c.normal.x);
                a.torque += self.kin[i].radius * c.f_prev.dot(t);
                // Called between steps: the last closing kick took the
                // velocities from v(n-1/2) to v(n).
                c.work += closing_work(half, &self.body, &self.kin, i, p.partner, c.close_prev);
                let partner = report(&self.wall_disks, p.partner);
                self.pending.push(summary(i, partner, &c, time));
                ended += 1;
            }
        }
        self.pairs.truncate(kept);
        self.hist.truncate(kept);
        self.stats.contacts_ended += ended;
        Ok(())
    }
}
