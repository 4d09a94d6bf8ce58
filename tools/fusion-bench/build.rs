//! Links the C/C++ libraries that `run.sh` builds into `$FUSION_BENCH_OBJ`.
fn main() {
    let obj = std::env::var("FUSION_BENCH_OBJ").expect("FUSION_BENCH_OBJ: run through run.sh");
    println!("cargo:rustc-link-search=native={obj}");
    println!("cargo:rustc-link-lib=static=fusion");
    println!("cargo:rustc-link-lib=static=vqfbench");
    println!("cargo:rustc-link-lib=dylib=stdc++");
    println!("cargo:rerun-if-env-changed=FUSION_BENCH_OBJ");
    println!("cargo:rerun-if-changed={obj}/libfusion.a");
    println!("cargo:rerun-if-changed={obj}/libvqfbench.a");
}
