//! Scenes (the `scenes` feature): two overlapping patches sum, the Embree
//! set-up equals the plain one, one store over both with the global
//! numbering, sessions whose brushes reach both patches against direct
//! renders, errors naming the patch.
#![cfg(feature = "scenes")]
mod common;
use common::{max_abs_diff, max_of, tmp, values};
use splinecast::*;

const PL: [f64; 12] = [1.2, -0.4, 0.0, 4.0, 0.4, 1.2, 0.0, 3.0, 0.0, 0.0, 0.9, 5.0];

fn scene_of(a: &[f64], b: &[f64]) -> Scene {
    let va = Volume::new(a, [12, 11, 10], 4).unwrap();
    let vb = Volume::with(b, [8, 7, 6], [4, 4, 3], false, Some(PL)).unwrap();
    let mut s = Scene::new().unwrap();
    assert_eq!(s.add(&va).unwrap(), 0);
    assert_eq!(s.add(&vb).unwrap(), 1);
    s
}

#[test]
fn scene_render_store_and_session() {
    let a = values(12 * 11 * 10, 3);
    let b = values(8 * 7 * 6, 4);
    let scene = scene_of(&a, &b);
    assert_eq!(scene.len(), 2);
    let spec = CameraSpec { width: 40, height: 36, dir: Some([1.0, 2.0, 3.0]), ..Default::default() };
    let cam = scene.camera(&spec).unwrap();
    // a camera lives in its scene's context, which it keeps: it outlives
    // the scene it was made from
    let other = scene_of(&a, &b);
    let kept = other.camera(&spec).unwrap();
    drop(other);
    assert_eq!(kept.info().width, 40);
    let direct = scene.render(&cam, None, RaySetup::Plain).unwrap();
    assert_eq!(direct.tau(), scene.render(&kept, None, RaySetup::Plain).unwrap().tau());
    // the sum of the single-patch renders
    let va = Volume::new(&a, [12, 11, 10], 4).unwrap();
    let vb = Volume::with(&b, [8, 7, 6], [4, 4, 3], false, Some(PL)).unwrap();
    let (ra, rb) = (render(&va, &cam, None).unwrap(), render(&vb, &cam, None).unwrap());
    let sum: Vec<f64> = ra.tau().iter().zip(rb.tau()).map(|(x, y)| x + y).collect();
    assert!(max_abs_diff(direct.tau(), &sum) < 1e-9);
    assert!(rb.tau().iter().filter(|&&t| t > 0.0).count() > 50);
    if have_embree() {
        let e = scene.render(&cam, Some(60.0), RaySetup::Embree).unwrap();
        let p = scene.render(&cam, Some(60.0), RaySetup::Plain).unwrap();
        assert_eq!(e.tau(), p.tau());
        assert_eq!(e.z(), p.z());
    }
    let path = tmp("s.sss");
    let opts = PreprocessOptions { bits: 16, ..Default::default() };
    scene.preprocess(&cam, &path, &opts).unwrap();
    let store = SceneStore::open(&path, 0).unwrap();
    assert_eq!(store.numbering(), vec![0, 1320, 1320 + 336]);
    let st = store.render(&scene).unwrap();
    let m = max_of(direct.tau());
    assert!(max_abs_diff(st.tau(), direct.tau()) <= 1e-4 * m);
    {
        let mut s = SceneSession::new(&store, &scene, Some(60.0)).unwrap();
        s.edit(&[(0, Edit::Set(3, 3, 3, 250.0)), (1, Edit::Add(2, 2, 2, -40.0))]).unwrap();
        s.brush(BrushOp::Add, [7.0, 7.0, 7.0], 3.0, 80.0).unwrap();
        let e = s.edit(&[(0, Edit::Add(1, 1, 1, 1.0)), (1, Edit::Add(9, 0, 0, 1.0))]).unwrap_err();
        assert!(e.message.contains("patch 1: edit 1: coefficient (9, 0, 0)"), "{}", e.message);
        let (na, nb) = (s.coeffs(0).unwrap().to_vec(), s.coeffs(1).unwrap().to_vec());
        assert!(s.coeffs(2).is_none());
        assert_eq!(na[(3 * 11 + 3) * 10 + 3], 250.0);
        assert_eq!(na[(11 + 1) * 10 + 1], a[(11 + 1) * 10 + 1]); // the refused batch changed nothing
        assert!(na.iter().zip(&a).filter(|(x, y)| x != y).count() > 3);
        assert!(nb.iter().zip(&b).filter(|(x, y)| x != y).count() > 3); // the brush reached both
        let img = s.image().unwrap();
        let full = scene_of(&na, &nb).render(&cam, Some(60.0), RaySetup::Plain).unwrap();
        let mf = max_of(full.tau());
        assert!(max_abs_diff(img.tau(), full.tau()) <= 1e-4 * mf);
        assert!(img.z().iter().zip(full.z()).all(|(x, y)| x == y || (x - y).abs() < 1e-9));
        assert!(full.z().iter().filter(|z| z.is_finite()).count() > 100);
        assert_eq!(s.stats().edits, 2);
    }
    // storeless: interior footprints from each patch's footprint table, within
    // 1e-9 of the direct render
    let mut s = SceneSession::storeless(&scene, &cam, None).unwrap();
    s.edit(&[(1, Edit::Add(4, 3, 2, 30.0))]).unwrap();
    let mut b2 = b.clone();
    b2[(4 * 7 + 3) * 6 + 2] += 30.0;
    let full = scene_of(&a, &b2).render(&cam, None, RaySetup::Plain).unwrap();
    assert!(max_abs_diff(s.image().unwrap().tau(), full.tau()) <= 1e-9 * max_of(full.tau()));
    drop(store);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn scene_progress_and_cancel() {
    let a = values(12 * 11 * 10, 5);
    let b = values(8 * 7 * 6, 6);
    let scene = scene_of(&a, &b);
    let spec = CameraSpec { width: 32, height: 28, dir: Some([1.0, 2.0, 3.0]), ..Default::default() };
    let cam = scene.camera(&spec).unwrap();
    let rose = |seen: &[f64]| seen.len() >= 2 && seen.windows(2).all(|w| w[0] <= w[1])
        && *seen.last().unwrap() == 1.0;
    let mut seen = Vec::new();
    let img = scene
        .render_with_progress(&cam, &RenderOptions::default(), RaySetup::Plain, &mut |f| {
            seen.push(f);
            true
        })
        .unwrap();
    assert!(rose(&seen), "{seen:?}");
    assert_eq!(img.tau(), scene.render(&cam, None, RaySetup::Plain).unwrap().tau());
    let e = scene
        .render_with_progress(&cam, &RenderOptions::default(), RaySetup::Plain, &mut |_| false)
        .err()
        .unwrap();
    assert_eq!(e.status, CANCELLED);
    let path = tmp("progress.sss");
    let po = PreprocessOptions { brick: 4, ..Default::default() };
    let mut seen = Vec::new();
    scene
        .preprocess_with_progress(&cam, &path, &po, &mut |f| {
            seen.push(f);
            true
        })
        .unwrap();
    assert!(rose(&seen), "{seen:?}");
    let st = SceneStore::open(&path, 0).unwrap();
    let mut seen = Vec::new();
    let t = st
        .render_with_progress(&scene, &mut |f| {
            seen.push(f);
            true
        })
        .unwrap();
    assert!(rose(&seen), "{seen:?}");
    assert_eq!(t.tau(), st.render(&scene).unwrap().tau());
    assert_eq!(st.render_with_progress(&scene, &mut |_| false).err().unwrap().status, CANCELLED);
    // scene session edits: a cancel changes no patch
    let mut s = SceneSession::new(&st, &scene, Some(50.0)).unwrap();
    let (tau, c1) = (s.image().unwrap().tau().to_vec(), s.coeffs(1).unwrap().to_vec());
    s.set_progress(Some(Box::new(|f| f < 0.7)));
    assert_eq!(s.brush(BrushOp::Add, [6.0, 5.0, 6.0], 4.0, 30.0).err().unwrap().status, CANCELLED);
    assert_eq!(s.image().unwrap().tau(), &tau[..]);
    assert_eq!(s.coeffs(1).unwrap(), &c1[..]);
    s.set_progress(None);
    s.brush(BrushOp::Add, [6.0, 5.0, 6.0], 4.0, 30.0).unwrap();
    drop(s);
    drop(st);
    std::fs::remove_file(&path).ok();
}

/// A patch of 6^3 constant coefficients p (cubic: q = p[0] on its valid
/// domain [3, 6]^3) placed with its domain at world x in [x0, x0 + 3],
/// y, z in [0, 3].
fn slab(p: &[f64], x0: f64) -> Volume<'_> {
    let pl = [1.0, 0.0, 0.0, x0 - 3.0, 0.0, 1.0, 0.0, -3.0, 0.0, 0.0, 1.0, -3.0];
    Volume::with(p, [6, 6, 6], [4, 4, 4], false, Some(pl)).unwrap()
}

/// Edits setting every coefficient of a 6^3 patch to v.
fn set_every(patch: i32, v: f64) -> Vec<(i32, Edit)> {
    let mut edits = Vec::new();
    for i in 0..6 {
        for j in 0..6 {
            for k in 0..6 {
                edits.push((patch, Edit::Set(i, j, k, v)));
            }
        }
    }
    edits
}

#[test]
fn scene_in_colour_front_to_back() {
    // slab a (q = 2) then b (q = 8), touching at x = 3: through a first,
    // I = c_a (1 - E_a) + E_a c_b (1 - E_b), E = exp(-sigma q 3)
    let (two, eight, five) = (vec![2.0; 216], vec![8.0; 216], vec![5.0; 216]);
    let mut s = Scene::new().unwrap();
    s.add(&slab(&two, 0.0)).unwrap();
    s.add(&slab(&eight, 3.0)).unwrap();
    let tf = Transfer { q: vec![0.0, 10.0], rgb: vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], opacity: 1.0 };
    let o = ColorOptions { sigma: 0.1, tol: 1e-10, ..Default::default() };
    let (ea, eb) = ((-0.6f64).exp(), (-2.4f64).exp());
    let (ra, rb) = (0.8, 0.2); // the map's red at 2 and at 8
    for (dir, want) in [(1.0, ra * (1.0 - ea) + ea * rb * (1.0 - eb)),
                        (-1.0, rb * (1.0 - eb) + eb * ra * (1.0 - ea))] {
        let spec = CameraSpec { width: 9, height: 9, dir: Some([dir, 0.0, 0.0]), ..Default::default() };
        let cam = s.camera(&spec).unwrap();
        let (rgba, err) = s.render_color(&cam, &tf, &o, RaySetup::Plain).unwrap();
        let c = 4 * (4 * 9 + 4); // the centre pixel: its ray crosses both slabs
        assert!((rgba[c] - want).abs() < 1e-12, "{} vs {}", rgba[c], want);
        assert!((rgba[c + 3] - (1.0 - ea * eb)).abs() < 1e-13);
        assert!(err[4 * 9 + 4] < 1e-10);
    }
    // a third slab (q = 5) over x in [1.5, 4.5] overlaps both: q adds, four
    // zones along x of q = 2, 7, 13 (past the map's end: blue) and 8
    s.add(&slab(&five, 1.5)).unwrap();
    let spec = CameraSpec { width: 9, height: 9, dir: Some([1.0, 0.0, 0.0]), ..Default::default() };
    let cam = s.camera(&spec).unwrap();
    let (rgba, _) = s.render_color(&cam, &tf, &o, RaySetup::Plain).unwrap();
    let (mut red, mut t) = (0.0, 1.0);
    for q in [2.0f64, 7.0, 13.0, 8.0] {
        let e = (-0.1 * q * 1.5).exp();
        red += t * (1.0 - q.min(10.0) / 10.0) * (1.0 - e);
        t *= e;
    }
    let c = 4 * (4 * 9 + 4);
    assert!((rgba[c] - red).abs() < 1e-12, "{} vs {}", rgba[c], red);
    assert!((rgba[c + 3] - (1.0 - t)).abs() < 1e-13);
}

#[test]
fn scene_session_in_colour_follows_edits() {
    // the two slabs of scene_in_colour_front_to_back; setting every
    // coefficient of b to 4 makes its closed form c(4) (1 - exp(-sigma 4 3))
    let (two, eight, four) = (vec![2.0; 216], vec![8.0; 216], vec![4.0; 216]);
    let mut s = Scene::new().unwrap();
    s.add(&slab(&two, 0.0)).unwrap();
    s.add(&slab(&eight, 3.0)).unwrap();
    let tf = Transfer { q: vec![0.0, 10.0], rgb: vec![[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], opacity: 1.0 };
    let o = ColorOptions { sigma: 0.1, tol: 1e-10, ..Default::default() };
    let spec = CameraSpec { width: 9, height: 9, dir: Some([1.0, 0.0, 0.0]), ..Default::default() };
    let cam = s.camera(&spec).unwrap();
    let all = Rect { x0: 0, y0: 0, x1: 9, y1: 9 };
    let mut ses = SceneSession::storeless(&s, &cam, None).unwrap();
    assert!(ses.color(all).is_err()); // no colour yet
    ses.set_color(Some((&tf, &o))).unwrap();
    ses.edit(&set_every(1, 4.0)).unwrap();
    let (rgba, err) = ses.color(all).unwrap();
    let (ea, e4) = ((-0.6f64).exp(), (-1.2f64).exp());
    let want = 0.8 * (1.0 - ea) + ea * 0.6 * (1.0 - e4);
    let c = 4 * (4 * 9 + 4);
    assert!((rgba[c] - want).abs() < 1e-12, "{} vs {}", rgba[c], want);
    assert!((rgba[c + 3] - (1.0 - ea * e4)).abs() < 1e-13);
    let mut now = Scene::new().unwrap();
    now.add(&slab(&two, 0.0)).unwrap();
    now.add(&slab(&four, 3.0)).unwrap();
    let (full, full_err) = now.render_color(&cam, &tf, &o, RaySetup::Auto).unwrap();
    assert_eq!(rgba, full);
    assert_eq!(err, full_err);
    ses.set_color(None).unwrap();
    assert!(ses.color(all).is_err());
}

#[test]
fn scene_patch_colour_volumes() {
    // the slabs a (q = 2) then b (q = 8), each emitting its own constant
    // colour: I = c_a (1 - E_a) + E_a c_b (1 - E_b)
    let (two, eight) = (vec![2.0; 216], vec![8.0; 216]);
    let mut s = Scene::new().unwrap();
    s.add(&slab(&two, 0.0)).unwrap();
    s.add(&slab(&eight, 3.0)).unwrap();
    let (ca, cb) = ([0.9, 0.3, 0.1], [0.1, 0.5, 0.8]);
    for (p, c) in [(0, ca), (1, cb)] {
        let ch: Vec<Vec<f64>> = c.iter().map(|&v| vec![v; 216]).collect();
        s.set_patch_color(p, Some([&ch[0], &ch[1], &ch[2]])).unwrap();
    }
    assert!(s.patch_has_color(1) && !s.patch_has_color(2));
    let short = vec![1.0; 10];
    assert!(s.set_patch_color(0, Some([&short, &short, &short])).is_err());
    assert!(s.set_patch_color(5, None).is_err());
    let o = ColorOptions { sigma: 0.1, tol: 1e-10, ..Default::default() };
    let spec = CameraSpec { width: 9, height: 9, dir: Some([1.0, 0.0, 0.0]), ..Default::default() };
    let cam = s.camera(&spec).unwrap();
    let (rgba, _) = s.render_color_volumes(&cam, &o, RaySetup::Plain).unwrap();
    let (ea, eb) = ((-0.6f64).exp(), (-2.4f64).exp());
    let c = 4 * (4 * 9 + 4);
    for k in 0..3 {
        let want = ca[k] * (1.0 - ea) + ea * cb[k] * (1.0 - eb);
        assert!((rgba[c + k] - want).abs() < 1e-12, "{} vs {}", rgba[c + k], want);
    }
    // a patch without one is refused, naming it
    s.set_patch_color(1, None).unwrap();
    let e = s.render_color_volumes(&cam, &o, RaySetup::Plain).unwrap_err();
    assert!(e.message.contains("patch 1 has no colour volume"), "{}", e.message);
}

#[test]
fn scene_session_with_patch_colour_volumes() {
    // the slabs a (q = 2) then b (q = 8), each with its constant colour;
    // after every coefficient of b is set to 4 the session shows the
    // closed form c_a (1 - E_a) + E_a c_b (1 - exp(-sigma 4 3))
    let (two, eight) = (vec![2.0; 216], vec![8.0; 216]);
    let mut s = Scene::new().unwrap();
    s.add(&slab(&two, 0.0)).unwrap();
    s.add(&slab(&eight, 3.0)).unwrap();
    let (ca, cb) = ([0.9, 0.3, 0.1], [0.1, 0.5, 0.8]);
    let o = ColorOptions { sigma: 0.1, tol: 1e-10, ..Default::default() };
    let spec = CameraSpec { width: 9, height: 9, dir: Some([1.0, 0.0, 0.0]), ..Default::default() };
    let cam = s.camera(&spec).unwrap();
    {
        // patch 1 without a colour volume: refused, naming it
        let ch: Vec<Vec<f64>> = ca.iter().map(|&v| vec![v; 216]).collect();
        s.set_patch_color(0, Some([&ch[0], &ch[1], &ch[2]])).unwrap();
        let mut ses = SceneSession::storeless(&s, &cam, None).unwrap();
        let e = ses.set_patch_colors(&o).unwrap_err();
        assert!(e.message.contains("patch 1 has no colour volume"), "{}", e.message);
    }
    let ch: Vec<Vec<f64>> = cb.iter().map(|&v| vec![v; 216]).collect();
    s.set_patch_color(1, Some([&ch[0], &ch[1], &ch[2]])).unwrap();
    let mut ses = SceneSession::storeless(&s, &cam, None).unwrap();
    ses.set_patch_colors(&o).unwrap();
    ses.edit(&set_every(1, 4.0)).unwrap();
    let all = Rect { x0: 0, y0: 0, x1: 9, y1: 9 };
    let (rgba, _) = ses.color(all).unwrap();
    let (ea, e4) = ((-0.6f64).exp(), (-1.2f64).exp());
    let c = 4 * (4 * 9 + 4);
    for k in 0..3 {
        let want = ca[k] * (1.0 - ea) + ea * cb[k] * (1.0 - e4);
        assert!((rgba[c + k] - want).abs() < 1e-12, "{} vs {}", rgba[c + k], want);
    }
    assert!((rgba[c + 3] - (1.0 - ea * e4)).abs() < 1e-13);
}
