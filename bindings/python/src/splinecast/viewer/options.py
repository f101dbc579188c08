"""The viewer's command line: the volume, the view flags of `splinecast
render` (same names, same defaults), and the server's own flags."""
from __future__ import annotations

import argparse
import ipaddress
import os
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .. import Error, Scene, Volume, have_scenes, load_volume
from .._flags import AXES, _floats, _joined, add_camera_flags, add_volume_flags

def _level(text: str):
    if text == "auto":
        return "auto"
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError("a number or 'auto'") from None


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m splinecast.viewer",
        description="An interactive viewer in the browser: orbit, pan, zoom and sculpt a "
                    "volume, driven by a session (docs/viewer.md). Prints "
                    "'viewer: http://127.0.0.1:PORT/?token=TOKEN' first.")
    p.add_argument("volume", help="coefficients (.npy), a volume file (.json, from "
                                  "'splinecast fit') or a scene of patches (.json)")
    add_volume_flags(p.add_argument_group("volume (as in render)"))
    g = p.add_argument_group("camera (as in render; orthographic unless --eye)")
    add_camera_flags(g)
    g.add_argument("--frame", default="domain",
                   help="domain or content[=LEVEL], as in render")
    g = p.add_argument_group("surface and display (as in render)")
    g.add_argument("--iso", type=_level)
    g.add_argument("--iso-below", type=_level)
    g.add_argument("--caps", choices=("on", "off"), default="on")
    g.add_argument("--light", default=None, help="dx,dy,dz or head")
    g.add_argument("--specular", default=None, help="K[,EXP]")
    g.add_argument("--two-sided", action="store_true")
    g.add_argument("--color", type=_floats(3, "--color"), default=(1.0, 1.0, 1.0))
    g.add_argument("--blend", type=float, default=0.7)
    g.add_argument("--sigma", type=_level, default="auto")
    g.add_argument("--window", type=_floats(2, "--window"))
    g.add_argument("--threads", type=int, default=0)
    g = p.add_argument_group("colour (as in render: emission and absorption)")
    g.add_argument("--colormap", help="viridis, ct, gray, or a CSV / JSON file of control points")
    g.add_argument("--color-volume", metavar="RGB.npy",
                   help="emission from RGB coefficients on VOLUME's mesh, shape (nu, nv, nw, 3)")
    g.add_argument("--patch-colors", action="store_true",
                   help="a scene: each patch emits its own colour volume (its \"color\")")
    g.add_argument("--color-range", type=_floats(2, "--color-range"),
                   help="LO,HI where a built-in map spreads (default: the coefficients' range)")
    g.add_argument("--background", type=_floats(3, "--background"), default=(0.0, 0.0, 0.0))
    g.add_argument("--tol", type=float, default=1e-6)
    g = p.add_argument_group("sessions")
    g.add_argument("--store", help="a weight store whose view is the first one shown")
    g.add_argument("--mem", default=None, help="the store's page cache budget (e.g. 256M)")
    g.add_argument("--views", default="",
                   help="more views side by side, kept current by every edit: axes such as "
                        "+x,-y (through the store's symmetry when it serves them)")
    g.add_argument("--out-coeffs", help="where Save writes the coefficients (.npy, atomically; "
                                        "default: VOLUME's name with -edited.npy, in the "
                                        "current directory)")
    g.add_argument("--history", default="512M", help="undo budget (default 512M; 0: no undo)")
    g = p.add_argument_group("server")
    g.add_argument("--host", default="127.0.0.1")
    g.add_argument("--allow-remote", action="store_true",
                   help="needed for a --host other than loopback")
    g.add_argument("--port", type=int, default=0, help="0: any free port")
    g.add_argument("--no-browser", action="store_true")
    return p


@dataclass
class Options:
    args: argparse.Namespace
    volume: Optional[Volume]
    scene: Optional[Scene] = None
    extra_axes: list = field(default_factory=list)
    out_coeffs: str = ""


def _check_host(args, p):
    try:
        loop = ipaddress.ip_address(args.host).is_loopback
    except ValueError:
        loop = args.host == "localhost"
    if not loop and not args.allow_remote:
        p.error(f"--host {args.host}: not a loopback address; anyone who can reach it and "
                f"learns the token can edit and save; give --allow-remote to mean it")
    return loop


def parse(argv=None) -> Options:
    import sys  # noqa: PLC0415
    p = parser()
    a = p.parse_args(_joined(p, list(sys.argv[1:] if argv is None else argv)))
    a.loopback = _check_host(a, p)
    if a.iso is not None and a.iso_below is not None:
        p.error("give --iso or --iso-below, not both")
    if not 0 <= a.blend <= 1:
        p.error("--blend: 0..1")
    if a.window is not None and not a.window[0] < a.window[1]:
        p.error("--window: LO,HI with LO < HI")
    if a.sigma != "auto" and not a.sigma >= 0:
        p.error("--sigma: a number >= 0 or auto")
    given = [f for f, on in (("--colormap", a.colormap is not None),
                             ("--color-volume", a.color_volume is not None),
                             ("--patch-colors", a.patch_colors)) if on]
    if len(given) > 1:
        p.error(f"give one of {', '.join(given)}, not both")
    emission = given[0] if given else "--colormap"
    a.colored = bool(given)
    if a.colored and (a.iso is not None or a.iso_below is not None or a.window):
        p.error(f"{emission} renders emission and absorption: not with --iso, --iso-below or "
                "--window")
    if a.colored and (a.store or a.views):
        p.error(f"{emission}: the coloured viewer takes one storeless view (no --store, --views)")
    if not 0 < a.tol < 1:
        p.error("--tol: a number in (0, 1)")
    if not 0 <= a.port <= 65535:
        p.error("--port: 0..65535")
    extra = [x for x in a.views.split(",") if x]
    for x in extra:
        if x not in AXES:
            p.error(f"--views: {x!r} is not one of {', '.join(AXES)}")
    path = a.volume
    if not os.path.isfile(path):
        p.error(f"{path}: no such file")
    vol = scene = None
    try:
        if path.endswith(".json"):
            import json  # noqa: PLC0415
            with open(path, "rb") as f:
                is_scene = "patches" in json.loads(f.read().decode("utf-8"))
            if is_scene:
                if a.color_volume is not None:
                    p.error("--color-volume: a scene in colour takes --colormap or "
                            "--patch-colors (a colour volume is one volume's mesh: each "
                            "patch's is its \"color\" in the scene file)")
                if not have_scenes:
                    p.error(f"{path}: a scene, and this splinecast was built without scenes")
                if extra:
                    p.error("--views: a scene session keeps one view")
                if a.frame != "domain":
                    p.error("--frame: a scene's camera frames all its patches")
                scene = Scene(path)
            else:
                vol = load_volume(path)
        else:
            vol = Volume(np.load(path, allow_pickle=False), a.order, a.domain, a.placement)
    except (OSError, ValueError, KeyError, Error) as e:
        p.error(f"{path}: {e}")
    if a.patch_colors and scene is None:
        p.error("--patch-colors takes a scene (a volume's colour volume: --color-volume)")
    if a.color_volume is not None:
        a.color_volume = _color_volume(p, a.color_volume, vol)
    out = a.out_coeffs or os.path.splitext(os.path.basename(path))[0] + "-edited.npy"
    if os.path.abspath(out) == os.path.abspath(path):
        p.error(f"--out-coeffs {out}: that is the input; choose another file")
    if a.store and os.path.abspath(out) == os.path.abspath(a.store):
        p.error(f"--out-coeffs {out}: that is the store; choose another file")
    return Options(a, vol, scene, extra, out)


def _color_volume(p, path, vol):
    """--color-volume's coefficients, checked against the volume's mesh."""
    try:
        rgb = np.load(path, mmap_mode="r", allow_pickle=False)
    except (OSError, ValueError) as e:
        p.error(f"--color-volume {path}: {e}")
    want = tuple(vol.coeffs.shape) + (3,)
    if rgb.shape != want:
        p.error(f"--color-volume {path}: shape {rgb.shape}, expected {want} (VOLUME's "
                f"coefficients and 3 channels)")
    if not np.issubdtype(rgb.dtype, np.number) or np.issubdtype(rgb.dtype, np.complexfloating):
        p.error(f"--color-volume {path}: dtype {rgb.dtype} is not a real number type")
    rgb = np.asarray(rgb, dtype=np.float64)
    if not np.isfinite(rgb).all():
        p.error(f"--color-volume {path}: a coefficient is not finite")
    return rgb


def camera_kwargs(a) -> dict:
    """The camera of the flags, as Volume.camera keywords."""
    kw = dict(axis=a.axis, dir=a.dir, up=a.up, center=a.center, pixel_size=a.pixel_size,
              eye=a.eye, target=a.target, fovy=a.fovy, zoom=a.zoom)
    if a.frame != "domain":
        name, _, level = a.frame.partition("=")
        if name != "content":
            raise Error(f"--frame {a.frame}: domain or content[=LEVEL]")
        kw["frame"] = "content"
        lvl = a.iso if a.iso is not None else a.iso_below
        if level:
            kw["frame_level"] = float(level)
        elif isinstance(lvl, float):
            kw["frame_level"] = lvl
        kw["frame_below"] = a.iso_below is not None
    return kw


def surface_kwargs(a) -> dict:
    """The session's surface keywords from the flags (None: no shading)."""
    light = a.light
    if light is not None and light != "head":
        light = _floats(3, "--light")(light)
    spec = None
    if a.specular is not None:
        v = [float(x) for x in a.specular.split(",")]
        spec = v[0] if len(v) == 1 else (v[0], v[1])
    kw = dict(caps=a.caps == "on", light=light, specular=spec, two_sided=a.two_sided)
    if a.iso_below is not None:
        kw["iso_below"] = a.iso_below
    return kw


def level(a) -> Optional[object]:
    return a.iso if a.iso_below is None else None
