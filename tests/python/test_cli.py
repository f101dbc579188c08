"""The CLI end to end; EXR files read back with the OpenEXR package."""
import os
import subprocess

import numpy as np
import OpenEXR
import pytest

import reference as ref
from splinecast_ctypes import Volume

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")


def run(*args, cwd=None):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd)


def channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {k: np.array(v.pixels) for k, v in f.channels().items()}


@pytest.fixture
def coeffs(tmp_path):
    rng = np.random.default_rng(5)
    P = (100 * rng.random((9, 8, 10))).astype(">f4")  # big-endian float32
    path = tmp_path / "c.npy"
    np.save(path, P)
    return path, P.astype(np.float64)


def test_render_exr_channels_and_values(tmp_path, coeffs):
    path, P = coeffs
    out = tmp_path / "o.exr"
    r = run("render", "--coeffs", path, "--dir", "-1,0.5,2", "--size", "24x16", "--out", out,
            "--png", tmp_path / "o.png", "--threads", "2")
    assert r.returncode == 0, r.stderr
    ch = channels(out)
    assert set(ch) == {"tau", "Y", "A"}
    assert ch["tau"].shape == (16, 24)
    vol = Volume(P)
    cam = vol.camera(width=24, height=16, dir=(-1, 0.5, 2))
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
    for row, col in [(0, 0), (8, 12), (15, 23), (5, 7), (3, 20), (12, 2)]:
        o, d, smin = vol.pixel_ray(cam, col, row)  # the ray only; its integral is SciPy's
        chord = ref.clip(lo, hi, np.array(o), np.array(d), smin)
        want = 0.0 if chord is None else float(
            np.sum(ref.weights_gauss(P.shape, (4, 4, 4), np.array(o), np.array(d), *chord) * P))
        assert ch["tau"][row, col] == pytest.approx(want, rel=1e-6, abs=1e-6)  # FLOAT channel
        assert ch["A"][row, col] == (1.0 if chord is not None else 0.0)
    assert (tmp_path / "o.png").stat().st_size > 100  # its bytes: test_display.py
    vol.close()


def test_render_shaded_channels(tmp_path, coeffs):
    path, P = coeffs
    out = tmp_path / "s.exr"
    r = run("render", "--coeffs", path, "--axis", "-y", "--size", "20x20", "--iso", "50",
            "--out", out)
    assert r.returncode == 0, r.stderr
    ch = channels(out)
    assert {"tau", "Y", "A", "Z", "N.X", "N.Y", "N.Z", "R", "G", "B"} <= set(ch)
    hit = np.isfinite(ch["Z"])
    assert hit.any()
    nn = np.sqrt(ch["N.X"] ** 2 + ch["N.Y"] ** 2 + ch["N.Z"] ** 2)
    assert np.allclose(nn[hit], 1, atol=1e-5) and np.all(nn[~hit] == 0)
    # facing the viewer: rays travel along -y, so N.Y >= 0
    assert np.all(ch["N.Y"][hit] >= -1e-6)


def test_perspective_render(tmp_path, coeffs):
    path, P = coeffs
    r = run("render", "--coeffs", path, "--eye", "20,15,-10", "--fovy", "45", "--size", "8x8",
            "--out", tmp_path / "p.exr")
    assert r.returncode == 0, r.stderr
    # every pixel's tau against SciPy on the perspective ray (docs/math.md:
    # through the pixel centre on the image plane at distance 1, fovy tall)
    ch = channels(tmp_path / "p.exr")
    eye, target = np.array([20.0, 15, -10]), None
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
    target = (lo + hi) / 2
    d = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(d, [0, 1, 0])
    right /= np.linalg.norm(right)
    up = np.cross(right, d)
    t = np.tan(np.radians(45) / 2)
    for row in range(8):
        for col in range(8):
            x, y = ((col + 0.5) / 8 - 0.5) * 2 * t, (0.5 - (row + 0.5) / 8) * 2 * t
            ray = d + x * right + y * up
            ray /= np.linalg.norm(ray)
            chord = ref.clip(lo, hi, eye, ray, 0.0)
            want = 0.0 if chord is None else float(
                np.sum(ref.weights_gauss(P.shape, (4, 4, 4), eye, ray, *chord) * P))
            assert ch["tau"][row, col] == pytest.approx(want, rel=1e-5, abs=1e-5), (row, col)
            assert ch["A"][row, col] == (chord is not None)


@pytest.mark.parametrize("content,needle", [
    (b"garbage", "not a .npy file"),
    (None, "is not 3-D"),
])
def test_bad_npy_exit_2(tmp_path, content, needle):
    path = tmp_path / "bad.npy"
    if content is None:
        np.save(path, np.zeros((12, 3)))
    else:
        path.write_bytes(content)
    r = run("render", "--coeffs", path, "--out", tmp_path / "x.exr")
    assert r.returncode == 2
    assert str(path) in r.stderr and needle in r.stderr
    assert not (tmp_path / "x.exr").exists()


def test_bad_flags(tmp_path, coeffs):
    path, _ = coeffs
    assert run("render", "--coeffs", path, "--axis", "+q", "--out", "x.exr").returncode == 2
    r = run("render", "--coeffs", path, "--order", "5", "--out", "x.exr")
    assert r.returncode == 2 and "1..4" in r.stderr
    r = run("render", "--coeffs", path, "--order", "4,4,11", "--out", "x.exr")
    assert r.returncode == 2
    r = run("render", "--coeffs", path, "--size", "0x4", "--out", "x.exr")
    assert r.returncode == 2
    r = run("render", "--coeffs", tmp_path / "missing.npy", "--out", "x.exr")
    assert r.returncode == 2 and "missing.npy" in r.stderr


def test_help_lists_flags():
    r = run("--help")
    assert r.returncode == 0 and "render" in r.stdout and "demo" in r.stdout
    r = run("render", "--help")
    for flag in ["--coeffs", "--order", "--domain", "--axis", "--dir", "--eye", "--target",
                 "--fovy", "--up", "--size", "--pixel-size", "--iso", "--out", "--png"]:
        assert flag in r.stdout


def test_demo(tmp_path):
    r = run("demo", "--out-dir", tmp_path / "d", "--size", "64x64", "--mesh", "40")
    assert r.returncode == 0, r.stderr
    for name in ["transparent.exr", "transparent.png", "shaded.exr", "shaded.png"]:
        assert (tmp_path / "d" / name).exists()
    ch = channels(tmp_path / "d" / "shaded.exr")
    assert np.isfinite(ch["Z"]).any()
