"""Each command's --help lists the flags it takes and no other: every
view flag in render's help is either in a command's help (and then not
refused as foreign) or refused by it, naming render."""
import re

import pytest

from cli import run

FLAG = re.compile(r"^  (--[a-z-]+)", re.M)


def help_flags(cmd, view_only=False):
    r = run(cmd, "--help")
    assert r.returncode == 0, r.stderr
    text = r.stdout.split("\nVolume:\n", 1)[1] if view_only else r.stdout
    return set(FLAG.findall(text))


@pytest.mark.parametrize("cmd", ["preprocess", "sculpt"])
def test_help_lists_what_the_command_takes(cmd, tmp_path):
    view = help_flags("render", view_only=True)  # the view flags: render takes them all
    mine = help_flags(cmd)
    assert len(view) > 25
    for f in sorted(view):
        r = run(cmd, f, "1", cwd=tmp_path)
        foreign = "belongs to render" in r.stderr or "unknown flag" in r.stderr
        if f in mine:
            assert not foreign, (cmd, f, r.stderr)
        else:
            assert r.returncode == 2 and "belongs to render" in r.stderr, (cmd, f, r.stderr)
    # what preprocess refuses it does not list
    if cmd == "preprocess":
        assert not mine & {"--iso", "--iso-below", "--mip", "--minip", "--out", "--png",
                           "--light", "--window", "--sigma", "--blend"}
