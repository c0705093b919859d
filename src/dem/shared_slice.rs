//! A slice lent to the threads of one step, each taking the parts it owns at that moment. The step's
//! schedule (see `blocks`) is what makes the parts disjoint in time; this type only carries the pointer and
//! checks bounds.

use std::marker::PhantomData;
use std::ops::Range;

/// A `&mut [T]` lent to several threads at once, with unsafe accessors whose callers keep the parts they
/// take disjoint in time.
pub(crate) struct SharedSlice<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: a `SharedSlice` is a `&mut [T]` (sent with it, the elements may be written and dropped in place
// on the receiving thread), which is `Send` for `T: Send`.
unsafe impl<T: Send> Send for SharedSlice<'_, T> {}
// SAFETY: through a shared `&SharedSlice`, several threads take `&mut T` (`get_mut`, `set`: elements move
// between threads, so `T: Send`) and `&T` at once (`get`: elements are shared, so `T: Sync`); the
// accessors' callers guarantee that no element is written by one thread while another reads or writes it.
unsafe impl<T: Send + Sync> Sync for SharedSlice<'_, T> {}

impl<'a, T> SharedSlice<'a, T> {
    /// Lends `v`.
    pub(crate) fn new(v: &'a mut [T]) -> Self {
        Self {
            ptr: v.as_mut_ptr(),
            len: v.len(),
            _borrow: PhantomData,
        }
    }

    /// The number of elements.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Elements `r`, shared.
    ///
    /// # Safety
    /// No thread may write any of them while the returned slice lives.
    #[inline(always)]
    pub(crate) unsafe fn get(&self, r: Range<usize>) -> &[T] {
        assert!(r.start <= r.end && r.end <= self.len);
        // SAFETY: in bounds (checked); no concurrent writer by the caller's contract.
        unsafe { std::slice::from_raw_parts(self.ptr.add(r.start), r.len()) }
    }

    /// Elements `r`, exclusive.
    ///
    /// # Safety
    /// No other thread may read or write any of them while the returned slice lives.
    #[allow(clippy::mut_from_ref)]
    #[inline(always)]
    pub(crate) unsafe fn get_mut(&self, r: Range<usize>) -> &mut [T] {
        assert!(r.start <= r.end && r.end <= self.len);
        // SAFETY: in bounds (checked); exclusive by the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(r.start), r.len()) }
    }

    /// A pointer to element `k`, for writes through it.
    ///
    /// # Safety
    /// As `set`, while the pointer is used.
    #[inline(always)]
    pub(crate) unsafe fn ptr(&self, k: usize) -> *mut T {
        assert!(k < self.len);
        // SAFETY: in bounds (checked).
        unsafe { self.ptr.add(k) }
    }

    /// Set element `k`.
    ///
    /// # Safety
    /// No other thread may read or write element `k` meanwhile.
    #[inline(always)]
    pub(crate) unsafe fn set(&self, k: usize, v: T) {
        assert!(k < self.len);
        // SAFETY: in bounds (checked); exclusive by the caller's contract.
        unsafe { self.ptr.add(k).write(v) }
    }
}
