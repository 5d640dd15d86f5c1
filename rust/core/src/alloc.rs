//! Allocations sized by user input, checked before they are made. A request the machine
//! cannot hold is refused with [`Error::TooLarge`] (the size, the limit and how to reduce
//! it) instead of aborting the process, as a failed `Vec` allocation would.
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

/// 0: not set (the limit is read from the machine and the process's limits).
static EXPLICIT: AtomicU64 = AtomicU64::new(0);
/// 0: not read yet; the least of the machine's memory and its cgroup's limit (bytes).
static MACHINE: AtomicU64 = AtomicU64::new(0);
/// Requests up to this size are checked against the cached machine limit only (no read of
/// the process's current size): they are many (one per contact solve) and small.
const SMALL: f64 = (16 << 20) as f64;

/// The most bytes one user-sized buffer may take, unless set with [`set_limit`]: the least
/// of the machine's physical memory (Linux `/proc/meminfo` MemTotal), the memory limit of
/// the process's cgroup (v2 `memory.max`, v1 `memory.limit_in_bytes`, along its path) and
/// what the address-space and data limits (`RLIMIT_AS`, `RLIMIT_DATA`, as `ulimit -v` sets)
/// leave beside what the process has mapped already; unlimited where none can be read.
pub fn limit() -> u64 {
    match EXPLICIT.load(Ordering::Relaxed) {
        0 => machine().min(process_headroom()),
        n => n,
    }
}

/// The machine's part of [`limit`] (read once).
fn machine() -> u64 {
    match MACHINE.load(Ordering::Relaxed) {
        0 => {
            let total = physical_memory()
                .unwrap_or(u64::MAX)
                .min(cgroup_limit().unwrap_or(u64::MAX))
                .max(1);
            MACHINE.store(total, Ordering::Relaxed);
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
    EXPLICIT.store(bytes, Ordering::Relaxed);
    Ok(())
}

fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    kib_field(&text, "MemTotal:")
}

/// A `Name:  123 kB` field of a /proc file, in bytes.
fn kib_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The tightest memory limit on the cgroup path of this process and its ancestors (Linux;
/// `None` where there is none or it cannot be read).
fn cgroup_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let mut best: Option<u64> = None;
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        let (root, file) = if controllers.is_empty() {
            ("/sys/fs/cgroup".to_string(), "memory.max")
        } else if controllers.split(',').any(|c| c == "memory") {
            ("/sys/fs/cgroup/memory".to_string(), "memory.limit_in_bytes")
        } else {
            continue;
        };
        let mut dir = std::path::PathBuf::from(format!("{root}{path}"));
        loop {
            if let Ok(v) = std::fs::read_to_string(dir.join(file)) {
                if let Ok(n) = v.trim().parse::<u64>() {
                    best = Some(best.map_or(n, |b| b.min(n)));
                }
            }
            if dir.as_os_str().len() <= root.len() || !dir.pop() {
                break;
            }
        }
    }
    best
}

/// What `RLIMIT_AS` and `RLIMIT_DATA` leave beside the process's current address space and
/// data (`VmSize`, `VmData`); `u64::MAX` when neither is set.
#[cfg(target_os = "linux")]
fn process_headroom() -> u64 {
    let soft = |which| {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: `r` is a valid rlimit for getrlimit to write.
        let ok = unsafe { libc::getrlimit(which, &mut r) } == 0;
        // rlim_t is u64 on 64-bit Linux, narrower on some 32-bit targets.
        #[allow(clippy::useless_conversion)]
        let cur = u64::from(r.rlim_cur);
        (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(cur)
    };
    let (space, data) = (soft(libc::RLIMIT_AS), soft(libc::RLIMIT_DATA));
    if space.is_none() && data.is_none() {
        return u64::MAX;
    }
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let left = |limit: Option<u64>, field: &str| match limit {
        Some(l) => l.saturating_sub(kib_field(&status, field).unwrap_or(0)),
        None => u64::MAX,
    };
    left(space, "VmSize:").min(left(data, "VmData:"))
}

#[cfg(not(target_os = "linux"))]
fn process_headroom() -> u64 {
    u64::MAX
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
    if bytes <= SMALL && bytes <= machine() as f64 && EXPLICIT.load(Ordering::Relaxed) == 0 {
        return Ok(());
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_kib_field_reads_in_bytes() {
        let status = "VmPeak:\t  152456 kB\nVmSize:\t  152148 kB\n";
        assert_eq!(kib_field(status, "VmSize:"), Some(152_148 * 1024));
        assert_eq!(kib_field(status, "VmData:"), None);
    }

    #[test]
    fn the_limit_is_at_most_the_machine_s_memory_and_a_cgroup_s() {
        let limit = limit();
        assert!(limit > 0);
        assert!(limit <= physical_memory().unwrap_or(u64::MAX));
        assert!(limit <= cgroup_limit().unwrap_or(u64::MAX));
    }
}
