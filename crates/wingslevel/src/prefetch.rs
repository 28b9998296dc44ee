//! Software prefetch: ask the processor to start loading a value's memory into the cache
//! before it is needed.
//!
//! A batch of thousands of environments (or simulators) stepped a few steps per call
//! streams every one of them through the cache on each call: at 4,096 environments of
//! about 3.4 KB each the batch does not fit in the cache, and each group of [`LANES`]
//! would wait for about 200 cache lines from memory. Prefetching the next group while the
//! current one computes hides most of that wait.
//!
//! A prefetch is only a hint: it never faults, never changes a value and so never changes
//! a result. On processors other than x86-64 it does nothing.
//!
//! [`LANES`]: crate::lane::LANES

/// The size of a cache line on the processors this targets, in bytes.
const LINE: usize = 64;

/// Hint that the `count * size_of::<T>()` bytes from `first` will be read (and written)
/// soon: one prefetch per cache line into every cache level. Memory that the values point
/// to (their vectors and boxes) is not fetched. The pointer is never dereferenced, so any
/// address is allowed (a caller holding a mutable borrow of the slice can pass
/// `slice.as_ptr().wrapping_add(i)`).
#[inline]
pub fn prefetch<T>(first: *const T, count: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let base = first.cast::<i8>();
        let mut off = 0;
        while off < count * std::mem::size_of::<T>() {
            // SAFETY: a prefetch is a hint: it never faults, whatever the address, and
            // reads nothing into the program (SSE, the x86-64 baseline).
            unsafe { _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(off)) };
            off += LINE;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (first, count);
}
