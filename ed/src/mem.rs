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
}
