#![no_main]
use rlcore_fuzz::{driver, subjects::ppo::Ppo};
libfuzzer_sys::fuzz_target!(|data: &[u8]| driver::run::<Ppo>(data));
