//! A calendar (bucket) queue: Paul, J. Comput. Phys. 221, 615 (2007), in
//! the form Smallenburg uses for hard spheres (arXiv:2201.01694, 2022).
//!
//! Time is cut into `B` buckets of width `w` starting at `base`; an event
//! at time `t` belongs to bucket `floor((t - base) / w)`. Buckets are
//! intrusive doubly linked lists over the slots (`O(1)` insert and
//! delete); events past the last bucket wait in an overflow list. Only the
//! current bucket is ordered: its members sit in a small array ("near")
//! whose minimum is found by a scan and cached. When the current bucket
//! empties, the next non-empty one is moved into "near"; when the last one
//! empties, the queue is rebuilt from the overflow list, with `base` at the
//! earliest pending time and `w` re-estimated from the pending times so
//! that a bucket holds about [`EVENTS_PER_BUCKET`] events.
//!
//! The order is exactly the total order of [`super::EventQueue`]: the
//! bucket index is a non-decreasing function of the time, so every event in
//! a later bucket is later, and within "near" the minimum is taken over the
//! full `(time, slot)` key. Costs are `O(1)` amortised per operation when
//! the bucket width matches the event density.

use super::{key_time, time_key, EventQueue};

/// Target number of events per bucket.
pub const EVENTS_PER_BUCKET: f64 = 2.0;

const NIL: u32 = u32::MAX;

/// Where a slot's event lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Loc {
    /// Empty slot.
    Nowhere,
    /// In "near", at this index.
    Near(u32),
    /// In a bucket's list (or the overflow list, index `buckets`).
    List(u32),
}

/// A calendar queue over `n` slots.
#[derive(Debug, Clone)]
pub struct CalendarQueue {
    key: Vec<u64>,
    loc: Vec<Loc>,
    next: Vec<u32>,
    prev: Vec<u32>,
    /// List heads: `buckets` buckets, then the overflow list.
    head: Vec<u32>,
    near: Vec<u32>,
    /// Cached minimum of "near" as (key, slot), if valid.
    min: Option<(u64, u32)>,
    buckets: usize,
    cur: usize,
    base: f64,
    inv_w: f64,
    /// Whether `base`/`inv_w` have been set from the contents yet.
    calibrated: bool,
}

impl CalendarQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        let buckets = n.max(16);
        Self {
            key: vec![u64::MAX; n],
            loc: vec![Loc::Nowhere; n],
            next: vec![NIL; n],
            prev: vec![NIL; n],
            head: vec![NIL; buckets + 1],
            near: Vec::with_capacity(64),
            min: None,
            buckets,
            cur: 0,
            base: 0.0,
            inv_w: 0.0,
            calibrated: false,
        }
    }

    fn overflow(&self) -> usize {
        self.buckets
    }

    fn link(&mut self, list: usize, s: usize) {
        let h = self.head[list];
        self.next[s] = h;
        self.prev[s] = NIL;
        if h != NIL {
            self.prev[h as usize] = s as u32;
        }
        self.head[list] = s as u32;
        self.loc[s] = Loc::List(list as u32);
    }

    fn unlink(&mut self, list: usize, s: usize) {
        let (p, n) = (self.prev[s], self.next[s]);
        if p == NIL {
            self.head[list] = n;
        } else {
            self.next[p as usize] = n;
        }
        if n != NIL {
            self.prev[n as usize] = p;
        }
    }

    fn push_near(&mut self, s: usize) {
        self.loc[s] = Loc::Near(self.near.len() as u32);
        self.near.push(s as u32);
        if let Some((mk, ms)) = self.min {
            if (self.key[s], s as u32) < (mk, ms) {
                self.min = Some((self.key[s], s as u32));
            }
        }
    }

    fn remove(&mut self, s: usize) {
        match self.loc[s] {
            Loc::Nowhere => {}
            Loc::Near(p) => {
                let p = p as usize;
                self.near.swap_remove(p);
                if let Some(&moved) = self.near.get(p) {
                    self.loc[moved as usize] = Loc::Near(p as u32);
                }
                if self.min.is_some_and(|(_, ms)| ms as usize == s) {
                    self.min = None;
                }
            }
            Loc::List(l) => self.unlink(l as usize, s),
        }
        self.loc[s] = Loc::Nowhere;
    }

    /// Where time `t` goes: its bucket relative to the current one.
    fn place(&mut self, s: usize, t: f64) {
        if !self.calibrated {
            // Until the first `first()`, everything waits in overflow.
            let o = self.overflow();
            self.link(o, s);
            return;
        }
        let x = (t - self.base) * self.inv_w;
        if x < (self.cur + 1) as f64 {
            self.push_near(s);
        } else if x < self.buckets as f64 {
            self.link(x as usize, s);
        } else {
            let o = self.overflow();
            self.link(o, s);
        }
    }

    /// Re-bases the calendar on the overflow list. Returns false if the
    /// queue is empty.
    fn rebuild(&mut self) -> bool {
        let o = self.overflow();
        let (mut count, mut t_min, mut sum) = (0usize, f64::INFINITY, 0.0);
        let mut s = self.head[o];
        while s != NIL {
            let t = key_time(self.key[s as usize]);
            count += 1;
            t_min = t_min.min(t);
            sum += t;
            s = self.next[s as usize];
        }
        if count == 0 {
            return false;
        }
        // Mean distance of the pending times from the earliest one; a
        // bucket of width (mean - min) / count holds about one event.
        let spread = sum / count as f64 - t_min;
        let w = EVENTS_PER_BUCKET * spread / count as f64;
        self.base = t_min;
        self.inv_w = if w > 0.0 && w.is_finite() {
            1.0 / w
        } else {
            0.0
        };
        self.cur = 0;
        self.calibrated = true;
        self.min = None;
        let mut s = std::mem::replace(&mut self.head[o], NIL);
        while s != NIL {
            let su = s as usize;
            let n = self.next[su];
            let t = key_time(self.key[su]);
            self.place(su, t);
            s = n;
        }
        true
    }
}

impl EventQueue for CalendarQueue {
    fn set(&mut self, slot: usize, time: f64) {
        self.remove(slot);
        if time == f64::INFINITY {
            self.key[slot] = u64::MAX;
            return;
        }
        self.key[slot] = time_key(time);
        self.place(slot, time);
    }

    fn first(&mut self) -> Option<(usize, f64)> {
        loop {
            if let Some((k, s)) = self.min {
                return Some((s as usize, key_time(k)));
            }
            if !self.near.is_empty() {
                let best = self
                    .near
                    .iter()
                    .map(|&s| (self.key[s as usize], s))
                    .min()
                    .expect("near is not empty");
                self.min = Some(best);
                continue;
            }
            // Advance to the next non-empty bucket, or rebuild.
            let mut moved = false;
            if self.calibrated {
                while self.cur + 1 < self.buckets {
                    self.cur += 1;
                    let mut s = std::mem::replace(&mut self.head[self.cur], NIL);
                    while s != NIL {
                        let n = self.next[s as usize];
                        self.push_near(s as usize);
                        s = n;
                    }
                    if !self.near.is_empty() {
                        moved = true;
                        break;
                    }
                }
            }
            if !moved && !self.rebuild() {
                return None;
            }
        }
    }

    fn time(&self, slot: usize) -> f64 {
        match self.loc[slot] {
            Loc::Nowhere => f64::INFINITY,
            _ => key_time(self.key[slot]),
        }
    }
}
