//! `attitude` on Cortex-M: the pieces shared by the QEMU replay binaries and the board binary.
//!
//! * [`csv`]: a `no_std` reader for recordings in the replay tool's input layout.
//! * [`replay`]: the replay loop, generic over the scalar type.
//! * [`filter`]: the filter configuration the firmware runs.
//! * [`bench`]: markers for the QEMU instruction counter.
//! * `semihost` (ARM only): host files over semihosting.
#![no_std]
#![warn(missing_docs)]
// `!(x > 0.0)` is deliberate: it is true for NaN, as in the host replay.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod csv;
pub mod filter;
pub mod replay;
#[cfg(all(target_arch = "arm", target_os = "none", not(feature = "board")))]
pub mod semihost;

#[cfg(all(target_arch = "arm", target_os = "none", not(feature = "board")))]
mod panic {
    use core::panic::PanicInfo;
    #[panic_handler]
    fn panic(info: &PanicInfo) -> ! {
        crate::semihost::eprint(format_args!("panic: {info}\n"));
        crate::semihost::exit(false)
    }
}
