"""What the viewer can show: one volume (a Session, with side views and an
exact undo history) or a scene of patches (a SceneSession: one view, no
history).  Each subject makes cameras, opens a live session for a camera
from given coefficients, and renders previews; each live session gives
the display planes of a rectangle, the dirty rectangles, picking, brushes,
undo and the coefficients to save."""
from __future__ import annotations

from typing import List, Optional, Tuple

import numpy as np

from .. import (Error, Scene, SceneSession, SceneStore, Session, Store, Volume, render)


class VolumeLive:
    """A Session over one volume, with its side views."""

    def __init__(self, session: Session, pick: Volume, sizes):
        self.s, self.pick, self.sizes = session, pick, sizes
        self._z = None  # view 0's z plane, None when stale

    def planes(self, view, rect, sigma, window):
        return self.s.display_planes(rect, view, sigma=sigma, window=window)

    def color(self, view, rect):
        """R, G, B doubles of rect, interleaved (a coloured session)."""
        rgba, _ = self.s.color_image(view, rect)
        return np.ascontiguousarray(rgba[..., :3])

    def take_dirty(self, view):
        return self.s.take_dirty(view)

    def surface_s(self, col, row):
        if self._z is None:
            self._z = np.array(self.s.image(0).z)
        return self._z[row, col]

    def densest(self, o, d, smin):
        """(value, s) of the exact maximum of q along the ray, or None."""
        return self.pick.ray_extremum(o, d, smin, "max")

    def brush(self, op, at, radius, amount):
        self.s.brush(op, at, radius, amount)
        self._z = None

    def begin_step(self):
        self.s.begin_step()

    def end_step(self):
        self.s.end_step()

    def undo(self, redo: bool):
        (self.s.redo if redo else self.s.undo)()
        self._z = None

    def history(self):
        return self.s.history

    def image(self, view):
        return self.s.image(view)

    def coeffs(self) -> List[np.ndarray]:
        return [np.array(self.s.coeffs)]

    def saved(self) -> np.ndarray:
        """What Save writes: the coefficients, as sculpt --out-coeffs does."""
        return np.array(self.s.coeffs)

    def close(self):
        self.s.close()


class VolumeSubject:
    scene = False

    def __init__(self, volume: Volume, store: Optional[str], mem, extra_axes, history):
        self.volume = volume
        self.store = Store(store, mem=mem) if store else None
        self.extra_axes, self.history = extra_axes, history

    def values(self):
        return self.volume.coeffs

    def camera(self, width, height, **kw):
        return self.volume.camera(width, height, **kw)

    def store_camera(self):
        return self.store.camera() if self.store is not None else None

    def _volume_of(self, coeffs: np.ndarray) -> Volume:
        v = self.volume
        return Volume(coeffs, v.order, v.domain, v.placement.ravel())

    def initial(self) -> List[np.ndarray]:
        return [np.ascontiguousarray(self.volume.coeffs, dtype=np.float64)]

    def open(self, cam, coeffs: List[np.ndarray], kw: dict, on_store: bool, size) -> VolumeLive:
        """A session for cam from coeffs (copied): on the store while the
        view is the store's, storeless after; the side views added."""
        c = coeffs[0]
        s = Session(self.store, c, **kw) if on_store else \
            Session.storeless(self._volume_of(c), cam, **kw)
        try:
            for ax in self.extra_axes:
                if on_store:
                    try:
                        s.add_view(self.store, ax)
                        continue
                    except Error:
                        pass  # the store's symmetry does not serve it
                s.add_camera(self.volume.camera(size[0], size[1], axis=ax))
            if self.history:
                s.set_history(self.history)
            sizes = [tuple(size)] + [tuple(reversed(s.image(v).tau.shape))
                                     for v in range(1, s.stats["views"])]
            for v in range(len(sizes)):
                s.take_dirty(v)  # the initial image is sent whole
        except Exception:
            s.close()
            raise
        return VolumeLive(s, self._volume_of(s.coeffs), sizes)

    def preview(self, cam, live: VolumeLive, kw: dict):
        """A direct render of the live coefficients (borrowed, not copied)."""
        return render(live.pick, cam, **kw)

    def close(self):
        if self.store is not None:
            self.store.close()


class SceneLive:
    """A SceneSession: one view; the dirty rectangle kept here from the
    brushes' own; no undo history (scene sessions keep none yet)."""

    def __init__(self, session: SceneSession, patches: List[Tuple[Volume, dict]], size):
        self.s, self.sizes = session, [tuple(size)]
        self.patches = patches  # (volume over the session's coefficients, patch)
        self._img = None
        self._dirty = (0, 0, 0, 0)
        self.scene = None  # a Scene of the current coefficients, for previews

    def _image(self):
        if self._img is None:
            self._img = self.s.image()
        return self._img

    def planes(self, view, rect, sigma, window):
        return self._image().display_planes(rect, sigma, window=window)

    def color(self, view, rect):
        """R, G, B doubles of rect, interleaved (a coloured session)."""
        rgba, _ = self.s.color_image(rect)
        return np.ascontiguousarray(rgba[..., :3])

    def take_dirty(self, view):
        r, self._dirty = self._dirty, (0, 0, 0, 0)
        return r

    def surface_s(self, col, row):
        return self._image().z[row, col]

    def densest(self, o, d, smin):
        best = None
        for vol, _ in self.patches:
            hit = vol.ray_extremum(o, d, smin, "max")
            if hit is not None and (best is None or hit[0] > best[0]):
                best = hit
        return best

    def brush(self, op, at, radius, amount):
        r = self.s.brush(op, at, radius, amount)
        self._img = self.scene = None
        if r[0] < r[2] and r[1] < r[3]:
            d = self._dirty
            self._dirty = r if d[0] >= d[2] else (min(d[0], r[0]), min(d[1], r[1]),
                                                  max(d[2], r[2]), max(d[3], r[3]))

    def begin_step(self):
        pass

    def end_step(self):
        pass

    def undo(self, redo: bool):
        raise Error(f"{'redo' if redo else 'undo'}: scene sessions keep no history yet")

    def history(self):
        return {"undo": 0, "redo": 0, "bytes": 0, "max_bytes": 0}

    def image(self, view):
        return self._image()

    def coeffs(self) -> List[np.ndarray]:
        return [np.array(self.s.coeffs(p)) for p in range(len(self.patches))]

    def saved(self) -> np.ndarray:
        """One 1-D array in the global numbering (the patches' C-order
        arrays one after another), as sculpt --scene --out-coeffs writes."""
        return np.concatenate([c.ravel() for c in self.coeffs()])

    def close(self):
        self.s.close()


class SceneSubject:
    scene = True

    def __init__(self, scene: Scene, store: Optional[str], mem):
        self.scene0 = scene
        self.patch = [scene.patch(p) for p in range(len(scene))]
        self.colors = [scene.patch_color(p) for p in range(len(scene))]  # (None: none)
        self.store = SceneStore(store, mem=mem) if store else None

    def values(self):
        return self.scene0._values()

    def camera(self, width, height, **kw):
        kw.pop("frame", None)
        return self.scene0.camera(width, height, **kw)

    def store_camera(self):
        return self.store.camera() if self.store is not None else None

    def _scene_of(self, coeffs: List[np.ndarray]) -> Scene:
        """A scene of coeffs, with the patches' colour volumes."""
        scene = Scene()
        for c, p, rgb in zip(coeffs, self.patch, self.colors):
            scene.add(Volume(c, p["order"], p["domain"], p["placement"]), color=rgb)
        return scene

    def initial(self) -> List[np.ndarray]:
        return [np.array(p["coeffs"]) for p in self.patch]

    def open(self, cam, coeffs, kw, on_store, size) -> SceneLive:
        scene = self._scene_of(coeffs)
        s = SceneSession(self.store, scene, **kw) if on_store else \
            SceneSession.storeless(scene, cam, **kw)
        vols = [(Volume(s.coeffs(k), p["order"], p["domain"], p["placement"]), p)
                for k, p in enumerate(self.patch)]
        return SceneLive(s, vols, size)

    def preview(self, cam, live: SceneLive, kw):
        """A direct render of the live coefficients: a scene of them, made
        once until the next edit (a turn makes many previews)."""
        if live.scene is None:
            live.scene = self._scene_of(live.coeffs())
        return live.scene.render(cam, **kw)

    def close(self):
        if self.store is not None:
            self.store.close()
