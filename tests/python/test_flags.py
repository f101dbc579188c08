"""CLI flags that no other test uses for real, each changing the output as
documented: --domain full (tau against SciPy's B-splines over the full
domain), --mem (any budget that holds a page gives the same bits),
--mode multiplicative (the literal Eq. 14, equal to the tau form where T
has not underflowed)."""
import os

import numpy as np
import pytest

import reference as ref
from cli import run_ok as run, tau_of
from compare import max_err  # noqa: E402

@pytest.fixture
def coeffs(tmp_path):
    P = np.random.default_rng(31).uniform(0, 100, (7, 8, 6))
    np.save(tmp_path / "c.npy", P)
    return tmp_path / "c.npy", P


def test_domain_full_against_scipy(tmp_path, coeffs):
    path, P = coeffs
    # an axis view with an explicit frame (docs/math.md): looking along +z
    # with up +y, right = dir x up = -x, so pixel (col, row) is the ray
    # through x = cx - (col + 0.5 - W/2) h, y = cy - (row + 0.5 - H/2) h
    W, H, h, cx, cy = 20, 18, 0.5, 5.0, 5.5
    run("render", "--coeffs", path, "--domain", "full", "--axis", "+z", "--size", f"{W}x{H}",
        "--center", f"{cx},{cy},4", "--pixel-size", h, "--out", tmp_path / "f.exr")
    run("render", "--coeffs", path, "--axis", "+z", "--size", f"{W}x{H}", "--center",
        f"{cx},{cy},4", "--pixel-size", h, "--out", tmp_path / "v.exr")
    full, valid = tau_of(tmp_path / "f.exr"), tau_of(tmp_path / "v.exr")
    lo, hi = ref.domain_box(P.shape, (4, 4, 4), "full")
    checked = 0
    for row in range(0, H, 3):
        for col in range(0, W, 3):
            x = cx - (col + 0.5 - W / 2) * h
            y = cy - (row + 0.5 - H / 2) * h
            o, d = np.array([x, y, -100.0]), np.array([0.0, 0.0, 1.0])
            ch = ref.clip(lo, hi, o, d)
            want = 0.0 if ch is None else float(np.sum(ref.weights_gauss(P.shape, (4, 4, 4), o, d,
                                                                           *ch) * P))
            assert full[row, col] == pytest.approx(want, rel=1e-6, abs=1e-6)  # float32 channel
            checked += ch is not None
    assert checked > 10
    assert (full > valid + 1e-3).any()  # the full domain reaches where the valid one does not


def test_mem_budgets_give_the_same_bits(tmp_path, coeffs):
    path, _ = coeffs
    run("preprocess", "--coeffs", path, "--dir", "1,2,3", "--size", "32x32", "-o",
        tmp_path / "s.scs")
    script = tmp_path / "e.txt"
    script.write_text("brush add 5 5 4 2.5 30\nframe f\n")
    outs = []
    for mem in ("64M", "256K", "96K"):  # the largest page is about 76 KB
        run("render", "--store", tmp_path / "s.scs", "--coeffs", path, "--mem", mem, "--out",
            tmp_path / f"r{mem}.exr")
        run("sculpt", "--store", tmp_path / "s.scs", "--coeffs", path, "--mem", mem, "--edits",
            script, "--frames", tmp_path / mem)
        outs.append(((tmp_path / f"r{mem}.exr").read_bytes(),
                     (tmp_path / mem / "f.exr").read_bytes()))
    assert all(o == outs[0] for o in outs)


def test_multiplicative_mode_matches_tau_mode(tmp_path, coeffs):
    path, _ = coeffs
    script = tmp_path / "e.txt"
    script.write_text("".join(f"brush add {3 + i % 4} 5 {2 + i % 3} 2 {10 + i}\n"
                              for i in range(12)) + "frame f\n")
    for mode in ("tau", "multiplicative"):
        run("sculpt", "--coeffs", path, "--dir", "1,2,3", "--size", "32x32", "--mode", mode,
            "--edits", script, "--frames", tmp_path / mode)
    a, b = tau_of(tmp_path / "tau" / "f.exr"), tau_of(tmp_path / "multiplicative" / "f.exr")
    assert a.max() > 100
    # tau = -log(T) in the multiplicative form: equal to float32 precision
    assert max_err(a, b) <= 1e-5 * a.max()
