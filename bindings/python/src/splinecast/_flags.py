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
