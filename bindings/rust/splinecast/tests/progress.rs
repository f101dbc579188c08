//! Progress and cancel through the safe API: each long call reports a
//! fraction that rises to 1; `false` cancels with CANCELLED and changes
//! nothing; a panic in the closure cancels the call and is resumed after
//! it, never unwinding through C.
mod common;
use common::{tmp, values};
use splinecast::*;
use std::sync::{Arc, Mutex};

fn rose_to_one(seen: &[f64]) -> bool {
    seen.len() >= 2 && seen.windows(2).all(|w| w[0] <= w[1]) && *seen.last().unwrap() == 1.0
}

#[test]
fn render_preprocess_and_store_render() {
    let p = values(14 * 13 * 12, 3);
    let vol = Volume::new(&p, [14, 13, 12], 4).unwrap();
    let cam = Camera::new(&vol, &CameraSpec { width: 40, height: 36, dir: Some([1.0, 2.0, 3.0]), ..Default::default() }).unwrap();
    let opts = RenderOptions { surface: Some(Surface::at(50.0)), ..Default::default() };
    let mut seen = Vec::new();
    let img = render_with_progress(&vol, &cam, &opts, &mut |f| {
        seen.push(f);
        true
    })
    .unwrap();
    assert!(rose_to_one(&seen), "{seen:?}");
    assert_eq!(img.tau(), render_with(&vol, &cam, &opts).unwrap().tau());
    let e = render_with_progress(&vol, &cam, &opts, &mut |_| false).err().unwrap();
    assert_eq!(e.status, CANCELLED);
    assert!(e.message.contains("cancelled"), "{}", e.message);

    let path = tmp("progress.scs");
    let po = PreprocessOptions { brick: 4, editable: Some(([2, 2, 2], [10, 10, 10])), ..Default::default() };
    let mut seen = Vec::new();
    preprocess_with_progress(&vol, &cam, &path, &po, &mut |f| {
        seen.push(f);
        true
    })
    .unwrap();
    assert!(rose_to_one(&seen), "{seen:?}");
    let before = std::fs::read(&path).unwrap();
    let po2 = PreprocessOptions { seed: 9, ..po.clone() };
    let e = preprocess_with_progress(&vol, &cam, &path, &po2, &mut |_| false).err().unwrap();
    assert_eq!(e.status, CANCELLED);
    assert_eq!(std::fs::read(&path).unwrap(), before);

    let store = Store::open(&path, 0).unwrap();
    let mut seen = Vec::new();
    let a = store
        .render_with_progress(&p, None, &mut |f| {
            seen.push(f);
            true
        })
        .unwrap();
    assert!(rose_to_one(&seen), "{seen:?}");
    assert_eq!(a.tau(), store.render(&p, None).unwrap().tau());
    let e = store.render_with_progress(&p, None, &mut |_| false).err().unwrap();
    assert_eq!(e.status, CANCELLED);
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        store.render_with_progress(&p, None, &mut |_| panic!("from the callback"))
    }));
    assert!(r.is_err());
    assert_eq!(a.tau(), store.render(&p, None).unwrap().tau()); // still usable
    drop(store);
    std::fs::remove_file(&path).ok();
}

#[test]
fn session_edits_cancel_whole() {
    let p = values(14 * 13 * 12, 4);
    let vol = Volume::new(&p, [14, 13, 12], 4).unwrap();
    let cam = Camera::new(&vol, &CameraSpec { width: 40, height: 36, dir: Some([1.0, 2.0, 3.0]), ..Default::default() }).unwrap();
    let mut seen = Vec::new();
    let mut s = Session::storeless_with_progress(&vol, &cam, Some(Surface::at(50.0)), &mut |f| {
        seen.push(f);
        true
    })
    .unwrap();
    assert!(rose_to_one(&seen), "{seen:?}");
    let mut twin = Session::storeless(&vol, &cam, Some(50.0)).unwrap();
    let (tau, shade, coeffs) = {
        let i = s.image(0).unwrap();
        (i.tau().to_vec(), i.shade().to_vec(), s.coeffs().to_vec())
    };
    for at in [0.1, 0.7] {
        // footprints, then shading
        let mut fired = false;
        s.set_progress(Some(Box::new(move |f| {
            if f >= at && !fired {
                fired = true;
                return false;
            }
            true
        })));
        let e = s.brush(BrushOp::Add, [7.0, 6.0, 6.0], 3.5, 40.0).err().unwrap();
        assert_eq!(e.status, CANCELLED);
        assert!(e.message.contains("nothing changed"), "{}", e.message);
        let i = s.image(0).unwrap();
        assert_eq!(i.tau(), &tau[..]);
        assert_eq!(i.shade(), &shade[..]);
        assert_eq!(s.coeffs(), &coeffs[..]);
    }
    s.set_progress(Some(Box::new(|_| panic!("stop"))));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        s.add1(5, 5, 5, 10.0)
    }));
    assert!(r.is_err());
    assert_eq!(s.coeffs(), &coeffs[..]);
    let log = Arc::new(Mutex::new(Vec::new()));
    let l2 = log.clone();
    s.set_progress(Some(Box::new(move |f| {
        l2.lock().unwrap().push(f);
        true
    })));
    s.brush(BrushOp::Add, [7.0, 6.0, 6.0], 3.5, 40.0).unwrap();
    assert!(rose_to_one(&log.lock().unwrap()));
    twin.brush(BrushOp::Add, [7.0, 6.0, 6.0], 3.5, 40.0).unwrap();
    assert_eq!(s.image(0).unwrap().tau(), twin.image(0).unwrap().tau());
    assert_eq!(s.image(0).unwrap().shade(), twin.image(0).unwrap().shade());
    s.set_progress(None);
    s.add1(5, 5, 5, 2.0).unwrap();
}
