//! The one CDR encoder of [`SampleBlock`], shared by the node (its DDS
//! publishers send these bytes) and the recorder (its bags store them):
//! written field by field, so that the samples go in as one little-endian
//! copy instead of one serializer call per value.
//!
//! The bytes are ROS 2's CDR of `rotor_rig_msgs/msg/SampleBlock`, little
//! endian, as `cdr-encoding` writes the serde struct (the node's tests
//! compare them): each primitive aligned to its size counted from the start
//! of the payload (the byte after the 4-byte encapsulation header), a
//! string as a `u32` length (NUL included), its bytes and a NUL, a sequence
//! as a `u32` count and its elements.

use super::SampleBlock;

/// A string or sequence of a block longer than CDR's `u32` length can say.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "SampleBlock field {field}: {length} elements, more than CDR's {}",
    u32::MAX
)]
pub struct CdrTooLong {
    /// The field.
    pub field: &'static str,
    /// Its length.
    pub length: usize,
}

/// The payload being appended to a buffer, with alignment counted from
/// where the payload starts in it.
struct Payload<'a> {
    out: &'a mut Vec<u8>,
    start: usize,
}

impl Payload<'_> {
    /// Zero padding up to a multiple of `alignment` payload bytes.
    fn align(&mut self, alignment: usize) {
        let at = self.out.len() - self.start;
        let padded = self.out.len() + at.next_multiple_of(alignment) - at;
        self.out.resize(padded, 0);
    }

    /// A 4-byte primitive (`int32`, `uint32`), little endian.
    fn word(&mut self, le_bytes: [u8; 4]) {
        self.align(4);
        self.out.extend_from_slice(&le_bytes);
    }

    fn u32(&mut self, v: u32) {
        self.word(v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.align(8);
        self.out.extend_from_slice(&v.to_le_bytes());
    }

    /// A sequence's or string's length as CDR's `u32`.
    fn length(&mut self, field: &'static str, length: usize) -> Result<(), CdrTooLong> {
        let n = u32::try_from(length).map_err(|_| CdrTooLong { field, length })?;
        self.u32(n);
        Ok(())
    }

    fn string(&mut self, field: &'static str, s: &str) -> Result<(), CdrTooLong> {
        self.length(field, s.len() + 1)?;
        self.out.extend_from_slice(s.as_bytes());
        self.out.push(0);
        Ok(())
    }
}

impl SampleBlock {
    /// Bytes [`Self::write_cdr`] appends at most (padding included): a
    /// buffer this large takes the block without growing.
    pub fn cdr_len_bound(&self) -> usize {
        // Each string: length, NUL and at most 3 bytes of padding after it.
        let string = |s: &String| 4 + s.len() + 1 + 3;
        let names: usize = self.channel_names.iter().map(string).sum();
        // Stamp 8, rate 8 + 4 padding, the counts and samples_per_channel
        // 12, the data's padding 4.
        36 + string(&self.header.frame_id) + names + string(&self.unit) + 8 * self.data.len()
    }

    /// Append the block's CDR payload (without the encapsulation header) to
    /// `out`; alignment counts from `out.len()` at the call, so a caller
    /// that wants the header pushes it first.
    ///
    /// # Errors
    /// A string or sequence of `u32::MAX` elements or more (nothing the
    /// rig builds: `out` then holds a partial payload).
    pub fn write_cdr(&self, out: &mut Vec<u8>) -> Result<(), CdrTooLong> {
        let start = out.len();
        let mut p = Payload { out, start };
        p.word(self.header.stamp.sec.to_le_bytes());
        p.u32(self.header.stamp.nanosec);
        p.string("header.frame_id", &self.header.frame_id)?;
        p.f64(self.sample_rate_hz);
        p.length("channel_names", self.channel_names.len())?;
        for name in &self.channel_names {
            p.string("channel_names", name)?;
        }
        p.string("unit", &self.unit)?;
        p.u32(self.samples_per_channel);
        p.length("data", self.data.len())?;
        if !self.data.is_empty() {
            p.align(8);
        }
        if cfg!(target_endian = "little") {
            // The values' own bytes are their little-endian encoding.
            p.out.extend_from_slice(bytemuck::cast_slice(&self.data));
        } else {
            for v in &self.data {
                p.out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Ok(())
    }

    /// The block's CDR payload in a buffer of its own, sized by
    /// [`Self::cdr_len_bound`].
    ///
    /// # Errors
    /// As [`Self::write_cdr`].
    pub fn cdr_payload(&self) -> Result<Vec<u8>, CdrTooLong> {
        let mut out = Vec::with_capacity(self.cdr_len_bound());
        self.write_cdr(&mut out)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Header, Time};
    use super::*;

    fn small() -> SampleBlock {
        SampleBlock {
            header: Header {
                stamp: Time { sec: 1, nanosec: 2 },
                frame_id: "ab".into(),
            },
            sample_rate_hz: 25600.0,
            channel_names: vec!["x".into()],
            unit: "m".into(),
            samples_per_channel: 2,
            data: vec![1.0, -2.0],
        }
    }

    /// The payload worked out by hand from the CDR rules (offsets from the
    /// payload's start).
    #[test]
    fn a_small_block_is_its_hand_computed_cdr() {
        #[rustfmt::skip]
        let want: Vec<u8> = vec![
            1, 0, 0, 0,                    // 0: stamp.sec
            2, 0, 0, 0,                    // 4: stamp.nanosec
            3, 0, 0, 0, b'a', b'b', 0,     // 8: frame_id "ab", NUL
            0,                             // 15: padding to 16
            0, 0, 0, 0, 0, 0, 0xd9, 0x40,  // 16: 25600.0 = 0x40d9_0000_0000_0000
            1, 0, 0, 0,                    // 24: one channel name
            2, 0, 0, 0, b'x', 0,           // 28: "x"
            0, 0,                          // 34: padding to 36
            2, 0, 0, 0, b'm', 0,           // 36: unit "m"
            0, 0,                          // 42: padding to 44
            2, 0, 0, 0,                    // 44: samples_per_channel
            2, 0, 0, 0,                    // 48: two samples
            0, 0, 0, 0,                    // 52: padding to 56
            0, 0, 0, 0, 0, 0, 0xf0, 0x3f,  // 56: 1.0
            0, 0, 0, 0, 0, 0, 0, 0xc0,     // 64: -2.0
        ];
        let block = small();
        assert_eq!(block.cdr_payload().expect("short"), want);
        assert!(block.cdr_len_bound() >= want.len());
    }

    /// Alignment counts from the payload's start, not from the buffer's:
    /// after a 4-byte encapsulation header the bytes are the same.
    #[test]
    fn alignment_counts_from_the_payload_start() {
        let block = small();
        let mut with_header = vec![0x00, 0x01, 0x00, 0x00];
        block.write_cdr(&mut with_header).expect("short");
        assert_eq!(with_header[4..], block.cdr_payload().expect("short"));
    }

    /// An empty data sequence has no padding after its count; the bound
    /// holds for odd string lengths.
    #[test]
    fn no_padding_before_an_empty_sequence_and_the_bound_holds() {
        let mut block = small();
        block.data.clear();
        block.header.frame_id = "abcdefg".into();
        block.channel_names = vec!["lp_front_y".into(), String::new(), "abc".into()];
        let bytes = block.cdr_payload().expect("short");
        assert_eq!(bytes[bytes.len() - 4..], [0, 0, 0, 0], "count 0 last");
        assert_eq!(bytes.len() % 4, 0);
        assert!(block.cdr_len_bound() >= bytes.len());
    }
}
