"""Shards: `preprocess --shard K/N` parts merged by `splinecast merge`
are byte for byte the store a plain `preprocess` writes; a manifest of the
parts reads as that store in every command and binding; every bad set of
parts is refused, naming the file, and leaves nothing behind."""
import struct

import numpy as np
import pytest

import splinecast as sc
from cli import run, run_ok


def crc32c(data: bytes) -> int:
    """CRC32C (Castagnoli, reflected 0x82F63B78), bit by bit: the test's own."""
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    d = tmp_path_factory.mktemp("shards")
    rng = np.random.default_rng(4)
    P = np.clip(rng.normal(40, 25, size=(19, 17, 21)), 0, None)
    np.save(d / "c.npy", P)
    return d / "c.npy", P


VIEWS = {
    "oblique": ["--dir", "1,-2,3", "--size", "48x40", "--footprints", "pages"],
    "perspective": ["--eye", "40,-30,35", "--size", "40x36", "--bits", "12", "--brick", "4"],
    "editable": ["--dir", "2,1,-1", "--size", "44x44", "--footprints", "pages", "--editable",
                 "3:15,2:12,5:20", "--seed", "9", "--bound", "paper"],
}


@pytest.mark.parametrize("view", sorted(VIEWS))
def test_merged_parts_are_the_store(tmp_path, mesh, view):
    path, _ = mesh
    flags = ["--coeffs", path, *VIEWS[view]]
    run_ok("preprocess", *flags, "-o", tmp_path / "whole.scs")
    whole = (tmp_path / "whole.scs").read_bytes()
    for n in (1, 2, 3, 7):
        parts = []
        for k in range(1, n + 1):
            part = tmp_path / f"n{n}k{k}.scp"
            run_ok("preprocess", *flags, "--shard", f"{k}/{n}", "--threads", str(1 + k % 2),
                   "-o", part)
            assert part.read_bytes()[:8] == b"SPLCPART"
            parts.append(part)
        run_ok("merge", "-o", tmp_path / f"m{n}.scs", *reversed(parts))  # any order
        assert (tmp_path / f"m{n}.scs").read_bytes() == whole, (view, n)
    if view == "perspective":  # 150 pages: balanced by estimated entries, to within 25%
        sizes = [(tmp_path / f"n3k{k}.scp").stat().st_size for k in (1, 2, 3)]
        assert max(sizes) < 1.25 * min(sizes), sizes


def test_manifest_reads_as_the_store(tmp_path, mesh):
    """render, sculpt, info, views and the Python binding on a manifest
    equal the same on the merged store."""
    path, P = mesh
    flags = ["--coeffs", path, "--axis", "+x", "--size", "40x36", "--footprints", "pages"]
    parts = []
    for k in (1, 2, 3):
        parts.append(tmp_path / "parts" / f"p{k}.scp")
        parts[-1].parent.mkdir(exist_ok=True)
        run_ok("preprocess", *flags, "--shard", f"{k}/3", "-o", parts[-1])
    run_ok("merge", "-o", tmp_path / "m.scs", *parts)
    run_ok("merge", "--manifest", "-o", tmp_path / "set.scm", *parts)
    assert (tmp_path / "set.scm").stat().st_size < 400
    script = tmp_path / "e.txt"
    script.write_text("brush add 9 8 10 2.5 30\nframe f\n")
    for name in ("m.scs", "set.scm"):
        store = tmp_path / name
        run_ok("render", "--store", store, "--coeffs", path, "--out", tmp_path / f"{name}.exr")
        run_ok("render", "--store", store, "--coeffs", path, "--as-axis", "-x", "--out",
               tmp_path / f"{name}-x.exr")
        run_ok("sculpt", "--store", store, "--coeffs", path, "--edits", script, "--frames",
               tmp_path / f"{name}-frames")
    for a, b in (("m.scs.exr", "set.scm.exr"), ("m.scs-x.exr", "set.scm-x.exr"),
                 ("m.scs-frames/f.exr", "set.scm-frames/f.exr")):
        assert (tmp_path / a).read_bytes() == (tmp_path / b).read_bytes(), a
    info = [run_ok("info", tmp_path / n).stdout.split("\n", 1)[1] for n in ("m.scs", "set.scm")]
    assert info[0] == info[1]
    views = [run_ok("views", tmp_path / n).stdout for n in ("m.scs", "set.scm")]
    assert views[0] == views[1]
    # the binding: a session on the manifest, moved with the set (relative paths)
    moved = tmp_path / "moved"
    (tmp_path / "parts").rename(moved)
    (tmp_path / "set.scm").rename(moved / "set.scm")
    r = run("render", "--store", moved / "set.scm", "--coeffs", path, "--out", tmp_path / "z.exr")
    assert r.returncode != 0 and "cannot open part" in r.stderr  # parts listed outside its dir
    run_ok("merge", "--manifest", "-o", moved / "set.scm", *sorted(moved.glob("p*.scp")))
    (moved.parent / "again").mkdir()
    for f in moved.iterdir():
        f.rename(moved.parent / "again" / f.name)
    with sc.Store(moved.parent / "again" / "set.scm") as st, \
            sc.Store(tmp_path / "m.scs") as sm:
        assert st.info == sm.info
        with sc.Session(st, P) as a, sc.Session(sm, P) as b:
            a.brush("add", (9, 8, 10), 2.5, 30)
            b.brush("add", (9, 8, 10), 2.5, 30)
            assert np.array_equal(a.image().tau, b.image().tau)


def parts_of(tmp_path, path, n, extra=(), tag="p"):
    out = []
    for k in range(1, n + 1):
        out.append(tmp_path / f"{tag}{k}.scp")
        run_ok("preprocess", "--coeffs", path, "--dir", "1,2,3", "--size", "32x32",
               "--footprints", "pages", *extra, "--shard", f"{k}/{n}", "-o", out[-1])
    return out


def rewrite_header(part, **fields):
    """A part's header with fields changed and its CRC made good again."""
    b = bytearray(part.read_bytes())
    at = {"first": (744, "<Q"), "k": (736, "<I")}
    for name, v in fields.items():
        off, fmt = at[name]
        struct.pack_into(fmt, b, off, v)
    struct.pack_into("<I", b, 1020, crc32c(bytes(b[:1020])))
    part.write_bytes(bytes(b))


def test_bad_parts_are_refused(tmp_path, mesh):
    path, _ = mesh
    p = parts_of(tmp_path, path, 3)
    out = tmp_path / "out.scs"

    def refused(msg, *parts, code=2):
        r = run("merge", "-o", out, *parts)
        assert r.returncode == code and msg in r.stderr, (msg, r.stderr)
        assert not out.exists()
        assert not list(tmp_path.glob("out.scs*")), "a temporary was left behind"

    refused("pages", p[0], p[2])  # shard 2 missing
    refused("are both shard 1 of 3", p[0], p[0], p[1], p[2])
    q = parts_of(tmp_path, path, 2, tag="q")
    refused("a different shard count", p[0], q[1], p[2])
    for extra, what in ((["--bits", "9"], "a different bits per weight"),
                        (["--seed", "5"], "a different dither seed"),
                        (["--brick", "4"], "a different brick")):
        f = parts_of(tmp_path, path, 3, extra, tag="f")
        refused(what, p[0], f[1], p[2])
    g = tmp_path / "g.scp"
    run_ok("preprocess", "--coeffs", path, "--dir", "1,2,2.9", "--size", "32x32", "--footprints",
           "pages", "--shard", "2/3", "-o", g)
    refused("a different camera", p[0], g, p[2])
    np.save(tmp_path / "bigger.npy", np.ones((20, 17, 21)))
    h = parts_of(tmp_path, tmp_path / "bigger.npy", 3, tag="h")
    refused("a different mesh", p[0], h[1], p[2])
    # an overlap: part 3 claiming to start one page early (header rewritten, CRC good)
    o = tmp_path / "o3.scp"
    o.write_bytes(p[2].read_bytes())
    first = struct.unpack_from("<Q", p[2].read_bytes(), 744)[0]
    rewrite_header(o, first=first - 1)
    refused("overlap", p[0], p[1], o)
    # corruption: a page byte, the header, truncation; a whole store; not a store at all
    c = tmp_path / "c2.scp"
    b = bytearray(p[1].read_bytes())
    b[1024 + 40] ^= 0xFF
    c.write_bytes(bytes(b))
    refused("page", p[0], c, p[2])
    b = bytearray(p[1].read_bytes())
    b[200] ^= 1
    c.write_bytes(bytes(b))
    refused("header checksum", p[0], c, p[2])
    c.write_bytes(p[1].read_bytes()[:-10])
    refused("truncated", p[0], c, p[2])
    run_ok("preprocess", "--coeffs", path, "--dir", "1,2,3", "--size", "32x32", "--footprints",
           "pages", "-o", tmp_path / "w.scs")
    refused("is a whole store, not a part", p[0], tmp_path / "w.scs", p[2])
    refused("not a store part", p[0], path, p[2])
    refused("cannot open part", p[0], tmp_path / "nosuch.scp", p[2], code=1)
    # the output may not be a part; parts refuse to open as stores
    r = run("merge", "-o", p[0], *p)
    assert r.returncode == 2 and "same file" in r.stderr
    r = run("render", "--store", p[0], "--coeffs", path, "--out", tmp_path / "r.exr")
    assert r.returncode != 0 and "part 1 of 3" in r.stderr
    # flags: a table store has no pages; --shard needs K/N
    r = run("preprocess", "--coeffs", path, "--dir", "1,2,3", "--size", "32x32", "--footprints",
            "table", "--shard", "1/2", "-o", tmp_path / "t.scp")
    assert r.returncode == 2 and "no pages to shard" in r.stderr
    for bad in ("0/2", "3/2", "1", "1/0", "a/b", "1/2x"):
        r = run("preprocess", "--coeffs", path, "--size", "8x8", "--shard", bad, "-o",
                tmp_path / "t.scp")
        assert r.returncode == 2 and "--shard" in r.stderr, bad
    assert not (tmp_path / "t.scp").exists()


def test_manifest_checks_its_parts(tmp_path, mesh):
    path, _ = mesh
    p = parts_of(tmp_path, path, 2)
    run_ok("merge", "--manifest", "-o", tmp_path / "s.scm", *p)
    # a part rebuilt with other flags since: refused by the manifest
    run_ok("preprocess", "--coeffs", path, "--dir", "1,2,3", "--size", "32x32", "--footprints",
           "pages", "--seed", "3", "--shard", "2/2", "-o", p[1])
    r = run("info", tmp_path / "s.scm")
    assert r.returncode != 0 and ("seed" in r.stderr or "changed since" in r.stderr)
    b = bytearray((tmp_path / "s.scm").read_bytes())
    b[-6] ^= 1
    (tmp_path / "s.scm").write_bytes(bytes(b))
    r = run("info", tmp_path / "s.scm")
    assert r.returncode != 0 and "manifest" in r.stderr and "corrupt" in r.stderr


def test_preprocess_reads_the_mesh_not_its_values(tmp_path, mesh):
    """Without --editable (or --frame content) preprocess takes the mesh
    from the .npy header alone: coefficients that are not even finite give
    the store of real ones, while --editable, which bakes values into the
    base image, refuses them."""
    path, P = mesh
    bad = P.copy()
    bad[3, 4, 5] = np.nan
    np.save(tmp_path / "nan.npy", bad)
    flags = ["--dir", "1,-2,3", "--size", "48x40", "--footprints", "pages"]
    run_ok("preprocess", "--coeffs", tmp_path / "nan.npy", *flags, "-o", tmp_path / "a.scs")
    run_ok("preprocess", "--coeffs", path, *flags, "-o", tmp_path / "b.scs")
    assert (tmp_path / "a.scs").read_bytes() == (tmp_path / "b.scs").read_bytes()
    r = run("preprocess", "--coeffs", tmp_path / "nan.npy", *flags, "--editable",
            "0:5,0:5,0:5", "-o", tmp_path / "c.scs")
    assert r.returncode == 2 and "(3, 4, 5) is NaN" in r.stderr


def test_more_shards_than_pages(tmp_path):
    """A split that leaves shards empty: they are still parts, the merged
    store and the manifest are the store, and an empty one is still
    required."""
    rng = np.random.default_rng(6)
    np.save(tmp_path / "c.npy", rng.uniform(0, 9, (6, 5, 7)))
    flags = ["--coeffs", tmp_path / "c.npy", "--size", "6x5", "--dir", "1,2,3", "--footprints",
             "pages", "--brick", "4"]
    run_ok("preprocess", *flags, "-o", tmp_path / "w.scs")
    parts = [tmp_path / f"p{k}" for k in range(1, 7)]
    outs = [run_ok("preprocess", *flags, "--shard", f"{k}/6", "-o", p).stdout
            for k, p in enumerate(parts, 1)]
    assert any("no pages" in o for o in outs)
    run_ok("merge", "-o", tmp_path / "m.scs", *parts)
    assert (tmp_path / "m.scs").read_bytes() == (tmp_path / "w.scs").read_bytes()
    run_ok("merge", "--manifest", "-o", tmp_path / "s.scm", *parts)
    for n in ("w.scs", "s.scm"):
        run_ok("render", "--store", tmp_path / n, "--coeffs", tmp_path / "c.npy", "--out",
               tmp_path / f"{n}.exr")
    assert (tmp_path / "w.scs.exr").read_bytes() == (tmp_path / "s.scm.exr").read_bytes()
    empty = next(p for p, o in zip(parts, outs) if "no pages" in o)
    r = run("merge", "-o", tmp_path / "x.scs", *[p for p in parts if p != empty])
    assert r.returncode == 2 and "5 of 6 shards given" in r.stderr
