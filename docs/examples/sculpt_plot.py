#!/usr/bin/env python3
"""Sculpt the demo scene from Python and plot before/after with matplotlib.

    bash scripts/demo.sh                  # writes splinecast-demo/chair.npy
    pip install ./bindings/python matplotlib
    python3 docs/examples/sculpt_plot.py [splinecast-demo/chair.npy]

Preprocesses a store for the view (the backrest editable), opens a shaded
session, grows two horns with a stroke of brushes (one batch per stamp),
and writes sculpt_plot.png: transparent and shaded, before and after.
"""
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import splinecast as sc  # noqa: E402

path = sys.argv[1] if len(sys.argv) > 1 else "splinecast-demo/chair.npy"
P = np.load(path)
n = P.shape[0]
s = n / 100.0  # the demo's design units
vol = sc.Volume(P)
cam = vol.camera(384, 384, dir=(0.55, -0.45, -1.0))
t0 = time.perf_counter()
sc.preprocess(vol, cam, "sculpt_plot.scs",
              editable=((int(12 * s), int(88 * s)), (int(78 * s), n), (int(12 * s), int(40 * s))))
print("store in %.2f s" % (time.perf_counter() - t0))

with sc.Store("sculpt_plot.scs") as st, sc.Session(st, P, iso=50) as ses:
    before = ses.image()
    t0 = time.perf_counter()
    for t in range(18):
        for side in (0, 1):
            x = 74 + 0.45 * t if side else 26 - 0.45 * t
            ses.brush("add", (x * s, (86 + 0.8 * t) * s, (25.5 - 0.25 * t) * s),
                      (4.6 - 0.17 * t) * s, 38)
    print("36 brushes with shading in %.2f s" % (time.perf_counter() - t0))
    after = ses.image()
    sigma = before._sigma(None)  # one display scale for both
    fig, ax = plt.subplots(2, 2, figsize=(8, 8))
    for row, (name, img) in enumerate([("before", before), ("after", after)]):
        T, Y, rgb = img.display(sigma=sigma)
        ax[row, 0].imshow(Y, cmap="gray", vmin=0, vmax=1)
        ax[row, 0].set_title(name + ": transparent (Y)")
        ax[row, 1].imshow(np.clip(rgb, 0, 1))
        ax[row, 1].set_title(name + ": shaded, iso 50")
        for a in ax[row]:
            a.axis("off")
    fig.tight_layout()
    fig.savefig("sculpt_plot.png", dpi=100)
    print("wrote sculpt_plot.png")
