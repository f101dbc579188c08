"""A coloured scene session against a coloured volume session: the chair
at MESH^3 (default 121) split at a knot along AXIS (x, y or z; default x)
into two touching patches (index < 60 and >= 57, the second placed 57
on), both sessions storeless at
SIZE^2 (default 512), `ct` over 0..100, tol 1e-6, sigma the transparent
display's auto; the same 60 5^3 brushes on the chair's surface in each,
alternated brush by brush so that both see the same machine. p50 and p99
of each, their ratio, the same brushes without colour, and the largest difference between the two
coloured images after the strokes (the scene's pixels are integrated
whole, the volume's from the mark before the edit's box).

Run: python3 tests/bench/bench_scene_color_session.py [MESH] [SIZE] [AXIS]
(with PYTHONPATH=build/python:tests/bench and SPLINECAST_CLI=build/cli/splinecast)."""
import sys
import time

import numpy as np

import splinecast as sc
from bench_color import chair_scene, chair_surface


def stroke(sv, ss, tv, ts, cam, z, hits):
    """60 5^3 brushes at surface points, each in sv then in ss: times."""
    rng = np.random.default_rng(3)
    for k in range(60):
        r, c = hits[rng.integers(len(hits))]
        o, d, _ = cam.ray(int(c), int(r))
        at = tuple(np.array(o) + z[r, c] * np.array(d))
        op = "add" if k % 2 == 0 else "sub"
        for s, times in ((sv, tv), (ss, ts)):
            t0 = time.perf_counter()
            s.brush(op, at, 3.1, 8)
            times.append(time.perf_counter() - t0)


def main():
    mesh = int(sys.argv[1]) if len(sys.argv) > 1 else 121
    size = int(sys.argv[2]) if len(sys.argv) > 2 else 512
    P, vol, cam, sigma = chair_scene(mesh, size)
    axis = "xyz".index(sys.argv[3]) if len(sys.argv) > 3 else 0
    m = mesh // 2
    pl = vol.placement.astype(float)
    far = pl.copy()
    far[axis, 3] += m - 3
    near_part = np.ascontiguousarray(np.take(P, range(m), axis=axis))
    far_part = np.ascontiguousarray(np.take(P, range(m - 3, mesh), axis=axis))
    scene = sc.Scene([sc.Volume(near_part, 4, "valid", pl.ravel()),
                      sc.Volume(far_part, 4, "valid", far.ravel())])
    kw = dict(value_range=(0, 100), sigma=sigma, tol=1e-6)
    z, hits = chair_surface(vol, cam)
    tv, ts, uv, us = [], [], [], []
    with sc.Session.storeless(vol, cam) as sv, sc.SceneSession.storeless(scene, cam) as ss:
        t0 = time.perf_counter()
        sv.set_color("ct", **kw)
        first_v = time.perf_counter() - t0
        t0 = time.perf_counter()
        ss.set_color("ct", **kw)
        first_s = time.perf_counter() - t0
        stroke(sv, ss, tv, ts, cam, z, hits)
        a, ea = sv.color_image()
        b, eb = ss.color_image()
        sv.set_color(None)
        ss.set_color(None)
        stroke(sv, ss, uv, us, cam, z, hits)  # the same brushes, no colour
    diff = np.abs(a[..., :3] - b[..., :3]).max(axis=2)
    pv, ps = np.median(tv), np.median(ts)
    print(f"coloured sessions: chair {mesh}^3 (split along {'xyz'[axis]}) at {size}x{size}, "
          f"ct map, tol 1e-6, "
          f"sigma {sigma:.4g}, 60 5^3 brushes (radius 3.1)")
    print(f"  set_color (every ray): volume {first_v:.2f} s, scene of 2 patches {first_s:.2f} s")
    print(f"  volume session  brush p50 {pv * 1e3:7.1f} ms  p99 {np.percentile(tv, 99) * 1e3:7.1f} ms")
    print(f"  scene session   brush p50 {ps * 1e3:7.1f} ms  p99 {np.percentile(ts, 99) * 1e3:7.1f} ms"
          f"   {ps / pv:.2f} x the volume's")
    print(f"  without colour: volume p50 {np.median(uv) * 1e3:.2f} ms, scene p50 "
          f"{np.median(us) * 1e3:.2f} ms")
    print(f"  after the strokes: largest difference {diff.max():.3g}, "
          f"at most {(diff / (ea + eb + 1e-300)).max():.3g} of the two estimates' sum")


if __name__ == "__main__":
    main()
