//! The thread pools the binding runs the core's parallel work on: one per concurrent call.
//!
//! With rayon's one global pool, a call made while another's parallel work was under way
//! waited for all of it: rayon's workers take their own and each other's queued tasks before
//! a newly injected job, so a solve with `time_limit=0.05` beside a free-knot solve on
//! another Python thread returned after 1.06-1.21 s (its first native or search task started
//! only when the other's portfolio level had finished). Each call with more than one task
//! now leases a pool of its own for its duration, of its share of the cores (a call with one
//! task runs it on its own thread, `problem::run_detached`): concurrent calls share the
//! cores through the operating system's scheduler, as threads do, and each one's deadline
//! holds. A pool is reused by the next call of its size once its lease ends, so one caller
//! builds one pool, once.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

use rayon::{ThreadPool, ThreadPoolBuilder};

/// Threads a pool for many tasks gets: rayon's own rule for its default pool
/// (`RAYON_NUM_THREADS` where it is a positive number, else one per logical core).
fn cores() -> usize {
    static CORES: OnceLock<usize> = OnceLock::new();
    *CORES.get_or_init(|| {
        let given = std::env::var("RAYON_NUM_THREADS").ok().and_then(|text| text.parse::<usize>().ok());
        given.filter(|&n| n > 0).unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    })
}

/// Idle pools kept for the next calls: as many as calls have run at once, up to this many
/// (beyond, a lease's pool is dropped at its end and its threads exit).
const MOST_IDLE: usize = 8;

/// The leases under way.
static ACTIVE: AtomicUsize = AtomicUsize::new(0);

/// The idle pools, each with its number of threads.
static IDLE: Mutex<Vec<(usize, ThreadPool)>> = Mutex::new(Vec::new());

/// A pool for one call's parallel work, back among the idle ones when dropped.
pub struct Lease(Option<(usize, ThreadPool)>);

impl Lease {
    /// An idle pool of as many threads as the call has tasks, up to its share of the cores
    /// (`cores` over the calls under way, this one included), or a new one: a pool with
    /// more threads than tasks would keep its idle threads searching for work beside the
    /// busy ones, and a pool of every core for each of many concurrent calls would start
    /// calls times cores threads (a thread pool of 64 callers on 64 cores: 4,096). `Err`
    /// with rayon's message where threads cannot be made.
    pub fn take(tasks: usize) -> Result<Lease, String> {
        let calls = ACTIVE.fetch_add(1, Ordering::Relaxed) + 1;
        let lease = Lease::build(tasks.clamp(1, (cores() / calls).max(1)));
        if lease.is_err() {
            ACTIVE.fetch_sub(1, Ordering::Relaxed);
        }
        lease
    }

    fn build(threads: usize) -> Result<Lease, String> {
        let mut idle = IDLE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let found = idle.iter().position(|(size, _)| *size == threads).map(|i| idle.swap_remove(i));
        drop(idle);
        let pool = match found {
            Some((_, pool)) => pool,
            None => ThreadPoolBuilder::new()
                .num_threads(threads)
                .thread_name(|i| format!("hstraj-{i}"))
                .build()
                .map_err(|err| format!("could not start the core's threads: {err}"))?,
        };
        Ok(Lease(Some((threads, pool))))
    }

    /// `work` on this pool (its parallel iterators use it), from the calling thread.
    pub fn install<T: Send>(&self, work: impl FnOnce() -> T + Send) -> T {
        self.0.as_ref().expect("a lease holds its pool until dropped").1.install(work)
    }
}

impl Drop for Lease {
    fn drop(&mut self) {
        ACTIVE.fetch_sub(1, Ordering::Relaxed);
        if let Some(entry) = self.0.take() {
            let mut idle = IDLE.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            if idle.len() < MOST_IDLE {
                idle.push(entry);
            }
        }
    }
}
