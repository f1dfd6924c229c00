//! The search loop allocates nothing per iteration: counted with a global allocator that
//! tallies the allocations of the thread under test (a global tally also counts the test
//! harness's own threads, which allocate now and then while they wait).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use hstraj::paper::paper_problem;
use hstraj::{harmony_search, ConstraintHandling, Control, Evaluator, HarmonyConfig};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // `try_with`: the thread-local may already be gone while a thread shuts down.
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_of(f: impl FnOnce()) -> usize {
    let before = allocations();
    f();
    allocations() - before
}

#[test]
fn no_allocation_per_iteration_or_per_candidate() {
    search_allocations_do_not_grow_with_iterations();
    candidate_evaluation_does_not_allocate();
}

fn search_allocations_do_not_grow_with_iterations() {
    let problem = paper_problem();
    let run = |iterations| {
        allocations_of(|| {
            let config = HarmonyConfig { iterations, ..HarmonyConfig::default() };
            harmony_search(&problem, &config, ConstraintHandling::TimeScaling, &Control::default()).unwrap();
        })
    };
    let (short, long) = (run(1_000), run(100_000));
    assert_eq!(short, long, "1,000 iterations: {short} allocations, 100,000: {long}");
}

fn candidate_evaluation_does_not_allocate() {
    let problem = paper_problem();
    let mut evaluator = Evaluator::new(&problem);
    let shape = [0.3, 0.7, 1.0, 0.6, 0.3];
    let count = allocations_of(|| {
        for _ in 0..1000 {
            std::hint::black_box(evaluator.rank(&problem, &shape, &[]));
            std::hint::black_box(evaluator.score(&problem, &shape, &[]));
        }
    });
    assert_eq!(count, 0);
}
