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

import math
import os
import struct
import tempfile
from dataclasses import dataclass
from typing import List, Optional, Tuple

import numpy as np

from .. import Error, Session, Store, Volume, _bytes, auto_sigma, otsu
from .options import Options, camera_kwargs, level, surface_kwargs

# kind (1 = frame), flags, view, x0, y0, x1, y1, width, height, seq, pad, pad
FRAME = struct.Struct("<BBHiiiiiiIII")
FLAG_SHADE = 1    # an S plane follows Y
FLAG_PREVIEW = 2  # a low-resolution preview of a view being turned
PREVIEW_SCALE = 2  # preview side = view side / 2 (a 512^2 view previews at 256^2)


@dataclass
class Stamp:
    op: str
    center: Tuple[float, float, float]
    radius: float
    amount: float


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _rotate(v, axis, deg):
    """v rotated by deg about the unit axis (Rodrigues)."""
    a = math.radians(deg)
    v, k = np.asarray(v, float), _unit(axis)
    return v * math.cos(a) + np.cross(k, v) * math.sin(a) + k * np.dot(k, v) * (1 - math.cos(a))


class ViewSpec:
    """A camera the viewer can turn: orthographic (dir, up, center, pixel
    size) or perspective (eye, target, up, fovy), resolved from a camera."""

    def __init__(self, info: dict):
        self.persp = info["projection"] == "perspective"
        self.dir = np.array(info["dir"])
        self.up = np.array(info["up"])
        self.right = np.array(info["right"])
        self.center = np.array(info["center"])
        self.pixel_size = info["pixel_size"]
        self.eye = np.array(info["eye"])
        self.fovy = info["fovy"]
        self.dist = float(np.linalg.norm(self.center - self.eye)) if self.persp else 0.0

    def orbit(self, yaw: float, pitch: float) -> None:
        """Turn the view about the centre: yaw about the view's up, pitch
        about its right (degrees; dragging right turns the object right)."""
        for axis, deg in ((self.up, -yaw), (self.right, -pitch)):
            self.dir, self.up, self.right = (_rotate(self.dir, axis, deg),
                                             _rotate(self.up, axis, deg),
                                             _rotate(self.right, axis, deg))
        self.dir, self.up, self.right = _unit(self.dir), _unit(self.up), _unit(self.right)
        if self.persp:
            self.eye = self.center - self.dist * self.dir

    def pan(self, dx: float, dy: float, width: int, height: int) -> None:
        """Move the centre by (dx, dy) pixels of the full view."""
        ps = self.pixel_size if not self.persp else (
            2 * self.dist * math.tan(math.radians(self.fovy) / 2) / height)
        shift = -dx * ps * self.right + dy * ps * self.up
        self.center = self.center + shift
        self.eye = self.eye + shift

    def zoom(self, factor: float) -> None:
        if self.persp:
            self.dist /= factor
            self.eye = self.center - self.dist * self.dir
        else:
            self.pixel_size /= factor

    def camera(self, vol: Volume, width: int, height: int, scale: float = 1.0):
        """The camera at width x height; scale > 1 makes pixels that much
        larger (a preview of the same frame at lower resolution)."""
        if self.persp:
            return vol.camera(width, height, eye=tuple(self.eye), target=tuple(self.center),
                              up=tuple(self.up), fovy=self.fovy)
        return vol.camera(width, height, dir=tuple(self.dir), up=tuple(self.up),
                          center=tuple(self.center), pixel_size=self.pixel_size * scale)


class Document:
    def __init__(self, opts: Options):
        a = opts.args
        self.args = a
        self.volume = opts.volume
        self.out_coeffs = opts.out_coeffs
        self.width, self.height = a.size
        self.extra_axes = opts.extra_axes
        self.threads = a.threads
        self.history = _bytes(a.history) if a.history not in ("0", "") else 0
        self.iso = level(a)
        self.surface = surface_kwargs(a)
        # "auto" becomes its number once (Otsu's threshold, as render prints
        # it), so that every session and preview after uses the same level
        if self.iso == "auto":
            self.iso = otsu(self.volume.coeffs)
        if self.surface.get("iso_below") == "auto":
            self.surface["iso_below"] = otsu(self.volume.coeffs)
        self.blend, self.color, self.window = a.blend, tuple(a.color), a.window
        self.store: Optional[Store] = Store(a.store, mem=a.mem) if a.store else None
        if self.store is not None:
            cam = self.store.camera()
            info = cam.info
            self.width, self.height = info["width"], info["height"]
        else:
            cam = self.volume.camera(self.width, self.height, **camera_kwargs(a, self.volume))
        self.spec = ViewSpec(cam.info)
        self.on_store = self.store is not None
        self.session: Optional[Session] = None
        self.pick_volume: Optional[Volume] = None
        self._z = None  # view 0's z plane for picking, None when stale
        self.camera = cam
        self._build(cam, np.ascontiguousarray(self.volume.coeffs, dtype=np.float64))
        # each view's display scale, as render computes it for that view (auto:
        # from its first image), kept through later turns and edits
        self.sigmas = []
        for v in range(len(self.views())):
            img = self.session.image(v)
            self.sigmas.append(auto_sigma(img.tau, img.alpha) if a.sigma == "auto"
                               else float(a.sigma))
        self.stroke: Optional[List[Stamp]] = None
        self.stroke_args = None
        self.strokes = 0

    # -- sessions ---------------------------------------------------------

    @property
    def shaded(self) -> bool:
        return self.iso is not None or "iso_below" in self.surface

    def _session_kw(self) -> dict:
        return dict(iso=self.iso, threads=self.threads, **self.surface)

    def _volume_of(self, coeffs: np.ndarray) -> Volume:
        """A volume over coeffs (borrowed) with the input's orders, domain
        and placement."""
        v = self.volume
        return Volume(coeffs, v.order, v.domain, v.placement.ravel())

    def _build(self, cam, coeffs: np.ndarray) -> None:
        """A new session for cam from coeffs (its own copy), the side views
        added: on the store while the view is the store's, storeless after."""
        old = self.session
        kw = self._session_kw()
        if self.on_store:
            s = Session(self.store, coeffs, **kw)
        else:
            s = Session.storeless(self._volume_of(coeffs), cam, **kw)
        try:
            for ax in self.extra_axes:
                if self.on_store:
                    try:
                        s.add_view(self.store, ax)
                        continue
                    except Error:
                        pass  # the store's symmetry does not serve it
                s.add_camera(self.volume.camera(self.width, self.height, axis=ax))
            if self.history:
                s.set_history(self.history)
        except Exception:
            s.close()
            raise
        self.session, self.camera = s, cam
        self._views = [(self.width, self.height)] + [
            tuple(reversed(s.image(v).tau.shape)) for v in range(1, s.stats["views"])]
        self.pick_volume = self._volume_of(s.coeffs)
        self._z = None
        if old is not None:
            old.close()
        for v in range(len(self.views())):
            s.take_dirty(v)  # the initial image is sent whole

    def views(self) -> list:
        """[(width, height)] of every view the session keeps current."""
        return self._views

    def state(self) -> dict:
        """What the page shows besides pixels."""
        hist = self.session.history
        return {"type": "state", "views": [{"width": w, "height": h, "shaded": self.shaded,
                                            "label": "main" if i == 0 else self.extra_axes[i - 1]}
                                           for i, (w, h) in enumerate(self.views())],
                "blend": self.blend, "color": list(self.color), "sigma": self.sigmas[0],
                "iso": self.iso,
                "undo": hist["undo"], "redo": hist["redo"], "strokes": self.strokes,
                "on_store": self.on_store, "out_coeffs": os.path.basename(self.out_coeffs)}

    # -- frames -----------------------------------------------------------

    def frame(self, view: int, rect, seq: int = 0, session: Optional[Session] = None,
              flags: int = 0, size=None, shade: Optional[bool] = None) -> bytes:
        """One binary frame: the header, then Y and (shaded) S of rect."""
        s = session or self.session
        x0, y0, x1, y1 = rect
        Y, S = s.display_planes(rect, view, sigma=self.sigmas[view], window=self.window)
        w, h = size or ((self.width, self.height) if view == 0 else self.views()[view])
        shade = self.shaded if shade is None else shade
        head = FRAME.pack(1, flags | (FLAG_SHADE if shade else 0), view, x0, y0, x1, y1, w, h,
                          seq & 0xFFFFFFFF, 0, 0)
        return head + Y.tobytes() + (S.tobytes() if shade else b"")

    def full_frames(self, seq: int = 0) -> List[bytes]:
        return [self.frame(v, (0, 0, w, h), seq) for v, (w, h) in enumerate(self.views())]

    def dirty_frames(self, seq: int) -> List[bytes]:
        out = []
        for v in range(len(self.views())):
            r = self.session.take_dirty(v)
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
            if self._z is None:
                self._z = np.array(self.session.image(0).z)
            s = self._z[r, c]
            if np.isfinite(s):
                return tuple(float(x) for x in o + s * d)
        hit = self.pick_volume.ray_extremum(tuple(o), tuple(d), smin, "max")
        if hit is None:
            return None
        return tuple(float(x) for x in o + hit[1] * d)

    def stroke_begin(self, op: str, radius: float, amount: float, surface: bool) -> None:
        if self.stroke is not None:
            self.stroke_end()
        if self.history:
            self.session.begin_step()
        self.stroke, self.stroke_args = [], (op, radius, amount, surface)

    def stamp(self, col: float, row: float, seq: int) -> Tuple[Optional[Stamp], List[bytes]]:
        if self.stroke is None:
            raise Error("stamp: no stroke begun")
        op, radius, amount, surface = self.stroke_args
        at = self.pick(col, row, surface)
        if at is None:
            return None, []
        self.session.brush(op, at, radius, amount)
        self._z = None
        st = Stamp(op, at, radius, amount)
        self.stroke.append(st)
        return st, self.dirty_frames(seq)

    def stroke_end(self) -> List[Stamp]:
        stamps = self.stroke or []
        if self.stroke is not None:
            if self.history:
                self.session.end_step()
            if stamps:
                self.strokes += 1
        self.stroke = None
        return stamps

    def undo(self, redo: bool, seq: int) -> List[bytes]:
        self.stroke_end()
        (self.session.redo if redo else self.session.undo)()
        self._z = None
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
        vol = self.pick_volume
        cam = self.spec.camera(vol, pw, ph, PREVIEW_SCALE)
        kw = self._session_kw()
        shade = surface and self.shaded
        if not shade:
            kw["iso"] = None
            kw.pop("iso_below", None)
        with Session.storeless(vol, cam, table_nodes=-1, **kw) as s:
            return self.frame(0, (0, 0, pw, ph), seq, session=s, flags=FLAG_PREVIEW,
                              size=(pw, ph), shade=shade)

    def settle(self, seq: int) -> List[bytes]:
        """The turned view at full resolution, with its new session."""
        self.on_store = False
        cam = self.spec.camera(self.pick_volume, self.width, self.height)
        self._build(cam, np.array(self.session.coeffs))
        return self.full_frames(seq)

    def set_iso(self, iso: Optional[float], seq: int) -> List[bytes]:
        self.stroke_end()
        self.iso = iso
        self.surface.pop("iso_below", None)
        self._build(self.camera, np.array(self.session.coeffs))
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
                np.save(f, np.array(self.session.coeffs))
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)
        except BaseException:
            if os.path.exists(tmp):
                os.unlink(tmp)
            raise
        return path

    def close(self) -> None:
        if self.session is not None:
            self.session.close()
        if self.store is not None:
            self.store.close()
