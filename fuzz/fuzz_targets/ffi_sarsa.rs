#![no_main]
use rlcore_fuzz::{driver, subjects::sarsa::Sarsa};
libfuzzer_sys::fuzz_target!(|data: &[u8]| driver::run::<Sarsa>(data));
