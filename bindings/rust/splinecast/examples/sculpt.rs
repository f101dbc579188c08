//! Preprocess a view of a random volume, sculpt it with a stroke of
//! brushes, and write the before/after frames as OpenEXR.
//!
//!     cargo run --release --example sculpt -- OUT_DIR
use splinecast::*;
use std::path::PathBuf;
use std::time::Instant;

fn main() -> Result<()> {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let n = 40usize;
    let mut s = 7u64;
    let p: Vec<f64> = (0..n * n * n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 60.0
        })
        .collect();
    let vol = Volume::new(&p, [40, 40, 40], 4)?;
    let cam = Camera::new(&vol, &CameraSpec { width: 256, height: 256, dir: Some([1.0, 2.0, 3.0]),
                                              ..Default::default() })?;
    let store_path = out.join("sculpt.scs");
    let t = Instant::now();
    preprocess(&vol, &cam, &store_path, &PreprocessOptions::default())?;
    println!("store in {:.2} s", t.elapsed().as_secs_f64());
    let store = Store::open(&store_path, 64 << 20)?;
    let mut session = Session::new(&store, &p, Some(50.0))?;
    session.image(0)?.write_exr(&out.join("before.exr"), 0.01, 0.7)?;
    let t = Instant::now();
    for step in 0..30 {
        let x = 8.0 + step as f64;
        session.brush(BrushOp::Add, [x, 20.0, 20.0], 3.0, 25.0)?;
    }
    println!("30 shaded brushes in {:.1} ms", t.elapsed().as_secs_f64() * 1e3);
    session.image(0)?.write_exr(&out.join("after.exr"), 0.01, 0.7)?;
    println!("wrote {}/before.exr and after.exr", out.display());
    Ok(())
}
