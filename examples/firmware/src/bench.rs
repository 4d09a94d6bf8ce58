//! Markers for the QEMU instruction counter (`tools/qemu/insn_count.c`).
//!
//! The counter plugin is given the addresses of [`attitude_bench_start`] and
//! [`attitude_bench_stop`] (read from the ELF symbol table) and counts the guest instructions
//! executed from the first instruction of `start` up to, not including, the first instruction of
//! `stop`. The two functions have different bodies (different stores) so the compiler cannot
//! merge them into one address; they are never inlined, and `black_box` keeps the optimiser from deleting them.
//!
//! The fixed overhead of one pair (the body of `start`, the call of `stop`) is measured by an
//! empty pair that the replay runs first; the plugin reports it separately.

use core::hint::black_box;
use core::sync::atomic::{AtomicU32, Ordering};

static MARK: AtomicU32 = AtomicU32::new(0);

/// Start of a counted interval.
#[no_mangle]
#[inline(never)]
pub extern "C" fn attitude_bench_start() {
    MARK.store(1, Ordering::Relaxed);
    black_box(&MARK);
}

/// End of a counted interval.
#[no_mangle]
#[inline(never)]
pub extern "C" fn attitude_bench_stop() {
    MARK.store(2, Ordering::Relaxed);
    black_box(&MARK);
}
