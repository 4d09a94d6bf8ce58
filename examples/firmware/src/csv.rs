//! A small `no_std` CSV reader for recordings in the replay tool's input layout.
//!
//! The layout is the one of `../shared/data/broad`: one header line naming the columns, then one
//! row per sample. The columns used are `t` (s), `gyr_x, gyr_y, gyr_z` (rad/s), `acc_x, acc_y,
//! acc_z` and, when present, `mag_x, mag_y, mag_z` (any unit); they may come in any order and
//! other columns are ignored. Numbers are parsed with `core`'s `f64` parser (`str::parse`), the
//! same correctly rounded parser the host replay uses, so both sides start from the same bits.
//! Line endings `\n` and `\r\n` are accepted; empty lines are skipped.

/// Why a recording could not be read. `line` is 1-based (the header is line 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsvError {
    /// A required column is missing from the header.
    MissingColumn(&'static str),
    /// A line is longer than the reader's line buffer.
    LineTooLong {
        /// Line number.
        line: u32,
    },
    /// A row has fewer fields than the header needs.
    MissingField {
        /// Line number.
        line: u32,
        /// Column name.
        column: &'static str,
    },
    /// A field is not a number.
    BadNumber {
        /// Line number.
        line: u32,
        /// Column name.
        column: &'static str,
    },
    /// The input is empty (no header).
    Empty,
    /// The byte source reported an I/O error.
    Io,
}

/// Names of the columns read, in the order of [`Columns::index`].
pub const NAMES: [&str; 10] = [
    "t", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z", "mag_x", "mag_y", "mag_z",
];

/// Where the needed columns are in a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Columns {
    /// Field index of each name in [`NAMES`] (`usize::MAX`: absent).
    pub index: [usize; 10],
    /// Number of fields needed in a row (1 + the largest index used).
    pub needed: usize,
}

impl Columns {
    /// Reads the header line. `t`, `gyr_*` and `acc_*` are required; `mag_*` are optional (all
    /// three or none).
    pub fn from_header(header: &[u8]) -> Result<Columns, CsvError> {
        let mut index = [usize::MAX; 10];
        for (i, name) in header.split(|&b| b == b',').enumerate() {
            let name = trim(name);
            if let Some(k) = NAMES.iter().position(|n| n.as_bytes() == name) {
                if index[k] == usize::MAX {
                    index[k] = i;
                }
            }
        }
        for (k, name) in NAMES.iter().enumerate().take(7) {
            if index[k] == usize::MAX {
                return Err(CsvError::MissingColumn(name));
            }
        }
        let mags = index[7..].iter().filter(|&&i| i != usize::MAX).count();
        if mags != 0 && mags != 3 {
            for k in 7..10 {
                if index[k] == usize::MAX {
                    return Err(CsvError::MissingColumn(NAMES[k]));
                }
            }
        }
        let needed = index.iter().filter(|&&i| i != usize::MAX).max().map_or(0, |m| m + 1);
        Ok(Columns { index, needed })
    }

    /// Does the recording have magnetometer columns?
    pub fn has_mag(&self) -> bool {
        self.index[7] != usize::MAX
    }
}

/// One sample as read (f64, exactly as parsed).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Row {
    /// Time (s).
    pub t: f64,
    /// Gyroscope (rad/s).
    pub gyr: [f64; 3],
    /// Accelerometer.
    pub acc: [f64; 3],
    /// Magnetometer, when the recording has it.
    pub mag: Option<[f64; 3]>,
}

fn trim(s: &[u8]) -> &[u8] {
    let mut a = 0;
    let mut b = s.len();
    while a < b && (s[a] == b' ' || s[a] == b'\t' || s[a] == b'\r') {
        a += 1;
    }
    while b > a && (s[b - 1] == b' ' || s[b - 1] == b'\t' || s[b - 1] == b'\r') {
        b -= 1;
    }
    &s[a..b]
}

/// Parses one field as `f64` with `core`'s parser (accepts `nan`, `inf`, exponents).
pub fn parse_f64(field: &[u8]) -> Option<f64> {
    core::str::from_utf8(trim(field)).ok()?.parse::<f64>().ok()
}

impl Columns {
    /// Parses one data row (`line` is its 1-based line number, for errors).
    pub fn parse_row(&self, row: &[u8], line: u32) -> Result<Row, CsvError> {
        let mut vals = [0.0f64; 10];
        let mut seen = [false; 10];
        for (i, field) in row.split(|&b| b == b',').enumerate() {
            if i >= self.needed {
                break;
            }
            for k in 0..10 {
                if self.index[k] == i {
                    vals[k] = parse_f64(field).ok_or(CsvError::BadNumber {
                        line,
                        column: NAMES[k],
                    })?;
                    seen[k] = true;
                }
            }
        }
        for k in 0..10 {
            if self.index[k] != usize::MAX && !seen[k] {
                return Err(CsvError::MissingField {
                    line,
                    column: NAMES[k],
                });
            }
        }
        Ok(Row {
            t: vals[0],
            gyr: [vals[1], vals[2], vals[3]],
            acc: [vals[4], vals[5], vals[6]],
            mag: if self.has_mag() {
                Some([vals[7], vals[8], vals[9]])
            } else {
                None
            },
        })
    }
}

/// A source of bytes (a semihosting file on the target, a slice or a file on the host).
pub trait ByteSource {
    /// Reads up to `buf.len()` bytes; `Ok(0)` at the end.
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, CsvError>;
}

impl ByteSource for &[u8] {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, CsvError> {
        let n = buf.len().min(self.len());
        buf[..n].copy_from_slice(&self[..n]);
        *self = &self[n..];
        Ok(n)
    }
}

/// Splits a byte source into lines with a fixed buffer of `N` bytes (the longest line allowed
/// is `N - 1` bytes). No allocation.
pub struct LineReader<S, const N: usize> {
    src: S,
    buf: [u8; N],
    start: usize,
    end: usize,
    eof: bool,
    line: u32,
}

impl<S: ByteSource, const N: usize> LineReader<S, N> {
    /// Wraps `src`.
    pub fn new(src: S) -> Self {
        LineReader {
            src,
            buf: [0; N],
            start: 0,
            end: 0,
            eof: false,
            line: 0,
        }
    }

    /// Number of the last line returned (1-based).
    pub fn line(&self) -> u32 {
        self.line
    }

    /// The next line without its terminator (`\n`, `\r\n`) and its 1-based number, or `None`
    /// at the end.
    pub fn next_line(&mut self) -> Result<Option<(u32, &[u8])>, CsvError> {
        loop {
            if let Some(p) = self.buf[self.start..self.end].iter().position(|&b| b == b'\n') {
                let a = self.start;
                self.start += p + 1;
                self.line += 1;
                let mut b = a + p;
                if b > a && self.buf[b - 1] == b'\r' {
                    b -= 1;
                }
                return Ok(Some((self.line, &self.buf[a..b])));
            }
            if self.eof {
                if self.start == self.end {
                    return Ok(None);
                }
                let (a, b) = (self.start, self.end);
                self.start = self.end;
                self.line += 1;
                let b = if b > a && self.buf[b - 1] == b'\r' { b - 1 } else { b };
                return Ok(Some((self.line, &self.buf[a..b])));
            }
            // Move the partial line to the front and refill.
            if self.start > 0 {
                self.buf.copy_within(self.start..self.end, 0);
                self.end -= self.start;
                self.start = 0;
            }
            if self.end == N {
                return Err(CsvError::LineTooLong {
                    line: self.line + 1,
                });
            }
            let n = self.src.read(&mut self.buf[self.end..])?;
            if n == 0 {
                self.eof = true;
            }
            self.end += n;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_and_rows() {
        let text = b"t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,qw\r\n\
0.0035,1,2,3,4,5,6,7,8,9.5e-1,nan\n\n0.007,-1,-2,-3,-4,-5,-6,-7,-8,-9,1";
        let mut r: LineReader<&[u8], 64> = LineReader::new(&text[..]);
        let cols = Columns::from_header(r.next_line().unwrap().unwrap().1).unwrap();
        assert!(cols.has_mag());
        let (n, l) = r.next_line().unwrap().unwrap();
        let row = cols.parse_row(l, n).unwrap();
        assert_eq!(row.t, 0.0035);
        assert_eq!(row.mag, Some([7.0, 8.0, 0.95]));
        assert_eq!(r.next_line().unwrap().unwrap(), (3, &b""[..]));
        let (n, l) = r.next_line().unwrap().unwrap();
        let row = cols.parse_row(l, n).unwrap();
        assert_eq!(row.acc, [-4.0, -5.0, -6.0]);
        assert_eq!(r.line(), 4);
        assert!(r.next_line().unwrap().is_none());
    }

    #[test]
    fn errors() {
        assert_eq!(
            Columns::from_header(b"t,gyr_x,gyr_y,gyr_z,acc_x,acc_y"),
            Err(CsvError::MissingColumn("acc_z"))
        );
        assert_eq!(
            Columns::from_header(b"t,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x"),
            Err(CsvError::MissingColumn("mag_y"))
        );
        let c = Columns::from_header(b"acc_x,acc_y,acc_z,t,gyr_x,gyr_y,gyr_z").unwrap();
        assert!(!c.has_mag());
        assert_eq!(
            c.parse_row(b"1,2,x,4,5,6,7", 9),
            Err(CsvError::BadNumber { line: 9, column: "acc_z" })
        );
        assert_eq!(
            c.parse_row(b"1,2,3,4,5,6", 3),
            Err(CsvError::MissingField { line: 3, column: "gyr_z" })
        );
        let long = [b'1'; 40];
        let mut r: LineReader<&[u8], 16> = LineReader::new(&long[..]);
        assert_eq!(r.next_line(), Err(CsvError::LineTooLong { line: 1 }));
    }
}
