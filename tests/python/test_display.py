"""The display and shading planes against their documented formulas,
computed here from the EXR's own tau, A, N channels (read with the OpenEXR
package) and the camera direction, and the PNG bytes (read with Pillow)
against the display the EXR holds:

    Y = clamp(1 - exp(-sigma tau)), sigma auto = n / (3 sum |tau|) over A > 0,
        or clamp((tau - lo) / (hi - lo)) with --window lo,hi
    key light (default): l = normalise(-right + up + 2 (-d)) from the
        camera frame (right = normalise(d x +y), up = right x d), v = -d,
        h = normalise(l + v),
        shade = 0.15 + 0.7 max(0, N.l) + 0.15 max(0, N.h)^32 [N.l > 0]
    headlight (--light head): shade = 0.15 + 0.85 max(0, N . (-d))
    R,G,B = clamp(blend colour shade + (1 - blend) Y)   (shade 0 where no hit)
    PNG = round(255 clamp(RGB or Y, 0, 1))
"""
import os

import numpy as np
import pytest
from PIL import Image
from cli import channels as exr, run_ok as run  # noqa: E402
from compare import max_err  # noqa: E402

DIR = np.array([1.0, 2.0, 3.0]) / np.sqrt(14.0)


def auto_sigma(ch):
    m = ch["A"] > 0
    return m.sum() / (3.0 * np.abs(ch["tau"][m]).sum())


def key_light(d):
    right = np.cross(d, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, d)
    l = -right + up + 2 * (-d)
    return l / np.linalg.norm(l)


def shade_of(N, hit, light="key"):
    if light == "head":
        return np.where(hit, 0.15 + 0.85 * np.maximum(0, -(N @ DIR)), 0.0)
    l = key_light(DIR)
    h = l - DIR
    h /= np.linalg.norm(h)
    nl, nh = N @ l, N @ h
    spec = np.where(nl > 0, np.maximum(0, nh) ** 32, 0.0)
    return np.where(hit, 0.15 + 0.7 * np.maximum(0, nl) + 0.15 * spec, 0.0)


def check_display(ch, sigma, blend, shaded, light="key", window=None, color=(1, 1, 1)):
    if window is None:
        Y = np.clip(1 - np.exp(-sigma * ch["tau"]), 0, 1)
    else:
        Y = np.clip((ch["tau"] - window[0]) / (window[1] - window[0]), 0, 1)
    assert np.all(np.isfinite(ch["Y"]))
    assert max_err(ch["Y"], Y) <= 1e-6
    if not shaded:
        return Y
    N = np.stack([ch["N.X"], ch["N.Y"], ch["N.Z"]], -1)
    hit = np.linalg.norm(N, axis=-1) > 0.5
    assert hit.sum() > 20 and (~hit & (ch["A"] > 0)).sum() > 20  # both kinds of pixel
    shade = shade_of(N, hit, light)
    rgb = None
    for k, c in enumerate(("R", "G", "B")):
        want = np.clip(blend * color[k] * shade + (1 - blend) * Y, 0, 1)
        assert max_err(ch[c], want) <= 2e-6, c
        rgb = want if rgb is None else rgb
    return rgb


def png_matches(path, want):
    got = np.asarray(Image.open(path), dtype=np.int64)
    if got.ndim == 3:
        assert np.array_equal(got[..., 0], got[..., 1]) and np.array_equal(got[..., 0], got[..., 2])
        got = got[..., 0]
    ref = np.floor(np.clip(want, 0, 1) * 255 + 0.5).astype(np.int64)
    # float32 rounding at exact halves may differ by one step
    assert got.shape == ref.shape and max_err(got, ref) <= 1
    assert (got == ref).mean() > 0.99


@pytest.fixture
def vol(tmp_path):
    g = np.linspace(-1, 1, 16)
    x, y, z = np.meshgrid(g, g, g, indexing="ij")
    P = 100 * np.exp(-3 * (x**2 + y**2 + z**2)) + 5 * np.sin(7 * x)  # a blob, some texture
    np.save(tmp_path / "v.npy", P)
    return tmp_path / "v.npy"


@pytest.mark.parametrize("blend", [0.7, 0.3, 1.0])
def test_shaded_render_display_formulas(tmp_path, vol, blend):
    run("render", "--coeffs", vol, "--dir", "1,2,3", "--size", "48x40", "--iso", "60",
        "--blend", blend, "--out", tmp_path / "s.exr", "--png", tmp_path / "s.png")
    ch = exr(tmp_path / "s.exr")
    rgb = check_display(ch, auto_sigma(ch), blend, True)
    png_matches(tmp_path / "s.png", rgb)


def test_headlight_window_and_colour(tmp_path, vol):
    """--light head is the paper's headlight; --window maps tau linearly;
    --color tints the lit surface channel by channel."""
    run("render", "--coeffs", vol, "--dir", "1,2,3", "--size", "48x40", "--iso", "60",
        "--light", "head", "--out", tmp_path / "h.exr")
    ch = exr(tmp_path / "h.exr")
    check_display(ch, auto_sigma(ch), 0.7, True, light="head")
    run("render", "--coeffs", vol, "--dir", "1,2,3", "--size", "48x40", "--iso", "60",
        "--window", "50,600", "--color", "1,0.5,0.25", "--out", tmp_path / "w.exr")
    ch = exr(tmp_path / "w.exr")
    assert ch["tau"].min() < 50 and ch["tau"].max() > 600  # both clamps are exercised
    check_display(ch, None, 0.7, True, window=(50, 600), color=(1, 0.5, 0.25))


def test_transparent_render_and_explicit_sigma(tmp_path, vol):
    run("render", "--coeffs", vol, "--dir", "1,2,3", "--size", "40x40", "--out",
        tmp_path / "t.exr", "--png", tmp_path / "t.png")
    ch = exr(tmp_path / "t.exr")
    Y = check_display(ch, auto_sigma(ch), 0.7, False)
    png_matches(tmp_path / "t.png", Y)
    run("render", "--coeffs", vol, "--dir", "1,2,3", "--size", "40x40", "--sigma", "0.002",
        "--out", tmp_path / "u.exr")
    check_display(exr(tmp_path / "u.exr"), 0.002, 0.7, False)


def test_scene_shading_formulas(tmp_path, vol):
    (tmp_path / "s.json").write_text(
        '{"patches": [{"coeffs": "v.npy"}, {"coeffs": "v.npy", "placement": '
        '{"translate": [14, 0, 0]}}]}')
    run("render", "--scene", tmp_path / "s.json", "--dir", "1,2,3", "--size", "64x40", "--iso",
        "60", "--out", tmp_path / "sc.exr", "--png", tmp_path / "sc.png")
    ch = exr(tmp_path / "sc.exr")
    png_matches(tmp_path / "sc.png", check_display(ch, auto_sigma(ch), 0.7, True))


def test_sculpt_frames_display_formulas(tmp_path, vol):
    script = tmp_path / "e.txt"
    script.write_text("frame a\nbrush add 8 8 8 3 40\nframe b\n")
    run("sculpt", "--coeffs", vol, "--dir", "1,2,3", "--size", "40x40", "--iso", "60",
        "--blend", "0.5", "--edits", script, "--frames", tmp_path / "f", "--png")
    a = exr(tmp_path / "f" / "a.exr")
    sigma = auto_sigma(a)  # fixed from the first image for every frame
    for name in ("a", "b"):
        ch = exr(tmp_path / "f" / f"{name}.exr")
        png_matches(tmp_path / "f" / f"{name}.png", check_display(ch, sigma, 0.5, True))
