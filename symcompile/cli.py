"""`symcompile …`: render, ledger, build and scene subcommands over the public API."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

import numpy as np

import symcompile
from symcompile import lab
from symcompile.images import png_bytes
from symcompile.jit.build import CompilerError
from symcompile.scene import PRESETS, Scene, write_atomic
from symcompile.variant import ASSEMBLIES


def _scene_options(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group()
    src.add_argument("--preset", choices=PRESETS, default=None, help="a SPEC §11 preset (default chapter4)")
    src.add_argument("--scene", metavar="FILE", help="a scene JSON file (see `symcompile scene`)")
    p.add_argument("--set", metavar="NAME=JSON", action="append", default=[],
                   help="override one scene parameter, e.g. --set krf=0.9 --set 'Cb=[1.7,0,0.8]'")
    p.add_argument("--model", choices=("blinn", "phong"))
    p.add_argument("--selftest", choices=("strict", "hack", "none"))
    p.add_argument("--depth", type=int, choices=(0, 1, 2))
    p.add_argument("--width", type=int, default=512)
    p.add_argument("--height", type=int, default=None, help="default: the width")


def _scene(args: argparse.Namespace) -> Scene:
    scene = Scene.load(args.scene) if args.scene else Scene.preset(args.preset or "chapter4")
    changes = {}
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep:
            raise ValueError(f"--set: expected NAME=VALUE, got {item!r}")
        try:
            changes[name] = json.loads(value)
        except json.JSONDecodeError:
            changes[name] = value  # a bare word, e.g. --set model=phong
    for name in ("model", "selftest", "depth"):
        if getattr(args, name) is not None:
            changes[name] = getattr(args, name)
    return scene.replace(**changes) if changes else scene


def _size(args: argparse.Namespace) -> tuple[int, int]:
    return args.width, args.height if args.height is not None else args.width


def cmd_render(args: argparse.Namespace) -> int:
    scene = _scene(args)
    width, height = _size(args)
    if args.pipeline == "numeric":
        if args.assembly != "regularized":
            raise ValueError("--assembly: only the symbolic pipeline has the raw assembly (SPEC §8)")
        out = symcompile.render_numeric(scene, width, height)
    else:
        out = symcompile.render(scene, width, height, assembly=args.assembly, threads=args.threads)
    write_atomic(args.output, png_bytes(out.image))
    nan = int(np.isnan(out.radiance).any(axis=-1).sum())
    note = f", {nan} NaN pixels painted magenta" if nan else ""
    print(f"{args.output}: {width}x{height} {args.pipeline} render in {out.seconds:.3f} s{note}")
    return 0


def cmd_ledger(args: argparse.Namespace) -> int:
    scene = _scene(args)
    width, height = _size(args)
    sym = symcompile.render(scene, width, height, assembly=args.assembly, threads=args.threads)
    num = symcompile.render_numeric(scene, width, height)
    led = symcompile.ledger(sym, num)
    print(f"scene: model={scene.model} selftest={scene.selftest} depth={scene.depth} "
          f"assembly={args.assembly} {width}x{height}")
    print(f"interior max |ΔI|: {led.interior_max:.3e}")
    print(f"branch flips:      {led.flips} of {led.pixels} pixels ({100 * led.flip_fraction:.3f}%)")
    print(f"symbolic {sym.seconds:.4f} s, numeric {num.seconds:.4f} s")
    return 0


def cmd_build(args: argparse.Namespace) -> int:
    from symcompile.jit.prebuild import prebuild

    seconds = prebuild(jobs=args.jobs, progress=print)
    print(f"built in {seconds:.1f} s")
    return 0


def cmd_scene(args: argparse.Namespace) -> int:
    scene = _scene(args)
    if args.output:
        scene.save(args.output)
        print(f"{args.output}: scene written")
    else:
        print(json.dumps(scene.to_dict(), indent=2))
    return 0


def cmd_lab(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    lab.require()  # before anything runs: one error naming the [lab] extra
    names = list(lab.CHAPTER) if args.experiment == "all" else [args.experiment]
    out, results = Path(args.out) if args.out else lab.default_out(args.experiment), []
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


def cmd_serve(args: argparse.Namespace) -> int:
    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port: must lie in [1, 65535], got {args.port}")
    from symcompile.serve.app import serve

    serve(args.host, args.port)
    return 0


def parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(prog="symcompile", description=symcompile.__doc__.splitlines()[0])
    sub = top.add_subparsers(dest="command", required=True)
    p = sub.add_parser("render", help="render a scene to a PNG")
    _scene_options(p)
    p.add_argument("-o", "--output", required=True, help="PNG file to write")
    p.add_argument("--pipeline", choices=("symbolic", "numeric"), default="symbolic")
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    p.add_argument("--threads", type=int, default=None, help="default: all cores")
    p.set_defaults(run=cmd_render)
    p = sub.add_parser("ledger", help="render both pipelines and print SPEC §9's two numbers")
    _scene_options(p)
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    p.add_argument("--threads", type=int, default=None)
    p.set_defaults(run=cmd_ledger, width=256)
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
    p = sub.add_parser("scene", help="print or write a scene as JSON")
    _scene_options(p)
    p.add_argument("-o", "--output", help="JSON file to write (default: print)")
    p.set_defaults(run=cmd_scene)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, OSError, CompilerError) as err:
        print(f"symcompile: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
