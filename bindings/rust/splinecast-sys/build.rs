//! Finds the C library, in this order:
//! 1. feature `system`: an installed splinecast through pkg-config (the
//!    shared library; set PKG_CONFIG_PATH for a non-standard prefix);
//! 2. SPLINECAST_LIB_DIR: a directory holding a libsplinecast.a built with
//!    the same options as the features ask (scenes, embree);
//! 3. `csrc/` beside this file: the C sources packaged with the crate
//!    (`bindings/rust/package.sh` puts them there for `cargo package`);
//! 4. the checkout this crate sits in (`../../..`).
//! 3 and 4 build the static library with CMake (library only: no CLI, no
//! tests) through the `cmake` crate. Its kernels are chosen at run time
//! from the CPU, so the result runs on any x86-64; feature `native`
//! builds everything for this machine's CPU instead (-march=native).
use std::env;
use std::path::{Path, PathBuf};

fn main() {
    let feature = |f: &str| env::var(format!("CARGO_FEATURE_{}", f)).is_ok();
    let (scenes, embree, native) = (feature("SCENES"), feature("EMBREE"), feature("NATIVE"));
    if feature("SYSTEM") {
        if native {
            println!("cargo:warning=feature `native` has no effect with `system`: the installed library is used as built");
        }
        if let Err(e) = pkg_config::Config::new().atleast_version(env!("CARGO_PKG_VERSION")).probe("splinecast") {
            panic!("splinecast-sys: feature `system`: no installed splinecast found by pkg-config ({e}); \
                    set PKG_CONFIG_PATH to its lib/pkgconfig, or build without `system`");
        }
        return;
    }
    println!("cargo:rerun-if-env-changed=SPLINECAST_LIB_DIR");
    if let Ok(dir) = env::var("SPLINECAST_LIB_DIR") {
        link_static(Path::new(&dir), scenes, embree);
        return;
    }
    let here = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let bundled = here.join("csrc");
    let root = if bundled.join("CMakeLists.txt").is_file() { bundled } else { here.join("../../..") };
    if !root.join("core/splinecast.h").is_file() {
        panic!("splinecast-sys: no C sources: neither {} nor the checkout around this crate \
                has them (use feature `system` for an installed library)", here.join("csrc").display());
    }
    for d in ["core", "store", "session", "image", "scene", "lib", "cpp", "samples", "cmake", "CMakeLists.txt"] {
        println!("cargo:rerun-if-changed={}", root.join(d).display());
    }
    let onoff = |b: bool| if b { "ON" } else { "OFF" };
    let out = cmake::Config::new(&root)
        .define("BUILD_TESTING", "OFF")
        .define("SPLINECAST_CLI", "OFF")
        .define("SPLINECAST_INSTALL", "OFF")
        .define("SPLINECAST_SCENES", onoff(scenes))
        .define("SPLINECAST_WITH_EMBREE", onoff(embree))
        .define("SPLINECAST_NATIVE", onoff(native))
        .profile("Release")
        .build_target("splinecast_static")
        .build();
    link_static(&out.join("build/lib"), scenes, embree);
}

/// The static library, and by hand its own dependencies (an archive names none).
fn link_static(dir: &Path, scenes: bool, embree: bool) {
    println!("cargo:rustc-link-search=native={}", dir.display());
    println!("cargo:rustc-link-lib=static=splinecast");
    println!("cargo:rustc-link-lib=dylib=OpenEXRCore");
    println!("cargo:rustc-link-lib=dylib=png16");
    if scenes {
        println!("cargo:rustc-link-lib=dylib=cjson");
    }
    if embree {
        println!("cargo:rustc-link-lib=dylib=embree3");
    }
    println!("cargo:rustc-link-lib=dylib=m");
    println!("cargo:rustc-link-lib=dylib=pthread");
}
