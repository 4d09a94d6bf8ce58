//! Selects the memory map for the target: the F411RE's for Cortex-M4F (the board, and QEMU
//! `netduinoplus2`, whose STM32F405 has flash and SRAM at the same addresses), the LM3S6965's for
//! Cortex-M3 (QEMU `lm3s6965evb`), the nRF51822's for Cortex-M0 (QEMU `microbit`). cortex-m-rt's
//! `link.x` includes `memory.x` from the linker search path.
use std::{env, fs, path::PathBuf};

fn main() {
    let target = env::var("TARGET").unwrap_or_default();
    let file = if target.starts_with("thumbv7em") {
        Some("memory/f411re.x")
    } else if target.starts_with("thumbv7m") {
        Some("memory/lm3s6965.x")
    } else if target.starts_with("thumbv6m") {
        Some("memory/microbit.x")
    } else {
        None
    };
    if let Some(file) = file {
        let out = PathBuf::from(env::var("OUT_DIR").expect("OUT_DIR"));
        fs::copy(file, out.join("memory.x")).expect("copy memory.x");
        println!("cargo:rustc-link-search={}", out.display());
        println!("cargo:rerun-if-changed={file}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
