"""Hostile use of the CLI: outputs written only through exclusive
temporaries, never over an input; interrupted commands leave nothing;
scripts that fail write nothing; strict parsing of every input file.
See docs/security.md for the guarantees these check."""
import os
import signal
import stat
import subprocess
import sys
import threading
import time

import numpy as np
import OpenEXR
import pytest

CLI = os.environ.get("SPLINECAST_CLI", "splinecast")


def run(*args, cwd=None, timeout=120):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def leftovers(d):
    return sorted(p.name for p in d.iterdir() if ".tmp" in p.name)


@pytest.fixture
def vol(tmp_path):
    P = np.random.default_rng(3).uniform(0, 100, (12, 11, 10))
    path = tmp_path / "v.npy"
    np.save(path, P)
    return path


# ---- temporaries: exclusive, unique, never through a symlink -----------

@pytest.mark.parametrize("flag,name", [("--png", "o.png"), ("--out", "o.exr")])
def test_output_temporary_never_follows_a_symlink(tmp_path, vol, flag, name):
    victim = tmp_path / "victim"
    victim.write_text("precious")
    # every fixed name a writer might once have used
    for suffix in (".tmp.png", ".tmp", ".tmp.exr"):
        os.symlink(victim, tmp_path / (name + suffix))
    os.symlink(victim, tmp_path / ("tmp." + name))  # OpenEXR's own temporary name
    r = run("render", "--coeffs", vol, "--size", "16x16", flag, tmp_path / name)
    assert r.returncode == 0, r.stderr
    assert victim.read_text() == "precious"
    assert (tmp_path / name).stat().st_size > 50
    assert not (tmp_path / name).is_symlink()


def test_user_file_with_a_temporary_like_name_survives(tmp_path, vol):
    mine = tmp_path / "o.png.tmp.png"
    mine.write_text("mine")
    assert run("render", "--coeffs", vol, "--size", "16x16", "--png", tmp_path / "o.png").returncode == 0
    assert mine.read_text() == "mine"


def test_concurrent_writers_to_one_path_never_corrupt(tmp_path, vol):
    """20 renders race to write one PNG and one EXR; each file is always
    one writer's whole image."""
    procs = [subprocess.Popen([CLI, "render", "--coeffs", str(vol), "--size", "64x48", "--threads",
                               "1", "--png", str(tmp_path / "r.png"), "--out",
                               str(tmp_path / "r.exr")],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
             for _ in range(20)]
    for p in procs:
        assert p.wait(timeout=120) == 0, p.stderr.read()
    data = (tmp_path / "r.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[-8:-4] == b"IEND"
    with OpenEXR.File(str(tmp_path / "r.exr"), separate_channels=True) as f:
        assert np.array(f.channels()["tau"].pixels).shape == (48, 64)
    assert leftovers(tmp_path) == []


# ---- modes: the umask for new files, the old mode for replaced ones ---

@pytest.mark.parametrize("kind", ["png", "exr", "npy", "store"])
def test_output_modes_follow_umask_and_keep_replaced_mode(tmp_path, vol, kind):
    out = tmp_path / {"png": "o.png", "exr": "o.exr", "npy": "o.npy", "store": "o.scs"}[kind]

    def make(umask):
        args = {"png": ("render", "--coeffs", vol, "--size", "8x8", "--png", out),
                "exr": ("render", "--coeffs", vol, "--size", "8x8", "--out", out),
                "store": ("preprocess", "--coeffs", vol, "--size", "8x8", "-o", out)}
        if kind == "npy":
            script = tmp_path / "e.txt"
            script.write_text("add 5 5 5 1\n")
            a = ("sculpt", "--coeffs", vol, "--size", "8x8", "--edits", script,
                 "--out-coeffs", out)
        else:
            a = args[kind]
        return subprocess.run([CLI, *map(str, a)], capture_output=True, text=True,
                              preexec_fn=lambda: os.umask(umask))

    r = make(0o027)
    assert r.returncode == 0, r.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    os.chmod(out, 0o604)
    r = make(0o022)
    assert r.returncode == 0, r.stderr
    assert stat.S_IMODE(out.stat().st_mode) == 0o604


# ---- interrupted preprocessing leaves no temporary -------------------

@pytest.fixture
def big(tmp_path):
    P = np.random.default_rng(4).uniform(0, 100, (80, 80, 80))
    path = tmp_path / "big.npy"
    np.save(path, P)
    return path


def temps_of(out):
    return {n for n in os.listdir(out.parent) if n.startswith(out.name + ".tmp-")}


def start_preprocess(big, out):
    before = temps_of(out)
    p = subprocess.Popen([CLI, "preprocess", "--coeffs", str(big), "--dir", "1,2,3", "--size",
                          "768x768", "-o", str(out)], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    # wait until its temporary exists: it is working
    t0 = time.time()
    while not temps_of(out) - before:
        assert p.poll() is None and time.time() - t0 < 60
        time.sleep(0.02)
    return p, (temps_of(out) - before).pop()


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_signal_during_preprocess_removes_its_temporary(tmp_path, big, sig):
    out = tmp_path / "s.scs"
    p, _ = start_preprocess(big, out)
    time.sleep(0.3)
    p.send_signal(sig)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == -sig, err  # dies of the signal, after cleaning up
    assert "interrupted" in err
    assert leftovers(tmp_path) == [] and not out.exists()


def test_sigkill_leftover_is_removed_by_the_next_writer(tmp_path, big, vol):
    out = tmp_path / "s.scs"
    p, stale = start_preprocess(big, out)
    p.kill()
    p.wait()
    assert leftovers(tmp_path) == [stale]
    # a live writer of the same target: its temporary is locked, and must
    # survive the sweep however old it looks
    live, mine = start_preprocess(big, out)
    old = time.time() - 60
    for name in (stale, mine):
        os.utime(tmp_path / name, (old, old))
    r = run("preprocess", "--coeffs", vol, "--size", "8x8", "-o", out)
    assert r.returncode == 0, r.stderr
    assert leftovers(tmp_path) == [mine]
    assert live.poll() is None
    live.send_signal(signal.SIGTERM)
    live.wait(timeout=60)
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("kind", ["store", "png"])
def test_sweep_takes_only_unlocked_old_temporaries(tmp_path, vol, kind):
    import fcntl
    out = tmp_path / ("s.scs" if kind == "store" else "o.png")
    names = [out.name + ".tmp-" + h for h in ("0123456789abcdef", "fedcba9876543210",
                                               "00000000000000aa")]
    for n in names:
        (tmp_path / n).write_bytes(b"x")
    old = time.time() - 60
    os.utime(tmp_path / names[0], (old, old))    # dead writer's: removed
    os.utime(tmp_path / names[1], (old, old))    # held by a live writer: kept
    held = open(tmp_path / names[1], "rb")
    fcntl.flock(held, fcntl.LOCK_EX)
    (tmp_path / (out.name + ".tmp-nothex")).write_bytes(b"y")  # not our naming: kept
    args = (("preprocess", "--coeffs", vol, "--size", "8x8", "-o", out) if kind == "store" else
            ("render", "--coeffs", vol, "--size", "8x8", "--png", out))
    assert run(*args).returncode == 0
    assert leftovers(tmp_path) == sorted(names[1:] + [out.name + ".tmp-nothex"])  # young one kept
    held.close()
    assert run(*args).returncode == 0
    assert leftovers(tmp_path) == sorted([names[2], out.name + ".tmp-nothex"])
