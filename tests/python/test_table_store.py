"""Table stores through the CLI, read back by an independent decoder written
from docs/store-format.md (Table stores): nodes against SciPy quadrature,
interpolated weights against SciPy reference weights within the stated
bound, and sculpting on a table store against direct renders."""
import math
import struct

import numpy as np
import pytest

import reference as ref
from cli import run, tau_of
from splinecast_ctypes import Volume
from test_store import crc32c

def read_table_store(path):
    """Header fields and the table, as the format document says."""
    b = open(path, "rb").read()
    h = b[:1024]
    assert h[:8] == b"SPLCSTOR" and struct.unpack_from("<I", h, 1020)[0] == crc32c(h[:1020])
    version, bom, hsize, flags = struct.unpack_from("<4I", h, 8)
    assert (version, bom, hsize, flags) == (2, 0x0A0B0C0D, 1024, 2)
    dims = struct.unpack_from("<3I", h, 24)
    orders = struct.unpack_from("<3I", h, 36)
    pages = struct.unpack_from("<3I", h, 360)
    npages, index_off, base_off, fbytes = struct.unpack_from("<4Q", h, 376)
    assert pages == (0, 0, 0) and npages == 0 and base_off == 0 and fbytes == len(b)
    assert struct.unpack_from("<I", b, index_off)[0] == crc32c(b"")  # the empty index
    W, H = struct.unpack_from("<2I", h, 180)
    cam = struct.unpack_from("<18d", h, 192)
    right, upv, center, ps = np.array(cam[3:6]), np.array(cam[6:9]), np.array(cam[9:12]), cam[15]
    toff, tbytes = struct.unpack_from("<2Q", h, 720)
    t = b[toff:toff + tbytes]
    assert struct.unpack_from("<I", t, tbytes - 4)[0] == crc32c(t[:-4])
    magic, kind, s, taps = struct.unpack_from("<4I", t, 0)
    Nx, Ny, X0, Y0 = struct.unpack_from("<4i", t, 16)
    NX, NY = struct.unpack_from("<2I", t, 32)
    fmax, emax, erms = struct.unpack_from("<3d", t, 40)
    assert magic == 0x54464353 and kind == 0 and taps == 4
    nodes = np.frombuffer(t, dtype="<f8", count=s * s * NX * NY, offset=64)
    assert tbytes == 64 + 8 * nodes.size + 4
    planes = nodes.reshape(s, s, NY, NX)  # [py][px][Y - Y0][X - X0]
    return dict(dims=dims, orders=orders, W=W, H=H, right=right, upv=upv, center=center, ps=ps,
                s=s, N=(Nx, Ny), X0=X0, Y0=Y0, NX=NX, NY=NY, fmax=fmax, emax=emax,
                erms=erms, planes=planes)


def node(tb, n, m):
    s = tb["s"]
    X, px = divmod(n, s)
    Y, py = divmod(m, s)
    if not (0 <= X - tb["X0"] < tb["NX"] and 0 <= Y - tb["Y0"] < tb["NY"]):
        return 0.0
    return tb["planes"][py, px, Y - tb["Y0"], X - tb["X0"]]


def lagrange(t):
    return [-t * (t - 1) * (t - 2) / 6, (t + 1) * (t - 1) * (t - 2) / 2,
            -(t + 1) * t * (t - 2) / 2, (t + 1) * t * (t - 1) / 6]


def table_F(tb, dx, dy):
    """F between nodes: tensor 4-point Lagrange, as documented."""
    s = tb["s"]
    u, v = dx * s, dy * s
    i, j = math.floor(u), math.floor(v)
    lx, ly = lagrange(u - i), lagrange(v - j)
    return sum(ly[b] * lx[a] * node(tb, i - 1 + a, j - 1 + b) for b in range(4) for a in range(4))


def centre_px(tb, c):
    """Continuous pixel coordinates of coefficient c's support centre
    (identity placement: parametric = world)."""
    p = np.array(c, float) + 0.5 * np.array(tb["orders"], float)
    rel = p - tb["center"]
    return (rel @ tb["right"] / tb["ps"] + 0.5 * tb["W"],
            -(rel @ tb["upv"]) / tb["ps"] + 0.5 * tb["H"])


@pytest.fixture
def mesh(tmp_path):
    rng = np.random.default_rng(23)
    P = 100 * rng.random((9, 8, 10))
    path = tmp_path / "m.npy"
    np.save(path, P)
    return path, P


def test_table_against_scipy(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "t.scs"
    r = run("preprocess", "--coeffs", path, "--dir", "1,-2,3", "--size", "26x22", "-o", store)
    assert r.returncode == 0, r.stderr
    assert "table store" in r.stdout
    info = run("info", store).stdout
    assert "footprints   table" in info and "boundary shell" in info
    tb = read_table_store(store)
    dims, o = tb["dims"], tb["orders"]
    assert tb["emax"] < 1e-6 * tb["fmax"]
    vol = Volume(P)
    cam = vol.camera(width=26, height=22, dir=(1, -2, 3))
    lo, hi = ref.domain_box(dims, o, "valid")
    interior = [(i, j, k) for i in range(3, 6) for j in range(3, 5) for k in range(3, 7)]
    # nodes: the exact integral of one basis function (scipy.integrate.quad)
    c = (4, 4, 5)
    xc, yc = centre_px(tb, c)
    o0, d, smin = vol.pixel_ray(cam, 0, 0)
    o0, d = np.array(o0), np.array(d)
    rng = np.random.default_rng(5)
    worst_node = 0.0
    for _ in range(40):
        n = int(rng.integers(-tb["N"][0] + 8, tb["N"][0] - 8))
        m = int(rng.integers(-tb["N"][1] + 8, tb["N"][1] - 8))
        px, py = xc + n / tb["s"], yc + m / tb["s"]
        org = o0 + (px - 0.5) * tb["ps"] * tb["right"] - (py - 0.5) * tb["ps"] * tb["upv"]
        ch = ref.clip(lo, hi, org, d, smin)
        w = ref.weight_quad(c, o, org, d, *ch) if ch else 0.0
        worst_node = max(worst_node, abs(node(tb, n, m) - w))
    assert worst_node <= 1e-12 * tb["fmax"], worst_node
    # interpolated weights at pixel centres: within the stated bound
    worst, checked = 0.0, 0
    for row in range(22):
        for col in range(26):
            o1, d1, s1 = vol.pixel_ray(cam, col, row)
            ch = ref.clip(lo, hi, np.array(o1), np.array(d1), s1)
            if not ch:
                continue
            wref = ref.weights_gauss(dims, o, np.array(o1), np.array(d1), *ch)
            for cc in interior:
                xc, yc = centre_px(tb, cc)
                w = table_F(tb, col + 0.5 - xc, row + 0.5 - yc)
                worst = max(worst, abs(w - wref[cc]))
                checked += 1
    print("nodes within", worst_node, "weights within", worst, "of", checked,
          "bound", 2 * tb["emax"])
    assert checked > 5000
    assert worst <= 2 * tb["emax"] + 1e-13 * tb["fmax"]
    vol.close()


def test_sculpt_on_table_store_equals_direct_render(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "t.scs"
    assert run("preprocess", "--coeffs", path, "--dir", "2,1,-1", "--size", "32x24", "-o",
               store).returncode == 0
    # a render through it is the direct render
    assert run("render", "--store", store, "--coeffs", path, "--out", tmp_path / "s.exr").returncode == 0
    assert run("render", "--coeffs", path, "--dir", "2,1,-1", "--size", "32x24", "--out",
               tmp_path / "d.exr").returncode == 0
    ts, td = tau_of(tmp_path / "s.exr"), tau_of(tmp_path / "d.exr")
    assert np.array_equal(ts, td)
    script = tmp_path / "e.txt"
    script.write_text("add 4 4 5 30\nset 0 0 0 80\nbrush add 4.5 4 5 2.5 20\nframe a\n")
    frames = tmp_path / "f"
    r = run("sculpt", "--store", store, "--coeffs", path, "--edits", script, "--frames", frames,
            "--out-coeffs", tmp_path / "out.npy")
    assert r.returncode == 0, r.stderr
    out = np.load(tmp_path / "out.npy")
    assert out[4, 4, 5] > P[4, 4, 5] and out[0, 0, 0] == 80
    assert run("render", "--coeffs", tmp_path / "out.npy", "--dir", "2,1,-1", "--size", "32x24",
               "--out", tmp_path / "d2.exr").returncode == 0
    inc, full = tau_of(frames / "a.exr"), tau_of(tmp_path / "d2.exr")
    assert np.max(np.abs(inc - full)) <= 1e-6 * np.max(np.abs(full))  # EXR is float32
    # another axis view through the symmetry rule of a table store
    ax = tmp_path / "ax.scs"
    assert run("preprocess", "--coeffs", path, "--axis", "+z", "--size", "20x20", "-o",
               ax).returncode == 0
    assert "axis view: closed form, exact" in run("info", ax).stdout
    cube = tmp_path / "cube.npy"
    np.save(cube, P[:8, :8, :8])
    assert run("preprocess", "--coeffs", cube, "--axis", "+z", "--size", "20x20", "-o",
               ax).returncode == 0
    assert run("render", "--store", ax, "--coeffs", cube, "--as-axis", "-x", "--out",
               tmp_path / "x.exr").returncode == 0
    assert run("render", "--coeffs", cube, "--axis", "-x", "--size", "20x20", "--out",
               tmp_path / "xd.exr").returncode == 0
    tx, txd = tau_of(tmp_path / "x.exr"), tau_of(tmp_path / "xd.exr")
    assert np.max(np.abs(tx - txd)) <= 1e-6 * np.max(np.abs(txd))


def test_table_store_errors(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "t.scs"
    r = run("preprocess", "--coeffs", path, "--eye", "-20,4,5", "--size", "16x16", "--footprints",
            "table", "-o", store)
    assert r.returncode == 2 and "orthographic" in r.stderr, r.stderr
    assert not store.exists()
    for bad in (["--footprints", "tables"], ["--table-nodes", "0"], ["--table-nodes", "300"]):
        r = run("preprocess", "--coeffs", path, "--size", "16x16", *bad, "-o", store)
        assert r.returncode == 2 and bad[0] in r.stderr, r.stderr
    assert run("preprocess", "--coeffs", path, "--dir", "1,2,3", "--size", "16x16", "-o",
               store).returncode == 0
    b = bytearray(store.read_bytes())
    toff = struct.unpack_from("<Q", b, 720)[0]
    b[toff + 64 + 8 * 50] ^= 0x40
    bad = tmp_path / "bad.scs"
    bad.write_bytes(bytes(b))
    r = run("info", bad)
    assert r.returncode != 0 and "footprint table checksum" in r.stderr, r.stderr
