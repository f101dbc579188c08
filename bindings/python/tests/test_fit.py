"""Fitting samples, against SciPy: the coefficients against
ndimage.spline_filter (padded as docs/fitting.md says) to 1e-12, the spline
at random points of the sample box against ndimage.map_coordinates to
1e-10, orders 1..4 and mixed; voxel-to-world against nibabel's
apply_affine for straight and oblique affines; chunked inputs."""
import numpy as np
import pytest
from scipy import ndimage

import splinecast as sc
from compare import max_err  # noqa: E402

ORDERS = [(4, 4, 4), (3, 3, 3), (2, 2, 2), (1, 1, 1), (4, 2, 3), (3, 1, 4), (2, 4, 1)]


def scipy_coeffs(s, orders):
    c = s.astype(np.float64)
    for a, o in enumerate(orders):
        if o >= 3:  # degree o - 1; orders 1 and 2 interpolate with c = s
            c = ndimage.spline_filter1d(c, o - 1, axis=a, mode="mirror", output=np.float64)
    # the documented padding: one mirrored coefficient each side for orders 3, 4
    for a, o in enumerate(orders):
        if o >= 3:
            n = c.shape[a]
            lo = np.take(c, [1 if n > 1 else 0], axis=a)
            hi = np.take(c, [n - 2 if n > 1 else 0], axis=a)
            c = np.concatenate([lo, c, hi], axis=a)
    return c


@pytest.mark.parametrize("orders", ORDERS)
@pytest.mark.parametrize("shape", [(9, 8, 7), (2, 3, 2), (33, 30, 31)])
def test_coefficients_match_scipy_spline_filter(orders, shape):
    s = np.random.default_rng(sum(shape)).uniform(-100, 100, shape)
    vol = sc.fit(s, order=orders, threads=2)
    want = scipy_coeffs(s, orders)
    assert vol.coeffs.shape == want.shape
    assert max_err(vol.coeffs, want) <= 1e-12 * np.abs(want).max()


@pytest.mark.parametrize("orders", ORDERS)
def test_spline_interpolates_like_map_coordinates(orders):
    rng = np.random.default_rng(3)
    s = rng.uniform(0, 100, (10, 9, 11))
    vol = sc.fit(s, order=orders)
    pts = rng.uniform(0, 1, (300, 3)) * (np.array(s.shape) - 1)
    if orders == (1, 1, 1) or 1 in orders:
        pts = np.round(pts) + rng.uniform(-0.4, 0.4, pts.shape)  # away from the cell faces
        pts = np.clip(pts, 0, np.array(s.shape) - 1)
    # mixed orders: map_coordinates takes one order, so the reference is
    # separable, one axis at a time (see separable)
    for p in pts:
        q = vol.eval(p)[0]
        ref = separable(s, orders, p)
        assert abs(q - ref) <= 1e-10 * 100, (p, q, ref)
    # and the sample points themselves
    for idx in [(0, 0, 0), (9, 8, 10), (4, 3, 7)]:
        assert vol.eval(idx)[0] == pytest.approx(s[idx], abs=1e-10 * 100)


def separable(s, orders, p):
    """The mirror-mode interpolant at p, one axis at a time with
    map_coordinates (orders per axis; each 1-D pass interpolates exactly)."""
    v = s
    for a in (2, 1, 0):
        o = orders[a]
        n = v.shape[a]
        lines = np.moveaxis(v, a, -1).reshape(-1, n)
        out = np.array([ndimage.map_coordinates(line, [[p[a]]], order=o - 1, mode="mirror")[0]
                        for line in lines])
        v = out.reshape(np.moveaxis(v, a, -1).shape[:-1])
    return float(v)


def test_world_placement_against_nibabel_apply_affine():
    nib = pytest.importorskip("nibabel")
    from nibabel.affines import apply_affine, from_matvec
    from scipy.spatial.transform import Rotation
    rng = np.random.default_rng(5)
    s = rng.uniform(0, 100, (8, 9, 7))
    straight = np.diag([2.0, 2.0, 2.2, 1.0])
    straight[:3, 3] = (-90, 100, -40)
    R = Rotation.from_euler("xyz", [7, -4, 11], degrees=True).as_matrix()
    oblique = from_matvec(R @ np.diag([-2.0, 2.0, 2.2]), [10, -20, 30])
    for aff in (straight, oblique):
        vol = sc.fit(s, affine=aff)
        # inside the box (its faces are reached through rounding of the
        # inverse placement, on either side)
        for idx in [(0.25, 0.5, 0.125), (6.75, 7.5, 5.5), (3, 4, 5), (2.5, 1.25, 3.75)]:
            x = apply_affine(aff, idx)
            want = separable(s, (4, 4, 4), idx)
            assert vol.eval(x)[0] == pytest.approx(want, abs=1e-9)


def test_chunked_array_likes_fill_without_a_copy():
    s = np.random.default_rng(6).uniform(0, 100, (12, 10, 9)).astype(np.float32)

    class Slabs:
        """An array-like that hands out slabs only (as zarr does)."""
        shape, chunks, taken = s.shape, (5, 10, 9), []

        def __getitem__(self, key):
            Slabs.taken.append(key)
            return s[key]

    a = sc.fit(Slabs(), spacing=(1, 2, 3))
    b = sc.fit(s, spacing=(1, 2, 3))
    assert np.array_equal(a.coeffs, b.coeffs)
    assert len(Slabs.taken) == 3  # 12 rows in slabs of 5
    dask = pytest.importorskip("dask.array")
    c = sc.fit(dask.from_array(s, chunks=(4, 5, 9)), spacing=(1, 2, 3))
    assert np.array_equal(c.coeffs, b.coeffs)


def test_fit_errors():
    with pytest.raises(ValueError, match="3-D"):
        sc.fit(np.zeros((4, 4)))
    with pytest.raises(sc.Error, match="order 4 needs at least 2"):
        sc.fit(np.zeros((1, 4, 4)))
    bad = np.ones((4, 4, 4))
    bad[1, 2, 3] = np.nan
    with pytest.raises(sc.Error, match=r"sample \(1, 2, 3\) is NaN"):
        sc.fit(bad)
    with pytest.raises(ValueError, match="affine or spacing"):
        sc.fit(np.ones((4, 4, 4)), affine=np.eye(4), spacing=(1, 1, 1))


def test_same_bits_for_any_thread_count():
    s = np.random.default_rng(7).uniform(0, 100, (40, 37, 33))
    ref = sc.fit(s, threads=1).coeffs
    for t in (2, 3, 8):
        assert np.array_equal(sc.fit(s, threads=t).coeffs, ref)


def test_load_reads_what_the_reference_readers_read(tmp_path):
    nib = pytest.importorskip("nibabel")
    tifffile = pytest.importorskip("tifffile")
    import os
    d = os.path.join(os.path.dirname(nib.__file__), "tests", "data")
    img = nib.load(os.path.join(d, "example4d.nii.gz"))
    s = sc.load(os.path.join(d, "example4d.nii.gz"), frame=1)
    assert s.info["format"] == "nifti-1" and s.info["frames"] == 2
    assert np.array_equal(s.array, img.get_fdata()[..., 1])
    assert np.allclose(s.affine, img.affine, rtol=0, atol=1e-12)
    # streamed straight into the fit (no .array) and through .array: the same
    a = sc.load(os.path.join(d, "example4d.nii.gz"), frame=1).fit()
    b = sc.fit(s.array, affine=s.affine)
    assert np.array_equal(a.coeffs, b.coeffs) and np.allclose(a.placement, b.placement)
    stack = np.random.default_rng(12).integers(0, 999, (4, 9, 11)).astype(np.uint16)
    tifffile.imwrite(tmp_path / "t.tif", stack, photometric="minisblack")
    assert np.array_equal(sc.load(tmp_path / "t.tif").array, tifffile.imread(tmp_path / "t.tif"))
    raw = np.random.default_rng(13).uniform(-1, 1, (3, 4, 5)).astype(">f4")
    raw.tofile(tmp_path / "r.raw")
    r = sc.load(tmp_path / "r.raw", shape=(3, 4, 5), dtype="float32", endian="big",
                spacing=(1, 2, 3))
    assert np.array_equal(r.array, raw.astype(np.float64))
    assert np.array_equal(r.affine, np.diag([1.0, 2.0, 3.0, 1.0]))
    with pytest.raises(sc.Error, match="250 bytes"):
        sc.load(tmp_path / "r.raw", shape=(5, 5, 5), dtype="int16")


def test_zarr_directory_fits_slab_by_slab(tmp_path):
    zarr = pytest.importorskip("zarr")
    s = np.random.default_rng(14).uniform(0, 100, (10, 8, 9))
    z = zarr.create_array(str(tmp_path / "v.zarr"), shape=s.shape, chunks=(3, 8, 9),
                          dtype="f8")
    z[...] = s
    v = sc.load(tmp_path / "v.zarr", spacing=(1, 1, 2)).fit()
    assert np.array_equal(v.coeffs, sc.fit(s, spacing=(1, 1, 2)).coeffs)
