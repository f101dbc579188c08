//! The `Send`/`Sync` claims, checked: what is `Sync` is used from several
//! threads at once and gives exactly the serial results; a session, `Send`
//! only, is moved to another thread and used there (that it cannot be
//! shared is the `compile_fail` example in the crate docs).
mod common;
use common::{max_of, tmp, values};
use splinecast::*;

fn is_send<T: Send>() {}
fn is_sync<T: Sync>() {}

#[test]
fn marker_traits_are_as_documented() {
    is_send::<Volume<'static>>();
    is_sync::<Volume<'static>>();
    is_send::<Camera>();
    is_sync::<Camera>();
    is_send::<Image>();
    is_sync::<Image>();
    is_send::<Store>();
    is_sync::<Store>();
    is_send::<Session<'static>>();
}

#[test]
fn shared_volume_and_store_from_four_threads_match_serial() {
    let n = 16;
    let p = values(n * n * n, 11);
    let vol = Volume::new(&p, [16, 16, 16], 4).unwrap();
    let cam = Camera::axis(&vol, "+y", 48, 40).unwrap();
    let path = tmp("threads.scs");
    preprocess(&vol, &cam, &path, &Default::default()).unwrap();
    let store = Store::open(&path, 64 << 20).unwrap();
    let direct = render(&vol, &cam, Some(50.0)).unwrap().tau().to_vec();
    let stored = store.render(&p, None).unwrap().tau().to_vec();
    std::thread::scope(|t| {
        let hs: Vec<_> = (0..4)
            .map(|_| {
                t.spawn(|| {
                    let mut out = Vec::new();
                    for _ in 0..5 {
                        out.push((
                            render(&vol, &cam, Some(50.0)).unwrap().tau().to_vec(),
                            store.render(&p, None).unwrap().tau().to_vec(),
                        ));
                    }
                    out
                })
            })
            .collect();
        for h in hs {
            for (d, s) in h.join().unwrap() {
                assert!(d == direct, "concurrent direct render differs from the serial one");
                assert!(s == stored, "concurrent store render differs from the serial one");
            }
        }
    });
    drop(store);
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn sessions_on_one_store_in_threads_and_a_session_moved() {
    let n = 12;
    let p = values(n * n * n, 12);
    let vol = Volume::new(&p, [12, 12, 12], 4).unwrap();
    let cam = Camera::axis(&vol, "+z", 32, 32).unwrap();
    let path = tmp("threads2.scs");
    preprocess(&vol, &cam, &path, &Default::default()).unwrap();
    let store = Store::open(&path, 64 << 20).unwrap();
    let stroke = |s: &mut Session, k: usize| {
        for x in 0..40 {
            let c = 3.0 + ((k * 7 + x) % 9) as f64;
            s.brush(BrushOp::Add, [c, 6.0, 7.0], 2.0, 5.0).unwrap();
        }
    };
    // serial reference: each stroke on its own session
    let want: Vec<Vec<f64>> = (0..3)
        .map(|k| {
            let mut s = Session::new(&store, &p, None).unwrap();
            stroke(&mut s, k);
            s.image(0).unwrap().tau().to_vec()
        })
        .collect();
    std::thread::scope(|t| {
        let hs: Vec<_> = (0..3)
            .map(|k| {
                let store = &store;
                let p = &p;
                t.spawn(move || {
                    let mut s = Session::new(store, p, None).unwrap();
                    stroke(&mut s, k);
                    s.image(0).unwrap().tau().to_vec()
                })
            })
            .collect();
        for (k, h) in hs.into_iter().enumerate() {
            assert!(h.join().unwrap() == want[k], "session {} differs from its serial run", k);
        }
    });
    // Send: made here, used and dropped on another thread
    let mut s = Session::new(&store, &p, None).unwrap();
    s.add1(5, 5, 5, 1.0).unwrap();
    let tau = std::thread::scope(|t| {
        t.spawn(move || {
            stroke(&mut s, 0);
            s.add1(5, 5, 5, -1.0).unwrap();
            s.image(0).unwrap().tau().to_vec()
        })
        .join()
        .unwrap()
    });
    let scale = max_of(&want[0]);
    assert!(common::max_abs_diff(&tau, &want[0]) <= 1e-9 * scale);
    drop(store);
    std::fs::remove_file(&path).unwrap();
}
