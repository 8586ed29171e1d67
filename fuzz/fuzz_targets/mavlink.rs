//! The MAVLink frame decoder and the message decoders on arbitrary bytes,
//! with the decoded frames handled as `fly` handles them (the vehicle
//! state, the pose, the 2-D ring, the 3-D cloud, the vertical rangefinders,
//! the GME reports, the local origin) and fed to a pilot: the harness is
//! `crates/mavlink/tests/fuzz_support`, shared with the stable mutation fuzz.
//!
//! Byte 0 chooses the framing (bit 0: datagrams, else a byte stream) and
//! the planner; byte 1 the chunk length the rest is cut into. Checked: no
//! panic; the decoder's frame count is the frames it returned; every decoded
//! input is finite where it says so; every re-encoded message decodes again;
//! every setpoint is finite and within the vehicle's limits.
#![no_main]

#[path = "../../crates/mavlink/tests/fuzz_support/mod.rs"]
mod fuzz_support;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    fuzz_support::run_input(data);
});
