"""splinecast: exact direct rendering and interactive editing of trivariate
B-spline volumes (Raviv & Elber), from Python.

    import numpy as np, splinecast as sc
    P = np.random.default_rng(1).uniform(0, 100, (40, 40, 40))
    vol = sc.Volume(P)                         # borrows P (no copy)
    cam = vol.camera(256, 256, dir=(1, 2, 3))
    img = sc.render(vol, cam, iso=50)          # img.tau, img.z, img.normal: numpy views
    sc.preprocess(vol, cam, "v.scs")
    with sc.Store("v.scs", mem="64M") as st, sc.Session(st, P, iso=50) as s:
        s.brush("add", (20, 20, 20), 4, 30)
        s.add([[10, 10, 10], [11, 10, 10]], [5.0, -5.0])   # batches, not loops
        tau = s.image().tau

Scenes of several placed patches (when built with them, have_scenes):
    scene = sc.Scene("scene.json")             # or sc.Scene([vol_a, vol_b])
    cam = scene.camera(256, 256, dir=(1, 2, 3))
    scene.preprocess(cam, "s.sss")
    with sc.SceneStore("s.sss") as st, sc.SceneSession(st, scene, iso=50) as s:
        s.add(1, [[2, 2, 2]], [10.0])          # patch 1's coefficient (2, 2, 2)
        s.brush("add", (20, 20, 20), 4, 30)    # reaches every patch

Views and copies: Volume borrows a float64 C-contiguous array (others are
converted once, a copy, kept by the volume); Image planes (tau, alpha, z,
normal, shade) are views of the library's memory, alive as long as any of
them is; Session.coeffs is a read-only view of the session's coefficients
that follows later edits and keeps them alive, also after close() (copy it
to keep a snapshot). Every library error raises splinecast.Error with the
library's message; long calls (render, preprocess, store render, batch
edits, brushes, session creation) release the GIL.

Progress and cancel: those calls take progress=f (sessions also
set_progress(f)), called from the calling thread with the fraction done
in [0, 1]. f returning False cancels the call: it raises splinecast.Error
(status CANCELLED) and changes nothing (no file is written, a session's
edit is undone whole). An exception raised in f, or Ctrl-C, cancels it
the same way and is raised in its place.

Threads: every object may be used from several threads. A Session or
SceneSession runs calls from different threads one after another (a lock
of its own); Volume, Camera, Image, Store, Scene and SceneStore calls run
concurrently, and what would change or free one under a running call
(Store.close, SceneStore.close, Scene.add) raises splinecast.Error while
another thread's call on it runs. close() of a store is refused while an
open session reads it; a closed session lets its store close.
"""
from __future__ import annotations

import os
from typing import Callable, Iterable, Optional, Sequence, Tuple, Union

import numpy as np

from . import _splinecast as _c

Error = _c.Error
__all__ = ["Error", "Volume", "Camera", "Image", "Store", "Session", "render", "preprocess", "fit",
           "load", "load_volume", "Samples", "have_nifti", "have_tiff", "otsu", "percentiles",
           "Scene", "SceneStore", "SceneSession", "have_scenes", "have_embree", "cpu_path",
           "render_color", "transfer", "COLORMAPS", "merge", "shard_pages"]

_DOMAINS = {"valid": 0, "full": 1}
_BOUNDS = {"tight": 0, "paper": 1}
_EDIT_OPS = {"set": 0, "add": 1}
_BRUSHES = {"add": 0, "sub": 1, "smooth": 2, "set": 3}
_MODES = {"tau": 0, "multiplicative": 1}
_EXTREMA = {None: 0, "max": 1, "min": -1}


def otsu(values) -> float:
    """Otsu's threshold of the values (256 bins over [min, max], as
    scikit-image's threshold_otsu)."""
    return _c.otsu(np.ascontiguousarray(values, dtype=np.float64).ravel())


def percentiles(values, p: Sequence[float]) -> list:
    """Percentiles (numpy's default linear rule) of the values."""
    return _c.percentiles(np.ascontiguousarray(values, dtype=np.float64).ravel(),
                          [float(x) for x in p])


def auto_sigma(tau, alpha) -> float:
    """The CLI's automatic display scale, 1 / (3 mean |tau|) over the pixels
    whose ray meets D (alpha > 0, tau finite), summed in pixel order as the
    CLI sums it, so that the two agree to the bit."""
    m = (np.asarray(alpha) > 0) & np.isfinite(tau)
    v = np.abs(np.asarray(tau)[m])
    t = float(np.cumsum(v)[-1]) if v.size else 0.0  # sequential, not pairwise
    return int(m.sum()) / (3.0 * t) if 0 < t < np.inf else 1.0


def _surface(values, iso, iso_below, caps: bool, light, specular, ambient, diffuse,
             two_sided: bool):
    """(shading, surface tuple) from the keyword arguments that the
    renderers and sessions share (docs/shading.md). iso or iso_below may be
    "auto": Otsu's threshold of values (a callable giving them)."""
    if iso is not None and iso_below is not None:
        raise ValueError("give iso or iso_below, not both")
    level = iso if iso_below is None else iso_below
    if isinstance(level, str):
        if level != "auto":
            raise ValueError("iso: a number or 'auto'")
        level = otsu(values())
    head = isinstance(light, str)
    if head and light != "head":
        raise ValueError("light: 'head' or a direction (dx, dy, dz) in the camera frame")
    # the defaults of sc_surface_init; the headlight keeps the paper's terms
    amb, dif, spec, shin = (0.15, 0.85, 0.0, 32.0) if head else (0.15, 0.7, 0.15, 32.0)
    if specular is not None:
        spec, shin = (specular, shin) if np.isscalar(specular) else specular
    if head or light is None:
        l3 = (-1.0, 1.0, 2.0)  # unused by the headlight
    else:
        l3 = tuple(float(x) for x in light)
        if len(l3) != 3:
            raise ValueError("light: (dx, dy, dz) in the camera frame")
    return level is not None, (50.0 if level is None else float(level), iso_below is not None,
                               bool(caps), head, l3,
                               float(amb if ambient is None else ambient),
                               float(dif if diffuse is None else diffuse), float(spec),
                               float(shin), bool(two_sided))


def _surface_kw(kw: dict) -> dict:
    """The surface keywords of a session, with render()'s defaults."""
    known = {"iso_below": None, "caps": True, "light": None, "specular": None, "ambient": None,
             "diffuse": None, "two_sided": False}
    bad = set(kw) - set(known)
    if bad:
        raise TypeError(f"unexpected keyword argument(s): {', '.join(sorted(bad))}")
    known.update(kw)
    return known


def _extremum(mip: bool, minip: bool) -> int:
    if mip and minip:
        raise ValueError("give mip or minip, not both")
    return 1 if mip else -1 if minip else 0
Vec3 = Tuple[float, float, float]
#: A progress callback: fraction done -> False to cancel (anything else goes on).
Progress = Callable[[float], Optional[bool]]


def _bytes(size: Union[int, str, None]) -> int:
    """64M, 1G, 512K or a number of bytes."""
    if size is None:
        return 0
    if isinstance(size, int):
        return size
    mult = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}
    s = size.strip().upper().rstrip("B")
    return int(float(s[:-1]) * mult[s[-1]]) if s[-1] in mult else int(s)


class Image:
    """One rendered view. Planes are numpy views of the library's memory:
    tau (H, W), alpha (H, W), with shading z (H, W), normal (H, W, 3),
    shade (H, W), and with mip or minip extremum (H, W, the exact maximum
    or minimum of q along the ray, 0 off D) and extremum_s (where)."""

    def __init__(self, raw: _c.Image):
        self._raw = raw
        self.tau = np.asarray(raw.plane("tau"))
        self.alpha = np.asarray(raw.plane("alpha"))
        self.z = np.asarray(raw.plane("z"))
        self.normal = np.asarray(raw.plane("normal"))
        self.shade = np.asarray(raw.plane("shade"))
        self.extremum = np.asarray(raw.plane("extremum"))
        self.extremum_s = np.asarray(raw.plane("extremum_s"))

    @classmethod
    def from_planes(cls, tau, alpha) -> "Image":
        """A transparent image from tau and alpha (H, W) arrays, e.g. partial
        images summed (splinecast.dask): displayed and written as a render's."""
        t = np.ascontiguousarray(tau, dtype=np.float64)
        a = np.ascontiguousarray(alpha, dtype=np.float64)
        if t.ndim != 2 or a.shape != t.shape:
            raise ValueError("tau and alpha: (H, W) arrays of one shape")
        return cls(_c.image_from(t.shape[1], t.shape[0], t.tobytes(), a.tobytes()))

    @property
    def has_shading(self) -> bool:
        return self._raw.has_shading()

    @property
    def has_extremum(self) -> int:
        """1 after a MIP, -1 after a MinIP, else 0."""
        return self._raw.has_extremum()

    def _display(self, sigma, blend, window, color):
        w = (0.0, 0.0) if window is None else (float(window[0]), float(window[1]))
        if window is not None and not w[0] < w[1]:
            raise ValueError("window: (lo, hi) with lo < hi")
        return (self._sigma(sigma), float(blend), w, tuple(float(c) for c in color))

    def _sigma(self, sigma: Optional[float]) -> float:
        if sigma is not None:
            return float(sigma)
        return auto_sigma(self.tau, self.alpha)

    def display(self, sigma: Optional[float] = None, blend: float = 0.7, *,
                window: Optional[Tuple[float, float]] = None, color: Vec3 = (1, 1, 1)):
        """(T, Y, RGB) float32 arrays, Y and RGB in [0, 1]; sigma None = the
        CLI's auto; window (lo, hi) maps tau (or the extremum) linearly."""
        h, w = self.tau.shape
        T, Y, rgb = self._raw.derive(*self._display(sigma, blend, window, color))
        return (np.frombuffer(T, np.float32).reshape(h, w),
                np.frombuffer(Y, np.float32).reshape(h, w),
                np.frombuffer(rgb, np.float32).reshape(h, w, 3))

    def display_planes(self, rect=None, sigma: Optional[float] = None, *, window=None):
        """(Y, S) float64 arrays of rect (x0, y0, x1, y1; None: all), what
        display() blends before any rounding (Session.display_planes has the
        rule); sigma None = the CLI's auto."""
        h, w = self.tau.shape
        x0, y0, x1, y1 = (0, 0, w, h) if rect is None else (int(v) for v in rect)
        _, _, win, _ = self._display(sigma, 0.7, window, (1, 1, 1))
        Y, S = self._raw.display_planes((x0, y0, x1, y1), self._sigma(sigma), win)
        hh, ww = max(y1 - y0, 0), max(x1 - x0, 0)
        return (np.frombuffer(Y, np.float64).reshape(hh, ww),
                np.frombuffer(S, np.float64).reshape(hh, ww))

    def write_exr(self, path: Union[str, os.PathLike], sigma: Optional[float] = None,
                  blend: float = 0.7, *, window: Optional[Tuple[float, float]] = None,
                  color: Vec3 = (1, 1, 1)) -> None:
        """OpenEXR with the channels the README lists (as the CLI writes)."""
        self._raw.write("exr", os.fspath(path), *self._display(sigma, blend, window, color))

    def write_png(self, path: Union[str, os.PathLike], sigma: Optional[float] = None,
                  blend: float = 0.7, *, window: Optional[Tuple[float, float]] = None,
                  color: Vec3 = (1, 1, 1)) -> None:
        self._raw.write("png", os.fspath(path), *self._display(sigma, blend, window, color))


class Camera:
    """A camera (docs/math.md, Cameras); make one with Volume.camera or Store.camera."""

    def __init__(self, raw: _c.Camera):
        self._raw = raw

    @property
    def info(self) -> dict:
        return self._raw.info()

    def ray(self, col: int, row: int):
        """(origin, direction, smin) of a pixel's ray."""
        return self._raw.ray(col, row)


class Volume:
    """q(u,v,w) = sum P_ijk B_i(u) B_j(v) B_k(w), docs/math.md."""

    def __init__(self, coeffs, order: Union[int, Sequence[int]] = 4, domain: str = "valid",
                 placement: Optional[Iterable[float]] = None):
        arr = np.ascontiguousarray(coeffs, dtype=np.float64)
        if arr.ndim != 3:
            raise ValueError("coefficients must have shape (nu, nv, nw)")
        if isinstance(order, int):
            order = (order,) * 3
        if domain not in _DOMAINS:
            raise ValueError("domain must be 'valid' or 'full'")
        pl = None if placement is None else [float(x) for x in np.asarray(placement).ravel()]
        self.coeffs = arr  # borrowed by the C volume: keep it alive here
        self.order, self.domain = tuple(int(o) for o in order), domain
        self._placement = pl if pl is not None else [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]
        self._raw = _c.Volume(arr, tuple(order), _DOMAINS[domain], pl)

    def camera(self, width: int = 512, height: int = 512, *, axis: Optional[str] = None,
               dir: Optional[Vec3] = None, up: Optional[Vec3] = None,
               center: Optional[Vec3] = None, pixel_size: Optional[float] = None,
               eye: Optional[Vec3] = None, target: Optional[Vec3] = None,
               fovy: float = 40.0, zoom: float = 1.0, frame=None,
               frame_level: Optional[float] = None, frame_below: bool = False) -> Camera:
        """Orthographic by default (axis or dir), perspective with eye.
        frame: None (all of D), "content" (the cells where q may reach
        frame_level, default Otsu's threshold of the coefficients; with
        frame_below, go down to it) or a parametric box ((lo), (hi)); zoom
        scales the default frame."""
        box = frame
        if isinstance(frame, str):
            if frame != "content":
                raise ValueError("frame: None, 'content' or ((lo), (hi))")
            level = otsu(self.coeffs) if frame_level is None else float(frame_level)
            box = self.content_box(level, below=frame_below)
        return Camera(_c.make_camera(self._raw, width, height, axis, dir, up, center, pixel_size,
                                     eye, target, fovy, float(zoom), box))

    def content_box(self, level: float, below: bool = False):
        """The parametric box ((lo), (hi)) of the cells where q may reach
        level (q >= level, or q <= level with below), or None."""
        return self._raw.content_box(float(level), bool(below))

    def ray_extremum(self, origin: Vec3, dir: Vec3, smin: float = float("-inf"),
                     which: str = "max"):
        """(value, s): the exact maximum (or minimum) of q on the ray's chord
        through D and where it is reached, or None if the ray misses D."""
        return self._raw.ray_extremum(tuple(map(float, origin)), tuple(map(float, dir)),
                                      float(smin), _EXTREMA[which])

    def eval(self, x: Vec3):
        """(q, gradient) at a world point x (inside the placed domain)."""
        return self._raw.eval(tuple(float(v) for v in x))

    @property
    def placement(self) -> np.ndarray:
        """The placement x = A p + b as a 3x4 array [A | b]."""
        return np.reshape(self._placement, (3, 4))


def _affine12(affine, spacing) -> Optional[list]:
    """A voxel-to-world map as 12 numbers [M | t] (row-major), from a 4x4 or
    3x4 affine, or from spacing (a diagonal M), or None (the identity)."""
    if affine is not None and spacing is not None:
        raise ValueError("give affine or spacing, not both")
    if spacing is not None:
        sp = [float(x) for x in np.asarray(spacing, dtype=np.float64).ravel()]
        if len(sp) != 3 or not all(np.isfinite(sp)) or min(sp) <= 0:
            raise ValueError("spacing must be 3 positive numbers")
        return [sp[0], 0, 0, 0, 0, sp[1], 0, 0, 0, 0, sp[2], 0]
    if affine is None:
        return None
    a = np.asarray(affine, dtype=np.float64)
    if a.shape not in ((4, 4), (3, 4)):
        raise ValueError("affine must be 4x4 or 3x4 (voxel index -> world)")
    if a.shape == (4, 4) and not np.array_equal(a[3], [0, 0, 0, 1]):
        raise ValueError("the affine's last row must be 0 0 0 1")
    return [float(x) for x in a[:3].ravel()]


def _fill(target: np.ndarray, samples) -> None:
    """target[...] = samples, a slab at a time for chunked arrays (dask,
    zarr) so that no second whole copy is made."""
    if hasattr(samples, "store") and hasattr(samples, "chunks") and hasattr(samples, "dask"):
        samples.store(target, lock=False)  # dask: chunk by chunk into the mesh
        return
    if isinstance(samples, np.ndarray):
        target[...] = samples
        return
    chunks = getattr(samples, "chunks", None)
    step = int(chunks[0]) if chunks and isinstance(chunks[0], (int, np.integer)) else 16
    for i in range(0, target.shape[0], step):
        target[i:i + step] = np.asarray(samples[i:i + step])


_FORMATS = {None: 0, "npy": 1, "raw": 2, "nifti": 3, "tiff": 4}
have_nifti = bool(_c.have_nifti)
have_tiff = bool(_c.have_tiff)


class Samples:
    """A sampled volume opened from a file (splinecast.load): its geometry
    now, its values when asked (.array) or streamed straight into a fit.
    affine is 4x4 (voxel index -> world); info says the format, the stored
    dtype, where the affine came from and any scaling applied."""

    def __init__(self, raw, array=None):
        self._raw = raw
        self._array = array
        if raw is not None:
            self.info = raw.info()
            self.shape = tuple(self.info["shape"])
            self.affine = np.vstack([np.reshape(self.info["affine"], (3, 4)), [0, 0, 0, 1]])
        else:
            self.info = {"format": type(array).__module__.split(".")[0], "shape": array.shape}
            self.shape = tuple(int(x) for x in array.shape)
            self.affine = np.eye(4)

    @property
    def array(self):
        """The values as float64 (read on first use)."""
        if self._array is None:
            a = np.empty(self.shape, dtype=np.float64)
            self._raw.read_into(a, (0, 0, 0))
            self._array = a
        return self._array

    def fit(self, order: Union[int, Sequence[int]] = 4, threads: int = 0) -> "Volume":
        return fit(self, order=order, threads=threads)


def load(path: Union[str, os.PathLike], *, format: Optional[str] = None, shape=None,
         dtype: Optional[str] = None, endian: str = "little", order: str = "C", spacing=None,
         frame: int = 0, nan_as: Optional[float] = None, slices=None):
    """Open what the CLI reads: a volume file (.json, as written by
    `splinecast fit`) gives a Volume; a sampled volume (.npy of any numeric
    dtype, NIfTI-1/2 .nii/.nii.gz, TIFF stacks, raw with shape and dtype)
    gives Samples, with the geometry of docs/fitting.md; a Zarr array (a
    directory, when zarr is installed) gives Samples over it, read a slab
    at a time by fit.  slices: several single-page TIFFs, in order."""
    p = os.fspath(path)
    if p.endswith(".json"):
        return load_volume(p)
    if os.path.isdir(p) and format is None:
        try:
            import zarr  # noqa: PLC0415 - optional
        except ImportError as e:
            raise Error(f"{p}: a directory: reading Zarr needs the zarr package") from e
        arr = zarr.open(p, mode="r")
        smp = Samples(None, arr)
        if spacing is not None:
            smp.affine = np.vstack([np.reshape(_affine12(None, spacing), (3, 4)), [0, 0, 0, 1]])
        return smp
    if format not in _FORMATS:
        raise ValueError(f"format must be one of {sorted(k for k in _FORMATS if k)}")
    if endian not in ("little", "big") or order not in ("C", "F"):
        raise ValueError("endian is little or big, order C or F")
    raw = _c.SamplesFile(p, _FORMATS[format], None if shape is None else tuple(map(int, shape)),
                         dtype, endian == "big", order == "F",
                         None if spacing is None else tuple(map(float, spacing)), int(frame),
                         None if nan_as is None else float(nan_as),
                         None if slices is None else [os.fspath(x) for x in slices])
    return Samples(raw)


def load_volume(path: Union[str, os.PathLike]) -> "Volume":
    """A volume file (JSON: coeffs, order, domain, placement) as a Volume."""
    import json  # noqa: PLC0415
    p = os.fspath(path)
    with open(p, "rb") as f:
        d = json.loads(f.read().decode("utf-8"), object_pairs_hook=_no_duplicates)
    npy = d["coeffs"] if os.path.isabs(d["coeffs"]) else os.path.join(os.path.dirname(p),
                                                                        d["coeffs"])
    order = d.get("order", 4)
    return Volume(np.load(npy), order if isinstance(order, int) else tuple(order),
                  d.get("domain", "valid"), d.get("placement"))


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    if len(keys) != len(set(keys)):
        raise Error(f"a key appears twice in one object: {keys}")
    return dict(pairs)


def fit(samples, order: Union[int, Sequence[int]] = 4, affine=None, spacing=None,
        threads: int = 0) -> Volume:
    """The interpolating B-spline of sampled data (docs/fitting.md): a Volume
    whose spline passes through every sample, mirrored at the borders as
    scipy.ndimage.spline_filter(mode="mirror"), placed so that sample index
    (i, j, k) sits at world affine @ (i, j, k, 1) (affine 4x4 or 3x4) or at
    spacing * (i, j, k).  samples: any 3-D array-like (numpy, dask, zarr)."""
    if isinstance(samples, Samples):
        if affine is None and spacing is None:
            affine = samples.affine
        if samples._raw is not None and samples._array is None:
            samples = samples._raw  # streamed by the C reader into the mesh
        else:
            samples = samples._array if samples._array is not None else samples.array
    shape = tuple(int(x) for x in (samples.info()["shape"] if isinstance(samples, _c.SamplesFile)
                                   else np.shape(samples)))
    if len(shape) != 3:
        raise ValueError(f"samples must be 3-D, not of shape {shape}")
    orders = (int(order),) * 3 if isinstance(order, (int, np.integer)) else tuple(map(int, order))
    lay = _c.fit_layout(shape, orders)
    mesh = np.zeros(lay["dims"], dtype=np.float64)
    p = lay["pad"]
    if isinstance(samples, _c.SamplesFile):
        samples.read_into(mesh, tuple(p))
    else:
        _fill(mesh[p[0]:p[0] + shape[0], p[1]:p[1] + shape[1], p[2]:p[2] + shape[2]], samples)
    _c.fit_inplace(shape, orders, mesh, threads)
    aff = _affine12(affine, spacing)
    vol = Volume(mesh, orders, placement=_c.fit_placement(shape, orders, aff))
    vol.samples_shape = shape
    vol.shift = lay["shift"]
    vol.affine = np.vstack([np.reshape(aff if aff is not None else
                                       [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0], (3, 4)),
                            [0, 0, 0, 1]])
    return vol


def render(volume: Volume, camera: Camera, iso=None, threads: int = 0, *, iso_below=None,
           caps: bool = True, light=None, specular=None, ambient: Optional[float] = None,
           diffuse: Optional[float] = None, two_sided: bool = False, mip: bool = False,
           minip: bool = False, progress: Optional[Progress] = None) -> Image:
    """Direct exact render. iso (or iso_below: the first q <= level) turns
    the shaded iso-surface on; "auto" is Otsu's threshold of the
    coefficients. light: None (the key light, up-left of the eye), "head"
    or (dx, dy, dz) in the camera frame; specular K or (K, exponent); caps:
    a ray entering D inside the solid shows D's face. mip / minip: the
    exact maximum / minimum of q along each ray (Image.extremum).
    progress: see Progress."""
    shading, sf = _surface(lambda: volume.coeffs, iso, iso_below, caps, light, specular,
                           ambient, diffuse, two_sided)
    return Image(_c.render(volume._raw, camera._raw, shading, sf, _extremum(mip, minip),
                           threads, progress))


COLORMAPS = ("viridis", "ct", "gray")


def transfer(colormap, values=None, lo=None, hi=None):
    """A transfer function as (q, rgb, opacity): colormap a built-in name
    (COLORMAPS; spread over [lo, hi], by default the range of values), a
    path to a JSON ({"points": [[q, r, g, b], ...], "opacity": k}) or CSV
    (lines q,r,g,b) file, or such a list of points."""
    opacity = 1.0
    if isinstance(colormap, str) and colormap in COLORMAPS:
        if lo is None or hi is None:
            v = np.asarray(values)
            lo = float(v.min()) if lo is None else lo
            hi = float(v.max()) if hi is None else hi
        if not lo < hi:
            raise Error(f"colormap {colormap}: the value range {lo:g}..{hi:g} is empty; give "
                        f"one (lo < hi)")
        q, rgb = _c.colormap(colormap, float(lo), float(hi))
        return np.frombuffer(q, np.float64), np.frombuffer(rgb, np.float64).reshape(-1, 3), 1.0
    if isinstance(colormap, (str, os.PathLike)):
        path = os.fspath(colormap)
        if not os.path.isfile(path):
            raise Error(f"colormap {path}: neither a built-in map ({', '.join(COLORMAPS)}) "
                        f"nor a file")
        with open(path, "rb") as f:
            text = f.read().decode("utf-8")
        if path.endswith(".json"):
            import json  # noqa: PLC0415
            d = json.loads(text, object_pairs_hook=_no_duplicates)
            pts, opacity = d["points"], float(d.get("opacity", 1.0))
        else:
            pts = [[float(x) for x in line.split(",")] for line in text.splitlines()
                   if line.strip() and not line.lstrip().startswith("#")]
    else:
        pts = colormap
    pts = np.asarray(pts, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 4:
        raise Error("colormap points: rows of q, r, g, b")
    return np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1:]), opacity


def _emission(volume: Volume, colormap, color_volume, value_range):
    """The emission arguments of the extension (tf_q, tf_rgb, opacity,
    colour channels) and the Volumes they borrow (keep them alive)."""
    if (colormap is None) == (color_volume is None):
        raise ValueError("give colormap or color_volume")
    if colormap is not None:
        lo, hi = value_range if value_range is not None else (None, None)
        q, rgb, opacity = transfer(colormap, volume.coeffs, lo, hi)
        return (q, np.ascontiguousarray(rgb), opacity, None), ()
    cv = np.asarray(color_volume, dtype=np.float64)
    if cv.shape != volume.coeffs.shape + (3,):
        raise ValueError(f"color_volume: shape {cv.shape}, expected "
                         f"{volume.coeffs.shape + (3,)}")
    chans = tuple(Volume(np.ascontiguousarray(cv[..., c]), volume.order, volume.domain,
                         volume.placement.ravel()) for c in range(3))
    return (None, None, 1.0, tuple(c._raw for c in chans)), chans


def render_color(volume: Volume, camera: Camera, *, colormap=None, color_volume=None,
                 value_range=None, sigma: float = 1.0, tol: float = 1e-6, background=(0.0, 0.0, 0.0),
                 threads: int = 0, max_pieces: int = 100000,
                 progress: Optional[Progress] = None):
    """Emission-absorption render (docs/math.md, Colour): (rgba, err) float64
    arrays of shape (h, w, 4) and (h, w). colormap: see transfer() (range
    value_range (lo, hi) places a built-in one); or color_volume: RGB coefficients of
    shape volume.coeffs.shape + (3,), on the volume's mesh. tol: the
    emission's relative tolerance; err: each pixel's error estimate."""
    info = camera.info
    h, w = info["height"], info["width"]
    args, _ = _emission(volume, colormap, color_volume, value_range)
    rgba, err = _c.render_color(volume._raw, camera._raw, float(sigma), float(tol),
                                tuple(float(b) for b in background), *args, threads,
                                int(max_pieces), progress)
    return (np.frombuffer(rgba, np.float64).reshape(h, w, 4),
            np.frombuffer(err, np.float64).reshape(h, w))


_FOOTPRINTS = {None: 0, "pages": 1, "table": 2}


def preprocess(volume: Volume, camera: Camera, path: Union[str, os.PathLike], *, bits: int = 8,
               bound: str = "tight", seed: int = 1, threads: int = 0, brick: int = 8,
               editable: Optional[Sequence[Tuple[int, int]]] = None,
               mem: Union[int, str, None] = None, progress: Optional[Progress] = None,
               footprints: Optional[str] = None, table_nodes: int = 0,
               shard: Optional[Tuple[int, int]] = None) -> None:
    """Build a weight store (docs/store-format.md); editable=((i0,i1),(j0,j1),(k0,k1)).
    footprints: "table" (one footprint table for every interior coefficient;
    orthographic views only), "pages" (every footprint, quantized to `bits`),
    or None: a table for an orthographic camera, pages otherwise; table_nodes:
    nodes a pixel of the table (0: the default). shard (K, N): write part K
    of N (1 <= K <= N) instead, a balanced range of the pages (page stores;
    merge() joins the N parts into the store byte for byte). A cancelled run
    leaves no file (an existing one stays as it was)."""
    if footprints not in _FOOTPRINTS:
        raise ValueError(f"footprints {footprints!r}: expected 'table', 'pages' or None")
    ed = None if editable is None else tuple(tuple(int(x) for x in r) for r in editable)
    k, n = (0, 0) if shard is None else (int(shard[0]), int(shard[1]))
    if shard is not None and footprints is None:
        footprints = "pages"  # parts are of page stores
    _c.preprocess(volume._raw, camera._raw, os.fspath(path), bits, _BOUNDS[bound], seed,
                  threads, brick, ed, _bytes(mem), _FOOTPRINTS[footprints], table_nodes, k, n,
                  progress)


def shard_pages(volume: Volume, camera: Camera, shard: Tuple[int, int], *, brick: int = 8,
                editable=None) -> Tuple[int, int]:
    """(first, count): the pages part K of N holds (preprocess's split)."""
    ed = None if editable is None else tuple(tuple(int(x) for x in r) for r in editable)
    return _c.shard_pages(volume._raw, camera._raw, int(brick), ed, int(shard[0]), int(shard[1]))


def merge(parts: Sequence[Union[str, os.PathLike]], out: Union[str, os.PathLike], *,
          manifest: bool = False) -> None:
    """Join preprocess's parts into the store at out (byte for byte the
    store preprocess writes without shards), or with manifest=True write a
    manifest of them, which Store() opens as that store (docs/store-format.md,
    Parts and manifests). Bad sets of parts raise Error naming the file."""
    _c.merge([os.fspath(p) for p in parts], os.fspath(out), bool(manifest))


class Store:
    """An open weight store, read under a RAM budget. A context manager."""

    def __init__(self, path: Union[str, os.PathLike], mem: Union[int, str, None] = None):
        self._raw = _c.Store(os.fspath(path), _bytes(mem))

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._raw.close()

    @property
    def info(self) -> dict:
        return self._raw.info()

    def camera(self, view: Optional[str] = None) -> Camera:
        """The store's camera, or a mapped view's ('-x' or '-y,x,z')."""
        return Camera(self._raw.camera(view))

    def render(self, coeffs, threads: int = 0, view: Optional[str] = None, *,
               progress: Optional[Progress] = None) -> Image:
        """Full render from the store; view: an axis ('-x') or a map ('-y,x,z:reversed')."""
        arr = np.ascontiguousarray(coeffs, dtype=np.float64)
        return Image(self._raw.render(arr, threads, view, progress))

    def render_pages(self, coeffs, first: int, count: int, *, base: bool = False,
                     threads: int = 0) -> Tuple[np.ndarray, np.ndarray]:
        """(tau, alpha) (H, W): tau of pages [first, first + count) alone (with
        base, plus the base image); partial images of a partition of the
        pages, one with the base, add up to render's tau (to rounding). alpha:
        render's. Page stores only."""
        arr = np.ascontiguousarray(coeffs, dtype=np.float64)
        cam = self._raw.camera(None).info()
        tau, alpha = self._raw.render_pages(arr, int(first), int(count), bool(base),
                                            int(threads))
        shape = (cam["height"], cam["width"])
        return (np.frombuffer(tau, np.float64).reshape(shape),
                np.frombuffer(alpha, np.float64).reshape(shape))

    def footprint(self, i: int, j: int, k: int):
        """(rows, cols, qv, weights) arrays of coefficient (i, j, k)."""
        r, c, q, w = self._raw.footprint(i, j, k)
        return (np.frombuffer(r, np.int32), np.frombuffer(c, np.int32),
                np.frombuffer(q, np.uint32), np.frombuffer(w, np.float64))

    def views(self) -> list:
        """Every symmetry map the store serves."""
        return self._raw.views()

    def map_axis(self, axis: str) -> str:
        return self._raw.map_axis(axis)

    @property
    def cache(self) -> dict:
        return self._raw.cache()


class _Sculpting:
    """What Session and SceneSession share: the context manager, batches
    turned into the arrays the extension takes, brushes and statistics.
    Subclasses set self._raw."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._raw.close()

    @staticmethod
    def _arrays(ops, indices, values):
        """(op codes, (n, 3) int32 indices, (n,) values): ops one name for
        all or one per value."""
        val = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
        ijk = np.ascontiguousarray(indices, dtype=np.int32).reshape(-1, 3)
        if isinstance(ops, str):
            codes = np.full(len(val), _EDIT_OPS[ops], dtype=np.int32)
        else:
            codes = np.asarray([_EDIT_OPS[o] for o in ops], dtype=np.int32)
        if not (len(codes) == len(ijk) == len(val)):
            raise ValueError("one op and one index triple per value")
        return codes, ijk, val

    def brush(self, op: str, center: Vec3, radius: float, amount: float):
        """'add', 'sub', 'smooth' or 'set' (docs/sessions.md), in world
        space; returns the dirty rectangle."""
        return self._raw.brush(_BRUSHES[op], tuple(center), radius, amount)

    @property
    def stats(self) -> dict:
        return self._raw.stats()


class Session(_Sculpting):
    """A sculpting session (docs/sessions.md). Session(store, coeffs) or
    Session.storeless(volume, camera). A context manager."""

    def __init__(self, store: Optional[Store], coeffs=None, *, iso=None,
                 mode: str = "tau", sigma: float = 1.0, threads: int = 0, _camera=None,
                 progress: Optional[Progress] = None, table_nodes: int = 0, **surface):
        """iso, iso_below, caps, light, specular, ambient, diffuse and
        two_sided as in render(); shading follows every edit exactly.
        progress (see Progress) reports the initial render and every later
        edit, brush and added view, until set_progress replaces it.
        table_nodes (storeless orthographic views): nodes a pixel of the
        view's footprint table, 0 the default, -1 none (every footprint
        integrated exactly at each edit)."""
        self._volume = coeffs if store is None else None
        self._color_keep = ()
        if store is None:
            shading, sf = _surface(lambda: coeffs.coeffs, iso, **_surface_kw(surface))
            self._raw = _c.Session(None, coeffs._raw, _camera._raw, _MODES[mode], sigma,
                                   shading, sf, threads, progress, table_nodes)
        else:
            arr = np.ascontiguousarray(coeffs, dtype=np.float64)
            shading, sf = _surface(lambda: arr, iso, **_surface_kw(surface))
            self._raw = _c.Session(store._raw, arr, None, _MODES[mode], sigma, shading, sf,
                                   threads, progress, table_nodes)
        self._stores = [store] if store is not None else []

    @classmethod
    def storeless(cls, volume: Volume, camera: Camera, **kw) -> "Session":
        """No store: footprints found at each edit, from the view's footprint
        table for interior coefficients of an orthographic view, otherwise
        integrated exactly."""
        return cls(None, volume, _camera=camera, **kw)

    def set_progress(self, progress: Optional[Progress]) -> None:
        """Progress and cancel of the later edits, brushes and added views
        (None: none). A cancelled edit changes nothing."""
        self._raw.set_progress(progress)

    def table(self, view: int = 0) -> Optional[dict]:
        """The footprint table view `view` takes interior footprints from
        (its store's, or its own when storeless and orthographic): kind,
        nodes, taps, max_weight, max_error (every weight is within twice
        it), rms_error, footprint, bytes, interior, boundary; None if the
        view has none."""
        return self._raw.table(view)

    def set(self, indices, values):
        """Set coefficients: indices (n, 3), values (n,). One atomic batch;
        returns the dirty rectangle (x0, y0, x1, y1) of view 0."""
        return self.edit("set", indices, values)

    def add(self, indices, deltas):
        """Add to coefficients, as set."""
        return self.edit("add", indices, deltas)

    def edit(self, ops, indices, values):
        """Mixed batch: ops 'set'/'add' for all, or one per value."""
        return self._raw.edit(*self._arrays(ops, indices, values))

    def set1(self, i: int, j: int, k: int, value: float):
        """One coefficient (the fast path)."""
        return self._raw.edit1(0, i, j, k, value)

    def add1(self, i: int, j: int, k: int, delta: float):
        return self._raw.edit1(1, i, j, k, delta)

    def image(self, view: int = 0) -> Image:
        """A copy of the view's current image."""
        return Image(self._raw.image(view))

    @property
    def coeffs(self) -> np.ndarray:
        """Read-only view of the current coefficients (it follows later
        edits and stays valid after close())."""
        return np.asarray(self._raw.coeffs_plane())

    def add_view(self, store: Store, view: Optional[str] = None) -> int:
        """Keep another view current: a store (same mesh) through an axis or map."""
        self._stores.append(store)
        return self._raw.add_view(store._raw, view)

    def add_camera(self, camera: Camera) -> int:
        """Keep a storeless view current."""
        return self._raw.add_camera(camera._raw)

    def take_dirty(self, view: int = 0) -> Tuple[int, int, int, int]:
        """The union of the rectangles (x0, y0, x1, y1) the edits changed
        since the last call (empty: x0 >= x1); the record starts again."""
        return self._raw.take_dirty(view)

    def display(self, rect=None, view: int = 0, *, sigma: float = 1.0, blend: float = 0.7,
                window=None, color=(1.0, 1.0, 1.0)):
        """(Y, RGB) float32 arrays of rect (x0, y0, x1, y1; None: the whole
        view), shapes (h, w) and (h, w, 3), derived straight from the
        session's planes: an interactive frame costs its dirty rectangle,
        not the image.  The same values as image(view).display(...) there;
        sigma must be given (a rectangle has no image-wide automatic one)."""
        if rect is None:
            h, w = self.image(view).tau.shape
            rect = (0, 0, w, h)
        x0, y0, x1, y1 = (int(v) for v in rect)
        lo, hi = window if window is not None else (0.0, 0.0)
        Y, rgb = self._raw.display(view, (x0, y0, x1, y1), float(sigma), float(blend),
                                   (float(lo), float(hi)), tuple(float(c) for c in color))
        h, w = max(y1 - y0, 0), max(x1 - x0, 0)
        return (np.frombuffer(Y, np.float32).reshape(h, w),
                np.frombuffer(rgb, np.float32).reshape(h, w, 3))

    def display_planes(self, rect=None, view: int = 0, *, sigma: float = 1.0, window=None):
        """(Y, S) float64 arrays of rect, shape (h, w): what display() blends,
        before any rounding, for a client that colours on its own. Y is the
        gray value; S the shade where the ray met the surface, NaN elsewhere
        (everywhere without shading). Per channel, RGB = clip(blend * color
        * S + (1 - blend) * Y) where S is a number, clip((1 - blend) * Y)
        where not in a shaded view, Y without shading: evaluated as written
        in doubles, then rounded to float32, the bits of display()."""
        if rect is None:
            h, w = self.image(view).tau.shape
            rect = (0, 0, w, h)
        x0, y0, x1, y1 = (int(v) for v in rect)
        lo, hi = window if window is not None else (0.0, 0.0)
        Y, S = self._raw.display_planes(view, (x0, y0, x1, y1), float(sigma),
                                        (float(lo), float(hi)))
        h, w = max(y1 - y0, 0), max(x1 - x0, 0)
        return (np.frombuffer(Y, np.float64).reshape(h, w),
                np.frombuffer(S, np.float64).reshape(h, w))

    def set_color(self, colormap=None, *, color_volume=None, value_range=None,
                  sigma: float = 1.0, tol: float = 1e-6, background=(0.0, 0.0, 0.0),
                  threads: int = 0, max_pieces: int = 100000) -> None:
        """Keep a coloured image of every view as well (render_color's
        options, or color_volume= RGB coefficients on the mesh, kept by the
        session); each edit integrates again the rays whose tau changed,
        from the mark before the edit's box, so color_image() equals
        render_color of the current coefficients to rounding (within the
        two error estimates where an adaptive choice falls the other way);
        undo and redo integrate their rays whole (storeless and table-store
        sessions; on a page store, rays whose weights quantized to zero
        keep their colour). set_color(None) turns it off."""
        if colormap is None and color_volume is None:
            self._raw.set_color(None)
            self._color_keep = ()
            return
        vol = self._volume_like()
        args, keep = _emission(vol, colormap, color_volume, value_range)
        self._raw.set_color(float(sigma), float(tol), tuple(float(b) for b in background), *args,
                            threads, int(max_pieces))
        self._color_keep = keep  # the colour channels the C session reads

    def color_image(self, view: int = 0, rect=None):
        """(rgba, err) float64 arrays of rect (None: the whole view)."""
        if rect is None:
            h, w = self.image(view).tau.shape
            rect = (0, 0, w, h)
        x0, y0, x1, y1 = (int(v) for v in rect)
        rgba, err = self._raw.color(view, (x0, y0, x1, y1))
        hh, ww = max(y1 - y0, 0), max(x1 - x0, 0)
        return (np.frombuffer(rgba, np.float64).reshape(hh, ww, 4),
                np.frombuffer(err, np.float64).reshape(hh, ww))

    def _volume_like(self) -> "Volume":
        """A Volume over the current coefficients with the session's mesh
        (for ranges and shapes)."""
        if self._volume is None:
            raise Error("set_color: from Python, colour takes a storeless session (a store "
                        "session does not hold the Volume the options are checked against)")
        return self._volume

    def set_history(self, size: Union[int, str, None]) -> None:
        """Keep an undo history of at most size bytes (an int or "256M";
        0 or None: none, the default). Undo and redo then write back the
        recorded values: the session returns to the same bits."""
        self._raw.set_history(_bytes(size) if size else 0)

    def begin_step(self) -> None:
        """The edits and brushes from here to end_step are one undo step (a
        stroke); undo and redo end an open step."""
        self._raw.step(True)

    def end_step(self) -> None:
        self._raw.step(False)

    def step(self):
        """begin_step and end_step as a context manager."""
        import contextlib  # noqa: PLC0415

        @contextlib.contextmanager
        def _step():
            self.begin_step()
            try:
                yield self
            finally:
                self.end_step()

        return _step()

    def undo(self) -> Tuple[int, int, int, int]:
        """Undo the last step; returns view 0's changed rectangle. Raises
        Error with nothing to undo, or without a history."""
        return self._raw.undo_redo(True)

    def redo(self) -> Tuple[int, int, int, int]:
        """Redo the step undo last took back."""
        return self._raw.undo_redo(False)

    @property
    def history(self) -> dict:
        """{"undo": steps, "redo": steps, "bytes": held, "max_bytes": budget}."""
        return self._raw.history()


# ---------------------------------------------------------------------------
# Scenes of several placed patches (docs/scenes.md), when the library was
# built with them (have_scenes).
# ---------------------------------------------------------------------------

have_scenes = bool(_c.have_scenes)
#: The C library's version (its header is the one place it is written).
__version__ = _c.version
#: The instruction set the kernels run with: "generic", "avx2", "avx512"
#: (chosen from the CPU; SPLINECAST_CPU forces one) or "native".
cpu_path = _c.cpu_path
have_embree = bool(_c.have_embree)
_SETUPS = {"auto": 0, "plain": 1, "embree": 2}


def _need_scenes():
    if not have_scenes:
        raise Error("splinecast was built without scenes (cJSON was not found at build time)")


class Scene:
    """Patches, each a Volume with its own coefficients, orders, domain and
    placement. Scene(path) reads a scene file; Scene([vol, ...]) copies the
    volumes' coefficients. tau sums over patches; shading takes the nearest
    hit over patches."""

    def __init__(self, source: Union[str, os.PathLike, Sequence[Volume], None] = None):
        _need_scenes()
        if source is None or isinstance(source, (list, tuple)):
            self._raw = _c.Scene()
            for v in source or []:
                self.add(v)
        else:
            self._raw = _c.Scene(os.fspath(source))

    def add(self, volume: Volume, color=None) -> int:
        """Add a patch (its coefficients are copied); returns its index.
        color: its colour volume, RGB coefficients of shape
        volume.coeffs.shape + (3,) (copied), for render_color without a
        colormap."""
        p = self._raw.add(volume._raw)
        if color is not None:
            self.set_color(p, color)
        return p

    def set_color(self, p: int, color) -> None:
        """Patch p's colour volume (shape its mesh + (3,)), or None."""
        if color is None:
            self._raw.set_color(p, None)
            return
        shape = self.patch(p)["coeffs"].shape
        cv = np.asarray(color, dtype=np.float64)
        if cv.shape != shape + (3,):
            raise ValueError(f"color: shape {cv.shape}, expected {shape + (3,)}")
        self._raw.set_color(p, np.ascontiguousarray(np.moveaxis(cv, -1, 0)))

    def has_color(self, p: int) -> bool:
        return self._raw.has_color(p)

    def __len__(self) -> int:
        return self._raw.count()

    def patch_color(self, p: int):
        """Patch p's colour volume, shape its mesh + (3,) (a copy), or None."""
        raw = self._raw.patch_color(p)
        if raw is None:
            return None
        return np.frombuffer(raw, np.float64).reshape(self.patch(p)["coeffs"].shape + (3,)).copy()

    def patch(self, p: int) -> dict:
        """Patch p: coeffs (a read-only view), order, domain, placement."""
        buf, order, domain, pl = self._raw.patch(p)
        return {"coeffs": np.asarray(buf), "order": order,
                "domain": "full" if domain == 1 else "valid", "placement": pl}

    def camera(self, width: int = 512, height: int = 512, *, axis: Optional[str] = None,
               dir: Optional[Vec3] = None, up: Optional[Vec3] = None,
               center: Optional[Vec3] = None, pixel_size: Optional[float] = None,
               eye: Optional[Vec3] = None, target: Optional[Vec3] = None,
               fovy: float = 40.0, zoom: float = 1.0) -> Camera:
        """As Volume.camera, framing the world box of all patches."""
        return Camera(self._raw.camera(width, height, axis, dir, up, center, pixel_size, eye,
                                       target, fovy, float(zoom)))

    def _values(self) -> np.ndarray:
        return np.concatenate([self.patch(p)["coeffs"].ravel() for p in range(len(self))])

    def render(self, camera: Camera, iso=None, threads: int = 0, ray_setup: str = "auto", *,
               mip: bool = False, minip: bool = False, progress: Optional[Progress] = None,
               **surface) -> Image:
        """Direct exact render; ray_setup 'auto', 'plain' or 'embree'; the
        surface and projection keywords as in render() (each patch's own
        iso-surface and extremum, the nearest and the largest)."""
        shading, sf = _surface(self._values, iso, **_surface_kw(surface))
        return Image(self._raw.render(camera._raw, shading, sf, _extremum(mip, minip), threads,
                                      _SETUPS[ray_setup], progress))

    def render_color(self, camera: Camera, *, colormap=None, value_range=None,
                     sigma: float = 1.0, tol: float = 1e-6, background=(0.0, 0.0, 0.0),
                     threads: int = 0, max_pieces: int = 100000, ray_setup: str = "auto",
                     progress: Optional[Progress] = None):
        """Emission and absorption through the patches, as render_color()
        (a transfer function: see transfer(); a built-in one over all
        patches' values unless value_range): each ray's chords in the
        patches front to back. Where patches overlap their q adds, and the
        colour is the map of the sum. colormap None: each patch emits its
        own colour volume (add(..., color=) or the scene file's "color";
        every patch needs one, and they may touch, not overlap)."""
        info = camera.info
        h, w = info["height"], info["width"]
        if colormap is None:
            q = rgb = None
            opacity = 1.0
        else:
            lo, hi = value_range if value_range is not None else (None, None)
            q, rgb, opacity = transfer(colormap, self._values(), lo, hi)
            rgb = np.ascontiguousarray(rgb)
        rgba, err = self._raw.render_color(camera._raw, float(sigma), float(tol),
                                           tuple(float(b) for b in background), q, rgb,
                                           opacity, threads, int(max_pieces),
                                           _SETUPS[ray_setup], progress)
        return (np.frombuffer(rgba, np.float64).reshape(h, w, 4),
                np.frombuffer(err, np.float64).reshape(h, w))

    def preprocess(self, camera: Camera, path: Union[str, os.PathLike], *, bits: int = 8,
                   bound: str = "tight", seed: int = 1, threads: int = 0, brick: int = 8,
                   mem: Union[int, str, None] = None,
                   progress: Optional[Progress] = None) -> None:
        """One store over all patches (docs/store-format.md, scene stores)."""
        self._raw.preprocess(camera._raw, os.fspath(path), bits, _BOUNDS[bound], seed, threads,
                             brick, _bytes(mem), progress)


class SceneStore:
    """An open scene store. A context manager."""

    def __init__(self, path: Union[str, os.PathLike], mem: Union[int, str, None] = None):
        _need_scenes()
        self._raw = _c.SceneStore(os.fspath(path), _bytes(mem))

    def __enter__(self) -> "SceneStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._raw.close()

    @property
    def numbering(self) -> list:
        """The global number of each patch's first coefficient, then the total."""
        return self._raw.numbering()

    def camera(self) -> Camera:
        return Camera(self._raw.camera())

    def render(self, scene: Scene, threads: int = 0, *,
               progress: Optional[Progress] = None) -> Image:
        """tau from the store, the coefficients taken from scene."""
        return Image(self._raw.render(scene._raw, threads, progress))


class SceneSession(_Sculpting):
    """Sculpting a scene: SceneSession(store, scene) or
    SceneSession.storeless(scene, camera). Edits name (patch, i, j, k);
    brushes reach every patch. A context manager."""

    def __init__(self, store: Optional[SceneStore], scene: Scene, *,
                 iso=None, mode: str = "tau", sigma: float = 1.0,
                 threads: int = 0, _camera=None, progress: Optional[Progress] = None,
                 table_nodes: int = 0, **surface):
        """progress (see Progress): of the initial render and every later
        edit and brush, until set_progress replaces it."""
        self._shapes = [scene.patch(p)["coeffs"].shape for p in range(len(scene))]
        shading, sf = _surface(scene._values, iso, **_surface_kw(surface))
        self._raw = _c.SceneSession(None if store is None else store._raw, scene._raw,
                                    None if _camera is None else _camera._raw, _MODES[mode],
                                    sigma, shading, sf, threads, progress, table_nodes)
        self._store = store

    @classmethod
    def storeless(cls, scene: Scene, camera: Camera, **kw) -> "SceneSession":
        return cls(None, scene, _camera=camera, **kw)

    def set_progress(self, progress: Optional[Progress]) -> None:
        """Progress and cancel of the later edits and brushes (None: none);
        a cancelled batch changes no patch."""
        self._raw.set_progress(progress)

    def edit(self, ops, patches, indices, values):
        """One atomic batch: ops ('set'/'add', or one for all), patches (n,
        or one for all), indices (n, 3), values (n,). Returns the dirty
        rectangle."""
        codes, ijk, val = self._arrays(ops, indices, values)
        pat = np.ascontiguousarray(np.broadcast_to(patches, val.shape), dtype=np.int32)
        return self._raw.edit(codes, pat, ijk, val)

    def set(self, patch, indices, values):
        return self.edit("set", patch, indices, values)

    def add(self, patch, indices, deltas):
        return self.edit("add", patch, indices, deltas)

    def image(self) -> Image:
        return Image(self._raw.image())

    def coeffs(self, patch: int) -> np.ndarray:
        """Read-only view of patch's current coefficients."""
        return np.asarray(self._raw.coeffs_plane(patch)).reshape(self._shapes[patch])

    def set_color(self, colormap=None, *, patch_colors: bool = False, value_range=None,
                  sigma: float = 1.0, tol: float = 1e-6, background=(0.0, 0.0, 0.0),
                  threads: int = 0, max_pieces: int = 100000) -> None:
        """Keep a coloured image of the view as well (Scene.render_color's
        options; a built-in map spans the patches' current values unless
        value_range); each edit and brush integrates again, whole, the rays
        whose tau it changed, so color_image() equals Scene.render_color of
        the current coefficients (overlapping patches: q adds).
        patch_colors=True instead of a colormap: each patch emits the colour
        volume its scene had when the session was made (every patch needs
        one; they may touch, not overlap; edits change the density, not
        the colour). On failure the colour the session had stays;
        set_color(None) turns it off."""
        if colormap is not None and patch_colors:
            raise ValueError("set_color: a colormap or patch_colors, not both")
        if colormap is None and not patch_colors:
            self._raw.set_color(None)
            return
        q = rgb = None
        opacity = 1.0
        if colormap is not None:
            values = np.concatenate([self.coeffs(p).ravel() for p in range(len(self._shapes))])
            lo, hi = value_range if value_range is not None else (None, None)
            q, rgb, opacity = transfer(colormap, values, lo, hi)
            rgb = np.ascontiguousarray(rgb)
        self._raw.set_color(float(sigma), float(tol), tuple(float(b) for b in background), q,
                            rgb, opacity, threads, int(max_pieces))

    def color_image(self, rect=None):
        """(rgba, err) float64 arrays of rect (None: the whole view)."""
        if rect is None:
            h, w = self.image().tau.shape
            rect = (0, 0, w, h)
        x0, y0, x1, y1 = (int(v) for v in rect)
        rgba, err = self._raw.color((x0, y0, x1, y1))
        hh, ww = max(y1 - y0, 0), max(x1 - x0, 0)
        return (np.frombuffer(rgba, np.float64).reshape(hh, ww, 4),
                np.frombuffer(err, np.float64).reshape(hh, ww))
