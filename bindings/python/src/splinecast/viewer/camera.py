"""The viewer's turnable camera: orthographic (direction, up, centre, pixel
size) or perspective (eye, target, up, field of view), orbited about its
centre, panned by pixels and zoomed."""
from __future__ import annotations

import math

import numpy as np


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

    def camera(self, subject, width: int, height: int, scale: float = 1.0):
        """The camera at width x height; scale > 1 makes pixels that much
        larger (a preview of the same frame at lower resolution)."""
        if self.persp:
            return subject.camera(width, height, eye=tuple(self.eye), target=tuple(self.center),
                              up=tuple(self.up), fovy=self.fovy)
        return subject.camera(width, height, dir=tuple(self.dir), up=tuple(self.up),
                          center=tuple(self.center), pixel_size=self.pixel_size * scale)
