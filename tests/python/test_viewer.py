"""The browser viewer (python -m splinecast.viewer), in a real browser:
Debian's chromium driven by Playwright.  The canvas against `splinecast
render --png` byte for byte, strokes against `splinecast sculpt`, exact
undo, the token, Host and Origin checks, malformed messages, and one
orbit and one stroke with the real mouse."""
import asyncio
import json
import os
import select
import shutil
import subprocess
import sys

import numpy as np
import pytest

from cli import run_ok

aiohttp = pytest.importorskip("aiohttp")
pw = pytest.importorskip("playwright.sync_api")
CHROMIUM = shutil.which("chromium")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")

VIEW = ["--iso", "50", "--dir", "1,2,3", "--size", "160x128", "--blend", "0.6",
        "--color", "1,0.8,0.6"]


@pytest.fixture(scope="module")
def chair(tmp_path_factory):
    """The built-in chair at 40^3 (from `splinecast demo`)."""
    d = tmp_path_factory.mktemp("chair")
    run_ok("demo", "--mesh", "40", "--size", "64x64", "--out-dir", str(d / "demo"))
    path = d / "chair.npy"
    shutil.copy(d / "demo" / "chair.npy", path)
    return path


class Viewer:
    """A viewer process; its URL from the first line it prints."""

    def __init__(self, args, cwd):
        env = dict(os.environ)
        self.proc = subprocess.Popen([sys.executable, "-m", "splinecast.viewer", *args,
                                      "--no-browser"], cwd=cwd, env=env, text=True,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        ready, _, _ = select.select([self.proc.stdout], [], [], 60)
        line = self.proc.stdout.readline() if ready else ""
        if not line.startswith("viewer: http://127.0.0.1:"):
            self.proc.kill()
            raise AssertionError(f"first line {line!r}; stderr: {self.proc.stderr.read()}")
        self.url = line.split(" ", 1)[1].strip()
        self.base, self.token = self.url.split("/?token=")
        self.port = int(self.base.rsplit(":", 1)[1])

    def close(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


@pytest.fixture(scope="module")
def browser():
    with pw.sync_playwright() as p:
        # the browser without what a sanitizer run preloads into Python
        env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS")}
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"], env=env,
                              timeout=60000)
        yield b
        b.close()


def open_page(browser, viewer, viewport=None):
    page = browser.new_page(viewport=viewport or {"width": 900, "height": 500})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(viewer.url)
    page.evaluate("window.splinecastViewer.ready()")
    page.errors = errors
    return page


def canvas(page, cid="view"):
    """The canvas's RGBA bytes as (h, w, 4)."""
    w, h, data = page.evaluate("""(id) => { const c = document.getElementById(id);
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        return [c.width, c.height, Array.from(d)]; }""", cid)
    return np.array(data, dtype=np.uint8).reshape(h, w, 4)


def orbit_drag(page, x, y):
    """An orbit with the real mouse from page point (x, y), 30 pixels right
    and 10 down, then idle (the turn settled)."""
    page.mouse.move(x, y)
    page.mouse.down()
    for i in range(1, 6):
        page.mouse.move(x + 6 * i, y + 2 * i)
    page.mouse.up()
    page.evaluate("window.splinecastViewer.idle()")


def png_rgb(path):
    from PIL import Image  # noqa: PLC0415
    return np.array(Image.open(path).convert("RGB"))


@pytest.mark.parametrize("flags", [
    VIEW,
    ["--axis", "-y", "--size", "128x96"],                       # transparent, auto sigma
    ["--dir", "-1,0.5,2", "--size", "120x100", "--window", "0,40"],
    ["--iso", "auto", "--dir", "2,-1,1", "--light", "head", "--size", "100x100",
     "--frame", "content", "--zoom", "1.3"],
], ids=["shaded", "transparent", "window", "headlight"])
def test_canvas_equals_render_png(chair, tmp_path, browser, flags):
    v = Viewer([str(chair), *flags], tmp_path)
    try:
        page = open_page(browser, v)
        got = canvas(page)
        run_ok("render", "--coeffs", str(chair), *flags, "--png", str(tmp_path / "r.png"))
        want = png_rgb(tmp_path / "r.png")
        assert got.shape[:2] == want.shape[:2]
        assert (got[..., 3] == 255).all()
        diff = int((got[..., :3] != want).sum())
        assert diff == 0, f"{diff} channel values differ from render --png"
        assert want.max() > 0 and len(np.unique(want)) > 10  # not a blank image
        assert not page.errors
        page.close()
    finally:
        v.close()


def test_stroke_save_undo_redo(chair, tmp_path, browser):
    """A scripted stroke changes pixels around it; the coefficients saved
    equal the same brushes through `splinecast sculpt`; undo returns the
    canvas to the same bytes, redo to the stroke's; a side view follows."""
    v = Viewer([str(chair), *VIEW, "--views", "+x", "--out-coeffs", "saved.npy"], tmp_path)
    try:
        page = open_page(browser, v)
        sv = "window.splinecastViewer"
        before, side0 = canvas(page), canvas(page, "view1")
        run_ok("render", "--coeffs", str(chair), "--iso", "50", "--axis", "+x", "--size",
            "160x128", "--blend", "0.6", "--color", "1,0.8,0.6", "--png",
            str(tmp_path / "side.png"))
        assert (side0[..., :3] == png_rgb(tmp_path / "side.png")).all()
        pts = [[70 + 3 * i, 60 + i] for i in range(6)]
        stamps = page.evaluate(f"{sv}.stroke('add', {json.dumps(pts)}, 2.5, 40)")
        assert len(stamps) == len(pts)
        after = canvas(page)
        changed = np.argwhere((after != before).any(axis=2))
        assert len(changed) > 20
        # the change lies around the stroke's points
        lo, hi = changed.min(axis=0), changed.max(axis=0)
        assert lo[1] <= 70 <= hi[1] and lo[0] <= 60 <= hi[0]
        assert (canvas(page, "view1") != side0).any(), "the side view did not follow"
        stats = page.evaluate(f"{sv}.stats()")
        assert stats["frames"] >= 2 and stats["p50_latency_ms"] is not None
        # a second stroke, then save
        stamps2 = page.evaluate(f"{sv}.stroke('smooth', [[90, 70], [92, 71]], 3, 0.5)")
        page.evaluate(f"{sv}.save()")
        saved = np.load(tmp_path / "saved.npy")
        script = tmp_path / "s.txt"
        script.write_text("".join(
            f"brush {s['op']} {s['center'][0]!r} {s['center'][1]!r} {s['center'][2]!r} "
            f"{s['radius']!r} {s['amount']!r}\n" for s in stamps + stamps2))
        run_ok("sculpt", "--coeffs", str(chair), *VIEW, "--edits", str(script),
            "--frames", str(tmp_path / "frames"), "--out-coeffs", str(tmp_path / "cli.npy"))
        cli = np.load(tmp_path / "cli.npy")
        assert saved.dtype == cli.dtype and saved.shape == cli.shape
        assert np.array_equal(saved, cli)
        assert not np.array_equal(saved, np.load(chair))
        # undo: the same bytes as before each stroke; redo: as after
        two = canvas(page)
        page.evaluate(f"{sv}.undo()")
        page.evaluate(f"{sv}.idle()")
        assert (canvas(page) == after).all()
        page.evaluate(f"{sv}.undo()")
        page.evaluate(f"{sv}.idle()")
        assert (canvas(page) == before).all()
        assert (canvas(page, "view1") == side0).all()
        page.evaluate(f"{sv}.redo()")
        page.evaluate(f"{sv}.redo()")
        page.evaluate(f"{sv}.idle()")
        assert (canvas(page) == two).all()
        with pytest.raises(pw.Error, match="nothing to redo"):
            page.evaluate(f"{sv}.redo()")
        # blend changes on the page alone, from the same planes
        page.evaluate(f"{sv}.setMode('transparent')")
        assert (canvas(page) != two).any()
        assert not page.errors
        page.close()
    finally:
        v.close()


def test_real_mouse_orbit_and_stroke(chair, tmp_path, browser):
    """One orbit and one stroke with Playwright's mouse; the screenshot is
    the page as a user sees it (docs/images/viewer.png comes from here,
    with SPLINECAST_VIEWER_SCREENSHOT set)."""
    v = Viewer([str(chair), "--iso", "50", "--dir", "0.55,-0.45,-1", "--size", "360x300",
                "--views", "+x"], tmp_path)
    try:
        page = open_page(browser, v, {"width": 1000, "height": 460})
        sv = "window.splinecastViewer"
        box = page.locator("#view").bounding_box()
        before = canvas(page)
        orbit_drag(page, box["x"] + 170, box["y"] + 150)
        turned = canvas(page)
        assert (turned != before).mean() > 0.01, "the orbit did not turn the view"
        assert page.evaluate(f"{sv}.state().undo") == 0
        page.check("input[value=sculpt]")
        # a stroke across the middle of the chair, where the surface is
        z = page.evaluate("window.splinecastViewer.state().views[0]")
        x, y = box["x"] + z["width"] // 2 - 20, box["y"] + z["height"] // 2
        page.mouse.move(x, y)
        page.mouse.down()
        for i in range(1, 9):
            page.mouse.move(x + 5 * i, y + i)
        page.mouse.up()
        page.evaluate(f"{sv}.idle()")
        assert len(page.evaluate(f"{sv}.lastStroke()")) >= 1
        assert (canvas(page) != turned).any()
        assert page.evaluate(f"{sv}.state().undo") == 1
        shot = os.environ.get("SPLINECAST_VIEWER_SCREENSHOT")
        page.screenshot(path=shot or str(tmp_path / "viewer.png"))
        assert not page.errors
        page.close()
    finally:
        v.close()


def arun(coro):
    """asyncio.run on a thread of its own (Playwright's sync API keeps an
    event loop running on this one)."""
    from concurrent.futures import ThreadPoolExecutor  # noqa: PLC0415
    with ThreadPoolExecutor(1) as ex:
        return ex.submit(asyncio.run, coro).result()


def ws_exchange(v, origin, messages, host=None):
    """Open the WebSocket (token, Origin as given) and send messages; the
    replies (text as dicts, binary as lengths) up to each 'done', 'ready' or
    'error'."""
    async def go():
        headers = {"Origin": origin} if origin else {}
        if host:
            headers["Host"] = host
        async with aiohttp.ClientSession() as cs:
            async with cs.ws_connect(f"{v.base}/ws?token={v.token}", headers=headers) as ws:
                out = []
                async def until_end():
                    got = []
                    while True:
                        m = await asyncio.wait_for(ws.receive(), 30)
                        if m.type == aiohttp.WSMsgType.BINARY:
                            got.append(len(m.data))
                            continue
                        d = json.loads(m.data)
                        got.append(d)
                        if d["type"] in ("done", "ready", "error"):
                            return got
                out.append(await until_end())  # the greeting
                for msg in messages:
                    if isinstance(msg, bytes):
                        await ws.send_bytes(msg)
                    else:
                        await ws.send_str(msg)
                    out.append(await until_end())
                return out
    return arun(go())


def http_status(url, headers=None):
    async def go():
        async with aiohttp.ClientSession() as cs:
            async with cs.get(url, headers=headers or {}, allow_redirects=False) as r:
                return r.status
    return arun(go())


def test_token_host_and_origin(chair, tmp_path):
    v = Viewer([str(chair), "--size", "64x48"], tmp_path)
    try:
        good = f"{v.base}/?token={v.token}"
        assert http_status(good) == 200
        assert http_status(f"{v.base}/") == 403
        assert http_status(f"{v.base}/?token=wrong") == 403
        assert http_status(f"{v.base}/static/viewer.js") == 403
        assert http_status(f"{v.base}/static/viewer.js?token={v.token}") == 200
        assert http_status(f"{v.base}/static/options.py?token={v.token}") == 404
        assert http_status(good, {"Origin": "http://evil.example"}) == 403
        assert http_status(good, {"Host": f"evil.example:{v.port}"}) == 403
        with pytest.raises(aiohttp.WSServerHandshakeError) as e:
            ws_exchange(v, "http://evil.example", [])
        assert e.value.status == 403
        with pytest.raises(aiohttp.WSServerHandshakeError):
            ws_exchange(v, None, [])  # a WebSocket must name its Origin
        async def no_token():
            async with aiohttp.ClientSession() as cs:
                async with cs.ws_connect(f"{v.base}/ws", headers={"Origin": v.base}):
                    pass
        with pytest.raises(aiohttp.WSServerHandshakeError):
            arun(no_token())
    finally:
        v.close()


def test_malformed_messages_answered(chair, tmp_path):
    v = Viewer([str(chair), "--size", "64x48", "--iso", "50"], tmp_path)
    try:
        bad = ["not json", "[1, 2]", json.dumps({"type": "launch"}),
               json.dumps({"type": {"a": 1}}), json.dumps({"type": ["undo"]}),
               json.dumps({"type": "turn", "surface": 1}),
               json.dumps({"type": "stamp", "x": "a", "y": 1}),
               json.dumps({"type": "stamp", "x": 1}),
               json.dumps({"type": "stroke_begin", "op": "add", "radius": -1, "amount": 1}),
               json.dumps({"type": "stroke_begin", "op": "add", "radius": 1e400, "amount": 1}),
               json.dumps({"type": "turn", "yaw": 1, "path": "/etc/passwd"}),
               json.dumps({"type": "save", "id": -3}),
               json.dumps({"type": "set_sigma", "sigma": float("nan")}),
               json.dumps({"type": "stamp", "x": 1, "y": 1, "id": 4}),  # no stroke begun
               json.dumps({"type": "undo", "id": 5}),                   # nothing to undo
               b"\x00\x01"]
        good = json.dumps({"type": "hello", "id": 9})
        replies = ws_exchange(v, v.base, bad + [good])
        for msg, r in zip(bad, replies[1:-1]):
            assert r[-1]["type"] == "error", (msg[:40], r)
            assert r[-1]["error"]
        last = replies[-1]
        assert last[-1] == {"type": "ready", "id": 9}
        assert last[0]["type"] == "state" and 40 + 64 * 48 * 16 in last  # Y and S
        # a message past the size limit closes that socket (1009), and the
        # server goes on serving new ones
        async def too_large():
            async with aiohttp.ClientSession() as cs:
                async with cs.ws_connect(f"{v.base}/ws?token={v.token}",
                                         headers={"Origin": v.base}) as ws:
                    while True:  # the greeting: state, frames, ready
                        m = await ws.receive()
                        if m.type == aiohttp.WSMsgType.TEXT and \
                                json.loads(m.data)["type"] == "ready":
                            break
                    await ws.send_str("x" * 70000)
                    m = await asyncio.wait_for(ws.receive(), 30)
                    return m.type, ws.close_code
        kind, code = arun(too_large())
        assert kind in (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED) and code == 1009
        again = ws_exchange(v, v.base, [good])
        assert again[-1][-1] == {"type": "ready", "id": 9}
    finally:
        v.close()


def test_command_line_refusals(chair, tmp_path):
    def fails(*args):
        r = subprocess.run([sys.executable, "-m", "splinecast.viewer", str(chair), *args,
                            "--no-browser"], cwd=tmp_path, capture_output=True, text=True,
                           timeout=60)
        assert r.returncode != 0
        return r.stderr
    assert "not a loopback address" in fails("--host", "0.0.0.0")
    assert "that is the input" in fails("--out-coeffs", str(chair))
    assert "--views" in fails("--views", "+w")
    rgb = tmp_path / "rgb.npy"
    np.save(rgb, np.zeros((3, 4, 5, 3)))
    assert "expected" in fails("--color-volume", str(rgb))
    np.save(rgb, np.zeros(np.load(chair).shape + (3,)))
    assert "not both" in fails("--color-volume", str(rgb), "--colormap", "ct")
    assert "not with --iso" in fails("--color-volume", str(rgb), "--iso", "50")
    bad = np.zeros(np.load(chair).shape + (3,))
    bad[1, 2, 3, 1] = np.nan
    np.save(rgb, bad)
    assert "not finite" in fails("--color-volume", str(rgb))
    assert "--color-volume" in fails("--color-volume", str(tmp_path / "missing.npy"))
    shutil.copy(chair, tmp_path / "c.npy")
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"patches": [{"coeffs": "c.npy"}]}))
    r = subprocess.run([sys.executable, "-m", "splinecast.viewer", str(scene), "--views", "+x",
                        "--no-browser"], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "one view" in r.stderr
    scene.write_text(json.dumps({"patches": [{"coeffs": "missing.npy"}]}))
    r = subprocess.run([sys.executable, "-m", "splinecast.viewer", str(scene), "--no-browser"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "missing.npy" in r.stderr


def _png_byte(v):
    """The PNG writer's quantization with numpy's IEEE single arithmetic:
    v clamped in double, rounded to float32, then (uint8)(v * 255f + 0.5f)."""
    v = np.clip(np.nan_to_num(np.asarray(v, np.float64), nan=0.0), 0, 1).astype(np.float32)
    return (v * np.float32(255) + np.float32(0.5)).astype(np.uint8)


def test_page_colouring_against_numpy(chair, tmp_path, browser):
    """The page's colouring (colour.js) on values chosen at the 8-bit
    boundaries, against the same rule in numpy's float32 and float64:
    where a double, a single and a shortcut would round differently."""
    rng = np.random.default_rng(3)
    k = rng.integers(0, 255, 4000)
    edge = (k + 0.5) / 255.0  # each nudged by a few float32 ulps either side
    near = np.concatenate([np.nextafter(edge.astype(np.float32), np.float32(t)).astype(np.float64)
                           for t in (0, 1)] + [edge, edge * (1 + 1e-9), edge * (1 - 1e-9)])
    vals = np.concatenate([near, rng.uniform(-0.1, 1.1, 20000), [np.nan, np.inf, -np.inf, 0, 1]])
    Y = rng.uniform(0, 1, 20000)
    S = np.where(rng.uniform(size=20000) < 0.2, np.nan, rng.uniform(0, 1.4, 20000))
    blend, color = 0.65, [1.0, 0.8, 0.3]
    v = Viewer([str(chair), "--size", "32x32"], tmp_path)
    try:
        page = open_page(browser, v)
        got = page.evaluate("""async ([vals, Y, S, blend, color]) => {
            const m = await import('./static/colour.js');
            const bytes = vals.map((x) => m.byteOf(x === null ? NaN : x));
            const n = Y.length, rgba = new Uint8ClampedArray(4 * n);
            const y = Float64Array.from(Y), s = Float64Array.from(S, (x) => x === null ? NaN : x);
            m.colourRect(rgba, n, y, s, 0, 0, n, 1, true, blend, color);
            return [bytes, Array.from(rgba)]; }""",
            [[None if not np.isfinite(x) and np.isnan(x) else float(x) for x in vals],
             Y.tolist(), [None if np.isnan(x) else float(x) for x in S], blend, color])
        page.close()
    finally:
        v.close()
    bytes_, rgba = np.array(got[0], np.uint8), np.array(got[1], np.uint8).reshape(-1, 4)
    assert np.array_equal(bytes_, _png_byte(vals))
    lit = ~np.isnan(S)
    for c in range(3):
        want = np.where(lit, blend * color[c] * np.nan_to_num(S) + (1 - blend) * Y,
                        (1 - blend) * Y)
        assert np.array_equal(rgba[:, c], _png_byte(want)), c


def test_schema_refuses_everything_else():
    """Random messages: validate() returns a checked dict or raises
    BadMessage, never anything else, and what it returns is in range."""
    from splinecast.viewer.server import SCHEMAS, BadMessage, validate  # noqa: PLC0415
    rng = np.random.default_rng(11)
    atoms = [None, True, False, 0, -1, 2 ** 31, 1e400, -1e308, 0.5, "", "add", "surface",
             [], [1, 2], [1, "a"], {}, {"a": 1}, float("nan"), "x" * 10]
    accepted = 0
    for _ in range(4000):
        kind = str(rng.choice(list(SCHEMAS) + ["nope"]))
        fields = list(SCHEMAS.get(kind, {})) + ["id", "path", "type"]
        msg = {"type": kind}
        for f in rng.choice(fields, size=rng.integers(0, len(fields) + 1)):
            msg[str(f)] = atoms[rng.integers(len(atoms))]
        text = json.dumps(msg) if rng.uniform() < 0.95 else json.dumps(msg)[:-1]
        try:
            out = validate(text)
        except BadMessage:
            continue
        accepted += 1
        assert out["type"] in SCHEMAS and 0 <= out["id"] < 2 ** 31
        for k, v in out.items():
            if isinstance(v, float):
                assert np.isfinite(v)
    assert accepted > 0


def test_orbit_keeps_a_frame(chair):
    """Turning the view keeps an orthonormal camera frame; four quarter
    turns come back to the start; pan moves the centre by pixels."""
    import splinecast as sc  # noqa: PLC0415
    from splinecast.viewer import ViewSpec  # noqa: PLC0415
    vol = sc.Volume(np.load(chair))
    spec = ViewSpec(vol.camera(64, 48, dir=(1, 2, 3)).info)
    d0, u0, c0 = spec.dir.copy(), spec.up.copy(), spec.center.copy()
    for _ in range(4):
        spec.orbit(90, 0)
    assert np.allclose(spec.dir, d0, atol=1e-12) and np.allclose(spec.up, u0, atol=1e-12)
    spec.orbit(33, -17)
    frame = np.array([spec.dir, spec.up, spec.right])
    assert np.allclose(frame @ frame.T, np.eye(3), atol=1e-12)
    cam = spec.camera(vol, 64, 48)
    info = cam.info
    assert np.allclose(info["dir"], spec.dir, atol=1e-12)
    spec.pan(10, 0, 64, 48)
    assert np.isclose(np.linalg.norm(spec.center - c0), 10 * spec.pixel_size)


def scene_files(chair, tmp_path):
    """chair.npy and blob.npy (a Gaussian blob, 15^3) in tmp_path, for a
    scene of two patches; skips where scenes were not built."""
    import splinecast as sc  # noqa: PLC0415
    if not sc.have_scenes:
        pytest.skip("built without scenes")
    blob = np.fromfunction(lambda i, j, k: 100 * np.exp(-((i - 7) ** 2 + (j - 7) ** 2 +
                                                          (k - 7) ** 2) / 12), (15, 15, 15))
    np.save(tmp_path / "blob.npy", blob)
    shutil.copy(chair, tmp_path / "chair.npy")


def test_scene_of_patches(chair, tmp_path, browser):
    """A scene of two placed patches: the canvas equals `render --scene
    --png`; a stroke's coefficients equal `sculpt --scene`'s (one 1-D array
    in the global numbering); undo is refused, naming why."""
    scene_files(chair, tmp_path)
    (tmp_path / "scene.json").write_text(json.dumps({"patches": [
        {"coeffs": "chair.npy"},
        {"coeffs": "blob.npy", "placement": {"scale": [1.5, 1.5, 1.5],
                                             "translate": [30, 5, 20]}}]}))
    flags = ["--iso", "50", "--dir", "1,2,3", "--size", "150x120"]
    v = Viewer([str(tmp_path / "scene.json"), *flags, "--out-coeffs", "scene-out.npy"],
               tmp_path)
    try:
        page = open_page(browser, v)
        sv = "window.splinecastViewer"
        before = canvas(page)
        run_ok("render", "--scene", str(tmp_path / "scene.json"), *flags, "--png",
               str(tmp_path / "r.png"))
        assert (before[..., :3] == png_rgb(tmp_path / "r.png")).all()
        assert page.evaluate(f"{sv}.state().scene")
        stamps = page.evaluate(f"{sv}.stroke('add', [[70, 60], [74, 61], [78, 62]], 2.5, 40)")
        assert stamps and (canvas(page) != before).any()
        page.evaluate(f"{sv}.save()")
        script = tmp_path / "s.txt"
        script.write_text("".join(
            f"brush {s['op']} {s['center'][0]!r} {s['center'][1]!r} {s['center'][2]!r} "
            f"{s['radius']!r} {s['amount']!r}\n" for s in stamps))
        run_ok("sculpt", "--scene", str(tmp_path / "scene.json"), *flags, "--edits",
               str(script), "--frames", str(tmp_path / "frames"), "--out-coeffs",
               str(tmp_path / "cli.npy"))
        saved, cli = np.load(tmp_path / "scene-out.npy"), np.load(tmp_path / "cli.npy")
        assert saved.shape == cli.shape == (40 ** 3 + 15 ** 3,)
        assert np.array_equal(saved, cli)
        with pytest.raises(pw.Error, match="no history"):
            page.evaluate(f"{sv}.undo()")
        assert not page.errors
        page.close()
    finally:
        v.close()


@pytest.mark.parametrize("emission", ["colormap", "patch-colors"])
def test_scene_in_colour(chair, chair_rgb, tmp_path, browser, emission):
    """A scene of two placed patches in colour (--colormap, or
    --patch-colors: each patch's colour volume): the canvas is `render
    --scene --png` with the same flags byte for byte, and after a stroke it
    is `sculpt --scene`'s PNG frame of the same brushes; a colour volume is
    refused for a scene, and --patch-colors for a volume, naming why."""
    scene_files(chair, tmp_path)
    np.save(tmp_path / "chair-rgb.npy", np.ascontiguousarray(np.load(chair_rgb), np.float64))
    i = np.linspace(0, 1, 15)[:, None, None, None]
    np.save(tmp_path / "blob-rgb.npy", np.broadcast_to(np.concatenate(
        [1 - i, 0.3 + 0 * i, i], axis=3), (15, 15, 15, 3)).copy())
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"patches": [
        {"coeffs": "chair.npy", "color": "chair-rgb.npy"},
        {"coeffs": "blob.npy", "color": "blob-rgb.npy",  # (apart: colour volumes may not overlap)
         "placement": {"scale": [1.5, 1.5, 1.5], "translate": [45, 5, 20]}}]}))
    how = ["--colormap", "viridis"] if emission == "colormap" else ["--patch-colors"]
    flags = [*how, "--dir", "1,2,3", "--size", "120x100", "--background", "0.1,0.1,0.2"]
    rgb = tmp_path / "rgb.npy"
    np.save(rgb, np.zeros(np.load(chair).shape + (3,)))
    r = subprocess.run([sys.executable, "-m", "splinecast.viewer", str(scene), "--color-volume",
                        str(rgb), "--no-browser"], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "takes --colormap or --patch-colors" in r.stderr
    r = subprocess.run([sys.executable, "-m", "splinecast.viewer", str(chair), "--patch-colors",
                        "--no-browser"], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "--patch-colors takes a scene" in r.stderr
    v = Viewer([str(scene), *flags], tmp_path)
    try:
        page = open_page(browser, v)
        sv = "window.splinecastViewer"
        st = page.evaluate(f"{sv}.state()")
        assert st["scene"] and st["colored"]
        before = canvas(page)
        run_ok("render", "--scene", str(scene), *flags, "--png", str(tmp_path / "r.png"))
        assert (before[..., :3] == png_rgb(tmp_path / "r.png")).all()
        stamps = page.evaluate(f"{sv}.stroke('add', [[60, 50], [63, 51]], 2.5, 60)")
        page.evaluate(f"{sv}.idle()")
        after = canvas(page)
        assert stamps and (after != before).any()
        script = tmp_path / "s.txt"
        script.write_text("".join(
            f"brush {s['op']} {s['center'][0]!r} {s['center'][1]!r} {s['center'][2]!r} "
            f"{s['radius']!r} {s['amount']!r}\n" for s in stamps) + "frame end\n")
        run_ok("sculpt", "--scene", str(scene), *flags, "--edits", str(script), "--frames",
               str(tmp_path / "frames"), "--png")
        assert (after[..., :3] == png_rgb(tmp_path / "frames" / "end.png")).all()
        # an orbit with the mouse: the turned view's new session is in colour
        # again (a gray preview while turning has R = G = B)
        page.uncheck("input[value=sculpt]") if page.is_checked("input[value=sculpt]") else None
        box = page.locator("#view").bounding_box()
        orbit_drag(page, box["x"] + 60, box["y"] + 50)
        turned = canvas(page)
        assert (turned != after).mean() > 0.01
        assert (turned[..., 0] != turned[..., 2]).mean() > 0.05
        assert page.evaluate(f"{sv}.state().colored")
        assert not page.errors
        page.close()
    finally:
        v.close()


def test_store_view_and_its_symmetry(chair, tmp_path, browser):
    """--store: the first view is the store's (the canvas equals `render
    --store --png`), and a side view the store's symmetry serves comes
    through it; a stroke then reaches both."""
    store = tmp_path / "chair.scs"
    run_ok("preprocess", "--coeffs", str(chair), "--axis", "+z", "--size", "120x120",
           "-o", str(store))
    v = Viewer([str(chair), "--store", str(store), "--iso", "50", "--views", "-x"], tmp_path)
    try:
        page = open_page(browser, v)
        sv = "window.splinecastViewer"
        st = page.evaluate(f"{sv}.state()")
        assert st["on_store"] and [x["label"] for x in st["views"]] == ["main", "-x"]
        run_ok("render", "--store", str(store), "--coeffs", str(chair), "--iso", "50",
               "--png", str(tmp_path / "r.png"))
        assert (canvas(page)[..., :3] == png_rgb(tmp_path / "r.png")).all()
        run_ok("render", "--store", str(store), "--coeffs", str(chair), "--iso", "50",
               "--as-axis", "-x", "--png", str(tmp_path / "x.png"))
        side = canvas(page, "view1")
        assert (side[..., :3] == png_rgb(tmp_path / "x.png")).all()
        stamps = page.evaluate(f"{sv}.stroke('add', [[60, 60], [62, 60]], 3, 40)")
        assert stamps and (canvas(page, "view1") != side).any()
        assert not page.errors
        page.close()
    finally:
        v.close()


@pytest.fixture(scope="module")
def chair_rgb(chair, tmp_path_factory):
    """A colour volume on the chair's mesh: three different smooth channels,
    stored in Fortran order as float32 (the viewer reads any real dtype)."""
    P = np.load(chair)
    i, j, k = np.meshgrid(*(np.linspace(0, 1, n) for n in P.shape), indexing="ij")
    rgb = np.stack([0.2 + 0.8 * i, 0.5 + 0.5 * np.sin(3 * j), 1 - 0.7 * k * i], axis=-1)
    path = tmp_path_factory.mktemp("rgb") / "rgb.npy"
    np.save(path, np.asfortranarray(rgb.astype(np.float32)))
    return path


@pytest.mark.parametrize("emission", ["colormap", "color-volume"])
def test_colour_view(chair, chair_rgb, tmp_path, browser, emission):
    """--colormap and --color-volume: the canvas is `render --colormap
    --png` (or --color-volume) byte for byte; a stroke recolours the rays it
    touched (the session's colour), and undo returns the same bytes."""
    how = ["--colormap", "ct"] if emission == "colormap" else ["--color-volume", str(chair_rgb)]
    flags = [*how, "--dir", "1,2,3", "--size", "120x100", "--background", "0.1,0.1,0.2"]
    v = Viewer([str(chair), *flags], tmp_path)
    try:
        page = open_page(browser, v)
        sv = "window.splinecastViewer"
        assert page.evaluate(f"{sv}.state().colored")
        before = canvas(page)
        run_ok("render", "--coeffs", str(chair), *flags, "--png", str(tmp_path / "c.png"))
        assert (before[..., :3] == png_rgb(tmp_path / "c.png")).all()
        stamps = page.evaluate(f"{sv}.stroke('add', [[60, 50], [63, 51]], 2.5, 60)")
        assert stamps and (canvas(page) != before).any()
        page.evaluate(f"{sv}.undo()")
        page.evaluate(f"{sv}.idle()")
        assert (canvas(page) == before).all()
        assert not page.errors
        page.close()
    finally:
        v.close()
