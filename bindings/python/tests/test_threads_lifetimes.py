"""Binding objects under several threads and past close(): a session used
from two threads runs their calls one after another (never a crash, never
a corrupt image); a store or scene read by one thread cannot be closed or
changed under it by another; a view of a session's coefficients keeps them
alive after the session and its store are closed."""
import gc
import threading

import numpy as np
import pytest

import splinecast as sc


def brush_from_threads(s, nthreads, n, seed):
    """nthreads threads each stamp n brushes; returns the exceptions."""
    errors = []
    start = threading.Barrier(nthreads)

    def work(t):
        rng = np.random.default_rng(seed + t)
        try:
            start.wait()
            for _ in range(n):
                c = rng.uniform(4, 18, 3)
                s.brush("add", tuple(c), 3.0, float(rng.uniform(-5, 5)))
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    ts = [threading.Thread(target=work, args=(t,)) for t in range(nthreads)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    return errors


def test_one_session_from_two_threads_is_serialised(tmp_path):
    """The adversarial case: 2 threads x 300 brushes on a 20^3 volume with a
    64x64 store.  The final image must equal a store render of the final
    coefficients (same weights: only summation order differs), and the
    coefficients must equal the 600 brushes applied serially in some
    order; addition commutes, so any order gives the same result up to
    rounding."""
    P = np.random.default_rng(2).uniform(0, 100, (20, 20, 20))
    vol = sc.Volume(P)
    cam = vol.camera(64, 64, dir=(1, 2, 3))
    sc.preprocess(vol, cam, tmp_path / "v.scs")
    with sc.Store(tmp_path / "v.scs") as st, sc.Session(st, P) as s:
        assert brush_from_threads(s, 2, 300, 10) == []
        final = s.coeffs.copy()
        inc = s.image().tau
        full = st.render(final).tau
        assert np.isfinite(inc).all()
        np.testing.assert_allclose(inc, full, rtol=1e-9, atol=1e-9 * np.abs(full).max())
    # the same 600 brushes serially (in one of the possible orders)
    with sc.Session.storeless(vol, cam) as ref:
        for t in range(2):
            rng = np.random.default_rng(10 + t)
            for _ in range(300):
                c = rng.uniform(4, 18, 3)
                ref.brush("add", tuple(c), 3.0, float(rng.uniform(-5, 5)))
        np.testing.assert_allclose(final, ref.coeffs, rtol=1e-12, atol=1e-9)


def test_mixed_calls_from_four_threads(tmp_path):
    """Edits, images, stats and coefficient views from 4 threads at once."""
    P = np.random.default_rng(3).uniform(0, 100, (16, 16, 16))
    vol = sc.Volume(P)
    cam = vol.camera(48, 48, dir=(1, 1, 2))
    sc.preprocess(vol, cam, tmp_path / "v.scs")
    errors = []
    with sc.Store(tmp_path / "v.scs") as st, sc.Session(st, P, iso=50) as s:
        def work(t):
            try:
                for k in range(150):
                    if t == 0:
                        s.add1(5 + k % 6, 6, 7, 0.5)
                    elif t == 1:
                        s.brush("sub", (9, 9, 9), 2.5, 0.3)
                    elif t == 2:
                        assert np.isfinite(s.image().tau).all()
                    else:
                        s.stats
                        assert s.coeffs.shape == (16, 16, 16)
            except Exception as e:  # noqa: BLE001
                errors.append(e)
        ts = [threading.Thread(target=work, args=(t,)) for t in range(4)]
        for t in ts:
            t.start()
        for t in ts:
            t.join()
        assert errors == []
        full = st.render(s.coeffs.copy()).tau
        np.testing.assert_allclose(s.image().tau, full, rtol=1e-9, atol=1e-9 * full.max())


def test_store_close_refused_while_another_thread_renders(tmp_path):
    P = np.random.default_rng(4).uniform(0, 100, (40, 40, 40))
    vol = sc.Volume(P)
    cam = vol.camera(384, 384, dir=(1, 2, 3))
    sc.preprocess(vol, cam, tmp_path / "v.scs")
    st = sc.Store(tmp_path / "v.scs")
    refused, after_close, done, started = [], [], threading.Event(), threading.Event()

    def render():
        try:
            for _ in range(30):
                started.set()
                st.render(P, threads=1)
        except sc.Error as e:  # closed between two renders: an error, not a crash
            after_close.append(str(e))
        done.set()

    t = threading.Thread(target=render)
    t.start()
    started.wait()
    while not done.is_set():
        try:
            st.close()
            break
        except sc.Error as e:
            refused.append(str(e))
    t.join()
    # a close that lands in a render is refused; one that lands between two
    # renders succeeds and the next render raises: never a crash
    assert refused or after_close
    assert all("in use by another thread" in m for m in refused)
    assert all("closed" in m for m in after_close)
    st.close()
    with pytest.raises(sc.Error, match="closed"):
        st.render(P)


def test_session_view_outlives_close():
    """The reported use after free: c = s.coeffs; s.close(); st.close();
    allocations; c.sum() must still read the session's coefficients."""
    P = np.random.default_rng(5).uniform(0, 100, (12, 12, 12))
    vol = sc.Volume(P)
    cam = vol.camera(32, 32, dir=(1, 2, 3))
    import tempfile, os
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "v.scs")
        sc.preprocess(vol, cam, path)
        st = sc.Store(path)
        s = sc.Session(st, P)
        s.add1(6, 6, 6, 1000.0)
        c = s.coeffs
        want = P.sum() + 1000.0
        s.close()
        st.close()  # allowed: the session is closed; its memory waits for c
        junk = [np.full((12, 12, 12), 7.0) for _ in range(200)]  # reuse freed memory, if any
        junk += [bytearray(12 ** 3 * 8) for _ in range(200)]
        gc.collect()
        assert c.sum() == pytest.approx(want, rel=1e-12)
        assert c[6, 6, 6] == pytest.approx(P[6, 6, 6] + 1000.0)
        with pytest.raises(sc.Error, match="closed"):
            s.add1(1, 1, 1, 1.0)
        with pytest.raises(sc.Error, match="closed"):
            s.coeffs
        with pytest.raises(sc.Error, match="closed"):
            st.render(P)
        del c, junk
        gc.collect()


def test_with_block_returns_usable_coefficients(tmp_path):
    P = np.random.default_rng(6).uniform(0, 100, (10, 10, 10))
    vol = sc.Volume(P)
    cam = vol.camera(16, 16)
    sc.preprocess(vol, cam, tmp_path / "v.scs")
    with sc.Store(tmp_path / "v.scs") as st, sc.Session(st, P) as s:
        s.brush("add", (6, 6, 6), 2.0, 10.0)
        kept = s.coeffs
    assert kept.shape == (10, 10, 10) and kept.sum() > P.sum()
    # storeless too
    with sc.Session.storeless(vol, cam) as s2:
        s2.add1(4, 4, 4, 3.0)
        k2 = s2.coeffs
    assert k2[4, 4, 4] == pytest.approx(P[4, 4, 4] + 3.0)


@pytest.mark.skipif(not sc.have_scenes, reason="built without scenes")
def test_scene_session_threads_and_lifetime(tmp_path):
    A = np.random.default_rng(8).uniform(0, 100, (10, 10, 10))
    B = np.random.default_rng(9).uniform(0, 100, (8, 8, 8))
    scene = sc.Scene([sc.Volume(A), sc.Volume(B, placement=[1, 0, 0, 9, 0, 1, 0, 0, 0, 0, 1, 0])])
    cam = scene.camera(48, 32, dir=(1, 2, 3))
    scene.preprocess(cam, tmp_path / "s.sss")
    st = sc.SceneStore(tmp_path / "s.sss")
    s = sc.SceneSession(st, scene)
    assert brush_from_threads(s, 2, 100, 20) == []
    full = st.render(scene).tau  # the scene's own (unchanged) coefficients
    c0, c1 = s.coeffs(0), s.coeffs(1)
    want0 = c0.copy()
    s.close()
    st.close()
    junk = [np.full(1000, 3.0) for _ in range(300)]
    assert np.array_equal(c0, want0) and c1.shape == (8, 8, 8)
    with pytest.raises(sc.Error, match="closed"):
        s.brush("add", (5, 5, 5), 2.0, 1.0)
    assert np.isfinite(full).all()
    del junk


@pytest.mark.skipif(not sc.have_scenes, reason="built without scenes")
def test_scene_add_refused_while_rendering():
    P = np.random.default_rng(10).uniform(0, 100, (40, 40, 40))
    scene = sc.Scene([sc.Volume(P)])
    cam = scene.camera(384, 384, dir=(1, 2, 3))
    extra = sc.Volume(np.ones((5, 5, 5)))
    refused, done = [], threading.Event()

    def render():
        for _ in range(10):
            scene.render(cam, threads=1)
        done.set()

    t = threading.Thread(target=render)
    t.start()
    added = 0
    while not done.is_set():
        try:
            scene.add(extra)
            added += 1
        except sc.Error as e:
            refused.append(str(e))
    t.join()
    assert refused and all("another thread" in m for m in refused)
    assert len(scene) == 1 + added


def test_objects_are_initialised_once(tmp_path):
    """A second __init__ would free memory another thread may be using."""
    P = np.random.default_rng(11).uniform(0, 100, (8, 8, 8))
    vol = sc.Volume(P)
    cam = vol.camera(8, 8)
    sc.preprocess(vol, cam, tmp_path / "v.scs")
    st = sc.Store(tmp_path / "v.scs")
    s = sc.Session(st, P)
    raws = [(vol._raw, (P, (4, 4, 4), 0)), (st._raw, (str(tmp_path / "v.scs"),)),
            (s._raw, (st._raw, P, None, 0, 1.0, False,
                      (50.0, False, True, False, (-1.0, 1.0, 2.0), 0.15, 0.7, 0.15, 32.0, False),
                      0))]
    for raw, args in raws:
        with pytest.raises(sc.Error, match="initialised once"):
            raw.__init__(*args)
    s.close()
    st.close()
