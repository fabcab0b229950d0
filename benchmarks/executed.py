"""What the kernel really executes per pixel, and how many instructions it retires per cycle.

    python benchmarks/executed.py [--size 256] [--variant blinn_strict_d1_regularized]

`benchmarks/limit.py` costs the IR's arithmetic; this counts the machine
instructions of the compiled kernel as they run on the default scene, spills,
broadcasts, branches and all.  Valgrind's callgrind (Debian: `apt install
valgrind`) counts every instruction of `symc_run` during one render on one
thread; objdump's disassembly of the same library names them.  Beside the
counts: the same render's time (one thread, median of 7, without valgrind)
and the clock measured by benchmarks/machine.py give instructions per cycle.
A kernel bound by its FP pipes or its decoder retires several instructions a
cycle; one that waits on its dependency chains retires few.
"""

from __future__ import annotations

import argparse
import collections
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.machine import measure_machine  # noqa: E402
from symcompile import Scene  # noqa: E402
from symcompile.runtime import render_values  # noqa: E402
from symcompile.variant import all_variants  # noqa: E402

CLASSES = (  # (label, pattern on the mnemonic), first match wins
    ("vector mul", r"^vmul[ps]d$"), ("vector add/sub", r"^v(add|sub)[ps]d$"),
    ("vector div", r"^vdiv[ps]d$"), ("vector sqrt", r"^vsqrt[ps]d$"),
    ("vector compare", r"^v(p?cmp|ptest|u?comi)"), ("vector logic", r"^v(p?and|p?andn|p?or|p?xor)"),
    ("vector select/shuffle/convert", r"^v(blend|pblend|perm|shuf|unpck|insert|extract|pextr|pinsr|cvt|movq)"),
    ("vector broadcast", r"^v(p?broadcast)"), ("vector move", r"^vmov"),
    ("branch", r"^j"), ("call", r"^call"),
)

_PROGRAM = """
import sys
from symcompile import Scene
from symcompile.variant import all_variants
v = next(v for v in all_variants() if v.name == sys.argv[1])
scene, n = Scene(model=v.model, selftest=v.selftest, depth=v.depth), int(sys.argv[2])
from symcompile.runtime.frame import render_values
render_values(v, scene.kernel_values(), 8, 8, 1)
render_values(v, scene.kernel_values(), n, n, 1)
"""


def executed(variant: str, size: int) -> tuple[collections.Counter, Path]:
    """Instructions of symc_run executed by one render, by (mnemonic, operand kind)."""
    if not shutil.which("valgrind"):
        raise SystemExit("executed.py: needs valgrind (Debian: apt install valgrind)")
    with tempfile.TemporaryDirectory(prefix="symc-executed-") as tmp:
        out = Path(tmp) / "callgrind.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", "--dump-instr=yes",
                        "--toggle-collect=symc_run", sys.executable, "-c", _PROGRAM, variant, str(size)],
                       check=True, capture_output=True, text=True)
        counts, library = _parse(out.read_text())
    disassembly = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(library)], check=True,
                                 capture_output=True, text=True).stdout
    names = {}
    for line in disassembly.split("\n"):
        m = re.match(r"\s+([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if m:
            names[int(m.group(1), 16)] = (m.group(2), m.group(3))
    mix: collections.Counter = collections.Counter()
    for address, count in counts.items():
        op, args = names.get(address, ("?", ""))
        where = " [stack]" if "(%rbp)" in args or "(%rsp)" in args else " [memory]" if "(" in args else ""
        mix[op, where] += count
    return mix, library


def _parse(text: str) -> tuple[dict[int, int], Path]:
    """callgrind's per-instruction counts of symc_run (positions: instr line; relative addresses).

    Names are compressed: "ob=(48) /path" the first time, "ob=(48)" after, and a function's first
    mention may be as a callee ("cfn=(7) symc_run", then "fn=(7)").
    """
    counts: dict[int, int] = {}
    names: dict[str, str] = {}
    library, inside, address, current_object, call_cost = None, False, 0, "", False

    tables = {"ob": "ob", "cob": "ob", "fn": "fn", "cfn": "fn"}  # files: fl, fi, fe, cfi share a third

    def name(line: str) -> str:
        kind, _, rest = line.partition("=")
        number, _, text = rest.partition(")")
        key = (tables.get(kind, "fl"), number)
        if text.strip():
            names[key] = text.strip()
        return names.get(key, "")

    for line in text.split("\n"):
        if line.startswith("ob="):
            current_object, inside = name(line), False
            continue
        if line.startswith("fn="):
            inside = name(line) == "symc_run" and "_symc_" in current_object
            if inside:
                library = Path(current_object)
            continue
        if line.startswith(("cob=", "cfi=", "cfn=", "fl=", "fi=", "fe=")):
            name(line)  # registers the compressed name; calls' lines are not this function's
            continue
        if line.startswith("calls="):
            call_cost = True  # the next line is the callee's inclusive cost, not an instruction of ours
            continue
        if not inside or not line or not (line[0] in "+-*" or line.startswith("0x")):
            continue
        parts = line.split()
        first = parts[0]
        if first.startswith("0x"):
            address = int(first, 16)
        elif first[0] in "+-":
            address += int(first)
        if call_cost:
            call_cost = False
            continue
        if len(parts) >= 3:
            counts[address] = counts.get(address, 0) + int(parts[2])
    if library is None:
        raise RuntimeError("callgrind recorded no symc_run")
    return counts, library


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--variant", default="blinn_strict_d1_regularized")
    args = parser.parse_args()
    variant = next((v for v in all_variants() if v.name == args.variant), None)
    if variant is None:
        parser.error(f"--variant: one of {', '.join(v.name for v in all_variants())}")
    scene, n = Scene(model=variant.model, selftest=variant.selftest, depth=variant.depth), args.size
    mix, library = executed(args.variant, n)
    pixels = 8 * 8 + n * n  # the program renders 8×8 first (the library loads outside the count)
    values = scene.kernel_values()
    render_values(variant, values, n, n, 1)
    seconds = statistics.median(render_values(variant, values, n, n, 1).seconds for _ in range(7))
    clock = measure_machine().clock_ghz * 1e9
    total = sum(mix.values())
    by_class: collections.Counter = collections.Counter()
    for (op, where), count in mix.items():
        label = next((name for name, pattern in CLASSES if re.search(pattern, op)), "integer/other")
        by_class[label + (where if where == " [stack]" else "")] += count
    cycles = seconds * clock / (n * n)
    print(f"{args.variant}, default scene, {n}², one thread; {library.name}")
    print(f"executed: {total / pixels:.1f} instructions per pixel; measured {cycles:.1f} cycles per pixel "
          f"({seconds * 1e3:.2f} ms at {clock / 1e9:.2f} GHz): {total / pixels / cycles:.2f} instructions per cycle")
    for label, count in by_class.most_common():
        print(f"  {count / pixels:7.2f}  {label}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
