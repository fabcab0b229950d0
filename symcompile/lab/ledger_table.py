"""The two-number ledger for every variant on `chapter4` and `mirror`, and the lab page's "as run" block.

The block is the output of the very commands the page names (`symcompile ledger`, with and without
`--selftest hack`), run as `python -m symcompile …` in a child process and captured, so the page cannot
drift from what they print.  (A child process, not the CLI's `main` in this one: the CLI imports the
lab, and the lab must not import the CLI back.)
"""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path

from symcompile import Scene, ledger, render, render_numeric
from symcompile.lab import figures
from symcompile.lab.common import PageContext, Result

DEFAULT_SIZE = 256
PAGE_COMMANDS = (["ledger"], ["ledger", "--selftest", "hack"])
PAGE_BLOCK = "ledger-default"


def _child_environment() -> dict[str, str]:
    """This environment, with this package's checkout first on PYTHONPATH when it runs from one (not
    installed), so that the child runs this very package."""
    env = dict(os.environ)
    root = Path(__file__).resolve().parents[2]
    if (root / "pyproject.toml").is_file():
        env["PYTHONPATH"] = os.pathsep.join([str(root), *filter(None, [env.get("PYTHONPATH")])])
    return env


def symcompile_stdout(argv: list[str]) -> str:
    """What `symcompile ARGV` prints on stdout, run as `python -m symcompile ARGV`; a non-zero exit raises
    with the command's stderr."""
    done = subprocess.run([sys.executable, "-m", "symcompile", *argv], capture_output=True, text=True,
                          env=_child_environment())
    if done.returncode != 0:
        raise RuntimeError(f"`symcompile {' '.join(argv)}` exited {done.returncode}: {done.stderr.strip()}")
    return done.stdout.rstrip("\n")


def as_run(commands: tuple[list[str], ...] = PAGE_COMMANDS) -> str:
    """The stdout of each `symcompile` command, one block after another; a failing command raises."""
    return "\n\n".join(symcompile_stdout(argv) for argv in commands)


def page_block(context: PageContext) -> str:
    commands = " and ".join(f"`symcompile {' '.join(argv)}`" for argv in PAGE_COMMANDS)
    return (f"{commands}, as run ({context.machine}; the two numbers of docs/scene.md §9 between compiled "
            f"kernel and oracle at 256²):\n\n```\n{as_run()}\n```")


def _figure(out: Path, size: int, numbers: dict) -> str:
    fig, axes = figures.figure(
        f"The ledger, every variant ({size}²)",
        "Top: interior max |ΔI| between compiled kernel and oracle over the pixels whose chambers agree "
        "(exact zeros drawn at 1e-17). Bottom: branch flips, pixels whose primary or reflected chamber "
        "differs. Bars are coloured by self-test.", 2, 1, panel=(11.0, 2.6))
    names = list(numbers)
    colour = {"strict": "tab:green", "hack": "tab:orange", "none": "tab:red"}
    colours = [colour[name.split("/")[2]] for name in names]
    figures.bars(axes[0, 0], names, [max(numbers[k]["interior_max"], 1e-17) for k in names],
                 "interior max |ΔI|", "|ΔI|", colours=colours, bottom=1e-17)
    figures.bars(axes[1, 0], names, [numbers[k]["flips"] for k in names], "branch flips", "pixels",
                 log=False, colours=colours)
    from matplotlib.patches import Patch

    axes[0, 0].legend(handles=[Patch(color=c, label=f"selftest {s}") for s, c in colour.items()], fontsize=7,
                      loc="upper left", title="colour", title_fontsize=7)
    return figures.save(fig, out / "ledger.png")


def run(out: Path, size: int = DEFAULT_SIZE) -> Result:
    figures.require()
    rows, numbers = [], {}
    for preset, model, selftest, depth in itertools.product(
            ("chapter4", "mirror"), ("blinn", "phong"), ("strict", "hack", "none"), (0, 1, 2)):
        scene = Scene.preset(preset).replace(model=model, selftest=selftest, depth=depth)
        led = ledger(render(scene, size, size), render_numeric(scene, size, size))
        key = f"{preset}/{model}/{selftest}/d{depth}"
        numbers[key] = {"interior_max": led.interior_max, "flips": led.flips}
        rows.append([preset, model, selftest, depth, led.interior_max, led.flips])
    worst = max(v["interior_max"] for k, v in numbers.items() if "/none/" not in k)
    findings = [f"Over strict and hack, the worst interior max |ΔI| at {size}² is {worst:.2e}; "
                "selftest none shows its acne as flips (and, at depth 2, in the unrecorded second level)."]
    headers = ["scene", "model", "selftest", "depth", "interior max ΔI", "flips"]
    return Result("ledger", f"The ledger, every variant ({size}²)", headers, rows, numbers,
                  [_figure(out, size, numbers)], findings, blocks={PAGE_BLOCK: page_block})
