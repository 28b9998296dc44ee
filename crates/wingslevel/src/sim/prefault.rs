//! The memory of a long run's history mapped in ahead of the recording, on a helper
//! thread ([`Prefault`]).
//!
//! A run reserves its whole history when it starts ([`super::run_loop`]), and for a long
//! run that is fresh memory: the allocator maps it from the operating system, and each of
//! its pages is mapped in at its first write, one page fault per 4 KiB. A 10-minute flight
//! recorded at every step writes 17 MB, about 4,150 faults. Where measured (a virtual
//! machine) a fault took 2-4 us, so 8-16 ms of a 40-55 ms flight went to them, on the
//! thread that flies (BENCHMARKS.md, rounds 20 and 21).
//!
//! Here a helper thread asks the kernel to map the reserved pages in (Linux
//! `madvise(MADV_POPULATE_WRITE)`, kernel 5.14 and later) while the run flies, a slice of
//! every column in turn, so that it keeps ahead of the recording in all of them. The
//! kernel does for each page what the first write would have done, without writing
//! anything: the values and the results are the same, whether it runs, loses the race or
//! is not available (elsewhere, and on older kernels, nothing is done).
//!
//! The helper is given addresses only. It is stopped (between two slices) and joined
//! before the history can be grown (reallocated) or handed over, and when a run ends early
//! on an error, so it never works on memory the run has released, and an early end does
//! not wait for the rest of the mapping.

use super::history::History;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Reserved history, in bytes, from which a run's history is mapped in ahead (4 MiB, about
/// 14,700 samples: 2.5 minutes recorded at every step at 100 Hz). A history that size
/// takes about 1,000 faults (2-4 ms where measured), far more than starting the helper
/// thread (about 40 us).
pub(super) const MIN_BYTES: usize = 1 << 22;

/// Slices of each column mapped in, in turn over the columns.
#[cfg(target_os = "linux")]
const SLICES: usize = 16;

/// A helper thread mapping a history's reserved memory in (and the flag that stops it),
/// stopped and joined on [`Prefault::stop`] or when dropped.
#[derive(Debug, Default)]
pub(super) struct Prefault(Option<(std::thread::JoinHandle<()>, Arc<AtomicBool>)>);

impl Prefault {
    /// Start mapping in the spare capacity of `h`'s columns if it is at least
    /// [`MIN_BYTES`] (nothing where that cannot be done).
    pub(super) fn start(h: &History) -> Prefault {
        #[cfg(target_os = "linux")]
        {
            let (page, regions) = page_regions(h);
            let bytes: usize = regions.iter().map(|r| r.1).sum();
            if bytes >= MIN_BYTES {
                let stop = Arc::new(AtomicBool::new(false));
                let flag = Arc::clone(&stop);
                let helper = std::thread::Builder::new()
                    .name("wingslevel-prefault".into())
                    .spawn(move || populate(page, &regions, &flag));
                // Without a thread the pages are mapped in by the writes, as usual.
                return Prefault(helper.ok().map(|h| (h, stop)));
            }
        }
        #[cfg(not(target_os = "linux"))]
        let _ = h;
        Prefault(None)
    }

    /// Stop the helper (if any) after its current slice, and wait for it to end.
    pub(super) fn stop(&mut self) {
        if let Some((helper, stop)) = self.0.take() {
            stop.store(true, Ordering::Relaxed);
            // The helper does not panic; if it did, the pages are simply mapped by writes.
            let _ = helper.join();
        }
    }
}

impl Drop for Prefault {
    fn drop(&mut self) {
        self.stop();
    }
}

/// The page size, and the whole pages of every column's spare capacity as (address,
/// bytes).
#[cfg(target_os = "linux")]
fn page_regions(h: &History) -> (usize, Vec<(usize, usize)>) {
    // SAFETY: `sysconf` reads a constant of the system.
    let page = match unsafe { libc::sysconf(libc::_SC_PAGESIZE) } {
        p if p > 0 => p as usize,
        _ => return (0, Vec::new()),
    };
    let regions = h
        .spare_regions()
        .into_iter()
        .filter_map(|(start, bytes)| {
            let lo = start.div_ceil(page) * page;
            let hi = (start + bytes) / page * page;
            (hi > lo).then(|| (lo, hi - lo))
        })
        .collect();
    (page, regions)
}

/// Map in `regions` (whole pages of `page` bytes), slice `k` of every region before slice
/// `k + 1` of any, until `stop` is set.
#[cfg(target_os = "linux")]
fn populate(page: usize, regions: &[(usize, usize)], stop: &AtomicBool) {
    for k in 0..SLICES {
        for &(start, bytes) in regions {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            // Slice bounds on whole pages.
            let pages = bytes / page;
            let (a, b) = (pages * k / SLICES, pages * (k + 1) / SLICES);
            let len = (b - a) * page;
            if len == 0 {
                continue;
            }
            // SAFETY: the range lies in memory the history owns and does not release
            // before this thread is joined; MADV_POPULATE_WRITE maps its pages in
            // without reading or writing any byte of it. A failure (an older kernel,
            // memory short) leaves the pages to be mapped by the writes.
            let r = unsafe {
                libc::madvise(
                    (start + a * page) as *mut libc::c_void,
                    len,
                    libc::MADV_POPULATE_WRITE,
                )
            };
            if r != 0 {
                return;
            }
        }
    }
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    /// Whether this kernel has `MADV_POPULATE_WRITE` (Linux 5.14), tried on a fresh page.
    fn kernel_populates() -> bool {
        // SAFETY: a private anonymous page mapped, advised and unmapped here alone.
        unsafe {
            let page = libc::sysconf(libc::_SC_PAGESIZE) as usize;
            let p = libc::mmap(
                std::ptr::null_mut(),
                page,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            assert_ne!(p, libc::MAP_FAILED);
            let ok = libc::madvise(p, page, libc::MADV_POPULATE_WRITE) == 0;
            libc::munmap(p, page);
            ok
        }
    }

    /// The pages of `(address, bytes)` that are resident, and all of its pages.
    fn resident(region: (usize, usize), page: usize) -> (usize, usize) {
        let pages = region.1 / page;
        let mut v = vec![0u8; pages];
        // SAFETY: the region is whole pages of memory the caller owns.
        let r = unsafe { libc::mincore(region.0 as *mut libc::c_void, region.1, v.as_mut_ptr()) };
        assert_eq!(r, 0, "mincore");
        (v.iter().filter(|&&b| b & 1 == 1).count(), pages)
    }

    #[test]
    fn regions_are_whole_pages_of_the_spare_capacity() {
        let mut h = History::with_capacity(20_000);
        h.t.extend([1.0, 2.0, 3.0]);
        let (page, regions) = page_regions(&h);
        assert!(page >= 4096 && page.is_power_of_two());
        let t0 = h.t.as_ptr() as usize;
        let (lo, bytes) = regions[0];
        assert_eq!(lo % page, 0);
        assert_eq!(bytes % page, 0);
        assert!(lo >= t0 + 3 * 8, "after the written samples");
        assert!(lo + bytes <= t0 + 20_000 * 8, "within the reservation");
        assert!(lo < t0 + 3 * 8 + page && lo + bytes + page > t0 + 20_000 * 8);
        assert_eq!(regions.len(), 13, "every column");
        let (_, with_est) = page_regions(&History::with_estimates(20_000));
        assert_eq!(with_est.len(), 20, "and the estimated ones when reserved");
    }

    #[test]
    fn a_stopped_helper_ends_at_once() {
        // About 650 MB reserved: mapping it all in would take far longer than the wait.
        let h = History::with_capacity(2_000_000);
        let mut p = Prefault::start(&h);
        assert!(p.0.is_some());
        let t = std::time::Instant::now();
        p.stop();
        assert!(p.0.is_none());
        let (page, regions) = page_regions(&h);
        let state = regions[1];
        let (res, all) = resident(state, page);
        assert!(
            res < all,
            "stopped before the end: {res} of {all} pages resident"
        );
        assert!(
            t.elapsed() < std::time::Duration::from_secs(5),
            "{:?}",
            t.elapsed()
        );
    }

    #[test]
    fn a_short_history_gets_no_helper() {
        let h = History::with_capacity(1000);
        assert!(Prefault::start(&h).0.is_none());
    }

    #[test]
    fn a_long_history_is_mapped_in_and_keeps_its_values() {
        // About 6.5 MB reserved, above MIN_BYTES; written while the helper works.
        let mut h = History::with_capacity(20_000);
        let mut p = Prefault::start(&h);
        assert!(
            p.0.is_some(),
            "a helper for {} bytes",
            20_000 * super::super::history::SAMPLE_BYTES
        );
        for i in 0..5_000 {
            h.t.push(i as f64);
            h.state.extend((0..13).map(|c| (13 * i + c) as f64));
        }
        // Let the helper finish (stopping it would leave pages to the writes).
        let helper = &p.0.as_ref().expect("a helper").0;
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
        while !helper.is_finished() && std::time::Instant::now() < deadline {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        p.stop();
        assert!(h.t.iter().enumerate().all(|(i, &v)| v == i as f64));
        assert!(h.state.iter().enumerate().all(|(i, &v)| v == i as f64));
        if !kernel_populates() {
            eprintln!("kernel without MADV_POPULATE_WRITE: residency not checked");
            return;
        }
        // Every page of the state column's reservation is resident now (the written
        // ones by the writes, the others by the helper).
        let page = page_regions(&h).0;
        let s0 = (h.state.as_ptr() as usize).div_ceil(page) * page;
        let end = (h.state.as_ptr() as usize + h.state.capacity() * 8) / page * page;
        let (res, all) = resident((s0, end - s0), page);
        assert_eq!(res, all, "{res} of {all} pages resident");
    }
}
