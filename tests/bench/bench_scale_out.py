"""Scale-out figures (docs/scale-out.md), on a dask.distributed LocalCluster
of 2 single-threaded worker processes on this machine:

1. sharded preprocessing of the chair at MESH^3 (default 121) at SIZE^2
   (default 512), page footprints, oblique view: `splinecast.dask.preprocess`
   with 2 and 4 shards (merge included) against one 2-threaded local
   `preprocess`; the cluster's own overhead (an empty task's round trip);
2. `splinecast merge` of those parts from the page cache, in MB/s;
3. the chunked direct render of the chair at DMESH^3 (default 256) at
   DSIZE^2 (default 1024), a Zarr array of 2 chunks that the workers read
   themselves, against the local 2-thread render; the bytes moved for the
   partial images;
4. the chunked colour render (`render_color_direct`, ct map over 0..100,
   tolerance 1e-6) of the chair at MESH^3 at SIZE^2 from a Zarr array of 2
   chunks, against the local 2-thread `render_color`.

Medians of RUNS (default 3) interleaved runs.  Run:
  python3 tests/bench/bench_scale_out.py [MESH] [SIZE] [DMESH] [DSIZE] [RUNS]
(with PYTHONPATH=build/python and SPLINECAST_CLI=build/cli/splinecast)."""
import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def chair(cli, mesh, d):
    subprocess.run([cli, "demo", "--mesh", str(mesh), "--size", "16x16", "--out-dir", d],
                   check=True, capture_output=True)
    return os.path.join(d, "chair.npy")


def main():
    import dask.array as da
    import zarr
    from dask.distributed import Client, LocalCluster

    import splinecast as sc
    import splinecast.dask as sd

    args = [int(x) for x in sys.argv[1:]]
    mesh, size, dmesh, dsize, runs = (args + [121, 512, 256, 1024, 3][len(args):])[:5]
    cli = os.environ.get("SPLINECAST_CLI", "splinecast")
    d = tempfile.mkdtemp(prefix="splinecast-scale-")
    npy = chair(cli, mesh, d)
    view = ["--dir", "0.55,-0.45,-1", "--size", f"{size}x{size}", "--footprints", "pages"]
    med = lambda xs: float(np.median(xs))  # noqa: E731
    print(f"scale-out benchmark: {os.cpu_count()} CPUs, LocalCluster of 2 workers x 1 thread")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        # the cluster's own overhead
        client.submit(int, 0, pure=False).result()
        trip = []
        for _ in range(50):
            t0 = time.perf_counter()
            client.submit(int, 0, pure=False).result()
            trip.append(time.perf_counter() - t0)
        local, dask2, dask4, dask2m = [], [], [], []
        for r in range(runs):
            t0 = time.perf_counter()
            subprocess.run([cli, "preprocess", "--coeffs", npy, *view, "--threads", "2", "-o",
                            os.path.join(d, "whole.scs")], check=True, capture_output=True)
            local.append(time.perf_counter() - t0)
            for n, acc, manifest in ((2, dask2, False), (4, dask4, False), (2, dask2m, True)):
                t0 = time.perf_counter()
                sd.preprocess(client, npy, os.path.join(d, f"m{n}.scm" if manifest else
                                                        f"m{n}.scs"), size=(size, size),
                              view=dict(dir=(0.55, -0.45, -1)), shards=n, threads=1,
                              parts_dir=os.path.join(d, f"parts{n}"), manifest=manifest)
                acc.append(time.perf_counter() - t0)
        same = all(open(os.path.join(d, f"m{n}.scs"), "rb").read()
                   == open(os.path.join(d, "whole.scs"), "rb").read() for n in (2, 4))
        mb = os.path.getsize(os.path.join(d, "whole.scs")) / 1e6
        print(f"1. preprocess {mesh}^3 at {size}^2 (pages, {mb:.0f} MB store): local 2 threads "
              f"{med(local):.2f} s; Dask 2 shards {med(dask2):.2f} s "
              f"({med(dask2) / med(local):.3f}x), 4 shards {med(dask4):.2f} s "
              f"({med(dask4) / med(local):.3f}x); merged stores identical: {same}")
        print(f"   2 shards and a manifest instead of the merge: {med(dask2m):.2f} s "
              f"({med(dask2m) / med(local):.3f}x)")
        print(f"   an empty task's round trip: {med(trip) * 1e3:.2f} ms (median of 50)")
        # merge from the page cache
        parts = sorted(os.path.join(d, "parts4", f) for f in os.listdir(os.path.join(d, "parts4"))
                       if "of4" in f)
        rates = []
        for _ in range(5):
            t0 = time.perf_counter()
            subprocess.run([cli, "merge", "-o", os.path.join(d, "mm.scs"), *parts], check=True,
                           capture_output=True)
            rates.append(mb / (time.perf_counter() - t0))
        print(f"2. merge of 4 parts ({mb:.0f} MB) from the page cache: {med(rates):.0f} MB/s "
              f"(median of 5, the process's start included)")
        # the chunked direct render
        os.makedirs(os.path.join(d, "big"))
        P = np.load(chair(cli, dmesh, os.path.join(d, "big")), mmap_mode="r")
        z = zarr.open(os.path.join(d, "c.zarr"), mode="w", shape=P.shape,
                      chunks=(dmesh // 2 + 1, dmesh, dmesh), dtype="f8")
        z[:] = P
        vol = sc.Volume(np.ascontiguousarray(P))
        cam = vol.camera(dsize, dsize, dir=(0.55, -0.45, -1))
        tl, td = [], []
        for _ in range(runs):
            t0 = time.perf_counter()
            ref = sc.render(vol, cam, threads=2)
            tl.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            out = sd.render_direct(client, da.from_zarr(os.path.join(d, "c.zarr")),
                                   size=(dsize, dsize), view=dict(dir=(0.55, -0.45, -1)))
            td.append(time.perf_counter() - t0)
        rel = float(np.abs(out["tau"] - ref.tau).max() / ref.tau.max())
        moved = 2 * dsize * dsize * 8 / 1e6
        print(f"3. direct render {dmesh}^3 at {dsize}^2: local 2 threads {med(tl):.2f} s; Dask "
              f"2 chunks on 2 workers {med(td):.2f} s ({med(td) / med(tl):.3f}x); "
              f"largest difference {rel:.1e} of max tau; partial images moved {moved:.0f} MB")
        # the chunked colour render
        P = np.load(npy)
        z = zarr.open(os.path.join(d, "s.zarr"), mode="w", shape=P.shape,
                      chunks=(mesh // 2 + 1, mesh, mesh), dtype="f8")
        z[:] = P
        vol = sc.Volume(P)
        cam = vol.camera(size, size, dir=(0.55, -0.45, -1))
        img = sc.render(vol, cam, threads=2)
        kw = dict(colormap="ct", value_range=(0, 100), sigma=sc.auto_sigma(img.tau, img.alpha),
                  tol=1e-6)
        tl, td = [], []
        for _ in range(runs):
            t0 = time.perf_counter()
            ref, eref = sc.render_color(vol, cam, threads=2, **kw)
            tl.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            out, eout = sd.render_color_direct(client, da.from_zarr(os.path.join(d, "s.zarr")),
                                               size=(size, size), view=dict(dir=(0.55, -0.45, -1)),
                                               **kw)
            td.append(time.perf_counter() - t0)
        off = float((np.abs(out[..., :3] - ref[..., :3]).max(axis=2) / (eref + eout + 1e-300)).max())
        print(f"4. colour render {mesh}^3 at {size}^2: local 2 threads {med(tl):.2f} s; Dask "
              f"2 chunks on 2 workers {med(td):.2f} s ({med(td) / med(tl):.3f}x); largest "
              f"difference {off:.1e} of the two estimates; partial images moved "
              f"{2 * size * size * 5 * 8 / 1e6:.0f} MB")


if __name__ == "__main__":
    main()
