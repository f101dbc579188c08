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
from compare import max_err  # noqa: E402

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
    outs = {}
    for setup in ("plain", "embree"):
        r = run("render", "--scene", tmp_path / "h.json", "--axis", "-z", "--size", "64x64",
                "--ray-setup", setup, "--out", tmp_path / f"h-{setup}.exr")
        if setup == "embree" and r.returncode == 2 and "without Embree" in r.stderr:
            continue  # a build without Embree: plain only
        assert r.returncode == 0 and "100 patches" in r.stderr, r.stderr
        outs[setup] = (tmp_path / f"h-{setup}.exr").read_bytes()
    if "embree" in outs:
        assert outs["plain"] == outs["embree"]  # bit-identical ray set-ups
    # tau adds over patches (the paper's Observation 2): the scene equals the
    # sum of its patches rendered one at a time, on the same camera
    whole = tau_of(tmp_path / "h-plain.exr")
    total = np.zeros_like(whole)
    cam = ["--axis", "-z", "--size", "64x64"]
    for i in range(0, 100, 10):  # ten patches a file: the same framing needs the same box
        one = {"patches": [patches[j] if j // 10 == i // 10 else
                           dict(patches[j], coeffs="zero.npy") for j in range(100)]}
        (tmp_path / "one.json").write_text(json.dumps(one))
        np.save(tmp_path / "zero.npy", np.zeros((6, 6, 6)))
        r = run("render", "--scene", tmp_path / "one.json", *cam, "--out", tmp_path / "one.exr")
        assert r.returncode == 0, r.stderr
        total += tau_of(tmp_path / "one.exr")
    assert (whole > 0).mean() > 0.2
    assert max_err(total, whole) <= 1e-5 * whole.max()  # float32 EXR channels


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


# ---------------------------------------------------------------------------
# Scene stores and scene sessions
# ---------------------------------------------------------------------------

SCAM = ["--dir", "1,2,3", "--up", "0,1,0", "--center", "10,10,10", "--pixel-size", "0.4",
        "--size", "48x40"]


def channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {k: np.array(v.pixels, dtype=np.float64) for k, v in f.channels().items()}


def brush_world(P, order, M, c, r, amount):
    """The documented add brush in world space: coefficient (i,j,k) sits at
    M (i + o/2, j + o/2, k + o/2)."""
    idx = np.meshgrid(*[np.arange(n) + o / 2 for n, o in zip(P.shape, order)], indexing="ij")
    p = np.stack(idx, -1) @ M[:, :3].T + M[:, 3]
    d2 = ((p - np.asarray(c, float)) ** 2).sum(-1)
    f = np.where(d2 < r * r, (1 - d2 / (r * r)) ** 2, 0.0)
    return P + amount * f


def write_scene(tmp_path, name, arrays, pl):
    for i, a in enumerate(arrays):
        np.save(tmp_path / ("%s%d.npy" % (name, i)), a)
    scene = {"patches": [{"coeffs": "%s0.npy" % name},
                         {"coeffs": "%s1.npy" % name, "order": [4, 4, 3], "placement": pl}]}
    (tmp_path / ("%s.json" % name)).write_text(json.dumps(scene))
    return tmp_path / ("%s.json" % name)


def test_scene_store_header_and_render(tmp_path, two):
    A, B, pl = two
    store = tmp_path / "two.sss"
    r = run("preprocess", "--scene", tmp_path / "two.json", *SCAM, "--bits", "16", "-o", store)
    assert r.returncode == 0 and "2 patches, 3122 coefficients" in r.stdout, r.stdout + r.stderr
    raw = store.read_bytes()
    # the header as docs/store-format.md describes it, decoded here
    assert raw[:8] == b"SPLCSCNS"
    assert int.from_bytes(raw[16:20], "little") == 2
    assert int.from_bytes(raw[24:32], "little") == A.size + B.size
    assert int.from_bytes(raw[32:40], "little") == len(raw)
    for p, (arr, first) in enumerate([(A, 0), (B, A.size)]):
        e = raw[64 + 48 * p: 64 + 48 * (p + 1)]
        assert int.from_bytes(e[0:8], "little") == first
        assert int.from_bytes(e[8:16], "little") == arr.size
        assert [int.from_bytes(e[16 + 4 * a: 20 + 4 * a], "little") for a in range(3)] == list(arr.shape)
        off = int.from_bytes(e[32:40], "little")
        assert off % 4096 == 0 and raw[off:off + 8] == b"SPLCSTOR"
    r = run("info", store)
    assert r.returncode == 0 and "2 patches, 3122 coefficients" in r.stdout, r.stderr
    assert "patch 1: global coefficients 2744..3121" in r.stdout and "mesh         9 x 7 x 6" in r.stdout
    assert run("render", "--scene", tmp_path / "two.json", "--store", store, "--out",
               tmp_path / "st.exr").returncode == 0
    assert run("render", "--scene", tmp_path / "two.json", *SCAM, "--out",
               tmp_path / "d.exr").returncode == 0
    st, d = tau_of(tmp_path / "st.exr"), tau_of(tmp_path / "d.exr")
    assert (d > 0).sum() > 500
    # 16-bit weights: within 1e-4 of the exact sum over both patches
    assert max_err(st, d) <= 1e-4 * d.max()


def test_scene_sessions_match_direct_renders(tmp_path, two):
    A, B, pl = two
    M = placement_matrix(pl)
    store = tmp_path / "two.sss"
    assert run("preprocess", "--scene", tmp_path / "two.json", *SCAM, "--bits", "16", "-o",
               store).returncode == 0
    # a brush where the patches overlap, and edits of each patch
    cw = M[:, :3] @ np.array([2.5, 2.0, 1.5]) + M[:, 3]
    script = tmp_path / "e.txt"
    script.write_text("set 3 4 5 250\npatch 1\nadd 2 1 3 -40\nbrush add %.17g %.17g %.17g 3 80\n"
                      "frame f\n" % tuple(cw))
    wantA, wantB = A.copy(), B.copy()
    wantA[3, 4, 5] = 250
    wantB[2, 1, 3] -= 40
    wantA = brush_world(wantA, (4, 4, 4), np.hstack([np.eye(3), np.zeros((3, 1))]), cw, 3, 80)
    wantB = brush_world(wantB, (4, 4, 3), M, cw, 3, 80)
    assert (wantA != A).sum() > 5 and (wantB != B).sum() > 5  # the brush reaches both
    for kind, extra in [("storeless", SCAM), ("store", ["--store", store])]:
        out = tmp_path / kind
        r = run("sculpt", "--scene", tmp_path / "two.json", *extra, "--edits", script, "--frames",
                out, "--iso", "60", "--out-coeffs", out / "c.npy")
        assert r.returncode == 0, r.stderr
        c = np.load(out / "c.npy")
        np.testing.assert_allclose(c[:A.size].reshape(A.shape), wantA, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(c[A.size:].reshape(B.shape), wantB, rtol=1e-13, atol=1e-12)
        # the final frame against a direct render of the final coefficients
        after = write_scene(out, "after", [c[:A.size].reshape(A.shape),
                                           c[A.size:].reshape(B.shape)], pl)
        assert run("render", "--scene", after, *SCAM, "--iso", "60", "--out",
                   out / "d.exr").returncode == 0
        f, d = channels(out / "f.exr"), channels(out / "d.exr")
        tol = 1e-9 if kind == "storeless" else 1e-4
        assert max_err(f["tau"], d["tau"]) <= tol * d["tau"].max(), kind
        # shading: the nearest hit over patches, with that patch's normal
        assert np.isfinite(d["Z"]).sum() > 100
        for ch in ["Z", "N.X", "N.Y", "N.Z"]:
            np.testing.assert_allclose(f[ch], d[ch], rtol=1e-6, atol=1e-6)


def test_hundred_patch_scene_sculpts(tmp_path):
    rng = np.random.default_rng(3)
    np.save(tmp_path / "p.npy", rng.uniform(0, 100, (6, 6, 6)))
    patches = [{"coeffs": "p.npy", "placement": {"scale": 0.5, "rotate_deg": [i * 7, i * 13, i * 3],
                                                 "translate": [(i % 10) * 2.0, (i // 10) * 2.0, i % 3]}}
               for i in range(100)]
    (tmp_path / "h.json").write_text(json.dumps({"patches": patches}))
    view = ["--axis", "-z", "--size", "40x40"]
    assert run("preprocess", "--scene", tmp_path / "h.json", *view, "--bits", "16", "-o",
               tmp_path / "h.sss").returncode == 0
    (tmp_path / "e.txt").write_text("brush add 9 9 1 4 50\npatch 57\nset 1 2 3 0\nframe f\n")
    r = run("sculpt", "--scene", tmp_path / "h.json", "--store", tmp_path / "h.sss", "--edits",
            tmp_path / "e.txt", "--frames", tmp_path, "--out-coeffs", tmp_path / "c.npy")
    assert r.returncode == 0 and "100 patches" in r.stderr, r.stderr
    c = np.load(tmp_path / "c.npy").reshape(100, 6, 6, 6)
    touched = [p for p in range(100) if (c[p] != np.load(tmp_path / "p.npy")).any()]
    assert len(touched) > 5 and 57 in touched and c[57, 1, 2, 3] == 0
    for p in range(100):
        np.save(tmp_path / ("q%d.npy" % p), c[p])
        patches[p]["coeffs"] = "q%d.npy" % p
    (tmp_path / "after.json").write_text(json.dumps({"patches": patches}))
    assert run("render", "--scene", tmp_path / "after.json", *view, "--out",
               tmp_path / "d.exr").returncode == 0
    f, d = tau_of(tmp_path / "f.exr"), tau_of(tmp_path / "d.exr")
    assert max_err(f, d) <= 1e-4 * d.max()  # 16-bit weights (8-bit: about 5e-3)


def test_scene_store_and_session_errors(tmp_path, two):
    A, B, pl = two
    store = tmp_path / "two.sss"
    assert run("preprocess", "--scene", tmp_path / "two.json", *SCAM, "-o", store).returncode == 0
    # a scene whose patch differs from the store's
    other = write_scene(tmp_path, "other", [A[:10], B], pl)
    r = run("render", "--scene", other, "--store", store, "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "patch 0: the store's mesh 14x14x14" in r.stderr, r.stderr
    # a scene store is not a single-volume store, and the reverse
    np.save(tmp_path / "a14.npy", A)
    r = run("render", "--store", store, "--coeffs", tmp_path / "a14.npy", "--out", tmp_path / "x.exr")
    assert r.returncode != 0 and "store of a scene" in r.stderr, r.stderr
    assert run("preprocess", "--coeffs", tmp_path / "a14.npy", "--size", "8x8", "-o",
               tmp_path / "one.scs").returncode == 0
    r = run("render", "--scene", tmp_path / "two.json", "--store", tmp_path / "one.scs", "--out",
            tmp_path / "x.exr")
    assert r.returncode == 2 and "single volume, not of a scene" in r.stderr, r.stderr
    # script errors name the line and column, nothing is written
    for text, why in [("patch 2\n", ":1:7: patch 2: the scene has 2 patches"),
                      ("patch 1\nset 9 0 0 1\n", ":2:5: index i = 9 is outside the mesh of the current patch")]:
        (tmp_path / "e.txt").write_text(text)
        r = run("sculpt", "--scene", tmp_path / "two.json", "--store", store, "--edits",
                tmp_path / "e.txt", "--out-coeffs", tmp_path / "c.npy")
        assert r.returncode == 2 and why in r.stderr, r.stderr
        assert not (tmp_path / "c.npy").exists()
    r = run("preprocess", "--scene", tmp_path / "two.json", "--editable", "0:2,0:2,0:2", "-o",
            tmp_path / "e.sss")
    assert r.returncode == 2 and "editable region is per patch" in r.stderr, r.stderr
    # a truncated scene store
    (tmp_path / "cut.sss").write_bytes(store.read_bytes()[:-100])
    r = run("render", "--scene", tmp_path / "two.json", "--store", tmp_path / "cut.sss", "--out",
            tmp_path / "x.exr")
    assert r.returncode != 0 and "truncated" in r.stderr, r.stderr


@pytest.mark.parametrize("eye", ["7,7,7", "5,6.5,8"])  # inside patch 0; on knot planes of it
def test_perspective_scene_store_and_sculpt(tmp_path, two, eye):
    """A perspective camera whose eye lies inside a patch (and, second, on
    two of its knot planes): store and sessions against direct renders."""
    A, B, pl = two
    view = ["--eye", eye, "--target", "10,10,10", "--fovy", "70", "--size", "40x36"]
    store = tmp_path / "p.sss"
    assert run("preprocess", "--scene", tmp_path / "two.json", *view, "--bits", "16", "-o",
               store).returncode == 0
    assert run("render", "--scene", tmp_path / "two.json", *view, "--out",
               tmp_path / "d.exr").returncode == 0
    assert run("render", "--scene", tmp_path / "two.json", "--store", store, "--out",
               tmp_path / "s.exr").returncode == 0
    d, st = tau_of(tmp_path / "d.exr"), tau_of(tmp_path / "s.exr")
    assert (d > 0).sum() > 1000  # the eye is inside: most rays start in the volume
    assert max_err(st, d) <= 1e-4 * d.max()
    script = tmp_path / "e.txt"
    script.write_text("brush add 9 9 9 3 60\npatch 1\nset 4 3 2 0\nframe f\n")
    for kind, extra in [("storeless", view), ("store", ["--store", store])]:
        out = tmp_path / kind
        r = run("sculpt", "--scene", tmp_path / "two.json", *extra, "--edits", script,
                "--frames", out, "--iso", "60", "--out-coeffs", out / "c.npy")
        assert r.returncode == 0, r.stderr
        c = np.load(out / "c.npy")
        # the coefficients: the documented world-space brush on both patches
        # (recomputed here), then patch 1's set
        wantA = brush_world(A, (4, 4, 4), np.hstack([np.eye(3), np.zeros((3, 1))]), (9, 9, 9),
                            3, 60)
        wantB = brush_world(B, (4, 4, 3), placement_matrix(pl), (9, 9, 9), 3, 60)
        wantB[4, 3, 2] = 0
        np.testing.assert_allclose(c[:A.size].reshape(A.shape), wantA, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(c[A.size:].reshape(B.shape), wantB, rtol=1e-12, atol=1e-9)
        after = write_scene(out, "after", [c[:A.size].reshape(A.shape),
                                           c[A.size:].reshape(B.shape)], pl)
        assert run("render", "--scene", after, *view, "--iso", "60", "--out",
                   out / "d.exr").returncode == 0
        f, g = channels(out / "f.exr"), channels(out / "d.exr")
        tol = 1e-9 if kind == "storeless" else 1e-4
        assert max_err(f["tau"], g["tau"]) <= tol * g["tau"].max(), kind
        for ch in ["Z", "N.X", "N.Y", "N.Z"]:
            np.testing.assert_allclose(f[ch], g[ch], rtol=1e-6, atol=1e-6)
