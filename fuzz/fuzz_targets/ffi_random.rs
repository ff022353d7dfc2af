#![no_main]
use rlcore_fuzz::{driver, subjects::random};
// The first byte picks the discrete or the continuous agent.
libfuzzer_sys::fuzz_target!(|data: &[u8]| match data.split_first() {
    Some((&b, rest)) if b & 1 == 1 => driver::run::<random::Continuous>(rest),
    Some((_, rest)) => driver::run::<random::Discrete>(rest),
    None => {}
});
