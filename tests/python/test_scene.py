"""Scenes of several placed patches through the CLI: overlapping patches
sum, a rotated and scaled patch against the SciPy reference, the Embree
ray set-up equals the plain one, a 100-patch scene renders, errors name
the key."""
import json
import math
import os
import subprocess

import numpy as np
import OpenEXR
import pytest

import reference as ref

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")
CAM = ["--dir", "1,2,3", "--up", "0,1,0", "--center", "10,10,10", "--pixel-size", "0.4",
       "--size", "48x40"]


def run(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)


def tau_of(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return np.array(f.channels()["tau"].pixels, dtype=np.float64)


def have_scenes():
    r = run("render", "--scene", "/nonexistent.json", "--out", "/nonexistent.exr")
    return "built without scenes" not in r.stderr


pytestmark = pytest.mark.skipif(not have_scenes(), reason="built without scenes")


@pytest.fixture
def two(tmp_path):
    rng = np.random.default_rng(11)
    A = rng.uniform(0, 100, (14, 14, 14))
    B = rng.uniform(0, 100, (9, 7, 6))
    np.save(tmp_path / "a.npy", A)
    np.save(tmp_path / "b.npy", B)
    pl = {"scale": [1.5, 2, 1], "rotate_deg": [10, 30, -20], "translate": [6, 8, 9]}
    scene = {"patches": [{"coeffs": "a.npy"},
                         {"coeffs": "b.npy", "order": [4, 4, 3], "placement": pl}]}
    (tmp_path / "two.json").write_text(json.dumps(scene))
    return A, B, pl


def placement_matrix(pl):
    rx, ry, rz = [math.radians(a) for a in pl["rotate_deg"]]
    Rx = np.array([[1, 0, 0], [0, math.cos(rx), -math.sin(rx)], [0, math.sin(rx), math.cos(rx)]])
    Ry = np.array([[math.cos(ry), 0, math.sin(ry)], [0, 1, 0], [-math.sin(ry), 0, math.cos(ry)]])
    Rz = np.array([[math.cos(rz), -math.sin(rz), 0], [math.sin(rz), math.cos(rz), 0], [0, 0, 1]])
    A = Rz @ Ry @ Rx @ np.diag(pl["scale"])
    return np.hstack([A, np.array(pl["translate"])[:, None]])


def test_overlapping_patches_sum_and_reference(tmp_path, two):
    A, B, pl = two
    assert run("render", "--scene", tmp_path / "two.json", *CAM, "--out",
               tmp_path / "s.exr").returncode == 0
    M = placement_matrix(pl)
    flat = ",".join("%.17g" % x for x in M.ravel())
    assert run("render", "--coeffs", tmp_path / "a.npy", *CAM, "--out", tmp_path / "a.exr").returncode == 0
    r = run("render", "--coeffs", tmp_path / "b.npy", "--order", "4,4,3", "--placement", flat,
            *CAM, "--out", tmp_path / "b.exr")
    assert r.returncode == 0, r.stderr
    s, a, b = tau_of(tmp_path / "s.exr"), tau_of(tmp_path / "a.exr"), tau_of(tmp_path / "b.exr")
    np.testing.assert_allclose(s, a + b, rtol=1e-6, atol=1e-4)
    assert (b > 0).sum() > 50 and (a > 0).sum() > 50  # both patches are in view
    # the placed patch against the SciPy reference: tau along whole lines
    d = np.array([1, 2, 3], float) / math.sqrt(14)
    right = np.cross(d, [0, 1, 0])
    right /= np.linalg.norm(right)
    upv = np.cross(right, d)
    Ainv = np.linalg.inv(M[:, :3])
    lo, hi = ref.domain_box(B.shape, (4, 4, 3), "valid")
    checked = 0
    ys, xs = np.nonzero(b > 0)
    pick = np.linspace(0, len(ys) - 1, 6).astype(int)
    for row, col in [(0, 0)] + [(int(ys[k]), int(xs[k])) for k in pick]:
        p = (np.array([10, 10, 10.0]) + ((col + 0.5) - 24) * 0.4 * right - ((row + 0.5) - 20) * 0.4 * upv)
        p0, dp = Ainv @ (p - M[:, 3]), Ainv @ d
        ch = ref.clip(lo, hi, p0, dp)
        want = 0.0 if ch is None else float(np.sum(ref.weights_gauss(B.shape, (4, 4, 3), p0, dp, *ch) * B))
        assert b[row, col] == pytest.approx(want, rel=1e-6, abs=1e-4)
        checked += want > 0
    assert checked >= 5


def test_embree_equals_plain_and_shading(tmp_path, two):
    for setup in ["plain", "embree"]:
        r = run("render", "--scene", tmp_path / "two.json", *CAM, "--iso", "60", "--ray-setup",
                setup, "--out", tmp_path / ("%s.exr" % setup))
        if setup == "embree" and r.returncode == 2 and "without Embree" in r.stderr:
            pytest.skip("built without Embree")
        assert r.returncode == 0, r.stderr
    assert (tmp_path / "plain.exr").read_bytes() == (tmp_path / "embree.exr").read_bytes()


def test_hundred_patches(tmp_path):
    rng = np.random.default_rng(2)
    np.save(tmp_path / "p.npy", rng.uniform(0, 100, (6, 6, 6)))
    patches = [{"coeffs": "p.npy", "placement": {"scale": 0.5, "rotate_deg": [i * 7, i * 13, i * 3],
                                                 "translate": [(i % 10) * 2.0, (i // 10) * 2.0, i % 3]}}
               for i in range(100)]
    (tmp_path / "h.json").write_text(json.dumps({"patches": patches}))
    r = run("render", "--scene", tmp_path / "h.json", "--axis", "-z", "--size", "64x64", "--out",
            tmp_path / "h.exr")
    assert r.returncode == 0 and "100 patches" in r.stderr, r.stderr
    assert (tau_of(tmp_path / "h.exr") > 0).sum() > 500


@pytest.mark.parametrize("scene,why", [
    ({"patches": []}, "patches: expected a non-empty array"),
    ({"patches": [{"coeffs": "missing.npy"}]}, "patches[0].coeffs"),
    ({"patches": [{"coeffs": "p.npy", "order": 7}]}, "patches[0].order"),
    ({"patches": [{"coeffs": "p.npy", "placement": {"scale": [1, 2]}}]}, "patches[0].placement.scale"),
    ({"patches": [{"coeffs": "p.npy", "colour": 1}]}, "patches[0].colour: unknown key"),
    ({"patches": [{"coeffs": "p.npy", "placement": [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]}]},
     "patches[0]: volume: placement matrix is singular"),
])
def test_scene_file_errors(tmp_path, scene, why):
    np.save(tmp_path / "p.npy", np.ones((5, 5, 5)))
    (tmp_path / "bad.json").write_text(json.dumps(scene))
    r = run("render", "--scene", tmp_path / "bad.json", "--out", tmp_path / "x.exr")
    assert r.returncode == 2, r.stderr
    assert "bad.json" in r.stderr and why in r.stderr, r.stderr
    (tmp_path / "bad.json").write_text("{\"patches\": [")
    r = run("render", "--scene", tmp_path / "bad.json", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "invalid JSON" in r.stderr
