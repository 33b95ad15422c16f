//! Cache hints: the one x86-64 `prefetcht0` the engine issues, a no-op on
//! other targets and with the `portable` feature. A hint never changes a
//! result (docs/performance.md, "What changed this round").

/// Prefetches the cache line holding `r` (x86-64 `prefetcht0`; nothing
/// elsewhere).
#[inline(always)]
pub(super) fn prefetch<T>(r: &T) {
    #[cfg(all(target_arch = "x86_64", not(feature = "portable")))]
    // SAFETY: `r` is a valid reference; a prefetch never faults and has no
    // architectural effect.
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>((r as *const T).cast());
    }
    #[cfg(not(all(target_arch = "x86_64", not(feature = "portable"))))]
    let _ = r;
}
