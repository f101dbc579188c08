"""Two builds of the Python package against each other on the colour
benchmark's scene (`bench_color.py`): for each build in turn, in its own
process, RUNS rounds alternating, the coloured render at tol 1e-6 and the
transparent one (medians of 3 each, wall time with THREADS threads, or
CPU time with 1), and the p50 of 60 coloured brushes, unshaded and shaded.
Alternation in one sitting is what makes two trees comparable on a noisy
machine.

Run: python3 tests/bench/bench_color_ab.py PKG_DIR_A PKG_DIR_B [THREADS] [RUNS]
(each PKG_DIR a build's python directory, e.g. build/python; with
SPLINECAST_CLI for the scene)."""
import json
import os
import subprocess
import sys

CHILD = r'''
import json, os, sys, time
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[1])))
import numpy as np
import splinecast as sc
from bench_color import chair_scene, chair_surface, surface_brushes
th = int(sys.argv[2])
clock = time.process_time if th == 1 else time.perf_counter
P, vol, cam, sigma = chair_scene(121, 512)
kw = dict(colormap="ct", value_range=(0, 100), sigma=sigma)
sc.render_color(vol, cam, tol=1e-6, threads=th, **kw)
c, t = [], []
for _ in range(3):
    t0 = clock(); sc.render(vol, cam, threads=th); t.append(clock() - t0)
    t0 = clock(); sc.render_color(vol, cam, tol=1e-6, threads=th, **kw); c.append(clock() - t0)
surface = chair_surface(vol, cam)
brush = []
for skw in ({}, {"iso": 50}):
    with sc.Session.storeless(vol, cam, **skw) as s:
        s.set_color(**kw, tol=1e-6, threads=th)
        brush.append(float(np.median(surface_brushes(s, cam, surface))))
print(json.dumps([float(np.median(c)), float(np.median(t))] + brush))
'''


def main():
    a, b = sys.argv[1], sys.argv[2]
    threads = sys.argv[3] if len(sys.argv) > 3 else "2"
    runs = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    here = os.path.abspath(__file__)
    print(f"{'build':40s} {'colour s':>9s} {'transp. s':>9s} {'ratio':>6s} "
          f"{'brush ms':>9s} {'shaded ms':>9s}   ({threads} threads)")
    for _ in range(runs):
        for pkg in (a, b):
            env = dict(os.environ, PYTHONPATH=os.path.abspath(pkg))
            out = subprocess.run([sys.executable, "-c", CHILD, here, threads], env=env,
                                 capture_output=True, text=True, check=True)
            c, t, u, s = json.loads(out.stdout)
            print(f"{pkg[-40:]:40s} {c:9.3f} {t:9.3f} {c / t:6.2f} {u * 1e3:9.2f} {s * 1e3:9.2f}",
                  flush=True)


if __name__ == "__main__":
    main()
