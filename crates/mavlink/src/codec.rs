//! MAVLink framing: bytes to messages (with a count of everything that was
//! not a valid frame) and messages to MAVLink 2 bytes, with the `mavlink`
//! crate's ardupilotmega dialect (which includes common).
//!
//! The decoder is ours rather than the crate's connection reader so that
//! malformed input is counted, not silently skipped: a frame whose checksum
//! fails, that is cut short, whose message the dialect does not know, or
//! whose payload does not parse, is dropped and counted, and decoding goes on
//! at the next start byte.

use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{MavHeader, MavlinkVersion, Message};
use serde::Serialize;

/// The dialect's message type.
pub type Msg = MavMessage;

/// MAVLink 2 start byte.
const STX_V2: u8 = 0xFD;
/// MAVLink 1 start byte.
const STX_V1: u8 = 0xFE;
/// MAVLink 2 header length after the start byte.
const V2_HEADER: usize = 9;
/// MAVLink 1 header length after the start byte.
const V1_HEADER: usize = 5;
/// Length of a MAVLink 2 signature.
const SIGNATURE_LEN: usize = 13;
/// The only incompatibility flag MAVLink 2 defines (signed frame).
const INCOMPAT_SIGNED: u8 = 0x01;
/// The decoder never holds more than this many undecoded bytes: longer
/// input is decoded in pieces (a stream keeps at most one incomplete frame
/// between them); a datagram longer than this, which UDP cannot carry, is
/// cut and the rest counted as skipped.
const MAX_BUFFER: usize = 64 * 1024;

/// One decoded message with its sender.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Sender's system id.
    pub system_id: u8,
    /// Sender's component id.
    pub component_id: u8,
    /// Sequence number.
    pub sequence: u8,
    /// Whether it came as MAVLink 1.
    pub v1: bool,
    /// The message.
    pub msg: Msg,
}

/// What the decoder has seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct DecodeCounters {
    /// Valid frames decoded.
    pub frames: u64,
    /// Candidate frames whose checksum failed.
    pub bad_crc: u64,
    /// Frames cut short (the datagram or the stream ended inside them).
    pub truncated: u64,
    /// Frames with a message id the dialect does not know.
    pub unknown_id: u64,
    /// Frames whose payload did not parse (bad enum value, oversized payload, unknown flags).
    pub bad_payload: u64,
    /// Bytes skipped while looking for a start byte.
    pub skipped_bytes: u64,
}

impl DecodeCounters {
    /// Everything that was dropped as malformed: bad checksum, truncated, unparsable.
    pub fn malformed(&self) -> u64 {
        self.bad_crc + self.truncated + self.bad_payload
    }
}

/// A streaming MAVLink 1/2 decoder.
#[derive(Debug, Default)]
pub struct Decoder {
    buf: Vec<u8>,
    counters: DecodeCounters,
}

/// The outcome of trying to read one frame at the start of the buffer.
enum Attempt {
    /// Not enough bytes yet.
    NeedMore,
    /// Not a frame here: skip one byte.
    Skip,
    /// A complete frame of this length (decoded or not).
    Consumed(usize, Option<Box<Frame>>),
}

impl Decoder {
    /// A decoder with an empty buffer.
    pub fn new() -> Decoder {
        Decoder::default()
    }

    /// The counts so far.
    pub fn counters(&self) -> DecodeCounters {
        self.counters
    }

    /// Decodes the frames in `bytes`. With `datagram` (UDP) the bytes are
    /// one whole datagram: a frame cut short in it is counted and dropped.
    /// Otherwise (a byte stream: TCP, serial) an incomplete frame at the end
    /// is kept until more bytes come.
    pub fn decode(&mut self, bytes: &[u8], datagram: bool) -> Vec<Frame> {
        let mut frames = Vec::new();
        let mut rest = bytes;
        loop {
            // What is held is at most one incomplete frame, so there is room.
            let room = MAX_BUFFER.saturating_sub(self.buf.len()).max(1);
            let (piece, tail) = rest.split_at(rest.len().min(room));
            if datagram {
                self.counters.skipped_bytes += tail.len() as u64;
            }
            self.decode_piece(piece, datagram, &mut frames);
            if datagram || tail.is_empty() {
                return frames;
            }
            rest = tail;
        }
    }

    /// Decodes the held bytes and `bytes` into `frames`.
    fn decode_piece(&mut self, bytes: &[u8], datagram: bool, frames: &mut Vec<Frame>) {
        self.buf.extend_from_slice(bytes);
        let mut start = 0usize;
        while start < self.buf.len() {
            match self.attempt(start) {
                Attempt::NeedMore if datagram => {
                    self.counters.truncated += 1;
                    start += 1;
                }
                Attempt::NeedMore => break,
                Attempt::Skip => {
                    start += 1;
                    self.counters.skipped_bytes += 1;
                }
                Attempt::Consumed(len, frame) => {
                    start += len;
                    frames.extend(frame.map(|f| *f));
                }
            }
        }
        if datagram {
            self.buf.clear();
        } else {
            self.buf.drain(..start);
        }
    }

    fn attempt(&mut self, at: usize) -> Attempt {
        let b = &self.buf[at..];
        let (v1, header_len, len) = match b[0] {
            STX_V2 if b.len() > 1 => (false, V2_HEADER, b[1] as usize),
            STX_V1 if b.len() > 1 => (true, V1_HEADER, b[1] as usize),
            STX_V1 | STX_V2 => return Attempt::NeedMore,
            _ => return Attempt::Skip,
        };
        if b.len() < 1 + header_len {
            return Attempt::NeedMore;
        }
        let (incompat, seq, sys, comp, msgid) = if v1 {
            (0u8, b[2], b[3], b[4], u32::from(b[5]))
        } else {
            (
                b[2],
                b[4],
                b[5],
                b[6],
                u32::from(b[7]) | (u32::from(b[8]) << 8) | (u32::from(b[9]) << 16),
            )
        };
        let signed = !v1 && incompat & INCOMPAT_SIGNED != 0;
        let total = 1 + header_len + len + 2 + if signed { SIGNATURE_LEN } else { 0 };
        if b.len() < total {
            return Attempt::NeedMore;
        }
        let known = Msg::all_ids().binary_search(&msgid).is_ok();
        let crc_end = 1 + header_len + len;
        let crc_rx = u16::from(b[crc_end]) | (u16::from(b[crc_end + 1]) << 8);
        if !known {
            self.counters.unknown_id += 1;
            return Attempt::Consumed(total, None);
        }
        let crc = mavlink::calculate_crc(&b[1..crc_end], Msg::extra_crc(msgid));
        if crc != crc_rx {
            self.counters.bad_crc += 1;
            return Attempt::Skip;
        }
        if !v1 && incompat & !INCOMPAT_SIGNED != 0 {
            // MAVLink 2: a frame with an incompatibility flag we do not know must be dropped.
            self.counters.bad_payload += 1;
            return Attempt::Consumed(total, None);
        }
        let version = if v1 {
            MavlinkVersion::V1
        } else {
            MavlinkVersion::V2
        };
        match Msg::parse(version, msgid, &b[1 + header_len..crc_end]) {
            Ok(msg) => {
                self.counters.frames += 1;
                Attempt::Consumed(
                    total,
                    Some(Box::new(Frame {
                        system_id: sys,
                        component_id: comp,
                        sequence: seq,
                        v1,
                        msg,
                    })),
                )
            }
            Err(_) => {
                self.counters.bad_payload += 1;
                Attempt::Consumed(total, None)
            }
        }
    }
}

/// A MAVLink 2 encoder for one sender: keeps the sequence number.
#[derive(Debug, Clone)]
pub struct Encoder {
    /// Sender's system id.
    pub system_id: u8,
    /// Sender's component id.
    pub component_id: u8,
    sequence: u8,
}

impl Encoder {
    /// An encoder for messages from `system_id`/`component_id`.
    pub fn new(system_id: u8, component_id: u8) -> Encoder {
        Encoder {
            system_id,
            component_id,
            sequence: 0,
        }
    }

    /// The MAVLink 2 frame of `msg`, appended to `out`.
    pub fn encode_into(&mut self, msg: &Msg, out: &mut Vec<u8>) {
        let header = MavHeader {
            system_id: u32::from(self.system_id),
            component_id: self.component_id,
            sequence: self.sequence,
        };
        self.sequence = self.sequence.wrapping_add(1);
        // Writing into a Vec cannot fail.
        let _ = mavlink::write_versioned_msg(out, MavlinkVersion::V2, header, msg);
    }

    /// The MAVLink 2 frame of `msg`.
    pub fn encode(&mut self, msg: &Msg) -> Vec<u8> {
        let mut out = Vec::with_capacity(64);
        self.encode_into(msg, &mut out);
        out
    }
}
