"""The weight store through the CLI, read back by an independent decoder
written from docs/store-format.md, against SciPy reference weights."""
import os
import re
import struct
import subprocess

import numpy as np
import OpenEXR
import pytest

import reference as ref
from splinecast_ctypes import Volume
from compare import max_err  # noqa: E402

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")
M64 = (1 << 64) - 1


def run(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)


def tau_of(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return np.array(f.channels()["tau"].pixels, dtype=np.float64)


# ---- an independent reader of the documented format ------------------

def _crc_table():
    t = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        t.append(c)
    return t


_T = _crc_table()


def crc32c(b):
    c = 0xFFFFFFFF
    for x in b:
        c = _T[(c ^ x) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def mix(x):
    x ^= x >> 30
    x = (x * 0xBF58476D1CE4E5B9) & M64
    x ^= x >> 27
    x = (x * 0x94D049BB133111EB) & M64
    x ^= x >> 31
    return x


def dither(seed, c, pixel):
    h = mix((mix(seed ^ ((c * 0x9E3779B97F4A7C15) & M64)) + pixel * 0xC2B2AE3D27D4EB4F) & M64)
    return (h >> 11) * 2.0 ** -53


def varint(b, p):
    r = sh = 0
    while True:
        x = b[p]
        p += 1
        r |= (x & 0x7F) << sh
        sh += 7
        if not x & 0x80:
            return r, p


def read_store(path):
    b = open(path, "rb").read()
    h = b[:1024]
    assert h[:8] == b"SPLCSTOR"
    assert struct.unpack_from("<I", h, 1020)[0] == crc32c(h[:1020])
    version, bom, hsize, flags = struct.unpack_from("<4I", h, 8)
    dims = struct.unpack_from("<3I", h, 24)
    orders = struct.unpack_from("<3I", h, 36)
    bits, bound = struct.unpack_from("<2I", h, 52)
    brick = struct.unpack_from("<3I", h, 60)
    seed = struct.unpack_from("<Q", h, 72)[0]
    W, H = struct.unpack_from("<2I", h, 180)
    lo = struct.unpack_from("<3I", h, 336)
    hi = struct.unpack_from("<3I", h, 348)
    pages = struct.unpack_from("<3I", h, 360)
    npages, index_off, base_off, fbytes, entries = struct.unpack_from("<5Q", h, 376)
    assert (version, bom, hsize, fbytes) == (1, 0x0A0B0C0D, 1024, len(b))
    ix = b[index_off:index_off + 32 * npages]
    assert struct.unpack_from("<I", b, index_off + 32 * npages)[0] == crc32c(ix)
    wide = bits > 8
    footprints = {}
    for p in range(npages):
        off, size, crc, nent_page, delta = struct.unpack_from("<QIIQd", ix, 32 * p)
        pg = b[off:off + size]
        assert crc32c(pg) == crc
        magic, idlo, ncoef, idhi, delta2 = struct.unpack_from("<4Id", pg, 0)
        assert magic == 0x47504353 and idlo | idhi << 32 == p and delta2 == delta
        pk = p % pages[2]
        pj = p // pages[2] % pages[1]
        pi = p // (pages[2] * pages[1])
        c0 = [lo[a] + q * brick[a] for a, q in enumerate((pi, pj, pk))]
        c1 = [min(c0[a] + brick[a], hi[a]) for a in range(3)]
        bn = [c1[a] - c0[a] for a in range(3)]
        assert ncoef == bn[0] * bn[1] * bn[2]
        offs = struct.unpack_from("<%dI" % (ncoef + 1), pg, 24)
        data = pg[24 + 4 * (ncoef + 1):]
        for c in range(ncoef):
            i = c0[0] + c // (bn[1] * bn[2])
            j = c0[1] + c // bn[2] % bn[1]
            k = c0[2] + c % bn[2]
            rec = data[offs[c]:offs[c + 1]]
            fp = []
            if rec:
                r0, q = varint(rec, 0)
                nrows, q = varint(rec, q)
                nent, q = varint(rec, q)
                wsz = 2 if wide else 1
                wts = rec[q:q + nent * wsz]
                q += nent * wsz
                col, t = 0, 0
                for r in range(nrows):
                    dz, q = varint(rec, q)
                    n, q = varint(rec, q)
                    col += (dz >> 1) ^ -(dz & 1)
                    for x in range(n):
                        qv = wts[t] if not wide else wts[2 * t] | wts[2 * t + 1] << 8
                        fp.append((r0 + r, col + x, qv))
                        t += 1
                assert t == nent and q == len(rec)
            footprints[(i, j, k)] = (delta, fp)
    return dict(dims=dims, orders=orders, bits=bits, bound=bound, seed=seed, W=W, H=H,
                lo=lo, hi=hi, entries=entries, flags=flags, base_off=base_off), footprints


# ---- tests -------------------------------------------------------------

@pytest.fixture
def mesh(tmp_path):
    rng = np.random.default_rng(17)
    P = 100 * rng.random((7, 6, 8))
    path = tmp_path / "m.npy"
    np.save(path, P)
    return path, P


def test_store_format_and_weights_against_scipy(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "m.scs"
    r = run("preprocess", "--coeffs", path, "--dir", "1,-2,3", "--size", "20x18", "--brick", "3",
            "--seed", "12345", "--footprints", "pages", "-o", store)
    assert r.returncode == 0, r.stderr
    info, fps = read_store(store)
    assert info["dims"] == (7, 6, 8) and info["bits"] == 8 and info["seed"] == 12345
    vol = Volume(P)
    cam = vol.camera(width=20, height=18, dir=(1, -2, 3))
    lo, hi = ref.domain_box((7, 6, 8), (4, 4, 4), "valid")
    rays = {}
    total = mism = 0
    for (i, j, k), (delta, fp) in fps.items():
        c = (i * 6 + j) * 8 + k
        for row, col, qv in fp[:: max(1, len(fp) // 6)]:  # a few pixels each
            if (row, col) not in rays:
                o, d, smin = vol.pixel_ray(cam, col, row)
                ch = ref.clip(lo, hi, o, d, smin)
                rays[row, col] = ref.weights_gauss((7, 6, 8), (4, 4, 4), o, d, *ch)
            w = rays[row, col][i, j, k]
            assert abs(qv * delta - w) < delta * (1 + 1e-9)
            # the documented dither reproduces the stored integer
            expect = min(255, int(np.floor(w / delta + dither(12345, c, row * 20 + col))))
            total += 1
            mism += expect != qv
    print("checked", total, "mismatches", mism)
    assert total > 300
    assert mism <= max(1, total // 1000)  # only where w / delta + u rounds at an integer
    vol.close()


def test_store_render_matches_direct(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "m.scs"
    assert run("preprocess", "--coeffs", path, "--dir", "2,1,-1", "--size", "32x24", "-o",
               store, "--threads", "2", "--footprints", "pages").returncode == 0
    r = run("render", "--store", store, "--coeffs", path, "--out", tmp_path / "s.exr")
    assert r.returncode == 0, r.stderr
    assert run("render", "--coeffs", path, "--dir", "2,1,-1", "--size", "32x24", "--out",
               tmp_path / "d.exr").returncode == 0
    ts, td = tau_of(tmp_path / "s.exr"), tau_of(tmp_path / "d.exr")
    info, fps = read_store(store)
    bound = np.zeros((24, 32))
    for (i, j, k), (delta, fp) in fps.items():
        for row, col, qv in fp:
            bound[row, col] += abs(P[i, j, k]) * delta
    assert np.all(np.abs(ts - td) <= bound + 1e-5 * np.abs(td) + 1e-6)  # EXR is float32
    assert max_err(ts, td) > 0  # it is quantized


def test_info_and_editable(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "e.scs"
    r = run("preprocess", "--coeffs", path, "--axis", "-x", "--size", "16x16", "--footprints",
            "pages", "--editable",
            "1:4,2:5,0:8", "--bits", "12", "--bound", "paper", "-o", store)
    assert r.returncode == 0, r.stderr
    r = run("info", store)
    assert r.returncode == 0, r.stderr
    for s in ["7 x 6 x 8", "12 bits, bound paper", "editable     1:4,2:5,0:8",
              "bytes/weight", "footprints"]:
        assert s in r.stdout, r.stdout
    info, fps = read_store(store)
    assert set(fps) == {(i, j, k) for i in range(1, 4) for j in range(2, 5) for k in range(8)}
    assert info["flags"] & 1 and info["base_off"] > 0
    # edit inside the region: render from the store follows the edit
    P2 = P.copy()
    P2[2, 3, 4] += 500
    np.save(tmp_path / "p2.npy", P2)
    assert run("render", "--store", store, "--coeffs", tmp_path / "p2.npy", "--out",
               tmp_path / "s.exr").returncode == 0
    assert run("render", "--coeffs", tmp_path / "p2.npy", "--axis", "-x", "--size", "16x16",
               "--out", tmp_path / "d.exr").returncode == 0
    ts, td = tau_of(tmp_path / "s.exr"), tau_of(tmp_path / "d.exr")
    assert max_err(ts, td) < 2e-3 * np.abs(td).max()
    # outside the region: refused, naming the reason
    P2[0, 0, 0] += 1
    np.save(tmp_path / "p3.npy", P2)
    r = run("render", "--store", store, "--coeffs", tmp_path / "p3.npy", "--out",
            tmp_path / "x.exr")
    assert r.returncode != 0 and "editable" in r.stderr


def test_store_errors(tmp_path, mesh):
    path, P = mesh
    store = tmp_path / "m.scs"
    assert run("preprocess", "--coeffs", path, "--size", "16x16", "--footprints", "pages", "-o",
               store).returncode == 0
    b = bytearray(store.read_bytes())
    bad = tmp_path / "bad.scs"
    bad.write_bytes(bytes(b[: len(b) // 2]))
    r = run("info", bad)
    assert r.returncode == 2 and "bad.scs" in r.stderr and "truncated" in r.stderr
    b2 = bytearray(b)
    b2[2000] ^= 0xFF
    bad.write_bytes(bytes(b2))
    r = run("render", "--store", bad, "--coeffs", path, "--out", tmp_path / "x.exr")
    assert r.returncode != 0 and "corrupted" in r.stderr
    assert not (tmp_path / "x.exr").exists()
    bad.write_bytes(b"hello, world" * 200)
    r = run("info", bad)
    assert r.returncode == 2 and "not a splinecast store" in r.stderr
    # wrong shape of coefficients for the store
    np.save(tmp_path / "small.npy", np.ones((5, 5, 5)))
    r = run("render", "--store", store, "--coeffs", tmp_path / "small.npy", "--out",
            tmp_path / "x.exr")
    assert r.returncode == 2 and "shape" in r.stderr
    # view flags conflict with a store; bad preprocess flags
    r = run("render", "--store", store, "--coeffs", path, "--axis", "+x", "--out",
            tmp_path / "x.exr")
    assert r.returncode == 2 and "--axis" in r.stderr
    for flags, why in [(["--bits", "3"], "4..16"), (["--bound", "loose"], "tight or paper"),
                       (["--editable", "1:1,0:2,0:2"], "i0 < i1"),
                       (["--editable", "0:99,0:2,0:2"], "editable")]:
        r = run("preprocess", "--coeffs", path, "-o", tmp_path / "y.scs", *flags)
        assert r.returncode == 2 and why in r.stderr, (flags, r.stderr)
    assert not (tmp_path / "y.scs").exists()
    assert [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name] == []


def test_help_lists_store_flags():
    for cmd, flags in [("preprocess", ["--bits", "--bound", "--seed", "--mem", "--editable",
                                       "--threads", "-o"]),
                       ("render", ["--store", "--mem"]), ("info", ["STORE"])]:
        r = run(cmd, "--help")
        assert r.returncode == 0
        for f in flags:
            assert f in r.stdout, (cmd, f)


def test_views_and_as_axis(tmp_path):
    rng = np.random.default_rng(31)
    P = 100 * rng.random((8, 8, 8))
    np.save(tmp_path / "c.npy", P)
    store = tmp_path / "z.scs"
    assert run("preprocess", "--coeffs", tmp_path / "c.npy", "--axis", "+z", "--size", "20x20",
               "--bits", "16", "-o", store).returncode == 0
    r = run("views", store)
    assert r.returncode == 0 and r.stdout.startswith("96 views"), r.stdout
    for ax in ["+x", "-x", "+y", "-y", "+z", "-z"]:
        assert re.search(r"\s%s\s*$" % re.escape(ax), r.stdout, re.M), ax
        s_out, d_out = tmp_path / ("s%s.exr" % ax), tmp_path / ("d%s.exr" % ax)
        r2 = run("render", "--store", store, "--coeffs", tmp_path / "c.npy", "--as-axis", ax,
                 "--out", s_out)
        assert r2.returncode == 0, r2.stderr
        assert run("render", "--coeffs", tmp_path / "c.npy", "--axis", ax, "--size", "20x20",
                   "--out", d_out).returncode == 0
        ts, td = tau_of(s_out), tau_of(d_out)
        assert max_err(ts, td) <= 1e-4 * np.abs(td).max(), ax  # 16-bit weights
    # a general map: -y,x,z turns the +z view about z (no mirror)
    r = run("render", "--store", store, "--coeffs", tmp_path / "c.npy", "--as", "-y,x,z:reversed",
            "--out", tmp_path / "m.exr")
    assert r.returncode == 0, r.stderr
    # ... and it is the direct render of the mapped view (the binding this tree
    # builds gives that view's exact camera)
    import splinecast as sc
    with sc.Store(store) as st:
        cam = st.camera("-y,x,z:reversed")
        direct = sc.render(sc.Volume(P), cam).tau
    mapped = tau_of(tmp_path / "m.exr")
    assert max_err(mapped, direct) <= 1e-4 * np.abs(direct).max()
    assert max_err(mapped, tau_of(tmp_path / "s+z.exr")) > 1e-2 * direct.max()  # not +z
    # a non-cube mesh refuses a map exchanging unequal axes, saying why
    np.save(tmp_path / "n.npy", 100 * rng.random((8, 8, 10)))
    assert run("preprocess", "--coeffs", tmp_path / "n.npy", "--axis", "+z", "--size", "12x12",
               "-o", tmp_path / "n.scs").returncode == 0
    r = run("views", tmp_path / "n.scs")
    assert r.stdout.startswith("32 views")
    r = run("render", "--store", tmp_path / "n.scs", "--coeffs", tmp_path / "n.npy", "--as-axis",
            "+x", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "no symmetry" in r.stderr
    r = run("render", "--store", tmp_path / "n.scs", "--coeffs", tmp_path / "n.npy", "--as",
            "z,y,x", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "exchanges axes" in r.stderr
    r = run("render", "--store", tmp_path / "n.scs", "--coeffs", tmp_path / "n.npy", "--as",
            "x,x,y", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "signed permutation" in r.stderr
    # sculpt keeps several axis views current and writes frames for each
    script = tmp_path / "e.txt"
    script.write_text("brush add 5 5 5 2.5 50\nframe f\n")
    r = run("sculpt", "--store", store, "--coeffs", tmp_path / "c.npy", "--edits", script,
            "--frames", tmp_path / "fr", "--as-axis", "-x", "--as-axis", "+y", "--out-coeffs",
            tmp_path / "o.npy")
    assert r.returncode == 0, r.stderr
    for name, ax in [("f", "+z"), ("f_-x", "-x"), ("f_+y", "+y")]:
        assert run("render", "--store", store, "--coeffs", tmp_path / "o.npy", "--as-axis", ax,
                   "--out", tmp_path / "r.exr").returncode == 0
        np.testing.assert_allclose(tau_of(tmp_path / "fr" / (name + ".exr")),
                                   tau_of(tmp_path / "r.exr"), rtol=1e-6, atol=1e-6)
