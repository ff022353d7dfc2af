#![no_main]
use rlcore_fuzz::{driver, subjects::mlp::Mlp};
libfuzzer_sys::fuzz_target!(|data: &[u8]| driver::run::<Mlp>(data));
