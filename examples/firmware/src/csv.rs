//! A small `no_std` CSV reader for recordings in the replay tool's input layout.
//!
//! The layout is the one of `../shared/data/broad`, read by the same rules as the host replay
//! (`examples/replay`): one header line naming the columns, then one row per sample with exactly
//! as many fields. The columns used are `t` (s), `gyr_x, gyr_y, gyr_z` (rad/s; or the course's
//! `gyro_*_counts`), `acc_x, acc_y, acc_z` and, when present, `mag_x, mag_y, mag_z`; they may come
//! in any order and other columns are ignored. Numbers are parsed with `core`'s `f64` parser
//! (`str::parse`), the same correctly rounded parser the host replay uses, so both sides start
//! from the same bits. Line endings `\n` and `\r\n` are accepted; blank lines are skipped.

/// Why a recording could not be read. `line` is 1-based (the header is line 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CsvError {
    /// A required column is missing from the header (its name, or the alternatives).
    MissingColumn(&'static str),
    /// A line is longer than the reader's line buffer.
    LineTooLong {
        /// Line number.
        line: u32,
    },
    /// A row has a different number of fields than the header.
    FieldCount {
        /// Line number.
        line: u32,
        /// Fields in the header.
        expected: u32,
        /// Fields in the row.
        found: u32,
    },
    /// A field is not a number.
    BadNumber {
        /// Line number.
        line: u32,
        /// 1-based column number.
        column: u32,
    },
    /// The input is empty (no header).
    Empty,
    /// The byte source reported an I/O error.
    Io,
}

/// Course gyro scale: counts per deg/s (the host replay's `COURSE_COUNTS_PER_DPS`).
pub const COURSE_COUNTS_PER_DPS: f64 = 131.068;

/// Where the needed columns are in a row (the host replay's rules: `t`; gyro `gyr_x..z` in
/// rad/s or, if absent, the course's `gyro_x..z_counts`; `acc_x..z`; `mag_x..z` if all three
/// are present; the first column of a name wins; other columns are ignored).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Columns {
    /// Number of fields in the header: every row must have exactly this many.
    pub count: usize,
    /// `t`.
    pub t: usize,
    /// Gyro columns.
    pub gyro: [usize; 3],
    /// The gyro columns are the course's counts (`rad/s = counts / 131.068 · π / 180`).
    pub gyro_counts: bool,
    /// `acc_x..z`.
    pub acc: [usize; 3],
    /// `mag_x..z`, if present.
    pub mag: Option<[usize; 3]>,
}

fn find(header: &[u8], name: &str) -> Option<usize> {
    header
        .split(|&b| b == b',')
        .position(|f| trim(f) == name.as_bytes())
}

fn three(header: &[u8], a: &str, b: &str, c: &str) -> Option<[usize; 3]> {
    Some([find(header, a)?, find(header, b)?, find(header, c)?])
}

impl Columns {
    /// Reads the header line.
    pub fn from_header(header: &[u8]) -> Result<Columns, CsvError> {
        let t = find(header, "t").ok_or(CsvError::MissingColumn("t"))?;
        let (gyro, gyro_counts) = if let Some(g) = three(header, "gyr_x", "gyr_y", "gyr_z") {
            (g, false)
        } else if let Some(g) = three(header, "gyro_x_counts", "gyro_y_counts", "gyro_z_counts") {
            (g, true)
        } else {
            return Err(CsvError::MissingColumn(
                "gyr_x,gyr_y,gyr_z or gyro_*_counts",
            ));
        };
        let acc = three(header, "acc_x", "acc_y", "acc_z")
            .ok_or(CsvError::MissingColumn("acc_x,acc_y,acc_z"))?;
        let mag = three(header, "mag_x", "mag_y", "mag_z");
        Ok(Columns {
            count: header.split(|&b| b == b',').count(),
            t,
            gyro,
            gyro_counts,
            acc,
            mag,
        })
    }

    /// Does the recording have magnetometer columns?
    pub fn has_mag(&self) -> bool {
        self.mag.is_some()
    }
}

/// One sample as read (f64, exactly as parsed; gyro in rad/s).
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

fn is_space(b: u8) -> bool {
    // `str::trim`'s ASCII whitespace (the recordings are ASCII).
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

fn trim(s: &[u8]) -> &[u8] {
    let mut a = 0;
    let mut b = s.len();
    while a < b && is_space(s[a]) {
        a += 1;
    }
    while b > a && is_space(s[b - 1]) {
        b -= 1;
    }
    &s[a..b]
}

/// Is the line empty or white space only (skipped, like the host replay)?
pub fn is_blank(line: &[u8]) -> bool {
    trim(line).is_empty()
}

/// Parses one field as `f64` with `core`'s parser (accepts `nan`, `inf`, exponents).
pub fn parse_f64(field: &[u8]) -> Option<f64> {
    core::str::from_utf8(trim(field)).ok()?.parse::<f64>().ok()
}

impl Columns {
    /// Parses one data row (`line` is its 1-based line number, for errors).
    pub fn parse_row(&self, row: &[u8], line: u32) -> Result<Row, CsvError> {
        let found = row.split(|&b| b == b',').count();
        if found != self.count {
            return Err(CsvError::FieldCount {
                line,
                expected: self.count as u32,
                found: found as u32,
            });
        }
        let field = |i: usize| -> Result<f64, CsvError> {
            // `i < count` fields exist (checked above).
            let f = row.split(|&b| b == b',').nth(i).unwrap_or(&[]);
            parse_f64(f).ok_or(CsvError::BadNumber {
                line,
                column: i as u32 + 1,
            })
        };
        let v3 = |c: [usize; 3]| -> Result<[f64; 3], CsvError> {
            Ok([field(c[0])?, field(c[1])?, field(c[2])?])
        };
        let mut gyr = v3(self.gyro)?;
        if self.gyro_counts {
            gyr = gyr.map(|x| x / COURSE_COUNTS_PER_DPS * core::f64::consts::PI / 180.0);
        }
        Ok(Row {
            gyr,
            t: field(self.t)?,
            acc: v3(self.acc)?,
            mag: match self.mag {
                Some(c) => Some(v3(c)?),
                None => None,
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
            if let Some(p) = self.buf[self.start..self.end]
                .iter()
                .position(|&b| b == b'\n')
            {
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
                let b = if b > a && self.buf[b - 1] == b'\r' {
                    b - 1
                } else {
                    b
                };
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
0.0035,1,2,3,4,5,6,7,8,9.5e-1,nan\n  \n0.007,-1,-2,-3,-4,-5,-6,-7,-8,-9,1";
        let mut r: LineReader<&[u8], 64> = LineReader::new(&text[..]);
        let cols = Columns::from_header(r.next_line().unwrap().unwrap().1).unwrap();
        assert!(cols.has_mag());
        assert_eq!(cols.count, 11);
        let (n, l) = r.next_line().unwrap().unwrap();
        let row = cols.parse_row(l, n).unwrap();
        assert_eq!(row.t, 0.0035);
        assert_eq!(row.mag, Some([7.0, 8.0, 0.95]));
        let (n, l) = r.next_line().unwrap().unwrap();
        assert_eq!(n, 3);
        assert!(is_blank(l));
        let (n, l) = r.next_line().unwrap().unwrap();
        let row = cols.parse_row(l, n).unwrap();
        assert_eq!(row.acc, [-4.0, -5.0, -6.0]);
        assert_eq!(r.line(), 4);
        assert!(r.next_line().unwrap().is_none());
    }

    #[test]
    fn course_counts_and_partial_mag() {
        let c = Columns::from_header(
            b"t,gyro_x_counts,gyro_y_counts,gyro_z_counts,acc_x,acc_y,acc_z,mag_x",
        )
        .unwrap();
        assert!(c.gyro_counts && !c.has_mag());
        let row = c.parse_row(b"0,131.068,0,-262.136,0,0,1,5", 2).unwrap();
        assert_eq!(
            row.gyr[0],
            131.068 / COURSE_COUNTS_PER_DPS * core::f64::consts::PI / 180.0
        );
        assert_eq!(
            row.gyr[2],
            -262.136 / COURSE_COUNTS_PER_DPS * core::f64::consts::PI / 180.0
        );
    }

    #[test]
    fn errors() {
        assert_eq!(
            Columns::from_header(b"t,gyr_x,gyr_y,gyr_z,acc_x,acc_y"),
            Err(CsvError::MissingColumn("acc_x,acc_y,acc_z"))
        );
        let c = Columns::from_header(b"acc_x,acc_y,acc_z,t,gyr_x,gyr_y,gyr_z").unwrap();
        assert_eq!(
            c.parse_row(b"1,2,x,4,5,6,7", 9),
            Err(CsvError::BadNumber { line: 9, column: 3 })
        );
        assert_eq!(
            c.parse_row(b"1,2,3,4,5,6", 3),
            Err(CsvError::FieldCount {
                line: 3,
                expected: 7,
                found: 6
            })
        );
        let long = [b'1'; 40];
        let mut r: LineReader<&[u8], 16> = LineReader::new(&long[..]);
        assert_eq!(r.next_line(), Err(CsvError::LineTooLong { line: 1 }));
    }
}
