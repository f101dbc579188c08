//! Helpers shared by the integration tests.
#![allow(dead_code)]
use std::path::PathBuf;

/// A scratch path unique to this process.
pub fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("splinecast-rs-{}-{}", std::process::id(), name))
}

/// n deterministic values in [0, 100) (xorshift).
pub fn values(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 100.0
        })
        .collect()
}

/// The largest |a - b|: +inf when the lengths differ or a value is NaN
/// (`f64::max` would skip a NaN, `zip` would drop the tail), 0 for equal
/// values, infinities included; compare it as `d <= tol`.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let mut m = 0.0f64;
    for (x, y) in a.iter().zip(b) {
        let d = if x == y { 0.0 } else { (x - y).abs() };
        if d.is_nan() {
            return f64::INFINITY;
        }
        m = m.max(d);
    }
    m
}

/// The largest value, +inf if any is NaN.
pub fn max_of(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, &v| if v.is_nan() || m.is_infinite() { f64::INFINITY } else { m.max(v) })
}
