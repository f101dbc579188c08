"""Progress and cancel from Python: every long call takes a callable that
sees the fraction rise to 1; returning False cancels with status
CANCELLED and changes nothing; an exception raised in the callback is
raised in place of the library's error."""
import os

import numpy as np
import pytest

import splinecast as sc

CANCELLED = 6  # sc_status SC_CANCELLED


class Log:
    """Records fractions; cancels (False) or raises at the first >= at."""

    def __init__(self, at=2.0, exc=None):
        self.at, self.exc, self.seen = at, exc, []

    def __call__(self, f):
        self.seen.append(f)
        if f >= self.at and len(self.seen) and not getattr(self, "done", False):
            self.done = True
            if self.exc:
                raise self.exc
            return False
        return None

    def rose_to_one(self):
        return len(self.seen) >= 2 and self.seen == sorted(self.seen) and self.seen[-1] == 1.0


@pytest.fixture
def vol():
    P = np.random.default_rng(11).uniform(0, 100, (14, 13, 12))
    return sc.Volume(P)


def test_render_and_preprocess(tmp_path, vol):
    cam = vol.camera(40, 36, dir=(1, 2, 3))
    log = Log()
    img = sc.render(vol, cam, iso=50, progress=log)
    assert log.rose_to_one()
    np.testing.assert_array_equal(img.tau, sc.render(vol, cam, iso=50).tau)
    with pytest.raises(sc.Error, match="cancelled") as e:
        sc.render(vol, cam, progress=Log(0.0))
    assert e.value.status == CANCELLED
    with pytest.raises(ZeroDivisionError):
        sc.render(vol, cam, progress=Log(0.0, ZeroDivisionError("from the callback")))
    with pytest.raises(TypeError):
        sc.render(vol, cam, progress=3)
    path = tmp_path / "v.scs"
    log = Log()
    sc.preprocess(vol, cam, path, brick=4, editable=((2, 10), (2, 10), (2, 10)), progress=log,
                  footprints="pages")
    assert log.rose_to_one()
    before = path.read_bytes()
    with pytest.raises(sc.Error, match="base image"):  # cancelled in the base render
        sc.preprocess(vol, cam, path, brick=4, seed=3, editable=((2, 10), (2, 10), (2, 10)),
                      progress=Log(0.0), footprints="pages")
    # a table store reports too, and a cancel leaves nothing
    log = Log()
    sc.preprocess(vol, cam, tmp_path / "t.scs", progress=log)
    assert log.rose_to_one()
    with pytest.raises(sc.Error, match="cancelled"):
        sc.preprocess(vol, cam, tmp_path / "t2.scs", progress=Log(0.0))
    assert not (tmp_path / "t2.scs").exists()
    assert path.read_bytes() == before
    assert [n for n in os.listdir(tmp_path) if ".tmp" in n] == []
    with sc.Store(path) as st:
        log = Log()
        a = st.render(vol.coeffs, progress=log)
        assert log.rose_to_one()
        np.testing.assert_array_equal(a.tau, st.render(vol.coeffs).tau)
        with pytest.raises(sc.Error, match="cancelled"):
            st.render(vol.coeffs, progress=Log(0.0))
        np.testing.assert_array_equal(a.tau, st.render(vol.coeffs).tau)  # usable


def test_session_edits_cancel_whole(vol):
    cam = vol.camera(40, 36, dir=(1, 2, 3))
    twin = sc.Session.storeless(vol, cam, iso=50)
    log = Log()
    with sc.Session.storeless(vol, cam, iso=50, progress=log) as s:
        assert log.rose_to_one()  # the initial render
        before = s.image()
        tau, z, coeffs = before.tau.copy(), before.z.copy(), s.coeffs.copy()
        for at in (0.1, 0.7):  # footprints; shading
            s.set_progress(Log(at))
            with pytest.raises(sc.Error, match="nothing changed") as e:
                s.brush("add", (7, 6, 6), 3.5, 40)
            assert e.value.status == CANCELLED
            now = s.image()
            np.testing.assert_array_equal(now.tau, tau)
            np.testing.assert_array_equal(now.z, z)
            np.testing.assert_array_equal(s.coeffs, coeffs)
        s.set_progress(Log(0.0, KeyError("stop")))
        with pytest.raises(KeyError):
            s.add([[5, 5, 5], [6, 5, 5]], [10.0, -3.0])
        np.testing.assert_array_equal(s.coeffs, coeffs)
        log = Log()
        s.set_progress(log)
        s.brush("add", (7, 6, 6), 3.5, 40)
        assert log.rose_to_one()
        twin.brush("add", (7, 6, 6), 3.5, 40)
        np.testing.assert_array_equal(s.image().tau, twin.image().tau)
        np.testing.assert_array_equal(s.image().shade, twin.image().shade)
        s.set_progress(None)
        s.add1(5, 5, 5, 2.0)


def test_progress_cannot_reenter_its_session(vol):
    cam = vol.camera(24, 20, dir=(1, 2, 3))
    with sc.Session.storeless(vol, cam) as s:
        def poke(f):
            s.stats  # the session is busy with the edit that called back
        s.set_progress(poke)
        with pytest.raises(sc.Error, match="re-entrant"):
            s.brush("add", (7, 6, 6), 3.5, 40)
        s.set_progress(None)
        assert s.stats["edits"] == 0


@pytest.mark.skipif(not sc.have_scenes, reason="built without scenes")
def test_scenes(tmp_path):
    rng = np.random.default_rng(5)
    a = sc.Volume(rng.uniform(0, 100, (9, 9, 9)))
    b = sc.Volume(rng.uniform(0, 100, (8, 9, 7)), placement=[1, 0, 0, 4, 0, 1, 0, 1, 0, 0, 1, 0])
    scene = sc.Scene([a, b])
    cam = scene.camera(32, 28, dir=(1, 2, 3))
    log = Log()
    img = scene.render(cam, iso=50, progress=log)
    assert log.rose_to_one()
    with pytest.raises(sc.Error, match="cancelled"):
        scene.render(cam, progress=Log(0.0))
    path = tmp_path / "s.sss"
    log = Log()
    scene.preprocess(cam, path, brick=4, progress=log)
    assert log.rose_to_one()
    with sc.SceneStore(path) as st:
        log = Log()
        t = st.render(scene, progress=log)
        assert log.rose_to_one()
        np.testing.assert_array_equal(t.tau, st.render(scene).tau)
        with pytest.raises(sc.Error, match="cancelled"):
            st.render(scene, progress=Log(0.0))
        log = Log()
        with sc.SceneSession(st, scene, iso=50, progress=log) as s:
            assert log.rose_to_one()
            before, c0 = s.image(), s.coeffs(0).copy()
            tau, shade = before.tau.copy(), before.shade.copy()
            for at in (0.2, 0.8):
                s.set_progress(Log(at))
                with pytest.raises(sc.Error, match="cancelled"):
                    s.brush("add", (5, 5, 5), 4, 30)
                np.testing.assert_array_equal(s.image().tau, tau)
                np.testing.assert_array_equal(s.image().shade, shade)
                np.testing.assert_array_equal(s.coeffs(0), c0)
            log = Log()
            s.set_progress(log)
            s.brush("add", (5, 5, 5), 4, 30)
            assert log.rose_to_one()
    assert img.tau.shape == (28, 32)
