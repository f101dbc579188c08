"""Scenes in colour: two touching patches of random coefficients against
mpmath along sampled rays (the light of the nearer patch, then the farther
one's dimmed by the nearer one's depth), the mirrored view differs, the CLI
equals the binding, colour volumes are refused; two overlapping patches
(q adds, knots of each cutting the other's) against mpmath; coloured
scene sessions after edits."""
import json
import math

import numpy as np
import pytest

import reference as ref
import splinecast as sc
from test_color import mp_pixel

pytestmark = pytest.mark.skipif(not sc.have_scenes, reason="built without scenes")

SIGMA = 0.012


def pl(t):
    """The placement translating a patch by t."""
    return [1, 0, 0, t[0], 0, 1, 0, t[1], 0, 0, 1, t[2]]


def two_touching(tmp_path=None):
    """Patch a's domain at world [0, 5] x [0, 4] x [0, 4], patch b's at
    [5, 9] x [0, 4] x [0, 4] (translations only): they share the face x = 5."""
    rng = np.random.default_rng(21)
    A = 20 + 60 * rng.uniform(size=(8, 7, 7))
    B = 30 + 50 * rng.uniform(size=(7, 7, 7))
    ta, tb = np.array([-3.0, -3, -3]), np.array([2.0, -3, -3])
    if tmp_path is not None:
        np.save(tmp_path / "a.npy", A)
        np.save(tmp_path / "b.npy", B)
        scene = {"patches": [{"coeffs": "a.npy", "placement": pl(ta)},
                             {"coeffs": "b.npy", "placement": pl(tb)}]}
        (tmp_path / "two.json").write_text(json.dumps(scene))
    scene = sc.Scene([sc.Volume(A, 4, "valid", pl(ta)), sc.Volume(B, 4, "valid", pl(tb))])
    return scene, [(A, ta), (B, tb)]


def reference_pixel(patches, cam, col, row, q, rgb, background):
    """mpmath: each patch's chord in the order the ray meets them, the
    farther one's light times exp(-sigma tau) of the nearer ones."""
    o, d, smin = cam.ray(col, row)
    chords = []
    for P, t in patches:
        lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
        ch = ref.clip(lo, hi, np.array(o) - t, d, smin)
        if ch is not None:
            chords.append((ch[0], P, np.array(o) - t, ch))
    chords.sort(key=lambda c: c[0])
    out, tau = np.zeros(3), 0.0
    for _, P, ol, ch in chords:
        light, t = mp_pixel(P, ol, d, ch, SIGMA, q, rgb)
        out += math.exp(-SIGMA * tau) * np.array(light)
        tau += t
    return out + np.array(background) * math.exp(-SIGMA * tau), tau, len(chords)


def test_two_touching_patches_against_mpmath():
    scene, patches = two_touching()
    values = np.concatenate([P.ravel() for P, _ in patches])
    q, rgb, _ = sc.transfer("viridis", values)
    bg = (0.1, 0.0, 0.3)
    tol = 1e-8
    images = {}
    for side in (1, -1):
        cam = scene.camera(24, 20, dir=(side, 0.3 * side, 0.2))
        img, err = scene.render_color(cam, colormap="viridis", sigma=SIGMA, tol=tol,
                                      background=bg, ray_setup="plain")
        images[side] = img
        both = 0
        pixels = ((12, 10), (8, 9)) if side == 1 else ((12, 10),)  # (mpmath: 10 s a pixel)
        for col, row in pixels:
            want, tau, n = reference_pixel(patches, cam, col, row, q, rgb, bg)
            both += n == 2
            got = img[row, col]
            assert abs(got[3] - (1 - math.exp(-SIGMA * tau))) < 1e-13
            assert np.abs(got[:3] - want).max() <= 2 * tol * np.abs(want).max() + 1e-15, \
                (side, col, row, got, want)
            assert np.abs(got[:3] - want).max() <= 10 * err[row, col] + 1e-15
        assert both == len(pixels)  # the sampled rays cross the shared face
    # front to back: the view from the other side is another image (only
    # 1 - T, the depth's, is the same along the same lines)
    assert np.abs(images[1][..., :3] - images[-1][..., :3]).max() > 1e-2


def test_cli_scene_colour_equals_binding_and_refusals(tmp_path):
    from cli import channels, run, run_ok  # noqa: PLC0415
    scene, _ = two_touching(tmp_path)
    flags = ["render", "--scene", tmp_path / "two.json", "--dir", "1,0.3,0.2", "--size",
             "24x20", "--colormap", "ct", "--sigma", SIGMA, "--background", "0,0.2,0"]
    r = run_ok(*flags, "--out", tmp_path / "c.exr", "--png", tmp_path / "c.png")
    assert "2 patches, in colour" in r.stderr, r.stderr
    ch = channels(tmp_path / "c.exr")
    cam = scene.camera(24, 20, dir=(1, 0.3, 0.2))
    img, err = scene.render_color(cam, colormap="ct", sigma=SIGMA, background=(0, 0.2, 0))
    for k, name in enumerate("RGBA"):
        assert np.abs(ch[name] - img[..., k]).max() < 1e-6  # float32 channels
    assert np.abs(ch["error"] - err).max() < 1e-9 and (img[..., 3] > 0.3).sum() > 50
    # sigma auto: the gray display's, from the scene's transparent render
    auto = [f for f in flags if f not in ("--sigma", SIGMA)]
    r = run_ok(*auto, "--out", tmp_path / "auto.exr")
    assert "sigma auto = " in r.stderr and "2 patches, in colour" in r.stderr, r.stderr
    # refused, naming why, and nothing written
    r = run(*flags[:7], "--color-volume", tmp_path / "a.npy", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "takes --colormap" in r.stderr, r.stderr
    r = run(*flags, "--iso", "50", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "--colormap" in r.stderr
    assert not (tmp_path / "x.exr").exists()
    # overlapping patches render (q adds there), the CLI as the binding
    over = json.loads((tmp_path / "two.json").read_text())
    over["patches"][1]["placement"][3] = 1.0  # b's domain from x = 4: inside a's
    (tmp_path / "over.json").write_text(json.dumps(over))
    run_ok("render", "--scene", tmp_path / "over.json", "--dir", "1,0.3,0.2", "--size", "24x20",
           "--colormap", "ct", "--sigma", SIGMA, "--out", tmp_path / "over.exr")
    oscene = sc.Scene(tmp_path / "over.json")
    ocam = oscene.camera(24, 20, dir=(1, 0.3, 0.2))
    oimg, _ = oscene.render_color(ocam, colormap="ct", sigma=SIGMA)
    och = channels(tmp_path / "over.exr")
    for k, name in enumerate("RGBA"):
        assert np.abs(och[name] - oimg[..., k]).max() < 1e-6
    assert (oimg[..., 3] > 0.3).sum() > 50


def test_overlapping_patches_against_mpmath():
    """Patch b placed half a cell off a's knots in x and y, overlapping a on
    x in [3.5, 5]: where both hold a point their q add, on pieces cut at
    both meshes' knots. Rays through the overlap against mpmath."""
    rng = np.random.default_rng(23)
    A = 20 + 60 * rng.uniform(size=(8, 7, 7))
    B = 30 + 50 * rng.uniform(size=(7, 7, 7))
    ta, tb = np.array([-3.0, -3, -3]), np.array([0.5, -2.5, -3])
    scene = sc.Scene([sc.Volume(A, 4, "valid", pl(ta)), sc.Volume(B, 4, "valid", pl(tb))])
    q, rgb, _ = sc.transfer("viridis", np.concatenate([A.ravel(), B.ravel()]), 20, 140)
    cam = scene.camera(24, 20, dir=(1, 0.3, 0.2))
    bg, tol = (0.1, 0.0, 0.3), 1e-8
    img, err = scene.render_color(cam, colormap="viridis", value_range=(20, 140), sigma=SIGMA,
                                  tol=tol, background=bg, ray_setup="plain")
    checked = 0
    for col, row in ((12, 10), (9, 11), (15, 8)):
        o, d, smin = cam.ray(col, row)
        spans = []
        for P, t in ((A, ta), (B, tb)):
            lo, hi = ref.domain_box(P.shape, (4, 4, 4), "valid")
            spans.append(ref.clip(lo, hi, np.array(o) - t, d, smin))
        if None in spans or min(spans[0][1], spans[1][1]) - max(spans[0][0], spans[1][0]) < 0.3:
            continue  # not through the overlap
        ch = (min(spans[0][0], spans[1][0]), max(spans[0][1], spans[1][1]))
        light, tau = mp_pixel(None, None, d, ch, SIGMA, q, rgb,
                              parts=[(A, np.array(o) - ta), (B, np.array(o) - tb)])
        want = np.array(light) + np.array(bg) * math.exp(-SIGMA * tau)
        got = img[row, col]
        assert abs(got[3] - (1 - math.exp(-SIGMA * tau))) < 1e-13
        assert np.abs(got[:3] - want).max() <= 2 * tol * np.abs(want).max() + 1e-15, \
            (col, row, got, want)
        assert np.abs(got[:3] - want).max() <= 10 * err[row, col] + 1e-15
        checked += 1
    assert checked >= 2


def test_scene_session_in_colour_follows_edits():
    """A storeless scene session in colour: after a brush across the shared
    face and an edit, color_image() is Scene.render_color of the current
    coefficients, and a pixel whose ray crosses both patches matches mpmath;
    refusals keep the colour, None turns it off."""
    scene, patches = two_touching()
    cam = scene.camera(24, 20, dir=(1, 0.3, 0.2))
    values = np.concatenate([P.ravel() for P, _ in patches])
    lo, hi = float(values.min()), float(values.max()) + 40
    q, rgb, _ = sc.transfer("viridis", values, lo, hi)
    bg, tol = (0.1, 0.0, 0.3), 1e-8
    with sc.SceneSession.storeless(scene, cam, table_nodes=-1) as ses:
        with pytest.raises(sc.Error, match="no colour"):
            ses.color_image()
        ses.set_color("viridis", value_range=(lo, hi), sigma=SIGMA, tol=tol, background=bg)
        before, _ = ses.color_image()
        ses.brush("add", (5.0, 2.0, 2.0), 1.5, 40.0)  # the shared face, both patches
        ses.add(1, [[3, 3, 3]], [-15.0])
        got, err = ses.color_image()
        a, b = ses.coeffs(0).copy(), ses.coeffs(1).copy()
        assert (a != patches[0][0]).sum() > 3 and (b != patches[1][0]).sum() > 3
        now = sc.Scene([sc.Volume(a, 4, "valid", scene.patch(0)["placement"]),
                        sc.Volume(b, 4, "valid", scene.patch(1)["placement"])])
        full, full_err = now.render_color(cam, colormap="viridis", value_range=(lo, hi),
                                          sigma=SIGMA, tol=tol, background=bg,
                                          ray_setup="plain")
        np.testing.assert_array_equal(got, full)
        np.testing.assert_array_equal(err, full_err)
        changed = np.abs(got - before).max(axis=2) > 1e-9
        assert 5 < changed.sum() < changed.size  # the edits' rays only
        # a changed pixel against mpmath, on the edited coefficients
        rows, cols = np.nonzero(changed)
        col, row = int(cols[len(cols) // 2]), int(rows[len(rows) // 2])
        want, tau, n = reference_pixel([(a, patches[0][1]), (b, patches[1][1])], cam, col, row,
                                       q, rgb, bg)
        assert n == 2, (col, row)
        assert np.abs(got[row, col, :3] - want).max() <= 2 * tol * np.abs(want).max() + 1e-15
        # a rectangle reads the same pixels
        part, _ = ses.color_image((3, 4, 17, 12))
        np.testing.assert_array_equal(part, got[4:12, 3:17])
        # refusals keep the colour
        with pytest.raises(sc.Error):
            ses.set_color("viridis", sigma=-1.0)
        np.testing.assert_array_equal(ses.color_image()[0], got)
        ses.set_color(None)
        with pytest.raises(sc.Error, match="no colour"):
            ses.color_image()


def test_patch_colour_volumes(tmp_path):
    """Each patch its own colour volume: a volume and its colour volume
    split at the knot x = 7 into two touching patches render as the whole
    volume with its colour volume (within the two estimates); a scene file's
    "color" through the CLI (--patch-colors) as through the binding; what
    is refused, and outputs never written over a colour input."""
    from cli import channels, run, run_ok  # noqa: PLC0415
    rng = np.random.default_rng(33)
    P = 10 + 70 * rng.random((12, 9, 8))
    RGB = rng.random((12, 9, 8, 3))
    whole = sc.Volume(P)
    cam = whole.camera(30, 26, dir=(1, 0.4, 0.7))
    want, werr = sc.render_color(whole, cam, color_volume=RGB, sigma=0.02, tol=1e-9)
    scene = sc.Scene()
    scene.add(sc.Volume(np.ascontiguousarray(P[:7])), color=RGB[:7])
    scene.add(sc.Volume(np.ascontiguousarray(P[4:]), placement=pl([4, 0, 0])), color=RGB[4:])
    assert scene.has_color(0) and scene.has_color(1)
    np.testing.assert_array_equal(scene.patch_color(1), RGB[4:])
    assert sc.Scene([whole]).patch_color(0) is None
    got, gerr = scene.render_color(cam, sigma=0.02, tol=1e-9, ray_setup="plain")
    assert np.all(np.abs(got[..., :3] - want[..., :3]) <= (werr + gerr)[..., None] + 1e-12)
    assert np.abs(got[..., 3] - want[..., 3]).max() < 1e-12 and want[..., 3].max() > 0.3
    # the same scene from a file
    np.save(tmp_path / "a.npy", P[:7])
    np.save(tmp_path / "b.npy", P[4:])
    np.save(tmp_path / "ca.npy", RGB[:7])
    np.save(tmp_path / "cb.npy", RGB[4:])
    doc = {"patches": [{"coeffs": "a.npy", "color": "ca.npy"},
                       {"coeffs": "b.npy", "color": "cb.npy", "placement": pl([4, 0, 0])}]}
    (tmp_path / "c.json").write_text(json.dumps(doc))
    fscene = sc.Scene(tmp_path / "c.json")
    img, _ = fscene.render_color(cam, sigma=0.02, tol=1e-9)
    np.testing.assert_array_equal(img, got)
    flags = ["render", "--scene", tmp_path / "c.json", "--dir", "1,0.4,0.7", "--size", "30x26",
             "--sigma", 0.02, "--tol", 1e-9]
    run_ok(*flags, "--patch-colors", "--out", tmp_path / "c.exr")
    ch = channels(tmp_path / "c.exr")
    for k, name in enumerate("RGBA"):
        assert np.abs(ch[name] - img[..., k]).max() < 1e-6
    # refused, naming why
    r = run(*flags, "--patch-colors", "--colormap", "ct", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "--colormap or --patch-colors" in r.stderr, r.stderr
    r = run("render", "--coeffs", tmp_path / "a.npy", "--patch-colors", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "--patch-colors takes --scene" in r.stderr, r.stderr
    before = (tmp_path / "cb.npy").read_bytes()
    r = run(*flags, "--patch-colors", "--out", tmp_path / "cb.npy")
    assert r.returncode == 2 and "same file as the input" in r.stderr, r.stderr
    assert (tmp_path / "cb.npy").read_bytes() == before
    del doc["patches"][1]["color"]
    (tmp_path / "half.json").write_text(json.dumps(doc))
    r = run("render", "--scene", tmp_path / "half.json", "--patch-colors", "--out",
            tmp_path / "x.exr")
    assert r.returncode == 2 and "patch 1 has no colour volume" in r.stderr, r.stderr
    doc["patches"][1]["color"] = "ca.npy"  # patch 0's shape: not patch 1's mesh
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    r = run("render", "--scene", tmp_path / "bad.json", "--patch-colors", "--out",
            tmp_path / "x.exr")
    assert r.returncode != 0 and "patches[1].color: shape (7, 9, 8, 3)" in r.stderr, r.stderr
    assert not (tmp_path / "x.exr").exists()
    # overlapping patches take a transfer function
    over = sc.Scene()
    over.add(sc.Volume(P), color=RGB)
    over.add(sc.Volume(P, placement=pl([2, 0, 0])), color=RGB)
    with pytest.raises(sc.Error, match="overlap"):
        over.render_color(cam)


def test_scene_session_with_patch_colour_volumes():
    """A scene session whose patches emit their colour volumes
    (patch_colors=True): a volume and its colour volume split at the knot
    x = 7 into two touching patches. Brushes across the seam change both
    patches' copies of the shared coefficients alike, so the session's
    colour stays that of a volume session over the whole volume with its
    colour volume and the same brushes (within the two estimates); it is
    Scene.render_color of the current coefficients with those colour
    volumes to the bit; refusals name why."""
    rng = np.random.default_rng(35)
    P = 10 + 70 * rng.random((12, 9, 8))
    RGB = rng.random((12, 9, 8, 3))
    whole = sc.Volume(P)
    cam = whole.camera(30, 26, dir=(1, 0.4, 0.7))
    kw = dict(sigma=0.02, tol=1e-9)
    scene = sc.Scene()
    scene.add(sc.Volume(np.ascontiguousarray(P[:7])), color=RGB[:7])
    scene.add(sc.Volume(np.ascontiguousarray(P[4:]), placement=pl([4, 0, 0])), color=RGB[4:])
    brushes = [("add", (7.0, 4.5, 4.0), 2.0, 30.0), ("sub", (8.5, 4.0, 5.0), 1.5, 20.0)]
    with sc.Session.storeless(whole, cam) as vs, \
            sc.SceneSession.storeless(scene, cam) as ss:
        vs.set_color(color_volume=RGB, **kw)
        ss.set_color(patch_colors=True, **kw)
        before, _ = ss.color_image()
        for op, at, r, a in brushes:
            vs.brush(op, at, r, a)
            ss.brush(op, at, r, a)
        want, werr = vs.color_image()
        got, gerr = ss.color_image()
        assert np.abs(got - before).max() > 1e-3  # the brushes show
        assert np.all(np.abs(got - want) <= (werr + gerr)[..., None] + 1e-12)
        a, b = ss.coeffs(0).copy(), ss.coeffs(1).copy()
        np.testing.assert_array_equal(a[4:], b[:3])  # the shared coefficients alike
        now = sc.Scene()
        now.add(sc.Volume(a), color=RGB[:7])
        now.add(sc.Volume(b, placement=pl([4, 0, 0])), color=RGB[4:])
        full, full_err = now.render_color(cam, ray_setup="plain", **kw)
        np.testing.assert_array_equal(got, full)
        np.testing.assert_array_equal(gerr, full_err)
        with pytest.raises(ValueError, match="not both"):
            ss.set_color("viridis", patch_colors=True)
    bare = sc.Scene([sc.Volume(P)])
    with sc.SceneSession.storeless(bare, cam) as ss:
        with pytest.raises(sc.Error, match="patch 0 has no colour volume"):
            ss.set_color(patch_colors=True)
