"""splinecast.dask on a real dask.distributed.LocalCluster of worker
processes: sharded preprocessing equal byte for byte to a local
preprocess (also when a worker is killed mid-run), the store rendered by
partial images and the chunked direct render equal to the local renders."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import splinecast as sc

distributed = pytest.importorskip("dask.distributed")
da = pytest.importorskip("dask.array")
import splinecast.dask as sd  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cl, distributed.Client(cl) as c:
        yield cl, c


@pytest.fixture(scope="module")
def mesh(tmp_path_factory):
    d = tmp_path_factory.mktemp("dask")
    rng = np.random.default_rng(8)
    P = np.clip(rng.normal(40, 25, size=(30, 28, 26)), 0, None)
    np.save(d / "c.npy", P)
    return d, P


VIEW = dict(dir=(1, 2, 3))


def test_preprocess_equals_local(cluster, mesh, tmp_path):
    _, client = cluster
    d, P = mesh
    vol = sc.Volume(P)
    for extra in ({}, dict(editable=((4, 20), (0, 28), (6, 26)), seed=3)):
        cam = vol.camera(64, 60, **VIEW)
        sc.preprocess(vol, cam, tmp_path / "w.scs", footprints="pages", **extra)
        whole = (tmp_path / "w.scs").read_bytes()
        for n in (2, 3):
            parts = sd.preprocess(client, d / "c.npy", tmp_path / f"m{n}.scs", size=(64, 60),
                                  view=VIEW, shards=n, **extra)
            assert len(parts) == n
            assert (tmp_path / f"m{n}.scs").read_bytes() == whole, (extra, n)
        sd.preprocess(client, P, tmp_path / "set.scm", size=(64, 60), view=VIEW, shards=3,
                      manifest=True, parts_dir=tmp_path / "pp", **extra)
        with sc.Store(tmp_path / "set.scm") as a, sc.Store(tmp_path / "w.scs") as b:
            assert np.array_equal(a.render(P).tau, b.render(P).tau)


def test_render_by_parts_equals_local(cluster, mesh, tmp_path):
    _, client = cluster
    d, P = mesh
    vol = sc.Volume(P)
    cam = vol.camera(64, 60, eye=(60, -40, 50))
    sc.preprocess(vol, cam, tmp_path / "w.scs", editable=((4, 20), (0, 28), (6, 26)))
    with sc.Store(tmp_path / "w.scs") as st:
        ref = st.render(P)
    for pieces in (1, 5, 16):
        img = sd.render(client, tmp_path / "w.scs", d / "c.npy", pieces=pieces)
        assert np.abs(img.tau - ref.tau).max() <= 1e-12 * ref.tau.max()
        assert np.array_equal(img.alpha, ref.alpha)
    again = sd.render(client, tmp_path / "w.scs", P, pieces=5)  # an array, sent once
    assert np.array_equal(again.tau, sd.render(client, tmp_path / "w.scs", d / "c.npy",
                                               pieces=5).tau)
    sc.preprocess(vol, vol.camera(32, 32, axis="+z"), tmp_path / "t.scs")  # a table store
    with pytest.raises(sc.Error, match="table store"):
        sd.render(client, tmp_path / "t.scs", P)


@pytest.mark.parametrize("chunks", [(8, 10, 13), (30, 28, 26), ((3,) * 10, (5, 9, 14), (4, 9, 13))])
def test_direct_render_of_chunks_equals_local(cluster, mesh, chunks):
    """Chunks of every size down to the halo itself (3), the whole array as
    one chunk, transparent and with an iso-surface."""
    _, client = cluster
    _, P = mesh
    vol = sc.Volume(P)
    A = da.from_array(P, chunks=chunks)
    for view in (VIEW, dict(eye=(70, -50, 40))):
        cam = vol.camera(64, 60, **view)
        for iso in (None, 50.0):
            r = sd.render_direct(client, A, size=(64, 60), view=view, iso=iso)
            loc = sc.render(vol, cam, iso=iso)
            assert np.abs(r["tau"] - loc.tau).max() <= 1e-12 * loc.tau.max(), (chunks, view)
            assert np.array_equal(r["alpha"], loc.alpha)
            if iso is not None:
                hit = np.isfinite(loc.z)
                assert np.array_equal(np.isfinite(r["z"]), hit)
                assert np.abs(r["z"][hit] - loc.z[hit]).max() <= 1e-9 * np.abs(loc.z[hit]).max()
                assert np.abs(r["shade"] - loc.shade).max() <= 1e-9


def test_direct_render_of_zarr_and_refusals(cluster, mesh, tmp_path):
    zarr = pytest.importorskip("zarr")
    _, client = cluster
    _, P = mesh
    z = zarr.open(str(tmp_path / "c.zarr"), mode="w", shape=P.shape, chunks=(10, 14, 13),
                  dtype="f8")
    z[:] = P
    placement = [0.5, 0, 0, 3, 0, 1.5, 0.2, -1, 0, 0, 1, 2]
    r = sd.render_direct(client, z, size=(48, 40), view=VIEW, placement=placement)
    vol = sc.Volume(P, placement=placement)
    loc = sc.render(vol, vol.camera(48, 40, **VIEW))
    assert np.abs(r["tau"] - loc.tau).max() <= 1e-12 * loc.tau.max()
    with pytest.raises(ValueError, match="chunks of at least 3"):
        sd.render_direct(client, da.from_array(P, chunks=(2, 28, 26)), size=(8, 8), view=VIEW)


@pytest.mark.parametrize("chunks", [(10, 14, 13), (3, 28, 9)])
def test_color_render_of_chunks_equals_local(cluster, mesh, chunks):
    """Colour over chunks composited front to back on the workers equals
    render_color of the whole within the two estimates, from views whose
    directions' signs differ (the chunks' order differs); with a
    placement; a perspective view refused."""
    _, client = cluster
    _, P = mesh
    A = da.from_array(P, chunks=chunks)
    kw = dict(colormap="viridis", sigma=0.02, background=(0.1, 0.2, 0.0))
    for view, placement in ((VIEW, None), (dict(dir=(-1, 0.5, -2)), None), (dict(axis="+z"), None),
                            (VIEW, [0.5, 0, 0, 3, 0, 1.5, 0.2, -1, 0, 0, 1, 2])):
        vol = sc.Volume(P, placement=placement)
        cam = vol.camera(40, 36, **view)
        want, ew = sc.render_color(vol, cam, **kw)
        got, eg = sd.render_color_direct(client, A, size=(40, 36), view=view,
                                         placement=placement, **kw)
        assert got.shape == want.shape and (want[..., 3] > 0.3).sum() > 100
        assert np.all(np.abs(got - want).max(axis=2) <= ew + eg + 1e-12), (chunks, view)
        # alpha: exact, but where a ray stops early (in the whole, or in a
        # chunk) each freezes T at its stop, so within the larger T left
        left = np.maximum(1 - got[..., 3], 1 - want[..., 3])
        assert np.all(np.abs(got[..., 3] - want[..., 3]) <= np.minimum(left, 1e-6) + 1e-12)
    # the order matters: composited back to front the image is another
    got, _ = sd.render_color_direct(client, A, size=(40, 36), view=VIEW, **kw)
    back, _ = sc.render_color(sc.Volume(P), sc.Volume(P).camera(40, 36, dir=(-1, -2, -3)), **kw)
    assert np.abs(got[..., :3] - back[:, ::-1, :3]).max() > 1e-2
    with pytest.raises(ValueError, match="orthographic"):
        sd.render_color_direct(client, A, size=(8, 8), view=dict(eye=(70, -50, 40)), **kw)


def test_worker_killed_mid_preprocess(mesh, tmp_path):
    """A worker killed while it writes a part: Dask runs the task again on
    a worker that is alive, and the merged store is still the local one."""
    d, _ = mesh
    rng = np.random.default_rng(3)
    P = rng.uniform(0, 50, size=(72, 70, 68))
    np.save(tmp_path / "big.npy", P)
    vol = sc.Volume(P)
    view = dict(dir=(1, 2, 3))
    sc.preprocess(vol, vol.camera(192, 192, **view), tmp_path / "w.scs", footprints="pages")
    parts_dir = tmp_path / "parts"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cl, distributed.Client(cl) as c:
        pids = c.run(os.getpid)
        done, errors = {}, []

        def run():
            try:
                done["parts"] = sd.preprocess(c, tmp_path / "big.npy", tmp_path / "m.scs",
                                              size=(192, 192), view=view, shards=4,
                                              parts_dir=parts_dir)
            except Exception as e:  # noqa: BLE001 - reported below
                errors.append(e)

        th = threading.Thread(target=run)
        th.start()
        deadline = time.time() + 120
        while time.time() < deadline and not list(parts_dir.glob("*.tmp-*")):
            time.sleep(0.002)
        busy = [w for w, keys in c.processing().items() if keys]
        assert busy, "no task was running"
        os.kill(pids[busy[0]], signal.SIGKILL)
        th.join(300)
        assert not errors, errors
    assert (tmp_path / "m.scs").read_bytes() == (tmp_path / "w.scs").read_bytes()
    # every part under its own name is whole (merge checked each page)
    assert sorted(p.name for p in parts_dir.glob("*of4")) == [f"m.scs.part{k}of4"
                                                             for k in (1, 2, 3, 4)]


def test_command_line(cluster, mesh, tmp_path):
    cl, _ = cluster
    d, P = mesh
    env = dict(os.environ)
    cmd = [sys.executable, "-m", "splinecast.dask"]
    r = subprocess.run([*cmd, "preprocess", "--scheduler", cl.scheduler_address, "--coeffs",
                        str(d / "c.npy"), "--size", "40x36", "--axis", "-y", "--shards", "3",
                        "--manifest", "-o", str(tmp_path / "s.scm")], capture_output=True,
                       text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([*cmd, "render", "--scheduler", cl.scheduler_address, "--coeffs",
                        str(d / "c.npy"), "--store", str(tmp_path / "s.scm"), "--npy",
                        str(tmp_path / "t.npy"), "--out", str(tmp_path / "t.exr")],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, r.stderr
    vol = sc.Volume(P)
    sc.preprocess(vol, vol.camera(40, 36, axis="-y"), tmp_path / "w.scs", footprints="pages")
    with sc.Store(tmp_path / "w.scs") as st:
        loc = st.render(P)
    tau = np.load(tmp_path / "t.npy")
    assert np.abs(tau - loc.tau).max() <= 1e-12 * loc.tau.max()
    from cli import channels  # noqa: PLC0415
    assert "tau" in channels(tmp_path / "t.exr") or "Y" in channels(tmp_path / "t.exr")
    r = subprocess.run([*cmd, "preprocess", "--scheduler", cl.scheduler_address, "--coeffs",
                        str(tmp_path / "nosuch.npy"), "--shards", "2", "-o",
                        str(tmp_path / "x.scs")], capture_output=True, text=True, env=env,
                       timeout=300)
    assert r.returncode == 2 and "no such file" in r.stderr
