//! Host files through ARM semihosting (QEMU `-semihosting-config enable=on,target=native`).
//!
//! The only `unsafe` of the replay: each call hands QEMU a pointer to a parameter block that
//! lives for the duration of the call. Paths are relative to QEMU's working directory.

pub use crate::bufwriter::BufWriter;
use crate::bufwriter::WriteAll;
use crate::csv::{ByteSource, CsvError};
use cortex_m_semihosting::syscall;

const SYS_OPEN: usize = 0x01;
const SYS_CLOSE: usize = 0x02;
const SYS_WRITE: usize = 0x05;
const SYS_READ: usize = 0x06;
/// `fopen` mode "rb".
const MODE_RB: usize = 1;
/// `fopen` mode "wb".
const MODE_WB: usize = 5;

/// An open host file.
pub struct File {
    fd: usize,
}

impl File {
    fn open(path: &[u8], mode: usize) -> Option<File> {
        // SYS_OPEN wants a NUL-terminated string and its length without the NUL.
        let mut buf = [0u8; 128];
        if path.len() >= buf.len() {
            return None;
        }
        buf[..path.len()].copy_from_slice(path);
        let args = [buf.as_ptr() as usize, mode, path.len()];
        // SAFETY: `args` and `buf` outlive the call; QEMU only reads them.
        let fd = unsafe { syscall(SYS_OPEN, &args) };
        if fd as isize == -1 {
            None
        } else {
            Some(File { fd })
        }
    }
    /// Opens `path` for reading (binary).
    pub fn open_read(path: &str) -> Option<File> {
        File::open(path.as_bytes(), MODE_RB)
    }
    /// Creates or truncates `path` for writing (binary).
    pub fn create(path: &str) -> Option<File> {
        File::open(path.as_bytes(), MODE_WB)
    }
}

impl WriteAll for File {
    fn write_all(&mut self, data: &[u8]) -> bool {
        if data.is_empty() {
            return true;
        }
        let args = [self.fd, data.as_ptr() as usize, data.len()];
        // SAFETY: `data` outlives the call; QEMU only reads it. Returns the bytes NOT written.
        unsafe { syscall(SYS_WRITE, &args) == 0 }
    }
}

impl Drop for File {
    fn drop(&mut self) {
        let args = [self.fd];
        // SAFETY: closes our own descriptor once.
        unsafe {
            syscall(SYS_CLOSE, &args);
        }
    }
}

impl ByteSource for File {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, CsvError> {
        let args = [self.fd, buf.as_mut_ptr() as usize, buf.len()];
        // SAFETY: QEMU writes at most `buf.len()` bytes into `buf`, which outlives the call.
        // SYS_READ returns the number of bytes NOT read.
        let left = unsafe { syscall(SYS_READ, &args) };
        if left > buf.len() {
            return Err(CsvError::Io);
        }
        Ok(buf.len() - left)
    }
}

/// Writes a message to the host's stderr.
pub fn eprint(args: core::fmt::Arguments) {
    if let Ok(mut e) = cortex_m_semihosting::hio::hstderr() {
        let _ = core::fmt::Write::write_fmt(&mut e, args);
    }
}

/// Ends the emulation with exit status 0 (`ok`) or 1.
pub fn exit(ok: bool) -> ! {
    use cortex_m_semihosting::debug;
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    #[allow(clippy::empty_loop)]
    loop {}
}
