//! Gives every binary of this crate (the CLI, tests, benches) an rpath to the libtorch that
//! torch-sys linked, so they start without `LD_LIBRARY_PATH` (facts: the PyPI wheel's
//! `torch/lib` is not on the loader's path).

fn main() {
    if let Some(lib) = std::env::var_os("DEP_TCH_LIBTORCH_LIB") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{}", lib.to_string_lossy());
    }
    println!("cargo:rerun-if-env-changed=DEP_TCH_LIBTORCH_LIB");
}
