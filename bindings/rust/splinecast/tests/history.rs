//! Exact undo and redo through the Rust API: after undo the image planes
//! and the coefficients have the bits they had before the step, after redo
//! the bits after it; and the display's double planes blend to display().
mod common;
use common::values;
use splinecast::*;

fn planes(s: &Session) -> Vec<Vec<f64>> {
    let img = s.image(0).unwrap();
    vec![img.tau().to_vec(), img.z().to_vec(), img.normal().to_vec(), img.shade().to_vec(),
         s.coeffs().to_vec()]
}

fn same(a: &[Vec<f64>], b: &[Vec<f64>]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()))
}

#[test]
fn undo_and_redo_return_to_the_same_bits() {
    let n = 12;
    let p = values(n * n * n, 5);
    let vol = Volume::new(&p, [12, 12, 12], 4).unwrap();
    let spec = CameraSpec { width: 30, height: 28, dir: Some([1.0, 2.0, 3.0]), ..Default::default() };
    let cam = Camera::new(&vol, &spec).unwrap();
    let mut s = Session::storeless(&vol, &cam, Some(52.0)).unwrap();
    assert!(s.undo().is_err(), "no history yet");
    s.set_history(8 << 20).unwrap();
    let before = planes(&s);
    s.begin_step();
    s.brush(BrushOp::Add, [6.0, 6.0, 6.0], 2.5, 30.0).unwrap();
    s.brush(BrushOp::Smooth, [6.5, 6.0, 5.5], 2.0, 0.5).unwrap();
    s.end_step();
    let after = planes(&s);
    assert!(!same(&before, &after));
    assert_eq!(s.history().undo_steps, 1);
    let r = s.undo().unwrap();
    assert!(r.x0 < r.x1);
    assert!(same(&planes(&s), &before));
    assert!(s.undo().is_err(), "nothing more to undo");
    s.redo().unwrap();
    assert!(same(&planes(&s), &after));
    let h = s.history();
    assert_eq!((h.undo_steps, h.redo_steps, h.max_bytes), (1, 0, 8 << 20));

    let rect = Rect { x0: 2, y0: 3, x1: 27, y1: 25 };
    let (y, sh) = s.display_planes(0, rect, 0.02, None).unwrap();
    let d = Display { sigma: 0.02, blend: 0.55, color: [1.0, 0.5, 0.25], ..Display::default() };
    let (yf, rgb) = s.display(0, rect, &d).unwrap();
    let mut lit = 0;
    for i in 0..y.len() {
        assert_eq!(y[i] as f32, yf[i]);
        lit += !sh[i].is_nan() as usize;
        for c in 0..3 {
            let v = if sh[i].is_nan() { (1.0 - d.blend) * y[i] }
                    else { d.blend * d.color[c] * sh[i] + (1.0 - d.blend) * y[i] };
            assert_eq!(v.clamp(0.0, 1.0) as f32, rgb[3 * i + c]);
        }
    }
    assert!(lit > 0 && lit < y.len());
    // an image's planes are the session's
    let img = s.image(0).unwrap();
    let (y2, s2) = img.display_planes(rect, &d).unwrap();
    assert!(y.iter().zip(&y2).all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(sh.iter().zip(&s2).all(|(a, b)| a.to_bits() == b.to_bits()));
}

#[test]
fn colour_render_and_session() {
    // a constant slab against its closed form
    let slab = vec![2.0f64; 9 * 9 * 9];
    let vol = Volume::new(&slab, [9, 9, 9], 4).unwrap();
    let spec = CameraSpec { width: 8, height: 8, axis: Some("+z".into()), ..Default::default() };
    let cam = Camera::new(&vol, &spec).unwrap();
    let tf = Transfer { q: vec![0.0, 10.0], rgb: vec![[0.3, 0.6, 0.9]; 2], opacity: 1.0 };
    let o = ColorOptions { sigma: 0.1, ..Default::default() };
    let (rgba, _) = render_color(&vol, &cam, &tf, &o).unwrap();
    let t = (-0.1f64 * 2.0 * 6.0).exp();
    let px = &rgba[4 * (4 * 8 + 4)..4 * (4 * 8 + 4) + 4];
    assert!((px[1] - 0.6 * (1.0 - t)).abs() < 1e-12 && (px[3] - (1.0 - t)).abs() < 1e-12);
    assert!(Transfer::builtin("nosuch", 0.0, 1.0).is_none());
    // a colour volume of three constant channels on the slab: the same
    // closed form c (1 - T), channel by channel
    let data: Vec<Vec<f64>> = [0.3, 0.6, 0.9].iter().map(|&c| vec![c; 9 * 9 * 9]).collect();
    let chans: Vec<Volume> = data.iter().map(|d| Volume::new(d, [9, 9, 9], 4).unwrap()).collect();
    let (rgba, _) = render_color_volume(&vol, &cam, [&chans[0], &chans[1], &chans[2]], &o).unwrap();
    for (k, c) in [0.3, 0.6, 0.9].iter().enumerate() {
        assert!((rgba[4 * (4 * 8 + 4) + k] - c * (1.0 - t)).abs() < 1e-12);
    }
    let wrong = vec![0.5; 10 * 9 * 9];
    let other = Volume::new(&wrong, [10, 9, 9], 4).unwrap();
    assert!(render_color_volume(&vol, &cam, [&chans[0], &other, &chans[2]], &o).is_err());
    let vir = Transfer::builtin("viridis", 0.0, 100.0).unwrap();
    assert_eq!(vir.q.len(), 17);
    // a coloured session equals render_color after a brush (to rounding)
    let n = 12;
    let p = values(n * n * n, 9);
    let vol = Volume::new(&p, [12, 12, 12], 4).unwrap();
    let spec = CameraSpec { width: 20, height: 18, dir: Some([1.0, 2.0, 3.0]), ..Default::default() };
    let cam = Camera::new(&vol, &spec).unwrap();
    let mut s = Session::storeless(&vol, &cam, None).unwrap();
    let o = ColorOptions { sigma: 0.02, ..Default::default() };
    s.set_color(Some((&vir, &o))).unwrap();
    s.brush(BrushOp::Add, [6.0, 6.0, 6.0], 2.5, 30.0).unwrap();
    let (got, _) = s.color(0, Rect { x0: 0, y0: 0, x1: 20, y1: 18 }).unwrap();
    let now = s.coeffs().to_vec();
    let vol2 = Volume::new(&now, [12, 12, 12], 4).unwrap();
    let (want, _) = render_color(&vol2, &cam, &vir, &o).unwrap();
    assert!(got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-13));
    // with a colour volume (smooth, unequal channels): after a brush the
    // session equals render_color_volume of its coefficients; a volume off
    // the mesh is refused
    let cdata: Vec<Vec<f64>> = (0..3).map(|c| {
        (0..n * n * n).map(|x| 0.2 + 0.1 * c as f64 + 0.6 * ((x % n) as f64 / n as f64)).collect()
    }).collect();
    let cv: Vec<Volume> = cdata.iter().map(|d| Volume::new(d, [12, 12, 12], 4).unwrap()).collect();
    let mut s = Session::storeless(&vol, &cam, None).unwrap();
    assert!(s.set_color_volume([&cv[0], &other, &cv[2]], &o).is_err());
    s.set_color_volume([&cv[0], &cv[1], &cv[2]], &o).unwrap();
    s.brush(BrushOp::Sub, [5.0, 7.0, 6.0], 2.5, 20.0).unwrap();
    let (got, _) = s.color(0, Rect { x0: 0, y0: 0, x1: 20, y1: 18 }).unwrap();
    let now = s.coeffs().to_vec();
    let vol3 = Volume::new(&now, [12, 12, 12], 4).unwrap();
    let (want, _) = render_color_volume(&vol3, &cam, [&cv[0], &cv[1], &cv[2]], &o).unwrap();
    assert!(got.iter().zip(&want).all(|(a, b)| (a - b).abs() < 1e-13));
    let (first, _) = render_color_volume(&vol, &cam, [&cv[0], &cv[1], &cv[2]], &o).unwrap();
    assert!(got.iter().zip(&first).any(|(a, b)| (a - b).abs() > 1e-6));
}

