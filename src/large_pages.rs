//! The command line's memory allocator (the binary's, not the library's):
//! the system's, asking Linux to back each large block with transparent
//! huge pages (2 MiB) where the system allows it on request (`madvise`,
//! the default of many distributions, this machine's kind among them).
//!
//! Why: memory first written costs a page fault, the kernel mapping and
//! clearing the page. With 4 KiB pages a million-row capture's analysis
//! faulted 64 000 times (some 250 MB written fresh: the file, the samples,
//! the calibrated series, the attitudes), about 3 µs each on a machine of
//! the project's kind: 0.19 s of system time in a 0.56 s run. With huge
//! pages it faults a fifth to a quarter as often and the run takes 0.84 of
//! the time, at the same peak (measured in `benches/RECORD.md`; where memory
//! is fragmented the kernel compacts it first, and the gain may shrink).
//!
//! Nothing else changes: the blocks are the system allocator's, given back
//! to it as they are; where the request is refused (no huge pages, another
//! system) the memory is the same as without it.

use std::alloc::{GlobalAlloc, Layout, System};

/// The system allocator, huge pages asked for on blocks of at least
/// [`LARGE_BYTES`].
pub struct LargePages;

/// Blocks this large (4 MiB) hold at least one whole 2 MiB huge page; the
/// smaller ones are left as they are (most are small and short-lived).
const LARGE_BYTES: usize = 4 << 20;

// SAFETY: every block comes from and goes back to `System` with the same
// layout; the advice only changes how the kernel backs the pages.
unsafe impl GlobalAlloc for LargePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's layout, as `System` requires.
        let block = unsafe { System.alloc(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let block = unsafe { System.alloc_zeroed(layout) };
        advise(block, layout.size());
        block
    }

    unsafe fn dealloc(&self, block: *mut u8, layout: Layout) {
        // SAFETY: a block `System` gave with this layout.
        unsafe { System.dealloc(block, layout) }
    }

    unsafe fn realloc(&self, block: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: a block `System` gave with this layout.
        let moved = unsafe { System.realloc(block, layout, new_size) };
        advise(moved, new_size);
        moved
    }
}

/// Asks for huge pages on the whole pages of `size` bytes at `block`, when
/// it is large. A refusal (an old kernel, huge pages off) is no error: the
/// pages stay small.
fn advise(block: *mut u8, size: usize) {
    if block.is_null() || size < LARGE_BYTES {
        return;
    }
    // SAFETY: sysconf reads a constant of the system.
    let page = match usize::try_from(unsafe { libc::sysconf(libc::_SC_PAGESIZE) }) {
        Ok(page) if page.is_power_of_two() => page,
        _ => return,
    };
    let start = (block as usize).next_multiple_of(page);
    let end = (block as usize + size) & !(page - 1);
    if end > start {
        // SAFETY: the range lies within the block just allocated, whole
        // pages of it; the advice changes no byte of it.
        unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `VmFlags` of the mapping of /proc/self/smaps that holds `address`.
    fn flags_at(address: usize) -> Option<String> {
        let smaps = std::fs::read_to_string("/proc/self/smaps").ok()?;
        let mut inside = false;
        for line in smaps.lines() {
            let range = line.split_whitespace().next().and_then(|r| r.split_once('-'));
            if let Some((start, end)) = range.filter(|_| !line.starts_with("VmFlags")) {
                if let (Ok(start), Ok(end)) = (usize::from_str_radix(start, 16), usize::from_str_radix(end, 16)) {
                    inside = (start..end).contains(&address);
                    continue;
                }
            }
            if inside {
                if let Some(flags) = line.strip_prefix("VmFlags:") {
                    return Some(flags.trim().to_string());
                }
            }
        }
        None
    }

    #[test]
    fn large_blocks_keep_their_bytes_through_growth_and_are_advised_huge_pages() {
        let layout = Layout::from_size_align(8 << 20, 8).unwrap();
        // SAFETY: a non-zero layout; every byte written is within the block.
        unsafe {
            let block = LargePages.alloc(layout);
            assert!(!block.is_null());
            for i in 0..layout.size() {
                *block.add(i) = (i % 251) as u8;
            }
            // Where the kernel has transparent huge pages, the block's
            // whole pages carry the advice (`hg`); the rest are untouched.
            let exists = |path: &str| std::path::Path::new(path).exists();
            if exists("/sys/kernel/mm/transparent_hugepage") && exists("/proc/self/smaps") {
                let middle = block as usize + layout.size() / 2;
                let flags = flags_at(middle).expect("the block is mapped");
                assert!(flags.split_whitespace().any(|f| f == "hg"), "VmFlags: {flags}");
            } else {
                println!("SKIPPED the advice check: no transparent huge pages or no /proc/self/smaps here");
            }
            let grown = LargePages.realloc(block, layout, 24 << 20);
            assert!(!grown.is_null());
            assert!((0..layout.size()).all(|i| *grown.add(i) == (i % 251) as u8), "the bytes survive the growth");
            LargePages.dealloc(grown, Layout::from_size_align(24 << 20, 8).unwrap());

            let zeroed = LargePages.alloc_zeroed(layout);
            assert!((0..layout.size()).step_by(4093).all(|i| *zeroed.add(i) == 0));
            LargePages.dealloc(zeroed, layout);

            // A small block is the system's alone, with no advice.
            let small = Layout::from_size_align(64, 8).unwrap();
            let block = LargePages.alloc(small);
            *block = 7;
            assert_eq!(*block, 7);
            LargePages.dealloc(block, small);
        }
    }
}
