//! Hints that memory will be read soon, for turns that would otherwise
//! wait on a cache miss (nothing where there is no such instruction).

/// A hint that `value` will be read soon: each of its cache lines
/// prefetched.
#[inline(always)]
pub(crate) fn prefetch<T>(value: &T) {
    prefetch_bytes(value, std::mem::size_of::<T>());
}

/// [`prefetch`] of the first `bytes` of `value`.
#[inline(always)]
pub(crate) fn prefetch_bytes<T>(value: &T, bytes: usize) {
    debug_assert!(bytes <= std::mem::size_of::<T>());
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let start = (value as *const T).cast::<i8>();
        for offset in (0..bytes).step_by(64) {
            // SAFETY: a prefetch reads nothing and cannot fault; the
            // address is inside `value`.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(start.add(offset)) };
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (value, bytes);
}
