"""A large kernel as segment functions that hand values on through slot arrays.

GCC's optimiser is superlinear in the size of one function, so a level of more
than `limit` assignments is cut, between whole units (a guarded run is never
cut), into `noinline` functions.  A value read outside the segment that
defines it lives in a slot: `S0` (doubles) for per-call values, `S1` for
per-row values, `S2` (vectors) for element values.  Element slots are reused
once their value is dead (a linear scan over the segments), so `S2` holds only
the values live across a segment boundary at once.  Parameters are read from
the scalar vector wherever they are used; the entry point keeps the loop's
inputs (row, column, array loads) and the stores.
"""

from __future__ import annotations

import sympy as sp

from symcompile.emit.units import Emitter, Unit

_SLOT_ARRAY = {0: "S0", 1: "S1", 2: "S2"}


class Segmented:
    def __init__(self, em: Emitter, units: dict[int, list[Unit]],
                 inputs: dict[int, list[tuple[sp.Symbol, str]]], limit: int):
        self.em = em
        self.inputs = inputs
        self.segments = {lvl: _cut(units[lvl], limit) for lvl in (0, 1, 2)}
        self.param_index = {p: n for n, p in enumerate(em.k.params)}
        self.main_locals = {s for lvl in (0, 1, 2) for s, _ in inputs[lvl]}
        # where each value is defined: (level, segment); inputs are the entry point's (segment -1)
        where: dict[sp.Symbol, tuple[int, int]] = {s: (lvl, -1) for lvl in (0, 1, 2) for s, _ in inputs[lvl]}
        for lvl, segs in self.segments.items():
            for n, seg in enumerate(segs):
                for u in seg:
                    for d in u.defs:
                        where[d] = (lvl, n)
        self.where = where
        store_uses = set().union(*(sp.sympify(v).free_symbols for v in em.k.output_values()))
        # a value needs a slot when a segment other than its own reads it, or the stores do
        # (the entry point's own inputs it stores from its locals); `last` is its last reader
        last: dict[sp.Symbol, tuple[int, int]] = {}
        for lvl, segs in self.segments.items():
            for n, seg in enumerate(segs):
                for sym in set().union(*(u.uses for u in seg)):
                    if sym in where and where[sym] != (lvl, n) and sym not in self.param_index:
                        last[sym] = max(last.get(sym, (lvl, n)), (lvl, n))
        for sym in store_uses:
            if sym in where and sym not in self.param_index and (sym in last or sym not in self.main_locals):
                last[sym] = (3, 0)
        self.store_uses = store_uses
        self.slot = self._allocate(last)

    def _allocate(self, last: dict[sp.Symbol, tuple[int, int]]) -> dict[sp.Symbol, int]:
        """Slots for crossing values: per-call and per-row ones each their own, element ones reused."""
        slot: dict[sp.Symbol, int] = {}
        counts = {0: 0, 1: 0}
        for sym in sorted(last, key=lambda s: (self.where[s], str(s))):
            lvl = self.where[sym][0]
            if lvl < 2:
                slot[sym] = counts[lvl]
                counts[lvl] += 1
        element = [s for s in last if self.where[s][0] == 2]
        free: list[int] = []
        live: list[tuple[tuple[int, int], sp.Symbol]] = []
        size = 0
        for sym in sorted(element, key=lambda s: (self.where[s][1], str(s))):
            start = self.where[sym][1]
            # a value last read at the start of segment `start` frees its slot for a value written at its end
            for end, old in list(live):
                if end <= (2, start):
                    live.remove((end, old))
                    free.append(slot[old])
            free.sort(reverse=True)
            if free:
                slot[sym] = free.pop()
            else:
                slot[sym] = size
                size += 1
            live.append((last[sym], sym))
        self.sizes = {0: counts[0], 1: counts[1], 2: size}
        return slot

    # --- reading and writing slots -----------------------------------------------
    def _read(self, sym: sp.Symbol) -> str:
        lvl = self.where[sym][0]
        ref = f"{_SLOT_ARRAY[lvl]}[{self.slot[sym]}]"
        if sym in self.em.bools:
            return f"(vm){ref}" if lvl == 2 else f"{ref} != 0.0"
        return ref

    def _write(self, sym: sp.Symbol) -> str:
        lvl = self.where[sym][0]
        value = f"(vd){sym}" if lvl == 2 and sym in self.em.bools else (
            f"(double){sym}" if sym in self.em.bools else str(sym))
        return f"{_SLOT_ARRAY[lvl]}[{self.slot[sym]}] = {value};"

    def _import(self, sym: sp.Symbol) -> str:
        if sym in self.param_index:
            n = self.param_index[sym]
            src = f"sc[{n}] != 0.0" if sym in self.em.k.flags else f"sc[{n}]"
            return f"const {self.em.ctype(sym)} {sym} = {src};"
        return f"const {self.em.ctype(sym)} {sym} = {self._read(sym)};"

    # --- text ------------------------------------------------------------------------
    def functions(self) -> str:
        out = []
        for lvl, segs in self.segments.items():
            for n, seg in enumerate(segs):
                defined = {d for u in seg for d in u.defs}
                uses = set().union(*(u.uses for u in seg)) - defined
                lines = [f"static __attribute__((noinline)) void {self._name(lvl, n)}(const double *restrict sc, "
                         "double *restrict S0, double *restrict S1, vd *restrict S2)", "{",
                         "    (void)sc; (void)S0; (void)S1; (void)S2;"]
                lines += [f"    {self._import(s)}" for s in sorted(uses, key=str) if s in self.where
                          or s in self.param_index]
                lines += [f"    {line}" for u in seg for line in u.lines]
                lines += [f"    {self._write(d)}" for u in seg for d in u.defs if d in self.slot]
                lines.append("}")
                out.append("\n".join(lines))
        return "\n\n".join(out) + "\n"

    @staticmethod
    def _name(lvl: int, n: int) -> str:
        return f"symc_seg_{('call', 'row', 'element')[lvl]}_{n}"

    def _calls(self, lvl: int) -> list[str]:
        return [f"{self._name(lvl, n)}(sc, S0, S1, S2);" for n in range(len(self.segments[lvl]))]

    @property
    def body(self) -> dict[str, list[str]]:
        em = self.em

        def declare(lvl: int) -> list[str]:
            lines = [f"const {em.ctype(s)} {s} = {c};" for s, c in self.inputs[lvl]]
            return lines + [self._write(s) for s, _ in self.inputs[lvl] if s in self.slot]

        # tabled outputs whose values are slots or numbers are stored by loops over (output, source)
        # pairs: 1806 of them (the 20-link pendulum) imported into locals and stored one by one through
        # pointers that may alias the slots took GCC ~40 s of alias walking and register allocation
        outs = em.k.outputs
        tabled = em.tabled()
        sources: dict[str, list[tuple[int, str]]] = {"S2": [], "S1": [], "S0": [], "number": []}
        for k, n in enumerate(tabled):
            v = outs[n].values[0]
            if isinstance(v, sp.Number) and v.is_real:  # a mass matrix's zeros and ones
                sources["number"].append((k, em.sprint.code(v)))
            elif isinstance(v, sp.Symbol) and v in self.slot and v not in self.main_locals and v not in em.bools:
                sources[_SLOT_ARRAY[self.where[v][0]]].append((k, str(self.slot[v])))
        looped = {k for pairs in sources.values() for k, _ in pairs}
        position = {n: k for k, n in enumerate(tabled)}
        needed = set().union(*(sp.sympify(v).free_symbols for n, o in enumerate(outs) for v in o.values
                               if position.get(n) not in looped))
        in_slots = sorted((s for s in self.store_uses if s in self.slot and s not in self.main_locals), key=str)
        every_import = [self._import(s) for s in in_slots]
        store_imports = [self._import(s) for s in in_slots if s in needed]
        loop = []
        for kind, pairs in sources.items():
            if not pairs:
                continue
            m = len(pairs)
            table = "double" if kind == "number" else "int32_t"
            value = {"S2": "S2[from_S2[i]]", "number": "VB(from_number[i])"}.get(kind, f"VB({kind}[from_{kind}[i]])")
            loop += [f"static const int32_t to_{kind}[{m}] = {{{', '.join(str(k) for k, _ in pairs)}}};",
                     f"static const {table} from_{kind}[{m}] = {{{', '.join(c for _, c in pairs)}}};",
                     f"for (int i = 0; i < {m}; ++i) vstore(dst[to_{kind}[i]] + at, {value});"]
        n2 = self.sizes[2]
        setup = [
            f"double *const S0 = malloc({max(1, self.sizes[0])} * sizeof(double));",
            f"double *const S1 = malloc({max(1, self.sizes[1])} * sizeof(double));",
            f"vd *const S2 = aligned_alloc(64, ({max(1, n2)} * sizeof(vd) + 63) / 64 * 64);",
            "if (!S0 || !S1 || !S2) { free(S0); free(S1); free(S2); return 1; }  /* out of memory */",
        ]
        return {
            "setup": setup,
            "call": declare(0) + self._calls(0),
            "row": declare(1) + em.row_pointers(em.used()) + self._calls(1),
            "imports": every_import,  # every stored value's slot, read (a per-call kernel's values function)
            "element": declare(2) + self._calls(2) + store_imports + em.stores(em.block_value, (loop, looped)),
            "teardown": ["free(S0); free(S1); free(S2);"],
        }


def _cut(units: list[Unit], limit: int) -> list[list[Unit]]:
    """Consecutive units in groups of at most `limit` assignments (a bigger unit stands alone)."""
    groups: list[list[Unit]] = []
    size = limit + 1
    for u in units:
        if size + u.size > limit:
            groups.append([])
            size = 0
        groups[-1].append(u)
        size += u.size
    return groups
