"""What every command shares: one-line errors, checks made before any work, the scene and size options,
and a render announced and timed when it will be slow."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

import symcompile
from symcompile.result import check_size
from symcompile.scene import PRESETS, Scene, SceneError

SLOW_SECONDS = 1.0  # renders and image writes expected to take longer are announced on stderr, and timed
SYMBOLIC_SAMPLES_PER_SECOND = 2e7  # per thread, a low estimate (the kernel does 40–90 Mpix/s on 2 cores)
NUMERIC_SAMPLES_PER_SECOND = 5e5  # the numpy oracle, a low estimate (about 1 Mpix/s)
IMAGE_PIXELS_PER_SECOND = 4e6  # PNG encoding, a low estimate


class UsageError(Exception):
    """A command line argparse refuses; printed as one line like every other error."""


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        # argparse says "argument --model: invalid choice: …"; the parameter leads, as in every other error
        raise UsageError(message.removeprefix("argument "))


def note(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def ms(seconds: float) -> str:
    return f"{seconds * 1e3:.3g} ms" if seconds < 1 else f"{seconds * 1e3:.0f} ms"


# --- checks made before any work ----------------------------------------------------------------------
def output_path(value: str, option: str) -> Path:
    """A file we can create: not a folder, in an existing writable folder (missing folders are refused)."""
    if not value:
        raise ValueError(f"{option}: must name a file, got an empty name")
    path = Path(value)
    if path.is_dir():
        raise ValueError(f"{option}: {value} is a folder; name a file to write")
    if path.exists() and not path.is_file():
        raise ValueError(f"{option}: {value} is not a regular file")
    folder = path.parent
    if not folder.exists():
        raise ValueError(f"{option}: folder {folder} does not exist (create it first)")
    if not folder.is_dir():
        raise ValueError(f"{option}: {folder} is not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option}: folder {folder} is not writable")
    return path


def write(path: Path, option: str, write: Callable[[], None]) -> None:
    """Run a writer, naming the option in any OS error (disk full, permissions)."""
    try:
        write()
    except OSError as err:
        raise ValueError(f"{option}: cannot write {path}: {err.strerror or err}") from None


def cache_problem() -> str | None:
    """Why the kernel cache cannot be used, or None; a read-only cache may still serve built kernels."""
    from symcompile.jit.build import cache_dir

    name = "SYMCOMPILE_CACHE" if os.environ.get("SYMCOMPILE_CACHE") else "kernel cache"
    path = cache_dir()
    if path.exists():
        return None if path.is_dir() else f"{name}: {path} is not a folder"
    parent = path.parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        return f"{name}: cannot create {path}: {parent} is not a folder"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"{name}: cannot create {path}: {parent} is not writable"
    return None


def check_cache() -> None:
    problem = cache_problem()
    if problem:
        raise ValueError(problem)


def cache_error(err: OSError) -> str | None:
    """One line naming the cache, if an OS error happened inside it (a read-only cache that must build)."""
    from symcompile.jit.build import cache_dir

    cache = cache_dir().absolute()
    for name in (err.filename, err.filename2):
        if name and (cache == Path(name).absolute() or cache in Path(name).absolute().parents):
            label = "SYMCOMPILE_CACHE" if os.environ.get("SYMCOMPILE_CACHE") else "kernel cache"
            return f"{label}: cannot use {cache}: {err.strerror or err}"
    return None


# --- scene and size -----------------------------------------------------------------------------------
def scene_options(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", choices=PRESETS, default=None, help="a docs/scene.md §11 preset (default chapter4)")
    src.add_argument("--scene", metavar="FILE", help="a scene JSON file (see `symcompile scene`)")
    p.add_argument("--set", metavar="NAME=JSON", action="append", default=[],
                   help="override one scene parameter, e.g. --set krf=0.9 --set 'Cb=[1.7,0,0.8]'")
    p.add_argument("--model", choices=("blinn", "phong"))
    p.add_argument("--selftest", choices=("strict", "hack", "none"))
    p.add_argument("--depth", type=int, choices=(0, 1, 2),
                   help="mirror bounces (a depth-3 kernel exists only for the mirror flip, docs/scene.md §10)")


def filter_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--filter", choices=("none", "box"), default="none",
                   help="the floor checker: none, the point sample (default), or box, its average over each "
                        "sample's footprint (docs/scene.md §13)")


def filter_of(args: argparse.Namespace) -> str | None:
    value = getattr(args, "filter", "none")
    return None if value == "none" else value


def size_options(p: argparse.ArgumentParser, width: int) -> None:
    p.add_argument("--width", type=int, default=width, help=f"default {width}")
    p.add_argument("--height", type=int, default=None, help="default: the width")
    p.add_argument("--spp", type=int, default=1, help="samples per pixel, a perfect square up to 1024 (default 1)")


def scene_of(args: argparse.Namespace) -> Scene:
    if args.scene:
        try:
            scene = Scene.load(args.scene)
        except SceneError as err:
            if err.parameter == "scene":  # the file itself: missing, a folder, binary, not JSON
                raise ValueError(f"--scene: {err.rule}") from None
            raise
    else:
        scene = Scene.preset(args.preset or "chapter4")
    changes = {}
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set: expected NAME=VALUE, got {item!r}")
        if name in changes:
            raise ValueError(f"--set: {name} is set twice; give each parameter once")
        try:
            changes[name] = json.loads(value)
        except (ValueError, RecursionError):
            changes[name] = value  # a bare word, e.g. --set model=phong
    for name in ("model", "selftest", "depth"):
        if getattr(args, name) is not None:
            if name in changes:
                raise ValueError(f"--set {name}=… and --{name} both set {name}; give one of them")
            changes[name] = getattr(args, name)
    return scene.replace(**changes) if changes else scene


def size_of(args: argparse.Namespace) -> tuple[int, int]:
    width, height = args.width, args.height if args.height is not None else args.width
    check_size(width, height)
    return width, height


def threads_of(args: argparse.Namespace) -> int:
    from symcompile.runtime import available_cores

    if args.threads is not None and args.threads < 1:
        raise ValueError(f"--threads: must be a positive integer, got {args.threads}")
    return args.threads or available_cores()


def expected_seconds(pipeline: str, width: int, height: int, spp: int, threads: int) -> float:
    samples = width * height * spp
    if pipeline == "numeric":
        return samples / NUMERIC_SAMPLES_PER_SECOND
    return samples / (SYMBOLIC_SAMPLES_PER_SECOND * threads)


def render_timed(args: argparse.Namespace, pipeline: str, scene: Scene, width: int, height: int,
            with_t: bool = False) -> symcompile.Render:
    """One render, announced and timed on stderr when it is expected to be slow."""
    threads = threads_of(args)
    slow = expected_seconds(pipeline, width, height, args.spp, threads) > SLOW_SECONDS
    if slow:
        note(f"rendering {width}x{height} ({pipeline}, spp {args.spp}) …")
    start = time.perf_counter()
    if pipeline == "numeric":
        last = [start]

        def progress(done: int, total: int) -> None:
            now = time.perf_counter()
            if slow and now - last[0] > 2.0:
                note(f"  {100 * done / total:.0f}% ({ms(now - start)})")
                last[0] = now

        out = symcompile.render_numeric(scene, width, height, spp=args.spp, progress=progress,
                                        filter=filter_of(args))
    else:
        out = symcompile.render(scene, width, height, assembly=args.assembly, threads=threads,
                                spp=args.spp, with_t=with_t, filter=filter_of(args))
    wall = time.perf_counter() - start
    if slow or out.seconds > SLOW_SECONDS:
        note(f"rendered {width}x{height} ({pipeline}) in {ms(out.seconds)}")
    if pipeline == "symbolic" and wall - out.seconds > SLOW_SECONDS:  # the kernel is loaded, or compiled
        note(f"kernel ready in {ms(wall - out.seconds)} (from the cache, or compiled on first use)")
    return out


def dask_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scheduler", metavar="threads|local:N|tcp://HOST:PORT",
                   help="where the tasks run: dask's threads here (default), a LocalCluster of N processes, "
                        "or a running dask scheduler")


