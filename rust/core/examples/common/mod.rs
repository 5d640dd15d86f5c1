//! The reference-like 308-node problem shared by the speed examples (the lip and the smooth
//! 15 N contact profile of `rk4_speed`), and best-of-N timing.
#![allow(dead_code)]
use std::time::Instant;

use wiperrs_core::{FrictionLaw, LipParams, NormalForce, Problem, Schedule};

/// 308 nodes over 0.65 m, reference lip, Makkar reference friction, omega = 1 rad/s.
pub fn reference_problem(n: usize) -> Problem {
    let length = 0.65;
    let ds = length / (n - 1) as f64;
    let kc = 10.0 * 1e4 * ds * ds;
    let lip = LipParams {
        mass: 0.15,
        stiffness: 1e4,
        damping: 1.55,
        coupling_stiffness: kc,
        coupling_damping: kc * 1.55e-4,
    };
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    // A smooth 15 N profile, heavier at the ends.
    let w: Vec<f64> = s
        .iter()
        .map(|&si| 1.0 + 0.5 * (2.0 * si / length - 1.0).powi(2))
        .collect();
    let total: f64 = w.iter().sum();
    Problem {
        lip,
        node_length: ds,
        friction: FrictionLaw::makkar_reference(),
        radius: s.iter().map(|si| 0.1 + si).collect(),
        normal_force: NormalForce::Constant(w.iter().map(|wi| 15.0 * wi / total).collect()),
        omega: Schedule::Constant(1.0),
        x0: vec![0.0; n],
        v0: vec![0.0; n],
        body: None,
        body_x0: Vec::new(),
        body_v0: Vec::new(),
    }
}

/// This thread's CPU time (user + system, s) on Linux, else the wall clock since the first
/// call: on a machine shared with other work, time spent descheduled does not count.
pub fn thread_seconds() -> f64 {
    #[cfg(target_os = "linux")]
    {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: clock_gettime writes one timespec, which we own.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
        if rc == 0 {
            return ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9;
        }
    }
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

/// The best time (s: this thread's CPU time, see [`thread_seconds`]) of `reps` calls of `f`,
/// and the last call's value.
pub fn best_of<T>(reps: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps {
        let t0 = thread_seconds();
        let v = f();
        best = best.min(thread_seconds() - t0);
        last = Some(v);
    }
    match last {
        Some(v) => (best, v),
        None => (best, f()),
    }
}

/// A fresh buffer of untouched zero pages (an anonymous mapping, as a large new NumPy array
/// gets from malloc), unmapped on drop; a `Vec` where mmap is not available.
pub struct FreshBuf {
    #[cfg(target_os = "linux")]
    ptr: *mut f64,
    #[cfg(not(target_os = "linux"))]
    data: Vec<f64>,
    len: usize,
}

impl FreshBuf {
    pub fn new(len: usize) -> FreshBuf {
        #[cfg(target_os = "linux")]
        {
            let bytes = (len * 8).max(8);
            // SAFETY: a private anonymous mapping; checked against MAP_FAILED below.
            let p = unsafe {
                libc::mmap(
                    std::ptr::null_mut(),
                    bytes,
                    libc::PROT_READ | libc::PROT_WRITE,
                    libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                    -1,
                    0,
                )
            };
            assert!(p != libc::MAP_FAILED, "mmap of {bytes} bytes failed");
            FreshBuf {
                ptr: p as *mut f64,
                len,
            }
        }
        #[cfg(not(target_os = "linux"))]
        FreshBuf {
            data: vec![0.0; len],
            len,
        }
    }

    pub fn as_mut_slice(&mut self) -> &mut [f64] {
        #[cfg(target_os = "linux")]
        // SAFETY: the mapping holds len zero-initialised f64 slots, owned by self.
        return unsafe { std::slice::from_raw_parts_mut(self.ptr, self.len) };
        #[cfg(not(target_os = "linux"))]
        return &mut self.data;
    }
}

impl Drop for FreshBuf {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        // SAFETY: unmapping the mapping made in `new`.
        unsafe {
            libc::munmap(self.ptr as *mut libc::c_void, (self.len * 8).max(8));
        }
    }
}
