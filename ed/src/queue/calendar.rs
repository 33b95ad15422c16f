//! A calendar (bucket) queue: Paul, J. Comput. Phys. 221, 615 (2007), in
//! the form Smallenburg uses for hard spheres (arXiv:2201.01694, 2022).
//!
//! Time is cut into `B` buckets of width `w` starting at `base`; an event
//! at time `t` belongs to bucket `floor((t - base) / w)`. Buckets are
//! intrusive doubly linked lists over the slots (`O(1)` insert and
//! delete); events past the last bucket wait in an overflow list. Only the
//! current bucket is ordered: its members sit in a small array ("near") of
//! `(key, slot)` pairs whose minimum is found by a scan and cached. When the
//! current bucket empties, the next non-empty one is moved into "near";
//! when the last one empties, the queue is rebuilt from the overflow list,
//! with `base` at the earliest pending time and `w` re-estimated from the
//! pending times so that a bucket holds about [`EVENTS_PER_BUCKET`] events.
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

/// `loc` of an empty slot.
const NOWHERE: u32 = u32::MAX;
/// Flag in `loc` marking a position in "near" (else: a list index).
const NEAR: u32 = 1 << 31;

/// One slot's bookkeeping, kept together (one cache line per operation).
#[derive(Debug, Clone, Copy)]
struct Slot {
    key: u64,
    next: u32,
    prev: u32,
    /// [`NOWHERE`], `NEAR | index in near`, or the list (bucket) index.
    loc: u32,
}

/// A calendar queue over `n` slots.
#[derive(Debug, Clone)]
pub struct CalendarQueue {
    slot: Vec<Slot>,
    /// List heads: `buckets` buckets, then the overflow list.
    head: Vec<u32>,
    /// The current bucket's events as (key, slot).
    near: Vec<(u64, u32)>,
    /// Index in `near` of its minimum, if known.
    min: Option<usize>,
    buckets: usize,
    /// `buckets` as a float, for placing times.
    buckets_f: f64,
    cur: usize,
    /// `cur + 1` as a float: times below it belong to the current bucket.
    cur_end: f64,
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
            slot: crate::mem::huge_vec(
                n,
                Slot {
                    key: u64::MAX,
                    next: NIL,
                    prev: NIL,
                    loc: NOWHERE,
                },
            ),
            head: crate::mem::huge_vec(buckets + 1, NIL),
            near: Vec::with_capacity(64),
            min: None,
            buckets,
            buckets_f: buckets as f64,
            cur: 0,
            cur_end: 1.0,
            base: 0.0,
            inv_w: 0.0,
            calibrated: false,
        }
    }

    fn link(&mut self, list: usize, s: usize) {
        let h = self.head[list];
        self.slot[s].next = h;
        self.slot[s].prev = NIL;
        self.slot[s].loc = list as u32;
        if h != NIL {
            self.slot[h as usize].prev = s as u32;
        }
        self.head[list] = s as u32;
    }

    fn push_near(&mut self, s: usize) {
        let key = self.slot[s].key;
        self.slot[s].loc = NEAR | self.near.len() as u32;
        if let Some(m) = self.min {
            if (key, s as u32) < self.near[m] {
                self.min = Some(self.near.len());
            }
        }
        self.near.push((key, s as u32));
    }

    fn remove(&mut self, s: usize) {
        let loc = self.slot[s].loc;
        if loc == NOWHERE {
            return;
        }
        if loc & NEAR != 0 {
            let p = (loc & !NEAR) as usize;
            self.near.swap_remove(p);
            if let Some(&(_, moved)) = self.near.get(p) {
                self.slot[moved as usize].loc = NEAR | p as u32;
            }
            match self.min {
                Some(m) if m == p => self.min = None,
                // The last entry moved into p.
                Some(m) if m == self.near.len() => self.min = Some(p),
                _ => {}
            }
        } else {
            let (p, n) = (self.slot[s].prev, self.slot[s].next);
            if p == NIL {
                self.head[loc as usize] = n;
            } else {
                self.slot[p as usize].next = n;
            }
            if n != NIL {
                self.slot[n as usize].prev = p;
            }
        }
        self.slot[s].loc = NOWHERE;
    }

    /// Files slot `s` (whose key is set) by its time `t`.
    fn place(&mut self, s: usize, t: f64) {
        if !self.calibrated {
            // Until the first `first()`, everything waits in overflow.
            self.link(self.buckets, s);
            return;
        }
        let x = (t - self.base) * self.inv_w;
        if x < self.cur_end {
            self.push_near(s);
        } else if x < self.buckets_f {
            self.link(x as u32 as usize, s);
        } else {
            self.link(self.buckets, s);
        }
    }

    /// Re-bases the calendar on the overflow list. Returns false if the
    /// queue is empty.
    fn rebuild(&mut self) -> bool {
        let o = self.buckets;
        let (mut count, mut t_min, mut sum) = (0usize, f64::INFINITY, 0.0);
        let mut s = self.head[o];
        while s != NIL {
            let t = key_time(self.slot[s as usize].key);
            count += 1;
            t_min = t_min.min(t);
            sum += t;
            s = self.slot[s as usize].next;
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
        self.cur_end = 1.0;
        self.calibrated = true;
        self.min = None;
        let mut s = std::mem::replace(&mut self.head[o], NIL);
        while s != NIL {
            let su = s as usize;
            let n = self.slot[su].next;
            self.place(su, key_time(self.slot[su].key));
            s = n;
        }
        true
    }
}

impl EventQueue for CalendarQueue {
    #[inline]
    fn set(&mut self, slot: usize, time: f64) {
        self.remove(slot);
        if time == f64::INFINITY {
            self.slot[slot].key = u64::MAX;
            return;
        }
        self.slot[slot].key = time_key(time);
        self.place(slot, time);
    }

    /// The cached minimum of the current bucket, when it is known.
    #[inline]
    fn peek_hint(&self) -> Option<usize> {
        self.min.map(|m| self.near[m].1 as usize)
    }

    fn first(&mut self) -> Option<(usize, f64)> {
        loop {
            if let Some(m) = self.min {
                let (k, s) = self.near[m];
                return Some((s as usize, key_time(k)));
            }
            if !self.near.is_empty() {
                let mut m = 0;
                for (p, e) in self.near.iter().enumerate().skip(1) {
                    if *e < self.near[m] {
                        m = p;
                    }
                }
                self.min = Some(m);
                continue;
            }
            // Advance to the next non-empty bucket, or rebuild.
            let mut moved = false;
            if self.calibrated {
                while self.cur + 1 < self.buckets {
                    self.cur += 1;
                    self.cur_end += 1.0;
                    let mut s = std::mem::replace(&mut self.head[self.cur], NIL);
                    while s != NIL {
                        let n = self.slot[s as usize].next;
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
        match self.slot[slot].loc {
            NOWHERE => f64::INFINITY,
            _ => key_time(self.slot[slot].key),
        }
    }
}
