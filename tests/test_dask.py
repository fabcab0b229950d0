"""symcompile.dask on a real LocalCluster (2 worker processes): chunked frames, Zarr, sweeps, compile(), faults.

Nothing is mocked: the workers are separate processes that load (or build,
under the cache's lock) the kernels themselves, and the fault test kills one
with SIGKILL in the middle of a frame.
"""

from __future__ import annotations

import json
import logging
import os
import pickle
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

pytest.importorskip("dask.array", reason="the [dask] extra is not installed: pip install -e '.[dask]'")
pytest.importorskip("distributed")
zarr = pytest.importorskip("zarr")

import dask  # noqa: E402
import dask.array as da  # noqa: E402
import sympy as sp  # noqa: E402
from distributed import Client, LocalCluster  # noqa: E402
from PIL import Image  # noqa: E402

import symcompile  # noqa: E402
import symcompile.dask as sd  # noqa: E402
from symcompile import Scene, SceneError, render  # noqa: E402
from symcompile.cli import main  # noqa: E402
from symcompile.images import to_rgb8  # noqa: E402

NO_HANG_SECONDS = 120  # a failing computation must end well within this (it ends in about a second)


@pytest.fixture(scope="module")
def client():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.CRITICAL) as cluster, Client(cluster) as c:
        yield c


def within(seconds: float, call):
    """call() in a thread, failing the test (not hanging the suite) if it has not returned by then."""
    with ThreadPoolExecutor(1) as pool:
        return pool.submit(call).result(timeout=seconds)


# --- chunked frames ---------------------------------------------------------------------------------
FRAMES = [  # (scene, width, height, chunks, spp, assembly): non-square, sizes not a multiple of the chunk
    (Scene(), 203, 157, 64, 1, "regularized"),
    (Scene.preset("mirror"), 131, 97, (40, 33), 4, "regularized"),
    (Scene(selftest="hack", depth=2, model="phong"), 90, 120, (17, 128), 9, "regularized"),
    (Scene(), 64, 48, 1000, 1, "raw"),  # NaNs, and one chunk bigger than the frame
    (Scene.preset("moire"), 37, 9, (1, 5), 4, "regularized"),  # one-pixel-high chunks
]


@pytest.mark.parametrize("scene,width,height,chunks,spp,assembly", FRAMES,
                         ids=["203x157-c64", "mirror-131x97-spp4", "phong-hack-d2-spp9", "raw", "moire-1x5"])
def test_a_chunked_frame_is_the_local_render_bit_for_bit(client, scene, width, height, chunks, spp, assembly):
    local = render(scene, width, height, spp=spp, assembly=assembly, threads=2)
    for field, expected in (("radiance", local.radiance), ("pcode", local.pcode), ("rcode", local.rcode)):
        arr = sd.render_array(scene, width, height, chunks=chunks, field=field, spp=spp, assembly=assembly)
        assert arr.shape == expected.shape and arr.dtype == expected.dtype
        rows, cols = (chunks, chunks) if isinstance(chunks, int) else chunks
        assert arr.numblocks[:2] == (-(-height // min(rows, height)), -(-width // min(cols, width)))
        np.testing.assert_array_equal(client.compute(arr).result(), expected)  # NaNs too, in place
    if assembly == "raw":
        assert np.isnan(local.radiance).any()


def test_image_and_rgb8_fields_and_the_threaded_and_process_schedulers():
    scene = Scene.preset("mirror")
    local = render(scene, 80, 60)
    image = sd.render_array(scene, 80, 60, chunks=32, field="image")
    rgb8 = sd.render_array(scene, 80, 60, chunks=(25, 30), field="rgb8")
    got_image, got_rgb8 = dask.compute(image, rgb8, scheduler="threads")
    np.testing.assert_array_equal(got_image, local.image)
    np.testing.assert_array_equal(got_rgb8, to_rgb8(local.radiance))
    assert got_rgb8.dtype == np.uint8
    radiance = sd.render_array(scene, 80, 60, chunks=40)
    np.testing.assert_array_equal(radiance.compute(scheduler="processes", num_workers=2), local.radiance)
    # reductions stay lazy and chunked; a mean of the chunks is the mean of the frame up to summation order
    np.testing.assert_allclose(radiance.mean(axis=(0, 1)).compute(), local.radiance.mean(axis=(0, 1)), rtol=1e-14)


@pytest.mark.parametrize("kwargs,message", [
    (dict(chunks=0), "chunks: must be a positive integer or a (rows, cols) pair"),
    (dict(chunks=True), "chunks: must be a positive integer"),
    (dict(chunks=(64, 64, 3)), "chunks: must be a positive integer"),
    (dict(chunks=(64, -1)), "chunks: must be a positive integer"),
    (dict(chunks=64.0), "chunks: must be a positive integer"),
    (dict(chunks="64"), "chunks: must be a positive integer"),
    (dict(field="rgb"), "field: must be one of radiance, image, rgb8, pcode, rcode"),
    (dict(spp=2), "spp: must be a perfect square"),
    (dict(assembly="fast"), "assembly: must be one of"),
    (dict(threads=0), "threads: must be a positive integer"),
    (dict(width=0), "width: must be >= 1"),
], ids=lambda v: str(v)[:30])
def test_render_array_refuses_bad_arguments_naming_them(kwargs, message):
    args = dict(scene=Scene(), width=64, height=64) | kwargs
    with pytest.raises(ValueError) as err:
        sd.render_array(**args)
    assert str(err.value).startswith(message.split("(")[0])
    with pytest.raises(TypeError, match="scene: must be a symcompile.Scene"):
        sd.render_array({"R": 1.0}, 64, 64)


def test_a_chunk_too_big_for_memory_is_refused_before_any_task():
    with pytest.raises(ValueError, match=r"^chunks: a 100000x100000 chunk at spp 1 needs 242 GiB, but .*"
                                         r"choose smaller chunks"):
        sd.render_array(Scene(), 100_000, 100_000, chunks=100_000)
    arr = sd.render_array(Scene(), 100_000, 100_000)  # the same frame in default chunks: a lazy array
    assert arr.shape == (100_000, 100_000, 3) and arr.chunksize == (2048, 2048, 3) and arr.npartitions == 49 * 49


def test_frame_mean_on_the_cluster_is_the_renders_mean(client):
    scene = Scene.preset("mirror")
    local = render(scene, 140, 90, spp=4)
    mean = client.compute(sd.frame_mean(scene, 140, 90, chunks=(32, 48), spp=4)).result()
    np.testing.assert_allclose(mean, local.radiance.mean(axis=(0, 1)), rtol=1e-12, atol=0)


# --- Zarr -------------------------------------------------------------------------------------------
def test_zarr_round_trip_on_the_cluster_and_replacing_an_earlier_store(client, tmp_path):
    scene = Scene.preset("mirror").replace(krf=0.8)
    local = render(scene, 150, 110, spp=4)
    path = tmp_path / "frame.zarr"
    sd.write_zarr(sd.render_array(scene, 150, 110, chunks=(48, 64), field="rgb8", spp=4), path,
                  attrs={"scene": scene.to_dict()}, client=client)
    stored = zarr.open_array(str(path), mode="r")
    assert stored.shape == (110, 150, 3) and stored.dtype == np.uint8 and stored.chunks == (48, 64, 3)
    np.testing.assert_array_equal(stored[:], to_rgb8(local.radiance))
    assert Scene.from_dict(stored.attrs["scene"]) == scene
    np.testing.assert_array_equal(da.from_zarr(str(path)).compute(), to_rgb8(local.radiance))  # dask reads it back
    # a second write replaces the store whole; a failing one leaves the earlier store and no debris
    sd.write_zarr(sd.render_array(scene, 150, 110, chunks=64, field="radiance", spp=4), path, client=client)
    np.testing.assert_array_equal(zarr.open_array(str(path), mode="r")[:], local.radiance)

    def explode(block):
        raise ArithmeticError("a task of this store failed")

    failing = sd.render_array(scene, 150, 110, chunks=64).map_blocks(explode, dtype=np.float64)
    with pytest.raises(ArithmeticError, match="a task of this store failed"):
        within(NO_HANG_SECONDS, lambda: sd.write_zarr(failing, path, client=client))
    np.testing.assert_array_equal(zarr.open_array(str(path), mode="r")[:], local.radiance)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame.zarr"]
    folder = tmp_path / "not-a-store"
    folder.mkdir()
    with pytest.raises(ValueError, match="exists and is not a Zarr store; it is not replaced"):
        sd.write_zarr(failing, folder)


def test_cli_renders_to_zarr_on_threads_and_on_a_running_scheduler(client, tmp_path, capsys):
    scene = Scene.preset("mirror")
    out = tmp_path / "big.zarr"
    assert main(["render", "--preset", "mirror", "--width", "200", "--height", "130", "-o", str(out),
                 "--chunks", "64"]) == 0
    assert "200x130 rgb8 (uint8) Zarr array, 12 chunks of 64x64" in capsys.readouterr().out
    local = render(scene, 200, 130)
    np.testing.assert_array_equal(zarr.open_array(str(out), mode="r")[:], to_rgb8(local.radiance))
    address = client.scheduler.address
    assert main(["render", "--preset", "mirror", "--width", "200", "--height", "130", "-o", str(out),
                 "--field", "radiance", "--chunks", "50,90", "--scheduler", address]) == 0
    stored = zarr.open_array(str(out), mode="r")
    np.testing.assert_array_equal(stored[:], local.radiance)
    assert stored.attrs["field"] == "radiance" and Scene.from_dict(stored.attrs["scene"]) == scene


@pytest.mark.parametrize("argv,message", [
    (["--chunks", "0"], "--chunks: must be N or ROWS,COLS"),
    (["--chunks", "1,2,3"], "--chunks: must be N or ROWS,COLS"),
    (["--scheduler", "local:0"], "--scheduler: local:N needs N in [1, 256]"),
    (["--scheduler", "udp://x:1"], "--scheduler: must be threads, local:N"),
    (["--pipeline", "numeric"], "--pipeline: the chunked Zarr route renders the compiled"),
    (["--save", "a.npz"], "--save: not with -o *.zarr"),
    (["--spp", "3"], "spp: must be a perfect square"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else "")
def test_cli_zarr_errors_are_one_line(tmp_path, capsys, argv, message):
    assert main(["render", "--width", "32", "-o", str(tmp_path / "x.zarr"), *argv]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"symcompile: error: {message}") and err.count("\n") == 1
    assert not (tmp_path / "x.zarr").exists()


def test_cli_png_route_refuses_the_zarr_options_and_its_guard_points_to_them(tmp_path, capsys):
    assert main(["render", "--width", "32", "-o", str(tmp_path / "x.png"), "--chunks", "16"]) == 1
    assert capsys.readouterr().err == "symcompile: error: --chunks: only with -o FILE.zarr (the chunked Zarr route)\n"
    assert main(["render", "--width", "100000", "-o", str(tmp_path / "x.png")]) == 1
    err = capsys.readouterr().err
    assert "symcompile.dask.render_array" in err and "-o big.zarr" in err and err.count("\n") == 1


# --- sweeps -----------------------------------------------------------------------------------------
def test_render_many_returns_the_renders_in_order(client):
    scenes = [Scene().replace(krA=k) for k in (0.9, 0.0, 0.45)] + [Scene.preset("mirror").replace(model="phong"),
                                                                   Scene(depth=2, selftest="hack")]
    frames = sd.render_many(scenes, 70, 50, client=client, spp=4, with_t=True)
    assert [f.scene for f in frames] == scenes and all(f.spp == 4 for f in frames)
    for frame, scene in zip(frames, scenes):
        local = render(scene, 70, 50, spp=4, with_t=True)
        for name in ("radiance", "pcode", "rcode", "t"):
            np.testing.assert_array_equal(getattr(frame, name), getattr(local, name))
    assert not np.array_equal(frames[0].radiance, frames[1].radiance)  # the frames differ: order is tested
    threaded = sd.render_many(scenes[:2], 70, 50)  # client=None: dask's current scheduler
    np.testing.assert_array_equal(threaded[1].radiance, render(scenes[1], 70, 50).radiance)
    assert sd.render_many([], 8, 8) == []
    with pytest.raises(TypeError, match=r"scenes\[1\]: must be a symcompile.Scene, got dict"):
        sd.render_many([Scene(), {"R": 1.0}], 8, 8)


def test_a_failing_task_ends_with_an_error_naming_the_parameter(client):
    bad_scene = dask.delayed(Scene)(R2=-1.0)  # made on a worker: the task fails there
    with pytest.raises(SceneError, match=r"^R2: must lie in \[0\.001, 1000\]") as err:
        within(NO_HANG_SECONDS, lambda: sd.render_many([Scene(), bad_scene, Scene()], 32, 32, client=client))
    assert err.value.parameter == "R2"
    not_a_scene = dask.delayed(dict)(R=1.0)
    with pytest.raises(TypeError, match=r"^scenes\[0\]: must be a symcompile.Scene, got dict"):
        within(NO_HANG_SECONDS, lambda: sd.render_many([not_a_scene], 32, 32, client=client))


def test_cli_sweep_writes_frames_an_index_and_a_gif(client, tmp_path, capsys):
    folder = tmp_path / "frames"
    gif = tmp_path / "sweep.gif"
    assert main(["sweep", "--preset", "mirror", "--set", "krf=0:1:5", "--set", "alpha=0.5:0.1:5", "--width", "40",
                 "--height", "30", "-o", str(folder), "--gif", str(gif), "--scheduler", client.scheduler.address]) == 0
    captured = capsys.readouterr()
    assert "5 frames of 40x30 (krf, alpha from 0, 0.5 to 1, 0.1)" in captured.out
    assert "100% Completed" in captured.err  # the progress bar, on stderr
    index = json.loads((folder / "sweep.json").read_text())
    assert index["frames"] == [f"frame_{n}.png" for n in range(5)]
    for n, (krf, alpha) in enumerate(zip(np.linspace(0, 1, 5), np.linspace(0.5, 0.1, 5))):
        scene = Scene.preset("mirror").replace(krf=krf, alpha=alpha)
        assert Scene.from_dict(index["scenes"][n]) == scene
        png = np.asarray(Image.open(folder / f"frame_{n}.png"))
        np.testing.assert_array_equal(png, to_rgb8(render(scene, 40, 30).radiance))
    assert sorted(p.name for p in folder.iterdir()) == [*index["frames"], "sweep.json"]  # no temporary files left
    with Image.open(gif) as im:
        assert im.n_frames == 5 and im.size == (40, 30)
    assert main(["sweep", "--set", "krA=0:1:3", "--width", "16", "-o", str(tmp_path / "threads")]) == 0  # threads
    assert len(list((tmp_path / "threads").glob("frame_*.png"))) == 3


@pytest.mark.parametrize("argv,message", [
    (["--set", "krf=0.5"], "--set: a sweep needs at least one NAME=START:STOP:COUNT"),
    (["--set", "krf=0:1:3", "--set", "alpha=0:1:4"], "--set: swept parameters must have the same COUNT"),
    (["--set", "R2=0.1:3:8"], "--set R2=0.1:3:8: frame 1 (R2=0.514286): Cb: spheres A and B must be disjoint"),
    (["--set", "krf=0:2:3"], "--set krf=0:2:3: frame 2 (krf=2): krf: must lie in [0, 1]"),
    (["--set", "krf=0:1:0"], "--set krf=0:1:0: COUNT must lie in [1, 100000]"),
    (["--set", "krf=0:1:-2"], "--set krf=0:1:-2: a sweep is NAME=START:STOP:COUNT"),
    (["--set", "krf=a:b:3"], "--set krf=a:b:3: a sweep is NAME=START:STOP:COUNT"),
    (["--set", "krf=0:1:2.5"], "--set krf=0:1:2.5: a sweep is NAME=START:STOP:COUNT"),
    (["--set", "krf=0:1:3", "--gif", "x.png"], "--gif: must name a .gif file"),
], ids=lambda v: " ".join(v) if isinstance(v, list) else "")
def test_cli_sweep_errors_are_one_line_before_any_frame(tmp_path, capsys, argv, message):
    folder = tmp_path / "f"
    argv = [a if a != "x.png" else str(tmp_path / "x.png") for a in argv]
    assert main(["sweep", "--width", "16", "-o", str(folder), *argv]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"symcompile: error: {message}") and err.count("\n") == 1
    assert not folder.exists()


# --- compile() on dask arrays -----------------------------------------------------------------------
x, y = sp.symbols("x y")
X = np.linspace(-1.0, 2.0, 41)[:, None]
Y = np.linspace(0.1, 3.0, 57)


def test_compiled_functions_take_dask_arrays(client):
    f = symcompile.compile([x, y], sp.sin(x) * y + sp.exp(-x * y) / (1 + y**2))
    dx, dy = da.from_array(X, chunks=(9, 1)), da.from_array(Y, chunks=16)
    expected = f(X, Y)
    lazy = f(dx, dy)
    assert isinstance(lazy, da.Array) and lazy.shape == (41, 57) and lazy.chunksize == (9, 16)
    np.testing.assert_array_equal(client.compute(lazy).result(), expected)
    np.testing.assert_array_equal(client.compute(f(dx, Y)).result(), expected)  # numpy beside dask: broadcast
    np.testing.assert_array_equal(client.compute(f(dx, 2.5)).result(), f(X, 2.5))  # a scalar
    np.testing.assert_array_equal(f(dx, dy, threads=2).compute(scheduler="threads"), expected)

    g = symcompile.compile([x, y], [x * y, x > y, sp.cos(x - y)])  # a list (a list back), with a truth value
    lazy_g = g(dx, dy)
    assert isinstance(lazy_g, list) and len(lazy_g) == 3 and lazy_g[1].dtype == bool
    for got, want in zip(client.gather(client.compute(list(lazy_g))), g(X, Y)):
        np.testing.assert_array_equal(got, want)

    m = symcompile.compile([x, y], sp.Matrix([[x, y * x, 1], [sp.sin(y), x - y, x**2]]), wrt=[x, y])
    values, jac = m(dx, dy)
    want_values, want_jac = m(X, Y)
    assert values.shape == (41, 57, 2, 3) and jac.shape == (41, 57, 2, 3, 2)
    got_values, got_jac = client.gather(client.compute([values, jac]))
    np.testing.assert_array_equal(got_values, want_values)
    np.testing.assert_array_equal(got_jac, want_jac)

    h = symcompile.compile([x, y], [x * y, sp.atan2(y, x)], wrt=[y])
    (v1, v2), (j1, j2) = h(dx, dy)
    (w1, w2), (k1, k2) = h(X, Y)
    for got, want in zip(client.gather(client.compute([v1, v2, j1, j2])), (w1, w2, k1, k2)):
        np.testing.assert_array_equal(got, want)


def test_compiled_functions_take_dask_arrays_of_unequal_chunks(client):
    """`f(da.from_array(v, chunks=6), w)` with w numpy, or dask arrays chunked 5 and 7, raised "Dimension
    '__loopdim0__' with different chunksize present" where dask's own `da.sin(a) * b` takes both (item 16)."""
    f = symcompile.compile([x, y], [x * y + x / (1 + y), sp.sqrt(x * x + y)])  # IEEE-exact operations only
    v, w = np.linspace(0.0, 1.0, 23), np.linspace(1.0, 2.0, 23)
    expected = f(v, w)
    for a, b in ((da.from_array(v, chunks=6), w), (da.from_array(v, chunks=5), da.from_array(w, chunks=7)),
                 (da.from_array(v[:, None] * w, chunks=(4, 9)), da.from_array(w, chunks=10))):
        got = client.gather(client.compute(list(f(a, b))))
        want = expected if np.ndim(a) == 1 else f(v[:, None] * w, w)
        for g, e in zip(got, want):
            np.testing.assert_array_equal(g, e)


def test_one_element_blocks_give_the_numpy_calls_bits(client):
    """With chunks of 1, 10 of 23 values differed by up to 2 ulp from the numpy call: a one-element block
    took the per-row code (libm) where the whole call's lanes take libmvec (item 16)."""
    f = symcompile.compile([x, y], [sp.sin(x) * y + sp.exp(-x * y), sp.Matrix([sp.cos(x), sp.atan(x * y)])], wrt=[x])
    v, w = np.linspace(0.0, 3.0, 23), np.linspace(1.0, 2.0, 23)
    rows = np.linspace(0.0, 1.0, 5)[:, None]
    for a, b, whole in ((da.from_array(v, chunks=1), w, (v, w)),
                        (da.from_array(v, chunks=1), da.from_array(w, chunks=1), (v, w)),
                        (da.from_array(rows, chunks=(2, 1)), da.from_array(w, chunks=1), (rows, w))):
        (values, jacs), (want_values, want_jacs) = f(a, b), f(*whole)
        got = client.gather(client.compute([*values, *jacs]))
        for g, e in zip(got, [*want_values, *want_jacs]):
            np.testing.assert_array_equal(g, e)


def test_compiled_functions_pickle_and_refuse_what_dask_cannot_do(client):
    f = symcompile.compile([x, y], sp.sqrt(x**2 + y**2) - sp.tanh(x))
    again = pickle.loads(pickle.dumps(f))
    np.testing.assert_array_equal(again(X, Y), f(X, Y))
    assert pickle.loads(pickle.dumps(f)) is again  # one function per process and signature: one way to pickle
    # the function itself to a worker; a Matrix one, as CompiledFunction.__repr__ (which distributed calls on
    # a submitted function) raises IndexError for the other kinds today (reported; function/compiled.py)
    m = symcompile.compile([x, y], sp.Matrix([[x * y], [sp.exp(x) - y]]), wrt=[x])
    for got, want in zip(client.submit(m, X, Y).result(), m(X, Y)):
        np.testing.assert_array_equal(got, want)
    dx = da.from_array(X, chunks=10)
    with pytest.raises(ValueError, match="^out: not supported with dask array arguments"):
        f(dx, Y, out=np.empty((41, 57)))
    with pytest.raises(ValueError, match=r"^arguments: shapes do not broadcast: x \(41, 1\), y \(5, 3\)"):
        f(dx, np.ones((5, 3)))
    with pytest.raises(ValueError, match="^arguments: complex values are not taken with dask arrays yet"):
        f(dx, da.from_array(np.ones(3, dtype=complex)))
    with pytest.raises(ValueError, match="^threads: must be a positive integer"):
        f(dx, Y, threads=0)


# --- faults -----------------------------------------------------------------------------------------
def _task_states(dask_scheduler, prefix):  # runs on the scheduler
    states = {}
    for key, ts in dask_scheduler.tasks.items():
        if str(key[0] if isinstance(key, tuple) else key).startswith(prefix):
            states[ts.state] = states.get(ts.state, 0) + 1
    return states


def test_a_worker_killed_mid_frame_and_the_frame_still_completes_identical(client):
    """SIGKILL one worker once some chunks are done: the scheduler reruns its tasks; the frame is the frame."""
    scene = Scene.preset("mirror")
    width = height = 640
    arr = sd.render_array(scene, width, height, chunks=80, spp=64)  # 64 chunks of ~30 ms each on a quiet core
    expected = render(scene, width, height, spp=64, threads=2)
    pids = client.run(os.getpid)
    future = client.compute(arr)
    victim = None
    deadline = time.monotonic() + NO_HANG_SECONDS
    while time.monotonic() < deadline:
        states = client.run_on_scheduler(_task_states, prefix=arr.name)
        processing = client.processing()
        done = states.get("memory", 0)
        busy = [w for w, keys in processing.items() if keys]
        if done >= 4 and busy:
            victim = busy[0]
            break
        time.sleep(0.02)
    assert victim is not None, "the frame finished before a worker could be killed mid-frame"
    assert 0 < done < arr.npartitions  # mid-frame: some chunks done, some not
    os.kill(pids[victim], signal.SIGKILL)
    result = future.result(timeout=NO_HANG_SECONDS)
    np.testing.assert_array_equal(result, expected.radiance)
    assert victim not in client.scheduler_info()["workers"]  # it really died; a fresh worker took its place
    client.wait_for_workers(2, timeout=60)


def test_without_the_dask_extra_the_cli_names_it(tmp_path):
    """In a Python where `distributed` cannot be imported, both routes end in one line naming the extra."""
    code = ("import sys; sys.modules['distributed'] = None; from symcompile.cli import main; "
            "sys.exit(main(sys.argv[1:]))")
    for argv, what in ((["render", "--width", "8", "-o", str(tmp_path / "x.zarr")], "-o: the chunked Zarr route"),
                       (["sweep", "--set", "krA=0:1:2", "-o", str(tmp_path / "f")], "sweep: the command")):
        done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True)
        assert done.returncode == 1
        assert done.stderr == (f"symcompile: error: {what} needs the [dask] extra (dask[array,distributed], zarr): "
                               "pip install -e '.[dask]' in the checkout\n")
