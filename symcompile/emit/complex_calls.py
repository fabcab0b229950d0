"""C helpers for the complex ufunc loops (`complexparts.ComplexCall`): pack the parts, call, unpack a part.

A loop of numpy's or scipy.special's takes interleaved complex128 (`D`, 16 bytes
a value) and float64 (`d`) arrays; the helper for one part of one output puts
its arguments' parts into such arrays — one element (`symc_cx_…`) or a block's
SYMC_W lanes (`vcx_…`, one call for the block) — calls the loop through the
pointer the kernel is given when it is loaded (the same table and setter as
scipy's real loops: emit/printer.py, jit/scipy_loops.py) and returns the part.
The real and the imaginary part are two calls of the loop (the IR holds one
value per assignment): a complex transcendental costs twice its loop.
"""

from __future__ import annotations

from symcompile.complexparts import PARTS, Loop, call_name
from symcompile.mathfunctions import ALWAYS_COMPLEX, COMPLEX, COMPLEX_POWER, COMPLEX_SQRT


def all_loops() -> list[Loop]:
    """Every complex loop a kernel may call, in a fixed order (helpers are emitted in it)."""
    seen: dict[Loop, None] = {}
    for loop in (*COMPLEX.values(), COMPLEX_POWER, COMPLEX_SQRT, *(loop for loop, _ in ALWAYS_COMPLEX.values())):
        seen.setdefault(loop, None)
    return list(seen)


def base(loop: Loop) -> str:
    module, ufunc, types, _ = loop
    tag = "np" if module == "numpy" else "sp"
    return f"symc_cx_{tag}_{ufunc.lstrip('_')}"


def loop_name(loop: Loop) -> str:
    return base(loop) + "_loop"


def helper_name(loop: Loop, part: int, vector: bool = False) -> str:
    return ("v" if vector else "symc_") + call_name(loop, part)  # cx_<tag>_<ufunc>_<output>_<re|im>


def _body(loop: Loop, part: int, lanes: str) -> str:
    module, ufunc, types, output = loop
    ins, outs = types.split("->")
    one = lanes == "1"
    lines, pointers, steps, k = [], [], [], 0
    for n, t in enumerate(ins):
        if t == "D":
            if one:
                lines.append(f"double z{n}[2] = {{a{k}, a{k + 1}}};")
            else:
                lines.append(f"double z{n}[2 * SYMC_W];")
                lines.append(f"for (int l = 0; l < SYMC_W; ++l) {{ z{n}[2 * l] = a{k}[l]; "
                             f"z{n}[2 * l + 1] = a{k + 1}[l]; }}")
            pointers.append(f"(char *)z{n}")
            steps.append("16")
            k += 2
        elif t == "l":  # an int64 (a branch index): numpy's cast of the double, as scipy's np.asarray(k, long)
            if one:
                lines.append(f"int64_t i{n} = symc_sp_long(a{k});")
                pointers.append(f"(char *)&i{n}")
            else:
                lines.append(f"int64_t i{n}[SYMC_W];")
                lines.append(f"for (int l = 0; l < SYMC_W; ++l) i{n}[l] = symc_sp_long(a{k}[l]);")
                pointers.append(f"(char *)i{n}")
            steps.append("8")
            k += 1
        else:
            pointers.append(f"(char *)&a{k}")
            steps.append("8")
            k += 1
    size = "2" if one else "2 * SYMC_W"
    for m in range(len(outs)):
        lines.append(f"double r{m}[{size}];")
        pointers.append(f"(char *)r{m}")
        steps.append("16")
    lines += [f"char *args[{len(pointers)}] = {{{', '.join(pointers)}}};",
              f"const intptr_t n = {lanes}, steps[{len(steps)}] = {{{', '.join(steps)}}};",
              f"{loop_name(loop)}(args, &n, steps, {base(loop)}_data);"]
    if one:
        lines.append(f"return r{output}[{part}];")
    else:
        lines += ["vd r;", f"for (int l = 0; l < SYMC_W; ++l) r[l] = r{output}[2 * l + {part}];", "return r;"]
    return "\n".join(f"    {line}" for line in lines)


def helpers(vector: bool) -> dict[str, str]:
    """name → C text: the loops' pointers (scalar side only) and the per-part calls."""
    out: dict[str, str] = {}
    for loop in all_loops():
        module, ufunc, types, _ = loop
        n_args = sum(2 if t == "D" else 1 for t in types.split("->")[0])
        kind = "vd" if vector else "double"
        params = ", ".join(f"{kind} a{k}" for k in range(n_args))
        if not vector:
            out.setdefault(loop_name(loop), f"/* {module}.{ufunc}: its ufunc loop {types} (complex128 as two doubles) "
                                            "and the loop's data, set by symc_scipy_set when the library is loaded */\n"
                                            f"static void (*{loop_name(loop)})(char **, const intptr_t *, "
                                            f"const intptr_t *, void *);\nstatic void *{base(loop)}_data;\n")
        for part in (0, 1):
            name = helper_name(loop, part, vector)
            what = f"{PARTS[part]} of {module}.{ufunc}'s output {loop[3]} (loop {types})"
            lanes = "SYMC_W" if vector else "1"
            out[name] = (f"static {'inline vd' if vector else 'double'} {name}({params})\n{{\n"
                         f"    /* the {what}, {'on the block' if vector else 'on one element'} */\n"
                         f"{_body(loop, part, lanes)}\n}}\n")
    return out


def loops() -> dict[str, tuple[str, str, str]]:
    """loop pointer name → (module, ufunc, types): what the kernel's setter is given (jit/scipy_loops.py)."""
    return {loop_name(loop): loop[:3] for loop in all_loops()}
