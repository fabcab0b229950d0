"""The one C emitter: a kernel's loop nest, its assignments by level, its stores.

Every kernel — a scene variant, a user's compiled expressions — is printed
here into the same entry point (`emit/abi.py`): a window of rows × columns of
the loop's index space, optionally claimed tile by tile from a counter that
threads share.  Per-call values are computed once per call (per thread),
per-row values once per row, element values SYMC_W elements at a time on
vector types; a run of element assignments under one guard is skipped for a
block in which the guard is false on every lane.

A level with more assignments than `SEGMENT_STATEMENTS` would make one huge C
function, which GCC optimises in superlinear time (10 000 statements took 44 s
at -O3 here, 2 000 took 1.6 s).  Such a kernel is printed as segment
functions of at most that many statements, which pass the values that cross
them through slot arrays (`emit/segments.py`).
"""

from __future__ import annotations

import itertools
import json
from collections.abc import Sequence

import sympy as sp
from sympy.logic.boolalg import Boolean

from symcompile.emit import carried, streams
from symcompile.emit.abi import ENTRY, INFO, POINT, TABLE_STORES
from symcompile.emit.printer import SCIPY_LOOPS, SymcompileCPrinter, helpers, helpers_for, scipy_setter
from symcompile.emit.reals import F64, Real
from symcompile.emit.segments import Segmented
from symcompile.emit.units import Unit
from symcompile.emit.vector import VectorCPrinter, vector_base, vector_helpers
from symcompile.ir import Assignment, Kernel, Output

SEGMENT_STATEMENTS = 2000
STACK_VALUES = 4096  # a per-call kernel's values on the stack up to this many, beyond it on the heap
VALUES = "symc_values"


class _Emitter:
    def __init__(self, kernel: Kernel, real: Real = F64):
        self.k = kernel
        self.loops = carried.loops(kernel)  # Sums' and Products' loops: their faults are the entry's status
        self.status = carried.STATUS if self.loops else "0"
        self.real = real  # the C type of every value, array and output but truth values (emit/reals.py)
        self.level: dict[sp.Symbol, int] = kernel.input_levels()
        for a in kernel.assignments:
            self.level[a.lhs] = a.level
        self.bools = kernel.bool_symbols
        self.vector = {s for s, lvl in self.level.items() if lvl == 2}
        self.vprint = VectorCPrinter(self.vector, real)
        self.sprint = SymcompileCPrinter(real=real)
        self.by_level = {lvl: [a for a in kernel.assignments if a.level == lvl] for lvl in (0, 1, 2)}
        self.reads = {a.lhs: a.rhs.free_symbols for a in kernel.assignments}  # once: sympy recomputes it per call
        self._tabled = self._find_tabled()

    # --- printing values -----------------------------------------------------
    def ctype(self, sym: sp.Symbol) -> str:
        if self.level[sym] == 2:
            return "vm" if sym in self.bools else "vd"
        return "int" if sym in self.bools else self.real.c

    def rhs(self, a: Assignment) -> str:
        if a.level < 2:
            return self.sprint.code(a.rhs)
        if self.vprint.is_vector(a.rhs):
            return self.vprint.code(a.rhs)
        # an invariant computed per element anyway (hoist.recompute_cheap_invariants): widened
        return f"vbool({self.sprint.code(a.rhs)})" if a.is_bool else f"VB({self.sprint.code(a.rhs)})"

    def is_bool(self, expr: sp.Basic) -> bool:
        return expr in self.bools if isinstance(expr, sp.Symbol) else isinstance(expr, Boolean)

    def block_value(self, expr: sp.Basic) -> str:
        """An output value as a vd of a block (truth values as 1/0)."""
        if self.vprint.is_vector(expr):
            text = self.vprint.code(expr)
            return f"vbits({text})" if self.is_bool(expr) else text
        text = self.sprint.code(expr)
        return f"VB(({self.real.c})({text}))" if self.is_bool(expr) else f"VB({text})"

    # --- units ---------------------------------------------------------------
    def units(self, lvl: int) -> list[Unit]:
        assignments = self.by_level[lvl]
        if lvl < 2:
            return [Unit([f"const {self.ctype(a.lhs)} {a.lhs.name} = {self.rhs(a)};"], [a.lhs], self.reads[a.lhs], 1)
                    for a in assignments]
        return self._element_units(assignments)

    def _element_units(self, assignments: list[Assignment]) -> list[Unit]:
        """Each run of assignments under one guard goes in `if (vany(guard))`.

        Values a guarded run defines and later statements use are declared before
        the `if` with a default of zero: every later use selects them by the guard,
        so in a block where the guard is false everywhere the default is never seen.
        """
        last_use: dict[sp.Basic, int] = {}
        for n, a in enumerate(assignments):
            for sym in self.reads[a.lhs]:
                last_use[sym] = n
        for value in self.k.output_values():
            for sym in sp.sympify(value).free_symbols:
                last_use[sym] = len(assignments)
        units = []
        for guard, group in itertools.groupby(enumerate(assignments), key=lambda na: na[1].guard):
            run = list(group)
            if guard is None:
                units += [Unit([f"const {self.ctype(a.lhs)} {a.lhs.name} = {self.rhs(a)};"], [a.lhs],
                               self.reads[a.lhs], 1) for _, a in run]
                continue
            end = run[-1][0]
            exported = {a.lhs for _, a in run if last_use.get(a.lhs, -1) > end}
            lines = [f"{self.ctype(a.lhs)} {a.lhs} = {'vbool(0)' if a.lhs in self.bools else 'VB(0.0)'};"
                     for _, a in run if a.lhs in exported]
            lines.append(f"if (vany({guard})) {{")
            for _, a in run:
                decl = "" if a.lhs in exported else f"const {self.ctype(a.lhs)} "
                lines.append(f"    {decl}{a.lhs} = {self.rhs(a)};")
            lines.append("}")
            uses = {guard}.union(*(self.reads[a.lhs] for _, a in run))
            units.append(Unit(lines, [a.lhs for _, a in run], uses, len(run)))
        return units

    # --- inputs and stores -----------------------------------------------------
    def used(self) -> set[sp.Symbol]:
        used: set[sp.Symbol] = set()
        for a in self.k.assignments:
            used |= self.reads[a.lhs]
        for value in self.k.output_values():
            used |= sp.sympify(value).free_symbols
        return used

    def input_lines(self, lvl: int, used: set[sp.Symbol]) -> list[tuple[sp.Symbol, str]]:
        """(symbol, C expression) of the inputs that become available at `lvl`."""
        k, out = self.k, []
        if lvl == 0:
            for n, p in enumerate(k.params):
                # a float kernel's numbers are passed as doubles too, and rounded as numpy rounds a Python float
                cast = "" if self.real is F64 else f"({self.real.c})"
                out.append((p, f"sc[{n}] != 0.0" if p in k.flags else f"{cast}sc[{n}]"))
            for name, c in (("n_rows", "(double)n_rows"), ("n_cols", "(double)n_cols")):
                if name in k.loop:
                    out.append((k.loop[name], c))
        elif lvl == 1:
            if "row" in k.loop:
                out.append((k.loop["row"], f"({self.real.c})row"))
            out += [(s, f"{self._array(n)}[row * strides[{n}]]") for n, (s, a_lvl) in enumerate(k.arrays)
                    if a_lvl == 1]
        else:
            if "col" in k.loop:
                out.append((k.loop["col"], "vramp(col)"))
            out += [(s, f"vload(p{n} + col, lanes)") for n, (s, a_lvl) in enumerate(k.arrays) if a_lvl == 2]
        return [(s, c) for s, c in out if s in used or lvl == 0 and s in k.params]

    def row_pointers(self, used: set[sp.Symbol]) -> list[str]:
        """Each element array's row, found once per row (not re-read through `arrays` every block)."""
        return [f"const {self.real.c} *const p{n} = {self._array(n)} + row * strides[{n}];"
                for n, (s, lvl) in enumerate(self.k.arrays) if lvl == 2 and s in used]

    def _array(self, n: int) -> str:
        """Array input n (the entry point passes `const double *` pointers: a float kernel's point to floats)."""
        return f"arrays[{n}]" if self.real is F64 else f"((const {self.real.c} *)arrays[{n}])"

    def tabled(self) -> list[int]:
        """The outputs stored through a table: one value per element, when there are many of them.

        Each output printed with its own vector store and, for a row's last
        partial block, its own lane loop made the 20-link pendulum's entry point
        (1806 outputs) 20 000 lines that GCC took most of 48 s over.  These are
        stored once, by vectors, through a table of output pointers (the pointers
        read from memory, not 1806 values for the register allocator) or, in a
        partial block, through a table into scratch rows of SYMC_W lanes, which
        one loop then copies.  In a large call the blocks go through a stage
        and out by non-temporal stores, a group at a time (`emit/streams.py`).
        """
        return self._tabled

    def _find_tabled(self) -> list[int]:
        if self.real is not F64:  # the tables and their streams (emit/streams.py) are written for doubles
            return []
        plain = [n for n, o in enumerate(self.k.outputs) if o.dtype == "f64" and len(o.values) == 1
                 and not o.optional]
        return plain if len(plain) > TABLE_STORES else []

    def stores(self, value_of, elsewhere: tuple[Sequence[str], set[int]] = ((), set())) -> list[str]:
        """The block's stores: whole blocks by vectors where that pays, the last block lane by lane.

        `value_of(v)` is the C of output value v as a vd.  `elsewhere`: lines that
        store the tabled outputs of the given table positions (segments.py: a
        loop over slots), which are then not stored one by one.
        """
        full, part = [], []
        tabled = self.tabled()
        head = []
        if tabled:  # whole blocks to the outputs (or a group's stage: streams.py), a partial one to `part`
            lines, done = elsewhere
            head = [*streams.head(), *lines]
            head += [f"vstore(dst[{k}] + at, {value_of(self.k.outputs[n].values[0])});"
                     for k, n in enumerate(tabled) if k not in done]
            head += streams.flush(len(tabled))
            part.append(f"for (int k = 0; k < {len(tabled)}; ++k) for (int l = 0; l < lanes; ++l) "
                        "tbl[k][idx + l] = part[k * SYMC_W + l];")
        skip = set(tabled)
        for n, out in enumerate(self.k.outputs):
            if n in skip:
                continue
            names = [f"b{n}_{m}" for m in range(len(out.values))]
            values = [f"const vd {name} = {value_of(v)};" for name, v in zip(names, out.values)]
            lane = self._lane_stores(out, f"o{n}", names)
            vector = self._vector_store(out, f"o{n}", names)
            if not vector:
                whole = lane
            elif out.dtype == "f64" and len(names) == 1:
                whole = vector
            else:  # shuffles and byte conversions exist for 4 lanes only
                whole = ["#ifdef SYMC_VECTOR_STORES", *vector, "#else", *lane, "#endif"]
            opening = f"if (o{n}) {{" if out.optional else "{"
            full += [opening, *(f"    {x}" for x in values + whole), "}"]
            part += [opening, *(f"    {x}" for x in values + lane), "}"]
        return [*head, "if (lanes == SYMC_W) {", *(f"    {x}" for x in full), "} else {",
                *(f"    {x}" for x in part), "}"]

    @staticmethod
    def _vector_store(out: Output, ptr: str, names: list[str]) -> list[str]:
        c = len(names)
        if out.dtype == "u8":
            return [f"vstore_u8({ptr} + idx, {names[0]});"] if c == 1 else []
        if c == 1:
            return [f"vstore({ptr} + idx, {names[0]});"]
        if c == 3:
            return [f"vstore_rgb({ptr} + 3 * idx, {', '.join(names)});"]
        if c == 2:
            return [f"vstore_pair({ptr} + 2 * idx, {', '.join(names)});"]
        # many values per element (a matrix): 4×4 transposes, four values of four elements at a time
        lines = [f"vstore_t4({ptr} + {c} * idx + {m}, {c}, {', '.join(names[m:m + 4])});" for m in range(0, c - 3, 4)]
        rest = range(c - c % 4, c)
        if rest:
            lines += ["for (int l = 0; l < SYMC_W; ++l) {",
                      *(f"    {ptr}[(idx + l) * {c} + {m}] = {names[m]}[l];" for m in rest), "}"]
        return lines

    @staticmethod
    def _lane_stores(out: Output, ptr: str, names: list[str]) -> list[str]:
        c = len(names)
        cast = "(uint8_t)" if out.dtype == "u8" else ""
        if c == 1:
            inner = [f"{ptr}[idx + l] = {cast}{names[0]}[l];"]
        else:
            inner = [f"{ptr}[(idx + l) * {c} + {m}] = {cast}{name}[l];" for m, name in enumerate(names)]
        return ["for (int l = 0; l < lanes; ++l) {", *(f"    {x}" for x in inner), "}"]

    # --- the whole function ------------------------------------------------------
    def function(self) -> tuple[str, str]:
        """(segment functions, the entry point), both C text."""
        used = self.used()
        segmented = len(self.k.assignments) > SEGMENT_STATEMENTS
        if not segmented:  # segment functions would need the copies passed in: they keep the scalars
            self.vprint.broadcast = self._broadcast()
        units = {lvl: self.units(lvl) for lvl in (0, 1, 2)}
        inputs = {lvl: self.input_lines(lvl, used) for lvl in (0, 1, 2)}
        seg = Segmented(self, units, inputs, SEGMENT_STATEMENTS) if segmented else None
        segments = seg.functions() if seg else ""
        body = seg.body if seg else self._inline_body(units, inputs)
        if self.per_call_only():
            return segments + self._values_function(body), self._entry(self._broadcast_body())
        return segments, self._entry(body)

    # --- a kernel of per-call values only (every argument a scalar) -------------------
    def per_call_only(self) -> bool:
        """No arrays and no loop values: one element's values, computed once, are the whole result."""
        return not self.k.arrays and not self.k.loop and not self.by_level[1] and not self.by_level[2]

    def _flat_values(self) -> list[sp.Basic]:
        return [v for o in self.k.outputs for v in o.values]

    def _values_function(self, body: dict[str, list[str]]) -> str:
        """`symc_values`: every output value once, in scalar C, one after another in `v`.

        The one-state call ran through the element loop's one-lane stores and
        took 3.2 µs on the 10-link pendulum; written straight out, 0.85 µs.
        """
        real = self.real.c

        def value(expr: sp.Basic) -> str:
            text = self.sprint.code(expr)
            return f"({real})({text})" if self.is_bool(expr) else text

        stores = [f"v[{n}] = {value(e)};" for n, e in enumerate(self._flat_values())]
        lines = [*body["setup"], *body["call"], *body["imports"], *stores, *body["teardown"],
                 f"return {self.status};"]
        return "\n".join([f"static int {VALUES}(const double *sc, {real} *v)", "{",
                          *(f"    {x}" for x in lines), "}", ""])

    def _broadcast_body(self) -> dict[str, list[str]]:
        """The entry point of a per-call kernel: its values once, then stored to every element."""
        values = self._flat_values()
        first = {}
        for n, e in enumerate(values):
            first.setdefault(e, n)
        size, real = max(1, len(values)), self.real.c
        if size <= STACK_VALUES:
            setup = [f"{real} v[{size}];"]
            teardown = []
        else:
            setup = [f"{real} *const v = malloc({size} * sizeof({real}));", "if (!v) return 1;  /* out of memory */"]
            teardown = ["free(v);"]
        failed = " ".join([*teardown, "return status;"])
        return {"setup": setup, "call": [f"const int status = {VALUES}(sc, v);", f"if (status) {{ {failed} }}"],
                "row": [], "element": self.stores(lambda e: f"VB(v[{first[e]}])"), "teardown": teardown}

    def _broadcast(self) -> set[sp.Symbol]:
        """The per-call numbers that element code may read from vector copies (`VectorCPrinter.broadcast`)."""
        names = {self.sprint.code(s) for s in self.level}
        return {s for s, lvl in self.level.items()
                if lvl == 0 and s not in self.bools and self.vprint.broadcast_name(s) not in names}

    def _inline_body(self, units: dict[int, list[Unit]], inputs) -> dict[str, list[str]]:
        def declare(lvl: int) -> list[str]:
            return [f"const {self.ctype(s)} {s} = {c};" for s, c in inputs[lvl]]

        element = declare(2) + [line for u in units[2] for line in u.lines] + self.stores(self.block_value)
        copies = [f"const vd {self.vprint.broadcast_name(s)} = VB({s});"
                  for s in sorted(self.vprint.broadcasted, key=self.vprint.broadcast_name)]
        return {
            "call": declare(0) + [line for u in units[0] for line in u.lines] + copies, "imports": [],
            "row": declare(1) + self.row_pointers(self.used()) + [line for u in units[1] for line in u.lines],
            "element": element, "setup": [], "teardown": [],
        }

    def _entry(self, body: dict[str, list[str]]) -> str:
        def indent(lines: list[str], n: int) -> list[str]:
            return [line.lstrip() if line.lstrip().startswith("#") else (" " * (4 * n) + line) if line else line
                    for line in lines]

        outs = []
        tabled = self.tabled()
        through_table = set(tabled)
        for n, out in enumerate(self.k.outputs):
            ctype = "uint8_t" if out.dtype == "u8" else self.real.c
            if n not in through_table:
                outs.append(f"{ctype} *const o{n} = ({ctype} *)outputs[{n}];")
        if tabled:
            m = len(tabled)
            outs += [f"double *const tbl[{m}] = {{{', '.join(f'(double *)outputs[{n}]' for n in tabled)}}};",
                     f"double part[{m} * SYMC_W], *ptbl[{m}];  /* a partial block's tabled values */",
                     f"for (int k = 0; k < {m}; ++k) ptbl[k] = part + k * SYMC_W;"]
        lines = [
            f"int {ENTRY}(const double *sc, const double *const *arrays, const int64_t *strides,",
            "              int64_t n_rows, int64_t n_cols, int64_t r0, int64_t r1, int64_t c0, int64_t c1,",
            "              void *const *outputs, int64_t tile_rows, int64_t tile_cols, int64_t *next)",
            "{",
            "    (void)arrays; (void)strides; (void)n_rows; (void)n_cols;",
            *indent(outs, 1),
            *indent(body["setup"], 1),
            "    /* per call */",
            *indent(body["call"], 1),
            *indent(streams.setup(len(tabled)) if tabled else [], 1),
            "    const int64_t wc = c1 - c0;",
            "    const int64_t tiles_per_row = next ? (wc + tile_cols - 1) / tile_cols : 1;",
            "    const int64_t tiles = next ? tiles_per_row * ((r1 - r0 + tile_rows - 1) / tile_rows) : 1;",
            "    for (int64_t t = next ? __atomic_fetch_add(next, 1, __ATOMIC_RELAXED) : 0; t < tiles;",
            "         t = next ? __atomic_fetch_add(next, 1, __ATOMIC_RELAXED) : tiles) {",
            "        /* a tile of the window: all of it when no counter is shared */",
            "        const int64_t ra = next ? r0 + (t / tiles_per_row) * tile_rows : r0;",
            "        const int64_t rb = next && ra + tile_rows < r1 ? ra + tile_rows : r1;",
            "        const int64_t ca = next ? c0 + (t % tiles_per_row) * tile_cols : c0;",
            "        const int64_t cb = next && ca + tile_cols < c1 ? ca + tile_cols : c1;",
            "        for (int64_t row = ra; row < rb; ++row) {",
            "            /* per row */",
            *indent(body["row"], 3),
            *indent(streams.row() if tabled else [], 3),
            *indent(streams.LOOP if tabled else [
                "for (int64_t col = ca; col < cb; col += SYMC_W) {",
                "    const int lanes = cb - col < SYMC_W ? (int)(cb - col) : SYMC_W;"], 3),
            "                const int64_t idx = (row - r0) * wc + (col - c0);  /* place in the outputs */",
            "                (void)lanes;",
            *indent(body["element"], 4),
            "            }",
            "        }",
            "    }",
            *indent(body["teardown"], 1),
            *indent(streams.TEARDOWN if tabled else [], 1),
            f"    return {self.status};",
            "}",
        ]
        return "\n".join(lines)


def point_entry(kernel: Kernel, per_call_only: bool, real: Real = F64) -> str:
    """`symc_point`: one element, its outputs packed one after another as doubles (see emit/abi.py); a
    float kernel computes them in float and widens them (exactly) as it copies them out."""
    head = f"int {POINT}(const char *scalars, double *out)\n{{"
    if kernel.arrays or any(o.dtype != "f64" for o in kernel.outputs):
        return (f"{head}\n    (void)scalars; (void)out;\n"
                f"    return 2;  /* array inputs or byte outputs: use {ENTRY} */\n}}")
    offsets, at = [], 0
    for o in kernel.outputs:
        offsets.append(at)
        at += len(o.values)
    n = max(1, len(kernel.params))
    copy = (f"{head}\n    double sc[{n}];\n"
            f"    __builtin_memcpy(sc, scalars, {len(kernel.params)} * sizeof(double));  /* bytes: no alignment */\n")
    values = "out" if real is F64 else "v"
    table = ", ".join(f"{values} + {off}" for off in offsets)
    run = (f"{VALUES}(sc, {values})" if per_call_only else
           f"{ENTRY}(sc, 0, 0, 1, 1, 0, 1, 0, 1, outputs, 1, 1, 0)")
    outputs = "" if per_call_only else f"    void *outputs[] = {{{table}}};\n"
    if real is F64:
        return f"{copy}{outputs}    return {run};\n}}\n"
    return (f"{copy}    {real.c} *const v = malloc({max(1, at)} * sizeof({real.c}));\n"
            "    if (!v) return 1;\n"
            f"{outputs}    const int status = {run};\n"
            f"    for (int k = 0; k < {at}; ++k) out[k] = v[k];\n"
            "    free(v);\n    return status;\n}\n")


def kernel_info(kernel: Kernel, scipy_loops: Sequence[str] = (), real: Real = F64,
                loops: Sequence[type] | None = None) -> dict:
    """What the runtime checks before it calls a library: inputs and outputs, in order; and, for a kernel
    that calls scipy.special's functions, the ufunc loops `symc_scipy_set` takes, as (module, ufunc, types);
    a kernel of another real type than double says which ("real": "f32")."""
    info = {
        "name": kernel.name,
        "params": [str(p) for p in kernel.params],
        "flags": sorted(str(f) for f in kernel.flags),
        "arrays": [[str(s), lvl] for s, lvl in kernel.arrays],
        "outputs": [[o.name, o.dtype, len(o.values), o.optional] for o in kernel.outputs],
    }
    loops = carried.loops(kernel) if loops is None else loops  # (the emitter has found them)
    if loops:  # named by the error of LOOP_FAULT + k (emit/abi.py)
        info["loops"] = [carried.describe(c) for c in loops]
    if scipy_loops:
        info["scipy"] = [list(SCIPY_LOOPS[name]) for name in scipy_loops]
    if real is not F64:
        info["real"] = real.name
    return info


def emit_c(kernel: Kernel, title: Sequence[str], real: Real = F64) -> str:
    """The C text of one optimised kernel: C99 plus GCC/Clang vector extensions in the element loop.

    `title` lines open the file's header comment; the text is a pure function
    of the kernel, the title and the real type, so regeneration is byte-identical.
    """
    emitter = _Emitter(kernel, real)
    segments, entry = emitter.function()
    code = segments + "\n" + entry
    # a user's C, Sums' loops: after the helpers
    carried_scalar, carried_vector = carried.definitions(kernel, faults=True)
    scalar_registry, vector_registry = helpers(real), {**vector_helpers(real), **streams.HELPERS}
    used = helpers_for("\n".join([code, *carried_scalar]), {**scalar_registry, **vector_registry})
    scalar = [scalar_registry[h] for h in used if h in scalar_registry]
    vector = [vector_registry[h] for h in used if h in vector_registry]
    loops = [h for h in used if h in SCIPY_LOOPS]  # scipy.special's: a pointer table and its setter
    info = json.dumps(kernel_info(kernel, loops, real, emitter.loops), separators=(",", ":"))
    info = info.replace("\\", "\\\\").replace('"', '\\"')
    head = [f"/* {title[0]}", *(f" * {line}" for line in title[1:]), " */"]
    return "\n".join([
        *head,
        "#include <math.h>",
        "#include <stdint.h>",
        "#include <stdlib.h>",
        "",
        *scalar,
        *carried_scalar,
        vector_base(real),
        *vector,
        *carried_vector,
        f'const char *{INFO}(void) {{ return "{info}"; }}',
        "",
        *([scipy_setter(loops)] if loops else []),
        *([segments] if segments else []),
        entry,
        "",
        point_entry(kernel, emitter.per_call_only(), real),
        "",
    ])
