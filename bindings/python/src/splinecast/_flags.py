"""Command-line value types shared by the package's commands (the viewer,
splinecast.dask): the view flags of `splinecast render`, read the same way."""
from __future__ import annotations

import argparse

import numpy as np

AXES = ("+x", "-x", "+y", "-y", "+z", "-z")


def _floats(n: int, what: str):
    def parse(text: str):
        try:
            vals = tuple(float(x) for x in text.split(","))
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what}: {n} numbers separated by commas") from None
        if len(vals) != n or not all(np.isfinite(vals)):
            raise argparse.ArgumentTypeError(f"{what}: {n} finite numbers separated by commas")
        return vals
    return parse


def _size(text: str):
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError("--size: WxH, e.g. 512x512") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise argparse.ArgumentTypeError("--size: each side 1..8192")
    return w, h


def _order(text: str):
    try:
        o = tuple(int(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("--order: O or Ou,Ov,Ow") from None
    if len(o) == 1:
        o = o * 3
    if len(o) != 3 or not all(1 <= x <= 4 for x in o):
        raise argparse.ArgumentTypeError("--order: each 1..4")
    return o


def _joined(p: argparse.ArgumentParser, argv):
    """argv with each value flag joined to its value (--axis=-y), so that
    values starting with '-' (-y, -1,0,2) read as they do for render."""
    takes = {s for act in p._actions if act.option_strings and act.nargs is None
             and not isinstance(act, (argparse._StoreTrueAction, argparse._HelpAction))
             for s in act.option_strings}
    out, i = [], 0
    while i < len(argv):
        if argv[i] in takes and i + 1 < len(argv):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def add_volume_flags(g) -> None:
    """render's volume flags: --order, --domain, --placement."""
    g.add_argument("--order", type=_order, default=(4, 4, 4))
    g.add_argument("--domain", choices=("valid", "full"), default="valid")
    g.add_argument("--placement", type=_floats(12, "--placement"))


def add_camera_flags(g) -> None:
    """render's camera flags (orthographic unless --eye), less --frame."""
    g.add_argument("--axis", choices=AXES)
    g.add_argument("--dir", type=_floats(3, "--dir"))
    g.add_argument("--center", type=_floats(3, "--center"))
    g.add_argument("--pixel-size", type=float)
    g.add_argument("--eye", type=_floats(3, "--eye"))
    g.add_argument("--target", type=_floats(3, "--target"))
    g.add_argument("--fovy", type=float, default=40.0)
    g.add_argument("--up", type=_floats(3, "--up"))
    g.add_argument("--size", type=_size, default=(512, 512))
    g.add_argument("--zoom", type=float, default=1.0)
