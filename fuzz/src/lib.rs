//! Shared code of rlcore's fuzz targets (`fuzz_targets/`): fuzzer input
//! decoding, C call arguments, the C API driver and its subjects, saved
//! bytes, and the `load` and `replay` targets' bodies.

pub mod call;
pub mod driver;
pub mod input;
pub mod load;
pub mod replay;
pub mod saved;
pub mod seeds;
pub mod subjects;
