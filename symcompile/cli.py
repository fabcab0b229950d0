"""`symcompile …`: render, sweep, ledger, show, build, lab, serve and scene subcommands over the public API.

Every failure is one line on stderr, `symcompile: error: <parameter>: <rule>`,
and exit status 1 — argparse's usage errors included (its usage dump and exit
2 would break that promise of the README).  Outputs are checked before
anything is rendered: a typo in `-o` costs nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

import numpy as np

import symcompile
from symcompile import lab
from symcompile.images import image_format, save_image, write_bytes
from symcompile.jit.build import CompilerError
from symcompile.memory import check_render_memory, check_spp, render_bytes
from symcompile.result import check_size
from symcompile.scene import PRESETS, Scene, SceneError, write_atomic_with
from symcompile.variant import ASSEMBLIES, KERNEL_DEPTHS, Variant

SLOW_SECONDS = 1.0  # renders and image writes expected to take longer are announced on stderr, and timed
SYMBOLIC_SAMPLES_PER_SECOND = 2e7  # per thread, a low estimate (the kernel does 40–90 Mpix/s on 2 cores)
NUMERIC_SAMPLES_PER_SECOND = 5e5  # the numpy oracle, a low estimate (about 1 Mpix/s)
IMAGE_PIXELS_PER_SECOND = 4e6  # PNG encoding, a low estimate


class UsageError(Exception):
    """A command line argparse refuses; printed as one line like every other error."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        # argparse says "argument --model: invalid choice: …"; the parameter leads, as in every other error
        raise UsageError(message.removeprefix("argument "))


def _note(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def _ms(seconds: float) -> str:
    return f"{seconds * 1e3:.3g} ms" if seconds < 1 else f"{seconds * 1e3:.0f} ms"


# --- checks made before any work ----------------------------------------------------------------------
def _output_path(value: str, option: str) -> Path:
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


def _write(path: Path, option: str, write: Callable[[], None]) -> None:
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


def _check_cache() -> None:
    problem = cache_problem()
    if problem:
        raise ValueError(problem)


def _cache_error(err: OSError) -> str | None:
    """One line naming the cache, if an OS error happened inside it (a read-only cache that must build)."""
    from symcompile.jit.build import cache_dir

    cache = cache_dir().absolute()
    for name in (err.filename, err.filename2):
        if name and (cache == Path(name).absolute() or cache in Path(name).absolute().parents):
            label = "SYMCOMPILE_CACHE" if os.environ.get("SYMCOMPILE_CACHE") else "kernel cache"
            return f"{label}: cannot use {cache}: {err.strerror or err}"
    return None


# --- scene and size -----------------------------------------------------------------------------------
def _scene_options(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", choices=PRESETS, default=None, help="a SPEC §11 preset (default chapter4)")
    src.add_argument("--scene", metavar="FILE", help="a scene JSON file (see `symcompile scene`)")
    p.add_argument("--set", metavar="NAME=JSON", action="append", default=[],
                   help="override one scene parameter, e.g. --set krf=0.9 --set 'Cb=[1.7,0,0.8]'")
    p.add_argument("--model", choices=("blinn", "phong"))
    p.add_argument("--selftest", choices=("strict", "hack", "none"))
    p.add_argument("--depth", type=int, choices=(0, 1, 2))


def _size_options(p: argparse.ArgumentParser, width: int) -> None:
    p.add_argument("--width", type=int, default=width, help=f"default {width}")
    p.add_argument("--height", type=int, default=None, help="default: the width")
    p.add_argument("--spp", type=int, default=1, help="samples per pixel, a perfect square up to 1024 (default 1)")


def _scene(args: argparse.Namespace) -> Scene:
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


def _size(args: argparse.Namespace) -> tuple[int, int]:
    width, height = args.width, args.height if args.height is not None else args.width
    check_size(width, height)
    return width, height


def _threads(args: argparse.Namespace) -> int:
    from symcompile.runtime import available_cores

    if args.threads is not None and args.threads < 1:
        raise ValueError(f"--threads: must be a positive integer, got {args.threads}")
    return args.threads or available_cores()


def _expected_seconds(pipeline: str, width: int, height: int, spp: int, threads: int) -> float:
    samples = width * height * spp
    if pipeline == "numeric":
        return samples / NUMERIC_SAMPLES_PER_SECOND
    return samples / (SYMBOLIC_SAMPLES_PER_SECOND * threads)


def _render(args: argparse.Namespace, pipeline: str, scene: Scene, width: int, height: int,
            with_t: bool = False) -> symcompile.Render:
    """One render, announced and timed on stderr when it is expected to be slow."""
    threads = _threads(args)
    slow = _expected_seconds(pipeline, width, height, args.spp, threads) > SLOW_SECONDS
    if slow:
        _note(f"rendering {width}x{height} ({pipeline}, spp {args.spp}) …")
    start = time.perf_counter()
    if pipeline == "numeric":
        last = [start]

        def progress(done: int, total: int) -> None:
            now = time.perf_counter()
            if slow and now - last[0] > 2.0:
                _note(f"  {100 * done / total:.0f}% ({_ms(now - start)})")
                last[0] = now

        out = symcompile.render_numeric(scene, width, height, spp=args.spp, progress=progress)
    else:
        out = symcompile.render(scene, width, height, assembly=args.assembly, threads=threads,
                                spp=args.spp, with_t=with_t)
    wall = time.perf_counter() - start
    if slow or out.seconds > SLOW_SECONDS:
        _note(f"rendered {width}x{height} ({pipeline}) in {_ms(out.seconds)}")
    if pipeline == "symbolic" and wall - out.seconds > SLOW_SECONDS:  # the kernel is loaded, or compiled
        _note(f"kernel ready in {_ms(wall - out.seconds)} (from the cache, or compiled on first use)")
    return out


# --- commands -----------------------------------------------------------------------------------------
def _dask_commands(what: str):
    """The Dask routes (symcompile.dask.commands), or one error naming the extra they need."""
    try:
        from symcompile.dask import commands
    except ImportError:
        raise ValueError(f"{what} needs the [dask] extra (dask[array,distributed], zarr): "
                         "pip install 'symcompile[dask]'") from None
    return commands


def cmd_render(args: argparse.Namespace) -> int:
    scene = _scene(args)
    width, height = _size(args)
    if Path(args.output).suffix.lower() == ".zarr":  # the chunked route: never the whole frame in one process
        return _dask_commands("-o: the chunked Zarr route").render_zarr(args, scene, width, height)
    for option in ("chunks", "scheduler", "field"):
        if getattr(args, option) is not None:
            raise ValueError(f"--{option}: only with -o FILE.zarr (the chunked Zarr route)")
    if args.pipeline == "numeric" and args.assembly != "regularized":
        raise ValueError("--assembly: only the symbolic pipeline has the raw assembly (SPEC §8)")
    output = _output_path(args.output, "-o")
    fmt = image_format(output, "-o")
    save = None
    if args.save:
        save = _output_path(args.save, "--save")
        if save.suffix.lower() != ".npz":
            raise ValueError(f"--save: must name a .npz file, got {args.save}")
        if save.absolute() == output.absolute():
            raise ValueError("--save: must differ from -o")
    check_spp(args.spp)
    if args.pipeline == "symbolic":
        _check_cache()
    threads = _threads(args)
    check_render_memory(width, height, args.spp, pipeline=args.pipeline, with_t=save is not None, threads=threads,
                        extra=write_bytes(width, height, fmt))
    out = _render(args, args.pipeline, scene, width, height, with_t=save is not None)
    slow = width * height / IMAGE_PIXELS_PER_SECOND > SLOW_SECONDS
    if slow:
        _note(f"writing {output} …")
    start = time.perf_counter()
    _write(output, "-o", lambda: save_image(output, out.radiance, "-o"))
    if slow or time.perf_counter() - start > SLOW_SECONDS:
        _note(f"wrote {output} in {_ms(time.perf_counter() - start)}")
    if save is not None:
        arrays = {"radiance": out.radiance, "pcode": out.pcode, "rcode": out.rcode, "t": out.t}
        _write(save, "--save", lambda: write_atomic_with(save, lambda fh: np.savez(fh, **arrays)))
    nan = int(np.isnan(out.radiance).any(axis=-1).sum())
    saved = f" (arrays in {save})" if save is not None else ""
    note = f", {nan} NaN pixels painted magenta" if nan else ""
    print(f"{output}: {width}x{height} {args.pipeline} render in {_ms(out.seconds)}{saved}{note}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    return _dask_commands("sweep: the command").run_sweep(args)


def cmd_ledger(args: argparse.Namespace) -> int:
    scene = _scene(args)
    width, height = _size(args)
    check_spp(args.spp)
    _check_cache()
    threads = _threads(args)
    both_numeric = render_bytes(width, height, args.spp, pipeline="numeric")
    check_render_memory(width, height, args.spp, threads=threads, extra=both_numeric)
    sym = _render(args, "symbolic", scene, width, height)
    num = _render(args, "numeric", scene, width, height)
    led = symcompile.ledger(sym, num)
    spp = f" spp {args.spp}" if args.spp > 1 else ""
    print(f"scene: model={scene.model} selftest={scene.selftest} depth={scene.depth} "
          f"assembly={args.assembly} {width}x{height}{spp}")
    print(f"interior max |ΔI|: {led.interior_max:.3e}")
    print(f"branch flips:      {led.flips} of {led.pixels} pixels ({100 * led.flip_fraction:.3f}%)")
    print(f"symbolic {_ms(sym.seconds)}, numeric {_ms(num.seconds)}")
    return 0


def _variant(name: str) -> Variant:
    """`blinn_strict_d1_regularized` → Variant (the names of `kernels/*.c`)."""
    parts = name.split("_")
    rule = ("VARIANT: must be MODEL_SELFTEST_dDEPTH_ASSEMBLY, e.g. blinn_strict_d1_regularized "
            f"(model blinn|phong, selftest strict|hack|none, depth {'|'.join(map(str, KERNEL_DEPTHS))}, "
            f"assembly {'|'.join(ASSEMBLIES)}), got {name!r}")
    if len(parts) != 4 or not parts[2].startswith("d") or not parts[2][1:].isdigit():
        raise ValueError(rule)
    try:
        return Variant(parts[0], parts[1], int(parts[2][1:]), parts[3])
    except ValueError:
        raise ValueError(rule) from None


def cmd_show(args: argparse.Namespace) -> int:
    """The generated C, the optimised assignments or the op census of one variant (sympy, a second or two)."""
    variant = _variant(args.variant)
    from symcompile.derive.chambers import derive_kernel
    from symcompile.emit.kernel import optimise
    from symcompile.ir import LEVELS
    from symcompile.jit.scene import generate
    from symcompile.passes.cse import census

    parts = ("c", "assignments", "census") if args.what == "all" else (args.what,)
    sections = []
    if "c" in parts:
        sections.append(("generated C", generate(variant)))
    if "assignments" in parts or "census" in parts:
        derived = derive_kernel(variant)
        optimised = optimise(derived)
        if "assignments" in parts:
            width = max(len(str(a.lhs)) for a in optimised.assignments)
            lines = [f"{LEVELS[a.level]:7s} {'int' if a.is_bool else 'dbl'} {str(a.lhs):{width}s} = {a.rhs}"
                     for a in optimised.assignments]
            lines += [f"output {o.name} = {', '.join(map(str, o.values))}" for o in optimised.outputs]
            sections.append((f"assignments after the passes ({len(optimised.assignments)}; "
                             "loop level, C type, name = value)", "\n".join(lines)))
        if "census" in parts:
            rows = [("derived", census(derived)), ("after the passes", census(optimised))]
            text = "\n".join(f"{label:17s} {c.assignments:5d} assignments, tree {c.tree_ops} ops, "
                             f"DAG {c.dag_ops} ops ({c.compression:.3g}x)" for label, c in rows)
            sections.append(("census", text))
    for title, text in sections:
        if len(sections) > 1:
            print(f"// ===== {variant.name}: {title} =====")
        print(text)
    return 0


def cmd_build(args: argparse.Namespace) -> int:
    from symcompile.jit.prebuild import prebuild
    from symcompile.runtime import build_helpers

    _check_cache()
    seconds = prebuild(jobs=args.jobs, progress=print)
    start = time.perf_counter()
    build_helpers()
    seconds += time.perf_counter() - start
    print(f"built in {_ms(seconds)}")
    return 0


def cmd_scene(args: argparse.Namespace) -> int:
    scene = _scene(args)
    if args.output:
        path = _output_path(args.output, "-o")
        _write(path, "-o", lambda: scene.save(path))
        print(f"{args.output}: scene written")
    else:
        print(json.dumps(scene.to_dict(), indent=2))
    return 0


def cmd_lab(args: argparse.Namespace) -> int:
    import time

    lab.require()  # before anything runs: one error naming the [lab] extra
    _check_cache()
    names = list(lab.CHAPTER) if args.experiment == "all" else [args.experiment]
    out, results = Path(args.out) if args.out else lab.default_out(args.experiment), []
    if args.out:  # checked before anything runs: a folder (made if its parent exists), not a file, no typo'd tree
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out: {args.out} is not a folder")
        if not out.exists() and not out.parent.is_dir():
            raise ValueError(f"--out: folder {out.parent} does not exist (create it first)")
    if args.readme and not Path(args.readme).is_file():
        raise ValueError(f"--readme: {args.readme} is not an existing file (the README whose lab sections "
                         "are regenerated)")
    for k, name in enumerate(names, 1):
        if len(names) > 1:
            print(f"[{k}/{len(names)}] {name} …", file=sys.stderr, flush=True)
        start = time.perf_counter()
        result = lab.run(name, out, args.size)
        results.append(result)
        print(result.text())
        print(f"({name}: {time.perf_counter() - start:.1f} s; {out / (name + '.json')})\n", flush=True)
    if args.readme:
        sections = lab.update_readme(Path(args.readme), results, out)
        print(f"{args.readme}: regenerated {', '.join(sections) or 'nothing'}")
    return 0


def cmd_fit(args: argparse.Namespace) -> int:
    """Fit scene parameters to a target image; progress per iteration on stderr; fitted scene and figure."""
    from symcompile.gradients.fit import fit, load_target
    from symcompile.gradients.names import expand

    start = _scene(args)
    names = [name.strip() for name in args.free.split(",")]
    if "" in names:
        raise ValueError(f"--free: an empty name in {args.free!r} (names are separated by single commas)")
    free = expand(names, "--free")
    output = _output_path(args.output, "-o")
    if output.suffix.lower() != ".json":
        raise ValueError(f"-o: the fitted scene is a .json file, got {args.output}")
    figure = _output_path(args.figure or str(output.with_suffix(".png")), "--figure")
    if figure.suffix.lower() != ".png":
        raise ValueError(f"--figure: must name a .png file, got {figure}")
    check_spp(args.spp)
    if args.max_iterations < 1:
        raise ValueError(f"--max-iterations: must be a positive integer, got {args.max_iterations}")
    lab.require()  # the figure needs matplotlib: refused before anything is fitted
    _check_cache()
    target = load_target(args.target)
    clip = Path(args.target).suffix.lower() != ".npy"  # an image file holds the clipped, displayed image
    height, width = target.shape[:2]
    threads = _threads(args)
    check_render_memory(width, height, args.spp, threads=threads, extra=width * height * 3 * 8 * (len(free) + 2))
    began = time.perf_counter()

    def progress(iteration: int, loss: float, scene: Scene) -> None:
        _note(f"iteration {iteration}: loss {loss:.6g} ({_ms(time.perf_counter() - began)})")

    _note(f"fitting {', '.join(free)} to {args.target} ({width}x{height}, spp {args.spp}"
          f"{', radiance clipped to [0, 1]' if clip else ''}) …")
    result = fit(target, start, free, args.spp, boundary=not args.no_boundary, max_iterations=args.max_iterations,
                 threads=threads, callback=progress, clip=clip)
    _write(output, "-o", lambda: result.scene.save(output))
    from symcompile.lab.fit import fit_figure

    _write(figure, "--figure", lambda: fit_figure(figure, target, start, result, args.spp, clip))
    print(f"{output}: fitted scene ({result.iterations} iterations, loss {result.loss[0]:.3g} -> "
          f"{result.loss[-1]:.3g}, {_ms(result.seconds)}; {result.message}); figure {figure}")
    for name in free:
        print(f"  {name} = {result.values[name]!r}")
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port: must lie in [1, 65535], got {args.port}")
    from symcompile.serve.app import serve

    _check_cache()
    serve(args.host, args.port)
    return 0


def _dask_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scheduler", metavar="threads|local:N|tcp://HOST:PORT",
                   help="where the tasks run: dask's threads here (default), a LocalCluster of N processes, "
                        "or a running dask scheduler")


def parser() -> argparse.ArgumentParser:
    top = _Parser(prog="symcompile", description=symcompile.__doc__.splitlines()[0])
    top.add_argument("--version", action="version", version=f"symcompile {symcompile.__version__}")
    sub = top.add_subparsers(dest="command", required=True)
    p = sub.add_parser("render", help="render a scene to an image (PNG, JPEG, TIFF, BMP, WebP, PPM), "
                                      "or chunked to a Zarr store")
    _scene_options(p)
    _size_options(p, 512)
    p.add_argument("-o", "--output", required=True,
                   help="image file to write; its suffix picks the format (.zarr: chunked, on Dask)")
    p.add_argument("--save", metavar="FILE.npz", help="also write radiance, pcode, rcode and t (np.savez)")
    p.add_argument("--pipeline", choices=("symbolic", "numeric"), default="symbolic")
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    p.add_argument("--threads", type=int, default=None,
                   help="default: all cores (with -o *.zarr: kernel threads per task, default 1)")
    _dask_options(p)
    p.add_argument("--chunks", metavar="N|ROWS,COLS", help="with -o *.zarr: chunk size (default 2048)")
    p.add_argument("--field", choices=("rgb8", "radiance", "image", "pcode", "rcode"),
                   help="with -o *.zarr: what the store holds (default rgb8: the image's 8-bit RGB)")
    p.set_defaults(run=cmd_render)
    p = sub.add_parser("sweep", help="render a parameter sweep (one task per frame, on Dask) into a folder of PNGs")
    _scene_options(p)
    _size_options(p, 512)
    p.add_argument("-o", "--output", required=True, metavar="FOLDER", help="folder for frame_N.png and sweep.json")
    p.add_argument("--gif", metavar="FILE.gif", help="also assemble the frames into an animated GIF")
    p.add_argument("--fps", type=float, default=20.0, help="the GIF's frames per second (default 20)")
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    p.add_argument("--threads", type=int, default=None, help="kernel threads per task (default 1)")
    _dask_options(p)
    p.set_defaults(run=cmd_sweep)
    p = sub.add_parser("ledger", help="render both pipelines and print SPEC §9's two numbers")
    _scene_options(p)
    _size_options(p, 256)
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    p.add_argument("--threads", type=int, default=None)
    p.set_defaults(run=cmd_ledger)
    p = sub.add_parser("show", help="print a variant's generated C, its assignments after the passes, its census")
    p.add_argument("variant", metavar="VARIANT", help="e.g. blinn_strict_d1_regularized (the names in kernels/)")
    p.add_argument("--what", choices=("all", "c", "assignments", "census"), default="all")
    p.set_defaults(run=cmd_show)
    p = sub.add_parser("build", help="compile every kernel variant into the cache")
    p.add_argument("--jobs", type=int, default=2)
    p.set_defaults(run=cmd_build)
    p = sub.add_parser("lab", help="run one of the chapter's experiments (or all)")
    p.add_argument("experiment", choices=[*lab.EXPERIMENTS, "all"])
    p.add_argument("--out", default=None,
                   help="folder for JSON and figures (default lab-results/; docs/gallery/ for gallery)")
    p.add_argument("--size", type=int, default=None, help="image size (default: each experiment's own)")
    p.add_argument("--readme", metavar="README", help="also regenerate the README sections these experiments own")
    p.set_defaults(run=cmd_lab)
    p = sub.add_parser("serve", help="the live simulator as a local web page")
    p.add_argument("--port", type=int, default=8765)
    p.add_argument("--host", default="127.0.0.1", help="default 127.0.0.1 (this machine only)")
    p.set_defaults(run=cmd_serve)
    p = sub.add_parser("fit", help="fit scene parameters to a target image (Gauss-Newton, compiled Jacobian)")
    p.add_argument("--target", required=True, metavar="FILE",
                   help="the image to match: .npy radiance (H, W, 3), or an image file (PNG, …) of the clipped image")
    p.add_argument("--free", required=True, metavar="NAMES",
                   help="comma-separated parameters to fit, e.g. matA,Cb (vector names expand; see the README)")
    _scene_options(p)
    p.add_argument("--spp", type=int, default=1, help="samples per pixel of the model renders (default 1)")
    p.add_argument("--max-iterations", type=int, default=50)
    p.add_argument("--no-boundary", action="store_true", help="leave the boundary term out of the Jacobian")
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("-o", "--output", required=True, help="the fitted scene, a .json file")
    p.add_argument("--figure", default=None, help="target/start/fitted/difference and loss figure "
                   "(default: -o with .png)")
    p.set_defaults(run=cmd_fit)
    p = sub.add_parser("scene", help="print or write a scene as JSON")
    _scene_options(p)
    p.add_argument("-o", "--output", help="JSON file to write (default: print)")
    p.set_defaults(run=cmd_scene)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = parser().parse_args(argv)
        return args.run(args)
    except UsageError as err:
        message = str(err)
    except OSError as err:
        message = _cache_error(err) or str(err)
    except (ValueError, CompilerError) as err:
        message = str(err)
    except MemoryError as err:
        message = f"out of memory: {err}"
    except KeyboardInterrupt:
        print("symcompile: interrupted", file=sys.stderr)
        return 130
    print(f"symcompile: error: {message}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
