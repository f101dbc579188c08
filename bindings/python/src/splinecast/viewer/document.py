"""What the viewer shows and edits, without the web: the volume, the
current view and its session (with the side views), picking, strokes,
undo and redo, orbit previews, saving, and frames as binary planes.

Frames carry the two doubles every displayed value is blended from
(Session.display_planes: the gray value Y and the shade S, NaN where no
surface), so that the page colours them itself (blend, surface colour,
shaded or transparent) and its 8-bit pixels equal `splinecast render
--png`'s for the same view.  Methods are called from one thread at a
time (the server's library thread)."""
from __future__ import annotations

import os
import struct
import tempfile
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from .. import Error, _bytes, auto_sigma, otsu
from .camera import ViewSpec
from .options import Options, camera_kwargs, level, surface_kwargs
from .subjects import SceneSubject, VolumeSubject

# kind (1 = frame), flags, view, x0, y0, x1, y1, width, height, seq, pad, pad
FRAME = struct.Struct("<BBHiiiiiiIII")
FLAG_SHADE = 1    # an S plane follows Y
FLAG_PREVIEW = 2  # a low-resolution preview of a view being turned
FLAG_COLOR = 4    # R, G, B doubles (interleaved) instead of Y and S
PREVIEW_SCALE = 2  # preview side = view side / 2 (a 512^2 view previews at 256^2)


@dataclass
class Stamp:
    op: str
    center: Tuple[float, float, float]
    radius: float
    amount: float


class Document:
    def __init__(self, opts: Options):
        a = opts.args
        self.args = a
        self.out_coeffs = opts.out_coeffs
        self.width, self.height = a.size
        self.threads = a.threads
        history = _bytes(a.history) if a.history not in ("0", "") else 0
        if opts.scene is not None:
            self.subject = SceneSubject(opts.scene, a.store, a.mem)
        else:
            self.subject = VolumeSubject(opts.volume, a.store, a.mem, opts.extra_axes, history)
        self.labels = ["main"] + list(opts.extra_axes)
        self.iso = level(a)
        self.surface = surface_kwargs(a)
        # "auto" becomes its number once (Otsu's threshold, as render prints
        # it), so that every session and preview after uses the same level
        if self.iso == "auto":
            self.iso = otsu(self.subject.values())
        if self.surface.get("iso_below") == "auto":
            self.surface["iso_below"] = otsu(self.subject.values())
        self.blend, self.color, self.window = a.blend, tuple(a.color), a.window
        cam = self.subject.store_camera()
        self.on_store = cam is not None
        if cam is not None:
            info = cam.info
            self.width, self.height = info["width"], info["height"]
        else:
            cam = self.subject.camera(self.width, self.height, **camera_kwargs(a))
        self.spec = ViewSpec(cam.info)
        self.live = None
        self._build(cam, self.subject.initial())
        # each view's display scale, as render computes it for that view (auto:
        # from its first image), kept through later turns and edits
        self.sigmas = []
        for v in range(len(self.views())):
            img = self.live.image(v)
            self.sigmas.append(auto_sigma(img.tau, img.alpha) if a.sigma == "auto"
                               else float(a.sigma))
        # colour: emission and absorption, as render --colormap (the main
        # view's sigma for every view)
        self.colored = a.colored
        self._color_kw = None
        if self.colored:
            self._color_kw = dict(colormap=a.colormap, value_range=a.color_range,
                                  sigma=self.sigmas[0], tol=a.tol, background=tuple(a.background),
                                  threads=self.threads)
            if a.color_volume is not None:  # (volumes only: a scene's options refuse it)
                self._color_kw["color_volume"] = a.color_volume
            if a.patch_colors:  # (scenes only: each patch's colour volume)
                self._color_kw["patch_colors"] = True
            self.live.s.set_color(**self._color_kw)
        self.stroke: Optional[List[Stamp]] = None
        self.stroke_args = None
        self.strokes = 0

    # -- sessions ---------------------------------------------------------

    @property
    def shaded(self) -> bool:
        return self.iso is not None or "iso_below" in self.surface

    def _session_kw(self) -> dict:
        return dict(iso=self.iso, threads=self.threads, **self.surface)

    def _build(self, cam, coeffs) -> None:
        """A new live session for cam from coeffs (copied)."""
        old = self.live
        self.live = self.subject.open(cam, coeffs, self._session_kw(), self.on_store,
                                      (self.width, self.height))
        self.camera = cam
        if getattr(self, "_color_kw", None):
            self.live.s.set_color(**self._color_kw)
        if old is not None:
            old.close()

    def views(self) -> list:
        """[(width, height)] of every view the session keeps current."""
        return self.live.sizes

    def state(self) -> dict:
        """What the page shows besides pixels."""
        hist = self.live.history()
        return {"type": "state", "views": [{"width": w, "height": h, "shaded": self.shaded,
                                            "label": self.labels[i]}
                                           for i, (w, h) in enumerate(self.views())],
                "blend": self.blend, "color": list(self.color), "sigma": self.sigmas[0],
                "iso": self.iso, "undo": hist["undo"], "redo": hist["redo"],
                "strokes": self.strokes, "on_store": self.on_store,
                "scene": self.subject.scene, "colored": self.colored,
                "out_coeffs": os.path.basename(self.out_coeffs)}

    # -- frames -----------------------------------------------------------

    def _frame(self, view, rect, seq, Y, S, flags, size, shade) -> bytes:
        x0, y0, x1, y1 = rect
        w, h = size
        head = FRAME.pack(1, flags | (FLAG_SHADE if shade else 0), view, x0, y0, x1, y1, w, h,
                          seq & 0xFFFFFFFF, 0, 0)
        return head + Y.tobytes() + (S.tobytes() if shade else b"")

    def frame(self, view: int, rect, seq: int = 0) -> bytes:
        """One binary frame: the header, then Y and (shaded) S of rect; or,
        coloured, its R, G, B."""
        if self.colored:  # R, G, B in place of Y, no S
            return self._frame(view, rect, seq, self.live.color(view, rect), None, FLAG_COLOR,
                               self.views()[view], False)
        Y, S = self.live.planes(view, rect, self.sigmas[view], self.window)
        return self._frame(view, rect, seq, Y, S, 0, self.views()[view], self.shaded)

    def full_frames(self, seq: int = 0) -> List[bytes]:
        return [self.frame(v, (0, 0, w, h), seq) for v, (w, h) in enumerate(self.views())]

    def dirty_frames(self, seq: int) -> List[bytes]:
        out = []
        for v in range(len(self.views())):
            r = self.live.take_dirty(v)
            if r[0] < r[2] and r[1] < r[3]:
                out.append(self.frame(v, r, seq))
        return out

    # -- picking and strokes ----------------------------------------------

    def pick(self, col: float, row: float, surface: bool) -> Optional[Tuple[float, float, float]]:
        """The world point under canvas pixel (col, row) of view 0: the
        iso-surface's first hit (surface and shaded), otherwise the ray's
        densest point (the exact maximum of q along it); None on a miss."""
        c, r = int(col), int(row)
        if not (0 <= c < self.width and 0 <= r < self.height):
            return None
        o, d, smin = self.camera.ray(c, r)
        o, d = np.array(o), np.array(d)
        if surface and self.shaded:
            s = self.live.surface_s(c, r)
            if np.isfinite(s):
                return tuple(float(x) for x in o + s * d)
        hit = self.live.densest(tuple(o), tuple(d), smin)
        if hit is None:
            return None
        return tuple(float(x) for x in o + hit[1] * d)

    def stroke_begin(self, op: str, radius: float, amount: float, surface: bool) -> None:
        if self.stroke is not None:
            self.stroke_end()
        self.live.begin_step()
        self.stroke, self.stroke_args = [], (op, radius, amount, surface)

    def stamp(self, col: float, row: float, seq: int) -> Tuple[Optional[Stamp], List[bytes]]:
        if self.stroke is None:
            raise Error("stamp: no stroke begun")
        op, radius, amount, surface = self.stroke_args
        at = self.pick(col, row, surface)
        if at is None:
            return None, []
        self.live.brush(op, at, radius, amount)
        st = Stamp(op, at, radius, amount)
        self.stroke.append(st)
        return st, self.dirty_frames(seq)

    def stroke_end(self) -> List[Stamp]:
        stamps = self.stroke or []
        if self.stroke is not None:
            self.live.end_step()
            if stamps:
                self.strokes += 1
        self.stroke = None
        return stamps

    def undo(self, redo: bool, seq: int) -> List[bytes]:
        self.stroke_end()
        self.live.undo(redo)
        return self.dirty_frames(seq)

    # -- the view ---------------------------------------------------------

    def turn(self, yaw: float = 0, pitch: float = 0, pan=(0.0, 0.0), zoom: float = 1.0) -> None:
        self.stroke_end()
        self.spec.orbit(yaw, pitch)
        self.spec.pan(pan[0], pan[1], self.width, self.height)
        self.spec.zoom(zoom)

    def preview(self, seq: int, surface: bool = True) -> bytes:
        """A direct render of the turned view at 1/PREVIEW_SCALE resolution;
        without the surface (the page shows only the transparent image) when
        surface is False, which halves its cost."""
        pw, ph = max(1, self.width // PREVIEW_SCALE), max(1, self.height // PREVIEW_SCALE)
        cam = self.spec.camera(self.subject, pw, ph, PREVIEW_SCALE)
        kw = self._session_kw()
        shade = surface and self.shaded
        if not shade:
            kw["iso"] = None
            kw.pop("iso_below", None)
        img = self.subject.preview(cam, self.live, kw)
        Y, S = img.display_planes((0, 0, pw, ph), self.sigmas[0], window=self.window)
        return self._frame(0, (0, 0, pw, ph), seq, Y, S, FLAG_PREVIEW, (pw, ph), shade)

    def settle(self, seq: int) -> List[bytes]:
        """The turned view at full resolution, with its new session."""
        self.on_store = False
        cam = self.spec.camera(self.subject, self.width, self.height)
        self._build(cam, self.live.coeffs())
        return self.full_frames(seq)

    def set_iso(self, iso: Optional[float], seq: int) -> List[bytes]:
        self.stroke_end()
        self.iso = iso
        self.surface.pop("iso_below", None)
        self._build(self.camera, self.live.coeffs())
        return self.full_frames(seq)

    def set_sigma(self, sigma: float, seq: int) -> List[bytes]:
        self.sigmas = [sigma] * len(self.sigmas)
        return self.full_frames(seq)

    # -- files ------------------------------------------------------------

    def save(self) -> str:
        """The coefficients to out_coeffs, atomically (a temporary file in
        the same directory, then renamed over)."""
        path = os.path.abspath(self.out_coeffs)
        fd, tmp = tempfile.mkstemp(prefix=".splinecast-", suffix=".npy",
                                   dir=os.path.dirname(path))
        try:
            with os.fdopen(fd, "wb") as f:
                np.save(f, self.live.saved())
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path

    def close(self) -> None:
        if self.live is not None:
            self.live.close()
        self.subject.close()
