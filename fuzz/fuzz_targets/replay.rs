#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| rlcore_fuzz::replay::run(data));
