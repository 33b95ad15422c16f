//! A complete 4-ary tournament tree over particle slots.
//!
//! Leaves are the slots (padded to a power of four, at least four, with
//! empty ones); every inner node holds the smallest `(time key, slot)` pair
//! below it, so the root is the earliest slot. The order is lexicographic
//! on `(key, slot)`: the total order of [`super`] (equal times, lower slot
//! first). Leaves store only their key (`leaf[s]`; the slot is the index);
//! inner nodes store the key and the winning slot in one `u128`, so one
//! compare is the whole order.
//!
//! Layout: inner nodes live at positions from 3 on of one array, the root
//! at 3; the children of position `p` are `4(p - 2) .. 4(p - 2) + 3`, so
//! the parent of `q` is `q / 4 + 2` and the four children of a node form
//! one aligned group of four 16-byte nodes: one 64-byte cache line. Leaf
//! `s` sits at the virtual position `first + s` with `first = (L + 8) / 3`
//! (a multiple of four for `L = 4^d`), its siblings are the slots
//! `s ^ 1, s ^ 2, s ^ 3`. Four children per node halve the depth of the
//! binary tree (7 levels at N = 10^4) and the lines a walk touches, and the
//! inner nodes take `16 / 3` bytes per leaf instead of 16.
//!
//! Only the slots rounded up to a multiple of four are stored (`leaf`),
//! and the inner array ends with the group of the last stored leaf's
//! parent: nodes whose subtrees hold only padding are stored only where
//! they are siblings of a real path (then they hold `EMPTY` and the
//! leftmost slot below, as the order requires). So the padding to a power
//! of four costs no leaf storage and only the upper inner levels: at
//! N = 10^6 the tree is 13.4 bytes per slot, and 17.3 at worst (just past
//! a power of four); the binary tree before took 24 to 48.
//!
//! `set(s, t)` changes one leaf; only the nodes on its path to the root can
//! change, and it walks them in one of two ways (both `O(log N)`, no
//! allocation):
//!
//! - **Phase 1**, nodes that `s` was winning: the new value is the best of
//!   the new value of the child on the path (carried in registers) and its
//!   three siblings, so each level loads only the siblings (whose minimum
//!   does not depend on the carried value) and stores the parent. When `s`
//!   is the root's winner (the slot the engine has just popped, about 1.6
//!   of the 2.6 updates per collision), every node on the path is such a
//!   node, and the walk runs to the root with neither the winner test nor
//!   an early exit.
//! - **Phase 2**, the first node on the path that `s` was not winning, and
//!   above: its old winner `x` is not `s` and did not change, so its new
//!   value is the better of the carried value and its own old value (the
//!   new minimum of a set in which only `s` changed is either `x` or `s`).
//!   Each level loads the node itself, and the walk stops at the first node
//!   the carried value does not beat (everything above is unchanged).

use super::{key_time, time_key, EventQueue};

/// The key of an empty slot: after every finite time (it is `time_key(+inf)`).
const EMPTY: u64 = u64::MAX;

/// Trees of fewer slots are not prefetched: 2^16 slots are about 0.9 MB of
/// tree, about half the per-core L2 (2 MB here), below which the walk hits
/// the cache anyway and the prefetches would only cost instructions.
const PREFETCH_MIN_SLOTS: usize = 1 << 16;

/// Inner positions below this (64 KB: the top six levels and part of the
/// seventh) are read by every walk and stay cached; only the path below
/// them is prefetched.
// Used by the x86-64 prefetch only.
#[cfg_attr(
    not(all(target_arch = "x86_64", not(feature = "portable"))),
    allow(dead_code)
)]
const PREFETCH_TOP: usize = 1 << 12;

/// The root's position.
const ROOT: usize = 3;

/// An inner node: the smallest key below it in the high 64 bits and the
/// slot that owns it in the low ones, so that one `u128` compare is the
/// total order (time key, then slot) and a select of the earlier of two
/// nodes is two conditional moves (16 bytes, 16-aligned: no node straddles
/// a cache line).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(transparent)]
struct Node(u128);

/// Four sibling nodes: one cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Group([Node; 4]);

// The position arithmetic below relies on these.
const _: () = assert!(std::mem::size_of::<Node>() == 16);
const _: () = assert!(std::mem::size_of::<Group>() == 64);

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
        #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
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
        #[cfg(not(all(target_arch = "x86_64", not(feature = "portable"))))]
        {
            std::hint::select_unpredictable(self.beats(other), self, other)
        }
    }
}

/// The leftmost leaf slot below position `p` (leaf 0 at position `first`).
fn leftmost(mut p: usize, first: usize) -> usize {
    while p < first {
        p = 4 * (p - 2);
    }
    p - first
}

/// A tournament tree over `n` slots.
#[derive(Debug, Clone)]
pub struct TournamentQueue {
    /// The time key of each stored slot: `n` rounded up to a multiple of
    /// four (at least 4); the leaves beyond are padding, never stored.
    leaf: Vec<u64>,
    /// Inner nodes at positions `ROOT..4 * group.len()` (group `p / 4`,
    /// lane `p % 4`; positions 0 to 2 are unused): up to the group of the
    /// last stored leaf's parent.
    group: Vec<Group>,
    /// The virtual position of leaf 0, `(L + 8) / 3` for the complete
    /// tree's `L` leaves (a power of four, at least 4).
    first: usize,
}

impl TournamentQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        let mut leaves = 4;
        while leaves < n {
            leaves *= 4;
        }
        let first = (leaves + 8) / 3;
        let stored = n.max(1).div_ceil(4) * 4;
        let leaf = crate::mem::huge_vec(stored, EMPTY);
        let groups = ((first + stored - 1) / 4 + 2) / 4 + 1;
        let empty = Node::new(EMPTY, 0);
        let mut group = crate::mem::huge_vec(groups, Group([empty; 4]));
        // All keys are equal: each node's winner is the leftmost slot below.
        for p in ROOT..4 * groups {
            group[p / 4].0[p % 4] = Node::new(EMPTY, leftmost(p, first));
        }
        Self { leaf, group, first }
    }

    /// Heap bytes of the tree (tests only).
    #[cfg(test)]
    fn bytes(&self) -> usize {
        self.leaf.capacity() * std::mem::size_of::<u64>()
            + self.group.capacity() * std::mem::size_of::<Group>()
    }

    /// The node at position `p`.
    #[inline(always)]
    fn at(&self, p: usize) -> Node {
        self.group[p / 4].0[p % 4]
    }

    /// Prefetches the leaf of `slot` and its path's nodes from position
    /// [`PREFETCH_TOP`] on.
    #[inline(always)]
    fn prefetch_path(&self, slot: usize) {
        #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            if slot >= self.leaf.len() {
                return;
            }
            // SAFETY: the addresses are inside `leaf` (slot < its length)
            // and `group` (p runs up the path of a stored slot, whose nodes
            // are all stored); a prefetch never faults and has no
            // architectural effect.
            unsafe {
                _mm_prefetch::<_MM_HINT_T0>(self.leaf.as_ptr().add(slot).cast());
                let mut p = (self.first + slot) / 4 + 2;
                while p >= PREFETCH_TOP {
                    _mm_prefetch::<_MM_HINT_T0>(self.group.as_ptr().add(p / 4).cast());
                    p = p / 4 + 2;
                }
            }
        }
        #[cfg(not(all(target_arch = "x86_64", not(feature = "portable"))))]
        let _ = slot;
    }

    /// Checks every inner node against its children (tests only).
    #[cfg(test)]
    fn consistent(&self) -> bool {
        let value = |c: usize| {
            if c >= self.first {
                let s = c - self.first;
                Node::new(self.leaf.get(s).copied().unwrap_or(EMPTY), s)
            } else if c < 4 * self.group.len() {
                self.at(c)
            } else {
                Node::new(EMPTY, leftmost(c, self.first))
            }
        };
        (ROOT..4 * self.group.len()).all(|p| {
            let c = 4 * (p - 2);
            self.at(p)
                == value(c)
                    .min(value(c + 1))
                    .min(value(c + 2))
                    .min(value(c + 3))
        })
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
        let (m, first) = (self.leaf.len(), self.first);
        assert!(slot < m, "slot {slot} out of range (queue of {m} slots)");
        debug_assert!((first + m - 1) / 4 + 2 < 4 * self.group.len());
        let leaf = self.leaf.as_mut_ptr();
        let node = self.group.as_mut_ptr().cast::<Node>();
        // SAFETY: `leaf` has m entries, m a multiple of four, so slot ^ 1,
        // slot ^ 2 and slot ^ 3 (same group of four) are below m. `node`
        // addresses the positions 0..4 * group.len() (groups of four
        // contiguous nodes), which `new` made reach the group of the parent
        // of leaf m - 1; the parent of leaf `slot`, (first + slot) / 4 + 2,
        // is at most that, and so is every node above it (a parent
        // q / 4 + 2 is below q for every q > ROOT; walks stop at ROOT).
        // The siblings p ^ 1, p ^ 2, p ^ 3 of a position p > ROOT share its
        // group. The lengths never change after `new`.
        unsafe {
            *leaf.add(slot) = kk;
            let leaf_node = |s: usize| Node::new(*leaf.add(s), s);
            // The best of the three sibling leaves, and of the three
            // siblings of position `c` (independent of the carried value).
            let leaf_sibs = || {
                leaf_node(slot ^ 1)
                    .min(leaf_node(slot ^ 2))
                    .min(leaf_node(slot ^ 3))
            };
            let sibs = |c: usize| {
                (*node.add(c ^ 1))
                    .min(*node.add(c ^ 2))
                    .min(*node.add(c ^ 3))
            };
            // The new value of the child on the path, and the parent.
            let mut cur = Node::new(kk, slot);
            let mut p = (first + slot) / 4 + 2;
            if (*node.add(ROOT)).win() == slot {
                // Root fast path: `s` wins every node on its path.
                cur = cur.min(leaf_sibs());
                // Walked in byte offsets (position p at 16 p): the
                // siblings are `off ^ 16, 32, 48`, the parent
                // `16 (p / 4 + 2) = ((off >> 2) & !15) + 32`.
                let base = node.cast::<u8>();
                let at = |off: usize| *base.add(off).cast::<Node>();
                let mut off = p << 4;
                *base.add(off).cast::<Node>() = cur;
                while off > 16 * ROOT {
                    cur = cur.min(at(off ^ 16).min(at(off ^ 32)).min(at(off ^ 48)));
                    off = ((off >> 2) & !15) + 32;
                    *base.add(off).cast::<Node>() = cur;
                }
                return;
            }
            // Phase 1: nodes `s` was winning (never the root here).
            if (*node.add(p)).win() == slot {
                cur = cur.min(leaf_sibs());
                *node.add(p) = cur;
                loop {
                    let c = p;
                    p = p / 4 + 2;
                    if (*node.add(p)).win() != slot {
                        break;
                    }
                    cur = cur.min(sibs(c));
                    *node.add(p) = cur;
                }
            }
            // Phase 2: node p's winner is not `s` and is unchanged.
            loop {
                if !cur.beats(*node.add(p)) {
                    return;
                }
                *node.add(p) = cur;
                if p == ROOT {
                    return;
                }
                p = p / 4 + 2;
            }
        }
    }

    #[inline]
    fn first(&mut self) -> Option<(usize, f64)> {
        let root = self.at(ROOT);
        match root.key() {
            EMPTY => None,
            key => Some((root.win(), key_time(key))),
        }
    }

    /// The root's slot: exactly what `first` returns. In a tree too big
    /// for the cache it also asks the cache for that slot's leaf and the
    /// lower nodes of its path (each line holds a node and its siblings):
    /// the engine pops that slot next and re-sets it after predicting its
    /// next event, and that walk reads exactly those lines. A pure hint.
    #[inline]
    fn peek_hint(&self) -> Option<usize> {
        let slot = self.at(ROOT).win();
        if self.leaf.len() >= PREFETCH_MIN_SLOTS {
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
        assert!(
            tree.consistent(),
            "tree invariant broken after set({slot}, {t})"
        );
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

    /// Engine-like use on a deeper tree (5 000 slots: 16 384 leaves, seven
    /// inner levels) and on one big enough to be prefetched (70 000 slots):
    /// pop the root and move it later (or empty it), and move a random
    /// other slot, from a seeded generator; the tree must equal the heap at
    /// every step and be consistent at the end, and `peek_hint` must name
    /// the slot `first` returns.
    #[test]
    fn engine_like_use_on_deep_trees_matches_heap() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        for n in [5_000, 70_000] {
            let mut tree = TournamentQueue::new(n);
            let mut heap = HeapQueue::new(n);
            for s in 0..n {
                // Times on a coarse grid: many exact ties.
                let t = f64::from(rng.random_range(0u32..1000)) * 1e-3;
                tree.set(s, t);
                heap.set(s, t);
            }
            for _ in 0..20_000 {
                let (slot, now) = heap.first().expect("never all empty");
                assert_eq!(tree.first(), Some((slot, now)));
                assert_eq!(tree.peek_hint(), Some(slot));
                let t = if rng.random_range(0..50) == 0 {
                    f64::INFINITY
                } else {
                    now + f64::from(rng.random_range(0u32..100)) * 1e-3
                };
                tree.set(slot, t);
                heap.set(slot, t);
                let other = rng.random_range(0..n);
                let t2 = now + f64::from(rng.random_range(0u32..100)) * 1e-3;
                tree.set(other, t2);
                heap.set(other, t2);
            }
            assert_eq!(tree.first(), heap.first());
            assert!(tree.consistent());
        }
    }

    /// The memory claim of the module header: 8 bytes of key per slot plus
    /// about 16 / 3 of inner nodes, and the padding to a power of four is
    /// not stored.
    #[test]
    fn bytes_per_slot() {
        // N = 10^6 (4^10 = 1 048 576 leaves): 8 B of key, the bottom
        // inner level's stored part one node per four slots (4 B), the
        // levels above 4^9 / 3 nodes (1.4 B): 13.4.
        let n = 1_000_000;
        let per = TournamentQueue::new(n).bytes() as f64 / n as f64;
        assert!(per <= 13.5, "{per} bytes per slot at N = {n}");
        // Just past a power of four (4^11 leaves for 4^10 + 1 slots), the
        // worst case: the upper levels of the complete tree are stored
        // whole (4^10 / 3 nodes of 16 bytes: 5.33 B per slot) and the
        // bottom level's stored part is one node per four slots (4 B):
        // 8 + 4 + 5.33 = 17.33, at most 17.5 with the one-group tails
        // (the binary tree before: 48 B per slot at this N).
        let n = (1 << 20) + 1;
        let per = TournamentQueue::new(n).bytes() as f64 / n as f64;
        assert!(per <= 17.5, "{per} bytes per slot at N = {n}");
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
