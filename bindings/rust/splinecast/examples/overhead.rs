//! Cost of a single-coefficient call through the safe API: an edit that
//! changes nothing (the C side checks it and returns), and a real update
//! next to the previous one, on a 64^3 store at 256x256.
//!
//!     cargo run --release --example overhead
use splinecast::*;
use std::time::Instant;

fn main() -> Result<()> {
    let n = 64usize;
    let mut s = 3u64;
    let p: Vec<f64> = (0..n * n * n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 100.0
        })
        .collect();
    let vol = Volume::new(&p, [64, 64, 64], 4)?;
    let cam = Camera::new(&vol, &CameraSpec { width: 256, height: 256, dir: Some([1.0, 2.0, 3.0]),
                                              ..Default::default() })?;
    let path = std::env::temp_dir().join(format!("splinecast-overhead-{}.scs", std::process::id()));
    preprocess(&vol, &cam, &path, &PreprocessOptions::default())?;
    let store = Store::open(&path, 4 << 30)?;
    let mut session = Session::new(&store, &p, None)?;
    let calls = 1_000_000;
    let t = Instant::now();
    for _ in 0..calls {
        session.add1(30, 30, 30, 0.0)?;
    }
    println!("no-op single edit through the Rust API: {:.3} us a call",
             t.elapsed().as_secs_f64() / calls as f64 * 1e6);
    let mut at = [32i32, 32, 32];
    let mut times = Vec::with_capacity(20000);
    let mut r = 9u64;
    for _ in 0..20000 {
        r = r.wrapping_mul(6364136223846793005).wrapping_add(1);
        let a = ((r >> 33) % 3) as usize;
        at[a] = (at[a] + if (r >> 40) & 1 == 0 { 1 } else { -1 }).clamp(4, 59);
        let t = Instant::now();
        session.add1(at[0], at[1], at[2], 0.5)?;
        times.push(t.elapsed().as_secs_f64() * 1e6);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("single edit, neighbour walk, from Rust: p50 {:.3} us", times[times.len() / 2]);
    drop(session);
    let _ = std::fs::remove_file(&path);
    Ok(())
}
