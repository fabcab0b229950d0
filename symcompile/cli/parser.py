"""The command line's grammar: every subcommand, its options and their help."""

from __future__ import annotations

import argparse

import symcompile
from symcompile import lab
from symcompile.cli import commands
from symcompile.cli.common import Parser, dask_options, filter_option, scene_options, size_options
from symcompile.variant import ASSEMBLIES


def parser() -> argparse.ArgumentParser:
    top = Parser(prog="symcompile", description=symcompile.__doc__.splitlines()[0])
    top.add_argument("--version", action="version", version=f"symcompile {symcompile.__version__}")
    sub = top.add_subparsers(dest="command", required=True)
    p = sub.add_parser("render", help="render a scene to an image (PNG, JPEG, TIFF, BMP, WebP, PPM), "
                                      "or chunked to a Zarr store")
    scene_options(p)
    size_options(p, 512)
    p.add_argument("-o", "--output", required=True,
                   help="image file to write; its suffix picks the format (.zarr: chunked, on Dask)")
    p.add_argument("--save", metavar="FILE.npz", help="also write radiance, pcode, rcode and t (np.savez)")
    p.add_argument("--pipeline", choices=("symbolic", "numeric"), default="symbolic")
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    filter_option(p)
    p.add_argument("--threads", type=int, default=None,
                   help="default: all cores (with -o *.zarr: kernel threads per task, default 1)")
    dask_options(p)
    p.add_argument("--chunks", metavar="N|ROWS,COLS", help="with -o *.zarr: chunk size (default 2048)")
    p.add_argument("--field", choices=("rgb8", "radiance", "image", "pcode", "rcode"),
                   help="with -o *.zarr: what the store holds (default rgb8: the image's 8-bit RGB)")
    p.set_defaults(run=commands.cmd_render)
    p = sub.add_parser("sweep", help="render a parameter sweep (one task per frame, on Dask) into a folder of PNGs")
    scene_options(p)
    size_options(p, 512)
    p.add_argument("-o", "--output", required=True, metavar="FOLDER", help="folder for frame_N.png and sweep.json")
    p.add_argument("--gif", metavar="FILE.gif", help="also assemble the frames into an animated GIF")
    p.add_argument("--fps", type=float, default=20.0, help="the GIF's frames per second (default 20)")
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    p.add_argument("--threads", type=int, default=None, help="kernel threads per task (default 1)")
    dask_options(p)
    p.set_defaults(run=commands.cmd_sweep)
    p = sub.add_parser("ledger", help="render both pipelines and print docs/scene.md §9's two numbers")
    scene_options(p)
    size_options(p, 256)
    p.add_argument("--assembly", choices=ASSEMBLIES, default="regularized")
    filter_option(p)
    p.add_argument("--threads", type=int, default=None)
    p.set_defaults(run=commands.cmd_ledger)
    p = sub.add_parser("show", help="print a variant's generated C, its assignments after the passes, its census")
    p.add_argument("variant", metavar="VARIANT", help="e.g. blinn_strict_d1_regularized (the names in kernels/)")
    p.add_argument("--what", choices=("all", "c", "assignments", "census"), default="all")
    p.set_defaults(run=commands.cmd_show)
    p = sub.add_parser("build", help="compile every kernel variant into the cache")
    p.add_argument("--jobs", type=int, default=2)
    p.set_defaults(run=commands.cmd_build)
    p = sub.add_parser("lab", help="run one of the chapter's experiments (or all)")
    p.add_argument("experiment", choices=[*lab.EXPERIMENTS, "all"])
    p.add_argument("--out", default=None,
                   help="folder for JSON and figures (default lab-results/; docs/gallery/ for gallery, "
                        "docs/gradients/ for gradients and fit)")
    p.add_argument("--size", type=int, default=None, help="image size (default: each experiment's own)")
    p.add_argument("--page", metavar="FILE.md", help="also regenerate the sections of this page (docs/lab.md) "
                                                      "that these experiments own")
    p.set_defaults(run=commands.cmd_lab)
    p = sub.add_parser("serve", help="the live simulator as a local web page")
    p.add_argument("--port", type=int, default=8765)
    p.add_argument("--host", default="127.0.0.1", help="default 127.0.0.1 (this machine only)")
    p.set_defaults(run=commands.cmd_serve)
    p = sub.add_parser("fit", help="fit scene parameters to a target image (scipy's least_squares, method trf, "
                                   "with the compiled Jacobian)")
    p.add_argument("--target", required=True, metavar="FILE",
                   help="the image to match: .npy radiance (H, W, 3), .npz from `render --save`, or an image "
                        "file (PNG, …) of the clipped image")
    p.add_argument("--free", required=True, metavar="NAMES",
                   help="comma-separated parameters to fit, e.g. matA,Cb (vector names expand; see docs/gradients.md)")
    scene_options(p)
    p.add_argument("--spp", type=int, default=1, help="samples per pixel of the model renders (default 1)")
    p.add_argument("--max-iterations", type=int, default=50)
    p.add_argument("--no-boundary", action="store_true", help="leave the boundary term out of the Jacobian")
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("-o", "--output", required=True, help="the fitted scene, a .json file")
    p.add_argument("--figure", default=None, help="target/start/fitted/difference and loss figure "
                   "(default: -o with .png)")
    p.set_defaults(run=commands.cmd_fit)
    p = sub.add_parser("scene", help="print or write a scene as JSON")
    scene_options(p)
    p.add_argument("-o", "--output", help="JSON file to write (default: print)")
    p.set_defaults(run=commands.cmd_scene)
    return top


