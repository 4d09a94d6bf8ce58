//! A buffered `core::fmt::Write` over a host file (semihosting on ARM, UHI on MIPS).

/// A file that takes whole buffers.
pub trait WriteAll {
    /// Writes all of `data`; false on error.
    fn write_all(&mut self, data: &[u8]) -> bool;
}

/// A buffered writer of `N` bytes.
pub struct BufWriter<F, const N: usize> {
    file: F,
    buf: [u8; N],
    len: usize,
    failed: bool,
}

impl<F: WriteAll, const N: usize> BufWriter<F, N> {
    /// Wraps `file`.
    pub fn new(file: F) -> Self {
        BufWriter {
            file,
            buf: [0; N],
            len: 0,
            failed: false,
        }
    }
    /// Writes out the buffer; false if any write failed so far.
    pub fn flush(&mut self) -> bool {
        if !self.file.write_all(&self.buf[..self.len]) {
            self.failed = true;
        }
        self.len = 0;
        !self.failed
    }
}

impl<F: WriteAll, const N: usize> core::fmt::Write for BufWriter<F, N> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let mut b = s.as_bytes();
        while !b.is_empty() {
            if self.len == N && !self.flush() {
                return Err(core::fmt::Error);
            }
            let n = (N - self.len).min(b.len());
            self.buf[self.len..self.len + n].copy_from_slice(&b[..n]);
            self.len += n;
            b = &b[n..];
        }
        Ok(())
    }
}
