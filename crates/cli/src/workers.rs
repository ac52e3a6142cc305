//! One work queue for the CLI's parallel loops over independent items (the gesture
//! recordings to render and track, the lambda points to score): scoped worker threads, each
//! taking the next unclaimed item, results put back in the items' order so that they do not
//! depend on the thread count. Plain threads rather than a rayon pool: the items themselves
//! render with the scene crate's rayon pool, which a pool of our own would take over.

use anyhow::{Result, anyhow};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `f` of every item on `threads` workers (at least one, at most one per item), in the items'
/// order. After a failure no worker takes a new item, and the first failure in item order is
/// returned; a worker that panics is an error, not a panic.
pub fn map_ordered<T: Sync, R: Send>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> Result<R> + Sync,
) -> Result<Vec<R>> {
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<R>>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    let panicked = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.clamp(1, items.len().max(1)))
            .map(|_| {
                scope.spawn(|| {
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(item) = items.get(i) else { break };
                        let outcome = f(item);
                        let failed = outcome.is_err();
                        if let Ok(mut slots) = slots.lock() {
                            slots[i] = Some(outcome);
                        }
                        if failed {
                            next.store(items.len(), Ordering::Relaxed);
                        }
                    }
                })
            })
            .collect();
        workers.into_iter().any(|w| w.join().is_err())
    });
    let slots = slots
        .into_inner()
        .ok()
        .filter(|_| !panicked)
        .ok_or_else(|| anyhow!("a worker thread panicked"))?;
    // items are claimed in order, so every item before the first failure has its result
    slots
        .into_iter()
        .map(|slot| slot.unwrap_or_else(|| Err(anyhow!("not run: an earlier item failed"))))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_at_any_thread_count() {
        let items: Vec<u64> = (0..37).collect();
        for threads in [1, 2, 5, 64] {
            let out = map_ordered(&items, threads, |&x| Ok(x * x)).unwrap_or_default();
            assert_eq!(
                out,
                items.iter().map(|x| x * x).collect::<Vec<_>>(),
                "{threads}"
            );
        }
        assert!(map_ordered(&[] as &[u64], 3, |&x| Ok(x)).is_ok_and(|v| v.is_empty()));
    }

    #[test]
    fn the_first_failure_in_item_order_is_returned() {
        let items: Vec<u64> = (0..20).collect();
        for threads in [1, 3] {
            let err = map_ordered(&items, threads, |&x| {
                if x >= 7 {
                    Err(anyhow!("item {x} failed"))
                } else {
                    Ok(x)
                }
            });
            let msg = err.err().map(|e| e.to_string()).unwrap_or_default();
            assert_eq!(msg, "item 7 failed", "{threads} thread(s)");
        }
    }

    #[test]
    fn a_panicking_worker_is_an_error() {
        let out = map_ordered(&[1u8, 2, 3], 2, |&x| {
            assert!(x != 2, "worker panic under test");
            Ok(x)
        });
        assert!(out.is_err_and(|e| e.to_string().contains("panicked")));
    }
}
