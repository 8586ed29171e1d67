//! `fly`'s configuration on arbitrary bytes: never a panic; a refusal
//! names a line inside the text; an accepted one builds a pilot for its
//! planner and a finite 3-D grid (the checks of
//! `crates/mavlink/tests/fuzz_support`, shared with the stable mutation fuzz).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/mavlink/tests/fuzz_support/mod.rs"]
mod fuzz_support;

fuzz_target!(|data: &[u8]| {
    fuzz_support::check_fly_config(&String::from_utf8_lossy(data));
});
