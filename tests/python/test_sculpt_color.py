"""`splinecast sculpt` in colour: the frames of a coloured session (a
volume with a transfer function or a colour volume, a scene of
overlapping patches, a scene of patches with their own colour volumes) against the binding's full coloured render of the
coefficients the script leaves, and the refusals, which write nothing."""
import json
import re

import numpy as np
import pytest

import splinecast as sc
from cli import channels, run, run_ok

SCRIPT = """\
brush add 6 6 5 2.5 40
frame one
set 4 5 4 120
brush sub 7 6 6 1.8 15
frame two
"""


@pytest.fixture
def mesh(tmp_path):
    rng = np.random.default_rng(29)
    P = 100 * rng.random((10, 9, 8))
    np.save(tmp_path / "m.npy", P)
    (tmp_path / "edits.txt").write_text(SCRIPT)
    return P


def sigma_of(stderr):
    """The session's sigma as the run printed it (auto: the gray display's)."""
    return float(re.search(r"colour, sigma ([0-9.e+-]+)", stderr).group(1))


def close(frame, rgba, err):
    """Frame channels (float32) against a coloured render: rounding, or the
    two estimates where an adaptive choice fell the other way."""
    for k, name in enumerate("RGBA"):
        slack = 2e-6 + (2 * err if k < 3 else 0)
        assert np.all(np.abs(frame[name] - rgba[..., k]) <= slack), name
    assert np.all(frame["error"] >= 0)


def test_volume_with_a_colormap(tmp_path, mesh):
    frames = tmp_path / "f"
    r = run_ok("sculpt", "--coeffs", tmp_path / "m.npy", "--dir", "1,2,3", "--size", "40x36",
               "--edits", tmp_path / "edits.txt", "--frames", frames, "--png",
               "--colormap", "viridis", "--color-range", "0,140", "--background", "0,0.1,0.2",
               "--tol", "1e-8", "--out-coeffs", tmp_path / "out.npy")
    sigma = sigma_of(r.stderr)
    final = np.load(tmp_path / "out.npy")
    vol = sc.Volume(final)
    cam = vol.camera(40, 36, dir=(1, 2, 3))
    want, err = sc.render_color(vol, cam, colormap="viridis", value_range=(0, 140),
                                sigma=sigma, tol=1e-8, background=(0, 0.1, 0.2))
    two = channels(frames / "two.exr")
    close(two, want, err)
    assert np.abs(two["error"] - err).max() < 1e-9 + 1e-6 * err.max()
    one = channels(frames / "one.exr")
    assert np.abs(one["R"] - two["R"]).max() > 1e-3  # the edits between the frames show
    assert (frames / "two.png").exists() and (two["A"] > 0.3).sum() > 50
    # sigma given: the same frames as the binding's coloured session
    r = run_ok("sculpt", "--coeffs", tmp_path / "m.npy", "--dir", "1,2,3", "--size", "40x36",
               "--edits", tmp_path / "edits.txt", "--frames", tmp_path / "g", "--sigma", 0.02,
               "--colormap", "ct", "--color-range", "0,140")
    assert sigma_of(r.stderr) == 0.02
    with sc.Session.storeless(sc.Volume(mesh), cam) as s:
        s.set_color("ct", value_range=(0, 140), sigma=0.02)
        s.brush("add", (6, 6, 5), 2.5, 40)
        s.set([[4, 5, 4]], [120.0])
        s.brush("sub", (7, 6, 6), 1.8, 15)
        rgba, _ = s.color_image()
    g = channels(tmp_path / "g" / "two.exr")
    for k, name in enumerate("RGBA"):
        assert np.abs(g[name] - rgba[..., k]).max() < 1e-6


def test_volume_with_a_colour_volume(tmp_path, mesh):
    rng = np.random.default_rng(30)
    rgb = rng.random(mesh.shape + (3,))
    np.save(tmp_path / "rgb.npy", rgb)
    run_ok("sculpt", "--coeffs", tmp_path / "m.npy", "--dir", "-1,0.5,2", "--size", "32x30",
           "--edits", tmp_path / "edits.txt", "--frames", tmp_path / "f", "--sigma", 0.015,
           "--color-volume", tmp_path / "rgb.npy", "--out-coeffs", tmp_path / "out.npy")
    vol = sc.Volume(np.load(tmp_path / "out.npy"))
    cam = vol.camera(32, 30, dir=(-1, 0.5, 2))
    want, err = sc.render_color(vol, cam, color_volume=rgb, sigma=0.015)
    close(channels(tmp_path / "f" / "two.exr"), want, err)


def test_scene_of_overlapping_patches(tmp_path, mesh):
    rng = np.random.default_rng(31)
    B = 20 + 60 * rng.random((7, 7, 6))
    np.save(tmp_path / "b.npy", B)
    scene = {"patches": [{"coeffs": "m.npy"},
                         {"coeffs": "b.npy", "placement": [1, 0, 0, 4.5, 0, 1, 0, 1.5, 0, 0, 1,
                                                           1]}]}
    (tmp_path / "s.json").write_text(json.dumps(scene))
    (tmp_path / "se.txt").write_text("brush add 8 6 5 2 30\npatch 1\nadd 3 3 3 50\nframe end\n")
    r = run_ok("sculpt", "--scene", tmp_path / "s.json", "--dir", "1,0.4,0.3", "--size", "36x30",
               "--edits", tmp_path / "se.txt", "--frames", tmp_path / "f", "--colormap", "ct",
               "--color-range", "0,160", "--out-coeffs", tmp_path / "all.npy")
    sigma = sigma_of(r.stderr)
    flat = np.load(tmp_path / "all.npy")
    a, b = flat[:mesh.size].reshape(mesh.shape), flat[mesh.size:].reshape(B.shape)
    now = sc.Scene([sc.Volume(a), sc.Volume(b, placement=scene["patches"][1]["placement"])])
    cam = now.camera(36, 30, dir=(1, 0.4, 0.3))
    want, err = now.render_color(cam, colormap="ct", value_range=(0, 160), sigma=sigma)
    f = channels(tmp_path / "f" / "end.exr")
    for k, name in enumerate("RGBA"):  # (a scene session: the render's bits, as float32)
        assert np.abs(f[name] - want[..., k]).max() < 1e-6, name
    assert (f["A"] > 0.3).sum() > 50


def test_scene_with_patch_colour_volumes(tmp_path, mesh):
    """--patch-colors: two touching patches, each with its colour volume
    (the scene file's "color"); the final frame against Scene.render_color
    of the coefficients the script leaves, with the same colour volumes."""
    rng = np.random.default_rng(37)
    B = 20 + 60 * rng.random((7, 9, 8))
    np.save(tmp_path / "b.npy", B)
    ca, cb = rng.random(mesh.shape + (3,)), rng.random(B.shape + (3,))
    np.save(tmp_path / "ca.npy", ca)
    np.save(tmp_path / "cb.npy", cb)
    place = [1, 0, 0, 7, 0, 1, 0, 0, 0, 0, 1, 0]  # domains [0, 7] and [7, 11] along x
    scene = {"patches": [{"coeffs": "m.npy", "color": "ca.npy"},
                         {"coeffs": "b.npy", "color": "cb.npy", "placement": place}]}
    (tmp_path / "s.json").write_text(json.dumps(scene))
    (tmp_path / "se.txt").write_text("brush add 7 5 5 2 40\npatch 1\nadd 3 3 3 50\n"
                                     "frame end\n")
    r = run_ok("sculpt", "--scene", tmp_path / "s.json", "--dir", "1,0.4,0.3", "--size", "36x30",
               "--edits", tmp_path / "se.txt", "--frames", tmp_path / "f", "--patch-colors",
               "--out-coeffs", tmp_path / "all.npy")
    sigma = sigma_of(r.stderr)
    flat = np.load(tmp_path / "all.npy")
    a, b = flat[:mesh.size].reshape(mesh.shape), flat[mesh.size:].reshape(B.shape)
    assert not np.array_equal(a, mesh) and not np.array_equal(b, B)
    now = sc.Scene()
    now.add(sc.Volume(a), color=ca)
    now.add(sc.Volume(b, placement=place), color=cb)
    cam = now.camera(36, 30, dir=(1, 0.4, 0.3))
    want, err = now.render_color(cam, sigma=sigma)
    f = channels(tmp_path / "f" / "end.exr")
    for k, name in enumerate("RGBA"):  # (a scene session: the render's bits, as float32)
        assert np.abs(f[name] - want[..., k]).max() < 1e-6, name
    assert (f["A"] > 0.3).sum() > 50
    # refused: with a colormap, without --scene, a patch without one
    base = ["sculpt", "--edits", tmp_path / "se.txt", "--frames", tmp_path / "g"]
    r = run(*base, "--scene", tmp_path / "s.json", "--patch-colors", "--colormap", "ct")
    assert r.returncode == 2 and "give one of" in r.stderr, r.stderr
    r = run(*base, "--coeffs", tmp_path / "m.npy", "--patch-colors")
    assert r.returncode == 2 and "--patch-colors takes --scene" in r.stderr, r.stderr
    del scene["patches"][1]["color"]
    (tmp_path / "half.json").write_text(json.dumps(scene))
    r = run(*base, "--scene", tmp_path / "half.json", "--patch-colors")
    assert r.returncode != 0 and "patch 1 has no colour volume" in r.stderr, r.stderr
    assert not (tmp_path / "g").exists() or not any((tmp_path / "g").iterdir())


def test_refusals_write_nothing(tmp_path, mesh):
    base = ["sculpt", "--coeffs", tmp_path / "m.npy", "--edits", tmp_path / "edits.txt",
            "--frames", tmp_path / "f"]
    r = run(*base, "--colormap", "ct", "--color-volume", tmp_path / "m.npy")
    assert r.returncode == 2 and "one of --colormap, --color-volume" in r.stderr, r.stderr
    r = run(*base, "--tol", "1e-5")
    assert r.returncode == 2 and "one of --colormap, --color-volume" in r.stderr, r.stderr
    r = run(*base, "--color-volume", tmp_path / "m.npy")  # 3-D: not (nu, nv, nw, 3)
    assert r.returncode != 0 and "color-volume" in r.stderr, r.stderr
    (tmp_path / "s.json").write_text(json.dumps({"patches": [{"coeffs": "m.npy"}]}))
    r = run("sculpt", "--scene", tmp_path / "s.json", "--edits", tmp_path / "edits.txt",
            "--frames", tmp_path / "f", "--color-volume", tmp_path / "m.npy")
    assert r.returncode == 2 and "takes --colormap" in r.stderr, r.stderr
    before = (tmp_path / "edits.txt").read_bytes()  # a scene's script is an input too
    r = run("sculpt", "--scene", tmp_path / "s.json", "--edits", tmp_path / "edits.txt",
            "--frames", tmp_path / "f", "--colormap", "ct", "--out-coeffs", tmp_path / "edits.txt")
    assert r.returncode == 2 and "same file as the input" in r.stderr, r.stderr
    assert (tmp_path / "edits.txt").read_bytes() == before
    r = run(*base, "--colormap", tmp_path / "missing.csv")
    assert r.returncode == 2 and "sculpt: --colormap" in r.stderr, r.stderr
    assert not (tmp_path / "f").exists()
    # the colour's inputs are never written: a colour volume, a CSV map
    np.save(tmp_path / "rgb.npy", np.ones(mesh.shape + (3,)))
    (tmp_path / "map.csv").write_text("0,1,0,0\n100,0,0,1\n")
    for flag, path in (("--color-volume", "rgb.npy"), ("--colormap", "map.csv")):
        before = (tmp_path / path).read_bytes()
        r = run(*base, flag, tmp_path / path, "--out-coeffs", tmp_path / path)
        assert r.returncode == 2 and "same file as the input" in r.stderr, r.stderr
        r = run("render", "--coeffs", tmp_path / "m.npy", flag, tmp_path / path, "--png",
                tmp_path / path)
        assert r.returncode == 2 and "same file as the input" in r.stderr, r.stderr
        assert (tmp_path / path).read_bytes() == before


def test_store_session_in_colour(tmp_path, mesh):
    """On a store's view (its footprint table finds the touched rays; the
    colour is integrated from the coefficients) as storeless."""
    run_ok("preprocess", "--coeffs", tmp_path / "m.npy", "--dir", "1,2,3", "--size", "40x36",
           "-o", tmp_path / "s.scs")
    r = run_ok("sculpt", "--store", tmp_path / "s.scs", "--coeffs", tmp_path / "m.npy",
               "--edits", tmp_path / "edits.txt", "--frames", tmp_path / "f", "--colormap", "ct",
               "--out-coeffs", tmp_path / "out.npy")
    sigma = sigma_of(r.stderr)
    vol = sc.Volume(np.load(tmp_path / "out.npy"))
    want, err = sc.render_color(vol, vol.camera(40, 36, dir=(1, 2, 3)), colormap="ct",
                                value_range=(mesh.min(), mesh.max()), sigma=sigma)
    close(channels(tmp_path / "f" / "two.exr"), want, err)
