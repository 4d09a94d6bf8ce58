//! JSON output through `serde_json`, in one layout for every tool: `", "` and `": "` between
//! items (the layout the tools have always written) and numbers as Rust prints them (`{:?}`, the
//! shortest text that reads back to the same `f64`). A non-finite number is written as `null`,
//! so the output is valid JSON for every value.

use serde::Serialize;
use std::io;

/// The `serde_json` formatter of that layout.
#[derive(Clone, Copy, Debug, Default)]
pub struct SpacedFormatter;

impl serde_json::ser::Formatter for SpacedFormatter {
    fn begin_array_value<W: ?Sized + io::Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            writer.write_all(b", ")
        }
    }

    fn begin_object_key<W: ?Sized + io::Write>(
        &mut self,
        writer: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if first {
            Ok(())
        } else {
            writer.write_all(b", ")
        }
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        writer.write_all(b": ")
    }

    // serde_json calls these for finite values only (it writes `null` for the others)
    fn write_f64<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        write!(writer, "{value:?}")
    }

    fn write_f32<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f32) -> io::Result<()> {
        write!(writer, "{value:?}")
    }
}

/// `value` as JSON text in the tools' layout.
///
/// # Errors
/// The serializer's error (a map with non-string keys, say; the tools' types have none).
pub fn to_string<T: Serialize + ?Sized>(value: &T) -> Result<String, serde_json::Error> {
    let mut out = Vec::new();
    let mut serializer = serde_json::Serializer::with_formatter(&mut out, SpacedFormatter);
    value.serialize(&mut serializer)?;
    // serde_json writes UTF-8 only
    Ok(String::from_utf8_lossy(&out).into_owned())
}
