//! Inflating a `miCOMPRESSED` element: a zlib stream (RFC 1950: 2-byte header, deflate data,
//! Adler-32 checksum) holding one data element (normally `miMATRIX`, tag = type u32, size u32).
//!
//! Some MATLAB versions end the stream early: the deflate data is flushed but has no final block
//! (the end marker), or the 4-byte checksum is missing. scipy.io reads such files because it stops
//! once it has the element's declared bytes. So does this reader: a stream that runs out of input
//! is accepted when what it inflated to is exactly the declared element (8-byte tag + its size,
//! or that rounded up to 8 bytes); a shorter result is truncated data and refused. A stream that
//! is corrupt (bad header, invalid deflate data, wrong checksum) is refused either way.

/// The inflated element, and whether the stream was complete (end marker and checksum present).
pub struct Inflated {
    /// The inflated bytes.
    pub data: Vec<u8>,
    /// True when the stream ended properly (final block and a matching Adler-32).
    pub complete: bool,
}

/// Inflates the zlib stream `d`; `be` is the file's byte order (to read the inner tag's size).
/// Errors are one line starting `corrupt or truncated compressed element: `.
pub fn inflate(d: &[u8], be: bool) -> Result<Inflated, String> {
    use flate2::{Decompress, FlushDecompress, Status};
    const E: &str = "corrupt or truncated compressed element";
    let mut z = Decompress::new(true);
    let mut out: Vec<u8> = Vec::with_capacity(d.len().saturating_mul(4).clamp(64, 1 << 24));
    let complete = loop {
        if out.len() == out.capacity() {
            out.reserve(out.capacity().max(64));
        }
        let (in0, out0) = (z.total_in(), z.total_out());
        let at = (in0 as usize).min(d.len());
        match z.decompress_vec(&d[at..], &mut out, FlushDecompress::None) {
            Ok(Status::StreamEnd) => break true,
            Ok(_) if z.total_in() == in0 && z.total_out() == out0 => break false, // input used up
            Ok(_) => {}
            Err(e) => return Err(format!("{E}: {e}")),
        }
    };
    if complete {
        return Ok(Inflated { data: out, complete });
    }
    // No end marker or no checksum: accept exactly the declared element, nothing shorter.
    let declared = declared_len(&out, be);
    match declared {
        Some(n) if out.len() == n || out.len() == (n + 7) & !7 => Ok(Inflated { data: out, complete }),
        Some(n) if out.len() < n => Err(format!(
            "{E}: the zlib stream ends early (no end marker or checksum) after {} of the {n} bytes the element declares",
            out.len()
        )),
        Some(n) => Err(format!(
            "{E}: the zlib stream has no end marker or checksum and inflates to {} bytes, not the {n} the element declares",
            out.len()
        )),
        None => {
            Err(format!("{E}: the zlib stream ends early (no end marker or checksum) after {} bytes, not even an element tag", out.len()))
        }
    }
}

/// Length of the element at the start of `b` (tag + data) as its tag declares, when readable.
fn declared_len(b: &[u8], be: bool) -> Option<usize> {
    let w = |at: usize| -> Option<u32> {
        let s: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
        Some(if be { u32::from_be_bytes(s) } else { u32::from_le_bytes(s) })
    };
    let first = w(0)?;
    if first >> 16 != 0 {
        return Some(8); // small data element
    }
    (w(4)? as usize).checked_add(8)
}
