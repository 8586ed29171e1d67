//! The scenario loader on arbitrary bytes: never a panic; a refusal names a
//! line and column inside the text; an accepted scenario writes back to a
//! file that parses to the same scenario.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match escapefield_scenario::parse_str(&text, "fuzz.toml") {
        Ok(s) => {
            let written = escapefield_scenario::to_toml_string(&s);
            match escapefield_scenario::parse_str(&written, "written.toml") {
                Ok(back) => assert_eq!(back, s, "written back:\n{written}"),
                Err(e) => panic!("an accepted scenario wrote back a refused file: {e}\n{written}"),
            }
        }
        Err(e) => {
            let lines = text.split('\n').count();
            assert!(
                e.line >= 1 && e.line <= lines,
                "line {} of {lines}: {e}",
                e.line
            );
            assert!(e.column >= 1, "{e}");
            assert!(!e.message.is_empty(), "{e}");
        }
    }
});
