//! Buffers kept per thread from one plan to the next.
//!
//! A plan's largest buffers (the jerk stage's LP rows and interior-point state, TOPP-RA's bounds
//! on the fine grid: up to a megabyte each) are above the allocator's threshold for mapping
//! memory directly, so allocated anew they are mapped, faulted in page by page (4 KiB each) and
//! unmapped again on every plan: 660 page faults a plan without jerk, half its time, and 800 with
//! one. [`take`] hands out the vector of that type [`give`] kept last on this thread, emptied,
//! with its capacity.

use std::any::Any;
use std::cell::RefCell;

/// Most vectors kept per thread (the planner gives back fewer than this).
const KEPT: usize = 16;
/// Largest vector kept (bytes): one of a plan on a grid of the default size is 0.1-1 MB; one of a
/// plan on 100 000 nodes is dropped rather than held by the thread for good.
const MAX_BYTES: usize = 8 << 20;

thread_local! {
    static SPARE: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

/// An empty vector: the last one of its type given back on this thread, or a new one.
pub fn take<T: 'static>() -> Vec<T> {
    SPARE
        .with(|spare| {
            let mut spare = spare.try_borrow_mut().ok()?;
            let at = spare.iter().position(|b| b.is::<Vec<T>>())?;
            spare.swap_remove(at).downcast::<Vec<T>>().ok()
        })
        .map(|mut v| {
            v.clear();
            *v
        })
        .unwrap_or_default()
}

/// Keeps `v` for the next [`take`] of its type on this thread (unless it is empty or larger than
/// [`MAX_BYTES`]).
pub fn give<T: 'static>(v: Vec<T>) {
    if v.capacity() == 0 || v.capacity().saturating_mul(std::mem::size_of::<T>()) > MAX_BYTES {
        return;
    }
    SPARE.with(|spare| {
        if let Ok(mut spare) = spare.try_borrow_mut() {
            if spare.len() < KEPT {
                spare.push(Box::new(v));
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A vector given back is handed out again, empty and with its capacity, to a take of its own
    /// type only.
    #[test]
    fn a_vector_given_back_is_taken_again_empty() {
        let mut v: Vec<u32> = Vec::with_capacity(1000);
        v.extend(0..10);
        let ptr = v.as_ptr();
        give(v);
        let w: Vec<f32> = take();
        assert_eq!(w.capacity(), 0, "another type gets a new vector");
        let u: Vec<u32> = take();
        assert_eq!((u.len(), u.as_ptr()), (0, ptr));
        assert!(u.capacity() >= 1000);
        let again: Vec<u32> = take();
        assert_eq!(again.capacity(), 0, "each vector is handed out once");
        // A vector larger than MAX_BYTES is not kept.
        give(Vec::<u64>::with_capacity(MAX_BYTES / 8 + 1));
        assert_eq!(take::<u64>().capacity(), 0);
    }
}
