//! The shared machinery: thread-pool cap and reuse, checked allocations, cancellation.
use wiperrs_core::parallel::{max_threads, with_threads};
use wiperrs_core::{alloc, Cancel, Error};

#[test]
fn thread_counts_beyond_the_cap_are_refused_with_the_cap() {
    let too_many = max_threads() + 1;
    match with_threads(Some(too_many), || 0) {
        Err(Error::ThreadCount { requested, max, .. }) => {
            assert_eq!(requested, too_many);
            assert_eq!(max, max_threads());
        }
        other => panic!("expected ThreadCount, got {other:?}"),
    }
    assert!(matches!(
        with_threads(Some(0), || 0),
        Err(Error::ThreadCount { .. })
    ));
}

#[test]
fn pools_are_kept_and_give_the_pool_size() {
    for _ in 0..50 {
        let n = with_threads(Some(2), rayon::current_num_threads).unwrap();
        assert_eq!(n, 2);
    }
}

#[test]
fn an_allocation_beyond_physical_memory_is_refused_not_aborted() {
    let err = alloc::zeroed::<f64>("x samples", usize::MAX / 16, "record fewer nodes").unwrap_err();
    match err {
        Error::TooLarge {
            what,
            hint,
            bytes,
            limit,
        } => {
            assert_eq!(what, "x samples");
            assert_eq!(hint, "record fewer nodes");
            assert!(bytes > limit);
        }
        other => panic!("expected TooLarge, got {other:?}"),
    }
    let ok = alloc::zeroed::<f64>("small", 10, "").unwrap();
    assert_eq!(ok, vec![0.0; 10]);
}

/// Resident memory of this process (bytes), from `/proc/self/statm`.
#[cfg(target_os = "linux")]
fn resident_bytes() -> Option<f64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: f64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096.0)
}

#[cfg(target_os = "linux")]
#[test]
fn a_zeroed_buffer_is_not_touched_before_it_is_written() {
    // Writing zeros into a big batch output before the first cancel poll was one
    // uninterruptible pass over hundreds of MB (0.3-0.9 s for 60,000 contact screens, which
    // held a Ctrl-C past 0.5 s). Fresh zeroed pages are not resident until written.
    const BYTES: usize = 256 << 20;
    let before = resident_bytes().unwrap();
    let mut buffer = alloc::zeroed::<f64>("big batch", BYTES / 8, "").unwrap();
    let grown = resident_bytes().unwrap() - before;
    assert!(
        grown < (BYTES / 2) as f64,
        "allocation made {grown} bytes resident"
    );
    buffer[BYTES / 16] = 1.0; // one page written: the rest stays untouched
    assert_eq!(buffer[BYTES / 16 + 1], 0.0);
}

#[test]
fn a_zeroed_buffer_holds_the_default_of_each_type_and_may_be_empty() {
    // The memory comes zeroed from the allocator, not written here: check what it reads as.
    assert_eq!(
        alloc::zeroed::<u64>("counts", 1000, "").unwrap(),
        vec![0u64; 1000]
    );
    assert_eq!(
        alloc::zeroed::<usize>("counts", 3, "").unwrap(),
        vec![0usize; 3]
    );
    assert_eq!(
        alloc::zeroed::<bool>("flags", 17, "").unwrap(),
        vec![false; 17]
    );
    assert_eq!(alloc::zeroed::<u8>("bytes", 5, "").unwrap(), vec![0u8; 5]);
    let big = alloc::zeroed::<f64>("big", 1 << 22, "").unwrap();
    assert_eq!(big.len(), 1 << 22);
    assert_eq!(big.capacity(), 1 << 22);
    assert!(big.iter().all(|&x| x == 0.0 && x.is_sign_positive()));
    let mut empty = alloc::zeroed::<f64>("nothing", 0, "").unwrap();
    assert!(empty.is_empty());
    empty.push(1.0); // an empty result is an ordinary Vec that can still grow
    assert_eq!(empty, vec![1.0]);
    let mut grown = alloc::zeroed::<u32>("grows", 4, "").unwrap();
    grown.extend_from_slice(&[7; 100]); // reallocation of calloc'd memory by the same allocator
    assert_eq!(grown.len(), 104);
    assert_eq!(&grown[..4], &[0, 0, 0, 0]);
}

#[test]
fn a_raised_token_stops_with_the_progress() {
    let c = Cancel::new();
    assert!(c.check("simulate (steps)", 1, 10).is_ok());
    let c2 = c.clone();
    c2.raise();
    assert_eq!(
        c.check("simulate (steps)", 3, 10),
        Err(Error::Cancelled {
            what: "simulate (steps)",
            done: 3,
            total: 10
        })
    );
}
