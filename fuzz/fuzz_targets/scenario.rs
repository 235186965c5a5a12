//! Fuzzes the scenario parser and validator: arbitrary bytes in; `config::parse` either
//! refuses them or gives a scenario that round-trips through `to_toml` and runs a few steps.
//! The property itself is `tests/it/fuzz_check.rs`, shared with the regression test that
//! replays the corpus in `cargo test`.

#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/forage-cli/tests/it/fuzz_check.rs"]
mod fuzz_check;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        fuzz_check::check(text);
    }
});
