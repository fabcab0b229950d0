"""The CLI's Dask routes: `symcompile render -o big.zarr` (a frame streamed to Zarr) and `symcompile sweep`.

`cli/parser.py` parses the options and hands over here; every check is
made before a task runs, and every failure is a ValueError naming the option.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import time
from pathlib import Path
from typing import Any

import numpy as np

import symcompile
from symcompile.cli import common
from symcompile.dask.frames import FIELDS, check_chunks, chunk_bytes, render_array
from symcompile.dask.schedulers import compute, parse_scheduler, scheduler
from symcompile.dask.stores import check_zarr_target, write_zarr
from symcompile.images import TO_RGB8_BAND_BYTES, image_bytes, write_bytes
from symcompile.memory import USABLE_FRACTION, available_bytes, check_spp, human, render_bytes
from symcompile.rendering import render
from symcompile.runtime import available_cores
from symcompile.scene import Scene, SceneError, write_atomic, write_atomic_with

MAX_FRAMES = 100_000
GIF_BYTES_PER_PIXEL = 4  # per frame: Pillow's palette image (1) and the RGB frame it is made from (3), all held
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_RANGE = re.compile(rf"^({_NUMBER}):({_NUMBER}):(\d+)$")


def parse_chunks(text: str | None) -> tuple[int, int]:
    """--chunks N or ROWS,COLS."""
    if text is None:
        return 2048, 2048
    parts = text.split(",")
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = []
    if len(values) not in (1, 2):
        raise ValueError(f"--chunks: must be N or ROWS,COLS (positive integers), got {text!r}")
    try:
        return check_chunks(values[0] if len(values) == 1 else tuple(values))
    except ValueError:
        raise ValueError(f"--chunks: must be N or ROWS,COLS (positive integers), got {text!r}") from None


def _task_threads(args: argparse.Namespace) -> int:
    if args.threads is not None and args.threads < 1:
        raise ValueError(f"--threads: must be a positive integer, got {args.threads}")
    return args.threads or 1


def _in_flight(kind: str, value: Any) -> int | None:
    """Tasks that run at once in this machine's memory (None: on a remote cluster's own workers)."""
    return available_cores() if kind == "threads" else value if kind == "local" else None


def _check_concurrent_memory(option: str, each: int, tasks: int | None, what: str) -> None:
    have = available_bytes()
    if tasks is None or have is None:
        return
    if tasks * each > USABLE_FRACTION * have[0]:
        raise ValueError(f"{option}: {tasks} {what} at once need {human(tasks * each)}, but {human(have[0])} is "
                         f"available ({have[1]}): choose a smaller size or fewer workers")


def _killed(err: Exception) -> ValueError:
    return ValueError(f"--scheduler: a task's workers kept dying ({err}); each worker needs the memory of its "
                      "tasks (choose smaller --chunks, or give the workers more memory)")


def render_zarr(args: argparse.Namespace, scene: Scene, width: int, height: int) -> int:
    """`symcompile render -o big.zarr`: the frame chunk by chunk into a Zarr store, never whole in a process."""
    from distributed.scheduler import KilledWorker

    if args.pipeline != "symbolic":
        raise ValueError("--pipeline: the chunked Zarr route renders the compiled (symbolic) pipeline only")
    if args.save:
        raise ValueError("--save: not with -o *.zarr (the Zarr store holds the field asked for; see --field)")
    field = args.field or "rgb8"
    rows, cols = parse_chunks(args.chunks)
    rows, cols = min(rows, height), min(cols, width)
    kind, value = parse_scheduler(args.scheduler or "threads")
    target = check_zarr_target(args.output, "-o")
    check_spp(args.spp)
    common.check_cache()
    threads = _task_threads(args)
    _check_concurrent_memory("--chunks", chunk_bytes(rows, cols, args.spp, field, threads), _in_flight(kind, value),
                             f"{rows}x{cols} chunks")
    array = render_array(scene, width, height, chunks=(rows, cols), field=field, spp=args.spp,
                         assembly=args.assembly, threads=threads)
    attrs = {"symcompile": symcompile.__version__, "field": field, "width": width, "height": height,
             "spp": args.spp, "assembly": args.assembly, "scene": scene.to_dict()}
    chunks = math.ceil(height / rows) * math.ceil(width / cols)
    tasks = _in_flight(kind, value) or 1
    slow = common.expected_seconds("symbolic", width, height, args.spp, tasks) > common.SLOW_SECONDS
    if slow:
        common.note(f"rendering {width}x{height} (spp {args.spp}) in {_count(chunks, 'chunk')} of {rows}x{cols} "
                  f"to {target} on {args.scheduler or 'threads'} …")
    start = time.perf_counter()
    try:
        with scheduler(args.scheduler or "threads") as client:
            write_zarr(array, target, attrs=attrs, client=client, progress=slow, parameter="-o")
    except KilledWorker as err:
        raise _killed(err) from None
    print(f"{target}: {width}x{height} {field} ({FIELDS[field][1].__name__}) Zarr array, {_count(chunks, 'chunk')} of "
          f"{rows}x{cols}, in {common.ms(time.perf_counter() - start)}")
    return 0


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


# --- sweeps -------------------------------------------------------------------------------------------
def split_sets(items: list[str]) -> tuple[list[str], dict[str, np.ndarray], list[str]]:
    """--set items into fixed overrides, swept parameters (NAME=START:STOP:COUNT → linspace) and their items."""
    fixed, swept, spelled = [], {}, []
    for item in items:
        name, sep, value = item.partition("=")
        match = _RANGE.match(value.strip()) if sep else None
        if match is None and sep and value.count(":") == 2:
            raise ValueError(f"--set {item}: a sweep is NAME=START:STOP:COUNT, START and STOP numbers and COUNT "
                             f"a whole number ≥ 1, e.g. --set krf=0:1:64")
        if match is None:
            fixed.append(item)
            continue
        count = int(match.group(3))
        if not 1 <= count <= MAX_FRAMES:
            raise ValueError(f"--set {item}: COUNT must lie in [1, {MAX_FRAMES}], got {count}")
        if name in swept:
            raise ValueError(f"--set {item}: {name} is swept twice")
        swept[name] = np.linspace(float(match.group(1)), float(match.group(2)), count)
        spelled.append(item)
    if not swept:
        raise ValueError("--set: a sweep needs at least one NAME=START:STOP:COUNT, e.g. --set krf=0:1:64")
    counts = {len(v) for v in swept.values()}
    if len(counts) > 1:
        raise ValueError(f"--set: swept parameters must have the same COUNT (they vary together), got "
                         f"{', '.join(spelled)}")
    return fixed, swept, spelled


def sweep_scenes(base: Scene, swept: dict[str, np.ndarray], spelled: list[str]) -> list[Scene]:
    """Every frame's scene, validated here: a bad one names the --set item, the frame and the rule."""
    scenes = []
    for n in range(len(next(iter(swept.values())))):
        values = {name: float(v[n]) for name, v in swept.items()}
        try:
            scenes.append(base.replace(**values))
        except SceneError as err:
            item = next(s for s in spelled if s.startswith(f"{err.parameter}=")) if any(
                s.startswith(f"{err.parameter}=") for s in spelled) else ", ".join(spelled)
            shown = ", ".join(f"{k}={v:g}" for k, v in values.items())
            raise ValueError(f"--set {item}: frame {n} ({shown}): {err}") from None
    return scenes


def render_sweep_frame(scene: Scene, width: int, height: int, spp: int, assembly: str, threads: int,
                       path: str) -> tuple[str, int, float]:
    """One task of a sweep: render, encode as PNG, write atomically; (file, NaN pixels, seconds)."""
    out = render(scene, width, height, assembly=assembly, threads=threads, spp=spp)
    write_atomic(path, image_bytes(out.radiance, "PNG"))
    return path, int(np.isnan(out.radiance).any(axis=-1).sum()), out.seconds


def _sweep_folder(value: str) -> Path:
    folder = Path(value)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"-o: {value} is not a folder (a sweep writes one PNG per frame into a folder)")
    parent = folder.absolute().parent
    if not folder.exists() and not parent.is_dir():
        raise ValueError(f"-o: folder {parent} does not exist (create it first)")
    return folder


def write_gif(path: Path, frames: list[str], fps: float) -> None:
    from PIL import Image

    images = []
    for frame in frames:
        with Image.open(frame) as im:
            images.append(im.convert("RGB").quantize(256))
    duration = round(1000 / fps)
    write_atomic_with(path, lambda fh: images[0].save(fh, format="GIF", save_all=True, append_images=images[1:],
                                                      duration=duration, loop=0))


def run_sweep(args: argparse.Namespace) -> int:
    """`symcompile sweep`: one task per frame on the scheduler, PNGs written as the frames finish."""
    from dask import delayed
    from distributed.scheduler import KilledWorker

    fixed, swept, spelled = split_sets(args.set)
    args.set = fixed
    scenes = sweep_scenes(common.scene_of(args), swept, spelled)
    width, height = common.size_of(args)
    check_spp(args.spp)
    kind, value = parse_scheduler(args.scheduler or "threads")
    folder = _sweep_folder(args.output)
    gif = None
    if args.gif:
        gif = common.output_path(args.gif, "--gif")
        if gif.suffix.lower() != ".gif":
            raise ValueError(f"--gif: must name a .gif file, got {args.gif}")
        if not 0 < args.fps <= 100:
            raise ValueError(f"--fps: must lie in (0, 100], got {args.fps}")
        _check_concurrent_memory("--gif", len(scenes) * width * height * GIF_BYTES_PER_PIXEL, 1,
                                 f"GIF of {len(scenes)} frames of {width}x{height}")
    common.check_cache()
    threads = _task_threads(args)
    # a sweep's task holds its whole frame: the render's buffers, to_rgb8's result and bands, the PNG's
    frame = render_bytes(width, height, args.spp, threads=threads) + width * height * 3 + TO_RGB8_BAND_BYTES
    _check_concurrent_memory("--width", frame + write_bytes(width, height, "PNG"), _in_flight(kind, value), "frames")
    folder.mkdir(exist_ok=True)
    digits = len(str(len(scenes) - 1))
    paths = [str(folder / f"frame_{n:0{digits}d}.png") for n in range(len(scenes))]
    task = delayed(render_sweep_frame, pure=True)
    tasks = [task(scene, width, height, args.spp, args.assembly, threads, path,
                  dask_key_name=f"symcompile-sweep-frame-{n}") for n, (scene, path) in enumerate(zip(scenes, paths))]
    names = ", ".join(swept)
    common.note(f"sweeping {names} over {len(scenes)} frames of {width}x{height} on {args.scheduler or 'threads'} …")
    start = time.perf_counter()
    try:
        with scheduler(args.scheduler or "threads") as client:
            results = compute(tasks, client, progress=True)
    except KilledWorker as err:
        raise _killed(err) from None
    wall = time.perf_counter() - start
    index = {"symcompile": symcompile.__version__, "width": width, "height": height, "spp": args.spp,
             "assembly": args.assembly, "swept": {k: v.tolist() for k, v in swept.items()},
             "frames": [Path(p).name for p in paths], "scenes": [s.to_dict() for s in scenes]}
    common.write(folder / "sweep.json", "-o", lambda: write_atomic(folder / "sweep.json",
                                                                 (json.dumps(index, indent=1) + "\n").encode()))
    nan = sum(r[1] for r in results)
    note = f", {nan} NaN pixels painted magenta" if nan else ""
    first = ", ".join(f"{v[0]:g}" for v in swept.values())
    last = ", ".join(f"{v[-1]:g}" for v in swept.values())
    print(f"{folder}: {len(scenes)} frames of {width}x{height} ({names} from {first} to {last}) in {common.ms(wall)}, "
          f"{common.ms(float(np.median([r[2] for r in results])))} per frame's kernel{note}")
    if gif is not None:
        common.write(gif, "--gif", lambda: write_gif(gif, paths, args.fps))
        print(f"{gif}: {len(scenes)} frames at {args.fps:g} fps")
    return 0
