//! A complete binary (tournament) tree over particle slots.
//!
//! Leaves are the slots (padded to a power of two, at least two, with empty
//! ones); every inner node holds the smallest `(time key, slot)` pair below
//! it, so the root is the earliest slot. The order is lexicographic on
//! `(key, slot)`: the total order of [`super`] (equal times, lower slot
//! first). Leaves store only their key (`leaf[s]`; the slot is the index),
//! inner nodes the key and the winning slot (`node[1]` is the root, node
//! `k`'s children are `2k` and `2k + 1`, and the children of the last inner
//! level are the leaves `2k - leaves` and `2k + 1 - leaves`).
//!
//! `set(s, t)` changes one leaf; only the nodes on its path to the root can
//! change, and it walks them in one of two ways (both `O(log N)`, no
//! allocation):
//!
//! - **Phase 1**, nodes that `s` was winning: the new value is the better of
//!   the new value of the child on the path (carried in registers) and the
//!   sibling, so each level loads only the sibling and stores the parent.
//!   When `s` is the root's winner (`node[1].win == s`: the slot the engine
//!   has just popped, about 1.6 of the 2.6 updates per collision), every
//!   node on the path is such a node, and the walk runs to the root with
//!   neither the winner test nor an early exit.
//! - **Phase 2**, the first node on the path that `s` was not winning, and
//!   above: its old winner `x` is not `s` and did not change, so its new
//!   value is the better of the carried value and its own old value (the
//!   new minimum of a set in which only `s` changed is either `x` or `s`).
//!   Each level loads the node itself, and the walk stops at the first node
//!   the carried value does not beat (everything above is unchanged).

use super::{key_time, time_key, EventQueue};

/// The key of an empty slot: after every finite time (it is `time_key(+inf)`).
const EMPTY: u64 = u64::MAX;

/// Trees with fewer leaves are not prefetched: 2^16 leaves are 1.5 MB of
/// tree, about the per-core L2 (2 MB here), below which the walk hits the
/// cache anyway and the prefetches would only cost instructions.
const PREFETCH_MIN_LEAVES: usize = 1 << 16;

/// Inner nodes below this index (the top 12 levels, 64 KB) are read by
/// every walk and stay cached; only the path below them is prefetched.
const PREFETCH_TOP: usize = 1 << 12;

/// An inner node: the smallest key below it in the high 64 bits and the
/// slot that owns it in the low ones, so that one `u128` compare is the
/// total order (time key, then slot) and a select of the earlier of two
/// nodes is two conditional moves (16 bytes, 16-aligned: no node straddles
/// a cache line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(transparent)]
struct Node(u128);

// The byte-offset walk below relies on this.
const _: () = assert!(std::mem::size_of::<Node>() == 16);

impl Node {
    /// The node of `slot` with time key `key`.
    #[inline(always)]
    fn new(key: u64, slot: usize) -> Node {
        Node((u128::from(key) << 64) | slot as u128)
    }

    /// The time key.
    #[inline(always)]
    fn key(self) -> u64 {
        (self.0 >> 64) as u64
    }

    /// The winning slot.
    #[inline(always)]
    fn win(self) -> usize {
        (self.0 as u64) as usize
    }

    /// Whether `self` comes strictly before `other` in the total order
    /// (time key, then slot). Slots in one tree are distinct, so two
    /// different slots never tie.
    #[inline(always)]
    fn beats(self, other: Node) -> bool {
        self.0 < other.0
    }

    /// The earlier of `self` and `other`, by conditional moves: which one
    /// wins is a coin toss at every level of the tree (two subtrees' minima
    /// of equal size), so a branch would be mispredicted half the time.
    /// The compiler turns a plain select (even `select_unpredictable`)
    /// inside the walk into a branch, so on x86-64 the compare and the two
    /// moves are written out.
    #[inline(always)]
    fn min(self, other: Node) -> Node {
        #[cfg(target_arch = "x86_64")]
        {
            let (mut lo, mut hi) = (self.0 as u64, self.key());
            let (b_lo, b_hi) = (other.0 as u64, other.key());
            // SAFETY: register-only arithmetic (no memory, no stack): the
            // 128-bit compare `self < other` as a subtraction with borrow
            // (cmp low halves, sbb high halves into a scratch register),
            // then both halves of `other` moved in if it did not borrow.
            unsafe {
                std::arch::asm!(
                    "cmp {lo}, {b_lo}",
                    "mov {t}, {hi}",
                    "sbb {t}, {b_hi}",
                    "cmovae {lo}, {b_lo}",
                    "cmovae {hi}, {b_hi}",
                    b_lo = in(reg) b_lo,
                    b_hi = in(reg) b_hi,
                    t = out(reg) _,
                    lo = inout(reg) lo,
                    hi = inout(reg) hi,
                    options(pure, nomem, nostack),
                );
            }
            Node((u128::from(hi) << 64) | u128::from(lo))
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            std::hint::select_unpredictable(self.beats(other), self, other)
        }
    }
}

/// A tournament tree over `n` slots.
#[derive(Debug, Clone)]
pub struct TournamentQueue {
    /// The time key of each slot (`leaves` of them).
    leaf: Vec<u64>,
    /// Inner nodes `1..leaves` (`node[0]` is unused).
    node: Vec<Node>,
    /// Number of leaves: a power of two, at least 2.
    leaves: usize,
}

impl TournamentQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        let leaves = n.max(2).next_power_of_two();
        let leaf = crate::mem::huge_vec(leaves, EMPTY);
        let mut node = crate::mem::huge_vec(leaves, Node::new(EMPTY, 0));
        // All keys are equal: each node's winner is the leftmost slot below.
        for k in (1..leaves).rev() {
            node[k] = if 2 * k >= leaves {
                Node::new(EMPTY, 2 * k - leaves)
            } else {
                node[2 * k]
            };
        }
        Self { leaf, node, leaves }
    }

    /// Prefetches the leaf of `slot` and its path's nodes below
    /// [`PREFETCH_TOP`].
    #[inline(always)]
    fn prefetch_path(&self, slot: usize) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            if slot >= self.leaves {
                return;
            }
            // SAFETY: the addresses are inside `leaf` (slot < leaves) and
            // `node` (PREFETCH_TOP <= k < leaves); a prefetch never faults
            // and has no architectural effect.
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(self.leaf.as_ptr().add(slot).cast());
                let mut k = (self.leaves + slot) >> 1;
                while k >= PREFETCH_TOP {
                    _mm_prefetch::<_MM_HINT_T0>(self.node.as_ptr().add(k).cast());
                    k >>= 1;
                }
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = slot;
    }

    /// Checks every inner node against its children (tests only).
    #[cfg(test)]
    fn consistent(&self) -> bool {
        let h = self.leaves;
        let value = |c: usize| {
            if c >= h {
                Node::new(self.leaf[c - h], c - h)
            } else {
                self.node[c]
            }
        };
        (1..h).all(|k| self.node[k] == value(2 * k).min(value(2 * k + 1)))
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
        let h = self.leaves;
        // The lengths never change after `new`.
        debug_assert!(self.leaf.len() == h && self.node.len() == h);
        assert!(slot < h, "slot {slot} out of range (queue of {h} slots)");
        let leaf = self.leaf.as_mut_ptr();
        let node = self.node.as_mut_ptr();
        // SAFETY: `leaf` and `node` have length h (set in `new`, never
        // changed; checked in debug builds), h is a
        // power of two >= 2. Leaf indices: slot and slot ^ 1 are below h
        // (h is even). Inner indices: k starts at (h + slot) / 2, which is
        // in [h / 2, h), and only halves while k > 1, so 1 <= k < h; a
        // sibling c ^ 1 of an inner node c >= 2 is in [2, h) too.
        unsafe {
            *leaf.add(slot) = kk;
            // The new value of the child on the path, and the parent.
            let mut cur = Node::new(kk, slot);
            let mut k = (h + slot) >> 1;
            if (*node.add(1)).win() == slot {
                // Root fast path: `s` wins every node on its path.
                let sib = slot ^ 1;
                cur = cur.min(Node::new(*leaf.add(sib), sib));
                // Walked in byte offsets (node k at 16 k): the sibling is
                // `off ^ 16`, the parent `(off >> 1) & !15`.
                let base = node.cast::<u8>();
                let mut off = k << 4;
                *base.add(off).cast::<Node>() = cur;
                while off > 16 {
                    cur = cur.min(*base.add(off ^ 16).cast::<Node>());
                    off = (off >> 1) & !15;
                    *base.add(off).cast::<Node>() = cur;
                }
                return;
            }
            // Phase 1: nodes `s` was winning (never the root here).
            if (*node.add(k)).win() == slot {
                let sib = slot ^ 1;
                cur = cur.min(Node::new(*leaf.add(sib), sib));
                *node.add(k) = cur;
                loop {
                    let c = k;
                    k >>= 1;
                    if (*node.add(k)).win() != slot {
                        break;
                    }
                    cur = cur.min(*node.add(c ^ 1));
                    *node.add(k) = cur;
                }
            }
            // Phase 2: node k's winner is not `s` and is unchanged.
            loop {
                if !cur.beats(*node.add(k)) {
                    return;
                }
                *node.add(k) = cur;
                if k == 1 {
                    return;
                }
                k >>= 1;
            }
        }
    }

    #[inline]
    fn first(&mut self) -> Option<(usize, f64)> {
        let root = self.node[1];
        match root.key() {
            EMPTY => None,
            key => Some((root.win(), key_time(key))),
        }
    }

    /// The root's slot: exactly what `first` returns. In a tree too big
    /// for the cache it also asks the cache for that slot's leaf and the
    /// lower nodes of its path (each line holds a node and its sibling):
    /// the engine pops that slot next and re-sets it after predicting its
    /// next event, and that walk reads exactly those lines. A pure hint.
    #[inline]
    fn peek_hint(&self) -> Option<usize> {
        let slot = self.node[1].win();
        if self.leaves >= PREFETCH_MIN_LEAVES {
            self.prefetch_path(slot);
        }
        Some(slot)
    }

    fn time(&self, slot: usize) -> f64 {
        match self.leaf[slot] {
            EMPTY => f64::INFINITY,
            k => key_time(k),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::HeapQueue;
    use super::*;
    use proptest::prelude::*;

    /// Sets `slot` in both queues and checks the tree against the heap and
    /// its own invariant.
    fn set_both(tree: &mut TournamentQueue, heap: &mut HeapQueue, slot: usize, t: f64) {
        tree.set(slot, t);
        heap.set(slot, t);
        assert!(tree.consistent(), "tree invariant broken after set({slot}, {t})");
        assert_eq!(tree.first(), heap.first());
        assert_eq!(tree.time(slot).to_bits(), t.to_bits());
    }

    #[test]
    fn empty_and_single_slot() {
        let mut q = TournamentQueue::new(0);
        assert_eq!(q.first(), None);
        let mut q = TournamentQueue::new(1);
        assert_eq!(q.first(), None);
        q.set(0, 2.5);
        assert_eq!(q.first(), Some((0, 2.5)));
        // The root slot moved again: the fast path.
        q.set(0, 1.0);
        assert_eq!(q.first(), Some((0, 1.0)));
        q.set(0, f64::INFINITY);
        assert_eq!(q.first(), None);
        assert!(q.consistent());
    }

    #[test]
    fn ties_go_to_the_lower_slot_on_every_path() {
        // Equal times everywhere: the winner is always the lowest non-empty
        // slot, whichever path (root fast path, phase 1, phase 2) set it.
        let n = 37;
        let mut tree = TournamentQueue::new(n);
        let mut heap = HeapQueue::new(n);
        for s in (0..n).rev() {
            set_both(&mut tree, &mut heap, s, 1.0);
        }
        assert_eq!(tree.first(), Some((0, 1.0)));
        for s in 0..n - 1 {
            // Pop the root: move it later, then back to the tie.
            set_both(&mut tree, &mut heap, s, 2.0);
            assert_eq!(tree.first(), Some((s + 1, 1.0)));
        }
        for s in (0..n).rev() {
            set_both(&mut tree, &mut heap, s, 1.0);
            assert_eq!(tree.first(), Some((s, 1.0)));
        }
    }

    proptest! {
        /// Random sets, about half of them to the current root slot (the
        /// fast path) and the rest to any slot (phases 1 and 2), with many
        /// equal times and emptied slots: after each, the tree equals the
        /// binary-heap reference and every inner node is the better of its
        /// children.
        #[test]
        fn root_and_other_sets_match_heap(
            n in 1usize..70,
            ops in prop::collection::vec((any::<bool>(), 0usize..70, 0u8..16), 0..400),
        ) {
            let mut tree = TournamentQueue::new(n);
            let mut heap = HeapQueue::new(n);
            for (root, other, t) in ops {
                let slot = match (root, tree.first()) {
                    (true, Some((s, _))) => s,
                    _ => other % n,
                };
                let t = if t == 15 { f64::INFINITY } else { f64::from(t) * 0.25 };
                tree.set(slot, t);
                heap.set(slot, t);
                prop_assert!(tree.consistent());
                prop_assert_eq!(tree.first(), heap.first());
                prop_assert_eq!(tree.time(slot).to_bits(), t.to_bits());
            }
        }
    }
}
