//! Host files through MIPS UHI semihosting (`sdbbp 1`; QEMU `-semihosting-config
//! enable=on,target=native`), with the same interface as the ARM `semihost` module.
//!
//! UHI: operation in `$25`, arguments in `$4..$6`, result in `$2`, errno in `$3` (QEMU
//! `target/mips/tcg/sysemu/mips-semi.c`). Open flags are GDB's (`O_WRONLY` 1, `O_CREAT` 0x200,
//! `O_TRUNC` 0x400).

pub use crate::bufwriter::BufWriter;
use crate::bufwriter::WriteAll;
use crate::csv::{ByteSource, CsvError};
use core::arch::asm;

const UHI_EXIT: u32 = 1;
const UHI_OPEN: u32 = 2;
const UHI_CLOSE: u32 = 3;
const UHI_READ: u32 = 4;
const UHI_WRITE: u32 = 5;

/// One UHI call; returns `$2`.
fn uhi(op: u32, a0: usize, a1: usize, a2: usize) -> isize {
    let ret: isize;
    // SAFETY: `sdbbp 1` traps to QEMU's UHI handler, which reads (or, for UHI_READ, writes at
    // most `a2` bytes at) the buffers the callers pass and that live for the call; it returns in
    // $2/$3 and clobbers nothing else.
    unsafe {
        asm!(
            "sdbbp 1",
            in("$25") op,
            inout("$4") a0 => _,
            inout("$5") a1 => _,
            inout("$6") a2 => _,
            out("$2") ret,
            out("$3") _,
            options(nostack)
        );
    }
    ret
}

/// An open host file.
pub struct File {
    fd: usize,
}

impl File {
    fn open(path: &str, flags: usize) -> Option<File> {
        let mut buf = [0u8; 128];
        let p = path.as_bytes();
        if p.len() >= buf.len() {
            return None;
        }
        buf[..p.len()].copy_from_slice(p);
        let fd = uhi(UHI_OPEN, buf.as_ptr() as usize, flags, 0o644);
        if fd < 0 {
            None
        } else {
            Some(File { fd: fd as usize })
        }
    }
    /// Opens `path` for reading.
    pub fn open_read(path: &str) -> Option<File> {
        File::open(path, 0)
    }
    /// Creates or truncates `path` for writing.
    pub fn create(path: &str) -> Option<File> {
        File::open(path, 0x1 | 0x200 | 0x400)
    }
}

impl WriteAll for File {
    fn write_all(&mut self, mut data: &[u8]) -> bool {
        while !data.is_empty() {
            let n = uhi(UHI_WRITE, self.fd, data.as_ptr() as usize, data.len());
            if n <= 0 {
                return false;
            }
            data = &data[(n as usize).min(data.len())..];
        }
        true
    }
}

impl Drop for File {
    fn drop(&mut self) {
        uhi(UHI_CLOSE, self.fd, 0, 0);
    }
}

impl ByteSource for File {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, CsvError> {
        // UHI_READ returns the number of bytes read (0 at the end), or −1.
        let n = uhi(UHI_READ, self.fd, buf.as_mut_ptr() as usize, buf.len());
        if n < 0 || n as usize > buf.len() {
            Err(CsvError::Io)
        } else {
            Ok(n as usize)
        }
    }
}

struct Stderr;
impl core::fmt::Write for Stderr {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        // fd 2 is the host's stderr under UHI.
        let mut f = core::mem::ManuallyDrop::new(File { fd: 2 });
        if f.write_all(s.as_bytes()) {
            Ok(())
        } else {
            Err(core::fmt::Error)
        }
    }
}

/// Writes a message to the host's stderr.
pub fn eprint(args: core::fmt::Arguments) {
    let _ = core::fmt::Write::write_fmt(&mut Stderr, args);
}

/// Ends the emulation with exit status 0 (`ok`) or 1.
pub fn exit(ok: bool) -> ! {
    uhi(UHI_EXIT, if ok { 0 } else { 1 }, 0, 0);
    #[allow(clippy::empty_loop)]
    loop {}
}

// Start-up: QEMU's Malta boot code jumps to the ELF entry in KSEG0 with a0..a3 set up for Linux;
// set the stack pointer and $gp (linker script memory/malta.ld) and enter Rust. The ELF loader
// zeroes .bss (memsz > filesz) and loads .data at its run address, so nothing is copied.
core::arch::global_asm!(
    ".section .text.start, \"ax\"",
    ".global _start",
    ".set noreorder",
    "_start:",
    "    la $sp, __stack_top",
    "    la $gp, _gp",
    "    jal attitude_mips_main",
    "    nop",
    "1:  b 1b",
    "    nop",
    ".set reorder",
);

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    eprint(format_args!("panic: {info}\n"));
    exit(false)
}
