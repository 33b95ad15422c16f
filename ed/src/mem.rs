//! Large arrays on transparent huge pages (Linux).
//!
//! At large N every event starts at a random place in space, so its first
//! reads of the particle records, the queue and the cell heads land on
//! random pages: with 4 KiB pages each is a TLB miss and a page walk on
//! top of the cache miss (the records of 10^6 disks span about 40 000
//! pages, far beyond the TLB's reach). Asking the kernel to back the big
//! arrays with 2 MiB pages (`madvise(MADV_HUGEPAGE)`, honoured when
//! `/sys/kernel/mm/transparent_hugepage/enabled` is `madvise` or `always`)
//! removes most of those walks: measured +8 % and +59 % collisions per
//! second of CPU time at N = 10^6 in two alternating pairs on a loaded
//! machine (docs/performance.md). It is a hint: contents and results do
//! not depend on it, and it is skipped for arrays under 4 MiB and on other
//! systems.

/// Arrays smaller than this are left alone (a few huge pages at most).
const MIN_BYTES: usize = 4 << 20;

/// `vec![fill; n]` whose buffer is advised onto huge pages before it is
/// first written.
pub(crate) fn huge_vec<T: Clone>(n: usize, fill: T) -> Vec<T> {
    let mut v = huge_with_capacity(n);
    v.resize(n, fill);
    v
}

/// `Vec::with_capacity(n)`, advised onto huge pages.
pub(crate) fn huge_with_capacity<T>(n: usize) -> Vec<T> {
    let v = Vec::with_capacity(n);
    advise_huge(&v);
    v
}

/// Advises the buffer of `v` (its whole capacity) onto huge pages.
fn advise_huge<T>(v: &Vec<T>) {
    let bytes = v.capacity() * std::mem::size_of::<T>();
    if bytes < MIN_BYTES {
        return;
    }
    #[cfg(target_os = "linux")]
    {
        const PAGE: usize = 4096;
        let start = v.as_ptr() as usize;
        let lo = start.div_ceil(PAGE) * PAGE;
        let hi = (start + bytes) / PAGE * PAGE;
        if hi > lo {
            // SAFETY: `[lo, hi)` is page-aligned and lies inside the buffer
            // `v` owns; MADV_HUGEPAGE only changes how the kernel backs
            // those pages, never their contents or validity. The result is
            // ignored: it is a hint.
            unsafe {
                libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_vectors_hold_what_they_were_given() {
        // Above and below the threshold: the same contents either way.
        for n in [10, 1 << 20] {
            let v = huge_vec(n, 7u64);
            assert_eq!(v.len(), n);
            assert!(v.iter().all(|&x| x == 7));
            let w: Vec<u32> = huge_with_capacity(n);
            assert!(w.is_empty() && w.capacity() >= n);
        }
    }

    /// The machine's memory latency against the size of the data touched:
    /// the figure behind the large-N rates (docs/performance.md, "The
    /// remaining gaps measured"). Not an engine test: a pointer chase,
    /// each load's address the result of the one before, over one random
    /// cycle through every 64-byte line of a buffer, so that neither the
    /// out-of-order core nor the hardware prefetchers can overlap the
    /// misses. Once on a plain vector (4 KiB pages) and once on one from
    /// [`huge_with_capacity`], as the engine allocates its big arrays
    /// (advised only from [`MIN_BYTES`] on).
    ///
    /// `#[ignore]`d (about half a minute):
    /// `cargo test -p ed --release --lib latency -- --ignored --nocapture`
    /// (`LAT_MB=1,16,256` picks the buffer sizes in MiB).
    #[test]
    #[ignore]
    fn dependent_load_latency_against_size() {
        use rand::{Rng, SeedableRng};
        use std::time::Instant;

        /// One cache line: the index of the next line to visit, padded.
        #[derive(Clone, Copy)]
        #[repr(C, align(64))]
        struct Line {
            next: usize,
            _pad: [usize; 7],
        }

        /// `n` lines linked into one cycle through all of them in a random
        /// order (Sattolo's shuffle: a uniformly random single cycle), from
        /// a fixed seed, in `v` (empty, with capacity for them).
        fn cycle(mut v: Vec<Line>, n: usize) -> Vec<Line> {
            let blank = Line {
                next: 0,
                _pad: [0; 7],
            };
            v.resize(n, blank);
            let mut order: Vec<usize> = (0..n).collect();
            let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
            for i in (1..n).rev() {
                order.swap(i, rng.random_range(0..i));
            }
            for k in 0..n {
                v[order[k]].next = order[(k + 1) % n];
            }
            v
        }

        /// Nanoseconds per dependent load over the cycle `v`, and the
        /// cycle's length as walked (its number of lines if it is whole).
        fn chase(v: &[Line]) -> (f64, usize) {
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
            let ns = start.elapsed().as_secs_f64() * 1e9 / f64::from(steps);
            std::hint::black_box(p);
            (ns, len)
        }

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
            let n = mb * (1 << 20) / 64;
            let (small, len_small) = chase(&cycle(Vec::with_capacity(n), n));
            let (huge, len_huge) = chase(&cycle(huge_with_capacity(n), n));
            eprintln!("{mb} | {small:.1} | {huge:.1}");
            // The chase visited every line: one cycle through the buffer,
            // so the figure is over all of it.
            assert_eq!((len_small, len_huge), (n, n), "{mb} MiB: not one cycle");
        }
    }
}
