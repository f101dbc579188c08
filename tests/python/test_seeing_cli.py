"""The CLI surfaces for seeing data (docs/shading.md): --mip/--minip EXR
channels against the library's exact extremum, --iso auto against
scikit-image's Otsu threshold, a level no ray reaches reported on stderr,
--iso-below, --frame content and --zoom, and the flags' errors."""
import re

import numpy as np
import pytest

import splinecast as sc
from cli import channels, run, run_ok


@pytest.fixture
def blob(tmp_path):
    g = np.linspace(-1, 1, 18)
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    P = 100 * np.exp(-4 * ((x - 0.2) ** 2 + y**2 + (z + 0.1) ** 2)) + 3 * np.cos(5 * x)
    np.save(tmp_path / "b.npy", P)
    return tmp_path / "b.npy", P


def test_mip_channels_match_the_library(tmp_path, blob):
    path, P = blob
    for flag, name, which in (("--mip", "MIP", "max"), ("--minip", "MINIP", "min")):
        out = tmp_path / f"{name}.exr"
        run_ok("render", "--coeffs", path, "--dir", "1,2,3", "--size", "30x26", flag,
               "--out", out, "--png", tmp_path / f"{name}.png")
        ch = channels(out)
        assert {name, name + ".Z", "Z", "tau", "Y", "A"} <= set(ch)
        vol = sc.Volume(P)
        cam = vol.camera(30, 26, dir=(1, 2, 3))
        img = sc.render(vol, cam, mip=which == "max", minip=which == "min")
        inside = img.alpha > 0
        assert np.abs(ch[name] - img.extremum.astype(np.float32))[inside].max() == 0
        assert np.array_equal(ch["Z"], ch[name + ".Z"])
        e = img.extremum[inside]
        want = np.where(inside, (img.extremum - e.min()) / (e.max() - e.min()), 0)
        assert np.abs(ch["Y"] - want).max() <= 1e-6  # the MIP over its own range
        # with a window: linear, clamped
        run_ok("render", "--coeffs", path, "--dir", "1,2,3", "--size", "30x26", flag,
               "--window", "10,60", "--out", tmp_path / "w.exr")
        yw = channels(tmp_path / "w.exr")["Y"]
        want = np.where(inside, np.clip((img.extremum - 10) / 50, 0, 1), 0)
        assert np.abs(yw - want).max() <= 1e-6


def test_iso_auto_is_otsu_of_the_coefficients(tmp_path, blob):
    skf = pytest.importorskip("skimage.filters")
    path, P = blob
    r = run_ok("render", "--coeffs", path, "--size", "24x24", "--iso", "auto", "--out",
               tmp_path / "a.exr")
    m = re.search(r"iso auto = (\S+) \(Otsu", r.stderr)
    assert m, r.stderr
    want = skf.threshold_otsu(P.ravel())
    assert float(m.group(1)) == pytest.approx(want, rel=1e-8)
    hit = np.isfinite(channels(tmp_path / "a.exr")["Z"])
    assert hit.sum() > 50


def test_unreachable_level_is_reported(tmp_path, blob):
    path, P = blob
    r = run("render", "--coeffs", path, "--size", "16x16", "--iso", "1e9", "--out",
            tmp_path / "x.exr")
    assert r.returncode == 0 and "reach" in r.stderr and "1e+09" in r.stderr, r.stderr
    lo, hi = re.search(r"\[(\S+), (\S+)\]", r.stderr).groups()
    assert float(lo) == pytest.approx(P.min()) and float(hi) == pytest.approx(P.max())
    r = run("render", "--coeffs", path, "--size", "16x16", "--iso", "50", "--out",
            tmp_path / "y.exr")
    assert "reach" not in r.stderr


def test_iso_below_on_the_cli_is_iso_on_the_negation(tmp_path, blob):
    path, P = blob
    np.save(tmp_path / "neg.npy", -P)
    run_ok("render", "--coeffs", path, "--dir", "1,-1,2", "--size", "24x20", "--iso", "40",
           "--out", tmp_path / "a.exr")
    run_ok("render", "--coeffs", tmp_path / "neg.npy", "--dir", "1,-1,2", "--size", "24x20",
           "--iso-below", "-40", "--out", tmp_path / "b.exr")
    a, b = channels(tmp_path / "a.exr"), channels(tmp_path / "b.exr")
    for c in ("Z", "N.X", "N.Y", "N.Z"):  # (R, G, B blend in tau, negated too)
        assert np.array_equal(a[c], b[c]), c


def test_frame_content_and_zoom(tmp_path):
    P = np.zeros((30, 30, 30))
    P[10:14, 12:15, 9:12] = 100
    np.save(tmp_path / "s.npy", P)
    base = ["render", "--coeffs", tmp_path / "s.npy", "--axis", "+z", "--size", "32x32"]
    run_ok(*base, "--out", tmp_path / "d.exr")
    run_ok(*base, "--frame", "content=50", "--out", tmp_path / "c.exr")
    run_ok(*base, "--iso", "50", "--frame", "content", "--out", tmp_path / "i.exr")
    run_ok(*base, "--zoom", "2", "--out", tmp_path / "z.exr")
    cover = {k: (channels(tmp_path / f"{k}.exr")["tau"] > 1e-9).mean() for k in "dciz"}
    assert cover["c"] > 8 * cover["d"] and cover["i"] == pytest.approx(cover["c"])
    assert cover["z"] == pytest.approx(4 * cover["d"], rel=0.25)


@pytest.mark.parametrize("args, msg", [
    (["--iso", "50", "--iso-below", "40"], "not both"),
    (["--mip", "--minip"], "not both"),
    (["--caps", "maybe"], "on or off"),
    (["--light", "0,0,0"], "non-zero"),
    (["--light", "sun"], "head"),
    (["--specular", "-1"], "negative"),
    (["--window", "5,5"], "LO < HI"),
    (["--frame", "all"], "content"),
    (["--zoom", "0"], "positive"),
    (["--color", "1,0"], "r,g,b"),
    (["--iso", "high"], "auto"),
])
def test_bad_seeing_flags(tmp_path, blob, args, msg):
    r = run("render", "--coeffs", blob[0], "--size", "8x8", *args, "--out", tmp_path / "o.exr")
    assert r.returncode == 2 and msg in r.stderr, r.stderr
    assert not (tmp_path / "o.exr").exists()


def test_sculpt_keeps_the_lighting_and_refuses_mip(tmp_path, blob):
    path, P = blob
    (tmp_path / "e.txt").write_text("brush add 10 10 10 3 30\nframe a\n")
    r = run("sculpt", "--coeffs", path, "--size", "16x16", "--mip", "--edits",
            tmp_path / "e.txt", "--frames", tmp_path / "f")
    assert r.returncode == 2 and "render" in r.stderr
    run_ok("sculpt", "--coeffs", path, "--size", "20x20", "--dir", "1,2,3", "--iso-below", "20",
           "--light", "1,1,1", "--specular", "0.5,8", "--edits", tmp_path / "e.txt", "--frames",
           tmp_path / "f")
    P2 = P.copy()
    with sc.Session.storeless(sc.Volume(P2), sc.Volume(P2).camera(20, 20, dir=(1, 2, 3)),
                              iso_below=20, light=(1, 1, 1), specular=(0.5, 8)) as s:
        s.brush("add", (10, 10, 10), 3, 30)
        want = s.image()
        ch = channels(tmp_path / "f" / "a.exr")
        assert np.array_equal(ch["Z"], want.z.astype(np.float32))
        assert np.abs(ch["N.X"] - want.normal[..., 0]).max() <= 1e-7


def test_fit_and_info_print_levels(tmp_path):
    """The percentile summary and Otsu's threshold of the coefficients, as
    numpy and scikit-image compute them on the written array."""
    skf = pytest.importorskip("skimage.filters")
    S = np.random.default_rng(8).normal(50, 20, (9, 10, 11)).astype(np.float32)
    np.save(tmp_path / "s.npy", S)
    outs = [run_ok("fit", tmp_path / "s.npy", "-o", tmp_path / "v.json").stdout,
            run_ok("info", tmp_path / "v.json").stdout]
    C = np.load(tmp_path / "v.npy")
    want = np.percentile(C, [0, 1, 5, 25, 50, 75, 95, 99, 100])
    for out in outs:
        m = re.search(r"values\s+min (\S+)  p1 (\S+)  p5 (\S+)  p25 (\S+)  median (\S+)  "
                      r"p75 (\S+)  p95 (\S+)  p99 (\S+)  max (\S+)", out)
        assert m, out
        assert np.allclose([float(x) for x in m.groups()], want, rtol=1e-5)
        t = float(re.search(r"Otsu's threshold (\S+)", out).group(1))
        assert t == pytest.approx(skf.threshold_otsu(C.ravel()), rel=1e-5)
