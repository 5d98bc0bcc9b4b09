//! ROS 2 CDR written field by field, for messages too large for serde's
//! element-by-element path: a `float64[]` of a few thousand samples goes
//! in as one copy instead of one serializer call per value.
//!
//! The bytes are those `cdr-encoding` writes for the same fields (its
//! tests compare them): little endian, each primitive aligned to its size
//! counted from the end of the 4-byte encapsulation header, strings as a
//! `u32` length (NUL included), the bytes and a NUL, sequences as a `u32`
//! count and the elements.

/// A message being written as ROS 2 CDR, little endian, encapsulation
/// header `00 01 00 00` first ([`super::cdr`]'s format).
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

/// The encapsulation header: CDR, little endian, no options.
const HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

impl CdrWriter {
    /// An empty message with room for `capacity` payload bytes (a good
    /// guess saves reallocations; any size works).
    pub fn with_capacity(capacity: usize) -> Self {
        let mut buf = Vec::with_capacity(HEADER.len() + capacity);
        buf.extend_from_slice(&HEADER);
        Self { buf }
    }

    /// Zero padding up to a multiple of `alignment` payload bytes.
    fn align(&mut self, alignment: usize) {
        let payload = self.buf.len() - HEADER.len();
        let pad = payload.next_multiple_of(alignment) - payload;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// A sequence's or string's length, refused above `u32::MAX` (the
    /// most CDR can carry).
    fn length(&mut self, n: usize) -> Result<&mut Self, CdrLengthError> {
        let n = u32::try_from(n).map_err(|_| CdrLengthError { length: n })?;
        Ok(self.u32(n))
    }

    /// A `string`.
    ///
    /// # Errors
    /// A string of `u32::MAX` bytes or more.
    pub fn string(&mut self, s: &str) -> Result<&mut Self, CdrLengthError> {
        self.length(s.len() + 1)?;
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        Ok(self)
    }

    /// A `string[]`.
    ///
    /// # Errors
    /// More than `u32::MAX` strings, or one too long.
    pub fn strings<S: AsRef<str>>(&mut self, strings: &[S]) -> Result<&mut Self, CdrLengthError> {
        self.length(strings.len())?;
        for s in strings {
            self.string(s.as_ref())?;
        }
        Ok(self)
    }

    /// A `float64[]`, its values copied as one run.
    ///
    /// # Errors
    /// More than `u32::MAX` values.
    pub fn f64_sequence(&mut self, values: &[f64]) -> Result<&mut Self, CdrLengthError> {
        self.length(values.len())?;
        if !values.is_empty() {
            self.align(8);
        }
        if cfg!(target_endian = "little") {
            // The values' own bytes are their little-endian encoding.
            self.buf.extend_from_slice(bytemuck::cast_slice(values));
        } else {
            for v in values {
                self.buf.extend_from_slice(&v.to_le_bytes());
            }
        }
        Ok(self)
    }

    /// The message's bytes, encapsulation header first.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

/// A string or sequence longer than CDR's `u32` length can say.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "a CDR string or sequence of {length} elements (at most {} fit)",
    u32::MAX
)]
pub struct CdrLengthError {
    /// The length asked for.
    pub length: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    /// Every kind of field, at offsets that need padding before the next.
    #[derive(Serialize)]
    struct Mixed {
        a: u32,
        name: String,
        x: f64,
        names: Vec<String>,
        b: i32,
        values: Vec<f64>,
        tail: String,
        empty: Vec<f64>,
        last: f64,
    }

    fn by_hand(m: &Mixed) -> Vec<u8> {
        let mut w = CdrWriter::with_capacity(0);
        w.u32(m.a);
        w.string(&m.name).expect("short");
        w.f64(m.x);
        w.strings(&m.names).expect("short");
        w.i32(m.b);
        w.f64_sequence(&m.values).expect("short");
        w.string(&m.tail).expect("short");
        w.f64_sequence(&m.empty).expect("short");
        w.f64(m.last);
        w.into_bytes()
    }

    #[test]
    fn the_bytes_are_those_of_cdr_encoding() {
        for (name, tail, n) in [("", "", 0), ("ab", "xyz", 1), ("abcdefg", "m/s^2", 7)] {
            let m = Mixed {
                a: 7,
                name: name.into(),
                x: -1.25,
                names: vec!["x".into(), "lp_front_y".into(), String::new()],
                b: -3,
                values: (0..n).map(|k| f64::from(k) * 0.1 - 0.3).collect(),
                tail: tail.into(),
                empty: Vec::new(),
                last: f64::MIN_POSITIVE,
            };
            let want = super::super::cdr(&m).expect("serializable");
            assert_eq!(by_hand(&m), want, "name {name:?} tail {tail:?} n {n}");
        }
    }

    #[test]
    fn a_value_is_little_endian_after_its_padding() {
        let mut w = CdrWriter::with_capacity(16);
        w.u32(1).f64(1.0);
        let bytes = w.into_bytes();
        assert_eq!(bytes[..4], HEADER);
        assert_eq!(bytes[4..8], [1, 0, 0, 0]);
        assert_eq!(bytes[8..12], [0; 4], "padding to 8");
        assert_eq!(bytes[12..], 1.0f64.to_le_bytes());
    }
}
