#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| rlcore_fuzz::load::run(data));
