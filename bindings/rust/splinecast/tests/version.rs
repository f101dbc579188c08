//! The crate's version is the C header's (the one place it is written:
//! this fails when Cargo.toml falls behind), and the kernel path is
//! reported.

#[test]
fn crate_version_is_the_libraries() {
    assert_eq!(splinecast::version(), env!("CARGO_PKG_VERSION"));
}

/// Feature `native` builds the library for this CPU: one kernel copy.
#[cfg(feature = "native")]
#[test]
fn native_feature_builds_for_this_cpu() {
    assert_eq!(splinecast::cpu_path().unwrap(), "native");
}

#[cfg(not(feature = "native"))]
#[test]
fn cpu_path_is_reported() {
    match std::env::var("SPLINECAST_CPU").ok().filter(|v| !v.is_empty()) {
        None => {
            let p = splinecast::cpu_path().unwrap();
            assert!(["generic", "avx2", "avx512", "native"].contains(&p), "{p}");
        }
        Some(want) => match splinecast::cpu_path() {
            Ok(p) => assert_eq!(p, want),
            Err(e) => assert!(e.message.contains("SPLINECAST_CPU"), "{}", e.message),
        },
    }
}
