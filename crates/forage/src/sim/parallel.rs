//! How a step spreads its work over threads, and the one piece of unsafe code that lets the
//! sense phase write each robot's slot from whichever worker visits it.

/// How a step spreads its work: on the calling thread, or over a rayon pool's workers in
/// chunks of robots. Both give the same bytes, because every robot's sense and observe reads
/// only the step-start snapshot (or the state act left) and writes only its own slots.
#[derive(Clone, Copy)]
pub enum Parallelism<'p> {
    /// Every robot on the calling thread.
    Sequential,
    /// Sense and observe spread over the pool's workers; act stays in robot order.
    Pool(&'p ThreadPool),
}

/// The pool a parallel step runs on.
#[cfg(feature = "parallel")]
pub type ThreadPool = rayon::ThreadPool;

/// Without the feature `parallel` (WebAssembly, which has no threads) there is no pool: this
/// type has no values, so `Parallelism::Pool` cannot be made.
#[cfg(not(feature = "parallel"))]
#[derive(Debug)]
pub enum ThreadPool {}

/// Robots per parallel work item: large enough that scheduling costs little, small enough
/// that two workers share the load of a step evenly.
pub(super) const CHUNK_ROBOTS: usize = 2048;

/// A slice that several threads read and write at distinct indices. It exists for the sense
/// phase, which visits robots in grid order and so cannot split the buffers into chunks by
/// index.
#[cfg(feature = "parallel")]
pub(super) struct Scatter<'s, T> {
    ptr: *mut T,
    len: usize,
    _borrow: std::marker::PhantomData<&'s mut [T]>,
}

// SAFETY: a `Scatter` is only written through `write`, whose callers guarantee that no two
// threads write the same index; `T: Send` lets the values cross threads.
#[cfg(feature = "parallel")]
unsafe impl<T: Send> Sync for Scatter<'_, T> {}

#[cfg(feature = "parallel")]
impl<'s, T> Scatter<'s, T> {
    pub(super) fn new(slice: &'s mut [T]) -> Scatter<'s, T> {
        Scatter { ptr: slice.as_mut_ptr(), len: slice.len(), _borrow: std::marker::PhantomData }
    }

    /// Reads element `idx`.
    ///
    /// # Safety
    /// No other thread may write element `idx` while the `Scatter` lives.
    pub(super) unsafe fn read(&self, idx: usize) -> T
    where
        T: Copy,
    {
        // Invariant: reads stay inside the slice.
        assert!(idx < self.len, "index {idx} outside a slice of {}", self.len);
        // SAFETY: in bounds (asserted) and not written meanwhile (the caller's guarantee).
        unsafe { self.ptr.add(idx).read() }
    }

    /// Overwrites element `idx` (without dropping the old value, so only for `Copy`-like `T`).
    ///
    /// # Safety
    /// No other thread may read or write element `idx` while the `Scatter` lives.
    pub(super) unsafe fn write(&self, idx: usize, value: T) {
        // Invariant: writes stay inside the slice.
        assert!(idx < self.len, "index {idx} outside a slice of {}", self.len);
        // SAFETY: in bounds (asserted) and not aliased (the caller's guarantee).
        unsafe { self.ptr.add(idx).write(value) };
    }
}
