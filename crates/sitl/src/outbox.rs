//! Frames waiting to go out on one or more links, packed into datagrams and
//! flushed per step: what `sim --mavlink` and `world` send.

use escapefield_mavlink::codec::{Encoder, Msg};
use escapefield_mavlink::link::Link;

/// Frames are packed into datagrams of at most this many bytes.
const DATAGRAM_BYTES: usize = 1400;

/// Frames of two senders (one system's own, and the GME tracker's) waiting
/// to go out on every link given to [`Outbox::flush`].
pub(crate) struct Outbox {
    own: Encoder,
    gme: Encoder,
    buf: Vec<u8>,
    frame: Vec<u8>,
    datagram: bool,
}

impl Outbox {
    /// An empty outbox encoding as `own` and `gme`; `datagram`: pack frames
    /// into datagrams (UDP) rather than sending each at once.
    pub(crate) fn new(own: Encoder, gme: Encoder, datagram: bool) -> Outbox {
        Outbox {
            own,
            gme,
            buf: Vec::with_capacity(DATAGRAM_BYTES),
            frame: Vec::with_capacity(300),
            datagram,
        }
    }

    /// Queues `msg`, from the GME's tracker if `from_gme`; sends what was
    /// queued first when the datagram would grow too long.
    pub(crate) fn push(&mut self, links: &mut [Link], msg: &Msg, from_gme: bool) {
        self.frame.clear();
        if from_gme {
            self.gme.encode_into(msg, &mut self.frame);
        } else {
            self.own.encode_into(msg, &mut self.frame);
        }
        if self.buf.len() + self.frame.len() > DATAGRAM_BYTES || !self.datagram {
            self.flush(links);
        }
        self.buf.extend_from_slice(&self.frame);
    }

    /// Sends what is queued on every link.
    pub(crate) fn flush(&mut self, links: &mut [Link]) {
        if !self.buf.is_empty() {
            for link in links.iter_mut() {
                link.send(&self.buf);
            }
            self.buf.clear();
        }
    }
}
