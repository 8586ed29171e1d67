//! The decoder's buffer limit on a byte stream (TCP, serial): found while
//! fuzzing, by reading the decoder's 64 KiB guard. A frame cut between two
//! reads was dropped when the second read was a full 64 KiB buffer (what
//! `link` reads at most), and bytes past 64 KiB in one call were lost
//! without being counted.

use escapefield_mavlink::codec::{Decoder, Encoder, Msg};
use mavlink::dialects::ardupilotmega::{MavMessage, ATTITUDE_DATA};

fn attitude(time_boot_ms: u32) -> Msg {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms,
        roll: 0.0,
        pitch: 0.0,
        yaw: 1.0,
        rollspeed: 0.0,
        pitchspeed: 0.0,
        yawspeed: 0.0,
    })
}

/// `n` frames, one after another, of times `from`, `from + 1`, ...
fn frames_from(from: u32, n: u32) -> Vec<u8> {
    let mut enc = Encoder::new(1, 1);
    (from..from + n)
        .flat_map(|k| enc.encode(&attitude(k)))
        .collect()
}

fn frames(n: u32) -> Vec<u8> {
    frames_from(0, n)
}

#[test]
fn a_frame_cut_before_a_full_64k_read_is_decoded() {
    let one = frames(1);
    let mut d = Decoder::new();
    // The first part of a frame ends one read...
    assert!(d.decode(&one[..10], false).is_empty());
    // ...the next read fills the whole 64 KiB buffer: the rest of the frame, then more frames.
    let mut read = one[10..].to_vec();
    let more = frames_from(1, 3000);
    read.extend_from_slice(&more[..65536 - read.len()]);
    assert_eq!(read.len(), 65536);
    let got = d.decode(&read, false);
    assert_eq!(got.first().map(|f| f.msg.clone()), Some(attitude(0)));
    assert_eq!(d.counters().skipped_bytes, 0);
}

#[test]
fn a_stream_read_longer_than_64k_is_decoded_whole() {
    let bytes = frames(5000);
    assert!(bytes.len() > 2 * 65536);
    let mut d = Decoder::new();
    let got = d.decode(&bytes, false);
    assert_eq!(got.len(), 5000);
    assert_eq!(d.counters().frames, 5000);
    assert_eq!(d.counters().skipped_bytes, 0);
}

#[test]
fn a_datagram_longer_than_64k_counts_what_it_drops() {
    let bytes = frames(5000);
    let mut d = Decoder::new();
    let got = d.decode(&bytes, true);
    let c = d.counters();
    // What fits is decoded; the rest is counted, not lost silently.
    assert!(!got.is_empty() && got.len() < 5000);
    assert_eq!(c.frames, got.len() as u64);
    assert!(c.skipped_bytes + c.truncated > 0, "{c:?}");
    assert!(c.skipped_bytes >= (bytes.len() - 65536) as u64, "{c:?}");
}
