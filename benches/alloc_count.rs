//! Heap allocations per tracking estimate after warm-up (issue 13 asks for 0): a counting
//! global allocator around the system one. Prints the counts of the stream's path (a
//! [`Tracker`], as the session runs it; tests/speed_alloc.rs asserts 0) and of
//! `Estimator::estimate` with a warm start (the nested fit, which allocates);
//! `cargo bench --bench alloc_count`.

mod common;

use cablescope::estimate::{Estimate, Estimator, SlackChoice, Tracker};
use common::{estimator, sensing_mm};
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting allocations (reallocations count as one each) and bytes.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static BYTES: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(new_size, Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations and bytes of one tracking estimate from `prev` to `next`, the mean over `runs`
/// after `runs` of warm-up.
fn per_estimate(est: &Estimator, next: &[f64], prev: &Estimate, runs: usize) -> (f64, f64) {
    let step = || {
        let e = est
            .estimate(black_box(next), &SlackChoice::Auto, Some(prev))
            .unwrap();
        assert!(!e.searched, "the tracking step must keep the slack choice");
        black_box(e);
    };
    for _ in 0..runs {
        step();
    }
    let (a0, b0) = (
        ALLOCATIONS.load(Ordering::Relaxed),
        BYTES.load(Ordering::Relaxed),
    );
    for _ in 0..runs {
        step();
    }
    let a = ALLOCATIONS.load(Ordering::Relaxed) - a0;
    let b = BYTES.load(Ordering::Relaxed) - b0;
    (a as f64 / runs as f64, b as f64 / runs as f64)
}

/// Allocations and bytes of one tracked sample, alternating between readings `a` and `b` (each
/// step a 0.05 N change) after `runs` of warm-up.
fn per_tracked(est: &Estimator, a: &[f64], b: &[f64], runs: usize) -> (f64, f64) {
    let mut tracker = Tracker::new();
    let mut step = |i: usize| {
        let d = if i.is_multiple_of(2) { a } else { b };
        let e = tracker
            .estimate(est, black_box(d), &SlackChoice::Auto)
            .unwrap();
        assert!(
            i == 0 || !e.searched,
            "the tracking step must keep the slack choice"
        );
        black_box(e.tensions_n[0]);
    };
    for i in 0..runs {
        step(i);
    }
    let (a0, b0) = (
        ALLOCATIONS.load(Ordering::Relaxed),
        BYTES.load(Ordering::Relaxed),
    );
    for i in 0..runs {
        step(i);
    }
    let a = ALLOCATIONS.load(Ordering::Relaxed) - a0;
    let b = BYTES.load(Ordering::Relaxed) - b0;
    (a as f64 / runs as f64, b as f64 / runs as f64)
}

fn main() {
    let runs = 200;
    let single = estimator("single-3");
    let prev = single
        .estimate(
            &sensing_mm(&single, &[4.0, 1.0, 0.0]),
            &SlackChoice::Auto,
            None,
        )
        .unwrap();
    let next = sensing_mm(&single, &[4.05, 1.0, 0.0]);
    let (a, b) = per_tracked(&single, &prev.measured_mm, &next, runs);
    println!("single-3 tracking estimate: {a:.0} heap allocations, {b:.0} bytes (target 0)");
    let (a, b) = per_estimate(&single, &next, &prev, runs);
    println!(
        "single-3 Estimator::estimate, warm (nested fit): {a:.0} heap allocations, {b:.0} bytes"
    );

    let two = estimator("two-6");
    let prev2 = two
        .estimate(
            &sensing_mm(&two, &[2.0, 1.0, 0.0, 0.0, 1.0, 3.0]),
            &SlackChoice::Auto,
            None,
        )
        .unwrap();
    let next2 = sensing_mm(&two, &[2.05, 1.0, 0.0, 0.0, 1.0, 3.05]);
    let (a, b) = per_tracked(&two, &prev2.measured_mm, &next2, runs);
    println!("two-6 tracking estimate: {a:.0} heap allocations, {b:.0} bytes (target 0)");
    let (a, b) = per_estimate(&two, &next2, &prev2, runs);
    println!("two-6 Estimator::estimate, warm (nested fit): {a:.0} heap allocations, {b:.0} bytes");
}
