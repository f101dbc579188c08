//! Builds the C library of this checkout with CMake (library only: no CLI,
//! no tests) through the `cmake` crate, or links an installed one when
//! SPLINECAST_LIB_DIR is set (the directory with libsplinecast.a; built
//! with scenes for the `scenes` feature and with Embree for `embree`).
//! Either way the library is portable: its kernels are chosen at run time.
use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=SPLINECAST_LIB_DIR");
    let scenes = env::var("CARGO_FEATURE_SCENES").is_ok();
    let embree = env::var("CARGO_FEATURE_EMBREE").is_ok();
    let lib_dirs: Vec<PathBuf> = if let Ok(dir) = env::var("SPLINECAST_LIB_DIR") {
        vec![PathBuf::from(dir)]
    } else {
        let root = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap()).join("../../..");
        for d in ["core", "store", "session", "image", "scene", "lib", "cmake", "CMakeLists.txt"] {
            println!("cargo:rerun-if-changed={}", root.join(d).display());
        }
        let onoff = |b: bool| if b { "ON" } else { "OFF" };
        let out = cmake::Config::new(&root)
            .define("BUILD_TESTING", "OFF")
            .define("SPLINECAST_CLI", "OFF")
            .define("SPLINECAST_INSTALL", "OFF")
            .define("SPLINECAST_SCENES", onoff(scenes))
            .define("SPLINECAST_WITH_EMBREE", onoff(embree))
            .profile("Release")
            .build_target("splinecast_static")
            .build();
        vec![out.join("build/lib")]
    };
    for d in &lib_dirs {
        println!("cargo:rustc-link-search=native={}", d.display());
    }
    // A static library's own dependencies are named by hand.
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
