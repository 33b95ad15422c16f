//! The machine's memory latency against the size of the data touched: the
//! figure behind the large-N rates (docs/performance.md, "The remaining
//! gaps measured"). Not an engine test: a pointer chase, each load's
//! address the result of the one before, over one random cycle through
//! every 64-byte line of a buffer, so that neither the out-of-order core
//! nor the hardware prefetchers can overlap the misses. Once on 4 KiB
//! pages and once on buffers advised onto huge pages (Linux,
//! `madvise(MADV_HUGEPAGE)`, as the engine advises its big arrays).
//!
//! `#[ignore]`d (about a minute):
//! `cargo test -p ed --release --test latency -- --ignored --nocapture`
//! (`LAT_MB=1,16,256` picks the buffer sizes in MiB).

use rand::{Rng, SeedableRng};
use std::time::Instant;

/// One cache line: the index of the next line to visit, padded.
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct Line {
    next: usize,
    _pad: [usize; 7],
}

/// A buffer of `n` lines linked into one cycle through all of them in a
/// random order (Sattolo's shuffle: a uniformly random single cycle), from
/// a fixed seed.
fn cycle(n: usize, huge: bool) -> Vec<Line> {
    let mut v: Vec<Line> = Vec::with_capacity(n);
    if huge {
        advise_huge(&v);
    }
    v.resize(
        n,
        Line {
            next: 0,
            _pad: [0; 7],
        },
    );
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    for i in (1..n).rev() {
        let j = rng.random_range(0..i);
        order.swap(i, j);
    }
    for k in 0..n {
        v[order[k]].next = order[(k + 1) % n];
    }
    v
}

/// Asks for huge pages under the buffer (a hint, as `ed`'s own arrays).
fn advise_huge(v: &Vec<Line>) {
    #[cfg(target_os = "linux")]
    {
        let bytes = v.capacity() * std::mem::size_of::<Line>();
        let page = 4096;
        let start = v.as_ptr() as usize;
        let (lo, hi) = (start.div_ceil(page) * page, (start + bytes) / page * page);
        if hi > lo {
            // SAFETY: `[lo, hi)` is page-aligned inside the buffer `v`
            // owns; MADV_HUGEPAGE changes only how the kernel backs it.
            unsafe {
                libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = v;
}

/// Nanoseconds per dependent load over `mb` MiB, and the cycle's length
/// as walked (the number of lines if the cycle is whole).
fn chase(mb: usize, huge: bool) -> (f64, usize) {
    let n = mb * (1 << 20) / 64;
    let v = cycle(n, huge);
    // The cycle's length: walk it once (this also warms the pages).
    let (mut p, mut len) = (v[0].next, 1);
    while p != 0 {
        p = v[p].next;
        len += 1;
    }
    let steps = 20_000_000;
    let start = Instant::now();
    let mut p = 0;
    for _ in 0..steps {
        p = v[p].next;
    }
    let ns = start.elapsed().as_secs_f64() * 1e9 / steps as f64;
    std::hint::black_box(p);
    (ns, len)
}

#[test]
#[ignore]
fn dependent_load_latency_against_size() {
    let sizes: Vec<usize> = std::env::var("LAT_MB")
        .ok()
        .map(|s| {
            s.split(',')
                .map(|x| {
                    x.trim()
                        .parse()
                        .expect("LAT_MB: sizes in MiB, comma-separated")
                })
                .collect()
        })
        .unwrap_or_else(|| vec![1, 4, 16, 64, 256]);
    eprintln!("MiB | ns per load, 4 KiB pages | ns per load, huge pages advised");
    for &mb in &sizes {
        assert!(mb >= 1, "LAT_MB: sizes of at least 1 MiB, got {mb}");
        let (small, len_small) = chase(mb, false);
        let (huge, len_huge) = chase(mb, true);
        eprintln!("{mb} | {small:.1} | {huge:.1}");
        // The chase visited every line: one cycle through the buffer, so
        // the figure is over all of it.
        let n = mb * (1 << 20) / 64;
        assert_eq!((len_small, len_huge), (n, n), "{mb} MiB: not one cycle");
    }
}
