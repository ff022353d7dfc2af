//! Gives the shared library a soname on Linux, `librlcore.so.<ABI>`, where
//! `<ABI>` is `RLC_ABI_VERSION` (`src/ffi/version.rs`): the name changes
//! exactly when the binary interface does, whatever the crate version. A
//! program linked against the library records that name; `scripts/install`
//! installs `librlcore.so.<version>` behind the `librlcore.so.<ABI>` and
//! `librlcore.so` links. Other targets get nothing: bare-metal targets
//! build only the static library, and other systems name shared libraries
//! their own way.

fn main() {
    let version = "../src/ffi/version.rs";
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-changed={version}");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        let text = std::fs::read_to_string(version).expect("src/ffi/version.rs is readable");
        let abi = text
            .lines()
            .find_map(|l| l.strip_prefix("pub const RLC_ABI_VERSION: u32 = "))
            .and_then(|rest| rest.strip_suffix(';'))
            .expect("src/ffi/version.rs defines RLC_ABI_VERSION");
        println!("cargo::rustc-cdylib-link-arg=-Wl,-soname,librlcore.so.{abi}");
    }
}
