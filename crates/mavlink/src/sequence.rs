//! Frames lost on the link, from each sender's MAVLink sequence number (one
//! byte that its sender increments with every frame), as ground stations
//! reckon a link's quality.

use std::collections::HashMap;

/// A sequence step this large or larger (of 256) is a frame that came late
/// (reordered) or again (duplicated), not a gap.
const LATE_STEP: u8 = 128;

/// One sender's newest sequence number and which of the 128 before it
/// have arrived.
#[derive(Debug, Clone, Copy)]
struct Seen {
    last: u8,
    /// Bit k: frame `last - 1 - k` arrived.
    before: u128,
}

/// The last sequence number of every sender (system, component) and the
/// frames missing between them.
#[derive(Debug, Clone, Default)]
pub struct SequenceWatch {
    seen: HashMap<(u8, u8), Seen>,
    /// Frames missing from the senders' sequences (lost on the link; a
    /// frame that comes late, within 128 of its sender's newest, is taken
    /// off again).
    pub lost: u64,
}

impl SequenceWatch {
    /// Takes one frame's sender and sequence number; returns how many
    /// frames of that sender went missing just before it: 0 for its first
    /// frame, the next one, a duplicate or one that came late (a late one
    /// counted missing before is taken off [`SequenceWatch::lost`]).
    ///
    /// ```
    /// use escapefield_mavlink::sequence::SequenceWatch;
    /// let mut w = SequenceWatch::default();
    /// assert_eq!(w.observe(1, 1, 254), 0);
    /// assert_eq!(w.observe(1, 1, 255), 0);
    /// assert_eq!(w.observe(1, 1, 2), 2); // 0 and 1 lost, across the wrap
    /// assert_eq!(w.observe(1, 1, 1), 0); // late: found
    /// assert_eq!(w.observe(1, 1, 2), 0); // again
    /// assert_eq!(w.observe(1, 1, 1), 0); // again, late
    /// assert_eq!(w.observe(1, 158, 9), 0); // another sender
    /// assert_eq!(w.lost, 1);
    /// ```
    pub fn observe(&mut self, system_id: u8, component_id: u8, sequence: u8) -> u64 {
        let key = (system_id, component_id);
        let Some(seen) = self.seen.get_mut(&key) else {
            self.seen.insert(
                key,
                Seen {
                    last: sequence,
                    before: u128::MAX,
                },
            );
            return 0;
        };
        let step = sequence.wrapping_sub(seen.last);
        if step == 0 {
            return 0;
        }
        if step >= LATE_STEP {
            // Late or again: `back` frames before the newest.
            let back = seen.last.wrapping_sub(sequence) - 1;
            let bit = 1u128 << back;
            if seen.before & bit == 0 {
                seen.before |= bit;
                self.lost = self.lost.saturating_sub(1);
            }
            return 0;
        }
        // The newest moves on `step`: the old newest arrived, the `step - 1`
        // between did not (yet).
        seen.before = ((seen.before << 1) | 1) << (step - 1);
        seen.last = sequence;
        let missing = u64::from(step - 1);
        self.lost += missing;
        missing
    }

    /// Forgets every sender (after the autopilot restarted: its sequence
    /// starts again).
    pub fn reset(&mut self) {
        self.seen.clear();
    }
}
