#![no_std]
//! rlcore (skeleton; filled by the core-crate work).

#[cfg(any(test, feature = "std"))]
extern crate std;

/// The crate version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[cfg(not(any(test, feature = "std")))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    extern "C" {
        fn abort() -> !;
    }
    // Safety: `abort` is the C library's, which every program that links
    // this static library has (newlib on the microcontroller); it never returns.
    unsafe { abort() }
}
