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

from cli import CLI, run  # noqa: E402


def leftovers(d):
    return sorted(p.name for p in d.iterdir() if ".tmp" in p.name)


def random_npy(path, shape, seed):
    np.save(path, np.random.default_rng(seed).uniform(0, 100, shape))
    return path


@pytest.fixture
def vol(tmp_path):
    return random_npy(tmp_path / "v.npy", (12, 11, 10), 3)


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
    return random_npy(tmp_path / "big.npy", (80, 80, 80), 4)


def temps_of(out):
    return {n for n in os.listdir(out.parent) if n.startswith(out.name + ".tmp-")}


def start_preprocess(big, out):
    before = temps_of(out)
    # a page store: long enough to be caught working (a table store is not)
    p = subprocess.Popen([CLI, "preprocess", "--coeffs", str(big), "--dir", "1,2,3", "--size",
                          "768x768", "--footprints", "pages", "-o", str(out)],
                         stdout=subprocess.DEVNULL,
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


# ---- an output is never an input ----------------------------------

@pytest.fixture
def store(tmp_path, vol):
    s = tmp_path / "v.scs"  # pages: the page cache's budget is tested on it
    assert run("preprocess", "--coeffs", vol, "--size", "16x16", "--footprints", "pages", "-o",
               s).returncode == 0
    return s


def unchanged(*paths):
    before = {p: p.read_bytes() for p in paths}
    return lambda: all(p.read_bytes() == b for p, b in before.items())


def test_outputs_over_inputs_are_refused_before_any_work(tmp_path, vol, store):
    script = tmp_path / "e.txt"
    script.write_text("add 5 5 5 1\nframe f\n")
    os.link(vol, tmp_path / "hard.npy")           # another name for the input
    os.symlink(store, tmp_path / "link.scs")
    same = unchanged(vol, store, script)
    cases = [
        ("render", "--store", store, "--coeffs", vol, "--out", store),
        ("render", "--store", store, "--coeffs", vol, "--png", tmp_path / "link.scs"),
        ("render", "--coeffs", vol, "--out", tmp_path / "." / "v.npy"),
        ("render", "--coeffs", vol, "--out", tmp_path / "o.exr", "--png", tmp_path / "o.exr"),
        ("preprocess", "--coeffs", vol, "-o", tmp_path / "hard.npy"),
        ("preprocess", "--coeffs", vol, "-o", vol),
        ("sculpt", "--coeffs", vol, "--size", "8x8", "--edits", script, "--out-coeffs", vol),
        ("sculpt", "--store", store, "--coeffs", vol, "--edits", script, "--out-coeffs",
         tmp_path / "hard.npy"),
        ("sculpt", "--coeffs", vol, "--size", "8x8", "--edits", script, "--out-coeffs", script),
    ]
    for args in cases:
        r = run(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "same" in r.stderr and "file" in r.stderr, r.stderr
        assert same() and not (tmp_path / "o.exr").exists() and not (tmp_path / "f.exr").exists()
    # a frame named like an input
    (tmp_path / "x.exr").write_bytes(b"input")
    bad = tmp_path / "frames.txt"
    bad.write_text("frame x\n")
    r = run("sculpt", "--coeffs", vol, "--size", "8x8", "--edits", bad, "--frames", tmp_path,
            "--out-coeffs", tmp_path / "x.exr")
    assert r.returncode != 0 and "same" in r.stderr


def test_scene_outputs_over_patch_files_are_refused(tmp_path, vol):
    scene = tmp_path / "s.json"
    scene.write_text('{"patches": [{"coeffs": "v.npy"}]}')
    script = tmp_path / "e.txt"
    script.write_text("add 5 5 5 1\n")
    same = unchanged(vol, scene)
    for args in [("render", "--scene", scene, "--size", "8x8", "--out", vol),
                 ("preprocess", "--scene", scene, "--size", "8x8", "-o", vol),
                 ("preprocess", "--scene", scene, "--size", "8x8", "-o", scene),
                 ("sculpt", "--scene", scene, "--size", "8x8", "--edits", script,
                  "--out-coeffs", vol)]:
        r = run(*args)
        assert r.returncode != 0 and "same file" in r.stderr, (args, r.stderr)
        assert same()


# ---- a failing script writes nothing -------------------------------

@pytest.mark.parametrize("case", ["overflow", "brush", "mem", "out_coeffs", "frames_file",
                                  "scene"])
def test_failing_script_writes_nothing(tmp_path, vol, store, case):
    frames = tmp_path / "frames"
    script = tmp_path / "e.txt"
    base = ["sculpt", "--coeffs", vol, "--size", "16x16", "--edits", script, "--frames", frames,
            "--png", "--out-coeffs", tmp_path / "out.npy"]
    if case == "overflow":
        script.write_text("add 5 5 5 1\nframe a\nadd 5 5 5 1.7e308\nadd 5 5 5 1.7e308\nframe b\n")
    elif case == "brush":
        script.write_text("frame a\nbrush add 8 8 8 3 1.7e308\nbrush add 8 8 8 3 1.7e308\n")
    elif case == "mem":
        script.write_text("frame a\nadd 5 5 5 1\n")
        base = ["sculpt", "--store", store, "--coeffs", vol, "--mem", "1K", "--edits", script,
                "--frames", frames, "--out-coeffs", tmp_path / "out.npy"]
    elif case == "out_coeffs":
        script.write_text("frame a\nadd 5 5 5 1\n")
        base[-1] = tmp_path / "no" / "such" / "dir.npy"
    elif case == "frames_file":
        script.write_text("add 5 5 5 1\nframe a\n")
        frames.write_text("a regular file")
    else:
        (tmp_path / "s.json").write_text('{"patches": [{"coeffs": "v.npy"}, '
                                         '{"coeffs": "v.npy", "placement": {"translate": [20, 0, 0]}}]}')
        script.write_text("frame a\npatch 1\nadd 5 5 5 1.7e308\nadd 5 5 5 1.7e308\n")
        base = ["sculpt", "--scene", tmp_path / "s.json", "--size", "16x16", "--edits", script,
                "--frames", frames, "--out-coeffs", tmp_path / "out.npy"]
    r = run(*base)
    assert r.returncode != 0, r.stdout
    assert "wrote" not in r.stdout
    if case == "mem":  # refused when the session is made, before any edit
        assert "cannot hold the store's largest page" in r.stderr, r.stderr
    if case == "frames_file":
        assert frames.read_text() == "a regular file"
    else:
        assert not frames.exists()
    assert not (tmp_path / "out.npy").exists()
    assert leftovers(tmp_path) == []


def test_successful_script_moves_frames_into_an_existing_directory(tmp_path, vol):
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "keep.txt").write_text("mine")
    script = tmp_path / "e.txt"
    script.write_text("frame b\nadd 5 5 5 1\nframe a\n")
    r = run("sculpt", "--coeffs", vol, "--size", "16x16", "--edits", script, "--frames", frames,
            "--png")
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in frames.iterdir()) == ["a.exr", "a.png", "b.exr", "b.png",
                                                        "keep.txt"]
    assert [l for l in r.stdout.splitlines() if l.startswith("wrote")] == [
        f"wrote {frames}/{n}" for n in ("a.exr", "a.png", "b.exr", "b.png")]


def test_signal_during_sculpt_writes_nothing(tmp_path, vol):
    script = tmp_path / "e.txt"
    script.write_text("frame a\n" + "brush add 8 8 8 3 1\n" * 200000)
    frames = tmp_path / "frames"
    p = subprocess.Popen([CLI, "sculpt", "--coeffs", str(vol), "--size", "64x64", "--edits",
                          str(script), "--frames", str(frames)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not frames.exists():
        assert p.poll() is None and time.time() - t0 < 60
        time.sleep(0.01)
    time.sleep(0.3)
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=60)
    assert p.returncode == -signal.SIGTERM, err
    assert "interrupted" in err and "wrote" not in out
    assert not frames.exists()


# ---- strict parsing ------------------------------------------------

@pytest.mark.parametrize("seed", ["18446744073709551616", "99999999999999999999999", "-1",
                                  " 5", "0x", "1e3"])
def test_seed_out_of_range_is_refused(tmp_path, vol, seed):
    r = run("preprocess", "--coeffs", vol, "--size", "8x8", "--seed", seed, "-o",
            tmp_path / "s.scs")
    assert r.returncode == 2 and "--seed" in r.stderr, r.stderr
    assert not (tmp_path / "s.scs").exists()


def test_seed_largest_value_is_kept(tmp_path, vol):
    r = run("preprocess", "--coeffs", vol, "--size", "8x8", "--seed", "18446744073709551615",
            "--footprints", "pages", "-o", tmp_path / "s.scs")
    assert r.returncode == 0, r.stderr
    assert "seed 18446744073709551615" in run("info", tmp_path / "s.scs").stdout


def test_nul_byte_in_edit_script_names_its_column(tmp_path, vol):
    script = tmp_path / "e.txt"
    script.write_bytes(b"add 1 1 1 1\nadd 2 2\x00 2 1\n")
    r = run("sculpt", "--coeffs", vol, "--size", "8x8", "--edits", script)
    assert r.returncode == 2
    assert f"{script}:2:8: NUL byte" in r.stderr, r.stderr


@pytest.mark.parametrize("what", ["coeffs", "store", "edits", "scene"])
def test_fifo_inputs_are_refused_without_blocking(tmp_path, vol, store, what):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    script = tmp_path / "e.txt"
    script.write_text("add 1 1 1 1\n")
    args = {"coeffs": ("render", "--coeffs", fifo, "--out", tmp_path / "o.exr"),
            "store": ("render", "--store", fifo, "--coeffs", vol, "--out", tmp_path / "o.exr"),
            "edits": ("sculpt", "--coeffs", vol, "--size", "8x8", "--edits", fifo),
            "scene": ("render", "--scene", fifo, "--out", tmp_path / "o.exr")}[what]
    r = run(*args, timeout=20)
    assert r.returncode == 2, r.stderr
    assert "not a regular file" in r.stderr or "Invalid argument" in r.stderr, r.stderr


@pytest.mark.parametrize("text,why", [
    ('{"patches": [{"coeffs": "v.npy"}]} trailing', "text after it"),
    ('{"patches": [{"coeffs": "v.npy"}]}\n{}', "text after it"),
    ('{"patches": [{"coeffs": "v.npy", "coeffs": "w.npy"}]}', 'key "coeffs" appears twice'),
    ('{"patches": [{"coeffs": "v.npy"}], "patches": []}', 'key "patches" appears twice'),
    ('{"patches": [{"coeffs": "v.npy", "placement": {"scale": 1, "scale": 2}}]}',
     'key "scale" appears twice'),
    ('{"patches": [{"coeffs": "v.npy\\u0000xyz"}]}', "NUL"),
    ('{"patches": [{"coeffs": "v.npy"}]}\x00', "NUL byte"),
])
def test_lenient_scene_json_is_refused(tmp_path, vol, text, why):
    scene = tmp_path / "s.json"
    scene.write_bytes(text.encode())
    r = run("render", "--scene", scene, "--size", "8x8", "--out", tmp_path / "o.exr")
    assert r.returncode == 2, r.stderr
    assert why in r.stderr, r.stderr
    assert not (tmp_path / "o.exr").exists()


def test_escaped_backslash_before_u0000_text_is_a_plain_path(tmp_path, vol):
    # "\\u0000" is a backslash then the text u0000: a (missing) file name, not a NUL
    scene = tmp_path / "s.json"
    scene.write_text('{"patches": [{"coeffs": "v\\\\u0000.npy"}]}')
    r = run("render", "--scene", scene, "--size", "8x8", "--out", tmp_path / "o.exr")
    assert r.returncode == 2 and "NUL" not in r.stderr and "cannot open" in r.stderr, r.stderr


def npy_bytes(header, data=b""):
    h = header.encode("latin1")
    h += b" " * ((64 - (10 + len(h) + 1) % 64) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(h).to_bytes(2, "little") + h + data


@pytest.mark.parametrize("header,why", [
    ("{'descr': '<f8', 'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 2), }",
     "'descr' twice"),
    ("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2, 2), 'shape': (1, 1, 8), }",
     "'shape' twice"),
    ("{'descr': '<f8', 'fortran_order': False, 'fortran_order': True, 'shape': (2, 2, 2), }",
     "'fortran_order' twice"),
    ("{'descr': '<f8', 'fortran_order': False,\x00 'shape': (2, 2, 2), }", "NUL byte"),
])
def test_npy_header_with_duplicate_keys_or_nul_is_refused(tmp_path, header, why):
    p = tmp_path / "h.npy"
    p.write_bytes(npy_bytes(header, np.zeros(8).tobytes()))
    r = run("render", "--coeffs", p, "--order", "2", "--out", tmp_path / "o.exr")
    assert r.returncode == 2 and why in r.stderr, r.stderr


# ---- finite results from finite input ------------------------------

def test_coefficients_that_would_overflow_tau_are_refused(tmp_path):
    P = np.full((8, 8, 8), 1.7e308)
    np.save(tmp_path / "huge.npy", P)
    r = run("render", "--coeffs", tmp_path / "huge.npy", "--size", "8x8", "--out",
            tmp_path / "o.exr")
    assert r.returncode == 2, r.stderr
    assert "coefficient (0, 0, 0) = 1.7e+308 is too large" in r.stderr, r.stderr
    assert not (tmp_path / "o.exr").exists()


def test_largest_allowed_coefficients_give_finite_display(tmp_path):
    """Just inside the limit (1e300 over the longest chord through D, here
    the sum of the box edges 3 * 5): tau is finite (an independent
    closed form: a constant field integrates to P times the chord), the
    PNG display is defined, and the EXR, whose FLOAT channels cannot hold
    such a tau, is refused with a reason instead of holding infinities."""
    from splinecast_ctypes import Volume
    c = 0.99e300 / 15
    P = np.full((8, 8, 8), c)
    vol = Volume(P)
    tau, chord = vol.tau((3.5, 4.5, -1.0), (0.0, 0.0, 1.0))
    vol.close()
    assert np.isfinite(tau) and tau == pytest.approx(c * chord, rel=1e-12) and chord == 5
    np.save(tmp_path / "big.npy", P)
    r = run("render", "--coeffs", tmp_path / "big.npy", "--dir", "1,2,3", "--size", "16x16",
            "--iso", "1e299", "--png", tmp_path / "o.png")
    assert r.returncode == 0, r.stderr
    r = run("render", "--coeffs", tmp_path / "big.npy", "--size", "16x16", "--out",
            tmp_path / "o.exr")
    assert r.returncode == 1 and "beyond the range of the EXR's 32-bit float" in r.stderr
    assert not (tmp_path / "o.exr").exists() and leftovers(tmp_path) == []
    # and where the float range suffices, every channel is finite
    np.save(tmp_path / "f.npy", np.full((8, 8, 8), 1e36))
    r = run("render", "--coeffs", tmp_path / "f.npy", "--dir", "1,2,3", "--size", "16x16",
            "--iso", "1e35", "--out", tmp_path / "f.exr")
    assert r.returncode == 0, r.stderr
    with OpenEXR.File(str(tmp_path / "f.exr"), separate_channels=True) as f:
        ch = {k: np.array(v.pixels) for k, v in f.channels().items()}
    for k in ("tau", "Y", "R", "N.X", "N.Y", "N.Z"):
        assert np.isfinite(ch[k]).all(), k
    assert ch["tau"].max() > 1e36


def slab_entry_face(o, d, lo, hi):
    """The axis of the face of the box [lo, hi] through which the ray o + s d
    enters (slab method), or None if it misses."""
    s_in, face = -np.inf, None
    for a in range(3):
        if d[a] == 0:
            continue
        t0, t1 = sorted(((lo - o[a]) / d[a], (hi - o[a]) / d[a]))
        if t0 > s_in:
            s_in, face = t0, a
    return face


def test_flat_field_normals_are_the_entry_face_not_noise(tmp_path):
    """A constant field of 100 at iso 50: the surface is D's boundary, so
    the normal is the face the ray enters through (facing the viewer);
    independent of the library: the slab method on the same rays."""
    from splinecast_ctypes import Volume
    P = np.full((10, 10, 10), 100.0)
    np.save(tmp_path / "c.npy", P)
    out = tmp_path / "o.exr"
    r = run("render", "--coeffs", tmp_path / "c.npy", "--dir", "1,2,3", "--size", "40x40",
            "--iso", "50", "--out", out)
    assert r.returncode == 0, r.stderr
    with OpenEXR.File(str(out), separate_channels=True) as f:
        ch = {k: np.array(v.pixels) for k, v in f.channels().items()}
    N = np.stack([ch["N.X"], ch["N.Y"], ch["N.Z"]], -1)
    vol = Volume(P)
    cam = vol.camera(width=40, height=40, dir=(1, 2, 3))
    checked = 0
    for row in range(0, 40, 3):
        for col in range(0, 40, 3):
            if ch["A"][row, col] == 0:
                continue
            o, d, _ = vol.pixel_ray(cam, col, row)
            face = slab_entry_face(np.array(o), np.array(d), 3.0, 10.0)
            want = np.zeros(3)
            want[face] = -np.sign(d[face])
            assert np.allclose(N[row, col], want, atol=1e-6), (row, col, N[row, col], want)
            checked += 1
    vol.close()
    assert checked > 50
