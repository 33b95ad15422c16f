//! A complete binary (tournament) tree over particle slots.
//!
//! Leaves are the slots (padded to a power of two with empty ones); every
//! inner node holds the smaller of its children's time keys and the slot
//! that owns it, so the root is the earliest slot. Because the leaves are in
//! slot order, the left child's slot is always the lower one: the total
//! order's tie-break (equal times, lower slot first) is "prefer the left
//! child on equal keys", and a comparison is a single `u64` compare.
//!
//! `set` walks from the leaf towards the root recomputing each parent from
//! the two children, and stops as soon as a parent comes out unchanged:
//! `O(log N)`, no allocation.

use super::{key_time, time_key, EventQueue};

/// The key of an empty slot: after every finite time (it is `time_key(+inf)`).
const EMPTY: u64 = u64::MAX;

/// A tournament tree over `n` slots.
#[derive(Debug, Clone)]
pub struct TournamentQueue {
    /// `key[1]` is the root, `key[leaves + s]` the leaf of slot `s`.
    key: Vec<u64>,
    /// The slot owning each node's key.
    win: Vec<u32>,
    leaves: usize,
}

impl TournamentQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        let leaves = n.max(1).next_power_of_two();
        let mut win = vec![0u32; 2 * leaves];
        for s in 0..leaves {
            win[leaves + s] = s as u32;
        }
        // Inner nodes: the leftmost leaf below each (all keys are equal).
        for k in (1..leaves).rev() {
            win[k] = win[2 * k];
        }
        Self {
            key: vec![EMPTY; 2 * leaves],
            win,
            leaves,
        }
    }
}

impl EventQueue for TournamentQueue {
    #[inline]
    fn set(&mut self, slot: usize, time: f64) {
        // time_key(+inf) would be one below EMPTY; normalise to EMPTY.
        let kk = if time == f64::INFINITY {
            EMPTY
        } else {
            time_key(time)
        };
        let n = 2 * self.leaves;
        assert!(slot < self.leaves && self.key.len() == n && self.win.len() == n);
        let (key, win) = (self.key.as_mut_ptr(), self.win.as_mut_ptr());
        let mut k = self.leaves + slot;
        // SAFETY: both arrays have length n = 2 * leaves (asserted above)
        // and every index used is below n: k starts below n and only
        // halves; l = k & !1 <= k and l + 1 = k | 1 <= n - 1 because n is
        // even; the parent k >> 1 is below k.
        unsafe {
            *key.add(k) = kk;
            while k > 1 {
                let l = k & !1;
                let (kl, kr) = (*key.add(l), *key.add(l + 1));
                let (bk, bw) = if kr < kl {
                    (kr, *win.add(l + 1))
                } else {
                    (kl, *win.add(l))
                };
                k >>= 1;
                if *key.add(k) == bk && *win.add(k) == bw {
                    break;
                }
                *key.add(k) = bk;
                *win.add(k) = bw;
            }
        }
    }

    #[inline]
    fn first(&mut self) -> Option<(usize, f64)> {
        match self.key[1] {
            EMPTY => None,
            k => Some((self.win[1] as usize, key_time(k))),
        }
    }

    fn time(&self, slot: usize) -> f64 {
        match self.key[self.leaves + slot] {
            EMPTY => f64::INFINITY,
            k => key_time(k),
        }
    }
}
