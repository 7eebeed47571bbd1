//! Fuzz target: any bytes as a `vesicle` argument list (arguments separated by NUL bytes).
//! The argument layer (clap, the negative-number rule, `--max-work`) never panics; it
//! accepts or refuses with a message. Nothing is run.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::os::unix::ffi::OsStringExt;

fuzz_target!(|data: &[u8]| {
    let args = data
        .split(|&b| b == 0)
        .map(|a| std::ffi::OsString::from_vec(a.to_vec()));
    if let Err(e) = vesicle_cli::parse_args(args) {
        assert!(!e.to_string().is_empty());
    }
});
