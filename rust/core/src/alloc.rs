//! Allocations sized by user input, checked before they are made. A request the machine
//! cannot hold is refused with [`Error::TooLarge`] (the size, the limit and how to reduce
//! it) instead of aborting the process, as a failed `Vec` allocation would.
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// 0: not set yet (read from the machine on first use).
static LIMIT: AtomicU64 = AtomicU64::new(0);

/// The most bytes one user-sized buffer may take: the machine's physical memory (Linux
/// `/proc/meminfo` MemTotal) unless set with [`set_limit`]; unlimited where it cannot be read.
pub fn limit() -> u64 {
    match LIMIT.load(Ordering::Relaxed) {
        0 => {
            let total = physical_memory().unwrap_or(u64::MAX);
            LIMIT.store(total, Ordering::Relaxed);
            total
        }
        n => n,
    }
}

/// Set the limit of [`limit`] (bytes, > 0).
pub fn set_limit(bytes: u64) -> Result<()> {
    if bytes == 0 {
        return Err(Error::InvalidParameter {
            name: "memory limit",
            value: 0.0,
            allowed: "> 0 bytes",
        });
    }
    LIMIT.store(bytes, Ordering::Relaxed);
    Ok(())
}

fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// Check that `count` items of `item_bytes` each fit under the limit; `what` names the
/// buffer and `hint` says how to make it smaller.
pub fn check(
    what: &'static str,
    count: usize,
    item_bytes: usize,
    hint: &'static str,
) -> Result<()> {
    let bytes = (count as f64) * (item_bytes as f64);
    let limit = limit();
    if bytes > limit as f64 {
        return Err(Error::TooLarge {
            what,
            bytes,
            limit: limit as f64,
            hint,
        });
    }
    Ok(())
}

/// Types whose all-zero bytes are a valid value, equal to `T::default()`: a buffer of them
/// can come zeroed from the allocator.
///
/// # Safety
/// An implementor must be valid, and equal to its `Default`, when every byte is zero.
pub unsafe trait Zeroable: Copy + Default {}

// SAFETY: zero bytes are 0, 0.0 and false, each type's default.
unsafe impl Zeroable for f64 {}
unsafe impl Zeroable for u8 {}
unsafe impl Zeroable for u32 {}
unsafe impl Zeroable for u64 {}
unsafe impl Zeroable for usize {}
unsafe impl Zeroable for bool {}

/// A zeroed `Vec` of `len` values, checked against the limit and allocated fallibly.
///
/// The memory comes zeroed from the allocator (`calloc`: for a big buffer, fresh pages the
/// kernel zeroes on first write) instead of being written with zeros here. A batch output of
/// hundreds of MB is therefore not one uninterruptible pass over all its pages before the
/// first result (0.3-0.9 s measured for 60,000 contact screens on 2 cores, during which a
/// Ctrl-C waited): each page is touched only when its result is written, between polls.
pub fn zeroed<T: Zeroable>(what: &'static str, len: usize, hint: &'static str) -> Result<Vec<T>> {
    check(what, len, std::mem::size_of::<T>(), hint)?;
    let too_large = || Error::TooLarge {
        what,
        bytes: (len as f64) * (std::mem::size_of::<T>() as f64),
        limit: limit() as f64,
        hint,
    };
    let layout = std::alloc::Layout::array::<T>(len).map_err(|_| too_large())?;
    if layout.size() == 0 {
        return Ok(Vec::new());
    }
    // SAFETY: the layout's size is non-zero (checked above).
    let ptr = unsafe { std::alloc::alloc_zeroed(layout) }.cast::<T>();
    if ptr.is_null() {
        return Err(too_large());
    }
    // SAFETY: `ptr` comes from the global allocator with the layout of exactly `len` values
    // of `T` (so capacity `len`, alignment of `T`), and all `len` are initialised: zero bytes
    // are a valid `T` (`Zeroable`).
    Ok(unsafe { Vec::from_raw_parts(ptr, len, len) })
}
