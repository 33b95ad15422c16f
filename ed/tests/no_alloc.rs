//! No allocation per event in steady state (issue 6).
//!
//! A counting global allocator wraps the system one; a thread-local switch
//! arms it only around the measured events of the current test thread, and
//! the count is thread-local too, so the test harness's own threads, the
//! other tests running in parallel and the set-up do not count. After a
//! warm-up (the queue's and any scratch buffer's capacity settle), 10^5
//! events must run without a single allocation or reallocation.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ed::{EdParams, Engine, QueueKind};

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    /// Allocations on this thread while armed.
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may be gone during thread teardown.
    if ARMED.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCS.try_with(|c| c.set(c.get() + 1));
    }
}

fn allocs() -> u64 {
    ALLOCS.with(Cell::get)
}

// SAFETY: forwards every call to `System` unchanged; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Events timed after the warm-up.
const EVENTS: u64 = 100_000;

/// Runs `warm` events, then counts allocations over [`EVENTS`] events.
fn allocations_in_steady_state(e: &mut Engine, warm: u64) -> u64 {
    for _ in 0..warm {
        e.step(&mut ()).unwrap().expect("the run goes on");
    }
    let before = allocs();
    ARMED.with(|a| a.set(true));
    let mut done = 0;
    for _ in 0..EVENTS {
        if e.step(&mut ()).unwrap().is_some() {
            done += 1;
        }
    }
    ARMED.with(|a| a.set(false));
    assert_eq!(done, EVENTS, "every step found an event");
    allocs() - before
}

fn gas(queue: QueueKind) -> Engine {
    Engine::new(
        &common::gas(32, 32, 0.5, 7),
        EdParams {
            queue,
            ..EdParams::default()
        },
    )
    .unwrap()
}

#[test]
fn the_counter_sees_allocations() {
    // The instrument itself: an allocation while armed is counted.
    let before = allocs();
    ARMED.with(|a| a.set(true));
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(16));
    ARMED.with(|a| a.set(false));
    drop(v);
    assert_eq!(allocs() - before, 1);
}

#[test]
fn gas_steady_state_does_not_allocate_tournament() {
    // Zero, not "few": the loop writes into preallocated arrays only.
    assert_eq!(
        allocations_in_steady_state(&mut gas(QueueKind::Tournament), 50_000),
        0
    );
}

#[test]
fn gas_steady_state_does_not_allocate_calendar() {
    // The calendar's "near" buffer reaches its high-water mark during the
    // warm-up (a bucket holds about 2 events on average, and 50 000 events
    // see many rebuilds); after that, zero.
    assert_eq!(
        allocations_in_steady_state(&mut gas(QueueKind::Calendar), 50_000),
        0
    );
}

#[test]
fn pipe_with_gravity_and_walls_does_not_allocate() {
    // Gravity, three walls, dissipation and friction: the other code path
    // (TC on, as in queues_agree, so the box cannot collapse meanwhile).
    let params = EdParams {
        t_c: 1e-5,
        ..EdParams::default()
    };
    let mut e = Engine::new(&common::pipe_box(12, 20, 5), params).unwrap();
    assert_eq!(allocations_in_steady_state(&mut e, 20_000), 0);
}
