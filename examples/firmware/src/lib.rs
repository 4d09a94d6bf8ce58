//! `attitude` on Cortex-M: the pieces shared by the QEMU replay binaries and the board binary.
//!
//! * [`csv`]: a `no_std` reader for recordings in the replay tool's input layout.
//! * [`replay`]: the replay loop, generic over the scalar type.
//! * [`filter`]: the filter configuration the firmware runs.
//! * [`bench`]: markers for the QEMU instruction counter.
//! * `semihost` (ARM) / `uhi` (MIPS), re-exported as `host`: host files for the emulated replays.
#![no_std]
#![cfg_attr(target_arch = "mips", feature(asm_experimental_arch))]
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate: it is true for NaN, as in the host replay.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
#[cfg(any(
    all(target_arch = "arm", target_os = "none", not(feature = "board")),
    target_arch = "mips"
))]
pub mod bufwriter;
pub mod csv;
pub mod filter;
pub mod replay;
#[cfg(all(target_arch = "arm", target_os = "none", not(feature = "board")))]
pub mod semihost;
/// MIPS UHI host I/O and start-up (nightly: `asm_experimental_arch`).
#[cfg(all(target_arch = "mips", target_os = "none"))]
pub mod uhi;
/// The emulated target's host I/O: ARM semihosting or MIPS UHI.
#[cfg(all(target_arch = "arm", target_os = "none", not(feature = "board")))]
pub use semihost as host;
/// The emulated target's host I/O: ARM semihosting or MIPS UHI.
#[cfg(all(target_arch = "mips", target_os = "none"))]
pub use uhi as host;

#[cfg(all(target_arch = "arm", target_os = "none", not(feature = "board")))]
mod panic {
    use core::panic::PanicInfo;
    #[panic_handler]
    fn panic(info: &PanicInfo) -> ! {
        crate::semihost::eprint(format_args!("panic: {info}\n"));
        crate::semihost::exit(false)
    }
}
