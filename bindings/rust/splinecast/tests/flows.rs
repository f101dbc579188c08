//! The same flows as the Python suite: render, preprocess, store under a
//! budget, sessions with brushes and shading, symmetric views, storeless,
//! errors with messages, files shared with the CLI.
mod common;
use common::{max_abs_diff, max_of, tmp, values};
use splinecast::*;

fn coeffs(n: usize, seed: u64) -> Vec<f64> {
    values(n * n * n, seed)
}

#[test]
fn constant_field_gives_the_chord() {
    let p = vec![1.0; 16 * 16 * 16];
    let vol = Volume::new(&p, [16, 16, 16], 4).unwrap();
    let cam = Camera::axis(&vol, "+z", 33, 33).unwrap();
    let img = render(&vol, &cam, None).unwrap();
    assert!((img.tau()[16 * 33 + 16] - 13.0).abs() < 1e-9); // D = [3, 16]
}

#[test]
fn store_session_and_views() {
    let n = 10;
    let p = coeffs(n, 5);
    let vol = Volume::new(&p, [10, 10, 10], 4).unwrap();
    let cam = Camera::axis(&vol, "+z", 30, 30).unwrap();
    let path = tmp("s.scs");
    let pages = PreprocessOptions { brick: 4, footprints: Footprints::Pages, ..Default::default() };
    preprocess(&vol, &cam, &path, &pages).unwrap();
    let store = Store::open(&path, 1 << 16).unwrap();
    let info = store.info();
    assert_eq!(info.dims, [10, 10, 10]);
    assert!(info.entries > 0 && info.bits == 8);
    assert!(!store.footprint(5, 5, 5).unwrap().is_empty());
    // the store render against the direct one, within quantization
    let direct = render(&vol, &cam, None).unwrap();
    let stored = store.render(&p, None).unwrap();
    let scale = max_of(direct.tau());
    assert!(max_abs_diff(direct.tau(), stored.tau()) < 1e-2 * scale);
    // a symmetric view
    let xcam = Camera::axis(&vol, "-x", 30, 30).unwrap();
    let xs = store.render(&p, Some("-x")).unwrap();
    let xd = render(&vol, &xcam, None).unwrap();
    assert!(max_abs_diff(xs.tau(), xd.tau()) < 1e-2 * scale);
    {
        let mut s = Session::new(&store, &p, Some(60.0)).unwrap();
        assert_eq!(s.add_view(&store, Some("-x")).unwrap(), 1);
        s.brush(BrushOp::Add, [6.0, 6.0, 6.0], 2.5, 40.0).unwrap();
        s.edit(&[Edit::Add(4, 4, 4, 10.0), Edit::Set(5, 5, 5, 80.0)]).unwrap();
        s.add1(3, 3, 3, -5.0).unwrap();
        let q = s.coeffs().to_vec();
        assert_eq!(q[(5 * 10 + 5) * 10 + 5], 80.0);
        for (view, axis) in [(0, None), (1, Some("-x"))] {
            let inc = s.image(view).unwrap();
            let full = store.render(&q, axis).unwrap();
            assert!(max_abs_diff(inc.tau(), full.tau()) <= 1e-9 * scale);
        }
        // shading equals a direct shaded render of the edited coefficients
        let qv = Volume::new(&q, [10, 10, 10], 4).unwrap();
        let shaded = render(&qv, &cam, Some(60.0)).unwrap();
        let inc = s.image(0).unwrap();
        for (a, b) in inc.z().iter().zip(shaded.z()) {
            assert!(a == b || (a - b).abs() < 1e-9);
        }
        // an invalid batch is refused whole, naming the element
        let before = s.coeffs().to_vec();
        let e = s.edit(&[Edit::Set(1, 1, 1, 5.0), Edit::Set(1, 1, 99, 5.0)]).unwrap_err();
        assert!(e.message.contains("edit 1"), "{}", e);
        assert_eq!(before, s.coeffs());
        assert!(s.stats().edits >= 3);
    }
    // the image written as the CLI writes it
    stored.write_exr(&tmp("s.exr"), 1.0, 0.7).unwrap();
    assert!(std::fs::metadata(tmp("s.exr")).unwrap().len() > 1000);
    let _ = std::fs::remove_file(tmp("s.exr"));
    let _ = std::fs::remove_file(&path);
}

#[test]
fn storeless_and_npy_and_errors() {
    let n = 9;
    let p = coeffs(n, 9);
    let npy = tmp("c.npy");
    npy_write(&npy, &p, [9, 9, 9]).unwrap();
    let (back, dims) = npy_read(&npy).unwrap();
    assert_eq!(dims, [9, 9, 9]);
    assert_eq!(back, p);
    let _ = std::fs::remove_file(&npy);
    let vol = Volume::new(&back, [9, 9, 9], 4).unwrap();
    let cam = Camera::new(&vol, &CameraSpec { width: 20, height: 20, eye: Some([30.0, 25.0, -20.0]),
                                              ..Default::default() }).unwrap();
    let mut s = Session::storeless(&vol, &cam, None).unwrap();
    s.brush(BrushOp::Set, [6.0, 6.0, 6.0], 3.0, 10.0).unwrap();
    let q = s.coeffs().to_vec();
    let qv = Volume::new(&q, [9, 9, 9], 4).unwrap();
    let exact = render(&qv, &cam, None).unwrap();
    let scale = max_of(exact.tau());
    assert!(max_abs_diff(s.image(0).unwrap().tau(), exact.tau()) <= 1e-9 * scale);
    // errors carry the library's message
    let e = Volume::new(&back, [9, 9, 9], 5).err().unwrap();
    assert!(e.message.contains("order"), "{}", e);
    let e = Store::open(&tmp("missing.scs"), 0).err().unwrap();
    assert!(e.message.contains("cannot open"), "{}", e);
    let mut bad = back.clone();
    bad[10] = f64::NAN;
    let e = Volume::new(&bad, [9, 9, 9], 4).err().unwrap();
    assert!(e.message.contains("NaN"), "{}", e);
    assert!(npy_read(&tmp("missing.npy")).is_err());
}

#[test]
fn dirty_rectangle_frames() {
    let n = 10;
    let p = coeffs(n, 11);
    let vol = Volume::new(&p, [n as i32; 3], 4).unwrap();
    let cam = Camera::new(&vol, &CameraSpec { width: 36, height: 30, dir: Some([1.0, 2.0, 3.0]),
                                              ..Default::default() }).unwrap();
    let mut s = Session::storeless(&vol, &cam, None).unwrap();
    let none = s.take_dirty(0);
    assert!(none.x0 >= none.x1);
    let a = s.add1(3, 3, 3, 40.0).unwrap();
    let b = s.add1(6, 7, 5, -30.0).unwrap();
    let d = s.take_dirty(0);
    assert_eq!((d.x0, d.y0, d.x1, d.y1),
               (a.x0.min(b.x0), a.y0.min(b.y0), a.x1.max(b.x1), a.y1.max(b.y1)));
    let disp = Display { sigma: 0.05, ..Default::default() };
    let (y, rgb) = s.display(0, d, &disp).unwrap();
    let (_, yall, rgball) = s.image(0).unwrap().display(&disp);
    let w = (d.x1 - d.x0) as usize;
    for r in 0..(d.y1 - d.y0) as usize {
        for c in 0..w {
            let x = (d.y0 as usize + r) * 36 + d.x0 as usize + c;
            assert_eq!(y[r * w + c], yall[x]);
            for k in 0..3 {
                assert_eq!(rgb[3 * (r * w + c) + k], rgball[3 * x + k]);
            }
        }
    }
    let outside = Rect { x0: 30, y0: 20, x1: 37, y1: 30 };
    assert!(s.display(0, outside, &disp).err().unwrap().message.contains("not inside"));
}

#[test]
fn shards_merge_and_manifest() {
    let p = coeffs(12, 21);
    let vol = Volume::new(&p, [12, 12, 12], 4).unwrap();
    let cam = Camera::axis(&vol, "+y", 24, 24).unwrap();
    let pages = PreprocessOptions { brick: 4, footprints: Footprints::Pages, ..Default::default() };
    let whole = tmp("whole.scs");
    preprocess(&vol, &cam, &whole, &pages).unwrap();
    let parts: Vec<std::path::PathBuf> = (1..=3).map(|k| tmp(&format!("part{k}of3.scp"))).collect();
    for (k, part) in parts.iter().enumerate() {
        let po = PreprocessOptions { shard: Some((k as i32 + 1, 3)), ..pages.clone() };
        preprocess(&vol, &cam, part, &po).unwrap();
    }
    let refs: Vec<&std::path::Path> = parts.iter().map(|p| p.as_path()).collect();
    let merged = tmp("merged.scs");
    merge(&refs, &merged, false).unwrap();
    assert_eq!(std::fs::read(&merged).unwrap(), std::fs::read(&whole).unwrap());
    let set = tmp("set.scm");
    merge(&refs, &set, true).unwrap();
    let a = Store::open(&set, 0).unwrap().render(&p, None).unwrap();
    let b = Store::open(&whole, 0).unwrap().render(&p, None).unwrap();
    assert!(a.tau().iter().zip(b.tau()).all(|(x, y)| x.to_bits() == y.to_bits()));
    let e = merge(&refs[..2], &tmp("short.scs"), false).unwrap_err();
    assert!(e.message.contains("missing"), "{}", e.message);
}
