"""Coloured render against the transparent one, and error against
tolerance: the built-in chair at MESH^3 (default 121) at SIZE^2 (default
512), `ct` colour map over 0..100, sigma the transparent display's auto.
The reference is the same render at tol 1e-13 (the tests check renders
against mpmath; this shows convergence and the estimate's margin).
Medians of RUNS (default 3) interleaved runs.

Run: python3 tests/bench/bench_color.py [MESH] [SIZE] [RUNS]
(with PYTHONPATH=build/python and SPLINECAST_CLI=build/cli/splinecast)."""
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import splinecast as sc


def chair_scene(mesh: int, size: int):
    """The benchmarks' colour scene: (P, volume, camera, sigma), the chair at
    mesh^3 seen obliquely at size^2, sigma the transparent display's auto."""
    d = tempfile.mkdtemp()
    subprocess.run([os.environ.get("SPLINECAST_CLI", "splinecast"), "demo", "--mesh", str(mesh),
                    "--size", "64x64", "--out-dir", d], check=True, capture_output=True)
    P = np.load(os.path.join(d, "chair.npy"))
    vol = sc.Volume(P)
    cam = vol.camera(size, size, dir=(0.55, -0.45, -1))
    img = sc.render(vol, cam)
    return P, vol, cam, sc.auto_sigma(img.tau, img.alpha)


def chair_surface(vol, cam):
    """Where the benchmarks' brushes go: the iso-50 depth of each pixel,
    and the pixels that hit."""
    z = sc.render(vol, cam, iso=50).z
    return z, np.argwhere(np.isfinite(z))


def surface_brushes(s, cam, surface, n=60):
    """n 5^3 brushes (radius 3.1, alternately adding and taking 8) at the
    same surface points in every call: their times in seconds."""
    z, hits = surface
    rng = np.random.default_rng(3)
    times = []
    for k in range(n):
        r, c = hits[rng.integers(len(hits))]
        o, d, _ = cam.ray(int(c), int(r))
        at = tuple(np.array(o) + z[r, c] * np.array(d))
        t0 = time.perf_counter()
        s.brush("add" if k % 2 == 0 else "sub", at, 3.1, 8)
        times.append(time.perf_counter() - t0)
    return times


def main():
    mesh = int(sys.argv[1]) if len(sys.argv) > 1 else 121
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 512
    runs = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    P, vol, cam, sigma = chair_scene(mesh, size)
    kw = dict(colormap="ct", value_range=(0, 100), sigma=sigma)
    ref, _ = sc.render_color(vol, cam, tol=1e-13, **kw)
    tols = (1e-2, 1e-4, 1e-6, 1e-8, 1e-10)
    times = {t: [] for t in tols}
    errors = {}
    transparent = []
    for _ in range(runs):
        t0 = time.perf_counter()
        sc.render(vol, cam)
        transparent.append(time.perf_counter() - t0)
        for tol in tols:
            t0 = time.perf_counter()
            out, est = sc.render_color(vol, cam, tol=tol, **kw)
            times[tol].append(time.perf_counter() - t0)
            err = np.abs(out[..., :3] - ref[..., :3]).max(axis=2)
            errors[tol] = (err.max(), est.max(), float((est + 1e-15 >= err).mean()))
    # a coloured session: 5^3 brushes (radius 3.1) on the chair's surface
    surface = chair_surface(vol, cam)

    def brushes(s):
        return surface_brushes(s, cam, surface)

    # the viewer's coloured session (storeless, no shading), then with the
    # iso-surface shaded as well; each against the same brushes without colour
    sessions = {}
    for name, skw in (("unshaded", {}), ("shaded", {"iso": 50})):
        with sc.Session.storeless(vol, cam, **skw) as s:
            s.set_color(**kw, tol=1e-6)
            colored = brushes(s)
            s.set_color(None)
            sessions[name] = (colored, brushes(s))
    tr = float(np.median(transparent))
    print(f"colour benchmark: chair {mesh}^3 at {size}x{size}, ct map, sigma {sigma:.4g}")
    print(f"transparent render   {tr:.3f} s")
    print(f"{'tol':>8} {'time s':>8} {'x transparent':>14} {'max error':>10} "
          f"{'max estimate':>13} {'estimate >= error':>18}")
    for tol in tols:
        t = float(np.median(times[tol]))
        e, m, ok = errors[tol]
        print(f"{tol:8.0e} {t:8.3f} {t / tr:14.1f} {e:10.2e} {m:13.2e} {ok:17.1%}")
    for name, (colored, plain) in sessions.items():
        print(f"coloured session, 5^3 brush (radius 3.1), {name}: p50 "
              f"{np.median(colored) * 1e3:.1f} ms, p99 {np.percentile(colored, 99) * 1e3:.1f} "
              f"ms; the same brushes without colour: p50 {np.median(plain) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
