#![no_main]
use rlcore_fuzz::{driver, subjects::dqn::Dqn};
libfuzzer_sys::fuzz_target!(|data: &[u8]| driver::run::<Dqn<true>>(data));
