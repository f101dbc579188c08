"""`splinecast sculpt` end to end: edit scripts (errors with line and
column), brush formulas recomputed in NumPy, frames against direct renders."""
import os
import re
import subprocess

import numpy as np
import OpenEXR
import pytest
from compare import max_err  # noqa: E402

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")


def run(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)


def tau_of(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return np.array(f.channels()["tau"].pixels, dtype=np.float64)


def channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {k: np.array(v.pixels, dtype=np.float64) for k, v in f.channels().items()}


def brush_numpy(P, op, c, r, amount, order=4):
    """The documented brush: coefficient (i,j,k) at (i,j,k) + order/2."""
    n = P.shape
    I, J, K = np.meshgrid(*[np.arange(m) + order / 2 for m in n], indexing="ij")
    d2 = (I - c[0]) ** 2 + (J - c[1]) ** 2 + (K - c[2]) ** 2
    f = np.where(d2 < r * r, (1 - d2 / (r * r)) ** 2, 0.0)
    if op == "add":
        return P + amount * f
    if op == "sub":
        return P - amount * f
    if op == "set":
        return P + f * (amount - P)
    pad = np.pad(P, 1, mode="constant")
    cnt = np.zeros_like(P)
    s = np.zeros_like(P)
    for a in range(3):
        for sh in (-1, 1):
            sl = [slice(1, -1)] * 3
            sl[a] = slice(1 + sh, n[a] + 1 + sh)
            s += pad[tuple(sl)]
            ones = np.pad(np.ones_like(P), 1)
            cnt += ones[tuple(sl)]
    return P + amount * f * (s / cnt - P)


@pytest.fixture
def mesh(tmp_path):
    rng = np.random.default_rng(23)
    P = 100 * rng.random((9, 10, 8))
    path = tmp_path / "m.npy"
    np.save(path, P)
    return path, P


SCRIPT = """# sculpt test
frame start
set 4 4 4 250
add 5 4 4 -30.5   # trailing comment
brush add 7 7 6 2.5 40

brush sub 6 8 5 1.8 10
brush set 8 6 6 2.2 5
brush smooth 6 6 6 3 0.5
frame end
"""


def expected(P):
    Q = P.copy()
    Q[4, 4, 4] = 250
    Q[5, 4, 4] += -30.5
    Q = brush_numpy(Q, "add", (7, 7, 6), 2.5, 40)
    Q = brush_numpy(Q, "sub", (6, 8, 5), 1.8, 10)
    Q = brush_numpy(Q, "set", (8, 6, 6), 2.2, 5)
    Q = brush_numpy(Q, "smooth", (6, 6, 6), 3, 0.5)
    return Q


@pytest.mark.parametrize("storeless", [False, True])
def test_sculpt_script_frames_and_coefficients(tmp_path, mesh, storeless):
    path, P = mesh
    script = tmp_path / "e.txt"
    script.write_text(SCRIPT)
    view = ["--dir", "1,2,-1", "--size", "30x26"]
    if storeless:
        src = view
    else:
        assert run("preprocess", "--coeffs", path, *view, "--bits", "16", "-o",
                   tmp_path / "s.scs").returncode == 0
        src = ["--store", tmp_path / "s.scs"]
    r = run("sculpt", *src, "--coeffs", path, "--edits", script, "--frames", tmp_path / "fr",
            "--png", "--out-coeffs", tmp_path / "out.npy", "--stats")
    assert r.returncode == 0, r.stderr
    last = r.stdout.strip().splitlines()[-1]
    m = re.fullmatch(r"edits=(\d+) p50_us=([0-9.]+) p99_us=([0-9.]+)", last)
    assert m and int(m.group(1)) == 6, last
    assert float(m.group(2)) > 0  # a latency was measured (p50 <= p99 holds by sorting)
    for name in ["start", "end"]:
        assert (tmp_path / "fr" / (name + ".exr")).exists()
        assert (tmp_path / "fr" / (name + ".png")).exists()
    Q = np.load(tmp_path / "out.npy")
    np.testing.assert_allclose(Q, expected(P), rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(np.load(path), P)  # input untouched
    # the final frame against a direct render of the final coefficients
    assert run("render", "--coeffs", tmp_path / "out.npy", *view, "--out",
               tmp_path / "d.exr").returncode == 0
    t_end, t_dir = tau_of(tmp_path / "fr" / "end.exr"), tau_of(tmp_path / "d.exr")
    tol = 1e-5 if storeless else 1e-4  # float32 EXR; 16-bit weights (8-bit: about 1e-2)
    assert max_err(t_end, t_dir) <= tol * np.abs(t_dir).max()
    t_start = tau_of(tmp_path / "fr" / "start.exr")
    assert max_err(t_start, t_end) > 1  # the edits show


def test_sculpt_shaded_frames_match_full_render(tmp_path, mesh):
    path, P = mesh
    view = ["--axis", "-y", "--size", "24x24"]
    assert run("preprocess", "--coeffs", path, *view, "-o", tmp_path / "s.scs").returncode == 0
    script = tmp_path / "e.txt"
    script.write_text("brush add 6 7 6 3 60\nbrush sub 5 5 5 2 30\nframe f\n")
    r = run("sculpt", "--store", tmp_path / "s.scs", "--coeffs", path, "--edits", script,
            "--frames", tmp_path, "--iso", "60", "--out-coeffs", tmp_path / "o.npy")
    assert r.returncode == 0, r.stderr
    assert run("render", "--coeffs", tmp_path / "o.npy", *view, "--iso", "60", "--out",
               tmp_path / "d.exr").returncode == 0
    a, b = channels(tmp_path / "f.exr"), channels(tmp_path / "d.exr")
    for ch in ["Z", "N.X", "N.Y", "N.Z"]:
        np.testing.assert_allclose(a[ch], b[ch], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("text,where,why", [
    ("set 1 2 3 4\nset 1 2\n", ":2:8:", "needs i j k"),
    ("add 1 2 3 x\n", ":1:11:", "not a finite number"),
    ("set 9 0 0 1\n", ":1:5:", "outside the mesh"),
    ("brush paint 1 2 3 4 5\n", ":1:7:", "unknown brush"),
    ("brush add 1 2 3 -1 5\n", ":1:17:", "RADIUS must be positive"),
    ("brush smooth 1 2 3 1 2\n", ":1:22:", "[0, 1]"),
    ("frame a/b\n", ":1:8:", "frame names"),
    ("# ok\n\nscale 2\n", ":3:1:", "unknown operation"),
    ("set 1 1 1 nan\n", ":1:11:", "not a finite number"),
    ("set 1 1 1 5 6\n", ":1:13:", "unexpected"),
])
def test_sculpt_script_errors(tmp_path, mesh, text, where, why):
    path, P = mesh
    script = tmp_path / "bad.txt"
    script.write_text("frame before\n" + text if text.startswith("#") else text)
    if text.startswith("#"):
        where = ":4:1:"
    r = run("sculpt", "--coeffs", path, "--size", "8x8", "--edits", script, "--frames",
            tmp_path / "fr", "--out-coeffs", tmp_path / "o.npy")
    assert r.returncode == 2, r.stderr
    assert "bad.txt" + where in r.stderr and why in r.stderr, r.stderr
    assert not (tmp_path / "fr").exists() and not (tmp_path / "o.npy").exists()


def test_sculpt_editable_region_and_flags(tmp_path, mesh):
    path, P = mesh
    assert run("preprocess", "--coeffs", path, "--size", "16x16", "--editable", "2:6,2:6,2:6",
               "-o", tmp_path / "s.scs").returncode == 0
    script = tmp_path / "e.txt"
    script.write_text("set 3 3 3 1\nset 0 3 3 1\n")
    r = run("sculpt", "--store", tmp_path / "s.scs", "--coeffs", path, "--edits", script)
    assert r.returncode == 2 and "e.txt:2:5:" in r.stderr and "editable" in r.stderr
    # a brush reaching outside the region changes only the region
    script.write_text("brush add 5 5 5 4 10\n")
    r = run("sculpt", "--store", tmp_path / "s.scs", "--coeffs", path, "--edits", script,
            "--out-coeffs", tmp_path / "o.npy")
    assert r.returncode == 0, r.stderr
    Q = np.load(tmp_path / "o.npy")
    changed = np.argwhere(Q != P)
    assert len(changed) > 10 and changed.min() >= 2 and changed.max() <= 5
    r = run("sculpt", "--store", tmp_path / "s.scs", "--coeffs", path, "--edits", script,
            "--axis", "+x")
    assert r.returncode == 2 and "--axis" in r.stderr
    r = run("sculpt", "--help")
    for f in ["--store", "--edits", "--frames", "--out-coeffs", "--stats", "--png", "--mode",
              "--mem", "brush add|sub|smooth|set"]:
        assert f in r.stdout
