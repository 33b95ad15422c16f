//! The event queue: one pending time per particle slot, ordered totally.
//!
//! The engine keeps one pending event per particle (its earliest collision,
//! wall hit, outflow or cell crossing; Smallenburg 2022) in its own arrays;
//! the queue only orders the slots. Invalidation is cheap and lives in the
//! engine (per-particle collision counters), so a queue needs just two
//! operations: set a slot's time, and find the earliest slot.
//!
//! The order is total: by time (mapped to an order-preserving `u64`, see
//! [`time_key`]), then by slot index. Every implementation therefore returns
//! the same slot for the same contents, and the engine produces the identical
//! event sequence whichever queue it runs on.
//!
//! Implementations: [`HeapQueue`] (a `std` binary heap with lazy deletion,
//! the reference), [`TournamentQueue`] (a complete 4-ary tree over the
//! slots, `O(log N)`) and [`CalendarQueue`] (buckets in time, Paul 2007 and
//! Smallenburg 2022, `O(1)` amortised).

mod calendar;
mod heap;
mod tournament;

pub use calendar::CalendarQueue;
pub use heap::HeapQueue;
pub use tournament::TournamentQueue;

use crate::QueueKind;

/// A priority queue over particle slots.
pub trait EventQueue {
    /// Sets slot `slot`'s time (s); `f64::INFINITY` empties it.
    fn set(&mut self, slot: usize, time: f64);
    /// The earliest non-empty slot and its time, ties broken by the lower
    /// slot; `None` if every slot is empty.
    fn first(&mut self) -> Option<(usize, f64)>;
    /// The time currently set for `slot` (`INFINITY` if empty).
    fn time(&self, slot: usize) -> f64;
    /// A cheap guess at the slot [`EventQueue::first`] will return, without
    /// changing the queue; `None` if the guess is not cheap. Only a hint:
    /// the engine uses it to prefetch the next particle's records.
    fn peek_hint(&self) -> Option<usize> {
        None
    }
}

/// Maps a time to a `u64` whose unsigned order is `f64::total_cmp`'s order.
#[inline]
pub fn time_key(t: f64) -> u64 {
    let b = t.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

/// The inverse of [`time_key`].
#[inline]
pub fn key_time(k: u64) -> f64 {
    if k >> 63 == 1 {
        f64::from_bits(k & !(1 << 63))
    } else {
        f64::from_bits(!k)
    }
}

/// The full ordering key of a slot: time key in the high half, slot in the low.
#[inline]
pub(crate) fn entry(time: f64, slot: usize) -> u128 {
    ((time_key(time) as u128) << 64) | slot as u128
}

#[inline]
pub(crate) fn entry_slot(e: u128) -> usize {
    (e as u64) as usize
}

#[inline]
pub(crate) fn entry_time(e: u128) -> f64 {
    key_time((e >> 64) as u64)
}

/// The queue the engine runs on, chosen by [`QueueKind`] (enum dispatch).
#[derive(Debug, Clone)]
pub enum Queue {
    /// The reference binary heap.
    Heap(HeapQueue),
    /// The tournament tree.
    Tournament(TournamentQueue),
    /// The calendar queue.
    Calendar(CalendarQueue),
}

impl Queue {
    /// [`EventQueue::set`] with the default queue's update inlined at the
    /// call site (the engine's hot path calls it once per prediction; the
    /// generic dispatch is not always inlined).
    #[inline(always)]
    pub fn set_hot(&mut self, slot: usize, time: f64) {
        if let Queue::Tournament(q) = self {
            q.set(slot, time);
        } else {
            self.set(slot, time);
        }
    }

    /// An empty queue of `n` slots.
    pub fn new(kind: QueueKind, n: usize) -> Self {
        match kind {
            QueueKind::BinaryHeap => Queue::Heap(HeapQueue::new(n)),
            QueueKind::Tournament => Queue::Tournament(TournamentQueue::new(n)),
            QueueKind::Calendar => Queue::Calendar(CalendarQueue::new(n)),
        }
    }
}

impl EventQueue for Queue {
    #[inline]
    fn set(&mut self, slot: usize, time: f64) {
        match self {
            Queue::Heap(q) => q.set(slot, time),
            Queue::Tournament(q) => q.set(slot, time),
            Queue::Calendar(q) => q.set(slot, time),
        }
    }

    #[inline]
    fn first(&mut self) -> Option<(usize, f64)> {
        match self {
            Queue::Heap(q) => q.first(),
            Queue::Tournament(q) => q.first(),
            Queue::Calendar(q) => q.first(),
        }
    }

    #[inline]
    fn time(&self, slot: usize) -> f64 {
        match self {
            Queue::Heap(q) => q.time(slot),
            Queue::Tournament(q) => q.time(slot),
            Queue::Calendar(q) => q.time(slot),
        }
    }

    #[inline]
    fn peek_hint(&self) -> Option<usize> {
        match self {
            Queue::Heap(q) => q.peek_hint(),
            Queue::Tournament(q) => q.peek_hint(),
            Queue::Calendar(q) => q.peek_hint(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn time_key_preserves_order() {
        let ts = [
            f64::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            1e-300,
            1.0,
            2.0,
            f64::INFINITY,
        ];
        for w in ts.windows(2) {
            assert!(time_key(w[0]) < time_key(w[1]), "{} {}", w[0], w[1]);
        }
        for t in ts {
            assert_eq!(key_time(time_key(t)).to_bits(), t.to_bits());
        }
    }

    /// A plain sorted reference: the minimum by (time, slot) over a vector.
    fn reference_first(times: &[f64]) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (s, &t) in times.iter().enumerate() {
            if t < f64::INFINITY && best.is_none_or(|(_, bt)| t < bt) {
                best = Some((s, t));
            }
        }
        best
    }

    proptest! {
        /// Both queues agree with the sorted reference after every operation
        /// of a random sequence of sets (with many equal times, to exercise
        /// the tie-break), including emptying slots.
        #[test]
        fn queues_match_reference(n in 1usize..40, ops in prop::collection::vec((0usize..40, 0u8..12), 0..300)) {
            let mut times = vec![f64::INFINITY; n];
            let mut heap = HeapQueue::new(n);
            let mut tree = TournamentQueue::new(n);
            let mut cal = CalendarQueue::new(n);
            for (slot, t) in ops {
                let slot = slot % n;
                let t = if t == 11 { f64::INFINITY } else { f64::from(t) * 0.5 };
                times[slot] = t;
                heap.set(slot, t);
                tree.set(slot, t);
                cal.set(slot, t);
                let r = reference_first(&times);
                prop_assert_eq!(heap.first(), r);
                prop_assert_eq!(tree.first(), r);
                prop_assert_eq!(cal.first(), r);
                prop_assert_eq!(cal.time(slot).to_bits(), t.to_bits());
                prop_assert_eq!(heap.time(slot).to_bits(), t.to_bits());
                prop_assert_eq!(tree.time(slot).to_bits(), t.to_bits());
            }
        }

        /// Engine-like use: take the earliest slot, reschedule it later (or
        /// empty it), and move a few others to later times, with deltas
        /// spread over twelve decades and many exact ties; every queue must
        /// agree with the reference at every step.
        #[test]
        fn queues_match_reference_in_engine_like_use(
            n in 1usize..60,
            seed_times in prop::collection::vec(0u32..1000, 60),
            ops in prop::collection::vec((0u8..14, 0usize..60, 0u8..4), 0..400),
        ) {
            let mut times: Vec<f64> = seed_times[..n].iter().map(|&k| f64::from(k) * 1e-3).collect();
            let mut heap = HeapQueue::new(n);
            let mut tree = TournamentQueue::new(n);
            let mut cal = CalendarQueue::new(n);
            for (s, &t) in times.iter().enumerate() {
                heap.set(s, t);
                tree.set(s, t);
                cal.set(s, t);
            }
            for (decade, other, tie) in ops {
                let r = reference_first(&times);
                prop_assert_eq!(heap.first(), r);
                prop_assert_eq!(tree.first(), r);
                prop_assert_eq!(cal.first(), r);
                let Some((slot, now)) = r else { break };
                let dt = if tie == 0 { 0.0 } else { 10f64.powi(i32::from(decade) - 9) * f64::from(tie) };
                let t = if decade == 13 { f64::INFINITY } else { now + dt };
                times[slot] = t;
                heap.set(slot, t);
                tree.set(slot, t);
                cal.set(slot, t);
                let other = other % n;
                if times[other] < f64::INFINITY && tie == 3 {
                    let t2 = now + dt * 0.5;
                    times[other] = t2;
                    heap.set(other, t2);
                    tree.set(other, t2);
                    cal.set(other, t2);
                }
            }
        }
    }
}
