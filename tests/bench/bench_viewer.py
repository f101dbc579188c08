"""The viewer in a real browser (Debian's chromium through Playwright):
edit-to-paint latency of shaded brush stamps, measured in the page (from
the pointer position handed to the stroke code to the canvas updated), and
the frame rate of orbit previews.  The scene is the built-in chair at
MESH^3 (default 121) at SIZE^2 (default 512); brushes of radius 3.1 (about
5^3 = 125 coefficients).

Run: python3 tests/bench/bench_viewer.py [MESH] [SIZE] [STAMPS]
(with PYTHONPATH=build/python and SPLINECAST_CLI=build/cli/splinecast)."""
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")
VIEW = ["--iso", "50", "--dir", "0.55,-0.45,-1"]


def main():
    mesh = int(sys.argv[1]) if len(sys.argv) > 1 else 121
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 512
    nstamps = int(sys.argv[3]) if len(sys.argv) > 3 else 400
    from playwright.sync_api import sync_playwright  # noqa: PLC0415

    import splinecast as sc  # noqa: PLC0415
    tmp = tempfile.mkdtemp(prefix="bench-viewer-")
    try:
        subprocess.run([CLI, "demo", "--mesh", str(mesh), "--size", "64x64", "--out-dir",
                        os.path.join(tmp, "demo")], check=True, capture_output=True)
        chair = os.path.join(tmp, "demo", "chair.npy")
        flags = VIEW + ["--size", f"{size}x{size}"]
        # where the surface is: the pixels a stroke can stamp on
        vol = sc.Volume(np.load(chair))
        cam = vol.camera(size, size, dir=(0.55, -0.45, -1))
        z = sc.render(vol, cam, iso=50).z
        hits = np.argwhere(np.isfinite(z))
        proc = subprocess.Popen([sys.executable, "-m", "splinecast.viewer", chair, *flags,
                                 "--no-browser"], stdout=subprocess.PIPE, text=True, cwd=tmp)
        ready, _, _ = select.select([proc.stdout], [], [], 120)
        url = proc.stdout.readline().split(" ", 1)[1].strip() if ready else None
        assert url, "the viewer did not start"
        try:
            with sync_playwright() as p:
                b = p.chromium.launch(executable_path=shutil.which("chromium"),
                                      args=["--no-sandbox"])
                page = b.new_page(viewport={"width": size + 400, "height": size + 200})
                t0 = time.perf_counter()
                page.goto(url)
                page.evaluate("window.splinecastViewer.ready()")
                first = time.perf_counter() - t0
                rng = np.random.default_rng(7)
                done, strokes = 0, 0
                while done < nstamps:
                    r, c = hits[rng.integers(len(hits))]
                    pts = [[int(c) + 2 * i, int(r)] for i in range(10)
                           if 0 <= c + 2 * i < size and np.isfinite(z[r, c + 2 * i])]
                    if len(pts) < 3:
                        continue
                    op = "add" if strokes % 2 == 0 else "sub"
                    st = page.evaluate("([op, pts]) => window.splinecastViewer.stroke("
                                       "op, pts, 3.1, 8)", [op, pts])
                    done += len(st)
                    strokes += 1
                stats = page.evaluate("window.splinecastViewer.stats()")
                # orbit previews: each turn waits for its frame, as a drag does
                orbit = {}
                for mode in ("blend", "transparent"):  # a 4-second drag each
                    page.evaluate("(m) => window.splinecastViewer.setMode(m)", mode)
                    t = time.perf_counter()
                    fps = page.evaluate("window.splinecastViewer.drag(0.6, 0.2, 4000)")
                    orbit[mode] = (fps, time.perf_counter() - t - 4.0)
                b.close()
        finally:
            proc.terminate()
            proc.wait(10)
        print(f"viewer benchmark: chair {mesh}^3 at {size}x{size}, shaded (iso 50)")
        print(f"first frame painted   {first * 1e3:8.1f} ms after page load began")
        print(f"brush stamps          {stats['stamps']} in {strokes} strokes, radius 3.1 "
              f"(~125 coefficients)")
        print(f"edit-to-paint p50     {stats['p50_latency_ms']:8.1f} ms")
        print(f"edit-to-paint p99     {stats['p99_latency_ms']:8.1f} ms")
        for mode, (fps, settle) in orbit.items():
            what = "shaded + tau" if mode == "blend" else "tau only"
            print(f"orbit previews        {fps:8.1f} frames/s at {size // 2}x{size // 2} "
                  f"during a drag, {what}")
            print(f"  then settle         {settle * 1e3:8.0f} ms (the new session's first frame)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
