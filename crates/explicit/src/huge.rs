//! Large arrays backed by transparent huge pages where the OS offers them (Linux
//! `MADV_HUGEPAGE`): the kernels index node and bond arrays of tens of megabytes at random,
//! and with 4 KiB pages the TLB misses cost as much as the cache misses.

/// Arrays below this many bytes are left alone.
const MIN_BYTES: usize = 4 << 20;

/// An empty vector with room for `cap` elements, its pages advised as huge before first use.
pub(crate) fn with_capacity<T>(cap: usize) -> Vec<T> {
    let v = Vec::with_capacity(cap);
    advise(&v);
    v
}

/// `vec![value; n]`, advised as huge before it is written.
pub(crate) fn filled<T: Clone>(n: usize, value: T) -> Vec<T> {
    let mut v = with_capacity(n);
    v.resize(n, value);
    v
}

/// Collects an exact-size iterator into an advised vector.
pub(crate) fn collect<T>(it: impl ExactSizeIterator<Item = T>) -> Vec<T> {
    let mut v = with_capacity(it.len());
    v.extend(it);
    v
}

#[cfg(target_os = "linux")]
fn advise<T>(v: &Vec<T>) {
    let bytes = v.capacity() * std::mem::size_of::<T>();
    if bytes < MIN_BYTES {
        return;
    }
    const PAGE: usize = 2 << 20;
    let start = v.as_ptr() as usize;
    let aligned = start.div_ceil(PAGE) * PAGE;
    let end = (start + bytes) / PAGE * PAGE;
    if end > aligned {
        // SAFETY: the range lies inside the vector's own allocation; MADV_HUGEPAGE only
        // changes how the kernel backs those pages, never their contents, and failure is
        // harmless (the pages stay small), so the return value is ignored.
        unsafe {
            libc::madvise(aligned as *mut libc::c_void, end - aligned, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise<T>(_v: &Vec<T>) {}
