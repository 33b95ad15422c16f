//! The reference queue: `std::collections::BinaryHeap` with lazy deletion.
//!
//! `set` pushes a new entry and records the slot's current entry; `first`
//! discards stale entries (whose value is no longer the slot's current one)
//! from the top. When stale entries outnumber live ones by 3 to 1 the heap
//! is rebuilt from the live values, which bounds memory at `O(N)`.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::{entry, entry_slot, entry_time, EventQueue};

/// A lazy-deletion binary heap over slots.
#[derive(Debug, Clone)]
pub struct HeapQueue {
    heap: BinaryHeap<Reverse<u128>>,
    current: Vec<u128>,
}

/// The value of an empty slot: sorts after every finite time.
const EMPTY: u128 = u128::MAX;

impl HeapQueue {
    /// `n` empty slots.
    pub fn new(n: usize) -> Self {
        Self {
            heap: BinaryHeap::with_capacity(4 * n + 16),
            current: vec![EMPTY; n],
        }
    }

    fn rebuild(&mut self) {
        let live: Vec<Reverse<u128>> = self
            .current
            .iter()
            .filter(|&&e| e != EMPTY)
            .map(|&e| Reverse(e))
            .collect();
        self.heap = BinaryHeap::from(live);
    }
}

impl EventQueue for HeapQueue {
    fn set(&mut self, slot: usize, time: f64) {
        if time == f64::INFINITY {
            self.current[slot] = EMPTY;
            return;
        }
        let e = entry(time, slot);
        self.current[slot] = e;
        self.heap.push(Reverse(e));
        if self.heap.len() > 4 * self.current.len() + 16 {
            self.rebuild();
        }
    }

    fn first(&mut self) -> Option<(usize, f64)> {
        while let Some(&Reverse(e)) = self.heap.peek() {
            let slot = entry_slot(e);
            if self.current[slot] == e {
                return Some((slot, entry_time(e)));
            }
            self.heap.pop();
        }
        None
    }

    fn time(&self, slot: usize) -> f64 {
        match self.current[slot] {
            EMPTY => f64::INFINITY,
            e => entry_time(e),
        }
    }
}
