//! Puts `memory-qemu.x` (the QEMU board's memory map) where cortex-m-rt's `link.x` finds it,
//! and computes the self-test vectors on the host: the frames, and the outputs of the same
//! f32 fusion path the firmware runs (`mimu_selftest::generate`), into `OUT_DIR/vectors.rs`.
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("OUT_DIR"));
    // Not named memory.x here: the linker looks in the working directory (this workspace) first,
    // and would hand the QEMU map to the LPC1768 binary too.
    fs::copy("memory-qemu.x", out.join("memory.x")).expect("copy memory-qemu.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory-qemu.x");
    println!("cargo:rerun-if-changed=build.rs");
    let v = mimu_selftest::generate::vectors().expect("the self-test calibration is valid");
    fs::write(out.join("vectors.rs"), mimu_selftest::generate::render(&v))
        .expect("write vectors.rs");
    let f =
        mimu_selftest::generate::fault_vectors().expect("the fault detector's settings are valid");
    fs::write(
        out.join("fault_vectors.rs"),
        mimu_selftest::generate::render_fault(&f),
    )
    .expect("write fault_vectors.rs");
}
