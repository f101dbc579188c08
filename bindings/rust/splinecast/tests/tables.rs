//! Table stores and footprint tables through the Rust API: the kind and
//! error of a store's table, a session on it against the direct render
//! after edits (within the table's bound), an axis view's closed form, the
//! footprint query, and a storeless session's own table.
mod common;
use common::{max_abs_diff, max_of, tmp, values};
use splinecast::*;

#[test]
fn table_store_session_within_its_bound() {
    let n = 11;
    let p = values(n * n * n, 31);
    let vol = Volume::new(&p, [11, 11, 11], 4).unwrap();
    let spec = CameraSpec { width: 40, height: 36, dir: Some([1.0, 2.0, 3.0]), ..Default::default() };
    let cam = Camera::new(&vol, &spec).unwrap();
    let path = tmp("t.scs");
    preprocess(&vol, &cam, &path, &PreprocessOptions::default()).unwrap();
    let store = Store::open(&path, 0).unwrap();
    let t = store.table().expect("an orthographic view gets a table store");
    assert_eq!(t.kind, TABLE_GRID);
    assert!(t.nodes >= 1 && t.taps == 4 && t.max_error < 1e-6 * t.max_weight);
    assert_eq!(store.info().version, 2);
    // the store renders exactly (a direct render)
    let direct = render(&vol, &cam, None).unwrap();
    let stored = store.render(&p, None).unwrap();
    let scale = max_of(direct.tau());
    assert!(max_abs_diff(direct.tau(), stored.tau()) <= 1e-12 * scale);
    let mut s = Session::new(&store, &p, None).unwrap();
    assert_eq!(s.table(0).unwrap().map(|t| t.nodes), Some(t.nodes));
    s.brush(BrushOp::Add, [5.0, 5.0, 5.0], 2.5, 30.0).unwrap();
    s.edit(&[Edit::Add(4, 5, 6, 10.0), Edit::Set(0, 3, 10, 80.0)]).unwrap();
    let q = s.coeffs().to_vec();
    let moved: f64 = q.iter().zip(&p).map(|(a, b)| (a - b).abs()).sum();
    let full = store.render(&q, None).unwrap();
    let err = max_abs_diff(s.image(0).unwrap().tau(), full.tau());
    assert!(err <= 2.0 * t.max_error * moved + 1e-12 * scale, "{} vs {}", err, t.max_error);
    assert!(err <= 1e-9 * max_of(full.tau()));
    // the footprint query: table weights inside, exact ones on the shell
    assert!(!store.footprint(5, 5, 5).unwrap().is_empty());
    assert!(store.footprint(0, 0, 0).unwrap().iter().all(|e| e.qv == 0 && e.weight > 0.0));
    // a page store on request
    let pages = PreprocessOptions { footprints: Footprints::Pages, ..Default::default() };
    preprocess(&vol, &cam, &path, &pages).unwrap();
    assert!(Store::open(&path, 0).unwrap().table().is_none());
    let _ = std::fs::remove_file(&path);
}

#[test]
fn axis_views_and_storeless_tables() {
    let n = 10;
    let p = values(n * n * n, 33);
    let vol = Volume::new(&p, [10, 10, 10], 4).unwrap();
    let cam = Camera::axis(&vol, "+z", 30, 30).unwrap();
    let mut s = Session::storeless(&vol, &cam, None).unwrap();
    let t = s.table(0).unwrap().expect("an orthographic storeless view has a table");
    assert_eq!(t.kind, TABLE_AXIS); // rays along one axis: closed form, exact
    assert_eq!(t.max_error, 0.0);
    s.brush(BrushOp::Add, [5.0, 5.0, 5.0], 2.5, 30.0).unwrap();
    let q = s.coeffs().to_vec();
    let qv = Volume::new(&q, [10, 10, 10], 4).unwrap();
    let direct = render(&qv, &cam, None).unwrap();
    assert!(max_abs_diff(s.image(0).unwrap().tau(), direct.tau()) <= 1e-12 * max_of(direct.tau()));
    // a perspective view has none
    let spec = CameraSpec { width: 20, height: 20, eye: Some([-20.0, 5.0, 6.0]), ..Default::default() };
    let pcam = Camera::new(&vol, &spec).unwrap();
    let ps = Session::storeless(&vol, &pcam, None).unwrap();
    assert!(ps.table(0).unwrap().is_none());
    // the perspective store refuses a table, naming why
    let path = tmp("tp.scs");
    let po = PreprocessOptions { footprints: Footprints::Table, ..Default::default() };
    let e = preprocess(&vol, &pcam, &path, &po).unwrap_err();
    assert!(e.message.contains("orthographic"), "{}", e);
    assert!(!path.exists());
}
