//! The system allocator, keeping per thread, for the threads that asked, the allocations made
//! (reallocations count as one each) and the live and peak heap bytes. The `it` binary makes
//! it the global allocator; other threads pay one thread-local check an allocation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

pub struct Tracking;

thread_local! {
    static TRACKED: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    static LIVE: Cell<i64> = const { Cell::new(0) };
    static PEAK: Cell<i64> = const { Cell::new(0) };
}

fn seen(allocation: bool, bytes: i64) {
    // `try_with`: the allocator also runs while thread-locals are torn down.
    let _ = TRACKED.try_with(|t| {
        if t.get() {
            if allocation {
                ALLOCATIONS.with(|a| a.set(a.get() + 1));
            }
            let live = LIVE.with(|l| {
                l.set(l.get() + bytes);
                l.get()
            });
            PEAK.with(|p| p.set(p.get().max(live)));
        }
    });
}

unsafe impl GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        seen(true, layout.size() as i64);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        seen(true, layout.size() as i64);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        seen(true, new_size as i64 - layout.size() as i64);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        seen(false, -(layout.size() as i64));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Runs `f` with this thread tracked: what it returns, the allocations it made, and the peak
/// heap bytes above the start it reached.
pub fn tracked<T>(f: impl FnOnce() -> T) -> (T, usize, i64) {
    ALLOCATIONS.with(|a| a.set(0));
    LIVE.with(|l| l.set(0));
    PEAK.with(|p| p.set(0));
    TRACKED.with(|t| t.set(true));
    let out = f();
    TRACKED.with(|t| t.set(false));
    (out, ALLOCATIONS.with(Cell::get), PEAK.with(Cell::get))
}

/// What `f` returns and the peak heap bytes above the start that this thread reaches while it
/// runs.
pub fn peak_of<T>(f: impl FnOnce() -> T) -> (T, i64) {
    let (out, _, peak) = tracked(f);
    (out, peak)
}
