"""Preprocessing and rendering on a Dask cluster (docs/scale-out.md).

    python -m splinecast.dask preprocess --scheduler ADDR --shards N [flags] -o OUT
    python -m splinecast.dask render --scheduler ADDR --store SET --coeffs C [--out F.exr]

From Python, with a dask.distributed Client:

- preprocess(client, coeffs, out, ...): one task per shard (`preprocess
  --shard K/N`) on the workers, parts written to a directory every worker
  and the client can reach, then merged into the store (byte for byte a
  plain preprocess) or listed in a manifest.  A task whose worker dies is
  run again by Dask, and a part is only ever seen whole (each is written
  under a temporary name and renamed).
- render(client, store, coeffs): partial tau images of fixed page ranges on
  the workers, summed pairwise on the workers in a fixed tree: the result
  does not depend on the number of workers.
- render_direct(client, coeffs, ...): the exact direct render of a volume
  held as a dask.array (or a Zarr array) that need not fit one machine:
  each chunk's cells are integrated where the chunk is, with the order - 1
  coefficients before it from its neighbours (dask.array.overlap), partial
  tau summed in a fixed tree over the chunks, iso hits merged by nearest
  (sort-last compositing).
- render_color_direct(client, coeffs, colormap=...): the same in colour,
  each chunk's light integrated alone and the chunks composited front to
  back (orthographic views).

Needs dask[distributed] (pip install splinecast[dask])."""
from __future__ import annotations

import argparse
import os
import sys
import uuid
from typing import Optional, Sequence, Tuple

import numpy as np

import splinecast as sc

from ._flags import _joined, add_camera_flags, add_volume_flags

# ---------------------------------------------------------------------
# the volume and camera on a worker
# ---------------------------------------------------------------------


def _geometry(dims, order, domain, placement, coeffs=None) -> sc.Volume:
    """The volume a task works on: its coefficients (a .npy path is mapped,
    not read into memory; an array is used as is) or, without them, zeros
    of its shape (pages the task never writes: preprocessing needs only the
    mesh)."""
    if coeffs is None:
        P = np.zeros(tuple(dims))
    elif isinstance(coeffs, (str, os.PathLike)):
        P = np.load(os.fspath(coeffs), mmap_mode="c")
    else:
        P = coeffs
    return sc.Volume(P, order, domain, placement)


def _camera(vol: sc.Volume, size, view: dict) -> sc.Camera:
    return vol.camera(int(size[0]), int(size[1]), **view)


def _part_task(spec: dict, coeffs, part: str, k: int, n: int) -> Tuple[str, int]:
    vol = _geometry(spec["dims"], spec["order"], spec["domain"], spec["placement"], coeffs)
    cam = _camera(vol, spec["size"], spec["view"])
    sc.preprocess(vol, cam, part, shard=(k, n), threads=spec["threads"], bits=spec["bits"],
                  bound=spec["bound"], seed=spec["seed"], brick=spec["brick"],
                  editable=spec["editable"], footprints="pages")
    return part, os.path.getsize(part)


def _shape_of(coeffs) -> tuple:
    if isinstance(coeffs, (str, os.PathLike)):
        return tuple(np.load(os.fspath(coeffs), mmap_mode="c").shape)
    return tuple(np.shape(coeffs))


def preprocess(client, coeffs, out, *, size=(512, 512), view: Optional[dict] = None,
               shards: int, manifest: bool = False, parts_dir=None, order=4,
               domain: str = "valid", placement=None, bits: int = 8, bound: str = "tight",
               seed: int = 1, brick: int = 8, editable=None, threads: int = 1,
               retries: int = 2) -> list:
    """Preprocess the store of (coeffs, camera) as `shards` tasks on client's
    workers: coeffs is a .npy path every worker can read (mapped) or an
    array; view the camera's keywords (Volume.camera: axis, dir, eye, ...);
    parts go to parts_dir (default: OUT.parts beside out), then merge(),
    or with manifest=True a manifest of them at out.  The coefficients'
    values are read only with an editable region.  Returns the parts."""
    if shards < 1:
        raise ValueError("shards: at least 1")
    out = os.fspath(out)
    parts_dir = os.fspath(parts_dir) if parts_dir is not None else out + ".parts"
    os.makedirs(parts_dir, exist_ok=True)
    spec = dict(dims=_shape_of(coeffs), order=order, domain=domain, placement=placement,
                editable=editable, size=tuple(size), view=dict(view or {}), threads=threads,
                bits=bits, bound=bound, seed=seed, brick=brick)
    values = None  # the values go to the workers only for an editable region's base image
    if editable is not None:
        values = os.fspath(coeffs) if isinstance(coeffs, (str, os.PathLike)) else \
            client.scatter(np.ascontiguousarray(coeffs, dtype=np.float64), broadcast=True)
    base = os.path.join(parts_dir, os.path.basename(out))
    tag = uuid.uuid4().hex[:8]
    futures = [client.submit(_part_task, spec, values, f"{base}.part{k}of{shards}", k, shards,
                             key=f"splinecast-part-{k}-of-{shards}-{tag}", retries=retries,
                             pure=False)
               for k in range(1, shards + 1)]
    parts = [p for p, _ in client.gather(futures)]
    sc.merge(parts, out, manifest=manifest)
    return parts


# ---------------------------------------------------------------------
# rendering a store by parts
# ---------------------------------------------------------------------


def _tree_sum(client, parts: list):
    """The sum of the futures' arrays, added pairwise on the workers in a
    fixed tree over their order (((0 + 1) + (2 + 3)) + ...): the same sum
    whatever the number of workers, and each level moves one image a pair
    instead of every image to the client."""
    level = list(parts)
    while len(level) > 1:
        nxt = [client.submit(np.add, level[i], level[i + 1], pure=False)
               for i in range(0, len(level) - 1, 2)]
        if len(level) % 2:
            nxt.append(level[-1])
        level = nxt
    return level[0].result()


def _pick(pair, which: int):
    return pair[which]


def _pages_task(store: str, coeffs, first: int, count: int, base: bool):
    P = np.load(os.fspath(coeffs), mmap_mode="c") if isinstance(coeffs, (str, os.PathLike)) \
        else coeffs
    with sc.Store(store) as st:
        tau, alpha = st.render_pages(P, first, count, base=base, threads=1)
        return tau, (alpha if base else None)  # one alpha is enough


def render(client, store, coeffs, *, pieces: int = 16) -> sc.Image:
    """tau of a page store (or a manifest) for coeffs, as `pieces` partial
    images of fixed page ranges computed on the workers (the first with the
    base image) and summed on them in a fixed tree.  coeffs: a .npy path
    every worker can read, or an array (sent once)."""
    store = os.fspath(store)
    with sc.Store(store) as st:
        info = st.info
        cam = st.camera().info
        if info["footprints"] != "pages":
            raise sc.Error("render: a table store renders whole (Store.render) or directly "
                           "(render_direct); its footprints are no pages to split")
    pages = int(info["pages"])
    pieces = max(1, min(int(pieces), pages))
    ref = coeffs if isinstance(coeffs, (str, os.PathLike)) else \
        client.scatter(np.ascontiguousarray(coeffs, dtype=np.float64), broadcast=True)
    cuts = [pages * i // pieces for i in range(pieces + 1)]
    futures = [client.submit(_pages_task, store, ref, cuts[i], cuts[i + 1] - cuts[i], i == 0,
                             pure=False) for i in range(pieces)]
    taus = [client.submit(_pick, f, 0, pure=False) for f in futures]
    tau = _tree_sum(client, taus)  # in page order, whatever finished first
    alpha = client.submit(_pick, futures[0], 1, pure=False).result()
    assert tau.shape == (cam["height"], cam["width"])
    return sc.Image.from_planes(tau, alpha)


# ---------------------------------------------------------------------
# the direct render of a chunked volume
# ---------------------------------------------------------------------


def _frame_proxy(dims, order, placement) -> sc.Volume:
    """A one-cell volume whose domain D, in the world, is the chunked
    volume's: cameras framed on it frame the whole (no coefficients
    needed)."""
    o = np.array(order)
    n = np.array(dims)
    ext = (n - o + 1).astype(float)
    pl = np.eye(3, 4) if placement is None else np.asarray(placement, float).reshape(3, 4)
    A, b = pl[:, :3], pl[:, 3]
    A2 = A * ext[None, :]
    b2 = b + A @ ((o - 1) * (1 - ext))
    return sc.Volume(np.zeros(tuple(o)), tuple(int(x) for x in o), "valid",
                     np.hstack([A2, b2[:, None]]).ravel())


def _chunk_view(block: np.ndarray, lo: tuple, trim: tuple, meta: dict):
    """A chunk's volume (its coefficients from lo, trim of them, placed
    where they are in the whole) and the whole's camera."""
    sub = np.ascontiguousarray(block[tuple(slice(0, t) for t in trim)], dtype=np.float64)
    o = meta["order"]
    pl = np.eye(3, 4) if meta["placement"] is None else \
        np.asarray(meta["placement"], float).reshape(3, 4)
    A, b = pl[:, :3], pl[:, 3]
    b2 = b + A @ np.asarray(lo, float)
    vol = sc.Volume(sub, o, "valid", np.hstack([A, b2[:, None]]).ravel())
    cam = _camera(_frame_proxy(meta["dims"], o, meta["placement"]), meta["size"], meta["view"])
    return vol, cam


def _chunk_task(block: np.ndarray, lo: tuple, trim: tuple, meta: dict) -> dict:
    """One chunk's cells: its coefficients with order - 1 before them (the
    overlap; the overlap after them trimmed off), placed where they are in
    the whole, rendered on the whole's camera."""
    vol, cam = _chunk_view(block, lo, trim, meta)
    img = sc.render(vol, cam, iso=meta["iso"], threads=meta["threads"])
    out = {"tau": np.array(img.tau)}
    if meta["iso"] is not None:
        out.update(z=np.array(img.z), normal=np.array(img.normal), shade=np.array(img.shade))
    return out


def _dask_array(coeffs, o):
    """coeffs as a 3-D dask.array whose chunks hold the halo (order - 1
    along each axis) that each chunk takes from the one before."""
    import dask.array as da  # noqa: PLC0415
    arr = coeffs if isinstance(coeffs, da.Array) else da.from_zarr(coeffs) \
        if not isinstance(coeffs, np.ndarray) else da.from_array(coeffs)
    if arr.ndim != 3:
        raise ValueError("coeffs: a 3-D array")
    for a in range(3):
        if min(arr.chunks[a]) < o[a] - 1:
            raise ValueError(f"coeffs: chunks of at least {o[a] - 1} along axis {a} (the "
                             f"halo a chunk takes from the one before)")
    return arr


def _chunks(arr, o):
    """(index, delayed block with its halo, lo, trim) for every chunk that
    owns cells of D: its coefficients from lo on, trim of them (the order -
    1 before it included, the halo after it not)."""
    import dask.array as da  # noqa: PLC0415
    depth = {a: o[a] - 1 for a in range(3)}
    halo = da.overlap.overlap(arr, depth=depth, boundary="none")
    starts = [np.concatenate([[0], np.cumsum(arr.chunks[a])[:-1]]) for a in range(3)]
    blocks = halo.to_delayed()
    for idx in np.ndindex(*blocks.shape):
        lo, trim = [], []
        if any(int(starts[a][idx[a]]) + int(arr.chunks[a][idx[a]]) <= o[a] - 1
               for a in range(3)):
            continue  # before D's first cell: the chunk owns no cells
        for a in range(3):
            s, c = int(starts[a][idx[a]]), int(arr.chunks[a][idx[a]])
            before = min(o[a] - 1, s)  # overlap() adds none before the first chunk
            lo.append(s - before)
            trim.append(before + c)  # the halo after the chunk is not its cells'
        yield idx, blocks[idx], tuple(lo), tuple(trim)


def render_direct(client, coeffs, *, size=(512, 512), view: Optional[dict] = None,
                  order=4, placement=None, iso: Optional[float] = None,
                  threads: int = 1) -> dict:
    """The direct render of coeffs (a dask.array, or a Zarr array; domain
    valid; every chunk at least order - 1 along each axis) on the camera
    Volume.camera would frame for the whole volume.  Returns tau (H, W),
    alpha, and with iso the nearest hit's z, normal and shade, as numpy
    arrays.  Equal to the single-machine render to rounding (tau summed in
    a fixed tree over the chunks)."""
    import dask  # noqa: PLC0415
    o = (order,) * 3 if np.isscalar(order) else tuple(order)
    arr = _dask_array(coeffs, o)
    meta = dict(dims=tuple(arr.shape), order=o, placement=placement, size=tuple(size),
                view=dict(view or {}), iso=iso, threads=threads)
    tasks = [dask.delayed(_chunk_task)(block, lo, trim, meta)
             for _, block, lo, trim in _chunks(arr, o)]
    parts = client.compute(tasks)
    tau = _tree_sum(client, [client.submit(dict.get, p, "tau", pure=False) for p in parts])
    proxy = _frame_proxy(meta["dims"], o, placement)
    cam = _camera(proxy, size, meta["view"])
    out = {"tau": tau, "alpha": np.array(sc.render(proxy, cam).alpha)}
    if iso is not None:  # sort-last compositing: the nearest hit wins
        hit = client.submit(_nearest, *parts, pure=False).result()
        out.update(hit)
    return out


def _color_chunk_task(block: np.ndarray, lo: tuple, trim: tuple, meta: dict) -> tuple:
    """A chunk's light from the eye's side of it, as if nothing were in
    front (no background): (I, T, err) images."""
    vol, cam = _chunk_view(block, lo, trim, meta)
    rgba, err = sc.render_color(vol, cam, colormap=meta["points"], sigma=meta["sigma"],
                                tol=meta["tol"], threads=meta["threads"])
    return np.array(rgba[..., :3]), 1.0 - np.array(rgba[..., 3]), np.array(err)


def _over(front: tuple, back: tuple) -> tuple:
    """front's light, then back's seen through it: (I_f + T_f I_b, T_f T_b,
    e_f + T_f e_b).  Associative: any pairing of an ordered list gives the
    list's light."""
    If, Tf, ef = front
    Ib, Tb, eb = back
    return If + Tf[..., None] * Ib, Tf * Tb, ef + Tf * eb


def render_color_direct(client, coeffs, *, colormap, value_range=None, sigma: float = 1.0,
                        tol: float = 1e-6, background=(0.0, 0.0, 0.0), size=(512, 512),
                        view: Optional[dict] = None, order=4, placement=None,
                        threads: int = 1) -> tuple:
    """The emission-absorption render (render_color) of coeffs held as a
    dask.array or a Zarr array, chunk by chunk on the workers: (rgba,
    err) as render_color returns them.  A chunk's light from a state
    with depth tau in front of it is exp(-sigma tau) times its light from
    none, so each chunk is integrated alone and the chunks are composited
    front to back (the 'over' operator, pairwise on the workers).  Every
    ray meets the chunks of the grid in an order that grows along each
    axis with the view's direction: one order serves every ray of an
    orthographic view (a perspective view is refused).  A built-in map
    spreads over the whole array's range unless value_range."""
    import dask  # noqa: PLC0415
    o = (order,) * 3 if np.isscalar(order) else tuple(order)
    arr = _dask_array(coeffs, o)
    proxy = _frame_proxy(tuple(arr.shape), o, placement)
    cam = _camera(proxy, size, dict(view or {}))
    info = cam.info
    if info["projection"] != "orthographic":
        raise ValueError("colour over chunks: an orthographic view (a perspective view's rays "
                         "meet the chunks in more than one order)")
    if isinstance(colormap, str) and colormap in sc.COLORMAPS and value_range is None:
        lo, hi = client.compute([arr.min(), arr.max()], sync=True)
        value_range = (float(lo), float(hi))
    lo, hi = value_range if value_range is not None else (None, None)
    q, rgb, opacity = sc.transfer(colormap, None, lo, hi)
    if opacity != 1.0:  # (a map file's opacity scales sigma, as render_color does)
        sigma = float(sigma) * opacity
    points = np.hstack([np.asarray(q)[:, None], np.asarray(rgb)])
    meta = dict(dims=tuple(arr.shape), order=o, placement=placement, size=tuple(size),
                view=dict(view or {}), points=points, sigma=float(sigma), tol=float(tol),
                threads=threads)
    # the chunks' order along every ray: the grid index along each axis,
    # signed by the view's direction in the volume's coordinates
    pl = np.eye(3, 4) if placement is None else np.asarray(placement, float).reshape(3, 4)
    dp = np.linalg.solve(pl[:, :3], np.asarray(info["dir"], float))
    jobs = sorted(_chunks(arr, o), key=lambda c: float(np.dot(np.sign(dp), c[0])))
    tasks = [dask.delayed(_color_chunk_task)(block, lo, trim, meta)
             for _, block, lo, trim in jobs]
    level = client.compute(tasks)
    while len(level) > 1:  # pairwise, in order: ((0 over 1) over (2 over 3)) ...
        nxt = [client.submit(_over, level[i], level[i + 1], pure=False)
               for i in range(0, len(level) - 1, 2)]
        if len(level) % 2:
            nxt.append(level[-1])
        level = nxt
    I, T, err = level[0].result()
    rgba = np.empty(I.shape[:2] + (4,))
    rgba[..., :3] = I + T[..., None] * np.asarray(background, float)
    rgba[..., 3] = 1.0 - T
    return rgba, err


def _nearest(*results) -> dict:
    """Per pixel, the hit of the chunk with the smallest finite z."""
    z = np.stack([r["z"] for r in results])
    win = np.argmin(np.where(np.isfinite(z), z, np.inf), axis=0)
    out = {}
    for k in ("z", "normal", "shade"):
        a = np.stack([r[k] for r in results])
        at = win[None, ..., None] if k == "normal" else win[None]
        out[k] = np.take_along_axis(a, at, axis=0)[0]
    return out


# ---------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------


def _view(a) -> dict:
    v = {}
    for key in ("axis", "dir", "up", "center", "eye", "target"):
        if getattr(a, key) is not None:
            v[key] = getattr(a, key)
    if a.pixel_size is not None:
        v["pixel_size"] = a.pixel_size
    if a.eye is not None:
        v["fovy"] = a.fovy
    if a.zoom != 1.0:
        v["zoom"] = a.zoom
    return v


def _editable(text: Optional[str]):
    if text is None:
        return None
    try:
        r = tuple(tuple(int(x) for x in part.split(":")) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("--editable: i0:i1,j0:j1,k0:k1") from None
    if len(r) != 3 or any(len(x) != 2 or not 0 <= x[0] < x[1] for x in r):
        raise argparse.ArgumentTypeError("--editable: i0:i1,j0:j1,k0:k1 with i0 < i1 etc.")
    return r


def parser(subs: Optional[dict] = None) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m splinecast.dask",
                                description="Preprocess or render on a Dask cluster "
                                            "(docs/scale-out.md).")
    sub = p.add_subparsers(dest="command", required=True)
    pre = sub.add_parser("preprocess", help="one task a shard, then merge (or a manifest)")
    ren = sub.add_parser("render", help="a store (or manifest) by partial images")
    for q in (pre, ren):
        q.add_argument("--scheduler", required=True,
                       help="the scheduler's address (tcp://HOST:PORT)")
        q.add_argument("--coeffs", required=True, help=".npy coefficients every worker reads")
    pre.add_argument("-o", "--output", required=True, help="the store (or manifest)")
    pre.add_argument("--shards", type=int, required=True)
    pre.add_argument("--manifest", action="store_true", help="write a manifest of the parts")
    pre.add_argument("--parts-dir", help="where the parts go (default: OUTPUT.parts)")
    add_volume_flags(pre)
    add_camera_flags(pre)
    pre.add_argument("--bits", type=int, default=8)
    pre.add_argument("--bound", choices=("tight", "paper"), default="tight")
    pre.add_argument("--seed", type=int, default=1)
    pre.add_argument("--brick", type=int, default=8)
    pre.add_argument("--editable", type=_editable)
    pre.add_argument("--threads", type=int, default=1, help="threads a task (default 1)")
    ren.add_argument("--store", required=True)
    ren.add_argument("--pieces", type=int, default=16, help="partial images (default 16)")
    ren.add_argument("--out", help="EXR, as `splinecast render --out`")
    ren.add_argument("--png", help="PNG, as `splinecast render --png`")
    ren.add_argument("--npy", help="tau as a .npy (float64)")
    if subs is not None:
        subs.update(preprocess=pre, render=ren)
    return p


def main(argv: Optional[Sequence[str]] = None) -> int:
    subs: dict = {}
    p = parser(subs)
    args = list(sys.argv[1:] if argv is None else argv)
    if args and args[0] in subs:  # values starting with '-' (--axis -y) as render reads them
        args = args[:1] + _joined(subs[args[0]], args[1:])
    a = p.parse_args(args)
    try:
        from dask.distributed import Client  # noqa: PLC0415
    except ImportError:
        p.error("needs dask[distributed]: pip install 'splinecast[dask]'")
    if not os.path.isfile(a.coeffs):
        p.error(f"--coeffs {a.coeffs}: no such file")
    try:
        with Client(a.scheduler) as client:
            if a.command == "preprocess":
                if a.shards < 1:
                    p.error("--shards: at least 1")
                parts = preprocess(client, a.coeffs, a.output, size=a.size, view=_view(a),
                                   shards=a.shards, manifest=a.manifest, parts_dir=a.parts_dir,
                                   order=a.order, domain=a.domain, placement=a.placement,
                                   bits=a.bits, bound=a.bound, seed=a.seed, brick=a.brick,
                                   editable=a.editable, threads=a.threads)
                print(f"wrote {a.output}: {'a manifest of' if a.manifest else 'merged from'} "
                      f"{len(parts)} parts")
            else:
                if not (a.out or a.png or a.npy):
                    p.error("give --out FILE.exr, --png FILE.png and/or --npy FILE.npy")
                img = render(client, a.store, a.coeffs, pieces=a.pieces)
                if a.out:
                    img.write_exr(a.out)
                if a.png:
                    img.write_png(a.png)
                if a.npy:
                    np.save(a.npy, img.tau)
                print(f"rendered {a.store}: {img.tau.shape[1]}x{img.tau.shape[0]}")
    except sc.Error as e:
        print(f"python -m splinecast.dask {a.command}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
