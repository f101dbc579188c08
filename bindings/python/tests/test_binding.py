"""The Python binding: render against the SciPy reference, zero-copy
planes, stores under a budget, sessions with brushes and shading, symmetric
views, storeless sessions, errors, files shared with the CLI."""
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import splinecast as sc

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tests", "python"))
import reference as ref  # noqa: E402  (SciPy, independent of splinecast)
from compare import max_err  # noqa: E402


@pytest.fixture
def P():
    return np.random.default_rng(7).uniform(0, 100, (11, 10, 12))


def test_render_against_scipy(P):
    vol = sc.Volume(P)
    cam = vol.camera(24, 20, dir=(1, -2, 3))
    img = sc.render(vol, cam)
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
    for row, col in [(0, 0), (10, 12), (19, 23), (7, 5)]:
        o, d, smin = cam.ray(col, row)
        ch = ref.clip(lo, hi, o, d, smin)
        want = 0.0 if ch is None else float(np.sum(ref.weights_gauss(P.shape, (4, 4, 4), o, d, *ch) * P))
        assert img.tau[row, col] == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert img.alpha[row, col] == (0.0 if ch is None else 1.0)


def test_views_not_copies(P):
    vol = sc.Volume(P)
    assert np.shares_memory(vol.coeffs, P)  # float64 C-contiguous: borrowed
    img = sc.render(vol, vol.camera(8, 8))
    again = np.asarray(img._raw.plane("tau"))
    assert np.shares_memory(img.tau, again)  # planes are library memory
    img.tau[0, 0] = 123.0
    assert again[0, 0] == 123.0
    P2 = P.copy()
    vol2 = sc.Volume(P2)
    P2[:] = 0  # the volume sees the change: it borrows
    assert np.all(sc.render(vol2, vol2.camera(8, 8)).tau == 0)
    f32 = sc.Volume(P.astype(np.float32))  # converted once: a copy kept by the volume
    assert not np.shares_memory(f32.coeffs, P)


def test_errors_carry_the_message(P):
    bad = P.copy()
    bad[1, 2, 3] = np.nan
    with pytest.raises(sc.Error, match=r"\(1, 2, 3\) is NaN") as e:
        sc.Volume(bad)
    assert e.value.status == 1
    vol = sc.Volume(P.copy())
    vol.coeffs[1, 2, 3] = np.inf  # borrowed: checked again at render
    with pytest.raises(sc.Error, match=r"\(1, 2, 3\)"):
        sc.render(vol, vol.camera(8, 8))
    with pytest.raises(sc.Error, match="order"):
        sc.Volume(P, order=5)
    with pytest.raises(sc.Error, match="not a splinecast store"):
        open_bad = os.path.join(os.path.dirname(__file__), "test_binding.py")
        sc.Store(open_bad)
    with pytest.raises(ValueError):
        sc.Volume(P[0])


def test_store_session_brushes_shading(tmp_path, P):
    vol = sc.Volume(P)
    cam = vol.camera(40, 36, dir=(2, 1, -1))
    path = tmp_path / "s.scs"
    sc.preprocess(vol, cam, path, bits=8, brick=4, footprints="pages")
    with sc.Store(path, mem="64K") as st:
        info = st.info
        assert info["dims"] == (11, 10, 12) and info["entries"] > 0
        with sc.Session(st, P, iso=60) as s:
            s.brush("add", (7, 7, 7), 3, 40)
            s.brush("smooth", (6, 7, 8), 2.5, 0.5)
            before = s.coeffs.copy()
            dirty = s.add([[4, 4, 4], [5, 4, 4], [4, 4, 4]], [10.0, -3.0, 2.5])
            assert dirty[2] > dirty[0] and dirty[3] > dirty[1]
            s.set1(6, 6, 6, 99.0)
            inc = s.image()
            Q = s.coeffs.copy()
            assert Q[6, 6, 6] == 99.0 and Q[4, 4, 4] == pytest.approx(before[4, 4, 4] + 12.5)
            full = st.render(Q)
            scale = np.abs(full.tau).max()
            assert max_err(inc.tau, full.tau) <= 1e-9 * scale
            shaded = sc.render(sc.Volume(Q), st.camera(), iso=60)
            np.testing.assert_allclose(inc.z, shaded.z, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(inc.normal, shaded.normal, atol=1e-9)
            # an invalid batch changes nothing and names the element
            with pytest.raises(sc.Error, match="edit 1"):
                s.set([[1, 1, 1], [1, 1, 99]], [5.0, 5.0])
            assert np.array_equal(s.coeffs, Q)
        assert st.cache["peak_resident"] <= 64 * 1024
        # a store cannot be closed under an open session
        s2 = sc.Session(st, P)
        with pytest.raises(sc.Error, match="open session"):
            st.close()
        s2.close()
        st.close()


def test_symmetric_views_and_multiview_session(tmp_path):
    P = np.random.default_rng(9).uniform(0, 100, (9, 9, 9))
    vol = sc.Volume(P)
    sc.preprocess(vol, vol.camera(24, 24, axis="+z"), tmp_path / "z.scs", brick=4, bits=16)
    with sc.Store(tmp_path / "z.scs") as st:
        assert len(st.views()) == 96
        for ax in ["+x", "-x", "+y", "-y", "-z"]:
            a = st.render(P, view=ax).tau
            b = sc.render(vol, vol.camera(24, 24, axis=ax)).tau
            assert max_err(a, b) <= 1e-4 * np.abs(b).max()  # 16-bit weights
        with sc.Session(st, P) as s:
            assert s.add_view(st, "-x") == 1
            s.brush("add", (5, 5, 5), 2.5, 30)
            np.testing.assert_allclose(s.image(1).tau, st.render(s.coeffs, view="-x").tau,
                                       rtol=1e-9, atol=1e-9)
        with pytest.raises(sc.Error, match="signed permutation"):
            st.render(P, view="x,y,x")


def test_storeless_session(P):
    vol = sc.Volume(P)
    cam = vol.camera(20, 20, eye=(30, 25, -20))
    with sc.Session.storeless(vol, cam) as s:
        s.brush("set", (7, 7, 7), 3, 10)
        Q = s.coeffs.copy()
        exact = sc.render(sc.Volume(Q), cam).tau
        assert max_err(s.image().tau, exact) <= 1e-9 * np.abs(exact).max()


def test_files_shared_with_the_cli(tmp_path, P):
    cli = os.environ.get("SPLINECAST_CLI")
    np.save(tmp_path / "p.npy", P)
    vol = sc.Volume(np.load(tmp_path / "p.npy"))
    cam = vol.camera(16, 16, axis="-y")
    sc.preprocess(vol, cam, tmp_path / "b.scs")
    sc.render(vol, cam, iso=50).write_exr(tmp_path / "b.exr")
    import OpenEXR
    with OpenEXR.File(str(tmp_path / "b.exr"), separate_channels=True) as f:
        assert {"tau", "Y", "A", "Z", "N.X", "R"} <= set(f.channels())
    if not cli:
        pytest.skip("SPLINECAST_CLI is not set (CTest sets it): the CLI half is not run")
    # the CLI reads the binding's store, and renders what the binding's store does
    r = subprocess.run([cli, "render", "--store", tmp_path / "b.scs", "--coeffs",
                        tmp_path / "p.npy", "--out", tmp_path / "c.exr"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with OpenEXR.File(str(tmp_path / "c.exr"), separate_channels=True) as f:
        tau = np.array(f.channels()["tau"].pixels, dtype=np.float64)
    with sc.Store(tmp_path / "b.scs") as st:
        want = st.render(np.load(tmp_path / "p.npy")).tau
    assert max_err(tau, want) <= 1e-6 * np.abs(want).max()  # float32 channel


def test_gil_released_during_render():
    P = np.random.default_rng(3).uniform(0, 100, (60, 60, 60))
    vol = sc.Volume(P)
    cam = vol.camera(256, 256, dir=(1, 2, 3))
    ticks = [0]
    done = threading.Event()

    def spin():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0)

    t = threading.Thread(target=spin)
    t.start()
    while ticks[0] < 10:  # the spinner is running
        time.sleep(0.001)
    before = ticks[0]
    sc.render(vol, cam, threads=1)
    during = ticks[0] - before
    done.set()
    t.join()
    assert during > 100  # the other thread ran while the call held no GIL (no timing involved)


@pytest.mark.skipif(not sc.have_scenes, reason="built without scenes")
def test_scenes_store_and_session(tmp_path):
    rng = np.random.default_rng(5)
    A, B = rng.uniform(0, 100, (12, 11, 10)), rng.uniform(0, 100, (8, 7, 6))
    c, s = np.cos(0.4), np.sin(0.4)
    pl = [1.3 * c, -s, 0, 4, 1.3 * s, c, 0, 3, 0, 0, 0.9, 5]
    va, vb = sc.Volume(A), sc.Volume(B, order=(4, 4, 3), placement=pl)
    scene = sc.Scene([va, vb])
    assert len(scene) == 2 and scene.patch(1)["order"] == (4, 4, 3)
    cam = scene.camera(40, 36, dir=(1, 2, 3))
    # two overlapping patches: the sum of their single renders, either set-up
    want = sc.render(va, cam).tau + sc.render(vb, cam).tau
    for setup in ["plain"] + (["embree"] if sc.have_embree else []):
        np.testing.assert_allclose(scene.render(cam, ray_setup=setup).tau, want, rtol=1e-12,
                                   atol=1e-9)
    scene.preprocess(cam, tmp_path / "s.sss", bits=16)
    with sc.SceneStore(tmp_path / "s.sss") as st:
        assert st.numbering == [0, A.size, A.size + B.size]
        assert max_err(st.render(scene).tau, want) <= 1e-4 * want.max()
        with sc.SceneSession(st, scene, iso=60) as ses:
            with pytest.raises(sc.Error, match="in use"):
                st.close()
            ses.set([0, 1], [[3, 3, 3], [2, 2, 2]], [250.0, -40.0])
            ses.brush("add", (7, 7, 7), 3.0, 80.0)
            with pytest.raises(sc.Error, match="patch 1: edit 1: coefficient \\(9, 0, 0\\)"):
                ses.add([0, 1], [[1, 1, 1], [9, 0, 0]], [1.0, 1.0])
            a, b = ses.coeffs(0).copy(), ses.coeffs(1).copy()
            assert a.shape == A.shape and b.shape == B.shape
            assert a[3, 3, 3] == 250 and a[1, 1, 1] != A[1, 1, 1] + 1  # the refused batch changed nothing
            assert (a != A).sum() > 3 and (b != B).sum() > 3           # the brush reached both
            img = ses.image()
            now = sc.Scene([sc.Volume(a), sc.Volume(b, order=(4, 4, 3), placement=pl)])
            full = now.render(cam, iso=60)
            assert max_err(img.tau, full.tau) <= 1e-4 * full.tau.max()
            np.testing.assert_allclose(img.z, full.z, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(img.normal, full.normal, rtol=1e-9, atol=1e-9)
            assert np.isfinite(img.z).sum() > 100
    # storeless, exact (no footprint tables)
    with sc.SceneSession.storeless(scene, cam, table_nodes=-1) as ses:
        ses.add(1, [[4, 3, 2]], [30.0])
        b = B.copy()
        b[4, 3, 2] += 30
        full = sc.Scene([va, sc.Volume(b, order=(4, 4, 3), placement=pl)]).render(cam)
        np.testing.assert_allclose(ses.image().tau, full.tau, rtol=1e-12, atol=1e-9)
        assert ses.stats["patches"] == 2


def test_dirty_rectangle_frames(P):
    """take_dirty is the union since the last take; display(rect) equals the
    whole image's display inside it (with shading, window and colour)."""
    vol = sc.Volume(P)
    cam = vol.camera(48, 40, dir=(1, 2, 3))
    with sc.Session.storeless(vol, cam, iso=50) as s:
        assert s.take_dirty()[0] >= s.take_dirty()[2]  # nothing yet
        a = s.add([[3, 3, 3]], [40.0])
        b = s.add([[8, 9, 7]], [-30.0])
        d = s.take_dirty()
        assert d == (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))
        e = s.take_dirty()
        assert e[0] >= e[2]
        x0, y0, x1, y1 = d
        for kw in ({"sigma": 0.05}, {"sigma": 0.5, "window": (0.0, 20.0),
                                      "color": (1.0, 0.5, 0.2)}):
            Y, rgb = s.display(d, **kw)
            _, Yall, rgball = s.image().display(kw["sigma"], window=kw.get("window"),
                                                color=kw.get("color", (1, 1, 1)))
            assert Y.shape == (y1 - y0, x1 - x0) and rgb.shape == (y1 - y0, x1 - x0, 3)
            assert np.array_equal(Y, Yall[y0:y1, x0:x1])
            assert np.array_equal(rgb, rgball[y0:y1, x0:x1])
        with pytest.raises(sc.Error, match="not inside"):
            s.display((40, 30, 49, 40), sigma=1.0)


def test_undo_redo_exact_and_display_planes(P):
    """Undo returns the session to the same bits (planes and coefficients),
    redo to the bits after; a stroke (step) undoes whole; display_planes
    blended by its documented rule in numpy gives display()'s floats."""
    vol = sc.Volume(P)
    cam = vol.camera(30, 26, dir=(1, 2, 3))
    with sc.Session.storeless(vol, cam, iso=52) as s:
        with pytest.raises(sc.Error, match="no history"):
            s.undo()
        s.set_history("16M")
        assert s.history["undo"] == 0 and s.history["max_bytes"] == 16 << 20
        img0, c0 = s.image(), np.array(s.coeffs)
        with s.step():
            s.brush("add", (6, 6, 7), 2.5, 30)
            s.brush("sub", (7, 6, 6), 2.0, 10)
        s.add1(5, 5, 5, 12.0)
        img2, c2 = s.image(), np.array(s.coeffs)
        assert s.history == {"undo": 2, "redo": 0, "bytes": s.history["bytes"],
                             "max_bytes": 16 << 20}
        s.undo()
        r = s.undo()
        assert r[0] < r[2]
        img, c = s.image(), np.array(s.coeffs)
        for name in ("tau", "z", "normal", "shade"):
            assert np.array_equal(getattr(img, name), getattr(img0, name)), name
        assert np.array_equal(c, c0)
        with pytest.raises(sc.Error, match="nothing to undo"):
            s.undo()
        s.redo()
        s.redo()
        img = s.image()
        for name in ("tau", "z", "normal", "shade"):
            assert np.array_equal(getattr(img, name), getattr(img2, name)), name
        assert np.array_equal(np.array(s.coeffs), c2)
        # display planes: the documented blend, then float32, is display()'s
        rect, blend, color = (3, 2, 27, 25), 0.6, (1.0, 0.7, 0.4)
        Y, S = s.display_planes(rect, sigma=0.02)
        Yf, rgb = s.display(rect, sigma=0.02, blend=blend, color=color)
        assert np.array_equal(Y.astype(np.float32), Yf)
        lit = ~np.isnan(S)
        assert 0 < lit.sum() < lit.size
        for ch in range(3):
            v = np.where(lit, blend * color[ch] * np.nan_to_num(S) + (1 - blend) * Y,
                         (1 - blend) * Y)
            assert np.array_equal(np.clip(v, 0, 1).astype(np.float32), rgb[..., ch])
        s.set_history(0)
        with pytest.raises(sc.Error, match="no history"):
            s.redo()
