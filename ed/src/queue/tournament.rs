//! A complete binary (tournament) tree over particle slots.
//!
//! Leaves are the slots (padded to a power of two with empty ones); every
//! inner node holds the smaller of its children's time keys and the slot
//! that owns it (16 bytes a node, siblings side by side), so the root is the
//! earliest slot. Because the leaves are in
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

/// One node: the smallest key below it and the slot that owns it, packed
/// into 12 bytes (the tree stays within the per-core cache at N = 10^4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, packed(4))]
struct Node {
    key: u64,
    win: u32,
}

/// A tournament tree over `n` slots.
#[derive(Debug, Clone)]
pub struct TournamentQueue {
    /// `node[1]` is the root, `node[leaves + s]` the leaf of slot `s`.
    node: Vec<Node>,
    leaves: usize,
}

impl TournamentQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        let leaves = n.max(1).next_power_of_two();
        let mut node = crate::mem::huge_vec(2 * leaves, Node { key: EMPTY, win: 0 });
        for s in 0..leaves {
            node[leaves + s].win = s as u32;
        }
        // Inner nodes: the leftmost leaf below each (all keys are equal).
        for k in (1..leaves).rev() {
            node[k].win = node[2 * k].win;
        }
        Self { node, leaves }
    }
}

impl EventQueue for TournamentQueue {
    #[inline(always)]
    fn set(&mut self, slot: usize, time: f64) {
        // time_key(+inf) would be one below EMPTY; normalise to EMPTY.
        let kk = if time == f64::INFINITY {
            EMPTY
        } else {
            time_key(time)
        };
        let n = 2 * self.leaves;
        assert!(slot < self.leaves && self.node.len() == n);
        let node = self.node.as_mut_ptr();
        let mut k = self.leaves + slot;
        // SAFETY: `node` has length n = 2 * leaves (asserted above) and
        // every index used is below n: k starts below n and only halves;
        // l = k & !1 <= k and l + 1 = k | 1 <= n - 1 because n is even; the
        // parent k >> 1 is below k.
        unsafe {
            (*node.add(k)).key = kk;
            while k > 1 {
                let l = k & !1;
                let (a, b) = (*node.add(l), *node.add(l + 1));
                let w = if b.key < a.key { b } else { a };
                k >>= 1;
                if *node.add(k) == w {
                    break;
                }
                *node.add(k) = w;
            }
        }
    }

    #[inline]
    fn first(&mut self) -> Option<(usize, f64)> {
        match self.node[1] {
            Node { key: EMPTY, .. } => None,
            Node { key, win } => Some((win as usize, key_time(key))),
        }
    }

    /// The root's slot: exactly what `first` returns.
    #[inline]
    fn peek_hint(&self) -> Option<usize> {
        Some(self.node[1].win as usize)
    }

    fn time(&self, slot: usize) -> f64 {
        match self.node[self.leaves + slot].key {
            EMPTY => f64::INFINITY,
            k => key_time(k),
        }
    }
}
