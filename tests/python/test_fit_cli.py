"""`splinecast fit` end to end, against the reference readers and SciPy:
what nibabel, tifffile and numpy read is what gets fitted; the coefficients
equal scipy.ndimage.spline_filter (mirror, padded as docs/fitting.md says)
to 1e-12; the volume file's placement puts each sample where the input's
affine does (nibabel's apply_affine); info names the axes as
nibabel.aff2axcodes; every bad input is a clear error, status 2, nothing
written."""
import gzip
import json
import os
import subprocess

import nibabel as nib
import numpy as np
import pytest
import tifffile
from nibabel.affines import apply_affine, from_matvec
from scipy import ndimage
from scipy.spatial.transform import Rotation
from cli import run  # noqa: E402
from compare import max_err  # noqa: E402

NIBDATA = os.path.join(os.path.dirname(nib.__file__), "tests", "data")


def want_coeffs(s, order=4):
    c = np.asarray(s, dtype=np.float64)
    if order >= 3:
        c = ndimage.spline_filter(c, order=order - 1, mode="mirror", output=np.float64)
        c = np.pad(c, 1, mode="reflect")  # c[-1] = c[1], c[n] = c[n-2]
    return c


def fitted(tmp_path, *args, name="v"):
    out = tmp_path / f"{name}.json"
    r = run("fit", *args, "-o", out)
    assert r.returncode == 0, r.stderr
    vol = json.loads(out.read_text())
    return vol, np.load(tmp_path / vol["coeffs"]), r.stdout


def close(a, b, rel=1e-12):
    assert a.shape == b.shape
    assert max_err(a, b) <= rel * max(np.abs(b).max(), 1e-300)


def mirror_value(s, idx, order=3):
    return ndimage.map_coordinates(np.asarray(s, np.float64), np.reshape(idx, (3, 1)),
                                   order=order, mode="mirror")[0]


def spline_at_world(vol, coeffs, x):
    """The fitted spline at world x, from the volume file alone: p = A^-1 (x - b),
    then the cubic tensor B-spline (SciPy's map_coordinates of the coefficients,
    prefilter off, in the library's knot convention: coefficient i centred at
    i + 2, so SciPy's index is p - 2)."""
    pl = np.reshape(vol["placement"], (3, 4))
    p = np.linalg.solve(pl[:, :3], np.asarray(x, float) - pl[:, 3])
    return ndimage.map_coordinates(coeffs, np.reshape(p - 2, (3, 1)), order=3,
                                   prefilter=False, mode="constant")[0]


def test_nifti_4d_frame_is_fitted_with_nibabels_values_and_geometry(tmp_path):
    path = os.path.join(NIBDATA, "example4d.nii.gz")  # a real MRI, 2 x 2 x 2.2 mm, oblique
    img = nib.load(path)
    data = img.get_fdata()[..., 1]
    vol, c, out = fitted(tmp_path, path, "--frame", "1")
    close(c, want_coeffs(data))
    assert vol["order"] == [4, 4, 4] and vol["domain"] == "valid"
    rng = np.random.default_rng(1)
    for idx in rng.uniform(0.5, 1, (20, 3)) * (np.array(data.shape) - 1.5):
        x = apply_affine(img.affine, idx)
        assert spline_at_world(vol, c, x) == pytest.approx(mirror_value(data, idx), abs=1e-9)
    codes = "".join(nib.aff2axcodes(img.affine))
    assert f"orientation  {codes}" in out and "oblique      yes" in out
    assert "volume 1 of 2" in out and "from the sform" in out
    info = run("info", tmp_path / "v.json")
    assert info.returncode == 0 and f"orientation  {codes}" in info.stdout
    assert "samples      128 x 96 x 24" in info.stdout


@pytest.mark.parametrize("name", ["anatomical.nii", "example_nifti2.nii.gz", "functional.nii"])
def test_nifti_files_match_nibabel(tmp_path, name):
    img = nib.load(os.path.join(NIBDATA, name))
    data = img.get_fdata()
    if data.ndim == 4:
        data = data[..., 0]
    vol, c, out = fitted(tmp_path, os.path.join(NIBDATA, name))
    close(c, want_coeffs(data))
    idx = (np.array(data.shape) - 1) / 2.0
    assert spline_at_world(vol, c, apply_affine(img.affine, idx)) == pytest.approx(
        mirror_value(data, idx), abs=1e-9)
    assert ("nifti-2" in out) == name.startswith("example_nifti2")


def test_nifti_scaling_qform_and_no_codes_as_nibabel(tmp_path):
    rng = np.random.default_rng(2)
    raw = rng.integers(-300, 300, (9, 8, 7)).astype(np.int16)
    R = Rotation.from_euler("xyz", [5, -3, 8], degrees=True).as_matrix()
    aff = from_matvec(R @ np.diag([1.5, 2.0, 2.5]), [-10, 20, 5])
    cases = {}
    img = nib.Nifti1Image(raw, aff)
    img.header.set_slope_inter(0.5, -7)
    img.set_qform(aff, code=1)
    img.set_sform(np.eye(4), code=0)  # qform only
    cases["qform"] = img
    img2 = nib.Nifti1Image(raw, None)
    img2.header.set_zooms((1.5, 2.0, 2.5))
    img2.set_qform(None, code=0)
    img2.set_sform(None, code=0)
    cases["pixdim"] = img2
    for source, im in cases.items():
        p = tmp_path / f"{source}.nii"
        nib.save(im, p)
        back = nib.load(p)
        vol, c, out = fitted(tmp_path, p, name=source)
        close(c, want_coeffs(back.get_fdata()))
        assert f"from the {source}" in out
        idx = np.array([4.0, 3.5, 2.25])
        assert spline_at_world(vol, c, apply_affine(back.affine, idx)) == pytest.approx(
            mirror_value(back.get_fdata(), idx), abs=1e-9)
        assert f"orientation  {''.join(nib.aff2axcodes(back.affine))}" in out


def test_tiff_stack_and_slices_match_tifffile(tmp_path):
    rng = np.random.default_rng(3)
    stack = rng.integers(0, 4000, (6, 10, 12)).astype(np.uint16)
    tifffile.imwrite(tmp_path / "stack.tif", stack)
    vol, c, out = fitted(tmp_path, tmp_path / "stack.tif", "--spacing", "2,0.5,0.5")
    close(c, want_coeffs(tifffile.imread(tmp_path / "stack.tif")))
    assert "spacing      2, 0.5, 0.5" in out
    pl = np.reshape(vol["placement"], (3, 4))
    assert np.allclose(pl[:, :3], np.diag([2, 0.5, 0.5]))
    # one file a slice, in order; and float32 tiled pages
    names = []
    for z in range(stack.shape[0]):
        names.append(tmp_path / f"s{z:02d}.tif")
        tifffile.imwrite(names[-1], stack[z])
    _, c2, _ = fitted(tmp_path, *names, name="slices")
    close(c2, c)
    f32 = rng.uniform(-1, 1, (3, 40, 48)).astype(np.float32)
    tifffile.imwrite(tmp_path / "tiled.tif", f32, tile=(16, 16), photometric="minisblack")
    _, c3, _ = fitted(tmp_path, tmp_path / "tiled.tif", name="tiled")
    close(c3, want_coeffs(tifffile.imread(tmp_path / "tiled.tif")))


@pytest.mark.parametrize("dtype", ["int8", "uint8", ">i2", "<u2", ">i4", "uint32", "<i8",
                                   ">u8", "float16", ">f4", "<f8"])
@pytest.mark.parametrize("order", ["C", "F"])
def test_npy_every_dtype_and_order(tmp_path, dtype, order):
    rng = np.random.default_rng(4)
    a = rng.uniform(0 if "u" in dtype else -100, 100, (5, 6, 7)).astype(dtype, order=order)
    np.save(tmp_path / "a.npy", a)
    _, c, _ = fitted(tmp_path, tmp_path / "a.npy")
    close(c, want_coeffs(np.load(tmp_path / "a.npy")))


def test_coeffs_of_any_dtype_and_fortran_order_render(tmp_path):
    P = np.random.default_rng(5).uniform(0, 100, (8, 9, 10))
    np.save(tmp_path / "d.npy", P)
    np.save(tmp_path / "f.npy", np.asfortranarray(P.astype(">f4")))
    np.save(tmp_path / "i.npy", np.round(P).astype(np.int16))
    outs = {}
    for k in ("d", "f", "i"):
        r = run("render", "--coeffs", tmp_path / f"{k}.npy", "--size", "12x12", "--out",
                tmp_path / f"{k}.exr")
        assert r.returncode == 0, r.stderr
        import OpenEXR
        with OpenEXR.File(str(tmp_path / f"{k}.exr"), separate_channels=True) as f:
            outs[k] = np.array(f.channels()["tau"].pixels)
    assert np.allclose(outs["f"], outs["d"], rtol=1e-6)  # float32 storage only
    assert max_err(outs["i"], outs["d"]) <= 0.5 * 7 + 1e-3  # rounding, times the chord


@pytest.mark.parametrize("order", ["C", "F"])
def test_raw_matches_numpy(tmp_path, order):
    a = np.random.default_rng(6).integers(-3000, 3000, (7, 5, 6)).astype(">i2")
    (tmp_path / "a.raw").write_bytes(a.tobytes(order=order))
    _, c, _ = fitted(tmp_path, tmp_path / "a.raw", "--shape", "7,5,6", "--dtype", "int16",
                     "--endian", "big", "--order", order)
    back = np.fromfile(tmp_path / "a.raw", dtype=">i2").reshape((7, 5, 6), order=order)
    close(c, want_coeffs(back))


def test_orders_per_axis(tmp_path):
    s = np.random.default_rng(7).uniform(0, 100, (6, 7, 8))
    np.save(tmp_path / "s.npy", s)
    vol, c, _ = fitted(tmp_path, tmp_path / "s.npy", "--order", "2,3,4")
    want = ndimage.spline_filter1d(s, 2, axis=1, mode="mirror", output=np.float64)
    want = ndimage.spline_filter1d(want, 3, axis=2, mode="mirror", output=np.float64)
    want = np.pad(want, ((0, 0), (1, 1), (1, 1)), mode="reflect")
    close(c, want)
    assert vol["order"] == [2, 3, 4]


def test_render_and_scene_take_the_volume_file(tmp_path):
    s = np.random.default_rng(8).uniform(0, 100, (10, 9, 8))
    np.save(tmp_path / "s.npy", s)
    vol, c, _ = fitted(tmp_path, tmp_path / "s.npy", "--spacing", "1,2,3")
    a = run("render", "--volume", tmp_path / "v.json", "--dir", "1,2,3", "--size", "16x16",
            "--out", tmp_path / "a.exr")
    pl = ",".join(repr(x) for x in vol["placement"])
    b = run("render", "--coeffs", tmp_path / "v.npy", "--placement", pl, "--dir", "1,2,3",
            "--size", "16x16", "--out", tmp_path / "b.exr")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    assert (tmp_path / "a.exr").read_bytes() == (tmp_path / "b.exr").read_bytes()
    (tmp_path / "scene.json").write_text('{"patches": [{"volume": "v.json"}]}')
    r = run("render", "--scene", tmp_path / "scene.json", "--dir", "1,2,3", "--size", "16x16",
            "--out", tmp_path / "c.exr")
    assert r.returncode == 0, r.stderr
    r = run("render", "--volume", tmp_path / "v.json", "--order", "3", "--out", tmp_path / "x.exr")
    assert r.returncode == 2 and "--volume gives" in r.stderr
    # fit never writes over its input
    r = run("fit", tmp_path / "s.npy", "-o", tmp_path / "w.json", "--coeffs-out", tmp_path / "s.npy")
    assert r.returncode == 2 and "same file" in r.stderr


def bad_cases(tmp_path):
    rng = np.random.default_rng(9)
    good = rng.integers(0, 100, (6, 6, 6)).astype(np.int16)
    img = nib.Nifti1Image(good, np.eye(4))
    nib.save(img, tmp_path / "g.nii.gz")
    blob = (tmp_path / "g.nii.gz").read_bytes()
    (tmp_path / "trunc.nii.gz").write_bytes(blob[: len(blob) // 2])
    raw = gzip.decompress(blob)
    (tmp_path / "corrupt.nii.gz").write_bytes(gzip.compress(raw[:352] + b"\xff" * 10)[:-8] + b"x" * 8)
    nib.save(nib.Nifti1Image(np.zeros((4, 4, 4), np.complex64), np.eye(4)), tmp_path / "c.nii")
    nib.save(nib.Nifti1Image(np.zeros((8, 8), np.float32), np.eye(4)), tmp_path / "flat.nii")
    nan = good.astype(np.float32)
    nan[2, 3, 4] = np.nan
    np.save(tmp_path / "nan.npy", nan)
    np.save(tmp_path / "empty.npy", np.zeros((3, 0, 3)))
    (tmp_path / "r.raw").write_bytes(b"\0" * 100)
    tifffile.imwrite(tmp_path / "t0.tif", np.zeros((5, 6), np.uint16))
    tifffile.imwrite(tmp_path / "t1.tif", np.zeros((5, 7), np.uint16))
    tifffile.imwrite(tmp_path / "rgb.tif", np.zeros((5, 6, 3), np.uint8), photometric="rgb")
    return {
        "truncated .nii.gz": ((tmp_path / "trunc.nii.gz",), "trunc.nii.gz"),
        "corrupt .nii.gz": ((tmp_path / "corrupt.nii.gz",), "corrupt.nii.gz"),
        "complex NIfTI": ((tmp_path / "c.nii",), "not a real number type"),
        "2-D NIfTI": ((tmp_path / "flat.nii",), "a volume needs 3 dimensions"),
        "NaN sample": ((tmp_path / "nan.npy",), "sample (2, 3, 4) is NaN"),
        "zero size": ((tmp_path / "empty.npy",), "empty dimension"),
        "raw size": ((tmp_path / "r.raw", "--shape", "5,5,5", "--dtype", "int16"),
                     "100 bytes, but a 5x5x5 array of int16 is 250 bytes"),
        "slice sizes": ((tmp_path / "t0.tif", tmp_path / "t1.tif"), "all slices must match"),
        "colour TIFF": ((tmp_path / "rgb.tif",), "gray pages only"),
        "frame": ((tmp_path / "g.nii.gz", "--frame", "3"), "the file has 1 volume"),
        "not a volume": ((tmp_path / "r.raw",), "not a sampled volume"),
    }


def test_bad_inputs_are_clear_errors_and_write_nothing(tmp_path):
    for what, (args, why) in bad_cases(tmp_path).items():
        out = tmp_path / "out.json"
        r = run("fit", *args, "-o", out)
        assert r.returncode == 2, (what, r.returncode, r.stderr)
        assert why in r.stderr, (what, r.stderr)
        assert not out.exists() and not (tmp_path / "out.npy").exists(), what
        assert not [p for p in os.listdir(tmp_path) if ".tmp-" in p], what


def test_nan_as_replaces_non_finite_samples(tmp_path):
    s = np.random.default_rng(10).uniform(0, 100, (5, 5, 5))
    s[1, 2, 3] = np.nan
    s[0, 0, 0] = np.inf
    np.save(tmp_path / "n.npy", s)
    _, c, _ = fitted(tmp_path, tmp_path / "n.npy", "--nan-as", "-5")
    s[1, 2, 3] = s[0, 0, 0] = -5
    close(c, want_coeffs(s))
