//! A complete binary (tournament) tree over particle slots.
//!
//! Leaves are the slots (padded to a power of two with empty ones); every
//! inner node holds the smaller of its children's entries, so the root is
//! the earliest slot. An entry packs the order-preserving time key and the
//! slot index into one `u128`, so a comparison is one integer compare and
//! the tie-break by slot comes for free. `set` walks from the leaf to the
//! root recomputing winners and stops as soon as a node is unchanged:
//! `O(log N)`, no allocation.

use super::{entry, entry_slot, entry_time, EventQueue};

/// The value of an empty slot: sorts after every finite time.
const EMPTY: u128 = u128::MAX;

/// A tournament tree over `n` slots.
#[derive(Debug, Clone)]
pub struct TournamentQueue {
    /// `nodes[1]` is the root, `nodes[leaves + s]` the leaf of slot `s`.
    nodes: Vec<u128>,
    leaves: usize,
}

impl TournamentQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        let leaves = n.max(1).next_power_of_two();
        Self {
            nodes: vec![EMPTY; 2 * leaves],
            leaves,
        }
    }
}

impl EventQueue for TournamentQueue {
    #[inline]
    fn set(&mut self, slot: usize, time: f64) {
        let e = if time == f64::INFINITY {
            EMPTY
        } else {
            entry(time, slot)
        };
        let mut k = self.leaves + slot;
        self.nodes[k] = e;
        while k > 1 {
            let parent = k >> 1;
            let (l, r) = (self.nodes[k & !1], self.nodes[k | 1]);
            let w = l.min(r);
            if self.nodes[parent] == w {
                break;
            }
            self.nodes[parent] = w;
            k = parent;
        }
    }

    #[inline]
    fn first(&mut self) -> Option<(usize, f64)> {
        match self.nodes[1] {
            EMPTY => None,
            e => Some((entry_slot(e), entry_time(e))),
        }
    }

    fn time(&self, slot: usize) -> f64 {
        match self.nodes[self.leaves + slot] {
            EMPTY => f64::INFINITY,
            e => entry_time(e),
        }
    }
}
