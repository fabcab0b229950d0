"""The single-process commands: render, ledger, show, build, scene, lab, fit, serve (sweep and -o *.zarr
hand over to `dask_commands.py`)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import symcompile
from symcompile import lab
from symcompile.cli import common
from symcompile.cli.common import (
    check_cache,
    filter_of,
    ms,
    note,
    output_path,
    render_timed,
    scene_of,
    size_of,
    threads_of,
    write,
)
from symcompile.images import image_format, save_image, write_bytes
from symcompile.memory import check_render_memory, check_spp, render_bytes
from symcompile.scene import Scene, write_atomic_with
from symcompile.variant import ASSEMBLIES, KERNEL_DEPTHS, Variant


def _dask_commands(what: str):
    """The Dask routes (`dask_commands.py`), or one error naming the extra they need."""
    try:
        from symcompile.cli import dask_commands as commands
    except ImportError:
        raise ValueError(f"{what} needs the [dask] extra (dask[array,distributed], zarr): "
                         "pip install -e '.[dask]' in the checkout") from None
    return commands


def cmd_render(args: argparse.Namespace) -> int:
    scene = scene_of(args)
    width, height = size_of(args)
    _check_filter(args)
    if Path(args.output).suffix.lower() == ".zarr":  # the chunked route: never the whole frame in one process
        return _dask_commands("-o: the chunked Zarr route").render_zarr(args, scene, width, height)
    for option in ("chunks", "scheduler", "field"):
        if getattr(args, option) is not None:
            raise ValueError(f"--{option}: only with -o FILE.zarr (the chunked Zarr route)")
    if args.pipeline == "numeric" and args.assembly != "regularized":
        raise ValueError("--assembly: only the symbolic pipeline has the raw assembly (docs/scene.md §8)")
    output = output_path(args.output, "-o")
    fmt = image_format(output, "-o")
    save = None
    if args.save:
        save = output_path(args.save, "--save")
        if save.suffix.lower() != ".npz":
            raise ValueError(f"--save: must name a .npz file, got {args.save}")
        if save.absolute() == output.absolute():
            raise ValueError("--save: must differ from -o")
    check_spp(args.spp)
    if args.pipeline == "symbolic":
        check_cache()
    threads = threads_of(args)
    check_render_memory(width, height, args.spp, pipeline=args.pipeline, with_t=save is not None, threads=threads,
                        extra=write_bytes(width, height, fmt), extra_for=f"writing the {fmt} image")
    out = render_timed(args, args.pipeline, scene, width, height, with_t=save is not None)
    slow = width * height / common.IMAGE_PIXELS_PER_SECOND > common.SLOW_SECONDS
    if slow:
        note(f"writing {output} …")
    start = time.perf_counter()
    write(output, "-o", lambda: save_image(output, out.radiance, "-o"))
    if slow or time.perf_counter() - start > common.SLOW_SECONDS:
        note(f"wrote {output} in {ms(time.perf_counter() - start)}")
    if save is not None:
        arrays = {"radiance": out.radiance, "pcode": out.pcode, "rcode": out.rcode, "t": out.t}
        write(save, "--save", lambda: write_atomic_with(save, lambda fh: np.savez(fh, **arrays)))
    nan = int(np.isnan(out.radiance).any(axis=-1).sum())
    saved = f" (arrays in {save})" if save is not None else ""
    painted = f", {nan} NaN pixels painted magenta" if nan else ""
    print(f"{output}: {width}x{height} {args.pipeline} render in {ms(out.seconds)}{saved}{painted}")
    return 0


def _check_filter(args: argparse.Namespace) -> None:
    if filter_of(args) is not None and args.assembly != "regularized":
        raise ValueError(f"--filter: {args.filter} needs --assembly regularized (the raw assembly exists to show "
                         "docs/scene.md §8's NaNs)")
    if filter_of(args) is not None and Path(getattr(args, "output", "")).suffix.lower() == ".zarr":
        raise ValueError(f"--filter: {args.filter} is for a render in this process, not yet the chunked "
                         "Zarr route (-o *.zarr)")


def cmd_sweep(args: argparse.Namespace) -> int:
    return _dask_commands("sweep: the command").run_sweep(args)


def cmd_ledger(args: argparse.Namespace) -> int:
    _check_filter(args)
    scene = scene_of(args)
    width, height = size_of(args)
    check_spp(args.spp)
    check_cache()
    threads = threads_of(args)
    both_numeric = render_bytes(width, height, args.spp, pipeline="numeric")
    check_render_memory(width, height, args.spp, threads=threads, extra=both_numeric,
                        extra_for="the numeric render beside it")
    sym = render_timed(args, "symbolic", scene, width, height)
    num = render_timed(args, "numeric", scene, width, height)
    led = symcompile.ledger(sym, num)
    spp = f" spp {args.spp}" if args.spp > 1 else ""
    box = f" filter={led.filter}" if led.filter else ""
    print(f"scene: model={scene.model} selftest={scene.selftest} depth={scene.depth} "
          f"assembly={args.assembly}{box} {width}x{height}{spp}")
    why = _why_nan({"symbolic": sym, "numeric": num}, led, args.assembly)
    print(f"interior max |ΔI|: {led.interior_max:.3e}{why}")
    print(f"branch flips:      {led.flips} of {led.pixels} pixels ({100 * led.flip_fraction:.3f}%; a flip is a "
          "pixel whose primary or reflected chamber differs between the pipelines, docs/scene.md §9)")
    print(f"symbolic {ms(sym.seconds)}, numeric {ms(num.seconds)}")
    return 0


def _why_nan(renders: dict[str, symcompile.Render], led: symcompile.Ledger, assembly: str) -> str:
    """Why the interior maximum is NaN, when it is: how many agreeing pixels hold a NaN, and where from."""
    if not np.isnan(led.interior_max):
        return ""
    agree = ~led.flip_mask
    counts = ", ".join(f"{int((np.isnan(r.radiance).any(axis=-1) & agree).sum())} in the {name} render"
                       for name, r in renders.items())
    rule = ("; the raw assembly multiplies a NaN by 0 where the regularized one selects, docs/scene.md §8"
            if assembly == "raw" else "")
    return f" (NaN radiance in pixels whose chambers agree: {counts}{rule})"


def _variant(name: str) -> Variant:
    """`blinn_strict_d1_regularized` → Variant (the names of `kernels/*.c`)."""
    parts = name.split("_")
    rule = ("VARIANT: must be MODEL_SELFTEST_dDEPTH_ASSEMBLY[_box], e.g. blinn_strict_d1_regularized "
            f"(model blinn|phong, selftest strict|hack|none, depth {'|'.join(map(str, KERNEL_DEPTHS))}: 3 is "
            "only the mirror flip's kernel, docs/scene.md §10, and no scene's depth, "
            f"assembly {'|'.join(ASSEMBLIES)}; _box: the box filter, regularized only), got {name!r}")
    if len(parts) not in (4, 5) or not parts[2].startswith("d") or not parts[2][1:].isdigit() \
            or parts[4:] not in ([], ["box"]):
        raise ValueError(rule)
    try:
        return Variant(parts[0], parts[1], int(parts[2][1:]), parts[3], (parts[4:] or [None])[0])
    except ValueError:
        raise ValueError(rule) from None


def cmd_show(args: argparse.Namespace) -> int:
    """The generated C, the optimised assignments or the op census of one variant (sympy, a second or two)."""
    variant = _variant(args.variant)
    from symcompile.derive.chambers import derive_kernel
    from symcompile.emit.scene_kernel import optimise
    from symcompile.ir import LEVELS
    from symcompile.jit.scene_kernels import generate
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

    check_cache()
    seconds = prebuild(jobs=args.jobs, progress=print)
    start = time.perf_counter()
    build_helpers()
    seconds += time.perf_counter() - start
    print(f"built in {ms(seconds)}")
    return 0


def cmd_scene(args: argparse.Namespace) -> int:
    scene = scene_of(args)
    if args.output:
        path = output_path(args.output, "-o")
        write(path, "-o", lambda: scene.save(path))
        print(f"{args.output}: scene written")
    else:
        print(json.dumps(scene.to_dict(), indent=2))
    return 0


def cmd_lab(args: argparse.Namespace) -> int:
    import time

    lab.require()  # before anything runs: one error naming the [lab] extra
    check_cache()
    names = list(lab.CHAPTER) if args.experiment == "all" else [args.experiment]
    out, results = Path(args.out) if args.out else lab.default_out(args.experiment), []
    if args.out:  # checked before anything runs: a folder (made if its parent exists), not a file, no typo'd tree
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out: {args.out} is not a folder")
        if not out.exists() and not out.parent.is_dir():
            raise ValueError(f"--out: folder {out.parent} does not exist (create it first)")
    if args.page and not Path(args.page).is_file():
        raise ValueError(f"--page: {args.page} is not an existing file (the page whose generated sections "
                         "are regenerated, e.g. docs/lab.md)")
    for k, name in enumerate(names, 1):
        if len(names) > 1:
            print(f"[{k}/{len(names)}] {name} …", file=sys.stderr, flush=True)
        start = time.perf_counter()
        result = lab.run(name, out, args.size)
        results.append(result)
        print(result.text())
        print(f"({name}: {time.perf_counter() - start:.1f} s; {out / (name + '.json')})\n", flush=True)
    if args.page:
        sections = lab.update_page(Path(args.page), results, out)
        print(f"{args.page}: regenerated {', '.join(sections) or 'nothing'}")
    return 0


def cmd_fit(args: argparse.Namespace) -> int:
    """Fit scene parameters to a target image; progress per iteration on stderr; fitted scene and figure."""
    from symcompile.gradients.fit import fit, load_target
    from symcompile.gradients.names import expand

    start = scene_of(args)
    names = [name.strip() for name in args.free.split(",")]
    if "" in names:
        raise ValueError(f"--free: an empty name in {args.free!r} (names are separated by single commas)")
    free = expand(names, "--free")
    output = output_path(args.output, "-o")
    if output.suffix.lower() != ".json":
        raise ValueError(f"-o: the fitted scene is a .json file, got {args.output}")
    figure = output_path(args.figure or str(output.with_suffix(".png")), "--figure")
    if figure.suffix.lower() != ".png":
        raise ValueError(f"--figure: must name a .png file, got {figure}")
    check_spp(args.spp)
    if args.max_iterations < 1:
        raise ValueError(f"--max-iterations: must be a positive integer, got {args.max_iterations}")
    lab.require()  # the figure needs matplotlib: refused before anything is fitted
    check_cache()
    target = load_target(args.target)
    # an image file holds the clipped, displayed image; .npy and .npz (render --save) the radiance
    clip = Path(args.target).suffix.lower() not in (".npy", ".npz")
    height, width = target.shape[:2]
    threads = threads_of(args)
    check_render_memory(width, height, args.spp, threads=threads, extra=width * height * 3 * 8 * (len(free) + 2),
                        extra_for="the target, the residual and the Jacobian")
    began = time.perf_counter()

    def progress(iteration: int, loss: float, scene: Scene) -> None:
        # one clock for the lines and the summary: from here, scipy's import and the kernels' loading included
        note(f"iteration {iteration}: loss {loss:.6g} (at {ms(time.perf_counter() - began)})")

    note(f"fitting {', '.join(free)} to {args.target} ({width}x{height}, spp {args.spp}"
          f"{', radiance clipped to [0, 1]' if clip else ''}) …")
    result = fit(target, start, free, args.spp, boundary=not args.no_boundary, max_iterations=args.max_iterations,
                 threads=threads, callback=progress, clip=clip)
    write(output, "-o", lambda: result.scene.save(output))
    from symcompile.lab.inverse_rendering import fit_figure

    total = time.perf_counter() - began
    write(figure, "--figure", lambda: fit_figure(figure, target, start, result, args.spp, clip))
    print(f"{output}: fitted scene ({result.iterations} iterations, loss {result.loss[0]:.3g} -> "
          f"{result.loss[-1]:.3g}, {ms(total)} in all: the iterations {ms(result.seconds)}, set-up "
          f"{ms(total - result.seconds)}; {result.message}); figure {figure}")
    for name in free:
        print(f"  {name} = {result.values[name]!r}")
    return 0


def cmd_serve(args: argparse.Namespace) -> int:
    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port: must lie in [1, 65535], got {args.port}")
    from symcompile.serve.app import serve

    check_cache()
    serve(args.host, args.port)
    return 0


